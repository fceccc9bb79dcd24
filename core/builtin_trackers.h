// The factories of the built-in trackers, one per tracker file; the registry
// (tracker_registry.cc) lists them by name.
#ifndef BISAC_CORE_BUILTIN_TRACKERS_H_
#define BISAC_CORE_BUILTIN_TRACKERS_H_

#include <memory>

#include "core/scenario.h"
#include "core/tracker.h"

namespace bisac {

std::unique_ptr<Tracker> MakeEkfTracker(const Scenario& s);   // ekf_tracker.cc
std::unique_ptr<Tracker> MakeIekfTracker(const Scenario& s);  // iekf_tracker.cc
std::unique_ptr<Tracker> MakeUkfTracker(const Scenario& s);   // ukf_tracker.cc

}  // namespace bisac

#endif  // BISAC_CORE_BUILTIN_TRACKERS_H_
