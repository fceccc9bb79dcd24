#include "core/tracker_registry.h"

#include <algorithm>
#include <deque>
#include <mutex>

#include "core/builtin_trackers.h"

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

struct Registry {
  std::mutex mutex;
  // A deque: push_back keeps the addresses FindTracker handed out valid.
  std::deque<TrackerInfo> trackers{BuiltIn().begin(), BuiltIn().end()};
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

bool RegisterTracker(TrackerInfo info, std::string* why) {
  auto fail = [why](std::string message) {
    if (why != nullptr) *why = std::move(message);
    return false;
  };
  if (!ValidName(info.name)) {
    return fail("tracker name '" + info.name + "': must be non-empty, of a-z, 0-9 and _");
  }
  if (!info.create) return fail("tracker '" + info.name + "': no factory");
  Registry& r = TheRegistry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  for (const TrackerInfo& t : r.trackers) {
    if (t.name == info.name) return fail("tracker '" + info.name + "' is already registered");
  }
  r.trackers.push_back(std::move(info));
  return true;
}

const TrackerInfo* FindTracker(std::string_view name) {
  Registry& r = TheRegistry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  for (const TrackerInfo& t : r.trackers) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

std::vector<std::string> TrackerNames() {
  Registry& r = TheRegistry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<std::string> names;
  for (const TrackerInfo& t : r.trackers) names.push_back(t.name);
  return names;
}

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
  const TrackerInfo* info = FindTracker(name);
  if (info == nullptr) {
    if (why != nullptr) {
      std::string list;
      for (const std::string& n : TrackerNames()) list += (list.empty() ? "" : ", ") + n;
      *why = "unknown tracker '" + std::string(name) + "': must be one of " + list;
    }
    return nullptr;
  }
  return info->create(s);
}

}  // namespace bisac
