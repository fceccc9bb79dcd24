// Tests of the target tracker (SPEC section 2; eq. 11-15 and the iterated EKF
// of the `tracker` switch): one update against a hand-written Kalman step, the
// IEKF fixed point against the stationarity condition of the MAP cost, the
// covariance staying symmetric positive definite, and the filter's
// consistency (NEES) and efficiency (RMSE vs CRB) over 500 seeded runs.
#include "core/ekf.h"

#include <cmath>
#include <cstdint>
#include <iostream>
#include <limits>
#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "core/crb.h"
#include "core/geometry.h"
#include "core/measurement.h"
#include "core/motion.h"
#include "core/random.h"
#include "core/scenario.h"

namespace bisac {
namespace {

using Mat4 = Eigen::Matrix4d;
using Mat42 = Eigen::Matrix<double, 4, 2>;
using Vec4 = Eigen::Vector4d;

Mat4 Vec4Diag(double a, double b, double c, double d) {
  return Eigen::Vector4d(a, b, c, d).asDiagonal();
}

// kappa = G Pt Nt Nr |xi|^2 / (c^2 a_tau^2 sigma_r^2) from the scenario fields,
// written out here independently of DelayMeasurement.
double HandKappa(const Scenario& s) {
  const double pt = std::pow(10.0, (s.tx_power_dbm - 30.0) / 10.0);
  const double sr = std::pow(10.0, (s.radar_noise_dbm - 30.0) / 10.0);
  const double c = s.speed_of_light_mps;
  return s.matched_filter_gain * pt * s.num_tx_antennas * s.num_rx_antennas *
         s.reflection_power / (c * c * s.a_tau * s.a_tau * sr);
}

// Hand-written range model: h(x) = (d1, d2), E row m = (u - q_m)^T / d_m.
Meas HandRanges(const State& x, const UavPair& q, double h_alt, MeasJacobian* e) {
  const Vec2 u = x.head<2>();
  const Vec2 r1 = u - q.q1, r2 = u - q.q2;
  const double d1 = std::sqrt(r1.squaredNorm() + h_alt * h_alt);
  const double d2 = std::sqrt(r2.squaredNorm() + h_alt * h_alt);
  e->setZero();
  e->block<1, 2>(0, 0) = r1.transpose() / d1;
  e->block<1, 2>(1, 0) = r2.transpose() / d2;
  return Meas(d1, d2);
}

TEST(EkfPredict, MatchesHandFormula) {
  // G = [[1,0,dT,0],[0,1,0,dT],[0,0,1,0],[0,0,0,1]], dT = 0.5 s.
  // x = (100, 100, 7.0710678, 7.0710678) (10 m/s at 45 deg):
  //   G x = (100 + 3.5355339, 100 + 3.5355339, 7.0710678, 7.0710678).
  // M = diag(1, 1, 0.5, 0.5): G M G^T + Q has
  //   position variance 1 + dT^2 * 0.5 + 1 = 2.125,
  //   position-velocity covariance dT * 0.5 = 0.25,
  //   velocity variance 0.5 + 0.5 = 1.0, and zero between x and y.
  const Scenario s;
  const Ekf ekf(s);
  const MotionModel& mm = ekf.motion();
  const double v = 10.0 * std::cos(M_PI / 4);
  EXPECT_NEAR(mm.InitialState()[0], 100.0, 0.0);
  EXPECT_NEAR(mm.InitialState()[2], v, 1e-14);
  EXPECT_NEAR(mm.InitialState()[3], v, 1e-14);
  const Belief b{mm.InitialState(), mm.InitialCov()};
  EXPECT_TRUE(mm.InitialCov() == Vec4Diag(1.0, 1.0, 0.5, 0.5));
  const Belief p = ekf.Predict(b);
  EXPECT_NEAR(p.mean[0], 100.0 + 0.5 * v, 1e-13);
  EXPECT_NEAR(p.mean[1], 100.0 + 0.5 * v, 1e-13);
  EXPECT_NEAR(p.mean[2], v, 1e-14);
  EXPECT_NEAR(p.mean[3], v, 1e-14);
  Mat4 expected;
  expected << 2.125, 0, 0.25, 0,  //
      0, 2.125, 0, 0.25,          //
      0.25, 0, 1.0, 0,            //
      0, 0.25, 0, 1.0;
  EXPECT_LE((p.cov - expected).norm(), 1e-15);
  // Truth propagation: x[n] = G x + sqrt(Q) z with sqrt(Q) = diag(1, 1, sqrt .5, sqrt .5).
  const Eigen::Vector4d z(0.3, -1.2, 2.0, -0.5);
  const State xn = mm.Propagate(b.mean, z);
  EXPECT_NEAR(xn[0], 100.0 + 0.5 * v + 0.3, 1e-13);
  EXPECT_NEAR(xn[1], 100.0 + 0.5 * v - 1.2, 1e-13);
  EXPECT_NEAR(xn[2], v + 2.0 * std::sqrt(0.5), 1e-14);
  EXPECT_NEAR(xn[3], v - 0.5 * std::sqrt(0.5), 1e-14);
}

TEST(EkfNees, HandValue) {
  // err = (1, 2, 0, -1), cov = diag(1, 4, 2, 0.5): 1/1 + 4/4 + 0 + 1/0.5 = 4.
  Belief b{State::Zero(), Vec4Diag(1.0, 4.0, 2.0, 0.5)};
  EXPECT_NEAR(Nees(State(1, 2, 0, -1), b), 4.0, 1e-14);
  // A correlated case: cov = [[2,1],[1,2]] on the position, err = (1, 1):
  // cov^-1 = [[2,-1],[-1,2]] / 3, err^T cov^-1 err = (2 - 1 - 1 + 2) / 3 = 2/3.
  b.cov = Mat4::Identity();
  b.cov(0, 1) = b.cov(1, 0) = 1.0;
  b.cov(0, 0) = b.cov(1, 1) = 2.0;
  EXPECT_NEAR(Nees(State(1, 1, 0, 0), b), 2.0 / 3.0, 1e-14);
}

TEST(EkfUpdate, EqualsTextbookKalmanStepWithTheSameEAndR) {
  // The EKF update is the linear Kalman update of the measurement linearized
  // at the prediction: with E = de/dx at x_pred and R = diag(d_m^4 / kappa) at
  // x_pred (both written out by hand here),
  //   S = E M E^T + R,  K = M E^T S^-1,
  //   x_post = x_pred + K (y - e(x_pred)),  M_post = (I - K E) M.
  // The code's Joseph form (I-KE) M (I-KE)^T + K R K^T equals (I - K E) M in
  // exact arithmetic for the optimal K. The reference is computed in long
  // double (eps_ld = 1.1e-19), so its own error is negligible and the
  // tolerances bound the double-precision rounding of the code:
  //  * covariance: the Joseph form is stationary in K (dJ/dK = 0 at the optimal
  //    gain), so the error of the computed K enters only to second order; what
  //    remains is the rounding of the products, <= c eps (|I-KE|^2 |M| +
  //    |K|^2 |R|), and the first-order effect of the rounded E and R,
  //    dM_post = -(K dE M_post + ...) + K dR K^T, <= c eps (|K||E||M| + |K|^2 |R|);
  //    c = 32 covers the 4-term inner products of three chained products.
  //  * mean: x_pred + K nu is first-order sensitive to the error of K, whose
  //    relative size is <= eps cond(S) (S^-1 of a 2x2); plus eps |x_pred| and
  //    the rounded e(x_pred) (eps |h| times |K|): tol = 32 eps (|x_pred| +
  //    cond(S) |K| |nu| + |K| |h|).
  // Both tolerances are asserted to be far below what a wrong update would
  // produce (|x_post - x_pred| = |K nu| is O(1) m, |M - M_post| O(1)).
  using LdMat4 = Eigen::Matrix<long double, 4, 4>;
  using LdMat24 = Eigen::Matrix<long double, 2, 4>;
  using LdMat2 = Eigen::Matrix<long double, 2, 2>;
  using LdVec4 = Eigen::Matrix<long double, 4, 1>;
  using LdVec2 = Eigen::Matrix<long double, 2, 1>;
  constexpr double kE = std::numeric_limits<double>::epsilon();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> pos(50.0, 350.0), ang(0.0, 2 * M_PI),
      rad(20.0, 60.0), turn(M_PI / 4, 3 * M_PI / 4), n01(-1.0, 1.0);
  for (double xi : {1e-6, 1e-2, 1.0}) {
    Scenario s;
    s.reflection_power = xi;
    const Ekf ekf(s);
    const long double kappa = HandKappa(s);
    for (int trial = 0; trial < 100; ++trial) {
      State x_pred(pos(rng), pos(rng), 10.0 * n01(rng), 10.0 * n01(rng));
      // A random SPD prediction covariance near the filter's typical one.
      Mat4 a = Mat4::Identity();
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) a(i, j) += 0.4 * n01(rng);
      const Mat4 m_pred = a * a.transpose() + 0.1 * Mat4::Identity();
      // UAVs 20..60 m away, the two legs 45..135 deg apart.
      const double phi1 = ang(rng), phi2 = phi1 + turn(rng);
      const double r1 = rad(rng), r2 = rad(rng);
      const UavPair q{x_pred.head<2>() + r1 * Vec2(std::cos(phi1), std::sin(phi1)),
                      x_pred.head<2>() + r2 * Vec2(std::cos(phi2), std::sin(phi2))};
      const Meas y = ekf.measurement().Ranges_m(x_pred, q) + Meas(2.0 * n01(rng), 2.0 * n01(rng));

      // Reference, in long double.
      const LdVec4 xl = x_pred.cast<long double>();
      const LdMat4 ml = m_pred.cast<long double>();
      LdMat24 el = LdMat24::Zero();
      LdVec2 hl;
      LdMat2 rl = LdMat2::Zero();
      for (int m = 0; m < 2; ++m) {
        const Vec2& qm = m == 0 ? q.q1 : q.q2;
        const long double dx = xl[0] - qm.x(), dy = xl[1] - qm.y();
        const long double d = std::sqrt(dx * dx + dy * dy + 2500.0L);
        hl[m] = d;
        el(m, 0) = dx / d;
        el(m, 1) = dy / d;
        rl(m, m) = d * d * d * d / kappa;
      }
      const LdMat2 sl = el * ml * el.transpose() + rl;
      const Eigen::Matrix<long double, 4, 2> kl = ml * el.transpose() * sl.inverse();
      const LdVec2 nu = y.cast<long double>() - hl;
      const Vec4 x_post = (xl + kl * nu).cast<double>();
      const Mat4 m_post = ((LdMat4::Identity() - kl * el) * ml).cast<double>();

      const Mat42 k = kl.cast<double>();
      const Mat4 i_ke = (LdMat4::Identity() - kl * el).cast<double>();
      const Eigen::Matrix2d sd = sl.cast<double>();
      const Eigen::Vector2d s_eig = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(sd).eigenvalues();
      const double cond_s = s_eig[1] / s_eig[0];
      const double r_norm = rl.cast<double>().norm();
      const double tol_cov = 32 * kE *
          (i_ke.squaredNorm() * m_pred.norm() + k.squaredNorm() * r_norm +
           k.norm() * el.cast<double>().norm() * m_pred.norm());
      const double tol_mean = 32 * kE *
          (x_pred.norm() + cond_s * k.norm() * nu.cast<double>().norm() +
           k.norm() * hl.cast<double>().norm());
      ASSERT_LT(tol_mean, 1e-6) << "xi " << xi << " trial " << trial;
      ASSERT_LT(tol_cov, 1e-9 * m_pred.norm()) << "xi " << xi << " trial " << trial;

      EkfUpdateSummary sum;
      const Belief out = ekf.Update(Belief{x_pred, m_pred}, y, q, &sum);
      EXPECT_LE((out.mean - x_post).norm(), tol_mean) << "xi " << xi << " trial " << trial;
      EXPECT_LE((out.cov - m_post).norm(), tol_cov) << "xi " << xi << " trial " << trial;
      EXPECT_EQ(sum.iterations, 1);
      // The innovation y - e(x_pred) and S: a few roundings of O(1e2) m and of |S|.
      EXPECT_LE((sum.innovation_m - nu.cast<double>()).norm(), 8 * kE * hl.cast<double>().norm());
      EXPECT_LE((sum.innovation_cov_m2 - sd).norm(), 32 * kE * (sd.norm() + m_pred.norm()));
    }
  }
}

TEST(EkfUpdate, IekfWithOneIterationEqualsEkf) {
  Scenario s_ekf;
  s_ekf.reflection_power = 1.0;
  Scenario s_iekf = s_ekf;
  s_iekf.tracker = "iekf";
  s_iekf.iekf_iterations = 1;
  const Ekf ekf(s_ekf), iekf(s_iekf);
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  const Belief pred = ekf.Predict(Belief{ekf.motion().InitialState(), ekf.motion().InitialCov()});
  for (int trial = 0; trial < 50; ++trial) {
    const UavPair q{pred.mean.head<2>() + Vec2(35, u(rng)), pred.mean.head<2>() + Vec2(u(rng), 35)};
    State truth = pred.mean;
    truth[0] += u(rng);
    truth[1] += u(rng);
    const Meas y = ekf.measurement().Ranges_m(truth, q);
    const Belief a = ekf.Update(pred, y, q);
    const Belief b = iekf.Update(pred, y, q);
    EXPECT_EQ((a.mean - b.mean).norm(), 0.0);
    EXPECT_EQ((a.cov - b.cov).norm(), 0.0);
  }
}

TEST(EkfUpdate, IekfFixedPointIsStationaryForTheMapCost) {
  // The IEKF iterates Gauss-Newton on the MAP cost
  //   J(x) = 1/2 |x - x_pred|^2_{M^-1} + 1/2 |y - e(x)|^2_{R^-1}
  // (R at x_pred). At its limit x*, the gradient
  //   g = M^-1 (x* - x_pred) - E(x*)^T R^-1 (y - e(x*))
  // vanishes; the Gauss-Newton step it would still take is
  //   delta = (M^-1 + E^T R^-1 E)^-1 g.
  // The filter stops when a step is < 1e-9 m; Gauss-Newton converges here at
  // the rate |sum_m (r_m / R_m) d2e_m| / lambda(E^T R^-1 E) ~ (1e-4 / 7e-9) *
  // (1/60) / 1e8 ~ 3e-6 per iteration, so the next step is far below 1e-9 m:
  // |delta| <= 1e-9 m. The plain EKF at |xi|^2 = 1 is far from x* (its
  // linearization error, ~|u - u_pred|^2 / (2 d) ~ 1e-2 m, is ~100x the
  // range noise), which shows the check has teeth.
  Scenario s;
  s.reflection_power = 1.0;
  s.tracker = "iekf";
  s.iekf_iterations = 50;
  const Ekf iekf(s);
  Scenario s_ekf = s;
  s_ekf.tracker = "ekf";
  const Ekf ekf(s_ekf);
  const double kappa = HandKappa(s);
  std::mt19937_64 rng(13);
  std::normal_distribution<double> n01;
  const Belief pred = iekf.Predict(Belief{iekf.motion().InitialState(), iekf.motion().InitialCov()});
  const Eigen::LLT<Mat4> llt(pred.cov);
  const Mat4 m_inv = pred.cov.inverse();
  for (int trial = 0; trial < 50; ++trial) {
    const UavPair q{pred.mean.head<2>() + Vec2(35, 0), pred.mean.head<2>() + Vec2(0, 35)};
    const State truth = pred.mean + llt.matrixL() * Eigen::Vector4d(n01(rng), n01(rng), n01(rng), n01(rng));
    MeasJacobian e_pred;
    const Meas h_pred = HandRanges(pred.mean, q, 50.0, &e_pred);
    Eigen::Matrix2d r_inv = Eigen::Matrix2d::Zero();
    r_inv(0, 0) = kappa / std::pow(h_pred[0], 4);
    r_inv(1, 1) = kappa / std::pow(h_pred[1], 4);
    MeasJacobian e_dummy;
    const Meas y = HandRanges(truth, q, 50.0, &e_dummy) +
                   Meas(n01(rng) / std::sqrt(r_inv(0, 0)), n01(rng) / std::sqrt(r_inv(1, 1)));
    EkfUpdateSummary sum;
    const Belief post = iekf.Update(pred, y, q, &sum);
    EXPECT_GT(sum.iterations, 1);
    EXPECT_LT(sum.iterations, 50);
    auto gn_step = [&](const State& x) {
      MeasJacobian e;
      const Meas hx = HandRanges(x, q, 50.0, &e);
      const Eigen::Vector4d g = m_inv * (x - pred.mean) - e.transpose() * r_inv * (y - hx);
      const Mat4 hess = m_inv + e.transpose() * r_inv * e;
      return Eigen::Vector4d(hess.ldlt().solve(g));
    };
    EXPECT_LE(gn_step(post.mean).norm(), 1e-9) << "trial " << trial;
    EXPECT_GT(gn_step(ekf.Update(pred, y, q).mean).norm(), 1e-6) << "trial " << trial;
  }
}

// ---- Closed-loop runs: truth, measurements and filter, SPEC section 2. ----

struct RunStats {
  double anees = 0.0;       // NEES averaged over runs and slots 2..N
  double anees_se = 0.0;    // Monte Carlo standard error (from per-run means)
  double rmse2_m2 = 0.0;    // position error^2 averaged over runs and slots
  double mean_crb_m2 = 0.0; // CRB(u_true; q) averaged over runs and slots
  double mean_post_trace_m2 = 0.0;  // trace of the posterior position covariance
  bool always_spd = true;
  bool always_symmetric = true;
};

// Both UAVs held at a good geometry each slot: UAV-1 at 35 m from the
// predicted target along +x, UAV-2 at 35 m along +y (35 m ~ H/sqrt(2), the
// single-UAV optimum of crb_test, and the two legs at right angles).
RunStats Simulate(const Scenario& s, int runs, std::uint64_t seed) {
  const Ekf ekf(s);
  const MotionModel& motion = ekf.motion();
  const DelayMeasurement& meas = ekf.measurement();
  const CrbModel crb(s);
  RunStats st;
  double sum_run_mean = 0.0, sum_run_mean_sq = 0.0;
  long count = 0;
  for (int run = 0; run < runs; ++run) {
    const RandomStream rs(seed, static_cast<std::uint64_t>(run));
    State x = motion.InitialState();
    Belief b{x, motion.InitialCov()};  // x_hat[1] = true x[1], M[1]
    double run_nees = 0.0;
    for (int n = 2; n <= s.num_slots; ++n) {
      x = motion.Propagate(x, rs.Normals4(RandomPurpose::kProcessNoise, n));
      const Belief pred = ekf.Predict(b);
      const Vec2 u_pred = pred.mean.head<2>();
      const UavPair q{u_pred + Vec2(35.0, 0.0), u_pred + Vec2(0.0, 35.0)};
      // Truth draws use the true d_m.
      const Eigen::Matrix2d r_true = meas.RangeCov_m2(PositionOf(x), q);
      const Eigen::Vector4d z = rs.Normals4(RandomPurpose::kMeasurementNoise, n);
      const Meas y = meas.Ranges_m(x, q) + r_true.diagonal().cwiseSqrt().cwiseProduct(z.head<2>());
      b = ekf.Update(pred, y, q);
      const double nees = Nees(x, b);
      st.anees += nees;
      run_nees += nees;
      st.rmse2_m2 += (PositionOf(x) - b.mean.head<2>()).squaredNorm();
      st.mean_crb_m2 += crb.Crb(PositionOf(x), q);
      st.mean_post_trace_m2 += b.cov.topLeftCorner<2, 2>().trace();
      if (!(b.cov - b.cov.transpose()).isZero(0.0)) st.always_symmetric = false;
      Eigen::LLT<Mat4> llt(b.cov);
      if (llt.info() != Eigen::Success ||
          Eigen::SelfAdjointEigenSolver<Mat4>(b.cov).eigenvalues()(0) <= 0.0) {
        st.always_spd = false;
      }
      ++count;
    }
    const double run_mean = run_nees / (s.num_slots - 1);
    sum_run_mean += run_mean;
    sum_run_mean_sq += run_mean * run_mean;
  }
  st.anees /= count;
  st.rmse2_m2 /= count;
  st.mean_crb_m2 /= count;
  st.mean_post_trace_m2 /= count;
  const double mean = sum_run_mean / runs;
  st.anees_se = std::sqrt((sum_run_mean_sq / runs - mean * mean) / (runs - 1));
  return st;
}

Scenario Config(const std::string& tracker, double reflection_power) {
  Scenario s;
  s.tracker = tracker;
  s.reflection_power = reflection_power;
  return s;
}

void Print(const char* name, const RunStats& st) {
  std::cout << name << ": ANEES " << st.anees << " (MC s.e. " << st.anees_se << "), RMSE "
            << std::sqrt(st.rmse2_m2) << " m, sqrt(mean CRB) " << std::sqrt(st.mean_crb_m2)
            << " m, sqrt(mean posterior trace) " << std::sqrt(st.mean_post_trace_m2) << " m\n";
}

constexpr int kRuns = 500;
constexpr std::uint64_t kSeed = 20240915;

TEST(EkfCovariance, StaysSymmetricPositiveDefiniteOver30Slots) {
  for (const char* t : {"ekf", "iekf", "ukf"}) {
    for (double xi : {1e-6, 1.0}) {
      const RunStats st = Simulate(Config(t, xi), 20, kSeed + 1);
      EXPECT_TRUE(st.always_symmetric) << t << " |xi|^2 = " << xi;
      EXPECT_TRUE(st.always_spd) << t << " |xi|^2 = " << xi;
    }
  }
}

// RepairCovariance: a positive definite M is left alone to the bit; an
// indefinite one (over random rotations and scales) comes back symmetric,
// Cholesky-factorizable, with its large eigenvalues kept and the rest floored.
TEST(EkfCovariance, RepairLeavesPdAloneAndFloorsIndefiniteEigenvalues) {
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::Matrix4d a;
    for (int i = 0; i < 16; ++i) a(i / 4, i % 4) = unit(rng);
    const Eigen::Matrix4d v = Eigen::HouseholderQR<Eigen::Matrix4d>(a).householderQ();
    const double scale = std::pow(10.0, 8.0 * unit(rng));
    // PD: eigenvalues scale * {1, 0.5, 1e-3, 1e-6}.
    Cov4 pd = v * Eigen::Vector4d(1.0, 0.5, 1e-3, 1e-6).asDiagonal() * v.transpose() * scale;
    pd = 0.5 * (pd + pd.transpose()).eval();
    const Cov4 before = pd;
    EXPECT_FALSE(RepairCovariance(&pd));
    EXPECT_TRUE((pd.array() == before.array()).all()) << "a PD matrix is not touched";
    // Indefinite: eigenvalues scale * {1, 1e-2, -1e-9, -1}.
    Cov4 bad = v * Eigen::Vector4d(1.0, 1e-2, -1e-9, -1.0).asDiagonal() * v.transpose() * scale;
    bad = 0.5 * (bad + bad.transpose()).eval();
    ASSERT_TRUE(RepairCovariance(&bad));
    EXPECT_TRUE(bad.isApprox(bad.transpose(), 0.0) || (bad - bad.transpose()).norm() == 0.0);
    EXPECT_EQ(Eigen::LLT<Cov4>(bad).info(), Eigen::Success);
    const Eigen::Vector4d lambda = Eigen::SelfAdjointEigenSolver<Cov4>(bad).eigenvalues();  // ascending
    EXPECT_NEAR(lambda[3] / scale, 1.0, 1e-9);
    EXPECT_NEAR(lambda[2] / scale, 1e-2, 1e-9);
    EXPECT_NEAR(lambda[0] / scale, kCovarianceFloor, 1e-3 * kCovarianceFloor);
    EXPECT_NEAR(lambda[1] / scale, kCovarianceFloor, 1e-3 * kCovarianceFloor);
  }
  // All non-positive: floored at DBL_MIN, still factorizable.
  Cov4 neg = -Cov4::Identity();
  ASSERT_TRUE(RepairCovariance(&neg));
  EXPECT_EQ(Eigen::LLT<Cov4>(neg).info(), Eigen::Success);
  EXPECT_GT(neg.diagonal().minCoeff(), 0.0);
}

