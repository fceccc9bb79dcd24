// Tests of the unscented Kalman filter's update (core/ukf_tracker.h; SPEC
// section 2, "Trackers are components") against independent references:
// the Kalman filter for a measurement linear in the state, the prior's own
// moments for the sigma points, a seeded Monte Carlo propagation through e(.)
// for the predicted measurement, and the chi-square law of the NEES over
// seeded closed-loop runs.
#include "core/ukf_tracker.h"

#include <cmath>
#include <cstdint>
#include <memory>
#include <iostream>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "core/ekf.h"
#include "core/measurement_model.h"
#include "core/random.h"
#include "core/scenario.h"
#include "core/tracker_registry.h"

namespace bisac {
namespace {

using Mat4 = Eigen::Matrix4d;
using Mat24 = Eigen::Matrix<double, 2, 4>;

// e(x) = A x + b with a fixed R: the case where the Kalman filter is exact.
class LinearModel final : public MeasurementModel {
 public:
  LinearModel(const Mat24& a, const Meas& b, const Eigen::Matrix2d& r) : a_(a), b_(b), r_(r) {}
  Meas Predict_m(const State& x, const UavPair&, MeasJacobian* J_y_x) const override {
    if (J_y_x != nullptr) *J_y_x = a_;
    return a_ * x + b_;
  }
  Eigen::Matrix2d NoiseCov_m2(const State&, const UavPair&) const override { return r_; }

