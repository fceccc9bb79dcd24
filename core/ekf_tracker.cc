// Tracker `ekf`: the letter's extended Kalman filter update, eq. 13-15.
#include "core/ekf_tracker.h"

#include <Eigen/LU>

#include "core/builtin_trackers.h"

namespace bisac {

Belief GaussNewtonUpdate(const Belief& prediction, const Meas& y_m, const UavPair& q,
                         const MeasurementModel& model, const GaussNewtonOptions& options,
                         TrackerSummary* summary) {
  const State& x_pred = prediction.mean;
  const Cov4& m_pred = prediction.cov;
  // R at the predicted state (SPEC section 2).
  const Eigen::Matrix2d r = model.NoiseCov_m2(x_pred, q);

  State x_i = x_pred;
  Eigen::Matrix<double, 4, 2> k = Eigen::Matrix<double, 4, 2>::Zero();
  MeasJacobian e = MeasJacobian::Zero();
  int iterations = 0;
  double step = 0.0;
  Meas innovation0 = Meas::Zero();
  Eigen::Matrix2d s0 = Eigen::Matrix2d::Zero();
  for (int i = 0; i < options.max_iterations; ++i) {
    const Meas y_hat = model.Predict_m(x_i, q, &e);  // eq. 10 (x c)
    Eigen::Matrix2d s = e * m_pred * e.transpose() + r;
    FloorInnovationCovariance(&s);
    k = m_pred * e.transpose() * s.inverse();                // eq. 13
    // Gauss-Newton iterate; for i = 0 (x_i = x_pred) this is eq. 14.
    const Meas innovation = y_m - y_hat - e * (x_pred - x_i);
    if (i == 0) {
      innovation0 = innovation;
      s0 = s;
    }
    const State x_next = x_pred + k * innovation;
    step = (x_next - x_i).norm();
    x_i = x_next;
    ++iterations;
    if (step < options.step_tol_m) break;
  }
  // The covariance uses the linearization that produced the final iterate.
  // eq. 15 in Joseph form.
  const Cov4 i_ke = Cov4::Identity() - k * e;
  Belief b;
  b.mean = x_i;
  b.cov = i_ke * m_pred * i_ke.transpose() + k * r * k.transpose();
  b.cov = 0.5 * (b.cov + b.cov.transpose()).eval();
  const bool repaired = RepairCovariance(&b.cov);
  if (summary != nullptr) {
    summary->covariance_repaired = repaired;
    summary->iterations = iterations;
    summary->last_step_m = step;
    summary->innovation_m = innovation0;
    summary->innovation_cov_m2 = s0;
  }
  return b;
}

namespace {

class EkfTracker final : public Tracker {
 public:
  explicit EkfTracker(const Scenario& s) { options_.step_tol_m = s.iekf_step_tol_m; }
  Belief Update(const Belief& prediction, const Meas& y_m, const UavPair& q,
                const MeasurementModel& model, TrackerSummary* summary) const override {
    return GaussNewtonUpdate(prediction, y_m, q, model, options_, summary);
  }

 private:
  GaussNewtonOptions options_;  // one linearization: eq. 13-15
};

}  // namespace

std::unique_ptr<Tracker> MakeEkfTracker(const Scenario& s) {
  return std::make_unique<EkfTracker>(s);
}

}  // namespace bisac
