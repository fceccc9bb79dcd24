// The planners that solve the per-slot problem by SCA (SPEC section 5;
// the letter's Algorithm 1): maneuverable, semi_dynamic (f1, f2) and
// non_robust. They differ only in which UAVs move, where UAV-2 starts and
// whether eps_n is the channel-error bound or 0; each is defined in its own
// file (maneuverable_planner.cc, semi_dynamic_planner.cc,
// non_robust_planner.cc) from the options below.
#ifndef BISAC_CORE_SCA_PLANNER_H_
#define BISAC_CORE_SCA_PLANNER_H_

#include <optional>

#include "core/planner.h"
#include "core/sca_optimizer.h"
#include "core/scenario.h"
#include "core/slot_problem.h"

namespace bisac {

struct ScaPlannerOptions {
  bool move_uav2 = true;  // false: UAV-2 held (semi-dynamic)
  bool robust = true;     // false: eps_n = 0, the constraint trusts h_hat
  // UAV-2's position from slot 1 on (semi-dynamic: q2^f1 or q2^f2 [m]);
  // nullopt: the scenario's q2[1].
  std::optional<Vec2> uav2_start_m;
};

class ScaPlanner : public Planner {
 public:
  ScaPlanner(const Scenario& scenario, const ScaPlannerOptions& options);

  UavPair Start(const Scenario& s) const override;
  bool robust() const override { return options_.robust; }
  // Solves MakeSlotProblem(context, move_uav2) (core/planner.h) by SCA.
  UavPair Plan(const PlannerContext& context, PlannerSummary* summary) const override;

 private:
  ScaPlannerOptions options_;
  ScaOptimizer optimizer_;
};

}  // namespace bisac

#endif  // BISAC_CORE_SCA_PLANNER_H_