TEST(EkfConsistency, AneesIsFourAtTheDefaultReflectionPower) {
  // For a consistent filter NEES ~ chi^2 with 4 degrees of freedom (four
  // states), mean 4. Band 4 +/- 0.25 (the issue's). The Monte Carlo standard
  // error of the average (from the spread of the 500 per-run means) is
  // asserted to be < 0.25 / 3, so the band is at least 3 standard errors wide
  // and a filter whose ANEES really is 4 passes; a linearization or gain error
  // that mis-scales the covariance by 10 % moves the ANEES by ~0.4 and fails.
  // An independent model of the contract gives 4.17 (EKF) and 3.94 (IEKF).
  const RunStats ekf = Simulate(Config("ekf", 1e-6), kRuns, kSeed);
  const RunStats iekf = Simulate(Config("iekf", 1e-6), kRuns, kSeed);
  Print("EKF  |xi|^2=1e-6", ekf);
  Print("IEKF |xi|^2=1e-6", iekf);
  EXPECT_NEAR(ekf.anees, 4.0, 0.25);
  EXPECT_NEAR(iekf.anees, 4.0, 0.25);
  EXPECT_LT(ekf.anees_se, 0.25 / 3);
  EXPECT_LT(iekf.anees_se, 0.25 / 3);
  EXPECT_TRUE(ekf.always_spd && iekf.always_spd);
}

