// What a tracker's update sees of the measurement (SPEC section 2, "Trackers
// are components"): the predicted measurement e(x) [m] with its Jacobian, and
// the noise covariance R [m^2]. The episode hands every tracker
// RangeMeasurementModel (the delay measurement of eq. 8 in range units); a
// test can hand it another one, e.g. a measurement linear in the state.
#ifndef BISAC_CORE_MEASUREMENT_MODEL_H_
#define BISAC_CORE_MEASUREMENT_MODEL_H_

#include <Eigen/Core>

#include "core/geometry.h"
#include "core/measurement.h"

namespace bisac {

class MeasurementModel {
 public:
  virtual ~MeasurementModel() = default;
  // e(x) [m] for the slot's UAV positions q; with J_y_x, its Jacobian de/dx.
  virtual Meas Predict_m(const State& x, const UavPair& q,
                         MeasJacobian* J_y_x = nullptr) const = 0;
  // R [m^2] when the target is at x (the trackers evaluate it at x[n|n-1]).
  virtual Eigen::Matrix2d NoiseCov_m2(const State& x, const UavPair& q) const = 0;
};

// eq. 8 and 10 scaled by c: e(x) = (d1, d2) [m], R = diag(d_m^4 / kappa).
class RangeMeasurementModel final : public MeasurementModel {
 public:
  explicit RangeMeasurementModel(const DelayMeasurement& delay) : delay_(delay) {}
  Meas Predict_m(const State& x, const UavPair& q, MeasJacobian* J_y_x) const override {
    return delay_.Ranges_m(x, q, J_y_x);
  }
  Eigen::Matrix2d NoiseCov_m2(const State& x, const UavPair& q) const override {
    return delay_.RangeCov_m2(PositionOf(x), q);
  }

 private:
  DelayMeasurement delay_;
};

}  // namespace bisac

#endif  // BISAC_CORE_MEASUREMENT_MODEL_H_
