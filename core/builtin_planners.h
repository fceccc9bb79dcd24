// The factories of the built-in planners, one per planner file; the registry
// (planner_registry.cc) lists them by name.
#ifndef BISAC_CORE_BUILTIN_PLANNERS_H_
#define BISAC_CORE_BUILTIN_PLANNERS_H_

#include <memory>

#include "core/planner.h"
#include "core/scenario.h"

namespace bisac {

std::unique_ptr<Planner> MakeStaticPlanner(const Scenario& s);         // static_planner.cc
std::unique_ptr<Planner> MakeSemiDynamicF1Planner(const Scenario& s);  // semi_dynamic_planner.cc
std::unique_ptr<Planner> MakeSemiDynamicF2Planner(const Scenario& s);  // semi_dynamic_planner.cc
std::unique_ptr<Planner> MakeManeuverablePlanner(const Scenario& s);   // maneuverable_planner.cc
std::unique_ptr<Planner> MakeNonRobustPlanner(const Scenario& s);      // non_robust_planner.cc
std::unique_ptr<Planner> MakeGeometricPlanner(const Scenario& s);      // geometric_planner.cc
std::unique_ptr<Planner> MakeLookaheadPlanner(const Scenario& s);      // lookahead_planner.cc
std::unique_ptr<Planner> MakeLookaheadSemiDynamicF1Planner(const Scenario& s);  // lookahead_planner.cc
std::unique_ptr<Planner> MakeLookaheadSemiDynamicF2Planner(const Scenario& s);  // lookahead_planner.cc

}  // namespace bisac

#endif  // BISAC_CORE_BUILTIN_PLANNERS_H_
