// `lookahead`, `lookahead_semi_dynamic_f1`, `lookahead_semi_dynamic_f2` (SPEC
// section 6, "lookahead: planning ahead"; beyond the letter): at slot n plan
// q[n..n+K-1] (K = horizon_slots, cut at slot N) against the K-slot problem
// (horizon_problem.h), fly q[n], plan again at n + 1.
//
//  * K = 1 (and the last slot of an episode) is the greedy slot solve of
//    the maneuverable (semi-dynamic) scheme with objective = pcrb, run by its
//    own code (ScaPlanner): the position block of M+(0) is
//    ((M-(0)_pos)^-1 + P)^-1, the pcrb objective.
//  * Warm start: the previous slot's plan shifted by one (its last step
//    repeated), from holding the positions at the first planned slot or
//    when the memory does not continue the flown positions; a second start
//    is the greedy pcrb rollout along the horizon (each step the slot SCA
//    on that step's enforced problem), so the plan's objective is never
//    above the greedy rollout's; with UAV-2 held, random-walk starts too.
//  * Infeasible slots follow the infeasibility policy for the horizon's
//    first slot: where the policy does not optimize every movable UAV with
//    the SNR disc enforced (separation out of reach, least_violation's
//    hold), or where the solver returns no plan meeting every constraint,
//    the slot is the greedy slot solve's.
#ifndef BISAC_CORE_LOOKAHEAD_PLANNER_H_
#define BISAC_CORE_LOOKAHEAD_PLANNER_H_

#include <optional>
#include <vector>

#include "core/horizon_covariance.h"
#include "core/horizon_problem.h"
#include "core/horizon_solver.h"
#include "core/planner.h"
#include "core/sca_optimizer.h"
#include "core/sca_planner.h"
#include "core/scenario.h"
#include "core/slot_problem.h"

namespace bisac {

struct LookaheadPlannerOptions {
  bool move_uav2 = true;              // false: UAV-2 held (semi-dynamic)
  std::optional<Vec2> uav2_start_m;   // as ScaPlannerOptions
  HorizonSolverOptions solver;
  // UAV-2 held: this many extra random-walk starts for UAV-1
  // (lookahead_planner.cc, RandomWalkStarts). With the two starts alone 25 of
  // 50 held-UAV-2 horizons ended 0.3-9 % above the multi-start reference
  // (tests/horizon_solver_test.cc); six straight-flight starts left 14, these
  // 12 leave 12 (30 of 200): not certified.
  int random_starts = 12;
};

// What one slot's plan was (tests and the benchmark read it).
struct LookaheadResult {
  std::vector<UavPair> plan;  // q[n..n+K-1]; one entry when the greedy slot flew
  bool greedy = false;        // the slot is the greedy solve's (K = 1, end, fallback)
  double objective_m2 = 0.0;  // J of the plan (NaN when greedy)
  HorizonProblem problem;     // what was solved (empty steps when greedy by K)
};

class LookaheadPlanner : public Planner {
 public:
  LookaheadPlanner(const Scenario& scenario, const LookaheadPlannerOptions& options);

  UavPair Start(const Scenario& s) const override { return greedy_.Start(s); }
  UavPair Plan(const PlannerContext& context, PlannerSummary* summary) const override;

  // The slot's plan with the warm start `warm` (empty: from the memory rule
  // above, which Plan applies), without timing.
  LookaheadResult PlanHorizon(const PlannerContext& context, std::vector<UavPair> warm,
                              PlannerSummary* summary) const;

  int horizon_slots() const { return horizon_slots_; }
  // The greedy pcrb rollout along a problem's steps (the second start).
  std::vector<UavPair> Rollout(const HorizonProblem& problem, const HorizonCovariance& cov) const;

 private:
  std::vector<UavPair> WarmStart(const PlannerContext& context, int k) const;
  void Judge(const PlannerContext& context, const UavPair& q, PlannerSummary* summary) const;

  LookaheadPlannerOptions options_;
  int horizon_slots_;
  Scenario pcrb_scenario_;   // the scenario with objective = pcrb
  ScaPlanner greedy_;        // K = 1: the maneuverable / semi-dynamic scheme's code
  ScaOptimizer optimizer_;   // the rollout's slot solves
  SlotModel model_;
};

}  // namespace bisac

#endif  // BISAC_CORE_LOOKAHEAD_PLANNER_H_
