// Tests of the Fisher information and CRB (SPEC section 2, eq. 19-22): the
// closed form against an Eigen inverse of the FIM and of the information
// E^T R^-1 E of the delay measurement, the analytic gradient against central
// differences, a hand-worked value, and the single-UAV sensing optimum.
#include "core/crb.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "core/geometry.h"
#include "core/measurement.h"
#include "core/scenario.h"

namespace bisac {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

double Cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

struct Geometry {
  Vec2 u;
  UavPair q;
  double ell = 0.0;  // smallest length scale of the CRB at this geometry [m]
};

// A random geometry in a 400 m box, away from the singular set (a UAV above
// the target, or the target on the line through both UAVs): the angle between
// r1 = u - q1 and r2 = u - q2 has |sin| >= 0.1, and each UAV is >= 5 m from the
// line through u along the other leg. ell = min(H, |r1| sin, |r2| sin) is the
// length over which the CRB changes by O(1) relative: cross(r1, r2) changes by
// |r_other| per metre of q_m, i.e. relatively by 1 / (|r_m| sin); d_m^6 and
// rho_m^2 change relatively on the scales d_m / 6 >= H / 6 and |r_m| / 2.
Geometry RandomGeometry(std::mt19937_64& rng, double altitude) {
  std::uniform_real_distribution<double> pos(0.0, 400.0);
  while (true) {
    Geometry g;
    g.u = Vec2(pos(rng), pos(rng));
    g.q.q1 = Vec2(pos(rng), pos(rng));
    g.q.q2 = Vec2(pos(rng), pos(rng));
    const Vec2 r1 = g.u - g.q.q1, r2 = g.u - g.q.q2;
    const double sin_angle = std::abs(Cross(r1, r2)) / (r1.norm() * r2.norm());
    if (!(sin_angle >= 0.1)) continue;
    const double l1 = r1.norm() * sin_angle, l2 = r2.norm() * sin_angle;
    if (l1 < 5.0 || l2 < 5.0) continue;
    g.ell = std::min({altitude / 6.0, l1, l2});
    return g;
  }
}

// Runs check(model, geometry, rng, trial) on n random geometries of the
// default scenario drawn from seed (the rng is passed on for further draws).
template <typename Check>
void ForRandomGeometries(uint64_t seed, int n, const Check& check) {
  const Scenario s;
  const CrbModel model(s);
  std::mt19937_64 rng(seed);
  for (int trial = 0; trial < n; ++trial) {
    const Geometry g = RandomGeometry(rng, s.altitude1_m);
    check(model, g, rng, trial);
  }
}

// The analytic gradient of the objective with prior information a (zero:
// the CRB itself, CrbModel::Pcrb returning CrbModel::Crb bit for bit)
// against central differences of its value. Error budget (for the CRB; the
// prior adds three non-negative terms to det and tr A to the trace, no
// cancellation, so the same budget holds):
//   Step h = 1e-5 ell. Error of the central difference D(h) of f = CRB:
//  * truncation c h^2 + O(h^4), c = f'''/6. Estimated from the same data by
//    D(2h) - D(h) = 3 c h^2 + O(h^4): |trunc| ~ |D(2h) - D(h)| / 3; we
//    allow twice that (the O(h^4) remainder and the rounding inside the
//    estimate itself).
//  * rounding: the CRB is computed to relative accuracy delta_f; the only
//    cancellation is in cross = r1x r2y - r1y r2x, relative error
//    <= eps |r1||r2| / |cross| <= 10 eps (|sin| >= 0.1), doubled in 1/cross^2;
//    the ~30 other operations add <= 30 eps: delta_f = 64 eps is generous.
//    D(h) then errs by <= delta_f f / h (two evaluations, over 2h).
//  tol = 2 |D(2h) - D(h)| / 3 + 2 delta_f f / h.
// With h = 1e-5 ell the rounding part is 2 * 64 * 2.2e-16 / 1e-5 = 2.8e-9 of
// the natural gradient scale f / ell, and the truncation (f''' ~ K f / ell^3,
// K ~ 1e2) ~ 1e-8 f / ell. We also assert tol <= 1e-6 f / ell so the test
// cannot become vacuous: a wrong gradient term is O(f / ell).
void ExpectGradientMatchesCentralDifference(const CrbModel& model, const Geometry& g,
                                            const Mat2& a, int trial) {
  const double delta_f = 64.0 * kEps;
  Vec2 j1, j2;
  const double f = model.Pcrb(g.u, g.q, a, &j1, &j2);
  ASSERT_TRUE(std::isfinite(f));
  const double h = 1e-5 * g.ell;
  for (int m = 0; m < 2; ++m) {
    for (int k = 0; k < 2; ++k) {
      auto diff = [&](double step) {
        UavPair qp = g.q, qm = g.q;
        Vec2& p = m == 0 ? qp.q1 : qp.q2;
        Vec2& n = m == 0 ? qm.q1 : qm.q2;
        p[k] += step;
        n[k] -= step;
        return (model.Pcrb(g.u, qp, a) - model.Pcrb(g.u, qm, a)) / (p[k] - n[k]);
      };
      const double d1 = diff(h);
      const double d2 = diff(2.0 * h);
      const double tol = 2.0 * std::abs(d2 - d1) / 3.0 + 2.0 * delta_f * f / h;
      ASSERT_LE(tol, 1e-6 * f / g.ell) << "trial " << trial;
      const double analytic = m == 0 ? j1[k] : j2[k];
      EXPECT_NEAR(analytic, d1, tol)
          << "trial " << trial << " dCRB/dq" << (m + 1) << "[" << k << "], f = " << f
          << ", ell = " << g.ell;
    }
  }
}

TEST(CrbGradient, MatchesCentralDifferenceOn200Geometries) {
  ForRandomGeometries(424242, 200, [](const CrbModel& model, const Geometry& g,
                                      std::mt19937_64&, int trial) {
    ExpectGradientMatchesCentralDifference(model, g, Mat2::Zero(), trial);
  });
}

TEST(CrbClosedForm, EqualsEigenTraceOfInverseFim) {
  // CRB = trace(P^-1) with P from Fim(), inverted by Eigen (det by
  // subtraction). The Eigen route loses accuracy to the cancellation in
  // det = pa pb - pc^2: relative error <= ~4 eps (pa pb + pc^2) / det from the
  // subtraction and the rounded entries, plus a few eps in the remaining
  // operations. tol_rel = 16 eps ((pa pb + pc^2) / det + 1).
  const Scenario s;
  const CrbModel model(s);
  std::mt19937_64 rng(99);
  for (int trial = 0; trial < 500; ++trial) {
    const Geometry g = RandomGeometry(rng, s.altitude1_m);
    const Fim2 fim = model.Fim(g.u, g.q);
    const Mat2 p = fim.Matrix();
    ASSERT_EQ(p(0, 1), p(1, 0));
    const double det = p.determinant();
    const double tol_rel = 16.0 * kEps * ((fim.pa * fim.pb + fim.pc * fim.pc) / det + 1.0);
    const double crb = model.Crb(g.u, g.q);
    const double eigen_crb = p.inverse().trace();
    EXPECT_NEAR(crb, eigen_crb, tol_rel * crb) << "trial " << trial;
    EXPECT_NEAR(CrbOfFim(fim), eigen_crb, tol_rel * crb) << "trial " << trial;
    // FIM entries from the definition P = sum_m w_m r_m r_m^T.
    Mat2 p_def = Mat2::Zero();
    for (int m = 0; m < 2; ++m) {
      const Vec2 r = g.u - (m == 0 ? g.q.q1 : g.q.q2);
      const double d2 = r.squaredNorm() + 2500.0;
      p_def += (model.kappa() / (d2 * d2 * d2)) * r * r.transpose();
      EXPECT_NEAR(model.Weight(m, r), model.kappa() / (d2 * d2 * d2),
                  4 * kEps * model.Weight(m, r));
    }
    EXPECT_LE((p - p_def).norm(), 8 * kEps * p.norm()) << "trial " << trial;
  }
}

TEST(CrbClosedForm, EqualsPositionBlockOfDelayInformation) {
  // The FIM of the per-leg delay measurement y = (d1/c, d2/c) + z,
  // z ~ N(0, diag(sigma_tau,m^2)), is E^T R^-1 E in delay units: E row m =
  // r_m^T / (c d_m) [s/m] and R in s^2, so E^T R^-1 E = sum_m r_m r_m^T /
  // (c^2 d_m^2 sigma_tau,m^2) = sum_m w_m r_m r_m^T [1/m^2], the contract's P.
  // The velocity block is zero; the CRB of the position is the trace of the
  // inverse of the 2x2 position block. Same tolerance as above.
  const Scenario s;
  const CrbModel model(s);
  const DelayMeasurement meas(s);
  std::mt19937_64 rng(2718);
  for (int trial = 0; trial < 500; ++trial) {
    const Geometry g = RandomGeometry(rng, s.altitude1_m);
    const State x(g.u.x(), g.u.y(), 3.0, -4.0);
    MeasJacobian e;
    meas.Delays_s(x, g.q, &e);
    const double d1 = SlantRange(g.q.q1, g.u, s.altitude1_m);
    const double d2 = SlantRange(g.q.q2, g.u, s.altitude2_m);
    Eigen::Matrix2d r_inv = Eigen::Matrix2d::Zero();
    r_inv(0, 0) = 1.0 / meas.DelayNoiseVar_s2(d1);
    r_inv(1, 1) = 1.0 / meas.DelayNoiseVar_s2(d2);
    const Eigen::Matrix4d info = e.transpose() * r_inv * e;
    EXPECT_EQ((info.block<2, 2>(2, 2).norm()), 0.0);
    const Eigen::Matrix2d pos = info.block<2, 2>(0, 0);
    const double det = pos.determinant();
    const double tol_rel =
        16.0 * kEps * ((pos(0, 0) * pos(1, 1) + pos(0, 1) * pos(0, 1)) / det + 1.0);
    const double crb = model.Crb(g.u, g.q);
    EXPECT_NEAR(crb, pos.inverse().trace(), tol_rel * crb) << "trial " << trial;
    // And the same matrix as Fim() (entries agree to rounding of ~10 flops).
    EXPECT_LE((pos - model.Fim(g.u, g.q).Matrix()).norm(), 32 * kEps * pos.norm());
  }
}

TEST(CrbClosedForm, HandWorkedAtDefaultStartGeometry) {
  // u = (100, 100), q1 = (140, 100), q2 = (120, 200), H = 50 m.
  // r1 = u - q1 = (-40, 0): rho1^2 = 1600, d1^2 = 4100.
  // r2 = u - q2 = (-20, -100): rho2^2 = 10400, d2^2 = 12900.
  // w_m = kappa / d_m^6 with 1/kappa = c^2 a_tau^2 sigma_r^2 / (G Pt Nt Nr |xi|^2)
  //   = 8.987551787368176e16 * 5.625e-27 = 5.055497880394599e-10 m^2.
  // Pa + Pb = w1 rho1^2 + w2 rho2^2; Pa Pb - Pc^2 = w1 w2 (r1 x r2)^2 with
  //   r1 x r2 = (-40)(-100) - (0)(-20) = 4000, (r1 x r2)^2 = 1.6e7. Hence
  //   CRB = (rho1^2 / w2 + rho2^2 / w1) / 1.6e7
  //       = (1600 * 12900^3 + 10400 * 4100^3) / (kappa * 1.6e7)
  //   12900^3 = 2.146689e12, 1600 * that = 3.4347024e15;
  //   4100^3 = 6.8921e10, 10400 * that = 7.167784e14;
  //   sum = 4.1514808e15, / 1.6e7 = 2.5946755e8,
  //   * 5.055497880394599e-10 = 0.131173764905618 m^2.
  // The FIM itself: w1 = kappa / 4100^3 = 1.97804454e9 / 6.8921e10 = 2.870e-2 m^-4,
  //   w2 = kappa / 12900^3 = 1.97804454e9 / 2.146689e12 = 9.214e-4 m^-4;
  //   Pa = w1 * 1600 + w2 * 400, Pb = w2 * 10000, Pc = w2 * (-20)(-100) = 2000 w2 [1/m^2].
  const Scenario s;
  const CrbModel model(s);
  const Vec2 u(100, 100);
  const UavPair q{Vec2(140, 100), Vec2(120, 200)};
  const double inv_kappa = 299792458.0 * 299792458.0 * 5.625e-27;
  EXPECT_NEAR(1.0 / model.kappa(), inv_kappa, 1e-12 * inv_kappa);
  const double crb_hand = 0.131173764905618;
  // The hand value carries 15 significant digits; the dB conversions add
  // ~1e-15 relative: 1e-13 relative.
  EXPECT_NEAR(model.Crb(u, q), crb_hand, 1e-13 * crb_hand);
  const double w1 = 1.0 / (inv_kappa * 6.8921e10);
  const double w2 = 1.0 / (inv_kappa * 2.146689e12);
  const Fim2 fim = model.Fim(u, q);
  EXPECT_NEAR(fim.pa, 1600 * w1 + 400 * w2, 1e-12 * fim.pa);
  EXPECT_NEAR(fim.pb, 10000 * w2, 1e-12 * fim.pb);
  EXPECT_NEAR(fim.pc, 2000 * w2, 1e-12 * fim.pc);
}

TEST(CrbClosedForm, SingularGeometriesAreUnbounded) {
  const Scenario s;
  const CrbModel model(s);
  const Vec2 u(100, 100);
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    const char* what;
    UavPair q;
  };
  const Case cases[] = {
      {"UAV-1 above the target", {Vec2(100, 100), Vec2(120, 200)}},
      {"UAV-2 above the target", {Vec2(140, 100), Vec2(100, 100)}},
      {"both on one line through the target", {Vec2(140, 100), Vec2(40, 100)}},
      {"both on the same side of one line", {Vec2(130, 130), Vec2(160, 160)}},
  };
  for (const Case& c : cases) {
    Vec2 j1, j2;
    EXPECT_EQ(model.Crb(u, c.q, &j1, &j2), inf) << c.what;
    EXPECT_TRUE(j1.array().isNaN().all()) << c.what;
    EXPECT_TRUE(j2.array().isNaN().all()) << c.what;
    // CrbOfFim subtracts pa pb - pc^2, which leaves a rounding residue
    // |det| <= 4 eps pa pb instead of 0, so it returns +inf or at least
    // (pa + pb) / (4 eps pa pb) >= 1 / (4 eps max(pa, pb)); every entry is at most
    // the single-UAV peak 4 kappa / (27 H^4) = 46.9 m^-2 (test below), so the
    // value is >= 1 / (4 * 2.22e-16 * 2 * 46.9) = 1.2e13 m^2.
    EXPECT_GE(CrbOfFim(model.Fim(u, c.q)), 1e13) << c.what;
  }
  Fim2 zero;
  EXPECT_EQ(CrbOfFim(zero), inf);
}

