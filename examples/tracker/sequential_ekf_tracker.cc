// The "Add your own tracker" example of docs/extending.md: an EKF that takes
// the slot's two ranges one at a time (R is diagonal, so the two legs' noises
// are independent), each a scalar Kalman update, the second linearized about
// the state the first produced. For a measurement linear in the state it is
// the Kalman filter exactly (tests/tracker_registry_test.cc checks that).
//
// One file plus the registration line at the end; link the object into the
// executable (a static library would drop it; tests/CMakeLists.txt shows both).
#include "core/tracker.h"
#include "core/tracker_registry.h"

namespace {

class SequentialEkf final : public bisac::Tracker {
 public:
  bisac::Belief Update(const bisac::Belief& prediction, const bisac::Meas& y_m,
                       const bisac::UavPair& q, const bisac::MeasurementModel& model,
                       bisac::TrackerSummary* summary) const override {
    const Eigen::Matrix2d r = model.NoiseCov_m2(prediction.mean, q);  // R at the prediction
    bisac::MeasJacobian e;
    const bisac::Meas y_pred = model.Predict_m(prediction.mean, q, &e);
    if (summary != nullptr) {  // what a joint update would report
      summary->innovation_m = y_m - y_pred;
      summary->innovation_cov_m2 = e * prediction.cov * e.transpose() + r;
    }
    bisac::Belief b = prediction;
    for (int leg = 0; leg < 2; ++leg) {
      const double y_hat = model.Predict_m(b.mean, q, &e)[leg];
      const Eigen::RowVector4d h = e.row(leg);
      const double s = h * b.cov * h.transpose() + r(leg, leg);  // scalar innovation variance
      const Eigen::Vector4d k = b.cov * h.transpose() / s;
      b.mean += k * (y_m[leg] - y_hat);
      const Eigen::Matrix4d i_kh = Eigen::Matrix4d::Identity() - k * h;  // Joseph form
      b.cov = i_kh * b.cov * i_kh.transpose() + r(leg, leg) * k * k.transpose();
      b.cov = 0.5 * (b.cov + b.cov.transpose()).eval();
    }
    const bool repaired = bisac::RepairCovariance(&b.cov);
    if (summary != nullptr) {
      summary->iterations = 2;  // two scalar linearizations
      summary->covariance_repaired = repaired;
    }
    return b;
  }
};

std::unique_ptr<bisac::Tracker> MakeSequentialEkf(const bisac::Scenario&) {
  return std::make_unique<SequentialEkf>();
}

}  // namespace

BISAC_REGISTER_TRACKER(sequential_ekf, "EKF taking the two ranges one at a time (example)",
                       MakeSequentialEkf);
