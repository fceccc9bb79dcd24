// The EKF's measurement update (eq. 13-15, Joseph form) and its iterated form
// (the IEKF of SPEC section 2), shared by ekf_tracker.cc and iekf_tracker.cc:
// the EKF is the first Gauss-Newton iterate.
#ifndef BISAC_CORE_EKF_TRACKER_H_
#define BISAC_CORE_EKF_TRACKER_H_

#include "core/tracker.h"

namespace bisac {

struct GaussNewtonOptions {
  int max_iterations = 1;      // 1: the EKF; iekf_iterations for the IEKF
  double step_tol_m = 1e-9;    // stop when |x_{i+1} - x_i| < step_tol_m [m]
};

// eq. 13-15 with the covariance in Joseph form
//   M = (I - K E) M[n|n-1] (I - K E)^T + K R K^T,
// E and R at the predicted state and the slot's UAV positions q. With
// max_iterations > 1 the update re-linearizes about its iterate (Gauss-Newton
// on the MAP cost) until the step is below step_tol_m.
Belief GaussNewtonUpdate(const Belief& prediction, const Meas& y_m, const UavPair& q,
                         const MeasurementModel& model, const GaussNewtonOptions& options,
                         TrackerSummary* summary);

}  // namespace bisac

#endif  // BISAC_CORE_EKF_TRACKER_H_
