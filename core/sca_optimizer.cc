// Successive convex approximation for the per-slot problem (SPEC section 5;
// the letter's eq. 28-36 and Algorithm 1).
//
// ===========================================================================
// How the convex subproblems are mapped onto Ceres Solver
// ===========================================================================
// At iterate q^k the subproblem (the letter's Problem 2, eq. 36) is, in the
// scaled variables x = (q_free - p_free) / L with L = Vmax dT:
//
//   minimize   g^T (x - x^k) + (tau/2) |x - x^k|^2                     (eq. 28)
//   subject to s_j(x) >= 0,  j = 1..m  (m <= 5):
//     mobility disc  s = (1 - |x_b|^2) / 2                 (eq. 23c, exact)
//     SNR disc       s = (rho^2 - |x_1 - c|^2) / (2 rho)   (SPEC 4, exact)
//     separation     s = a^T x - b                         (eq. 35, linearized)
//     SNR annulus    s = a^T x - b   (inner radius, linearized; only when the
//                                     robust set is not a disc)
//
// with g = grad CRB L / CRB(q^k) (the CRB normalized by its value at the
// current iterate, so that tolerances and tau mean the same at 0.05 m^2, at
// 5e-8 m^2 (|xi|^2 = 1) and after a near-singular start). `proximal` uses
// the tau of the majorization loop; `letter` (a linear objective) uses the
// vanishing weight tau = 1e-6 |g|, which only breaks ties and keeps the KKT
// system regular: the minimizer moves by at most ~1e-6 L from the minimizer
// of the linear objective.
//
// Ceres has no general inequality constraints. The mapping chosen here is
// exact: the Karush-Kuhn-Tucker conditions of this convex problem (Slater
// holds whenever the feasible set has an interior) are written as a square
// system of smooth-almost-everywhere equations in v = (x, y),
//
//   r_x = [g + tau (x - x^k) - sum_j max(y_j, 0) grad s_j(x)] / y_s  (stationarity)
//   r_j = phi(y_j / y_s, s_j(x)),  phi(a, b) = a + b - sqrt(a^2 + b^2)
//
// (Fischer-Burmeister: phi = 0 <=> a >= 0, b >= 0, a b = 0, i.e. y_j >= 0,
// s_j >= 0 and complementary slackness), y_s = |g|_inf + tau a multiplier
// scale. Its zero is the subproblem's unique minimizer with its multipliers,
// and ceres::TinySolver (Levenberg-Marquardt on 1/2 |r|^2, analytic
// Jacobians; autodiff would return NaN at the FB kink a = b = 0) drives
// |r| to ~1e-16 (a semismooth Newton method near the solution). max(y_j, 0)
// in place of y_j changes no zero (phi = 0 forces y_j >= 0) but keeps the
// Lagrangian convex in x at every LM iterate; with plain y_j, LM started at
// y = 0 could wander to y_j < 0, where the Lagrangian is concave, and stall
// at a non-zero stationary point of the merit (seen with the letter's
// near-linear objective before this change). Each solve starts warm (the
// previous subproblem's (x, y)) and, if it does not reach |r| <= 1e-9, is
// retried from (x^k, 0) and from (x^k, y_s). The letter's subproblem is
// reached by continuation in tau (|g|, 1e-2 |g|, 1e-4 |g|, 1e-6 |g|), each
// stage warm-started from the previous one. Because the feasible set is
// exact (not penalized), constraint violations are at rounding level.
//
// An augmented Lagrangian on least-squares residuals was considered and not
// implemented: Gauss-Newton drops the multiplier-times-curvature term
// (lambda / r) of active disc constraints, which dominates for the letter's
// linear objective (the iterate sits on a disc boundary with a large
// multiplier), so inner LM solves would converge slowly and the outer loop
// would need many multiplier updates; the KKT system keeps that term in its
// Jacobian and gives the exact minimizer.
//
// Why TinySolver, not ceres::Solve: measured on this machine (Release, a
// 4-parameter, 6-residual least-squares problem, throwaway program in /tmp):
// ceres::Solve (DENSE_QR, problem built each time) 16 us for a linear
// problem (5 iterations) and 79-81 us for a 31-iteration nonlinear one;
// ceres::TinySolver 0.43-0.51 us and 5.2-7.5 us on the same problems. A
// slot needs ~11 subproblem solves (tests: 4393 over 400 random slots).
//
// Proximal tau: the first trial is |g| (a unit step), then each iteration
// starts from the Barzilai-Borwein curvature of the last step clamped to
// [tau/64, tau/2] and doubles tau until the majorization holds at the new
// point (and, from a feasible q^k, until CRB does not increase), so the
// accepted CRB sequence is non-increasing from the first feasible iterate.
//
// Stopping (Algorithm 1): |F^{k+1} - F^k| <= eta |F^k| with F^k = CRB(q^k)
// (the value of the k-th surrogate at its expansion point), checked between
// two iterates meeting the enforced constraints, or k = k_max.
//
// Starts: q^0 = previous positions. A singular or near-singular q^0 (CRB =
// +inf, or |grad log CRB| L > 1e6: the 1/cross^2 barrier of a UAV over u_hat
// or of a collinear geometry, which a Euclidean majorizer escapes only by a
// constant factor per iteration) is replaced by the best of 12 deterministic
// nearby points. The proximal scheme then restarts from up to max_restarts
// deterministic samples of the feasible set (rings of the mobility discs)
// when a sample beats the run's result (a better basin) or when the run hit
// k_max without converging; the best feasible result is returned.
//
// After each subproblem the point is checked against the ORIGINAL
// constraints; tiny violations (rounding) are repaired by a few cyclic
// radial projections, and only points meeting every enforced constraint to
// 1e-11 relative are accepted, so the best accepted iterate meets them to
// far better than the contract's 1e-9.
//
// Infeasible slots: before iterating, a closed-form analysis decides whether
// the constraints can all be met. Priorities: mobility (physical, always
// met), then separation (safety), then SNR (service). If even the largest
// separation reachable |p1 - p2| + 2 Vmax dT is below d_min, both UAVs fly
// apart at full step (the unique least-violation point). If separation can
// be met but not the SNR constraint, UAV-1 is held at the point of least SNR
// violation among those that keep separation possible (closed form: the
// nearest point to u_hat of the mobility disc minus the exclusion disc
// around p2 of radius d_min - Vmax dT) and UAV-2 is optimized by SCA.
// ===========================================================================
#include "core/sca_optimizer.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <sstream>
#include <utility>
#include <vector>

