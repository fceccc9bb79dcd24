// The K-slot problem of the `lookahead` planner (SPEC section 6, "lookahead"):
//
//   minimize   sum_k trace(M+(k)_pos)                  (horizon_covariance.h)
//   subject to |q_m[k] - q_m[k-1]| <= Vmax dT          (q[-1] = q[n-1]; every k)
//              |q1[k] - q2[k]| >= d_min
//              |q1[k] - u_hat[k]| <= r_k               the robust SNR disc (section 4)
//
// r_k is the disc of the requirement the infeasibility policy enforces at a
// slot (infeasible_policy.h): at k = 0 the scenario's policy on the slot's own
// problem (eps_0 = eps_n); at k >= 1 relaxed_threshold, with
// eps_k = psi |M-(k)|_F (or the per_slot bound) and Gamma_best,k taken along
// the warm-start plan (M-(k) from its recursion, UAV-1's reach from its
// previous step), held fixed during the solve so that each step's
// constraints involve that step's positions only.
#ifndef BISAC_CORE_HORIZON_PROBLEM_H_
#define BISAC_CORE_HORIZON_PROBLEM_H_

#include <limits>
#include <span>
#include <vector>

#include "core/horizon_covariance.h"
#include "core/measurement.h"
#include "core/planner.h"
#include "core/slot_problem.h"

namespace bisac {

struct HorizonStep {
  Vec2 u_hat = Vec2::Zero();  // u_hat[n+k] [m]
  double eps = 0.0;           // eps_k
  // The enforced robust-SNR disc's radius about u_hat [m]; +inf: none
  // (gamma_c off, or at k >= 1 a requirement whose set is not a disc).
  double snr_radius_m = std::numeric_limits<double>::infinity();
  // The step's slot problem with the enforced requirement (eps' = 0 and
  // gamma_c' where the policy relaxed it), previous = the warm start's.
  SlotProblem enforced;
};

struct HorizonProblem {
  std::vector<HorizonStep> steps;           // k = 0..K-1
  UavPair previous{Vec2::Zero(), Vec2::Zero()};  // q[n-1] [m]
  bool move_uav2 = true;                    // false: UAV-2 held at previous.q2
  double max_step_m = 10.0;                 // Vmax dT [m]
  double min_separation_m = 40.0;           // d_min [m]
  // Step 0 is the policy's "every movable UAV optimized, the SNR disc
  // enforced" case; false (separation out of reach, UAV-1 held by
  // least_violation, an SNR set that is not a disc): the planner flies the
  // greedy slot solve instead.
  bool first_step_plannable = true;

  int num_steps() const { return static_cast<int>(steps.size()); }
};

// The problem at the context's slot for K steps along the warm-start plan
// (warm.size() == K); cov gives u_hat[k] and M-(k).
HorizonProblem MakeHorizonProblem(const PlannerContext& context, bool move_uav2,
                                  const SlotModel& model, const HorizonCovariance& cov,
                                  std::span<const UavPair> warm);

// The largest relative violation of the problem's constraints by a plan:
// mobility (|dq| - L) / L, separation (d_min - |q1 - q2|) / d_min, SNR
// (|q1 - u_hat| - r) / r, a held UAV-2 |q2 - p2| / max(1, |p2|); 0 when all
// are met. Feasible: <= kSlotFeasibilityRelTol (1e-9).
double MaxRelativeViolation(const HorizonProblem& p, std::span<const UavPair> plan);

}  // namespace bisac

#endif  // BISAC_CORE_HORIZON_PROBLEM_H_
