// The planners by name (SPEC section 6, "Planners"): what the episode, the
// command line (`bisac episode --scheme NAME`), campaign files
// (`schemes = [...]`) and the benchmarks read. The built-in planners are
// listed in planner_registry.cc, one line each; a planner defined outside
// core/ registers itself with BISAC_REGISTER_PLANNER in its own .cc file
// (linked into the executable as an object, see docs/extending.md) or calls
// RegisterPlanner before the first lookup.
#ifndef BISAC_CORE_PLANNER_REGISTRY_H_
#define BISAC_CORE_PLANNER_REGISTRY_H_

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/planner.h"
#include "core/scenario.h"

namespace bisac {

using PlannerFactory = std::function<std::unique_ptr<Planner>(const Scenario&)>;

struct PlannerInfo {
  std::string name;         // the label in campaigns, the CLI and tables: [a-z0-9_]+
  std::string description;  // one line for help texts
  PlannerFactory create;    // builds the planner for a scenario (never null)
  // summary.csv's `fixed` column: where the planner holds UAV-2 ("f1",
  // "f2"), "none" for planners that do not hold it at a named placement.
  std::string fixed = "none";
};

// Adds a planner. False (with *why naming the problem when why is not null)
// for an empty or malformed name, a name already taken, or no factory.
bool RegisterPlanner(PlannerInfo info, std::string* why = nullptr);

// The planner called `name`; null when none is registered.
const PlannerInfo* FindPlanner(std::string_view name);

// Every registered name: the built-ins in their table order, then the
// registered ones in registration order.
std::vector<std::string> PlannerNames();

// The letter's schemes (static, semi_dynamic_f1, semi_dynamic_f2,
// maneuverable, non_robust): what a campaign without `schemes` runs.
const std::vector<std::string>& LetterSchemeNames();

// FindPlanner(name)->create(s); null with *why ("unknown planner 'x': must be
// one of ...") when the name is not registered.
std::unique_ptr<Planner> CreatePlanner(std::string_view name, const Scenario& s,
                                       std::string* why = nullptr);

}  // namespace bisac

// Registers a planner from its own .cc file at static initialization:
//   BISAC_REGISTER_PLANNER(toward_target, "fly toward u_hat", MakeTowardTarget);
// (the first argument is the name, unquoted). The object file must be linked
// into the executable directly: a linker drops unreferenced members of a
// static library, and their registrations with them.
#define BISAC_REGISTER_PLANNER(name, description, factory)                   \
  static const bool bisac_planner_registered_##name =                        \
      ::bisac::RegisterPlanner({#name, description, factory, "none"}, nullptr)

#endif  // BISAC_CORE_PLANNER_REGISTRY_H_