TEST(EkfConsistency, AtUnitReflectionPowerOnlyTheIekfIsConsistentAndEfficient) {
  // |xi|^2 = 1: the range noise is sigma = d^2 / sqrt(kappa) ~ 1e-4 m at
  // d = 61 m, far below the prediction error (~1.5 m), so the EKF's
  // linearization error (~|u - u_pred|^2 / (2 d) ~ 1e-2 m, 100 sigma) makes it
  // overconfident (ANEES >> 4; an independent model gives ~2e5), while the IEKF
  // re-linearizes and stays consistent (4 +/- 0.25, the independent model 3.94).
  // Efficiency: the measurement information E^T R^-1 E ~ 1e8 m^-2 swamps the
  // prior (M^-1 ~ 0.5 m^-2), so the Bayesian bound on the posterior position
  // error is the CRB of this slot's measurement alone (the prior changes it by
  // a relative 1e-8). The right comparison is therefore the position RMSE^2
  // over all runs and slots against the mean of CRB(u_true; q1, q2) over the
  // same runs and slots: sqrt(RMSE^2 / mean CRB) within 10 % of 1 (its Monte
  // Carlo error with 14500 two-dimensional errors is ~0.6 %).
  const RunStats ekf = Simulate(Config("ekf", 1.0), kRuns, kSeed);
  const RunStats iekf = Simulate(Config("iekf", 1.0), kRuns, kSeed);
  Print("EKF  |xi|^2=1", ekf);
  Print("IEKF |xi|^2=1", iekf);
  EXPECT_GT(ekf.anees, 100.0);
  EXPECT_NEAR(iekf.anees, 4.0, 0.25);
  EXPECT_LT(iekf.anees_se, 0.25 / 3);
  const double ratio = std::sqrt(iekf.rmse2_m2 / iekf.mean_crb_m2);
  EXPECT_NEAR(ratio, 1.0, 0.1) << "IEKF RMSE / sqrt(CRB)";
  // The filter's own posterior spread agrees with the bound as well.
  EXPECT_NEAR(std::sqrt(iekf.mean_post_trace_m2 / iekf.mean_crb_m2), 1.0, 0.1);
  // And the EKF is far from efficient.
  EXPECT_GT(std::sqrt(ekf.rmse2_m2 / ekf.mean_crb_m2), 10.0);
}

}  // namespace
}  // namespace bisac
