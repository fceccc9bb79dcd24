// Fast exact formatting of doubles for the per-slot log line (ScaSummary::message):
// the characters of std::to_chars(first, last, v, std::chars_format::scientific, 6),
// e.g. "-1.234568e-05", bit for bit, at about a tenth of its cost (the library
// formats the exact binary value digit by digit; the line is built at every slot).
#ifndef BISAC_CORE_SCIENTIFIC_FORMAT_H_
#define BISAC_CORE_SCIENTIFIC_FORMAT_H_

#include <string>

namespace bisac {

// Appends v to *out exactly as std::to_chars(..., std::chars_format::scientific, 6)
// writes it. The seven significant digits come from v 10^(6 - e) formed in
// extended precision (one rounding, relative error <= 2^-64, so at most 6e-13 on
// the scaled value below 1e7); within 1e-6 of a rounding tie, and for 0, NaN, inf
// and |v| outside [1e-20, 1e30), the library itself writes the digits.
void AppendScientific6(double v, std::string* out);

}  // namespace bisac

#endif  // BISAC_CORE_SCIENTIFIC_FORMAT_H_
