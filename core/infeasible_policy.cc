#include "core/infeasible_policy.h"

#include <algorithm>
#include <cmath>

#include "core/least_violation_plan.h"

namespace bisac {
namespace {

// The problem with the robust requirement replaced by |h_hat| >= a [1];
// nullopt (keep least_violation) when a^2 Pt / sigma_c^2 leaves the doubles.
std::optional<SlotProblem> WithRequiredNorm(const Scenario& s, const SlotProblem& p, double a) {
  SlotProblem out = p;
  out.eps = 0.0;
  const double pt_w = DbmToWatt(s.tx_power_dbm), noise_w = DbmToWatt(s.comm_noise_dbm);
  const double gamma_db = 10.0 * std::log10(a * a * pt_w / noise_w);
  if (!std::isfinite(gamma_db)) return std::nullopt;
  out.snr_threshold_db = gamma_db;
  return out;
}

double HoldDistance_m(const SlotEvaluator& ev, const SlotPlan& plan) {
  return (plan.fixed.q1 - ev.problem().u_hat).norm();
}

// relaxed_threshold: best worst-case amplitude |h_hat|_best - eps lowered by
// margin_db (SPEC section 4: worst-case SNR = Pt (|h_hat| - eps)^2 / sigma_c^2).
std::optional<SlotProblem> Relaxed(const Scenario& s, const SlotEvaluator& ev, const SlotPlan& plan,
                    double margin_db) {
  const double best = ev.ChannelNorm(HoldDistance_m(ev, plan));
  const double eps = ev.problem().eps;
  const double factor = std::pow(10.0, -margin_db / 20.0);
  const double a = best > eps ? eps + (best - eps) * factor : best * factor;
  return WithRequiredNorm(s, ev.problem(), a);
}

}  // namespace

std::optional<SlotProblem> RelaxedSnrProblem(const Scenario& scenario,
                                             const SlotEvaluator& ev,
                                             const SlotPlan& plan,
                                             const InfeasiblePolicyOptions& options) {
  if (!plan.snr_held || !ev.snr_on()) return std::nullopt;
  switch (options.policy) {
    case InfeasiblePolicy::kLeastViolation:
      return std::nullopt;
    case InfeasiblePolicy::kRelaxedThreshold:
      return Relaxed(scenario, ev, plan, options.margin_db);
    case InfeasiblePolicy::kNominal: {
      SlotProblem nominal = ev.problem();
      nominal.eps = 0.0;
      const SlotEvaluator nominal_ev(scenario, nominal);
      if (!LeastViolationPlan(nominal_ev).snr_held) return nominal;
      return Relaxed(scenario, ev, plan, options.margin_db);
    }
    case InfeasiblePolicy::kDistanceSlack: {
      const double r = HoldDistance_m(ev, plan);
      const double a = std::min(ev.ChannelNorm(r), ev.ChannelNorm(r + options.slack_m));
      return WithRequiredNorm(scenario, ev.problem(), a);
    }
  }
  return std::nullopt;
}

}  // namespace bisac
