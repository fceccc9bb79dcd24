#include "core/scientific_format.h"

#include <array>
#include <charconv>
#include <cmath>
#include <limits>

namespace bisac {
namespace {

void AppendByLibrary(double v, std::string* out) {
  char buf[32];
  const auto end = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::scientific, 6);
  out->append(buf, end.ptr);
}

// 10^k, k = 0..27: exact in a 64-bit significand (5^27 < 2^64).
constexpr std::array<long double, 28> kPow10 = [] {
  std::array<long double, 28> p{};
  long double x = 1.0L;
  for (long double& e : p) {
    e = x;
    x *= 10.0L;
  }
  return p;
}();

}  // namespace

void AppendScientific6(double v, std::string* out) {
  const double abs_v = std::fabs(v);
  if (std::numeric_limits<long double>::digits < 64 || !(abs_v >= 1e-20 && abs_v < 1e30)) {
    AppendByLibrary(v, out);
    return;
  }
  // m = |v| 10^(6 - e) in [1e6, 1e7): |6 - e| <= 27 over the range above.
  const long double a = abs_v;
  auto scaled = [a](int e) {
    const int k = 6 - e;
    return k >= 0 ? a * kPow10[k] : a / kPow10[-k];
  };
  // e = floor(log10 |v|) is floor(e2 log10 2) or one more, e2 = floor(log2 |v|)
  // (read from the exponent bits): one correction below.
  int e = static_cast<int>(std::floor(std::ilogb(abs_v) * 0.30102999566398120));
  long double m = scaled(e);
  if (m < 1e6L) {
    m = scaled(--e);
  } else if (m >= 1e7L) {
    m = scaled(++e);
  }
  const long double whole = std::floor(m);
  const long double frac = m - whole;
  if (std::fabs(frac - 0.5L) < 1e-6L) {  // near a tie: the exact value decides
    AppendByLibrary(v, out);
    return;
  }
  long long digits = static_cast<long long>(whole) + (frac > 0.5L ? 1 : 0);
  if (digits == 10000000) {
    digits = 1000000;
    ++e;
  }
  if (digits < 1000000 || digits > 9999999) {  // not reached; kept as a guard
    AppendByLibrary(v, out);
    return;
  }
  char buf[16];
  int n = 0;
  if (v < 0.0) buf[n++] = '-';
  char d[7];
  for (int i = 6; i >= 0; --i, digits /= 10) d[i] = static_cast<char>('0' + digits % 10);
  buf[n++] = d[0];
  buf[n++] = '.';
  for (int i = 1; i < 7; ++i) buf[n++] = d[i];
  buf[n++] = 'e';
  buf[n++] = e < 0 ? '-' : '+';
  const int ae = e < 0 ? -e : e;
  buf[n++] = static_cast<char>('0' + ae / 10);
  buf[n++] = static_cast<char>('0' + ae % 10);
  out->append(buf, n);
}

}  // namespace bisac
