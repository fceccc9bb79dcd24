// Geometry of the bi-static system (SPEC section 2): horizontal 2-D positions,
// altitudes entering only through the slant range d_m = sqrt(|q_m - u|^2 + H_m^2).
#ifndef BISAC_CORE_GEOMETRY_H_
#define BISAC_CORE_GEOMETRY_H_

#include <algorithm>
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

// Intersections of the circles (c0, r0) and (c1, r1), written to out[0..1];
// returns how many (0 or 2; concentric circles: 0).
inline int CircleIntersections(const Vec2& c0, double r0, const Vec2& c1, double r1, Vec2* out) {
  const Vec2 d = c1 - c0;
  const double dist = d.norm();
  if (!(dist > 0.0) || dist > r0 + r1 || dist < std::abs(r0 - r1)) return 0;
  const double a = (r0 * r0 - r1 * r1 + dist * dist) / (2.0 * dist);
  const double h = std::sqrt(std::max(r0 * r0 - a * a, 0.0));
  const Vec2 e = d / dist;
  const Vec2 mid = c0 + a * e;
  const Vec2 perp(-e.y(), e.x());
  out[0] = mid + h * perp;
  out[1] = mid - h * perp;
  return 2;
}

}  // namespace bisac

#endif  // BISAC_CORE_GEOMETRY_H_
