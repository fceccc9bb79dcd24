// Eigenvalue floors of the trackers' covariances (chosen): the
// innovation covariance S of every update (core/ekf_tracker.cc,
// core/ukf_tracker.cc), and RepairCovariance for M. A unit of its own because
// Eigen's SelfAdjointEigenSolver, instantiated for 2 x 2 and 4 x 4, is most of
// the tracker's compile cost.
#ifndef BISAC_CORE_COVARIANCE_FLOOR_H_
#define BISAC_CORE_COVARIANCE_FLOOR_H_

#include <Eigen/Core>

#include "core/geometry.h"

namespace bisac {

// Numerical covariance repair (chosen). The Joseph form keeps M
// positive definite in exact arithmetic, but at the edges of the allowed
// scenario range (delay variances of 1e-30 m^2 against prior variances of
// 1e8 m^2: condition numbers beyond 1/eps) rounding can leave it indefinite,
// and the NEES negative. When a Cholesky factorization of the symmetric *m
// fails, its eigenvalues are floored at kCovarianceFloor * max(lambda_max, 0)
// (DBL_MIN if that is 0) and true is returned; otherwise *m is untouched and
// false is returned, so ordinary scenarios are not changed by a bit.
inline constexpr double kCovarianceFloor = 1e-12;
bool RepairCovariance(Cov4* m);

// The innovation covariance S = E M E^T + R of a slot whose two delay
// gradients are (nearly) parallel -- UAVs and target on one line -- is a
// rank-one matrix plus R; when R is below rounding level of that (huge SNRs
// at the edges of the allowed range), S^-1 amplifies rounding noise into a
// non-finite gain. S's eigenvalues are therefore floored at kCovarianceFloor
// * lambda_max(S) whenever it is that ill-conditioned (chosen; issue 6). A
// well-conditioned S -- every slot of the default scenario -- is untouched.
// Returns whether *s was floored.
bool FloorInnovationCovariance(Eigen::Matrix2d* s);

}  // namespace bisac

#endif  // BISAC_CORE_COVARIANCE_FLOOR_H_
