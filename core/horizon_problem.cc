#include "core/horizon_problem.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "core/channel_error.h"
#include "core/infeasible_policy.h"
#include "core/least_violation_plan.h"
#include "core/random.h"

namespace bisac {
namespace {

// The seed of the per_slot bound's draws at k >= 1 (a stream of its own,
// apart from every episode's, so the truth and measurement draws are those
// of every other scheme).
constexpr std::uint64_t kHorizonEpsSeed = 0x6c6f6f6b61686561ULL;  // "lookahea"

double StepEps(const PlannerContext& c, const SlotModel& model, int k, const Vec2& u_hat,
               const Cov4& prior, const Vec2& q1_prev) {
  const Scenario& s = *c.scenario;
  if (k == 0) return c.eps;
  if (s.channel_error_bound == ChannelErrorBound::kPsi) return EpsFromPsi(s.psi, prior);
  const RandomStream stream(kHorizonEpsSeed, static_cast<std::uint64_t>(c.slot));
  return EpsPerSlot(model.channel(), u_hat, prior.topLeftCorner<2, 2>(), q1_prev,
                    s.confidence_p, stream, static_cast<std::uint64_t>(c.slot + k));
}

InfeasiblePolicyOptions StepPolicy(const Scenario& s, int k) {
  InfeasiblePolicyOptions o;
  o.policy = k == 0 ? s.infeasible_policy : InfeasiblePolicy::kRelaxedThreshold;
  o.margin_db = s.infeasible_margin_db;
  o.slack_m = s.infeasible_slack_m;
  return o;
}

// The step's enforced requirement and disc; *plannable false when step 0 is
// not the all-free, disc-enforced case.
HorizonStep MakeStep(const PlannerContext& c, bool move_uav2, const SlotModel& model,
                     int k, const SlotProblem& base, bool* plannable) {
  const Scenario& s = *c.scenario;
  const SlotEvaluator ev(model, base);
  SlotPlan plan = LeastViolationPlan(ev);
  HorizonStep step;
  step.u_hat = base.u_hat;
  step.eps = base.eps;
  step.enforced = base;
  if (auto relaxed = RelaxedSnrProblem(s, ev, plan, StepPolicy(s, k))) step.enforced = *relaxed;
  const SlotEvaluator enforced(model, step.enforced);
  plan = LeastViolationPlan(enforced);
  const bool disc_ok = !enforced.snr_on() ||
                       (enforced.disc().is_disc && enforced.disc().reachable);
  if (enforced.snr_on() && disc_ok) step.snr_radius_m = enforced.disc().r_max_m;
  if (k == 0) {
    *plannable = disc_ok && !plan.snr_held && plan.free[0] && plan.free[1] == move_uav2;
  }
  return step;
}

}  // namespace

HorizonProblem MakeHorizonProblem(const PlannerContext& c, bool move_uav2,
                                  const SlotModel& model, const HorizonCovariance& cov,
                                  std::span<const UavPair> warm) {
  const Scenario& s = *c.scenario;
  HorizonProblem p;
  p.previous = c.previous;
  p.move_uav2 = move_uav2;
  p.max_step_m = s.max_speed_mps * s.slot_s;
  p.min_separation_m = s.min_separation_m;
  const std::vector<Cov4> priors = cov.Priors(warm);
  for (int k = 0; k < cov.num_steps(); ++k) {
    SlotProblem base = MakeSlotProblem(c, move_uav2);
    base.u_hat = cov.u_hat()[k];
    if (k > 0) base.previous = warm[k - 1];
    if (!move_uav2) base.previous.q2 = c.previous.q2;
    base.eps = StepEps(c, model, k, base.u_hat, priors[k], base.previous.q1);
    base.prior_information = InverseOfPositionBlock(priors[k]);
    p.steps.push_back(MakeStep(c, move_uav2, model, k, base, &p.first_step_plannable));
  }
  return p;
}

double MaxRelativeViolation(const HorizonProblem& p, std::span<const UavPair> plan) {
  double worst = 0.0;
  UavPair prev = p.previous;
  const double l = p.max_step_m, d = p.min_separation_m;
  for (int k = 0; k < p.num_steps(); ++k) {
    const UavPair& q = plan[k];
    worst = std::max(worst, ((q.q1 - prev.q1).norm() - l) / l);
    if (p.move_uav2) {
      worst = std::max(worst, ((q.q2 - prev.q2).norm() - l) / l);
    } else {
      worst = std::max(worst, (q.q2 - p.previous.q2).norm() / std::max(1.0, p.previous.q2.norm()));
    }
    if (d > 0.0) worst = std::max(worst, (d - (q.q1 - q.q2).norm()) / d);
    const double r = p.steps[k].snr_radius_m;
    if (std::isfinite(r)) worst = std::max(worst, ((q.q1 - p.steps[k].u_hat).norm() - r) / r);
    prev = q;
  }
  return std::isnan(worst) ? std::numeric_limits<double>::infinity() : worst;
}

}  // namespace bisac
