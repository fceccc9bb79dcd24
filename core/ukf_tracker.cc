// Tracker `ukf`: see core/ukf_tracker.h for the equations (SPEC section 2).
#include "core/ukf_tracker.h"

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "core/builtin_trackers.h"

namespace bisac {

SigmaPoints MakeSigmaPoints(const Belief& belief, const UkfOptions& options) {
  constexpr int n = kUkfStateDim;
  const double lambda = options.alpha * options.alpha * (n + options.kappa) - n;
  const double scale = n + lambda;  // alpha^2 (n + kappa) > 0 for valid options
  SigmaPoints sp;
  Cov4 m = belief.cov;
  Eigen::LLT<Cov4> llt(scale * m);
  if (llt.info() != Eigen::Success) {  // not numerically PD: the EKF's repair first
    sp.repaired = RepairCovariance(&m);
    llt.compute(scale * m);
  }
  const Cov4 l = llt.matrixL();
  sp.points[0] = belief.mean;
  for (int i = 0; i < n; ++i) {
    sp.points[1 + i] = belief.mean + l.col(i);
    sp.points[1 + n + i] = belief.mean - l.col(i);
  }
  sp.wm[0] = lambda / scale;
  sp.wc[0] = sp.wm[0] + 1.0 - options.alpha * options.alpha + options.beta;
  for (int i = 1; i < kUkfPoints; ++i) sp.wm[i] = sp.wc[i] = 0.5 / scale;
  return sp;
}

UnscentedMeasurement UnscentedTransform(const SigmaPoints& sigma, const State& mean,
                                        const UavPair& q, const MeasurementModel& model) {
  std::array<Meas, kUkfPoints> y;
  UnscentedMeasurement u;
  for (int i = 0; i < kUkfPoints; ++i) {
    y[i] = model.Predict_m(sigma.points[i], q);
    u.y_hat_m += sigma.wm[i] * y[i];
  }
  for (int i = 0; i < kUkfPoints; ++i) {
    const Meas dy = y[i] - u.y_hat_m;
    u.cov_m2 += sigma.wc[i] * dy * dy.transpose();
    u.cross_m2 += sigma.wc[i] * (sigma.points[i] - mean) * dy.transpose();
  }
  return u;
}

namespace {

class UkfTracker final : public Tracker {
 public:
  explicit UkfTracker(const Scenario& s) {
    options_.alpha = s.ukf_alpha;
    options_.beta = s.ukf_beta;
    options_.kappa = s.ukf_kappa;
  }

  Belief Update(const Belief& prediction, const Meas& y_m, const UavPair& q,
                const MeasurementModel& model, TrackerSummary* summary) const override {
    const SigmaPoints sigma = MakeSigmaPoints(prediction, options_);
    const UnscentedMeasurement u = UnscentedTransform(sigma, prediction.mean, q, model);
    // R at the predicted state, as for the EKF (SPEC section 2).
    Eigen::Matrix2d s = u.cov_m2 + model.NoiseCov_m2(prediction.mean, q);
    FloorInnovationCovariance(&s);
    const Eigen::Matrix<double, 4, 2> k = u.cross_m2 * s.inverse();
    const Meas innovation = y_m - u.y_hat_m;
    Belief b;
    b.mean = prediction.mean + k * innovation;
    b.cov = prediction.cov - k * s * k.transpose();
    b.cov = 0.5 * (b.cov + b.cov.transpose()).eval();
    const bool repaired = RepairCovariance(&b.cov);
    if (summary != nullptr) {
      summary->covariance_repaired = repaired || sigma.repaired;
      summary->iterations = 1;
      summary->last_step_m = 0.0;
      summary->innovation_m = innovation;
      summary->innovation_cov_m2 = s;
    }
    return b;
  }

 private:
  UkfOptions options_;
};

}  // namespace

std::unique_ptr<Tracker> MakeUkfTracker(const Scenario& s) {
  return std::make_unique<UkfTracker>(s);
}

}  // namespace bisac
