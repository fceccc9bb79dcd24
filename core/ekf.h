// Target tracker (SPEC section 2; the letter's eq. 11-15): the extended Kalman
// filter on the per-leg delay measurement, and the iterated EKF of the
// `tracker` switch, which the letter lacks.
//
// The filter runs in range units (y = c tau [m]); this is the letter's filter
// with the measurement equation multiplied by c (SPEC section 2 allows it).
#ifndef BISAC_CORE_EKF_H_
#define BISAC_CORE_EKF_H_

#include "core/geometry.h"
#include "core/measurement.h"
#include "core/motion.h"
#include "core/scenario.h"

namespace bisac {

// A Gaussian belief over the state: mean and covariance.
struct Belief {
  State mean;
  Cov4 cov;
};

struct EkfUpdateSummary {
  int iterations = 0;          // linearizations used (1 for the EKF)
  double last_step_m = 0.0;    // IEKF: norm of the last iterate change
  Meas innovation_m = Meas::Zero();   // y - e(x_pred) [m]
  Eigen::Matrix2d innovation_cov_m2 = Eigen::Matrix2d::Zero();  // E M E^T + R
  bool covariance_repaired = false;  // M[n] was not numerically PD (see RepairCovariance)
};

// Numerical covariance repair (chosen; issue 6). The Joseph form keeps M
// positive definite in exact arithmetic, but at the edges of the allowed
// scenario range (delay variances of 1e-30 m^2 against prior variances of
// 1e8 m^2: condition numbers beyond 1/eps) rounding can leave it indefinite,
// and the NEES negative. When a Cholesky factorization of the symmetric *m
// fails, its eigenvalues are floored at kCovarianceFloor * max(lambda_max, 0)
// (DBL_MIN if that is 0) and true is returned; otherwise *m is untouched and
// false is returned, so ordinary scenarios are not changed by a bit.
inline constexpr double kCovarianceFloor = 1e-12;
bool RepairCovariance(Cov4* m);

class Ekf {
 public:
  explicit Ekf(const Scenario& s);

  // eq. 11-12: x[n|n-1] = G x[n-1], M[n|n-1] = G M[n-1] G^T + Q.
  Belief Predict(const Belief& posterior) const;

  // eq. 13-15 with the covariance in Joseph form
  //   M = (I - K E) M[n|n-1] (I - K E)^T + K R K^T,
  // E and R at the predicted state and the slot's UAV positions q.
  // y_m is the range measurement c tau [m]. With tracker = iekf the update
  // re-linearizes about its iterate (Gauss-Newton on the MAP cost) up to
  // iekf_iterations times or until the step is below iekf_step_tol_m.
  Belief Update(const Belief& prediction, const Meas& y_m, const UavPair& q,
                EkfUpdateSummary* summary = nullptr) const;

  const MotionModel& motion() const { return motion_; }
  const DelayMeasurement& measurement() const { return measurement_; }

 private:
  MotionModel motion_;
  DelayMeasurement measurement_;
  Tracker tracker_;
  int iekf_iterations_;
  double iekf_step_tol_m_;
};

// Normalized estimation error squared (x - x_hat)^T M^-1 (x - x_hat), by a
// Cholesky factor of M; NaN if M is not numerically positive definite (the
// filter's RepairCovariance keeps its own covariances so).
double Nees(const State& truth, const Belief& belief);

}  // namespace bisac

#endif  // BISAC_CORE_EKF_H_
