#include "core/sca_planner.h"

namespace bisac {

ScaPlanner::ScaPlanner(const Scenario& scenario, const ScaPlannerOptions& options)
    : options_(options), optimizer_(scenario, ScaOptions::FromScenario(scenario)) {}

UavPair ScaPlanner::Start(const Scenario& s) const {
  return {s.uav1_start_m, options_.uav2_start_m.value_or(s.uav2_start_m)};
}

UavPair ScaPlanner::Plan(const PlannerContext& context, PlannerSummary* summary) const {
  ScaSummary sca;
  const UavPair q = optimizer_.Solve(MakeSlotProblem(context, options_.move_uav2), &sca);
  summary->iterations = sca.iterations;
  summary->feasible = sca.feasible;
  summary->unmet = sca.unmet;
  summary->max_violation_m = sca.max_violation_m;
  summary->solve_time_us = sca.solve_time_us;
  summary->crb_history_m2 = std::move(sca.crb_history_m2);
  return q;
}

}  // namespace bisac
