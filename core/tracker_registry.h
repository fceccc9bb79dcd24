// The trackers by name (SPEC section 2, "Trackers are components"): what the
// scenario field `tracker`, the command line (`--tracker NAME`), campaign
// sweeps and bisac.tracker_update read. The built-in trackers are listed in
// tracker_registry.cc, one line each; a tracker defined outside core/
// registers itself with BISAC_REGISTER_TRACKER in its own .cc file (linked
// into the executable as an object, see docs/extending.md) or calls
// RegisterTracker before the first scenario names it.
#ifndef BISAC_CORE_TRACKER_REGISTRY_H_
#define BISAC_CORE_TRACKER_REGISTRY_H_

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/scenario.h"
#include "core/tracker.h"

namespace bisac {

using TrackerFactory = std::function<std::unique_ptr<Tracker>(const Scenario&)>;

struct TrackerInfo {
  std::string name;         // the value of `tracker` in scenarios and tables: [a-z0-9_]+
  std::string description;  // one line for help texts
  TrackerFactory create;    // builds the tracker for a scenario (never null)
};

// Adds a tracker. False (with *why naming the problem when why is not null)
// for an empty or malformed name, a name already taken, or no factory.
bool RegisterTracker(TrackerInfo info, std::string* why = nullptr);

// The tracker called `name`; null when none is registered.
const TrackerInfo* FindTracker(std::string_view name);

// Every registered name: the built-ins (ekf, iekf, ukf), then the registered
// ones in registration order.
std::vector<std::string> TrackerNames();

// The names for a message: "\"ekf\", \"iekf\" or \"ukf\"".
std::string TrackerNamesText();

// FindTracker(name)->create(s); null with *why ("unknown tracker 'x': must be
// one of ...") when the name is not registered.
std::unique_ptr<Tracker> CreateTracker(std::string_view name, const Scenario& s,
                                       std::string* why = nullptr);

}  // namespace bisac

// Registers a tracker from its own .cc file at static initialization:
//   BISAC_REGISTER_TRACKER(my_filter, "one line", MakeMyFilter);
// (the first argument is the name, unquoted). The object file must be linked
// into the executable directly: a linker drops unreferenced members of a
// static library, and their registrations with them.
#define BISAC_REGISTER_TRACKER(name, description, factory)                   \
  static const bool bisac_tracker_registered_##name =                        \
      ::bisac::RegisterTracker({#name, description, factory}, nullptr)

#endif  // BISAC_CORE_TRACKER_REGISTRY_H_
