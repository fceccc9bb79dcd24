// The tracker interface (SPEC section 2, "Trackers are components"): one
// measurement update of the predicted belief. The prediction itself is the
// CV model's, eq. 11-12, the same for every tracker (core/ekf.h, Ekf::Predict).
//
// A tracker is given the prediction x[n|n-1], M[n|n-1], the slot's range
// measurement y = c tau [m], the UAV positions q and the measurement model
// (core/measurement_model.h), and returns the posterior plus what it did. It
// is stateless and const, so one instance serves every trial of a campaign
// from any thread. Built-ins: ekf, iekf, ukf (core/tracker_registry.cc); a
// user's tracker is one file plus BISAC_REGISTER_TRACKER (docs/extending.md).
#ifndef BISAC_CORE_TRACKER_H_
#define BISAC_CORE_TRACKER_H_

#include <Eigen/Core>

#include "core/covariance_floor.h"
#include "core/geometry.h"
#include "core/measurement.h"
#include "core/measurement_model.h"

namespace bisac {

// A Gaussian belief over the state: mean and covariance.
struct Belief {
  State mean;
  Cov4 cov;
};

// What an update did.
struct TrackerSummary {
  int iterations = 0;          // linearizations used (1 for the EKF and the UKF)
  double last_step_m = 0.0;    // IEKF: norm of the last iterate change
  Meas innovation_m = Meas::Zero();   // y - y_hat [m] (EKF: y - e(x_pred))
  Eigen::Matrix2d innovation_cov_m2 = Eigen::Matrix2d::Zero();  // S (EKF: E M E^T + R)
  bool covariance_repaired = false;  // M[n] was not numerically PD (see RepairCovariance)
};
using EkfUpdateSummary = TrackerSummary;  // the name before trackers were components

class Tracker {
 public:
  virtual ~Tracker() = default;
  // The posterior x[n], M[n] from the prediction and the slot's measurement
  // y_m [m] at UAV positions q; fills *summary when it is not null.
  virtual Belief Update(const Belief& prediction, const Meas& y_m, const UavPair& q,
                        const MeasurementModel& model, TrackerSummary* summary) const = 0;
};

}  // namespace bisac

#endif  // BISAC_CORE_TRACKER_H_