#include <ceres/tiny_solver.h>

namespace bisac {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kMaxVars = 4;
constexpr int kMaxConstraints = 5;
constexpr int kNumUnknowns = kMaxVars + kMaxConstraints;
// Iterates must meet every enforced constraint to this relative tolerance
// (much tighter than the contract's kSlotFeasibilityRelTol = 1e-9).
constexpr double kAcceptRelTol = 1e-11;
// The repair places a point this far (relative) inside a violated constraint.
constexpr double kRepairMargin = 1e-13;
// A KKT system counts as solved below this residual (scaled units).
constexpr double kKktTolerance = 1e-9;

using Vec4 = Eigen::Matrix<double, kMaxVars, 1>;
using VecU = Eigen::Matrix<double, kNumUnknowns, 1>;

Vec2 Unit(const Vec2& v, const Vec2& fallback) {
  const double n = v.norm();
  if (n > 0.0 && std::isfinite(n)) return v / n;
  const double f = fallback.norm();
  if (f > 0.0 && std::isfinite(f)) return fallback / f;
  return Vec2(1.0, 0.0);
}

std::string Sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6e", v);
  return buf;
}

// --------------------------------------------------------------------------
// The convex subproblem in scaled coordinates.
// --------------------------------------------------------------------------

// s(x) = (rho^2 - |x_b - c|^2) / (2 rho) >= 0: the disc |x_b - c| <= rho on
// block b (x_b = x.segment<2>(2 b)). Gradient -(x_b - c)/rho (unit length on
// the boundary), Hessian -I/rho.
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
  int num_vars = 0;  // 2 (one UAV optimized) or 4
  Vec4 x_k = Vec4::Zero();
  Vec4 g = Vec4::Zero();
  double tau = 0.0;
  std::array<ScaledDisc, 3> discs;
  int num_discs = 0;
  std::array<ScaledHalfplane, 2> halfplanes;
  int num_halfplanes = 0;

  int NumConstraints() const { return num_discs + num_halfplanes; }

  // Constraint j (discs first): its value s_j(x), gradient, and the
  // curvature c_j with Hessian(s_j) = -c_j I on its block (0 for halfplanes).
  double Slack(int j, const Vec4& x, Vec4* grad, double* curvature,
               int* block) const {
    grad->setZero();
    if (j < num_discs) {
      const ScaledDisc& d = discs[j];
      const Vec2 e = x.segment<2>(2 * d.block) - d.center;
      grad->segment<2>(2 * d.block) = -e / d.radius;
      *curvature = 1.0 / d.radius;
      *block = d.block;
      return (d.radius * d.radius - e.squaredNorm()) / (2.0 * d.radius);
    }
    const ScaledHalfplane& h = halfplanes[j - num_discs];
    *grad = h.a;
    *curvature = 0.0;
    *block = -1;
    return h.a.dot(x) - h.b;
  }
};

// KKT residual of ConvexSubproblem with NV variables (2: one UAV optimized,
// 4: both) and NC constraints, v = (x [NV], y [NC]), NV + NC equations:
//
//   r_x = [g + tau (x - x^k) - sum_j max(y_j, 0) grad s_j(x)] / y_s
//   r_j = phi(y_j / y_s, s_j(x)),   phi(a, b) = a + b - sqrt(a^2 + b^2)
//
// (max(y_j, 0) instead of y_j changes no zero, since phi = 0 implies
// y_j >= 0, but keeps the x-block of the Jacobian >= tau I: with y_j < 0 the
// Lagrangian would be concave in x and LM could stall there.)
// NV and NC are compile-time constants (one instantiation per case, chosen
// at run time by SolveSubproblem), so the system has exactly the size of the
// subproblem and TinySolver works on fixed-size Eigen types without padding
// or allocation. Analytic Jacobian J_r_v (column-major, as TinySolver stores
// it); at the FB kink a = b = 0 the element (1 - 1/sqrt 2)(1, 1) of the
// generalized Jacobian is used.
template <int NV, int NC>
class SubproblemKktResidual {
 public:
  using Scalar = double;
  enum { NUM_RESIDUALS = NV + NC, NUM_PARAMETERS = NV + NC };
  using VecN = Eigen::Matrix<double, NV + NC, 1>;
  using MatN = Eigen::Matrix<double, NV + NC, NV + NC>;
  using VecV = Eigen::Matrix<double, NV, 1>;

  explicit SubproblemKktResidual(const ConvexSubproblem& p)
      : p_(p),
        y_scale_(std::max(p.g.lpNorm<Eigen::Infinity>() + p.tau, 1e-300)) {}

  double y_scale() const { return y_scale_; }

  bool operator()(const double* v_in, double* r_out, double* J_r_v_out) const {
    const Eigen::Map<const VecN> v(v_in);
    Eigen::Map<VecN> r(r_out);
    Vec4 x = p_.x_k;  // unused variables (one UAV) stay at x^k
    x.template head<NV>() = v.template head<NV>();
    VecV stationarity =
        p_.g.template head<NV>() + p_.tau * (x.template head<NV>() - p_.x_k.template head<NV>());
    const bool want_J = J_r_v_out != nullptr;
    Eigen::Map<MatN> J(want_J ? J_r_v_out : nullptr);
    Eigen::Matrix<double, NV, NV> J_stat_x;
    if (want_J) {
      J.setZero();
      J_stat_x = p_.tau * Eigen::Matrix<double, NV, NV>::Identity();
    }
    for (int j = 0; j < NC; ++j) {
      const int row = NV + j;
      const double y = v[row];
      Vec4 grad;
      double curvature = 0.0;
      int block = -1;
      const double s = p_.Slack(j, x, &grad, &curvature, &block);
      // max(y, 0) in the stationarity: the same zeros (phi = 0 forces
      // y >= 0), but the Lagrangian stays convex in x for every iterate.
      const double y_plus = std::max(y, 0.0);
      const VecV gv = grad.template head<NV>();
      stationarity -= y_plus * gv;
      const double a = y / y_scale_;
      const double rho = std::hypot(a, s);
      r[row] = a + s - rho;
      if (!want_J) continue;
      if (block >= 0) {
        J_stat_x.template block<2, 2>(2 * block, 2 * block) +=
            (y_plus * curvature) * Eigen::Matrix2d::Identity();
      }
      if (y >= 0.0) J.template block<NV, 1>(0, row) = -gv / y_scale_;
      const double dphi_da = rho > 0.0 ? 1.0 - a / rho : 1.0 - M_SQRT1_2;
      const double dphi_db = rho > 0.0 ? 1.0 - s / rho : 1.0 - M_SQRT1_2;
      J.template block<1, NV>(row, 0) = dphi_db * gv.transpose();
      J(row, row) = dphi_da / y_scale_;
    }
    r.template head<NV>() = stationarity / y_scale_;
    if (want_J) J.template topLeftCorner<NV, NV>() = J_stat_x / y_scale_;
    return r.allFinite();
  }

