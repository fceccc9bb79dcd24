// The convex subproblem of one SCA step (the letter's Problem 2, eq. 36) in
// scaled coordinates, and its solution from the Karush-Kuhn-Tucker system
// (SPEC section 5: "each convex subproblem is solved with Ceres Solver").
//
// In x = (q_free - p_free) / L, L = Vmax dT (sca_slot.h), the subproblem is
//
//   minimize   g^T (x - x^k) + 1/2 (x - x^k)^T B (x - x^k)       (eq. 28 + curvature)
//   subject to s_j(x) >= 0,  j = 1..m  (m <= 5):
//     mobility disc  s = (1 - |x_b|^2) / 2                 (eq. 23c, exact)
//     SNR disc       s = (rho^2 - |x_1 - c|^2) / (2 rho)   (SPEC 4, exact)
//     separation     s = a^T x - b                         (eq. 35, linearized)
//     SNR annulus    s = a^T x - b   (inner radius, linearized; only when the
//                                     robust set is not a disc)
//
// with B symmetric positive definite (sca_surrogate.h). Its KKT conditions
// are a square system in v = (x, y) (Fischer-Burmeister,
// phi(a, b) = a + b - sqrt(a^2 + b^2) = 0 <=> a, b >= 0, a b = 0):
//
//   r_x = [g + B (x - x^k) - sum_j max(y_j, 0) grad s_j(x)] / y_s
//   r_j = phi(y_j / y_s, s_j(x)),   y_s = |g|_inf + |B|_inf
//
// whose zero is the unique minimizer with its multipliers (Slater holds when
// the feasible set has an interior). max(y_j, 0) changes no zero but keeps
// the Lagrangian convex in x at every iterate. The system always has the
// fixed size 9 = 4 + 5: unused variables and constraints are identity rows
// (x_i = x^k_i, y_j = 0), so one instantiation serves every slot (the cost
// of the former per-(variables, constraints) TinySolver types was the build).
//
// Two solvers of the same system:
//  * kNewton: a semismooth Newton method (generalized Jacobian, Armijo
//    backtracking on 1/2 |r|^2), dense elimination on the binding rows.
//  * kCeresTinySolver: ceres::TinySolver (Levenberg-Marquardt on 1/2 |r|^2
//    with the same analytic Jacobian), the design's engine, kept available
//    and benchmarked (docs/optimizer.md compares them).
// Candidates, in order, each judged by the same residual (|r| <= 1e-9 wins):
// the unconstrained minimizer x^k - B^-1 g; when one disc alone is violated
// there, its closed form (the other block eliminated, a 2-D trust-region
// problem on the disc's block); with one UAV free, every disc alone, face and
// vertex in closed form (sca_planar.h); Newton from that minimizer projected
// onto the violated constraints (multipliers by least squares); then from the previous
// subproblem's (x, y), (x^k, 0) and (x^k, y_s); Levenberg-Marquardt last.
#ifndef BISAC_CORE_SCA_SUBPROBLEM_H_
#define BISAC_CORE_SCA_SUBPROBLEM_H_

#include <array>
#include <limits>

#include <Eigen/Core>

#include "core/crb.h"
#include "core/geometry.h"

namespace bisac {

inline constexpr int kScaMaxVars = 4;
inline constexpr int kScaMaxConstraints = 5;
inline constexpr int kScaKktSize = kScaMaxVars + kScaMaxConstraints;
using KktVector = Eigen::Matrix<double, kScaKktSize, 1>;
using KktMatrix = Eigen::Matrix<double, kScaKktSize, kScaKktSize>;

// Which method solves the KKT system of a subproblem.
enum class SubproblemSolver {
  kNewton,           // semismooth Newton, dense Eigen LU (default)
  kCeresTinySolver,  // ceres::TinySolver (Levenberg-Marquardt)
};

// s(x) = (rho^2 - |x_b - c|^2) / (2 rho) >= 0 on block b (x_b = x.segment<2>(2 b)).
struct ScaledDisc {
  int block = 0;
  Vec2 center = Vec2::Zero();
  double radius = 1.0;
};

// s(x) = a^T x - b >= 0 with |a| = 1.
struct ScaledHalfplane {
  Vec4 a = Vec4::Zero();
  double b = 0.0;
};

struct ConvexSubproblem {
  int num_vars = 0;            // 2 (one UAV optimized) or 4
  Vec4 x_k = Vec4::Zero();     // expansion point
  Vec4 g = Vec4::Zero();       // gradient of the normalized objective at x^k
  Mat4 b = Mat4::Zero();       // curvature B (SPD on the first num_vars)
  std::array<ScaledDisc, 3> discs;
  int num_discs = 0;
  std::array<ScaledHalfplane, 2> halfplanes;
  int num_halfplanes = 0;

  int NumConstraints() const { return num_discs + num_halfplanes; }
  // The model's change g^T d + 1/2 d^T B d at x = x^k + d.
  double ModelChange(const Vec4& d) const { return g.dot(d) + 0.5 * d.dot(b * d); }
  // Constraint j (discs first): s_j(x), its gradient and the curvature c_j
  // (Hessian of s_j = -c_j I on block `block`; halfplanes: 0 and -1).
  double Slack(int j, const Vec4& x, Vec4* grad, double* curvature, int* block) const;
};

struct SubproblemSolution {
  bool ok = false;              // |r|_inf <= 1e-9
  Vec4 x = Vec4::Zero();
  KktVector v = KktVector::Zero();  // (x, y), the next warm start
  double kkt_residual = std::numeric_limits<double>::infinity();
};

// The minimizer of `p` from the warm start `warm` (x, y); adds the number of
// solver runs to *solves, and 1 to *fallbacks (may be null) when Newton's
// starts all failed and TinySolver was run from the warm start.
SubproblemSolution SolveSubproblem(const ConvexSubproblem& p, const KktVector& warm,
                                   SubproblemSolver solver, int* solves,
                                   int* fallbacks = nullptr);

}  // namespace bisac

#endif  // BISAC_CORE_SCA_SUBPROBLEM_H_
