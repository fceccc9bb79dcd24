#include "core/sca_planar.h"

#include <cmath>

namespace bisac {
namespace {

// Constraint j of p as a circle (disc: |x - c| = rho) or a line (half-plane:
// a^T x = b, |a| = 1), on block 0.
struct Boundary {
  bool circle = false;
  Vec2 c = Vec2::Zero();
  double rho = 0.0;
  Vec2 a = Vec2::Zero();
  double b = 0.0;
};

Boundary BoundaryOf(const ConvexSubproblem& p, int j) {
  Boundary out;
  if (j < p.num_discs) {
    out.circle = true;
    out.c = p.discs[j].center;
    out.rho = p.discs[j].radius;
  } else {
    const ScaledHalfplane& h = p.halfplanes[j - p.num_discs];
    out.a = h.a.head<2>();
    out.b = h.b;
  }
  return out;
}

// The points on both boundaries, written to pts[0..1]; returns how many.
int Intersections(const Boundary& u, const Boundary& v, Vec2* pts) {
  if (u.circle && v.circle) return CircleIntersections(u.c, u.rho, v.c, v.rho, pts);
  if (u.circle != v.circle) {
    const Boundary& circle = u.circle ? u : v;
    const Boundary& line = u.circle ? v : u;
    const double off = line.b - line.a.dot(circle.c);  // signed distance to the line
    if (std::abs(off) > circle.rho) return 0;
    const double h = std::sqrt(circle.rho * circle.rho - off * off);
    const Vec2 foot = circle.c + off * line.a, perp(-line.a.y(), line.a.x());
    pts[0] = foot + h * perp;
    pts[1] = foot - h * perp;
    return 2;
  }
  const double det = u.a.x() * v.a.y() - u.a.y() * v.a.x();
  if (!(std::abs(det) > 1e-12)) return 0;  // parallel lines
  pts[0] = Vec2(u.b * v.a.y() - v.b * u.a.y(), u.a.x() * v.b - v.a.x() * u.b) / det;
  return 1;
}

// grad s_j at x (sca_subproblem.h: a disc's -(x - c) / rho, a line's a).
Vec2 Gradient(const Boundary& s, const Vec2& x) {
  return s.circle ? Vec2(-(x - s.c) / s.rho) : s.a;
}

}  // namespace

int PlanarCandidates(const ConvexSubproblem& p, const Vec4& x_u, KktVector* out) {
  if (p.num_vars != 2) return 0;
  const int nc = p.NumConstraints();
  const Mat2 bb = p.b.topLeftCorner<2, 2>();
  const Vec2 xk = p.x_k.head<2>(), gk = p.g.head<2>();
  int n = 0;
  auto emit = [&](const Vec2& x, int j0, double y0, int j1, double y1) {
    KktVector v = KktVector::Zero();
    v.head<kScaMaxVars>() = p.x_k;
    v.head<2>() = x;
    v[kScaMaxVars + j0] = y0;
    if (j1 >= 0) v[kScaMaxVars + j1] = y1;
    if (v.allFinite()) out[n++] = v;
  };
  // One half-plane binding: B (x - x_u) = y a, a^T x = b.
  const double det_b = bb(0, 0) * bb(1, 1) - bb(0, 1) * bb(1, 0);
  if (det_b > 0.0) {
    const Mat2 b_inv = (Mat2() << bb(1, 1), -bb(0, 1), -bb(1, 0), bb(0, 0)).finished() / det_b;
    for (int j = p.num_discs; j < nc; ++j) {
      const Boundary s = BoundaryOf(p, j);
      const Vec2 w = b_inv * s.a;
      const double y = (s.b - s.a.dot(x_u.head<2>())) / s.a.dot(w);
      if (y >= 0.0) emit(x_u.head<2>() + y * w, j, y, -1, 0.0);
    }
  }
  // Two binding at a vertex: [grad s_j0, grad s_j1] y = g + B (x - x^k).
  for (int j0 = 0; j0 < nc; ++j0) {
    for (int j1 = j0 + 1; j1 < nc; ++j1) {
      const Boundary s0 = BoundaryOf(p, j0), s1 = BoundaryOf(p, j1);
      Vec2 pts[2];
      const int m = Intersections(s0, s1, pts);
      for (int k = 0; k < m; ++k) {
        Mat2 grads;
        grads << Gradient(s0, pts[k]), Gradient(s1, pts[k]);
        const double det = grads(0, 0) * grads(1, 1) - grads(0, 1) * grads(1, 0);
        if (!(std::abs(det) > 1e-12)) continue;  // tangent: no vertex
        const Vec2 rhs = gk + bb * (pts[k] - xk);
        const Vec2 y = Vec2(grads(1, 1) * rhs[0] - grads(0, 1) * rhs[1],
                            grads(0, 0) * rhs[1] - grads(1, 0) * rhs[0]) / det;
        if (y[0] >= 0.0 && y[1] >= 0.0) emit(pts[k], j0, y[0], j1, y[1]);
      }
    }
  }
  return n;
}

}  // namespace bisac