 private:
  const ConvexSubproblem& p_;
  const double y_scale_;
};

struct SubproblemSolution {
  bool ok = false;
  Vec4 x = Vec4::Zero();
  // (x [4], y [5]) in the fixed layout of the slot (unused entries: x^k and
  // 0), for warm starts.
  VecU v = VecU::Zero();
  double kkt_residual = kInf;
};

// Solves the KKT system with ceres::TinySolver, from the warm start and, if
// that fails, from (x^k, y = 0), then from (x^k, y = y_s).
template <int NV, int NC>
SubproblemSolution SolveSubproblemT(const ConvexSubproblem& p, const VecU& warm,
                                    int* solves) {
  using Residual = SubproblemKktResidual<NV, NC>;
  using VecN = typename Residual::VecN;
  Residual residual(p);
  SubproblemSolution best;
  ceres::TinySolver<Residual> solver;
  solver.options.max_num_iterations = 60;
  solver.options.gradient_tolerance = 1e-30;
  solver.options.parameter_tolerance = 1e-16;
  solver.options.function_tolerance = 1e-34;  // an absolute cost change
  // 1/2 |r|^2 < 1e-28: |r| < 1.4e-14 in the scaled units (~1e-13 m).
  solver.options.cost_threshold = 1e-28;
  auto attempt = [&](VecN v) {
    solver.Solve(residual, &v);
    ++*solves;
    VecN r;
    if (!residual(v.data(), r.data(), nullptr) || !v.allFinite()) return;
    const double res = r.template lpNorm<Eigen::Infinity>();
    if (res < best.kkt_residual) {
      best.kkt_residual = res;
      best.v.setZero();
      best.v.template head<kMaxVars>() = p.x_k;
      best.v.template head<NV>() = v.template head<NV>();
      best.v.template segment<NC>(kMaxVars) = v.template tail<NC>();
      best.x = best.v.template head<kMaxVars>();
      best.ok = res <= kKktTolerance;
    }
  };
  VecN v0;
  v0.template head<NV>() = warm.template head<NV>();
  v0.template tail<NC>() = warm.template segment<NC>(kMaxVars);
  attempt(v0);
  if (!best.ok) {
    v0.setZero();
    v0.template head<NV>() = p.x_k.template head<NV>();
    attempt(v0);
  }
  if (!best.ok) {
    // Every multiplier positive (y = y_s): a strongly convex Lagrangian, from
    // which LM does not wander into y < 0 where it is concave.
    v0.template tail<NC>().setConstant(residual.y_scale());
    attempt(v0);
  }
  return best;
}

template <int NV>
SubproblemSolution SolveSubproblemNV(const ConvexSubproblem& p, const VecU& warm,
                                     int* solves) {
  switch (p.NumConstraints()) {
    case 0: return SolveSubproblemT<NV, 0>(p, warm, solves);
    case 1: return SolveSubproblemT<NV, 1>(p, warm, solves);
    case 2: return SolveSubproblemT<NV, 2>(p, warm, solves);
    case 3: return SolveSubproblemT<NV, 3>(p, warm, solves);
    case 4: return SolveSubproblemT<NV, 4>(p, warm, solves);
    default: return SolveSubproblemT<NV, 5>(p, warm, solves);
  }
}

SubproblemSolution SolveSubproblem(const ConvexSubproblem& p, const VecU& warm,
                                   int* solves) {
  return p.num_vars <= 2 ? SolveSubproblemNV<2>(p, warm, solves)
                         : SolveSubproblemNV<4>(p, warm, solves);
}

// --------------------------------------------------------------------------
// The slot: which UAVs move, which constraints are enforced, and the scaled
// coordinates.
// --------------------------------------------------------------------------

// The outcome of the feasibility analysis (see the design note).
struct Plan {
  std::array<bool, 2> free{false, false};  // optimized by SCA
  UavPair fixed;               // positions of the UAVs that are held
  bool enforce_separation = false;
  bool enforce_snr = false;
  bool has_constructive = false;
  UavPair constructive;        // a point meeting every enforced constraint
};

// Intersections of the circles (c0, r0) and (c1, r1).
std::vector<Vec2> CircleIntersections(const Vec2& c0, double r0, const Vec2& c1,
                                      double r1) {
  std::vector<Vec2> out;
  const Vec2 d = c1 - c0;
  const double dist = d.norm();
  if (!(dist > 0.0) || dist > r0 + r1 || dist < std::abs(r0 - r1)) return out;
  const double a = (r0 * r0 - r1 * r1 + dist * dist) / (2.0 * dist);
  const double h = std::sqrt(std::max(r0 * r0 - a * a, 0.0));
  const Vec2 e = d / dist;
  const Vec2 mid = c0 + a * e;
  const Vec2 perp(-e.y(), e.x());
  out.push_back(mid + h * perp);
  out.push_back(mid - h * perp);
  return out;
}

struct RunResult {
  bool found_feasible = false;
  UavPair best;
  double best_crb = kInf;
  bool converged = false;
  int iterations = 0;
  std::vector<double> history;
  int first_feasible = -1;
};

class SlotSca {
 public:
  SlotSca(const Scenario& scenario, const ScaOptions& options,
          const SlotProblem& problem, ScaSummary* summary)
      : opt_(options), prob_(problem), ev_(scenario, problem), sum_(summary) {
    step_ = problem.max_step_m;
    dmin_ = problem.min_separation_m;
    u_ = problem.u_hat;
    p_ = {problem.previous.q1, problem.previous.q2};
    scale_ = step_;
  }

