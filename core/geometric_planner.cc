// `geometric` (SPEC section 6, beyond the letter): a closed-form heuristic
// baseline, no optimizer. It answers "what does the SCA buy over a rule of
// thumb".
//
// The unconstrained optimal geometry about u_hat: the information of leg m
// along its own direction is w_m r^2 = kappa r^2 / (r^2 + H_m^2)^3 (eq. 20-22
// with w_m = kappa / d^6), largest at the horizontal distance r*_m = H_m/sqrt(2);
// two orthogonal legs make the FIM diagonal in their frame, so
// CRB = 1/I1 + 1/I2 and each term is least on its own. Hence the targets
//   t_m = u_hat + (H_m/sqrt(2)) (cos phi_m, sin phi_m),  |phi_1 - phi_2| = 90 deg.
//
// Bearings (the choice this file makes): keep the bisector of the UAVs'
// current bearings about u_hat, beta_m = atan2(p_m - u_hat), and each UAV's
// side of it: with delta = wrap(beta_1 - beta_2) in (-pi, pi] and
// s = sign(delta) (+1 when delta = 0),
//   phi_1 = beta_2 + delta/2 + s pi/4,   phi_2 = beta_2 + delta/2 - s pi/4.
// The UAVs rotate symmetrically to 90 degrees apart, the smallest joint turn.
//
// Step and projection: each UAV moves toward t_m by at most Vmax dT
// (c_m = p_m + min(1, Vmax dT / |t_m - p_m|) (t_m - p_m)), then q is the
// point nearest c of the constraint set, found in closed form (NearestPoint):
//   1. UAV-1 onto its mobility disc intersected with the robust SNR set
//      (rotationally symmetric about u_hat: the disc r <= r_max of
//      SlotEvaluator, or its intervals of r when not a disc);
//   2. when |q1 - q2| < d_min, UAV-2 onto its mobility disc outside the
//      d_min circle about q1; if none, UAV-1 onto its set outside the circle
//      about q2;
//   3. when the SNR set misses UAV-1's mobility disc, UAV-1 steps by Vmax dT
//      toward the nearest SNR-feasible distance (unreachable: it keeps c_1),
//      and the slot is flagged;
//   4. a result that still misses a constraint while the previous positions
//      meet all of them is replaced by the previous positions (counted in
//      PlannerSummary::fallbacks).
// The objective field is ignored (the geometry is the CRB's; pcrb shifts the
// optimum toward the prior's weak axis, which this rule does not model).
#include <chrono>
#include <cmath>
#include <optional>
#include <vector>

#include "core/builtin_planners.h"
#include "core/slot_problem.h"

namespace bisac {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Candidates are accepted to this relative tolerance, well inside the
// contract's 1e-9 (kSlotFeasibilityRelTol): circle intersections carry a few ulp.
constexpr double kTol = 1e-12;

struct Circle {
  Vec2 center;
  double radius_m;
};

// The nearest point to x of a set whose boundary lies on the given circles
// and which `inside` tests. The nearest point is x itself, or on one boundary
// arc (then it is x's radial projection onto that circle), or at a corner
// (two circles' intersection): those are the candidates. nullopt: empty set.
template <typename Inside>
std::optional<Vec2> NearestPoint(const Vec2& x, const std::vector<Circle>& circles,
                                 const Inside& inside) {
  std::vector<Vec2> candidates = {x};
  for (const Circle& c : circles) {
    const Vec2 d = x - c.center;
    const double n = d.norm();
    candidates.push_back(n > 0.0 ? Vec2(c.center + c.radius_m / n * d)
                                 : Vec2(c.center + Vec2(c.radius_m, 0.0)));
  }
  for (std::size_t i = 0; i < circles.size(); ++i) {
    for (std::size_t j = i + 1; j < circles.size(); ++j) {
      const Circle& a = circles[i];
      const Circle& b = circles[j];
      const Vec2 ab = b.center - a.center;
      const double d = ab.norm();
      if (!(d > 0.0) || d > a.radius_m + b.radius_m ||
          d < std::abs(a.radius_m - b.radius_m)) {
        continue;
      }
      const double along = (a.radius_m * a.radius_m - b.radius_m * b.radius_m + d * d) / (2 * d);
      const double h = std::sqrt(std::max(0.0, a.radius_m * a.radius_m - along * along));
      const Vec2 e = ab / d, perp(-e.y(), e.x());
      candidates.push_back(a.center + along * e + h * perp);
      candidates.push_back(a.center + along * e - h * perp);
    }
  }
  std::optional<Vec2> best;
  for (const Vec2& c : candidates) {
    if (c.allFinite() && inside(c) && (!best || (c - x).norm() < (*best - x).norm())) best = c;
  }
  return best;
}

class GeometricPlanner : public Planner {
 public:
  UavPair Plan(const PlannerContext& c, PlannerSummary* summary) const override {
    const auto start = std::chrono::steady_clock::now();
    const Scenario& s = *c.scenario;
    const SlotProblem problem = MakeSlotProblem(c, /*move_uav2=*/true);
    const SlotEvaluator eval(s, problem);
    UavPair q = Project(Step(c, s, problem.max_step_m), problem, eval);
    int fallbacks = 0;
    if (!eval.IsFeasible(q) && eval.IsFeasible(c.previous)) {  // step 4
      q = c.previous;
      fallbacks = 1;
    }

    const SlotViolations v = eval.Violations(q);
    summary->iterations = 0;
    summary->fallbacks = fallbacks;
    summary->feasible = eval.IsFeasible(q);
    summary->unmet = summary->feasible ? SlotConstraint::kNone : v.Worst();
    summary->max_violation_m = v.MaxViolation_m();
    summary->solve_time_us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
    return q;
  }