TEST(CrbSensing, SingleUavInformationPeaksAtHOverSqrt2) {
  // One UAV at horizontal distance rho contributes the information
  // w |r|^2 = kappa rho^2 / d^6 along r (w = kappa / d^6, d^2 = rho^2 + H^2).
  // With s = rho^2: f(s) = s / (s + H^2)^3,
  //   f'(s) = [(s + H^2) - 3 s] / (s + H^2)^4 = (H^2 - 2 s) / (s + H^2)^4,
  // zero at s = H^2 / 2, i.e. rho* = H / sqrt(2) (35.3553 m for H = 50 m), a
  // maximum (f' > 0 below, < 0 above). Brute force: scan rho on a 1e-4 m grid;
  // the argmax is within one grid step of rho* (the flat top adds an
  // uncertainty of only sqrt(2 eps) rho* ~ 1e-6 m from rounding).
  Scenario s;
  s.altitude2_m = 80.0;  // UAV-2 at another altitude: rho* = 80 / sqrt(2) = 56.5685 m
  const CrbModel model(s);
  for (int m = 0; m < 2; ++m) {
    const double altitude = m == 0 ? s.altitude1_m : s.altitude2_m;
    const double step = 1e-4;
    double best_rho = 0.0, best = -1.0;
    for (int i = 0; i <= 2000000; ++i) {  // rho in [0, 200] m
      const double rho = i * step;
      const Vec2 r(rho * 0.6, rho * 0.8);  // any direction
      const double info = model.Weight(m, r) * r.squaredNorm();
      if (info > best) {
        best = info;
        best_rho = rho;
      }
    }
    EXPECT_NEAR(best_rho, altitude / std::sqrt(2.0), step) << "UAV " << (m + 1);
    // The peak value kappa (H^2/2) / (3 H^2 / 2)^3 = 4 kappa / (27 H^4).
    const double peak = 4.0 * model.kappa() / (27.0 * std::pow(altitude, 4));
    EXPECT_NEAR(best, peak, 1e-9 * peak) << "UAV " << (m + 1);
  }
}