  const SlotEvaluator& evaluator() const { return ev_; }

  // The closed-form feasibility analysis (see the design note).
  void Analyze() {
    const bool free1 = prob_.move_uav1 && step_ > 0.0;
    const bool free2 = prob_.move_uav2 && step_ > 0.0;
    const double r1 = free1 ? step_ : 0.0, r2 = free2 ? step_ : 0.0;
    Plan& plan = plan_;
    plan.free = {free1, free2};
    plan.fixed = prob_.previous;
    plan.enforce_separation = dmin_ > 0.0;
    plan.enforce_snr = ev_.snr_on() && free1;
    const Vec2 p1 = p_[0], p2 = p_[1];
    const Vec2 apart = Unit(p1 - p2, Vec2(1.0, 0.0));
    // (1) Separation alone.
    if (dmin_ > 0.0 && (p1 - p2).norm() + r1 + r2 <= dmin_ * (1.0 + 1e-9)) {
      plan.fixed.q1 = p1 + r1 * apart;
      plan.fixed.q2 = p2 - r2 * apart;
      plan.free = {false, false};
      plan.enforce_separation = plan.enforce_snr = false;
      return;
    }
    auto q2_for = [&](const Vec2& q1) {
      if ((q1 - p2).norm() >= dmin_) return p2;
      return Vec2(p2 + r2 * Unit(p2 - q1, -apart));
    };
    // (2) No SNR choice to make.
    if (!plan.enforce_snr) {
      plan.has_constructive = true;
      plan.constructive.q1 = p1 + r1 * apart;
      plan.constructive.q2 = q2_for(plan.constructive.q1);
      return;
    }
    // (3) UAV-1 free with the SNR constraint: the extreme distances to u_hat
    // over {q1 in its mobility disc, |q1 - p2| >= d_min - r2}.
    const double rho_x = dmin_ - r2;
    std::vector<Vec2> cand;
    cand.push_back(p1 + std::min(r1, (u_ - p1).norm()) * Unit(u_ - p1, apart));
    cand.push_back(p1 + r1 * Unit(p1 - u_, apart));
    if (rho_x > 0.0) {
      const Vec2 dir = Unit(u_ - p2, apart);
      cand.push_back(p2 + rho_x * dir);
      cand.push_back(p2 - rho_x * dir);
      for (const Vec2& c : CircleIntersections(p1, r1, p2, rho_x)) cand.push_back(c);
    }
    auto valid = [&](const Vec2& c) {
      return (c - p1).norm() <= r1 * (1.0 + 1e-12) + 1e-12 &&
             (rho_x <= 0.0 || (c - p2).norm() >= rho_x * (1.0 - 1e-12));
    };
    Vec2 q_lo = p1 + r1 * apart, q_hi = q_lo;
    double r_lo = kInf, r_hi = -1.0;
    for (const Vec2& c : cand) {
      if (!valid(c)) continue;
      const double r = (c - u_).norm();
      if (r < r_lo) { r_lo = r; q_lo = c; }
      if (r > r_hi) { r_hi = r; q_hi = c; }
    }
    if (!(r_hi >= 0.0)) {  // numerically empty: use the max-separation point
      r_lo = r_hi = (q_lo - u_).norm();
    }
    const auto& intervals = ev_.snr_intervals_m();
    bool feasible = false;
    Vec2 hold = q_lo;
    if (ev_.disc().is_disc) {
      feasible = !intervals.empty() && r_lo <= intervals[0].second * (1.0 - 1e-9);
      hold = q_lo;
    } else {
      for (const auto& [lo, hi] : intervals) {
        if (lo < r_hi * (1.0 - 1e-9) && hi > r_lo * (1.0 + 1e-9) + 1e-9) feasible = true;
      }
      if (ev_.SnrDistanceViolation_m(r_hi) < ev_.SnrDistanceViolation_m(r_lo)) {
        hold = q_hi;
      }
    }
    if (feasible) {
      const double v_lo = ev_.SnrDistanceViolation_m(r_lo);
      const double v_hi = ev_.SnrDistanceViolation_m(r_hi);
      if (v_lo <= 0.0 || v_hi <= 0.0) {
        plan.has_constructive = true;
        plan.constructive.q1 = v_lo <= 0.0 ? q_lo : q_hi;
        plan.constructive.q2 = q2_for(plan.constructive.q1);
      }
      return;
    }
    // The SNR constraint cannot be met (or only at a single point): hold
    // UAV-1 at the least-violation point, optimize UAV-2.
    plan.free[0] = false;
    plan.fixed.q1 = hold;
    plan.enforce_snr = false;
    plan.has_constructive = true;
    plan.constructive.q1 = hold;
    plan.constructive.q2 = free2 ? q2_for(hold) : p2;
  }

  const Plan& plan() const { return plan_; }

  int NumFree() const { return (plan_.free[0] ? 1 : 0) + (plan_.free[1] ? 1 : 0); }

  // The start q^0: previous positions of the free UAVs, held ones as planned.
  UavPair Start() const {
    UavPair q = plan_.fixed;
    if (plan_.free[0]) q.q1 = p_[0];
    if (plan_.free[1]) q.q2 = p_[1];
    return q;
  }

  void SetBlocks() {
    int b = 0;
    for (int m = 0; m < 2; ++m) block_[m] = plan_.free[m] ? b++ : -1;
    num_vars_ = 2 * b;
  }

  Vec2& Pos(UavPair& q, int m) const { return m == 0 ? q.q1 : q.q2; }
  const Vec2& Pos(const UavPair& q, int m) const { return m == 0 ? q.q1 : q.q2; }

  Vec4 ToScaled(const UavPair& q) const {
    Vec4 x = Vec4::Zero();
    for (int m = 0; m < 2; ++m) {
      if (block_[m] >= 0) x.segment<2>(2 * block_[m]) = (Pos(q, m) - p_[m]) / scale_;
    }
    return x;
  }
  UavPair ToPair(const Vec4& x) const {
    UavPair q = plan_.fixed;
    for (int m = 0; m < 2; ++m) {
      if (block_[m] >= 0) Pos(q, m) = p_[m] + scale_ * x.segment<2>(2 * block_[m]);
    }
    return q;
  }

