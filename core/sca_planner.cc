#include "core/sca_planner.h"

#include <chrono>

namespace bisac {

ScaPlanner::ScaPlanner(const Scenario& scenario, const ScaPlannerOptions& options)
    : options_(options), optimizer_(scenario, ScaOptions::FromScenario(scenario)) {}

UavPair ScaPlanner::Start(const Scenario& s) const {
  return {s.uav1_start_m, options_.uav2_start_m.value_or(s.uav2_start_m)};
}

UavPair ScaPlanner::Plan(const PlannerContext& context, PlannerSummary* summary) const {
  // The wall time of the whole slot solve, set-up included (the episode
  // trace's solve_us; ScaOptimizer::Solve reads no clock itself).
  const auto t0 = std::chrono::steady_clock::now();
  ScaSummary sca;
  const UavPair q = optimizer_.Solve(MakeSlotProblem(context, options_.move_uav2), &sca);
  summary->solve_time_us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  summary->iterations = sca.iterations;
  summary->fallbacks = sca.subproblem_fallbacks;
  summary->feasible = sca.feasible;
  summary->unmet = sca.unmet;
  summary->max_violation_m = sca.max_violation_m;
  summary->crb_history_m2 = std::move(sca.crb_history_m2);
  return q;
}

}  // namespace bisac
