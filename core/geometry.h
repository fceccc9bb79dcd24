// Geometry of the bi-static system (SPEC section 2): horizontal 2-D positions,
// altitudes entering only through the slant range d_m = sqrt(|q_m - u|^2 + H_m^2).
#ifndef BISAC_CORE_GEOMETRY_H_
#define BISAC_CORE_GEOMETRY_H_

#include <cmath>

#include <Eigen/Core>

namespace bisac {

using Vec2 = Eigen::Vector2d;    // horizontal position [m] or velocity [m/s]
using State = Eigen::Vector4d;   // x = (x, y, vx, vy) [m, m, m/s, m/s], eq. 8
using Cov4 = Eigen::Matrix4d;    // state covariance
using Mat2 = Eigen::Matrix2d;

// Slant range d = sqrt(|q - u|^2 + H^2) [m] from a UAV at horizontal q and
// altitude H to the ground target at u (SPEC section 2).
inline double SlantRange(const Vec2& q, const Vec2& u, double altitude_m) {
  return std::sqrt((q - u).squaredNorm() + altitude_m * altitude_m);
}

// The target position u = (x, y) of a state.
inline Vec2 PositionOf(const State& x) { return x.head<2>(); }

}  // namespace bisac

#endif  // BISAC_CORE_GEOMETRY_H_