// A plausible prior information A = (M[n|n-1]_pos)^-1: position standard
// deviations with variances in [0.5, 20] m^2, correlation in [-0.8, 0.8].
Mat2 RandomPriorInformation(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> var(0.5, 20.0), corr(-0.8, 0.8);
  const double vx = var(rng), vy = var(rng), rho = corr(rng);
  Mat2 m;
  m << vx, rho * std::sqrt(vx * vy), rho * std::sqrt(vx * vy), vy;
  return m.inverse();
}

// A geometry near the singular set: the angle between r1 and r2 has |sin| in
// [1e-3, 1e-2] (the target nearly on the line through both UAVs), and in a
// third of the draws UAV-1 is within [0.05, 2] m of the point above the
// target. ell and the cancellation of cross(r1, r2) follow from sin_angle
// (returned), as in RandomGeometry.
Geometry NearSingularGeometry(std::mt19937_64& rng, double altitude, double* sin_angle) {
  std::uniform_real_distribution<double> pos(0.0, 400.0), unit(0.0, 1.0);
  const double kPi = 3.14159265358979323846;
  Geometry g;
  g.u = Vec2(pos(rng), pos(rng));
  const double phi1 = 2.0 * kPi * unit(rng);
  const double rho1 = unit(rng) < 1.0 / 3.0 ? 0.05 + 1.95 * unit(rng) : 20.0 + 200.0 * unit(rng);
  const double rho2 = 20.0 + 200.0 * unit(rng);
  const double s = std::pow(10.0, -3.0 + unit(rng)) * (unit(rng) < 0.5 ? 1.0 : -1.0);
  // r2 at angle asin(s) from r1, or from -r1 (the UAVs on both sides of u).
  const double phi2 = phi1 + std::asin(s) + (unit(rng) < 0.5 ? 0.0 : kPi);
  g.q.q1 = g.u - rho1 * Vec2(std::cos(phi1), std::sin(phi1));
  g.q.q2 = g.u - rho2 * Vec2(std::cos(phi2), std::sin(phi2));
  const Vec2 r1 = g.u - g.q.q1, r2 = g.u - g.q.q2;
  *sin_angle = std::abs(Cross(r1, r2)) / (r1.norm() * r2.norm());
  g.ell = std::min({altitude / 6.0, r1.norm() * *sin_angle, r2.norm() * *sin_angle});
  return g;
}