  // CRB [m^2] and its gradient w.r.t. the scaled variables x [m^2].
  double Crb(const UavPair& q, Vec4* J_crb_x) const {
    Vec2 j1, j2;
    const double crb = ev_.Crb(q, &j1, &j2);
    if (J_crb_x != nullptr) {
      J_crb_x->setZero();
      const Vec2* j[2] = {&j1, &j2};
      for (int m = 0; m < 2; ++m) {
        if (block_[m] >= 0) J_crb_x->segment<2>(2 * block_[m]) = *j[m] * scale_;
      }
    }
    return crb;
  }

  // Every constraint the plan enforces, to relative tolerance tol.
  bool EnforcedFeasible(const UavPair& q, double tol) const {
    if (!q.q1.allFinite() || !q.q2.allFinite()) return false;
    for (int m = 0; m < 2; ++m) {
      if (plan_.free[m] && (Pos(q, m) - p_[m]).norm() > step_ * (1.0 + tol)) return false;
    }
    if (plan_.enforce_separation && (q.q1 - q.q2).norm() < dmin_ * (1.0 - tol)) {
      return false;
    }
    if (plan_.enforce_snr) {
      const double r = (q.q1 - u_).norm();
      if (ev_.disc().is_disc) {
        if (!(r <= ev_.disc().r_max_m * (1.0 + tol))) return false;
      } else if (ev_.SnrDistanceViolation_m(r) > tol * std::max(r, 1.0)) {
        return false;
      }
    }
    return true;
  }

  // Cyclic radial projections onto the violated ORIGINAL constraints that the
  // plan enforces (rounding-level repairs of a subproblem solution).
  bool Repair(UavPair* q) const {
    for (int round = 0; round < 30; ++round) {
      bool changed = false;
      for (int m = 0; m < 2; ++m) {
        if (!plan_.free[m]) continue;
        Vec2& qm = Pos(*q, m);
        const Vec2 e = qm - p_[m];
        if (e.norm() > step_) {
          qm = p_[m] + step_ * (1.0 - kRepairMargin) * Unit(e, Vec2(1.0, 0.0));
          changed = true;
        }
      }
      if (plan_.enforce_snr && plan_.free[0]) {
        const Vec2 e = q->q1 - u_;
        const double r = e.norm();
        if (ev_.disc().is_disc) {
          const double r_max = ev_.disc().r_max_m;
          if (r > r_max) {
            q->q1 = u_ + r_max * (1.0 - kRepairMargin) * Unit(e, Vec2(1.0, 0.0));
            changed = true;
          }
        } else if (ev_.SnrDistanceViolation_m(r) > 0.0) {
          double target = r;
          double best = kInf;
          for (const auto& [lo, hi] : ev_.snr_intervals_m()) {
            if (r < lo && lo - r < best) { best = lo - r; target = lo * (1.0 + kRepairMargin); }
            if (r > hi && r - hi < best) { best = r - hi; target = hi * (1.0 - kRepairMargin); }
          }
          q->q1 = u_ + target * Unit(e, Vec2(1.0, 0.0));
          changed = true;
        }
      }
      if (plan_.enforce_separation) {
        const Vec2 e = q->q1 - q->q2;
        const double d = e.norm();
        if (d < dmin_) {
          const Vec2 n = Unit(e, Unit(p_[0] - p_[1], Vec2(1.0, 0.0)));
          const double push = dmin_ * (1.0 + kRepairMargin) - d;
          if (plan_.free[0] && plan_.free[1]) {
            q->q1 += 0.5 * push * n;
            q->q2 -= 0.5 * push * n;
          } else if (plan_.free[0]) {
            q->q1 += push * n;
          } else if (plan_.free[1]) {
            q->q2 -= push * n;
          }
          changed = true;
        }
      }
      if (!changed) break;
    }
    return EnforcedFeasible(*q, kAcceptRelTol);
  }

  // The subproblem's constraints linearized at q^k (eq. 23c exact, eq. 35,
  // SPEC section 4).
  ConvexSubproblem Build(const UavPair& qk, const Vec4& xk, const Vec4& g) const {
    ConvexSubproblem sp;
    sp.num_vars = num_vars_;
    sp.x_k = xk;
    sp.g = g;
    for (int m = 0; m < 2; ++m) {
      if (block_[m] < 0) continue;
      sp.discs[sp.num_discs++] = ScaledDisc{block_[m], Vec2::Zero(), 1.0};
    }
    if (plan_.enforce_snr && block_[0] >= 0) {
      const Vec2 c = (u_ - p_[0]) / scale_;
      if (ev_.disc().is_disc) {
        if (std::isfinite(ev_.disc().r_max_m)) {
          sp.discs[sp.num_discs++] =
              ScaledDisc{block_[0], c, ev_.disc().r_max_m / scale_};
        }
      } else {
        // The feasible distance interval containing (or nearest to) r^k.
        const double r = (qk.q1 - u_).norm();
        double lo = 0.0, hi = kInf, best = kInf;
        for (const auto& [a, b] : ev_.snr_intervals_m()) {
          const double dist = r < a ? a - r : (r > b ? r - b : 0.0);
          if (dist < best) { best = dist; lo = a; hi = b; }
        }
        if (std::isfinite(hi)) {
          sp.discs[sp.num_discs++] = ScaledDisc{block_[0], c, hi / scale_};
        }
        if (lo > 0.0) {
          // n^T (q1 - u) >= lo, n = (q1^k - u)/|q1^k - u|: inside r >= lo.
          const Vec2 n = Unit(qk.q1 - u_, Unit(p_[0] - u_, Vec2(1.0, 0.0)));
          ScaledHalfplane h;
          h.a.segment<2>(2 * block_[0]) = n;  // already unit
          h.b = (lo - n.dot(p_[0] - u_)) / scale_;
          sp.halfplanes[sp.num_halfplanes++] = h;
        }
      }
    }
    if (plan_.enforce_separation && (block_[0] >= 0 || block_[1] >= 0)) {
      // eq. 35: 2 D^T (q1 - q2) - |D|^2 >= d_min^2, D = q1^k - q2^k, i.e.
      // n^T (q1 - q2) >= beta = (|D|^2 + d_min^2) / (2 |D|), n = D / |D|.
      const Vec2 dk = qk.q1 - qk.q2;
      const double dn = dk.norm();
      const Vec2 n = Unit(dk, Unit(p_[0] - p_[1], Vec2(1.0, 0.0)));
      const double beta = dn > 1e-9 * std::max(dmin_, 1.0)
                              ? (dn * dn + dmin_ * dmin_) / (2.0 * dn)
                              : dmin_;
      ScaledHalfplane h;
      Vec2 const_part = Vec2::Zero();  // the held UAV's contribution
      if (block_[0] >= 0) {
        h.a.segment<2>(2 * block_[0]) = scale_ * n;
        const_part += p_[0];
      } else {
        const_part += plan_.fixed.q1;
      }
      if (block_[1] >= 0) {
        h.a.segment<2>(2 * block_[1]) = -scale_ * n;
        const_part -= p_[1];
      } else {
        const_part -= plan_.fixed.q2;
      }
      double rhs = beta - n.dot(const_part);
      const double an = h.a.norm();
      h.a /= an;
      h.b = rhs / an;
      sp.halfplanes[sp.num_halfplanes++] = h;
    }
    return sp;
  }

