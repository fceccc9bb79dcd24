// `maneuverable` (SPEC section 6; the letter's proposal): both UAVs optimized
// by SCA at every slot (4 variables), against the robust SNR constraint.
#include "core/builtin_planners.h"
#include "core/sca_planner.h"

namespace bisac {

std::unique_ptr<Planner> MakeManeuverablePlanner(const Scenario& s) {
  return std::make_unique<ScaPlanner>(s, ScaPlannerOptions{});
}

}  // namespace bisac