// Runs check(model, geometry, sin_angle, trial) on n near-singular
// geometries of the default scenario drawn from seed.
template <typename Check>
void ForNearSingularGeometries(uint64_t seed, int n, const Check& check) {
  const Scenario s;
  const CrbModel model(s);
  std::mt19937_64 rng(seed);
  for (int trial = 0; trial < n; ++trial) {
    double sin_angle = 0.0;
    const Geometry g = NearSingularGeometry(rng, s.altitude1_m, &sin_angle);
    check(model, g, sin_angle, trial);
  }
}

// Which Hessian path of CrbModel a test exercises.
enum class HessianPath { kDefault, kTraces };

double Hessian(const CrbModel& model, HessianPath path, const Geometry& g, const Mat2& a,
               Vec4* j, Mat4* hess, std::array<bool, 2> free = {true, true}) {
  return path == HessianPath::kDefault ? model.PcrbHessian(g.u, g.q, a, j, hess, free)
                                       : model.PcrbHessianTraces(g.u, g.q, a, j, hess, free);
}

// Central differences of the analytic gradient of the objective with prior
// information a give its Hessian column by column.
//   Error budget, for D(h) = (J(q + h e_k) - J(q - h e_k)) / 2h:
//  * truncation c h^2 + O(h^4), estimated from the data by |D(2h) - D(h)| / 3;
//    we allow twice that (as in the gradient test).
//  * rounding: the gradient is computed to an absolute accuracy of
//    delta_j f / ell (~60 operations on terms of size f / ell, and the
//    cancellation of cross, <= eps / sin_angle, enters through C): delta_j =
//    256 eps / (10 sin_angle) is generous (256 eps for |sin| >= 0.1).
//    D(h) then errs by <= delta_j (f / ell) / h.
//  tol = 2 |D(2h) - D(h)| / 3 + 2 delta_j f / (ell h).
// With h = 1e-4 ell the rounding part is 2 * 256 * 2.2e-16 / 1e-4 = 1.1e-9
// f / ell^2 (1.1e-7 at sin_angle = 1e-3); we assert tol <= 1e-5 f / ell^2 so
// the test stays sharp: a wrong Hessian term is O(f / ell^2).
void ExpectHessianMatchesCentralDifferences(const CrbModel& model, const Geometry& g,
                                            const Mat2& a, int trial,
                                            HessianPath path = HessianPath::kDefault,
                                            double sin_angle = 0.1) {
  Vec4 j;
  Mat4 hess;
  const double f = Hessian(model, path, g, a, &j, &hess);
  ASSERT_TRUE(std::isfinite(f));
  EXPECT_EQ(hess, hess.transpose());
  const double delta_j = 256.0 * kEps * std::max(1.0, 0.1 / sin_angle);
  const double h = 1e-4 * g.ell;
  for (int k = 0; k < 4; ++k) {
    auto diff = [&](double step) {
      Geometry gp = g, gm = g;
      (k < 2 ? gp.q.q1 : gp.q.q2)[k % 2] += step;
      (k < 2 ? gm.q.q1 : gm.q.q2)[k % 2] -= step;
      const double width =
          (k < 2 ? gp.q.q1 : gp.q.q2)[k % 2] - (k < 2 ? gm.q.q1 : gm.q.q2)[k % 2];
      Vec4 jp, jm;
      Hessian(model, path, gp, a, &jp, nullptr);
      Hessian(model, path, gm, a, &jm, nullptr);
      return Vec4((jp - jm) / width);
    };
    const Vec4 d1 = diff(h);
    const Vec4 d2 = diff(2.0 * h);
    for (int i = 0; i < 4; ++i) {
      const double tol = 2.0 * std::abs(d2[i] - d1[i]) / 3.0 + 2.0 * delta_j * f / (g.ell * h);
      ASSERT_LE(tol, 1e-5 * f / (g.ell * g.ell)) << "trial " << trial;
      EXPECT_NEAR(hess(i, k), d1[i], tol) << "trial " << trial << " H(" << i << ", " << k
                                          << "), f = " << f << ", ell = " << g.ell;
    }
  }
}

