// A planner: the trajectory policy of one scheme (SPEC section 6, "Planners").
// At slot n >= 2 it is given the slot context -- the predicted target
// u_hat[n|n-1] and covariance M[n|n-1] (eq. 11-12), the channel-error bound
// eps_n (section 3), the previous positions q_m[n-1] and the scenario -- and
// returns q[n] with a PlannerSummary of what it did. The letter's schemes
// (static, semi_dynamic f1/f2, maneuverable, non_robust) are planners, and so
// is `geometric` (a closed-form baseline beyond the letter); a user's planner
// is one more file registered by name (core/planner_registry.h,
// docs/extending.md) and is scored beside them on the same draws.
//
// The objective (SPEC section 5, "Objective"; `objective = crb | pcrb`):
//   crb:   CRB(u_hat; q) = trace(P^-1)                           (eq. 24)
//   pcrb:  trace((A + P)^-1),  A = (M[n|n-1]_pos)^-1             [m^2]
// A is the inverse of the 2x2 position block of M[n|n-1] (the Schur
// complement of the 4x4 prior information: the velocity block carries no
// measurement information). PriorInformation() and ObjectiveValue() below are
// what the SCA planners hand the optimizer and what the episode records.
#ifndef BISAC_CORE_PLANNER_H_
#define BISAC_CORE_PLANNER_H_

#include <cstdint>
#include <string>
#include <vector>

#include "core/crb.h"
#include "core/geometry.h"
#include "core/measurement.h"
#include "core/scenario.h"
#include "core/slot_problem.h"

namespace bisac {

// What a planner carries from one slot of an episode to the next: the
// receding-horizon planner's last plan q[n-1..n+K-2] (SPEC section 6,
// "lookahead"), its warm start. The episode owns one per run, empty at slot
// 2; planners that plan one slot ignore it.
struct PlannerMemory {
  std::vector<UavPair> plan;  // [m]
};

// What a planner knows at slot n (n >= 2).
struct PlannerContext {
  int slot = 2;                             // n, 1-based
  Vec2 u_hat = Vec2::Zero();                // u_hat[n|n-1] [m]
  Cov4 m_pred = Cov4::Identity();           // M[n|n-1] [m^2, m^2/s, m^2/s^2]
  double eps = 0.0;                         // eps_n (0 for a non-robust planner)
  UavPair previous{Vec2::Zero(), Vec2::Zero()};  // q_m[n-1] [m]
  const Scenario* scenario = nullptr;       // the episode's scenario (never null)
  // The trial of the episode (Episode::Run's `trial`): for planners that must
  // say where they are (a Python planner's error names it); a planner's q[n]
  // must not depend on it.
  std::uint64_t trial = 0;
  // x_hat[n|n-1], the whole predicted state (its position is u_hat) [m, m/s];
  // what a planner that predicts further (lookahead, G^k x_hat) needs.
  State x_pred = State::Zero();
  // The episode's memory for this planner; null when the caller keeps none
  // (the lookahead planner then warm-starts from holding the positions).
  PlannerMemory* memory = nullptr;
};

// What a planner did at one slot.
struct PlannerSummary {
  int iterations = 0;            // optimizer iterations (0: closed form)
  bool feasible = true;          // q[n] meets every original constraint (section 5)
  SlotConstraint unmet = SlotConstraint::kNone;  // the constraint missed most
  double max_violation_m = 0.0;  // by how much [m] (SlotViolations)
  double solve_time_us = 0.0;    // wall time of Plan [us]
  std::vector<double> crb_history_m2;  // objective at each iterate (optimizers)
  // Fallbacks the planner took in this slot: geometric, its step 4 (the
  // previous positions replace a projection that missed a constraint); the
  // SCA planners, subproblems that Newton left unsolved and TinySolver was
  // run on (sca_subproblem.h).
  int fallbacks = 0;
};

// The interface. Plan() must be thread-safe: the runner calls one planner
// object from many threads, so keep per-slot state in locals, none in members.
class Planner {
 public:
  virtual ~Planner() = default;

  // q[1], the positions at slot 1 (default: the scenario's q1[1], q2[1]).
  virtual UavPair Start(const Scenario& s) const { return {s.uav1_start_m, s.uav2_start_m}; }

  // False when the planner trusts h_hat (the non_robust ablation): the
  // episode then sets eps_n = 0 instead of the channel-error bound.
  virtual bool robust() const { return true; }

  // q[n] for the slot context; never NaN. Fill *summary (never null).
  virtual UavPair Plan(const PlannerContext& context, PlannerSummary* summary) const = 0;
};

// The slot problem of the context (eq. 23a-d): mobility Vmax dT, separation
// d_min, gamma_c and eps_n from the context, UAV-1 moved, UAV-2 moved when
// move_uav2, and the objective's prior information A (PriorInformation:
// zero for crb, (M[n|n-1]_pos)^-1 for pcrb).
SlotProblem MakeSlotProblem(const PlannerContext& context, bool move_uav2);

// A = (M_pos)^-1 [1/m^2] of a 2x2 position covariance, by the adjugate
// (off-diagonal taken as the mean of the two, so A is exactly symmetric);
// zero when the block is not positive definite or not finite.
Mat2 InverseOfPositionCov(const Mat2& m_pos);
// The same for the position block of a 4x4 prediction covariance.
Mat2 InverseOfPositionBlock(const Cov4& m_pred);

// The prior information the scenario's objective puts into the slot problem
// (SlotProblem::prior_information): zero for `crb`, InverseOfPositionBlock
// for `pcrb`.
Mat2 PriorInformation(const Scenario& s, const Cov4& m_pred);

// trace((A + P)^-1) [m^2] for the FIM entries of eq. 20-22 and a symmetric
// prior information A; +inf when A + P is singular. With A = 0 it is
// CrbOfFim(fim), eq. 19.
double PriorAwareCrb(const Fim2& fim, const Mat2& prior_information);

// The scenario's objective at positions q for the prediction (u_hat, m_pred):
// crb: CRB(u_hat; q) (eq. 24, the same bits as CrbModel::Crb); pcrb:
// PriorAwareCrb(Fim(u_hat; q), (M_pos)^-1) [m^2].
double ObjectiveValue(const Scenario& s, const CrbModel& crb, const Vec2& u_hat,
                      const Cov4& m_pred, const UavPair& q);

}  // namespace bisac

#endif  // BISAC_CORE_PLANNER_H_
