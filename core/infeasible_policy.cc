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

// 10^exponent, memoized per thread for the last exponent seen by each user
// (one memo per user, so the two factors below do not evict each other; a
// pure memo, so results do not depend on what ran before): the pow was a
// fifth of this policy's cost at every slot that enforces the SNR constraint.
enum class Pow10User { kAmplitude, kDistance };
template <Pow10User kUser>
double Pow10Memo(double exponent) {
  thread_local double last_exponent = 0.0, last_value = 1.0;  // 10^0 = 1 exactly
  if (!(exponent == last_exponent)) {
    last_value = std::pow(10.0, exponent);
    last_exponent = exponent;
  }
  return last_value;
}

// 10^(-margin_db / 20).
double AmplitudeFactor(double margin_db) {
  return Pow10Memo<Pow10User::kAmplitude>(-margin_db / 20.0);
}

// relaxed_threshold's requirement: the best worst-case amplitude best - eps
// lowered by margin_db (SPEC section 4: worst-case SNR = Pt (|h_hat| - eps)^2
// / sigma_c^2); where the worst case is 0 everywhere (best <= eps), the best
// nominal amplitude lowered by margin_db.
double RelaxedNorm(double best, double eps, double margin_db) {
  const double factor = AmplitudeFactor(margin_db);
  return best > eps ? eps + (best - eps) * factor : best * factor;
}

// 10^(margin_db / (10 alpha)).
double DistanceFactor(double margin_db, double alpha) {
  return Pow10Memo<Pow10User::kDistance>(margin_db / (10.0 * alpha));
}

// True when UAV-1's best reachable distance r_best certainly keeps margin_db
// to spare, decided without the gain there: with a gain falling at least as
// d^-alpha (ChannelModel::DecaysAtLeastAsPowerLaw) and Gain(d_max) >=
// (eps + sqrt(t))^2 at the disc's boundary, d_max >= d_best 10^(margin_db /
// (10 alpha)) gives Gain(d_best) >= (eps + sqrt(t))^2 10^(margin_db / 10),
// so |h_hat|_best >= required / f (f = 10^(-margin_db / 20)) and Relaxed's
// eps + (|h_hat|_best - eps) f >= required: the exact test's answer. The
// factor 1 + 1e-9 covers the rounding of the computed gains.
bool MarginCertain(const SlotEvaluator& ev, double r_best, double margin_db) {
  const ChannelModel& ch = ev.channel();
  if (!ev.disc().is_disc || !ch.DecaysAtLeastAsPowerLaw()) return false;
  const double d_best = ch.SlantRange1_m(r_best);  // ChannelNorm's distance
  return ev.disc().d_max_m >=
         d_best * DistanceFactor(margin_db, ch.path_loss_exponent()) * (1.0 + 1e-9);
}

// relaxed_threshold enforces min(gamma_c, Gamma_best - margin_db), Gamma_best
// the best worst-case SNR UAV-1 can reach this slot: relaxed where the robust
// constraint is out of reach (UAV-1 held), and also where it can be met only
// with less than margin_db to spare, so that the enforced requirement, and the
// geometry, are continuous across the feasibility boundary (a slot feasible by
// a hair would otherwise confine UAV-1 to a disc of a few metres about u_hat,
// where its range carries no horizontal information: the least_violation
// collapse, measured at 40 dB in docs/optimizer.md).
std::optional<SlotProblem> Relaxed(const Scenario& s, const SlotEvaluator& ev, const SlotPlan& plan,
                                   double margin_db) {
  const double eps = ev.problem().eps;
  if (plan.snr_held) {
    return WithRequiredNorm(s, ev.problem(),
                            RelaxedNorm(ev.ChannelNorm(HoldDistance_m(ev, plan)), eps, margin_db));
  }
  if (!plan.enforce_snr) return std::nullopt;
  const double r_best = std::isnan(plan.best_snr_distance_m) ? BestReachableDistance_m(ev)
                                                             : plan.best_snr_distance_m;
  if (MarginCertain(ev, r_best, margin_db)) return std::nullopt;  // no gain to evaluate
  const double a = RelaxedNorm(ev.ChannelNorm(r_best), eps, margin_db);
  if (!(a < ev.required_channel_norm())) return std::nullopt;  // margin_db to spare
  return WithRequiredNorm(s, ev.problem(), a);
}

}  // namespace

std::optional<SlotProblem> RelaxedSnrProblem(const Scenario& scenario,
                                             const SlotEvaluator& ev,
                                             const SlotPlan& plan,
                                             const InfeasiblePolicyOptions& options) {
  if (!ev.snr_on()) return std::nullopt;
  if (options.policy == InfeasiblePolicy::kRelaxedThreshold) {
    return Relaxed(scenario, ev, plan, options.margin_db);
  }
  if (!plan.snr_held) return std::nullopt;
  switch (options.policy) {
    case InfeasiblePolicy::kLeastViolation:
    case InfeasiblePolicy::kRelaxedThreshold:
      return std::nullopt;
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
