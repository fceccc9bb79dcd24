// Tests of the per-leg delay measurement (SPEC section 2, eq. 8 and 10;
// errata E2, E9): the Jacobian E against central differences, and the noise
// variances against numbers worked by hand.
#include "core/measurement.h"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "core/geometry.h"
#include "core/scenario.h"

namespace bisac {
namespace {

constexpr double kC = 299792458.0;  // c [m/s]
constexpr double kEps = std::numeric_limits<double>::epsilon();

// A random geometry in a 400 m x 400 m box: target u and both UAVs.
struct Geometry {
  State x;
  UavPair q;
};

Geometry RandomGeometry(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> pos(0.0, 400.0);
  std::uniform_real_distribution<double> vel(-20.0, 20.0);
  Geometry g;
  g.x << pos(rng), pos(rng), vel(rng), vel(rng);
  g.q.q1 = Vec2(pos(rng), pos(rng));
  g.q.q2 = Vec2(pos(rng), pos(rng));
  return g;
}

// Central difference of f: State -> Meas with respect to state component j,
// divided by the step actually represented in floating point.
template <typename F>
Meas CentralDifference(const F& f, const State& x, int j, double h) {
  State xp = x, xm = x;
  xp[j] += h;
  xm[j] -= h;
  return (f(xp) - f(xm)) / (xp[j] - xm[j]);
}

// Tolerance of the central difference of d(u) = sqrt(|u - q|^2 + H^2) along
// one coordinate, step h:
//  * truncation: (h^2 / 6) max|d'''|. Along a coordinate, d = sqrt(s^2 + a^2)
//    with a >= H, and d''' = -3 a^2 s / d^5; with s = a t,
//    |d'''| = (3 / a^2) t / (1 + t^2)^(5/2) <= (3 / a^2) * 0.2862 (maximum at
//    t = 1/2) <= 0.859 / H^2 = 3.44e-4 m^-2 for H = 50 m, so the truncation is
//    <= h^2 * 5.73e-5 m^-2 = 5.7e-11 at h = 1e-3 m.
//  * rounding: each d is computed with relative error <= 3 eps (a sum of
//    squares, a sqrt), so the difference of the two over 2h errs by at most
//    2 * 3 eps d_max / (2 h) = 3 eps d_max / h; in the 400 m box
//    d_max <= sqrt(2 * 400^2 + 50^2) = 568 m: 3 * 2.22e-16 * 568 / 1e-3 = 3.8e-10.
//  The sum is 4.4e-10; the tolerance is 1e-9 (the entries of E in range
//  units are direction cosines, |E_ij| <= 1, so 1e-9 is far below any real
//  error, e.g. a missing 1/d would be O(1e-2)).
constexpr double kStepM = 1e-3;
constexpr double kRangeJacobianTol = 1e-9;

TEST(MeasurementJacobian, RangesMatchesCentralDifferenceOn200Geometries) {
  const Scenario s;
  const DelayMeasurement meas(s);
  std::mt19937_64 rng(20240601);
  for (int trial = 0; trial < 200; ++trial) {
    const Geometry g = RandomGeometry(rng);
    MeasJacobian e;
    const Meas rho = meas.Ranges_m(g.x, g.q, &e);
    // The value itself: d_m = sqrt(|q_m - u|^2 + H^2).
    EXPECT_NEAR(rho[0], SlantRange(g.q.q1, PositionOf(g.x), 50.0), 1e-12 * rho[0]);
    EXPECT_NEAR(rho[1], SlantRange(g.q.q2, PositionOf(g.x), 50.0), 1e-12 * rho[1]);
    auto f = [&](const State& x) { return meas.Ranges_m(x, g.q); };
    for (int j = 0; j < 4; ++j) {
      const Meas fd = CentralDifference(f, g.x, j, kStepM);
      for (int m = 0; m < 2; ++m) {
        EXPECT_NEAR(e(m, j), fd[m], kRangeJacobianTol)
            << "trial " << trial << " row " << m << " column " << j;
      }
    }
    // The velocity columns are exactly zero (the delays do not depend on v).
    EXPECT_EQ(e.col(2).norm(), 0.0);
    EXPECT_EQ(e.col(3).norm(), 0.0);
  }
}

TEST(MeasurementJacobian, DelaysMatchesCentralDifferenceOn200Geometries) {
  // Same derivation as above for e(x) = d / c: every quantity is divided by c
  // (one more rounding, relative eps, negligible against the 2x margin), so
  // the tolerance is kRangeJacobianTol / c [s/m]. The entries are ~3e-9 s/m.
  const Scenario s;
  const DelayMeasurement meas(s);
  std::mt19937_64 rng(777);
  for (int trial = 0; trial < 200; ++trial) {
    const Geometry g = RandomGeometry(rng);
    MeasJacobian e;
    const Meas tau = meas.Delays_s(g.x, g.q, &e);
    EXPECT_NEAR(tau[0], SlantRange(g.q.q1, PositionOf(g.x), 50.0) / kC,
                4 * kEps * tau[0]);
    EXPECT_NEAR(tau[1], SlantRange(g.q.q2, PositionOf(g.x), 50.0) / kC,
                4 * kEps * tau[1]);
    auto f = [&](const State& x) { return meas.Delays_s(x, g.q); };
    for (int j = 0; j < 4; ++j) {
      const Meas fd = CentralDifference(f, g.x, j, kStepM);
      for (int m = 0; m < 2; ++m) {
        EXPECT_NEAR(e(m, j), fd[m], kRangeJacobianTol / kC)
            << "trial " << trial << " row " << m << " column " << j;
      }
    }
    // eq. 10 literally: row m = ((x - x_m)/(c d_m), (y - y_m)/(c d_m), 0, 0).
    const Vec2 u = PositionOf(g.x);
    const double d1 = SlantRange(g.q.q1, u, 50.0);
    const double d2 = SlantRange(g.q.q2, u, 50.0);
    EXPECT_NEAR(e(0, 0), (u.x() - g.q.q1.x()) / (kC * d1), 8 * kEps / kC);
    EXPECT_NEAR(e(0, 1), (u.y() - g.q.q1.y()) / (kC * d1), 8 * kEps / kC);
    EXPECT_NEAR(e(1, 0), (u.x() - g.q.q2.x()) / (kC * d2), 8 * kEps / kC);
    EXPECT_NEAR(e(1, 1), (u.y() - g.q.q2.y()) / (kC * d2), 8 * kEps / kC);
  }
}

TEST(MeasurementJacobian, UsesEachUavsOwnAltitude) {
  // H1 = 30 m, H2 = 80 m: target at the origin, UAV-1 at (40, 0), UAV-2 at
  // (0, 60). d1 = sqrt(1600 + 900) = 50, d2 = sqrt(3600 + 6400) = 100.
  // E row 1 = (-40/50, 0) = (-0.8, 0), row 2 = (0, -60/100) = (0, -0.6).
  Scenario s;
  s.altitude1_m = 30.0;
  s.altitude2_m = 80.0;
  const DelayMeasurement meas(s);
  MeasJacobian e;
  const Meas rho = meas.Ranges_m(State(0, 0, 1, 1), UavPair{Vec2(40, 0), Vec2(0, 60)}, &e);
  EXPECT_DOUBLE_EQ(rho[0], 50.0);
  EXPECT_DOUBLE_EQ(rho[1], 100.0);
  EXPECT_DOUBLE_EQ(e(0, 0), -0.8);
  EXPECT_DOUBLE_EQ(e(0, 1), 0.0);
  EXPECT_DOUBLE_EQ(e(1, 0), 0.0);
  EXPECT_DOUBLE_EQ(e(1, 1), -0.6);
}

TEST(MeasurementNoise, HandWorkedAtDefaultStartGeometry) {
  // sigma_tau,m^2 = a_tau^2 sigma_r^2 d_m^4 / (G Pt Nt Nr |xi|^2) (eq. 8, E2).
  //   a_tau^2 sigma_r^2 = (1.2e-7)^2 * 1e-14 W = 1.44e-14 * 1e-14 = 1.44e-28
  //   G Pt Nt Nr |xi|^2 = 10 * 10 W * 16 * 16 * 1e-6 = 2.56e-2
  //   ratio = 1.44e-28 / 2.56e-2 = 5.625e-27 [s^2 / m^4]
  // u = (100, 100), q1 = (140, 100): d1^2 = 40^2 + 50^2 = 4100,
  //   d1 = sqrt(4100) = 64.0312424 m, d1^4 = 1.681e7,
  //   sigma_tau,1^2 = 5.625e-27 * 1.681e7 = 9.455625e-20 s^2,
  //   sigma_tau,1 = 3.075e-10 s (3.075^2 = 9.455625 exactly).
  // q2 = (120, 200): d2^2 = 20^2 + 100^2 + 50^2 = 12900,
  //   d2 = sqrt(12900) = 113.578167 m, d2^4 = 1.6641e8,
  //   sigma_tau,2^2 = 5.625e-27 * 1.6641e8 = 9.3605625e-19 s^2,
  //   sigma_tau,2 = 9.675e-10 s (9.675^2 = 93.605625).
  // Range units: c^2 sigma^2 with c^2 = 8.987551787368176e16:
  //   c^2 * 5.625e-27 = 5.0554978803946e-10 m^-2, kappa = 1 / that
  //   = 1.97804454e9 m^-2; c^2 sigma_tau,1^2 = 5.0555e-10 * 1.681e7 = 8.4983e-3 m^2.
  // The dB conversions of the constants (40 dBm, -110 dBm) are exact in
  // decimal but not in binary; 1e-12 relative covers the pow() rounding.
  const Scenario s;
  const DelayMeasurement meas(s);
  const Vec2 u(100, 100);
  const UavPair q{Vec2(140, 100), Vec2(120, 200)};
  const double d1 = SlantRange(q.q1, u, s.altitude1_m);
  const double d2 = SlantRange(q.q2, u, s.altitude2_m);
  EXPECT_NEAR(d1, 64.03124237432849, 1e-12);
  EXPECT_NEAR(d2, 113.57816691600547, 1e-12);
  EXPECT_NEAR(meas.DelayNoiseVar_s2(d1), 9.455625e-20, 1e-12 * 9.455625e-20);
  EXPECT_NEAR(meas.DelayNoiseVar_s2(d2), 9.3605625e-19, 1e-12 * 9.3605625e-19);
  EXPECT_NEAR(std::sqrt(meas.DelayNoiseVar_s2(d1)), 3.075e-10, 1e-12 * 3.075e-10);
  EXPECT_NEAR(std::sqrt(meas.DelayNoiseVar_s2(d2)), 9.675e-10, 1e-12 * 9.675e-10);
  EXPECT_NEAR(meas.kappa(), 1.97804454e9, 1e-8 * 1.97804454e9);
  EXPECT_NEAR(meas.RangeNoiseVar_m2(d1), 5.055497880394599e-10 * 1.681e7, 1e-12 * 8.5e-3);
  // R in range units = c^2 R in delay units, at the target position.
  const Eigen::Matrix2d r = meas.RangeCov_m2(u, q);
  EXPECT_NEAR(r(0, 0), kC * kC * 9.455625e-20, 1e-12 * r(0, 0));
  EXPECT_NEAR(r(1, 1), kC * kC * 9.3605625e-19, 1e-12 * r(1, 1));
  EXPECT_EQ(r(0, 1), 0.0);
  EXPECT_EQ(r(1, 0), 0.0);
}

TEST(MeasurementNoise, ScalesAsTheFormula) {
  // sigma^2 ~ d^4 a_tau^2 sigma_r^2 / (G Pt Nt Nr |xi|^2): doubling d
  // multiplies it by 16; each factor of the formula enters as written.
  const Scenario base;
  const DelayMeasurement m0(base);
  const double v0 = m0.DelayNoiseVar_s2(70.0);
  EXPECT_NEAR(m0.DelayNoiseVar_s2(140.0) / v0, 16.0, 1e-13);
  struct Case {
    const char* what;
    Scenario s;
    double expected_ratio;
  };
  Scenario xi = base;
  xi.reflection_power = 1.0;  // |xi|^2 up by 1e6
  Scenario pt = base;
  pt.tx_power_dbm = 50.0;  // Pt up by 10
  Scenario nr = base;
  nr.radar_noise_dbm = -100.0;  // sigma_r^2 up by 10
  Scenario at = base;
  at.a_tau = 2.4e-7;  // a_tau^2 up by 4
  Scenario g = base;
  g.matched_filter_gain = 5.0;  // G down by 2
  Scenario ant = base;
  ant.num_tx_antennas = 8;  // Nt down by 2
  ant.num_rx_antennas = 4;  // Nr down by 4
  const Case cases[] = {{"|xi|^2", xi, 1e-6}, {"Pt", pt, 0.1},  {"sigma_r^2", nr, 10.0},
                        {"a_tau", at, 4.0},   {"G", g, 2.0},    {"Nt Nr", ant, 8.0}};
  for (const Case& c : cases) {
    const DelayMeasurement m(c.s);
    EXPECT_NEAR(m.DelayNoiseVar_s2(70.0) / v0, c.expected_ratio, 1e-12 * c.expected_ratio)
        << c.what;
    // Range variance = c^2 delay variance, always.
    EXPECT_NEAR(m.RangeNoiseVar_m2(70.0), kC * kC * m.DelayNoiseVar_s2(70.0),
                1e-13 * m.RangeNoiseVar_m2(70.0))
        << c.what;
  }
}

}  // namespace
}  // namespace bisac
