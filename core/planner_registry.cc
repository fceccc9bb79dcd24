#include "core/planner_registry.h"

#include <utility>

#include "core/builtin_planners.h"
#include "core/named_registry.h"

namespace bisac {
namespace {

// The built-in planners: one line each (name, description, factory, fixed).
const std::vector<PlannerInfo>& BuiltIn() {
  static const std::vector<PlannerInfo> planners = {
      {"static", "q_m[n] = q_m[1], no optimization", MakeStaticPlanner, "none"},
      {"semi_dynamic_f1", "UAV-2 held at q2^f1, UAV-1 by SCA", MakeSemiDynamicF1Planner, "f1"},
      {"semi_dynamic_f2", "UAV-2 held at q2^f2, UAV-1 by SCA", MakeSemiDynamicF2Planner, "f2"},
      {"maneuverable", "both UAVs by SCA (the letter's proposal)", MakeManeuverablePlanner, "none"},
      {"non_robust", "maneuverable with eps = 0 (ablation)", MakeNonRobustPlanner, "none"},
      {"geometric", "closed-form step toward the H/sqrt(2), 90-degree geometry (baseline)",
       MakeGeometricPlanner, "none"},
      {"lookahead", "both UAVs, receding horizon of horizon_slots slots (pcrb summed)",
       MakeLookaheadPlanner, "none"},
      {"lookahead_semi_dynamic_f1", "UAV-2 held at q2^f1, UAV-1 by receding horizon",
       MakeLookaheadSemiDynamicF1Planner, "f1"},
      {"lookahead_semi_dynamic_f2", "UAV-2 held at q2^f2, UAV-1 by receding horizon",
       MakeLookaheadSemiDynamicF2Planner, "f2"},
  };
  return planners;
}

NamedRegistry<PlannerInfo>& TheRegistry() {
  // Built on first use, so static registrations may run first.
  static NamedRegistry<PlannerInfo> registry("planner", BuiltIn());
  return registry;
}

}  // namespace

bool RegisterPlanner(PlannerInfo info, std::string* why) {
  return TheRegistry().Register(std::move(info), why);
}

const PlannerInfo* FindPlanner(std::string_view name) { return TheRegistry().Find(name); }

std::vector<std::string> PlannerNames() { return TheRegistry().Names(); }

const std::vector<std::string>& LetterSchemeNames() {
  static const std::vector<std::string> names = {"static", "semi_dynamic_f1", "semi_dynamic_f2",
                                                 "maneuverable", "non_robust"};
  return names;
}

std::unique_ptr<Planner> CreatePlanner(std::string_view name, const Scenario& s,
                                       std::string* why) {
  return TheRegistry().Create<Planner>(name, why, s);
}

}  // namespace bisac