 private:
  Mat24 a_;
  Meas b_;
  Eigen::Matrix2d r_;
};

// A full (correlated) prior: M = B B^T + diag, written out.
Belief CorrelatedPrior() {
  Mat4 b;
  b << 1.2, 0.0, 0.0, 0.0,  //
      0.4, 0.9, 0.0, 0.0,   //
      0.3, -0.2, 0.7, 0.0,  //
      -0.1, 0.25, 0.15, 0.6;
  return {State(103.5, 97.0, 7.1, -2.3), b * b.transpose() + 0.05 * Mat4::Identity()};
}

std::unique_ptr<Tracker> Ukf(double alpha, double beta, double kappa) {
  Scenario s;
  s.tracker = "ukf";
  s.ukf_alpha = alpha;
  s.ukf_beta = beta;
  s.ukf_kappa = kappa;
  std::string why;
  EXPECT_TRUE(s.IsValid(&why)) << why;
  return CreateTracker("ukf", s, &why);
}

struct UkfParams {
  double alpha, beta, kappa;
};
// Small alpha loses digits: W0m = 1 - 1/alpha^2 (kappa = 0), so the sums
// cancel ~ eps |y| / alpha^2 (1e-10 m at alpha = 0.01, |y| ~ 100 m); the
// 1e-12 comparisons use alpha >= 0.5.
const UkfParams kParams[] = {{1.0, 2.0, 0.0}, {0.5, 2.0, 1.0}, {1.7, -1.0, -2.5}};

TEST(UkfUpdate, LinearMeasurementEqualsTheKalmanFilter) {
  // For e(x) = A x + b the unscented transform is exact (its mean and
  // covariance weights reproduce the prior's first two moments), so the update
  // is the Kalman filter's: S = A M A^T + R, K = M A^T S^-1,
  // x = x_pred + K (y - A x_pred - b), M = (I - K A) M, for any alpha, beta, kappa.
  Mat24 a;
  a << 0.8, -0.6, 0.1, 0.0,  //
      0.3, 0.95, 0.0, -0.2;
  const Meas b(40.0, -12.0);
  Eigen::Matrix2d r;
  r << 0.09, 0.02, 0.02, 0.04;
  const LinearModel model(a, b, r);
  const Belief prior = CorrelatedPrior();
  const Meas y(a * prior.mean + b + Meas(0.7, -1.1));
  const Eigen::Matrix2d s = a * prior.cov * a.transpose() + r;
  const Eigen::Matrix<double, 4, 2> k = prior.cov * a.transpose() * s.inverse();
  const State x_kf = prior.mean + k * (y - a * prior.mean - b);
  const Mat4 m_kf = (Mat4::Identity() - k * a) * prior.cov;
  for (const UkfParams& p : kParams) {
    const std::unique_ptr<Tracker> ukf = Ukf(p.alpha, p.beta, p.kappa);
    TrackerSummary summary;
    const Belief post = ukf->Update(prior, y, UavPair{}, model, &summary);
    const std::string at = "alpha " + std::to_string(p.alpha) + " kappa " + std::to_string(p.kappa);
    EXPECT_LT((post.mean - x_kf).cwiseAbs().maxCoeff(), 1e-12) << at;
    EXPECT_LT((post.cov - m_kf).cwiseAbs().maxCoeff(), 1e-12) << at;
    EXPECT_LT((summary.innovation_cov_m2 - s).cwiseAbs().maxCoeff(), 1e-12) << at;
    EXPECT_LT((summary.innovation_m - (y - a * prior.mean - b)).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_EQ(summary.iterations, 1);
    EXPECT_FALSE(summary.covariance_repaired);
    EXPECT_TRUE(post.cov == post.cov.transpose()) << "symmetrized";
  }
}

TEST(UkfSigmaPoints, ReproduceThePriorsMeanAndCovariance) {
  // sum Wm chi = x, sum Wc (chi - x)(chi - x)^T = M; the weights are the
  // contract's: lambda = alpha^2 (n + kappa) - n, W0m = lambda / (n + lambda),
  // W0c = W0m + 1 - alpha^2 + beta, Wi = 1 / (2 (n + lambda)). By hand for
  // alpha = 1, beta = 2, kappa = 0: lambda = 0, W0m = 0, W0c = 2, Wi = 1/8; for
  // alpha = 0.5, beta = 2, kappa = 1: lambda = -2.75, W0m = -2.2, W0c = 0.55, Wi = 0.4.
  const Belief prior = CorrelatedPrior();
  for (const UkfParams& p : kParams) {
    UkfOptions o;
    o.alpha = p.alpha;
    o.beta = p.beta;
    o.kappa = p.kappa;
    const SigmaPoints sp = MakeSigmaPoints(prior, o);
    State mean = State::Zero();
    Mat4 cov = Mat4::Zero();
    double wsum = 0.0;
    for (int i = 0; i < kUkfPoints; ++i) {
      mean += sp.wm[i] * sp.points[i];
      wsum += sp.wm[i];
    }
    for (int i = 0; i < kUkfPoints; ++i) {
      cov += sp.wc[i] * (sp.points[i] - prior.mean) * (sp.points[i] - prior.mean).transpose();
    }
    EXPECT_NEAR(wsum, 1.0, 1e-12);
    EXPECT_LT((mean - prior.mean).cwiseAbs().maxCoeff(), 1e-12 * 103.5);
    EXPECT_LT((cov - prior.cov).cwiseAbs().maxCoeff(), 1e-12) << "alpha " << p.alpha;
    EXPECT_TRUE(sp.points[0] == prior.mean);
    EXPECT_FALSE(sp.repaired);
  }
  UkfOptions o;  // defaults 1, 2, 0
  SigmaPoints sp = MakeSigmaPoints(prior, o);
  EXPECT_EQ(sp.wm[0], 0.0);
  EXPECT_EQ(sp.wc[0], 2.0);
  EXPECT_EQ(sp.wm[5], 0.125);
  o.alpha = 0.5;
  o.kappa = 1.0;
  sp = MakeSigmaPoints(prior, o);
  EXPECT_NEAR(sp.wm[0], -2.2, 1e-15);
  EXPECT_NEAR(sp.wc[0], 0.55, 1e-15);
  EXPECT_NEAR(sp.wc[8], 0.4, 1e-15);
}

// The Monte Carlo moments of e(x), x ~ N(mean, cov), with their standard
// errors: of the mean, sd / sqrt(N); of a covariance entry, the sample sd of
// (y_a - ybar_a)(y_b - ybar_b) over sqrt(N).
struct MonteCarloMoments {
  Meas mean = Meas::Zero(), mean_se = Meas::Zero();
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero(), cov_se = Eigen::Matrix2d::Zero();
};

MonteCarloMoments PropagateMonteCarlo(const Belief& prior, const UavPair& q,
                                      const MeasurementModel& model, int samples,
                                      std::uint64_t seed) {
  const Mat4 l = prior.cov.llt().matrixL();
  std::vector<Meas> y(samples);
  MonteCarloMoments mc;
  for (int i = 0; i < samples; ++i) {
    const RandomStream rs(seed, static_cast<std::uint64_t>(i));
    y[i] = model.Predict_m(prior.mean + l * rs.Normals4(RandomPurpose::kProcessNoise, 1), q);
    mc.mean += y[i] / samples;
  }
  Eigen::Matrix2d sq = Eigen::Matrix2d::Zero();
  for (int i = 0; i < samples; ++i) {
    const Meas d = y[i] - mc.mean;
    const Eigen::Matrix2d p = d * d.transpose();
    mc.cov += p / (samples - 1.0);
    sq += p.cwiseProduct(p) / samples;
  }
  mc.mean_se = (mc.cov.diagonal() / samples).cwiseSqrt();
  mc.cov_se = ((sq - mc.cov.cwiseProduct(mc.cov)) / samples).cwiseSqrt();
  return mc;
}

TEST(UkfTransform, PredictedMeasurementAgreesWithMonteCarloThroughTheRanges) {
  // The unscented transform's y_hat and S - R against 1e5 seeded samples of
  // e(x) = (d1, d2) [m], x ~ N(x_pred, M[n|n-1]), within 3 standard errors.
  // Priors small against the ranges, so that the transform's own error (its
  // neglected 4th- and higher-order terms of d(u), ~ sigma^4 / d^3 in the mean,
  // ~ sigma^4 / d^2 in the covariance) is below the Monte Carlo noise. Error
  // budget, the transform against 80 x 80-point Gauss-Hermite quadrature of
  // the exact moments (a separate script), in units of the 1e5-sample SE:
  //  (a) sigma = 1 m, both UAVs 35 m away at right angles (d = 61 m):
  //      mean error 3e-7 m = 2e-4 SE, covariance error 4.1e-4 m^2 = 0.28 SE;
  //      the linearized mean e(x_pred) is off by 0.0137 m = 7.5 SE, so the
  //      test tells the transform from the EKF's linearization.
  //  (b) the paper's slot-2 prediction (position variance 2.125 m^2, q1 =
  //      (140, 100), q2 = (120, 200), d = 62 m and 110 m): mean error 1.3e-6 m
  //      = 5e-4 SE, covariance error <= 1.8e-3 m^2 = 0.53 SE; e(x_pred) off by
  //      0.028 m = 10 SE.
  // So a correct transform passes unless the Monte Carlo noise itself exceeds
  // 2.47 SE (the seed is fixed: the outcome is deterministic).
  const Scenario s;
  const RangeMeasurementModel model{DelayMeasurement(s)};
  struct Case {
    const char* name;
    Belief prior;
    UavPair q;
  };
  Mat4 m_paper;
  m_paper << 2.125, 0, 0.25, 0,  //
      0, 2.125, 0, 0.25,         //
      0.25, 0, 1.0, 0,           //
      0, 0.25, 0, 1.0;
  const double v = 10.0 * std::cos(M_PI / 4);
  const Case cases[] = {
      {"sigma 1 m at 35 m", {State(100.0, 100.0, 7.0, 7.0), Mat4::Identity()},
       {Vec2(135.0, 100.0), Vec2(100.0, 135.0)}},
      {"paper slot 2", {State(100.0 + 0.5 * v, 100.0 + 0.5 * v, v, v), m_paper},
       {Vec2(140.0, 100.0), Vec2(120.0, 200.0)}},
  };
  for (const Case& c : cases) {
    const SigmaPoints sp = MakeSigmaPoints(c.prior, UkfOptions{});
    const UnscentedMeasurement ut = UnscentedTransform(sp, c.prior.mean, c.q, model);
    const MonteCarloMoments mc = PropagateMonteCarlo(c.prior, c.q, model, 100000, 7);
    for (int a = 0; a < 2; ++a) {
      EXPECT_LT(std::abs(ut.y_hat_m[a] - mc.mean[a]), 3.0 * mc.mean_se[a])
          << c.name << " mean " << a << ": UT " << ut.y_hat_m[a] << " MC " << mc.mean[a];
      for (int b = a; b < 2; ++b) {
        EXPECT_LT(std::abs(ut.cov_m2(a, b) - mc.cov(a, b)), 3.0 * mc.cov_se(a, b))
            << c.name << " cov " << a << b << ": UT " << ut.cov_m2(a, b) << " MC " << mc.cov(a, b)
            << " SE " << mc.cov_se(a, b);
      }
    }
  }
}

// Closed loop with both UAVs held 35 m from the prediction at right angles
// each slot (d = 61 m), `runs` seeded runs; the mean NEES at each of `slots`.
std::vector<double> MeanNeesAtSlots(const Scenario& s, int runs, const std::vector<int>& slots) {
  const Ekf filter(s);
  const MotionModel& motion = filter.motion();
  const DelayMeasurement& meas = filter.measurement();
  std::vector<double> sum(slots.size(), 0.0);
  for (int run = 0; run < runs; ++run) {
    const RandomStream rs(20240916, static_cast<std::uint64_t>(run));
    State x = motion.InitialState();
    // x_hat[1] ~ N(x[1], M[1]) (slot 1's process-noise draw, unused by the
    // truth), so the belief is consistent from the start; the scenario's own
    // start x_hat[1] = x[1] makes the first slots' NEES small, for any tracker.
    const Cov4 m1 = motion.InitialCov();
    Belief b{x + Cov4(m1.llt().matrixL()) * rs.Normals4(RandomPurpose::kProcessNoise, 1), m1};
    for (int n = 2; n <= s.num_slots; ++n) {
      x = motion.Propagate(x, rs.Normals4(RandomPurpose::kProcessNoise, n));
      const Belief pred = filter.Predict(b);
      const Vec2 u_pred = pred.mean.head<2>();
      const UavPair q{u_pred + Vec2(35.0, 0.0), u_pred + Vec2(0.0, 35.0)};
      const Eigen::Matrix2d r_true = meas.RangeCov_m2(PositionOf(x), q);
      const Eigen::Vector4d z = rs.Normals4(RandomPurpose::kMeasurementNoise, n);
      const Meas y = meas.Ranges_m(x, q) + r_true.diagonal().cwiseSqrt().cwiseProduct(z.head<2>());
      b = filter.Update(pred, y, q);
      for (std::size_t k = 0; k < slots.size(); ++k) {
        if (n == slots[k]) sum[k] += Nees(x, b) / runs;
      }
    }
  }
  return sum;
}

TEST(UkfConsistency, NeesPassesAChiSquareTestOnAFixedSeed) {
  // 500 seeded runs; at a fixed slot the runs are independent, so for a
  // consistent filter the sum of their NEES is chi-square(4 x 500) =
  // chi-square(2000): its two-sided 99 % interval is [1840.85, 2166.66]
  // (scipy.stats.chi2.ppf(0.005 / 0.995, 2000); the normal approximation
  // 2000 -+ 2.576 sqrt(4000) gives [1837, 2163]), i.e. [3.682, 4.333] for the
  // mean NEES. Tested at slots 5, 15 and 30 (three tests at 1 %: a consistent
  // filter fails one with probability < 3 %; the seed is fixed). A covariance
  // 15 % too small or too large moves the mean NEES by ~0.6 and fails.
  //
  // At |xi|^2 = 1e-8 the range noise (sigma = d^2 / sqrt(kappa) = 0.84 m at
  // d = 61 m) is of the order of the 1.4 m prediction error, and the
  // unscented transform's own error in S (its sigma points at +-2 sigma give
  // a 4th moment of 4 sigma^4 where the Gaussian's is 3 sigma^4: an excess of
  // ~1e-3 m^2, docs/trackers.md) is 0.2 % of R. At the default |xi|^2 = 1e-6
  // (sigma = 0.084 m) that excess is ~15 % of R, and the UKF is
  // underconfident: mean NEES 3.62-3.67 here, ANEES 3.58-3.86 in
  // results/consistency; that is the filter as specified, measured, not a
  // test to pass (printed below for the record).
  Scenario s;
  s.tracker = "ukf";
  s.reflection_power = 1e-8;
  constexpr int kRuns = 500;
  const std::vector<int> slots = {5, 15, 30};
  const std::vector<double> mean = MeanNeesAtSlots(s, kRuns, slots);
  const double lo = 1840.85 / kRuns, hi = 2166.66 / kRuns;
  for (std::size_t k = 0; k < slots.size(); ++k) {
    EXPECT_GT(mean[k], lo) << "slot " << slots[k];
    EXPECT_LT(mean[k], hi) << "slot " << slots[k];
  }
  s.reflection_power = 1e-6;
  const std::vector<double> at_default = MeanNeesAtSlots(s, kRuns, slots);
  s.tracker = "ekf";
  const std::vector<double> ekf_default = MeanNeesAtSlots(s, kRuns, slots);
  std::cout << "mean NEES at slots 5, 15, 30: UKF |xi|^2 = 1e-8: " << mean[0] << " " << mean[1]
            << " " << mean[2] << "; UKF |xi|^2 = 1e-6: " << at_default[0] << " " << at_default[1]
            << " " << at_default[2] << "; EKF |xi|^2 = 1e-6: " << ekf_default[0] << " "
            << ekf_default[1] << " " << ekf_default[2] << "\n";
}

TEST(UkfScenario, FieldsAreValidatedWithClearErrors) {
  Scenario s;
  EXPECT_EQ(s.ukf_alpha, 1.0);
  EXPECT_EQ(s.ukf_beta, 2.0);
  EXPECT_EQ(s.ukf_kappa, 0.0);
  std::string why;
  s.ukf_alpha = 0.0;
  EXPECT_FALSE(s.IsValid(&why));
  EXPECT_EQ(why.rfind("ukf_alpha = 0: must be", 0), 0u) << why;
  s = Scenario{};
  s.ukf_kappa = -4.0;
  EXPECT_FALSE(s.IsValid(&why));
  EXPECT_NE(why.find("ukf_kappa = -4: must be a finite number in (-4, 1000]"), std::string::npos)
      << why;
  s.ukf_kappa = -3.5;
  EXPECT_TRUE(s.IsValid(&why)) << why;
  s.ukf_alpha = 1e-4;  // n + lambda = 1e-8 * 0.5 < 1e-8
  EXPECT_FALSE(s.IsValid(&why));
  EXPECT_EQ(why.rfind("ukf_kappa = -3.5: with ukf_alpha = 0.0001, n + lambda = ", 0), 0u) << why;
  s.ukf_alpha = 1.0;
  s.ukf_beta = std::nan("");
  EXPECT_FALSE(s.IsValid(&why));
  EXPECT_EQ(why.rfind("ukf_beta = nan: must be a finite number", 0), 0u) << why;
  s = Scenario{};
  s.tracker = "kalman";
  EXPECT_FALSE(s.IsValid(&why));
  EXPECT_EQ(why, "tracker = \"kalman\": must be \"ekf\", \"iekf\" or \"ukf\"");
}

}  // namespace
}  // namespace bisac