  // A small deterministic perturbation of the free UAVs to leave a singular
  // or near-singular geometry (a UAV over u_hat, or both collinear with it:
  // CRB = +inf or |grad log CRB| L > 1e6): the best of 12 nearby points
  // (0.001, 0.01, 0.1 L along and across the line of sight), repaired onto
  // the enforced constraints. False when none has a finite, lower CRB.
  bool Perturb(UavPair* q) const {
    const double crb0 = ev_.Crb(*q);
    UavPair best = *q;
    double best_crb = std::isfinite(crb0) ? crb0 : kInf;
    bool found = false;
    for (double s : {1e-3, 1e-2, 1e-1}) {
      for (int variant = 0; variant < 4; ++variant) {
        UavPair t = *q;
        for (int m = 0; m < 2; ++m) {
          if (!plan_.free[m]) continue;
          const Vec2 toward = Unit(u_ - Pos(t, m), Vec2(1.0, 0.0));
          const Vec2 perp(-toward.y(), toward.x());
          const Vec2 dirs[4] = {perp, -perp, toward, -toward};
          Pos(t, m) += s * step_ * dirs[(variant + m) % 4];
        }
        Repair(&t);
        Vec2 j1, j2;
        const double crb = ev_.Crb(t, &j1, &j2);
        if (std::isfinite(crb) && j1.allFinite() && j2.allFinite() && crb < best_crb) {
          best = t;
          best_crb = crb;
          found = true;
        }
      }
    }
    if (found) *q = best;
    return found;
  }

  static bool NearSingular(double crb, const Vec4& J_crb_x) {
    if (!std::isfinite(crb) || !(crb > 0.0) || !J_crb_x.allFinite()) return true;
    return J_crb_x.norm() > 1e6 * crb;
  }

  // One SCA run (Algorithm 1, inner loop) from `start`. The objective of
  // iteration k is F = CRB / CRB(q^k) (normalized at every iterate, so the
  // tolerances and tau mean the same at any CRB level, and a near-singular
  // start with CRB ~1e30 does not distort later iterations); tau is carried
  // across iterations in these units (rescaled by CRB(q^k) / CRB(q^{k+1})).
  RunResult Run(const UavPair& start) const {
    RunResult res;
    UavPair q = start;
    double crb = Crb(q, nullptr);
    res.history.push_back(crb);
    bool feasible = EnforcedFeasible(q, kAcceptRelTol);
    if (feasible && std::isfinite(crb)) {
      res.found_feasible = true;
      res.best = q;
      res.best_crb = crb;
      res.first_feasible = 0;
    }
    Vec4 J_crb_x;
    crb = Crb(q, &J_crb_x);
    if (NearSingular(crb, J_crb_x)) {
      if (!Perturb(&q) && !std::isfinite(crb)) return res;
      feasible = EnforcedFeasible(q, kAcceptRelTol);
      crb = Crb(q, &J_crb_x);
      if (feasible && crb < res.best_crb) {  // not an SCA iterate: no history
        res.found_feasible = true;
        res.best = q;
        res.best_crb = crb;
      }
    }
    Vec4 x = ToScaled(q);
    Vec4 g = J_crb_x / crb;  // gradient of F = CRB / CRB(q^k) at x^k
    double tau = std::max(g.norm(), 1e-300);
    VecU warm = VecU::Zero();
    warm.head<kMaxVars>() = x;
    const bool letter = opt_.surrogate == ScaSurrogate::kLetter;
    for (int k = 0; k < opt_.max_iterations; ++k) {
      if (!g.allFinite() || !(crb > 0.0) || !std::isfinite(crb)) break;
      if (g.norm() == 0.0) {
        res.converged = true;
        break;
      }
      const ConvexSubproblem base = Build(q, x, g);
      bool accepted = false;
      UavPair q_new;
      Vec4 J_new;
      double crb_new = kInf;
      int failures = 0;
      for (int attempt = 0; attempt < (letter ? 1 : 60); ++attempt) {
        ConvexSubproblem sp = base;
        warm.head<kMaxVars>() = x;
        SubproblemSolution sol;
        if (letter) {
          // The letter's linear objective, reached by continuation in tau
          // (|g|, 1e-2 |g|, 1e-4 |g|, 1e-6 |g|), each stage warm-started
          // from the previous one: the first is a well-posed projection,
          // and the KKT solves stay near their solutions (from y = 0 with a
          // vanishing tau, LM can stall where the Lagrangian is concave).
          VecU v = warm;
          for (double factor : {1.0, 1e-2, 1e-4, 1e-6}) {
            sp.tau = factor * g.norm();
            sol = SolveSubproblem(sp, v, &sum_->subproblem_solves);
            v = sol.v;
          }
        } else {
          sp.tau = tau;
          sol = SolveSubproblem(sp, warm, &sum_->subproblem_solves);
        }
        if (!sol.ok) ++sum_->subproblem_failures;
        // The letter needs the subproblem's minimizer; the proximal step is
        // guarded by feasibility and majorization on the true functions, so
        // an inexact KKT point is still a valid candidate there.
        const bool usable = sol.x.allFinite() && (sol.ok || (!letter && sol.kkt_residual < 1.0));
        q_new = ToPair(sol.x);
        if (!usable || !Repair(&q_new)) {
          if (++failures >= 3 || letter) break;
          tau *= 2.0;
          continue;
        }
        crb_new = Crb(q_new, &J_new);
        if (letter) {
          accepted = std::isfinite(crb_new) && J_new.allFinite();
          if (accepted) warm = sol.v;
          break;
        }
        // Majorization (SPEC section 5): F(x+) <= F(x^k) + g^T d + tau/2 |d|^2,
        // F(x^k) = 1; from a feasible x^k also F(x+) <= F(x^k).
        const double f_new = crb_new / crb;
        const Vec4 d = ToScaled(q_new) - x;
        const double model = 1.0 + g.dot(d) + 0.5 * tau * d.squaredNorm();
        const bool majorized = std::isfinite(f_new) && J_new.allFinite() &&
                               f_new <= model + 1e-15;
        if (majorized && (!feasible || f_new <= 1.0)) {
          accepted = true;
          warm = sol.v;
          break;
        }
        ++sum_->majorization_rejections;
        tau *= 2.0;
      }
      if (!accepted) {
        res.converged = feasible;  // no further decrease is possible
        break;
      }
      ++res.iterations;
      res.history.push_back(crb_new);
      const bool feasible_new = EnforcedFeasible(q_new, kAcceptRelTol);
      if (feasible_new && crb_new < res.best_crb) {
        res.found_feasible = true;
        res.best = q_new;
        res.best_crb = crb_new;
      }
      if (feasible_new && res.first_feasible < 0) {
        res.first_feasible = static_cast<int>(res.history.size()) - 1;
      }
      const bool small_change =
          std::abs(crb_new - crb) <= opt_.rel_tolerance * std::abs(crb);
      tau *= crb / crb_new;  // the same curvature in the new units
      const Vec4 x_new = ToScaled(q_new);
      // Barzilai-Borwein curvature along the step, in the units of F_{k+1}:
      // tau_BB = s^T y / s^T s, s = x^{k+1} - x^k, y = (J^{k+1} - J^k) / CRB^{k+1}.
      const Vec4 step = x_new - x;
      const double tau_bb = step.dot((J_new - J_crb_x) / crb_new) /
                            std::max(step.squaredNorm(), 1e-300);
      q = q_new;
      x = x_new;
      crb = crb_new;
      J_crb_x = J_new;
      g = J_new / crb;
      const bool was_feasible = feasible;
      feasible = feasible_new;
      if (feasible && was_feasible && small_change) {
        res.converged = true;
        break;
      }
      // Next trial tau: the BB estimate within [tau/64, tau/2] (the
      // majorization loop raises it again where needed).
      const double lo = tau / 64.0, hi = 0.5 * tau;
      tau = std::isfinite(tau_bb) && tau_bb > 0.0 ? std::clamp(tau_bb, lo, hi) : hi;
      tau = std::max(tau, 1e-12 * g.norm());
    }
    return res;
  }