TEST(CrbHessian, MatchesCentralDifferencesOfTheGradientOn200Geometries) {
  ForRandomGeometries(515151, 200, [](const CrbModel& model, const Geometry& g,
                                      std::mt19937_64&, int trial) {
    ExpectHessianMatchesCentralDifferences(model, g, Mat2::Zero(), trial);
    ExpectHessianMatchesCentralDifferences(model, g, Mat2::Zero(), trial,
                                           HessianPath::kTraces);
  });
}

// The A = 0 ratio form (and the trace formula) where the CRB is nearly
// singular: the angle at the target down to 1e-3, a UAV nearly above it.
TEST(CrbHessian, MatchesCentralDifferencesNearSingularGeometries) {
  ForNearSingularGeometries(525252, 300, [](const CrbModel& model, const Geometry& g,
                                            double sin_angle, int trial) {
    ExpectHessianMatchesCentralDifferences(model, g, Mat2::Zero(), trial,
                                           HessianPath::kDefault, sin_angle);
    ExpectHessianMatchesCentralDifferences(model, g, Mat2::Zero(), trial,
                                           HessianPath::kTraces, sin_angle);
  });
}

// The ratio form (PcrbHessian at A = 0) equals the trace formula to
// rounding, on 2000 regular and 2000 near-singular geometries.
//   Error budget: the ratio form is accurate to a few eps of max|H| (checked
// against 50-digit arithmetic while writing it: 1-60 eps; it adds terms of
// at most that size). The trace formula sums 2 tr(C^2 P_i C P_j) -
// tr(C^2 P_ij), C = P^-1 entering three times against the f ~ 1 / lambda_min
// scale of H: terms up to cond(P)^2 max|H|, ~100 operations each, so per entry
//   |H_ratio - H_traces| <= 64 eps max|H| cond(P)^2
// (observed: <= 9 eps max|H| cond^2 here). The value and gradient are
// Crb()'s bit for bit; the trace formula's value agrees to 64 eps cond.
void ExpectRatioFormEqualsTraceFormula(const CrbModel& model, const Geometry& g, int trial) {
  Vec4 j, jt;
  Mat4 h, ht;
  const double f = model.PcrbHessian(g.u, g.q, Mat2::Zero(), &j, &h);
  const double ft = model.PcrbHessianTraces(g.u, g.q, Mat2::Zero(), &jt, &ht);
  Vec2 j1, j2;
  ASSERT_EQ(f, model.Crb(g.u, g.q, &j1, &j2)) << "trial " << trial;
  EXPECT_EQ(j.head<2>(), j1) << "trial " << trial;
  EXPECT_EQ(j.tail<2>(), j2) << "trial " << trial;
  EXPECT_EQ(h, h.transpose());
  const Eigen::SelfAdjointEigenSolver<Mat2> es(model.Fim(g.u, g.q).Matrix());
  const double cond = es.eigenvalues()[1] / es.eigenvalues()[0];
  EXPECT_NEAR(f, ft, 64.0 * kEps * cond * f) << "trial " << trial;
  const double tol = 64.0 * kEps * ht.cwiseAbs().maxCoeff() * cond * cond;
  for (int i = 0; i < 4; ++i) {
    for (int k = 0; k < 4; ++k) {
      EXPECT_NEAR(h(i, k), ht(i, k), tol) << "trial " << trial << " H(" << i << ", " << k << ")";
    }
  }
}

