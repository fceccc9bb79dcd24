// Eigenvalue floors of the tracker's covariances (chosen; issue 6): the
// innovation covariance S of core/ekf.cc's update, and RepairCovariance
// (declared in core/ekf.h) for M. A unit of its own because Eigen's
// SelfAdjointEigenSolver, instantiated for 2 x 2 and 4 x 4, is most of the
// tracker's compile cost (issue 11, item 5).
#ifndef BISAC_CORE_COVARIANCE_FLOOR_H_
#define BISAC_CORE_COVARIANCE_FLOOR_H_

#include <Eigen/Core>

namespace bisac {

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