  // Deterministic extra starts: the free UAVs on rings of their mobility
  // discs, best CRB first, each repaired to meet the enforced constraints.
  //
  // After a converged run only samples with a lower CRB than its result are
  // used (they prove a better basin), and only if far from it; after a run
  // stopped by k_max (no evidence of a local optimum, e.g. a slow escape from
  // a near-collinear start) the best samples are used whatever their CRB.
  std::vector<UavPair> RestartCandidates(const UavPair& incumbent,
                                         double incumbent_crb,
                                         bool incumbent_converged) const {
    std::vector<Vec2> offsets;
    offsets.push_back(Vec2::Zero());
    for (int i = 0; i < 12; ++i) {
      const double a = 2.0 * M_PI * i / 12.0;
      offsets.push_back((1.0 - 1e-6) * step_ * Vec2(std::cos(a), std::sin(a)));
    }
    for (int i = 0; i < 6; ++i) {
      const double a = 2.0 * M_PI * (i + 0.5) / 6.0;
      offsets.push_back(0.5 * step_ * Vec2(std::cos(a), std::sin(a)));
    }
    const int n0 = plan_.free[0] ? static_cast<int>(offsets.size()) : 1;
    const int n1 = plan_.free[1] ? static_cast<int>(offsets.size()) : 1;
    std::vector<std::pair<double, UavPair>> scored;
    for (int i = 0; i < n0; ++i) {
      for (int j = 0; j < n1; ++j) {
        UavPair q = plan_.fixed;
        if (plan_.free[0]) q.q1 = p_[0] + offsets[i];
        if (plan_.free[1]) q.q2 = p_[1] + offsets[j];
        if (!Repair(&q)) continue;
        const double crb = ev_.Crb(q);
        if (!std::isfinite(crb)) continue;
        if (incumbent_converged && crb >= incumbent_crb * (1.0 - opt_.rel_tolerance)) continue;
        scored.push_back({crb, q});
      }
    }
    std::sort(scored.begin(), scored.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<UavPair> out;
    for (const auto& [crb, q] : scored) {
      if (static_cast<int>(out.size()) >= opt_.max_restarts) break;
      // Skip starts close to the incumbent or to an accepted start: they
      // lie in a basin already explored.
      auto far = [&, &q = q](const UavPair& o) {  // init-capture: clang 14 cannot capture bindings
        return (q.q1 - o.q1).norm() + (q.q2 - o.q2).norm() > 0.3 * step_;
      };
      if (incumbent_converged && !far(incumbent)) continue;
      bool distinct = true;
      for (const UavPair& o : out) distinct = distinct && far(o);
      if (distinct) out.push_back(q);
    }
    return out;
  }

 private:
  const ScaOptions opt_;
  const SlotProblem prob_;
  const SlotEvaluator ev_;
  ScaSummary* const sum_;
  double step_ = 0.0, dmin_ = 0.0, scale_ = 1.0;
  Vec2 u_ = Vec2::Zero();
  std::array<Vec2, 2> p_{Vec2::Zero(), Vec2::Zero()};
  Plan plan_;
  std::array<int, 2> block_{-1, -1};
  int num_vars_ = 0;
};

UavPair SafePrevious(const SlotProblem& p) {
  UavPair q = p.previous;
  if (!q.q1.allFinite()) q.q1 = Vec2::Zero();
  if (!q.q2.allFinite()) q.q2 = Vec2::Zero();
  return q;
}

}  // namespace

std::string_view ToString(ScaTermination t) {
  switch (t) {
    case ScaTermination::kConverged: return "converged";
    case ScaTermination::kMaxIterations: return "max_iterations";
    case ScaTermination::kInfeasible: return "infeasible";
    case ScaTermination::kInvalidInput: return "invalid_input";
  }
  return "unknown";
}

