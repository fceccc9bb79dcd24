// `non_robust` (SPEC section 6, the ablation): the maneuverable planner with
// eps_n = 0, so the SNR constraint trusts the predicted channel h_hat.
#include "core/builtin_planners.h"
#include "core/sca_planner.h"

namespace bisac {

std::unique_ptr<Planner> MakeNonRobustPlanner(const Scenario& s) {
  return std::make_unique<ScaPlanner>(s, ScaPlannerOptions{true, false, std::nullopt});
}

}  // namespace bisac
