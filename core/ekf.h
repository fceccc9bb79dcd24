// The target filter of an episode (SPEC section 2; the letter's eq. 11-15):
// the CV prediction (eq. 11-12), the same for every tracker, and the
// measurement update of the tracker the scenario names (`tracker`, a name in
// core/tracker_registry.h: ekf, iekf, ukf or a user's).
//
// The filter runs in range units (y = c tau [m]); this is the letter's filter
// with the measurement equation multiplied by c (SPEC section 2 allows it).
#ifndef BISAC_CORE_EKF_H_
#define BISAC_CORE_EKF_H_

#include <memory>

#include "core/covariance_floor.h"
#include "core/geometry.h"
#include "core/measurement.h"
#include "core/measurement_model.h"
#include "core/motion.h"
#include "core/scenario.h"
#include "core/tracker.h"

namespace bisac {

class Ekf {
 public:
  // The tracker registered as s.tracker; throws std::invalid_argument for a
  // name that is not registered (the scenario parser checks names first).
  explicit Ekf(const Scenario& s);
  // A tracker not in the registry (a test's, or bisac.tracker_update's).
  Ekf(const Scenario& s, std::shared_ptr<const Tracker> tracker);

  // eq. 11-12: x[n|n-1] = G x[n-1], M[n|n-1] = G M[n-1] G^T + Q.
  Belief Predict(const Belief& posterior) const;

  // The tracker's update with the range measurement y_m = c tau [m] at the
  // slot's UAV positions q, through measurement_model(). For ekf: eq. 13-15
  // with the covariance in Joseph form, E and R at the predicted state.
  Belief Update(const Belief& prediction, const Meas& y_m, const UavPair& q,
                TrackerSummary* summary = nullptr) const {
    return tracker_->Update(prediction, y_m, q, model_, summary);
  }

  const MotionModel& motion() const { return motion_; }
  const DelayMeasurement& measurement() const { return measurement_; }
  const MeasurementModel& measurement_model() const { return model_; }
  const Tracker& tracker() const { return *tracker_; }

 private:
  MotionModel motion_;
  DelayMeasurement measurement_;
  RangeMeasurementModel model_;
  std::shared_ptr<const Tracker> tracker_;
};

// Normalized estimation error squared (x - x_hat)^T M^-1 (x - x_hat), by a
// Cholesky factor of M; NaN if M is not numerically positive definite (the
// filter's RepairCovariance keeps its own covariances so).
double Nees(const State& truth, const Belief& belief);

}  // namespace bisac

#endif  // BISAC_CORE_EKF_H_
