// The infeasibility policies of SPEC section 5 ("Infeasibility policy",
// issue 12): what the SCA optimizes at a slot whose robust SNR constraint
// cannot be met. Mobility and separation are never relaxed (the plan of
// least_violation_plan.h already puts them first); only the SNR requirement
// the iterations enforce is replaced, and the slot is still judged against
// the original robust constraint (flagged infeasible, with the unmet
// constraint and by how much, by the caller).
//
//  * least_violation: UAV-1 held at the point of least SNR violation (over
//    u_hat when even the zenith misses: no horizontal information).
//  * relaxed_threshold (the default): gamma_c replaced by
//    min(gamma_c, Gamma_best - margin_db), Gamma_best the best worst-case SNR
//    UAV-1 can reach this slot, i.e. |h_hat| >= eps + (|h_hat|_best - eps)
//    10^(-margin/20) (SPEC section 4's closed form) wherever that is below the
//    robust requirement: at every slot where the constraint is out of reach,
//    and at those where it can be met only with less than margin_db to spare
//    (so the requirement is continuous across the feasibility boundary; such
//    a slot may end below gamma_c and is then flagged). Where eps >=
//    |h_hat|_best (the worst case is 0 everywhere), the best nominal SNR minus
//    margin_db, |h_hat| >= |h_hat|_best 10^(-margin/20).
//  * nominal: the eps = 0 constraint |h_hat| >= sqrt(gamma_c sigma_c^2/Pt)
//    when it can be met, else relaxed_threshold.
//  * distance_slack: UAV-1 within slack_m beyond the least-violation
//    distance r_lv, i.e. |h_hat| >= min(|h_hat|(r_lv), |h_hat|(r_lv + slack)).
//
// Each relaxed requirement is written as a plain requirement on |h_hat|
// (eps' = 0, gamma_c' = a'^2 Pt / sigma_c^2): the SCA's SNR disc depends on
// (eps, gamma_c) only through eps + sqrt(gamma_c sigma_c^2 / Pt).
#ifndef BISAC_CORE_INFEASIBLE_POLICY_H_
#define BISAC_CORE_INFEASIBLE_POLICY_H_

#include <optional>

#include "core/scenario.h"
#include "core/slot_plan.h"
#include "core/slot_problem.h"

namespace bisac {

struct InfeasiblePolicyOptions {
  InfeasiblePolicy policy = InfeasiblePolicy::kRelaxedThreshold;
  double margin_db = 1.0;  // relaxed_threshold's margin [dB], >= 0
  double slack_m = 10.0;   // distance_slack's slack [m], >= 0
};

// The problem whose constraints the SCA enforces at a slot where
// LeastViolationPlan(ev) held UAV-1 (plan.snr_held), or, for
// relaxed_threshold, where it met the robust constraint with less than
// margin_db to spare; nullopt when the policy keeps the plan (least_violation,
// or a slot the policy does not relax).
std::optional<SlotProblem> RelaxedSnrProblem(const Scenario& scenario,
                                             const SlotEvaluator& ev,
                                             const SlotPlan& plan,
                                             const InfeasiblePolicyOptions& options);

}  // namespace bisac

#endif  // BISAC_CORE_INFEASIBLE_POLICY_H_