ScaOptions ScaOptions::FromScenario(const Scenario& s) {
  ScaOptions o;
  o.surrogate = s.sca_surrogate;
  o.max_iterations = s.sca_max_iterations;
  o.rel_tolerance = s.sca_rel_tolerance;
  return o;
}

bool ScaOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& msg) {
    if (why != nullptr) *why = msg;
    return false;
  };
  if (surrogate != ScaSurrogate::kLetter && surrogate != ScaSurrogate::kProximal) {
    return fail("surrogate = " + std::to_string(static_cast<int>(surrogate)) +
                ": must be letter or proximal");
  }
  if (max_iterations < 1) {
    return fail("max_iterations = " + std::to_string(max_iterations) +
                ": must be an integer >= 1");
  }
  if (!std::isfinite(rel_tolerance) || !(rel_tolerance > 0.0) || !(rel_tolerance < 1.0)) {
    std::ostringstream os;
    os.precision(17);
    os << rel_tolerance;
    return fail("rel_tolerance = " + os.str() + ": must lie in the open interval (0, 1)");
  }
  if (max_restarts < 0) {
    return fail("max_restarts = " + std::to_string(max_restarts) +
                ": must be an integer >= 0");
  }
  return true;
}

ScaOptimizer::ScaOptimizer(const Scenario& scenario, const ScaOptions& options)
    : scenario_(scenario), options_(options) {}

UavPair ScaOptimizer::Solve(const SlotProblem& problem, ScaSummary* summary) const {
  ScaSummary local;
  ScaSummary* sum = summary != nullptr ? summary : &local;
  *sum = ScaSummary();
  const auto t0 = std::chrono::steady_clock::now();
  UavPair result = SafePrevious(problem);
  try {
    result = SolveImpl(problem, sum);
  } catch (const std::exception& e) {
    sum->termination = ScaTermination::kInvalidInput;
    sum->feasible = false;
    sum->message = std::string("internal error: ") + e.what();
    result = SafePrevious(problem);
  } catch (...) {
    sum->termination = ScaTermination::kInvalidInput;
    sum->feasible = false;
    sum->message = "internal error: unknown exception";
    result = SafePrevious(problem);
  }
  sum->solve_time_us = std::chrono::duration<double, std::micro>(
                           std::chrono::steady_clock::now() - t0)
                           .count();
  return result;
}

UavPair ScaOptimizer::SolveImpl(const SlotProblem& problem, ScaSummary* sum) const {
  std::string why;
  if (!options_.IsValid(&why) || !IsValid(problem, &why)) {
    sum->termination = ScaTermination::kInvalidInput;
    sum->feasible = false;
    sum->message = "invalid input: " + why;
    return SafePrevious(problem);
  }
  SlotSca sca(scenario_, options_, problem, sum);
  sca.Analyze();
  sca.SetBlocks();
  const UavPair start = sca.Start();

  UavPair result = start;
  bool converged = true;
  if (sca.NumFree() == 0) {
    sum->crb_history_m2.push_back(sca.evaluator().Crb(start));
    sum->first_feasible_iterate = sca.EnforcedFeasible(start, kAcceptRelTol) ? 0 : -1;
  } else {
    RunResult best = sca.Run(start);
    sum->starts = 1;
    sum->iterations = best.iterations;
    sum->crb_history_m2 = best.history;
    sum->first_feasible_iterate = best.first_feasible;
    int start_index = 0;
    if (!best.found_feasible && sca.plan().has_constructive) {
      RunResult r = sca.Run(sca.plan().constructive);
      ++sum->starts;
      if (r.found_feasible) {
        best = std::move(r);
        start_index = sum->starts - 1;
      }
    }
    // Restarts belong to the proximal scheme; `letter` is the letter's
    // single run from q^0.
    if (best.found_feasible && options_.max_restarts > 0 &&
        options_.surrogate == ScaSurrogate::kProximal) {
      for (const UavPair& s :
           sca.RestartCandidates(best.best, best.best_crb, best.converged)) {
        RunResult r = sca.Run(s);
        ++sum->starts;
        if (r.found_feasible && r.best_crb < best.best_crb) {
          best = std::move(r);
          start_index = sum->starts - 1;
        }
      }
    }
    sum->best_start = start_index;
    if (sum->first_feasible_iterate < 0 && best.found_feasible) {
      // The run from q^0 never met the constraints: report the run whose
      // result is returned (best_start says which).
      sum->iterations = best.iterations;
      sum->crb_history_m2 = best.history;
      sum->first_feasible_iterate = best.first_feasible;
    }
    converged = best.converged;
    if (best.found_feasible) {
      result = best.best;
    } else if (sca.plan().has_constructive &&
               sca.EnforcedFeasible(sca.plan().constructive, kAcceptRelTol)) {
      result = sca.plan().constructive;
    } else {
      result = start;
    }
  }

  const SlotViolations v = sca.evaluator().Violations(result);
  sum->crb_m2 = sca.evaluator().Crb(result);
  sum->feasible = sca.evaluator().IsFeasible(result);
  sum->max_violation_m = v.MaxViolation_m();
  sum->unmet = sum->feasible ? SlotConstraint::kNone : v.Worst();
  if (!sum->feasible && sum->unmet == SlotConstraint::kNone) {
    sum->unmet = SlotConstraint::kSnr;  // only the tolerance-free SNR test fails
  }
  sum->termination = !sum->feasible ? ScaTermination::kInfeasible
                     : converged    ? ScaTermination::kConverged
                                    : ScaTermination::kMaxIterations;
  std::ostringstream os;
  os << "sca " << ToString(options_.surrogate) << ": " << ToString(sum->termination)
     << " after " << sum->iterations << " iterations";
  if (!sum->crb_history_m2.empty()) {
    os << ", CRB " << Sci(sum->crb_history_m2.front()) << " -> " << Sci(sum->crb_m2)
       << " m^2";
  }
  if (!sum->feasible) {
    os << ", unmet " << ToString(sum->unmet) << " by " << Sci(sum->max_violation_m) << " m";
  }
  if (sum->starts > 1) os << ", " << sum->starts << " starts";
  sum->message = os.str();
  return result;
}

}  // namespace bisac
