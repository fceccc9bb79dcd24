#include "core/least_violation_plan.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace bisac {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// How far each UAV can move this slot [m] (0: held).
struct StepRadii {
  bool free1 = false, free2 = false;
  double r1 = 0.0, r2 = 0.0;
};

StepRadii StepRadiiOf(const SlotProblem& prob) {
  StepRadii out;
  out.free1 = prob.move_uav1 && prob.max_step_m > 0.0;
  out.free2 = prob.move_uav2 && prob.max_step_m > 0.0;
  out.r1 = out.free1 ? prob.max_step_m : 0.0;
  out.r2 = out.free2 ? prob.max_step_m : 0.0;
  return out;
}

// The extreme horizontal distances to u_hat reachable by UAV-1 over
// {q1 in its mobility disc, |q1 - p2| >= d_min - r2}, and where.
struct DistanceRange {
  double lo = kInf, hi = -1.0;
  Vec2 q_lo = Vec2::Zero(), q_hi = Vec2::Zero();
};

DistanceRange ReachableDistances(const SlotProblem& p, double r1, double r2,
                                 const Vec2& apart) {
  const Vec2 p1 = p.previous.q1, p2 = p.previous.q2, u = p.u_hat;
  const double rho_x = p.min_separation_m - r2;
  std::array<Vec2, 6> cand;  // on the stack: this runs at every slot
  int n = 0;
  cand[n++] = p1 + std::min(r1, (u - p1).norm()) * UnitOr(u - p1, apart);
  cand[n++] = p1 + r1 * UnitOr(p1 - u, apart);
  if (rho_x > 0.0) {
    const Vec2 dir = UnitOr(u - p2, apart);
    cand[n++] = p2 + rho_x * dir;
    cand[n++] = p2 - rho_x * dir;
    n += CircleIntersections(p1, r1, p2, rho_x, &cand[n]);
  }
  DistanceRange out;
  out.q_lo = out.q_hi = p1 + r1 * apart;
  for (int i = 0; i < n; ++i) {
    const Vec2& c = cand[i];
    const bool valid = (c - p1).norm() <= r1 * (1.0 + 1e-12) + 1e-12 &&
                       (rho_x <= 0.0 || (c - p2).norm() >= rho_x * (1.0 - 1e-12));
    if (!valid) continue;
    const double r = (c - u).norm();
    if (r < out.lo) { out.lo = r; out.q_lo = c; }
    if (r > out.hi) { out.hi = r; out.q_hi = c; }
  }
  if (!(out.hi >= 0.0)) {  // numerically empty: use the max-separation point
    out.lo = out.hi = (out.q_lo - u).norm();
  }
  return out;
}

}  // namespace

Vec2 UnitOr(const Vec2& v, const Vec2& fallback) {
  const double n = v.norm();
  if (n > 0.0 && std::isfinite(n)) return v / n;
  const double f = fallback.norm();
  if (f > 0.0 && std::isfinite(f)) return fallback / f;
  return Vec2(1.0, 0.0);
}

namespace {

// BestReachableDistance_m over the reachable range.
double BestDistanceOf(const SlotEvaluator& ev, const DistanceRange& range) {
  if (ev.disc().is_disc) return range.lo;
  return ev.ChannelNorm(range.hi) > ev.ChannelNorm(range.lo) ? range.hi : range.lo;
}

}  // namespace

double BestReachableDistance_m(const SlotEvaluator& ev) {
  const SlotProblem& prob = ev.problem();
  const StepRadii step = StepRadiiOf(prob);
  const Vec2 apart = UnitOr(prob.previous.q1 - prob.previous.q2, Vec2(1.0, 0.0));
  return BestDistanceOf(ev, ReachableDistances(prob, step.r1, step.r2, apart));
}

SlotPlan LeastViolationPlan(const SlotEvaluator& ev) {
  const SlotProblem& prob = ev.problem();
  const double dmin = prob.min_separation_m;
  const StepRadii step = StepRadiiOf(prob);
  const bool free1 = step.free1, free2 = step.free2;
  const double r1 = step.r1, r2 = step.r2;
  SlotPlan plan;
  plan.free = {free1, free2};
  plan.fixed = prob.previous;
  plan.enforce_separation = dmin > 0.0;
  // A disc truncated beyond UAV-1's reach (SnrDiscExtent::kWithinReach):
  // the constraint holds wherever UAV-1 can be, so there is no SNR choice
  // to make, as with gamma_c off.
  plan.enforce_snr = ev.snr_on() && free1 && !ev.disc().truncated;
  const Vec2 p1 = prob.previous.q1, p2 = prob.previous.q2;
  const Vec2 apart = UnitOr(p1 - p2, Vec2(1.0, 0.0));
  // (1) Separation alone cannot be met: fly apart.
  if (dmin > 0.0 && (p1 - p2).norm() + r1 + r2 <= dmin * (1.0 + 1e-9)) {
    plan.fixed.q1 = p1 + r1 * apart;
    plan.fixed.q2 = p2 - r2 * apart;
    plan.free = {false, false};
    plan.enforce_separation = plan.enforce_snr = false;
    return plan;
  }
  auto q2_for = [&](const Vec2& q1) {
    if ((q1 - p2).norm() >= dmin) return p2;
    return Vec2(p2 + r2 * UnitOr(p2 - q1, -apart));
  };
  // (2) No SNR choice to make.
  if (!plan.enforce_snr) {
    plan.has_constructive = true;
    plan.constructive.q1 = p1 + r1 * apart;
    plan.constructive.q2 = q2_for(plan.constructive.q1);
    return plan;
  }
  // (3) UAV-1 free with the SNR constraint.
  const DistanceRange range = ReachableDistances(prob, r1, r2, apart);
  plan.best_snr_distance_m = BestDistanceOf(ev, range);
  const auto intervals = ev.snr_intervals_m();
  bool feasible = false;
  Vec2 hold = range.q_lo;
  if (ev.disc().is_disc) {
    feasible = !intervals.empty() && range.lo <= intervals[0].second * (1.0 - 1e-9);
  } else {
    for (const auto& [lo, hi] : intervals) {
      if (lo < range.hi * (1.0 - 1e-9) && hi > range.lo * (1.0 + 1e-9) + 1e-9) feasible = true;
    }
    if (ev.SnrDistanceViolation_m(range.hi) < ev.SnrDistanceViolation_m(range.lo)) {
      hold = range.q_hi;
    }
  }
  if (feasible) {
    const double v_lo = ev.SnrDistanceViolation_m(range.lo);
    const double v_hi = ev.SnrDistanceViolation_m(range.hi);
    if (v_lo <= 0.0 || v_hi <= 0.0) {
      plan.has_constructive = true;
      plan.constructive.q1 = v_lo <= 0.0 ? range.q_lo : range.q_hi;
      plan.constructive.q2 = q2_for(plan.constructive.q1);
    }
    return plan;
  }
  // The SNR constraint cannot be met (or only at a single point): hold
  // UAV-1 at the least-violation point, optimize UAV-2.
  plan.free[0] = false;
  plan.fixed.q1 = hold;
  plan.enforce_snr = false;
  plan.snr_held = true;
  plan.has_constructive = true;
  plan.constructive.q1 = hold;
  plan.constructive.q2 = free2 ? q2_for(hold) : p2;
  return plan;
}

}  // namespace bisac