TEST(CrbHessian, RatioFormEqualsTraceFormulaToRounding) {
  ForRandomGeometries(535353, 2000, [](const CrbModel& model, const Geometry& g,
                                       std::mt19937_64&, int trial) {
    ExpectRatioFormEqualsTraceFormula(model, g, trial);
  });
  ForNearSingularGeometries(545454, 2000, [](const CrbModel& model, const Geometry& g, double,
                                             int trial) {
    ExpectRatioFormEqualsTraceFormula(model, g, trial);
  });
}

// With one UAV held, PcrbHessian fills that UAV's rows and columns with 0
// and the free UAV's block bit-identically to the full Hessian (both paths,
// with and without a prior); the gradient is the full one.
TEST(CrbHessian, FreeMaskComputesTheFreeBlocksOnly) {
  ForRandomGeometries(545454, 200, [](const CrbModel& model, const Geometry& g,
                                      std::mt19937_64& rng, int trial) {
    const Mat2 prior = RandomPriorInformation(rng);
    for (const Mat2& a : {Mat2(Mat2::Zero()), prior}) {
      for (HessianPath path : {HessianPath::kDefault, HessianPath::kTraces}) {
        Vec4 j_full;
        Mat4 h_full;
        const double f = Hessian(model, path, g, a, &j_full, &h_full);
        for (int held = 0; held < 2; ++held) {
          std::array<bool, 2> free = {true, true};
          free[held] = false;
          Vec4 j;
          Mat4 h;
          EXPECT_EQ(Hessian(model, path, g, a, &j, &h, free), f) << "trial " << trial;
          EXPECT_EQ(j, j_full) << "trial " << trial;
          const int m = 1 - held;
          Mat4 expected = Mat4::Zero();
          expected.block<2, 2>(2 * m, 2 * m) = h_full.block<2, 2>(2 * m, 2 * m);
          EXPECT_EQ(h, expected) << "trial " << trial << " held UAV-" << (held + 1);
        }
      }
    }
  });
}

TEST(CrbHessian, WithPriorInformationMatchesCentralDifferences) {
  ForRandomGeometries(616161, 200, [](const CrbModel& model, const Geometry& g,
                                      std::mt19937_64& rng, int trial) {
    ExpectHessianMatchesCentralDifferences(model, g, RandomPriorInformation(rng), trial);
  });
}

