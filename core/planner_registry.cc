#include "core/planner_registry.h"

#include <algorithm>
#include <deque>
#include <mutex>

#include "core/builtin_planners.h"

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

struct Registry {
  std::mutex mutex;
  // A deque: push_back keeps the addresses FindPlanner handed out valid.
  std::deque<PlannerInfo> planners{BuiltIn().begin(), BuiltIn().end()};
};

Registry& TheRegistry() {
  static Registry registry;  // built on first use, so static registrations may run first
  return registry;
}

bool ValidName(std::string_view name) {
  return !name.empty() && std::all_of(name.begin(), name.end(), [](char ch) {
    return (ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') || ch == '_';
  });
}

}  // namespace

bool RegisterPlanner(PlannerInfo info, std::string* why) {
  auto fail = [why](std::string message) {
    if (why != nullptr) *why = std::move(message);
    return false;
  };
  if (!ValidName(info.name)) {
    return fail("planner name '" + info.name + "': must be non-empty, of a-z, 0-9 and _");
  }
  if (!info.create) return fail("planner '" + info.name + "': no factory");
  Registry& r = TheRegistry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  for (const PlannerInfo& p : r.planners) {
    if (p.name == info.name) return fail("planner '" + info.name + "' is already registered");
  }
  r.planners.push_back(std::move(info));
  return true;
}

const PlannerInfo* FindPlanner(std::string_view name) {
  Registry& r = TheRegistry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  for (const PlannerInfo& p : r.planners) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

std::vector<std::string> PlannerNames() {
  Registry& r = TheRegistry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<std::string> names;
  for (const PlannerInfo& p : r.planners) names.push_back(p.name);
  return names;
}

const std::vector<std::string>& LetterSchemeNames() {
  static const std::vector<std::string> names = {"static", "semi_dynamic_f1", "semi_dynamic_f2",
                                                 "maneuverable", "non_robust"};
  return names;
}

std::unique_ptr<Planner> CreatePlanner(std::string_view name, const Scenario& s,
                                       std::string* why) {
  const PlannerInfo* info = FindPlanner(name);
  if (info == nullptr) {
    if (why != nullptr) {
      std::string list;
      for (const std::string& n : PlannerNames()) list += (list.empty() ? "" : ", ") + n;
      *why = "unknown planner '" + std::string(name) + "': must be one of " + list;
    }
    return nullptr;
  }
  return info->create(s);
}

}  // namespace bisac