 private:
  // c_m: each UAV's step toward its target t_m, at most max_step.
  static UavPair Step(const PlannerContext& c, const Scenario& s, double max_step) {
    const Vec2 r1 = c.previous.q1 - c.u_hat, r2 = c.previous.q2 - c.u_hat;
    const double beta1 = std::atan2(r1.y(), r1.x()), beta2 = std::atan2(r2.y(), r2.x());
    const double delta = std::remainder(beta1 - beta2, 2 * kPi);
    const double side = delta >= 0.0 ? 1.0 : -1.0;
    const double mid = beta2 + 0.5 * delta;
    auto toward = [&](const Vec2& p, double phi, double altitude_m) {
      const Vec2 t = c.u_hat + altitude_m / std::sqrt(2.0) * Vec2(std::cos(phi), std::sin(phi));
      const Vec2 d = t - p;
      const double n = d.norm();
      return n <= max_step ? t : Vec2(p + max_step / n * d);
    };
    return {toward(c.previous.q1, mid + side * kPi / 4, s.altitude1_m),
            toward(c.previous.q2, mid - side * kPi / 4, s.altitude2_m)};
  }

  // Steps 1-3 of the header.
  static UavPair Project(const UavPair& target, const SlotProblem& p, const SlotEvaluator& eval) {
    const double step = p.max_step_m, dmin = p.min_separation_m;
    auto in_disc = [&](const Vec2& x, const Vec2& center) {
      return (x - center).norm() <= step * (1 + kTol);
    };
    auto snr_ok = [&](const Vec2& x) {
      const double r = (x - p.u_hat).norm();
      for (const auto& [lo, hi] : eval.snr_intervals_m()) {
        if (r >= lo * (1 - kTol) && r <= hi * (1 + kTol)) return true;
      }
      return false;
    };
    auto apart = [&](const Vec2& x, const Vec2& other) {
      return (x - other).norm() >= dmin * (1 - kTol);
    };
    std::vector<Circle> set1 = {{p.previous.q1, step}};
    for (const auto& [lo, hi] : eval.snr_intervals_m()) {
      if (lo > 0.0) set1.push_back({p.u_hat, lo});
      if (std::isfinite(hi)) set1.push_back({p.u_hat, hi});
    }
    UavPair q = target;
    if (auto q1 = NearestPoint(target.q1, set1, [&](const Vec2& x) {
          return in_disc(x, p.previous.q1) && snr_ok(x);
        })) {
      q.q1 = *q1;
    } else if (!eval.snr_intervals_m().empty()) {  // step 3
      const Vec2 offset = p.previous.q1 - p.u_hat;
      const double r = offset.norm();
      double move = INFINITY;  // signed: < 0 toward u_hat
      for (const auto& [lo, hi] : eval.snr_intervals_m()) {
        const double m = r > hi ? hi - r : lo - r;
        if (std::abs(m) < std::abs(move)) move = m;
      }
      const Vec2 out = r > 0.0 ? Vec2(offset / r) : Vec2(1.0, 0.0);
      q.q1 = p.previous.q1 + std::copysign(std::min(step, std::abs(move)), move) * out;
    }
    if (apart(q.q1, q.q2)) return q;
    if (auto q2 = NearestPoint(target.q2, {{p.previous.q2, step}, {q.q1, dmin}},
                               [&](const Vec2& x) {
                                 return in_disc(x, p.previous.q2) && apart(x, q.q1);
                               })) {
      q.q2 = *q2;
      return q;
    }
    set1.push_back({q.q2, dmin});
    if (auto q1 = NearestPoint(target.q1, set1, [&](const Vec2& x) {
          return in_disc(x, p.previous.q1) && snr_ok(x) && apart(x, q.q2);
        })) {
      q.q1 = *q1;
    }
    return q;
  }
};

}  // namespace

std::unique_ptr<Planner> MakeGeometricPlanner(const Scenario&) {
  return std::make_unique<GeometricPlanner>();
}

}  // namespace bisac
