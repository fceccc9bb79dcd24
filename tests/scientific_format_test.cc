// Tests of AppendScientific6 (core/scientific_format.h) against its reference,
// std::to_chars(..., std::chars_format::scientific, 6): the strings must be
// identical, so there is no error budget. Cases: random significands over the
// whole double range (the fast path and the library fallback), values with an
// exact decimal tie in the seventh digit (k + 0.5 for integers k in
// [1e6, 1e7), scaled by powers of two, exact in binary), their neighbours one
// ulp away, round-ups that carry into the exponent (9.9999995e-3 and kin),
// powers of ten, and the special values.
#include "core/scientific_format.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>

namespace bisac {
namespace {

std::string Reference(double v) {
  char buf[32];
  const auto end = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::scientific, 6);
  return std::string(buf, end.ptr);
}

std::string Fast(double v) {
  std::string s = "x";  // appends, does not overwrite
  AppendScientific6(v, &s);
  return s.substr(1);
}

TEST(ScientificFormat, IdenticalToToCharsOnRandomDoubles) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> exponent(-330.0, 330.0);
  std::uniform_real_distribution<double> mantissa(1.0, 10.0);
  int mismatches = 0;
  for (int i = 0; i < 500000; ++i) {
    double v = mantissa(rng) * std::pow(10.0, std::floor(exponent(rng)));
    if (i % 2 == 1) v = -v;
    if (!std::isfinite(v)) continue;
    if (Fast(v) != Reference(v) && ++mismatches <= 10) {
      ADD_FAILURE() << Fast(v) << " != " << Reference(v);
    }
  }
  // Random bit patterns: every finite double is a valid input.
  for (int i = 0; i < 500000; ++i) {
    const std::uint64_t bits = rng();
    double v;
    std::memcpy(&v, &bits, sizeof(v));
    if (!std::isfinite(v)) continue;
    if (Fast(v) != Reference(v) && ++mismatches <= 10) {
      ADD_FAILURE() << Fast(v) << " != " << Reference(v);
    }
  }
  EXPECT_EQ(mismatches, 0);
}

TEST(ScientificFormat, IdenticalToToCharsAtTiesCarriesAndSpecialValues) {
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<long long> k(1000000, 9999999);
  auto check = [](double v) { EXPECT_EQ(Fast(v), Reference(v)) << "v = " << v; };
  for (int i = 0; i < 20000; ++i) {
    // k + 0.5 is exact in binary; times 2^j it stays exact (a decimal tie
    // whenever the product's decimal expansion ends in 5 at the 8th digit).
    const double tie = std::ldexp(static_cast<double>(k(rng)) + 0.5, (i % 40) - 20);
    for (double v : {tie, std::nextafter(tie, 0.0), std::nextafter(tie, 1e300)}) {
      check(v);
      check(-v);
    }
  }
  for (int p = -25; p <= 32; ++p) {
    const double ten = std::pow(10.0, p);
    for (double v : {ten, 9.9999995 * ten, 9.9999994999 * ten, 9.99999950001 * ten,
                     std::nextafter(ten, 0.0), std::nextafter(ten, 1e300), 1.0000005 * ten}) {
      check(v);
      check(-v);
    }
  }
  for (double v : {0.0, -0.0, std::numeric_limits<double>::infinity(),
                   -std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN(),
                   std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::max(),
                   1e-20, std::nextafter(1e-20, 0.0), 1e30, std::nextafter(1e30, 0.0)}) {
    check(v);
  }
  EXPECT_EQ(Fast(-1.234567e-5), "-1.234567e-05");
  EXPECT_EQ(Fast(123.4567), "1.234567e+02");
}

}  // namespace
}  // namespace bisac