TEST(Pcrb, GradientWithPriorMatchesCentralDifference) {
  ForRandomGeometries(717171, 200, [](const CrbModel& model, const Geometry& g,
                                      std::mt19937_64& rng, int trial) {
    const Mat2 a = RandomPriorInformation(rng);
    ASSERT_LT(model.Pcrb(g.u, g.q, a), model.Crb(g.u, g.q));  // a prior adds information
    ExpectGradientMatchesCentralDifference(model, g, a, trial);
  });
}

TEST(Pcrb, EqualsTraceOfInverseOfPriorPlusFim) {
  // Against Eigen's inverse of A + P (det by subtraction; A + P is well
  // conditioned here, cond <= ~1e3): tol_rel = 16 eps cond.
  ForRandomGeometries(818181, 200, [](const CrbModel& model, const Geometry& g,
                                      std::mt19937_64& rng, int trial) {
    const Mat2 a = RandomPriorInformation(rng);
    const Mat2 j = a + model.Fim(g.u, g.q).Matrix();
    const double cond = j.norm() * j.inverse().norm();
    const double expected = j.inverse().trace();
    EXPECT_NEAR(model.Pcrb(g.u, g.q, a), expected, 16.0 * kEps * cond * expected)
        << "trial " << trial;
  });
}

TEST(Pcrb, ZeroPriorIsBitIdenticalToCrbAndSmallPriorConverges) {
  ForRandomGeometries(919191, 200, [](const CrbModel& model, const Geometry& g,
                                      std::mt19937_64& rng, int trial) {
    Vec2 j1, j2, k1, k2;
    const double crb = model.Crb(g.u, g.q, &j1, &j2);
    EXPECT_EQ(model.Pcrb(g.u, g.q, Mat2::Zero(), &k1, &k2), crb);
    EXPECT_EQ(j1, k1);
    EXPECT_EQ(j2, k2);
    // A -> 0: f(A) = crb - tr(C A C) + O(|A|^2), so |f - crb| <= |A| crb^2
    // (1 + O(|A| crb)); with |A| = 1e-9 crb^-1 the limit is reached to ~1e-9.
    const Mat2 a = RandomPriorInformation(rng);
    const Mat2 tiny = a * (1e-9 / (a.norm() * crb));
    const double f = model.Pcrb(g.u, g.q, tiny);
    EXPECT_LE(f, crb);
    EXPECT_NEAR(f, crb, 2e-9 * crb) << "trial " << trial;
  });
}

// CrbOneMoving, the basin check's screen (one UAV on n positions, the other
// fixed), against Crb() at each configuration.
//   Error budget (u = eps / 2): both take r_m = u - q_m and cross = r1 x r2
// by the same operations, bit for bit, so the cancellation in cross is common
// to both and drops out of their ratio; what is left are roundings of
// positive terms, none of which cancel. Crb()'s S / D: rho_m^2 (2u), d_m^2
// (3u), d_m^6 (11u), w_m (12u), S (16u), D = w1 w2 cross^2 (27u), S / D
// (44u); the ratio form N / (kappa cross^2): N (15u), kappa cross^2 (2u), the
// quotient (18u). Together 62u = 31 eps to first order, at any geometry,
// collinear ones included; we assert 64 eps (kOneMovingRelTol, the bound
// core/sca_starts.cc relies on, with its margin 1e-12 far above it).
// The scenario puts the UAVs at different altitudes (50 m, 80 m), so that a
// leg's altitude taken for the other's shows.
constexpr double kOneMovingRelTol = 64.0 * kEps;

Scenario TwoAltitudeScenario() {
  Scenario s;
  s.altitude2_m = 80.0;
  return s;
}

// For both choices of the moving UAV: its position in g plus n - 1 random
// positions within 60 m of it (n = 1 + trial % 9, odd and even lengths),
// each value against Crb() at the same configuration.
void ExpectOneMovingMatchesCrb(const CrbModel& model, const Geometry& g, std::mt19937_64& rng,
                               int trial) {
  std::uniform_real_distribution<double> off(-60.0, 60.0);
  const int n = 1 + trial % 9;
  for (int m = 0; m < 2; ++m) {
    const Vec2& own = m == 0 ? g.q.q1 : g.q.q2;
    const Vec2& fixed = m == 0 ? g.q.q2 : g.q.q1;
    std::vector<double> x(n), y(n), f(n);
    x[0] = own.x();
    y[0] = own.y();
    for (int k = 1; k < n; ++k) {
      x[k] = own.x() + off(rng);
      y[k] = own.y() + off(rng);
    }
    model.CrbOneMoving(g.u, m, fixed, x, y, f);
    for (int k = 0; k < n; ++k) {
      UavPair q = g.q;
      (m == 0 ? q.q1 : q.q2) = Vec2(x[k], y[k]);
      const double crb = model.Crb(g.u, q);
      ASSERT_TRUE(std::isfinite(crb)) << "trial " << trial;
      EXPECT_NEAR(f[k], crb, kOneMovingRelTol * crb)
          << "trial " << trial << " moving UAV-" << (m + 1) << " sample " << k;
    }
  }
}

