// Tracker `ukf` (SPEC section 2, "Trackers are components"; beyond the
// letter): the unscented Kalman filter's measurement update on the predicted
// belief. The CV prediction is linear, so the predict step is eq. 11-12
// exactly (Ekf::Predict); only the update differs from the EKF's.
//
// Scaled sigma points (n = 4): chi_0 = x, chi_{i} = x + col_i, chi_{n+i} =
// x - col_i with col_i the columns of the Cholesky factor L of
// (n + lambda) M[n|n-1] (L L^T = (n + lambda) M), lambda = alpha^2 (n + kappa) - n;
// weights W0m = lambda / (n + lambda), W0c = W0m + 1 - alpha^2 + beta,
// Wi = 1 / (2 (n + lambda)). Then
//   y_hat = sum Wm e(chi),  S = sum Wc (e(chi) - y_hat)(...)^T + R,
//   C = sum Wc (chi - x)(e(chi) - y_hat)^T,  K = C S^-1,
//   x[n] = x + K (y - y_hat),  M[n] = M - K S K^T, symmetrized,
// with R at the predicted state and the EKF's repairs (FloorInnovationCovariance
// on S, RepairCovariance on M[n]).
#ifndef BISAC_CORE_UKF_TRACKER_H_
#define BISAC_CORE_UKF_TRACKER_H_

#include <array>

#include "core/tracker.h"

namespace bisac {

struct UkfOptions {
  double alpha = 1.0;  // spread of the points, > 0 (scenario field ukf_alpha)
  double beta = 2.0;   // prior-knowledge term of W0c; 2 is optimal for a Gaussian (ukf_beta)
  double kappa = 0.0;  // secondary scaling, > -n (ukf_kappa)
};

inline constexpr int kUkfStateDim = 4;
inline constexpr int kUkfPoints = 2 * kUkfStateDim + 1;

struct SigmaPoints {
  std::array<State, kUkfPoints> points;
  std::array<double, kUkfPoints> wm;  // mean weights
  std::array<double, kUkfPoints> wc;  // covariance weights
  bool repaired = false;  // the prior's M needed RepairCovariance for its Cholesky factor
};

// The 2n + 1 scaled sigma points of the belief.
SigmaPoints MakeSigmaPoints(const Belief& belief, const UkfOptions& options);

// The unscented transform of the measurement: y_hat = sum Wm e(chi) and
// S_e = sum Wc (e(chi) - y_hat)(...)^T (S without R), C the cross covariance.
struct UnscentedMeasurement {
  Meas y_hat_m = Meas::Zero();
  Eigen::Matrix2d cov_m2 = Eigen::Matrix2d::Zero();
  Eigen::Matrix<double, 4, 2> cross_m2 = Eigen::Matrix<double, 4, 2>::Zero();
};
UnscentedMeasurement UnscentedTransform(const SigmaPoints& sigma, const State& mean,
                                        const UavPair& q, const MeasurementModel& model);

}  // namespace bisac

#endif  // BISAC_CORE_UKF_TRACKER_H_
