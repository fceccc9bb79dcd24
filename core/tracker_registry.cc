#include "core/tracker_registry.h"

#include <utility>

#include "core/builtin_trackers.h"
#include "core/named_registry.h"

namespace bisac {
namespace {

// The built-in trackers: one line each (name, description, factory).
const std::vector<TrackerInfo>& BuiltIn() {
  static const std::vector<TrackerInfo> trackers = {
      {"ekf", "extended Kalman filter, eq. 11-15 (the letter's)", MakeEkfTracker},
      {"iekf", "iterated EKF: Gauss-Newton on the MAP cost, iekf_iterations", MakeIekfTracker},
      {"ukf", "unscented Kalman filter, 9 scaled sigma points (ukf_alpha, ukf_beta, ukf_kappa)",
       MakeUkfTracker},
  };
  return trackers;
}

NamedRegistry<TrackerInfo>& TheRegistry() {
  // Built on first use, so static registrations may run first.
  static NamedRegistry<TrackerInfo> registry("tracker", BuiltIn());
  return registry;
}

}  // namespace

bool RegisterTracker(TrackerInfo info, std::string* why) {
  return TheRegistry().Register(std::move(info), why);
}

const TrackerInfo* FindTracker(std::string_view name) { return TheRegistry().Find(name); }

std::vector<std::string> TrackerNames() { return TheRegistry().Names(); }

std::string TrackerNamesText() {
  const std::vector<std::string> names = TrackerNames();
  std::string text;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) text += i + 1 == names.size() ? " or " : ", ";
    text += "\"" + names[i] + "\"";
  }
  return text;
}

std::unique_ptr<Tracker> CreateTracker(std::string_view name, const Scenario& s,
                                       std::string* why) {
  return TheRegistry().Create<Tracker>(name, why, s);
}

}  // namespace bisac
