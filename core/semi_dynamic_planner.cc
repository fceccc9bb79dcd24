// `semi_dynamic_f1`, `semi_dynamic_f2` (SPEC section 6): UAV-2 fixed at q2^f1
// or q2^f2 from slot 1 on, UAV-1 optimized by SCA (2 variables).
#include "core/builtin_planners.h"
#include "core/sca_planner.h"

namespace bisac {

std::unique_ptr<Planner> MakeSemiDynamicF1Planner(const Scenario& s) {
  return std::make_unique<ScaPlanner>(s, ScaPlannerOptions{false, true, s.uav2_fixed1_m});
}

std::unique_ptr<Planner> MakeSemiDynamicF2Planner(const Scenario& s) {
  return std::make_unique<ScaPlanner>(s, ScaPlannerOptions{false, true, s.uav2_fixed2_m});
}

}  // namespace bisac