TEST(CrbOneMoving, EqualsCrbOnRandomGeometries) {
  const Scenario s = TwoAltitudeScenario();
  const CrbModel model(s);
  for (uint64_t seed : {11u, 12u, 13u}) {
    std::mt19937_64 rng(seed);
    for (int trial = 0; trial < 1000; ++trial) {
      ExpectOneMovingMatchesCrb(model, RandomGeometry(rng, s.altitude1_m), rng, trial);
    }
  }
}

// Near the singular set (the angle at the target down to 1e-3, UAV-1 down to
// 5 cm from the point above it) the budget above still holds against Crb().
// And against the exact CRB of the same offsets r_m = u - q_m (rounded to
// double, as both compute them; evaluated in long double, 64-bit
// significand) both carry the rounding of cross = r1x r2y - r1y r2x,
// relative <= u (|r1x r2y| + |r1y r2x|) / |cross| + u <= u (1 / sin + 1),
// doubled in cross^2: |f - f_exact| <= (18u + 2u / sin + 2u) f for the
// ratio form, (44u + 2u / sin + 2u) f for Crb(); the long double evaluation
// itself errs by ~2^-64 / sin = eps / (4096 sin). We assert
// (32 eps + 2 eps / sin) f.
long double ExactCrb(const Scenario& s, const CrbModel& model, const Vec2& u, const UavPair& q) {
  const Vec2 r1 = u - q.q1, r2 = u - q.q2;
  const long double r1x = r1.x(), r1y = r1.y(), r2x = r2.x(), r2y = r2.y();
  const long double rho1 = r1x * r1x + r1y * r1y, rho2 = r2x * r2x + r2y * r2y;
  const long double d1 = rho1 + static_cast<long double>(s.altitude1_m) * s.altitude1_m;
  const long double d2 = rho2 + static_cast<long double>(s.altitude2_m) * s.altitude2_m;
  const long double c = r1x * r2y - r1y * r2x;
  return (rho1 * d2 * d2 * d2 + rho2 * d1 * d1 * d1) / (model.kappa() * c * c);
}

TEST(CrbOneMoving, AccurateNearSingularGeometries) {
  const Scenario s = TwoAltitudeScenario();
  const CrbModel model(s);
  std::mt19937_64 rng(14);
  for (int trial = 0; trial < 3000; ++trial) {
    double sin_angle = 0.0;
    const Geometry g = NearSingularGeometry(rng, s.altitude1_m, &sin_angle);
    ExpectOneMovingMatchesCrb(model, g, rng, trial);
    const double tol = 32.0 * kEps + 2.0 * kEps / sin_angle;
    const long double exact = ExactCrb(s, model, g.u, g.q);
    for (int m = 0; m < 2; ++m) {
      const Vec2& own = m == 0 ? g.q.q1 : g.q.q2;
      double f = 0.0;
      model.CrbOneMoving(g.u, m, m == 0 ? g.q.q2 : g.q.q1, {&own.x(), 1}, {&own.y(), 1},
                         {&f, 1});
      EXPECT_LE(std::abs(f - exact), tol * exact)
          << "trial " << trial << " moving UAV-" << (m + 1) << ", sin " << sin_angle;
    }
    EXPECT_LE(std::abs(model.Crb(g.u, g.q) - exact), tol * exact) << "trial " << trial;
  }
}

// Where Crb() is +inf (cross = 0) the screen is not finite either: +inf
// with one UAV above the target or both on one line through it, NaN (0 / 0)
// with both above it.
TEST(CrbOneMoving, SingularConfigurationsAreNotFinite) {
  const Scenario s = TwoAltitudeScenario();
  const CrbModel model(s);
  const Vec2 u(100, 100);
  const double inf = std::numeric_limits<double>::infinity();
  // UAV-1 moving over {above u, on the line through u and q2 (both sides)};
  // UAV-2 fixed at (140, 100).
  const std::vector<double> x = {100.0, 40.0, 170.0}, y = {100.0, 100.0, 100.0};
  for (int m = 0; m < 2; ++m) {
    std::vector<double> f(3);
    model.CrbOneMoving(u, m, Vec2(140, 100), x, y, f);
    for (int k = 0; k < 3; ++k) {
      UavPair q{Vec2(x[k], y[k]), Vec2(140, 100)};
      if (m == 1) std::swap(q.q1, q.q2);
      EXPECT_EQ(model.Crb(u, q), inf) << k;
      EXPECT_EQ(f[k], inf) << "moving UAV-" << (m + 1) << ", sample " << k;
    }
  }
  double f = 0.0;
  model.CrbOneMoving(u, 0, u, {&u.x(), 1}, {&u.y(), 1}, {&f, 1});
  EXPECT_TRUE(std::isnan(f));
}

}  // namespace
}  // namespace bisac
