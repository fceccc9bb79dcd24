// Components by name: the one mechanism behind the planner registry
// (core/planner_registry.h) and the tracker registry (core/tracker_registry.h).
// An Info is a plain struct with `std::string name` and a `create` factory;
// the registry starts with the built-in entries and takes more at run time
// (static registrations from a user's own .cc file included). Thread-safe;
// the pointers Find returns stay valid for the life of the process.
#ifndef BISAC_CORE_NAMED_REGISTRY_H_
#define BISAC_CORE_NAMED_REGISTRY_H_

#include <algorithm>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace bisac {

// [a-z0-9_]+: a name that is a campaign label, a CLI value and a CSV cell as it is.
inline bool IsComponentName(std::string_view name) {
  return !name.empty() && std::all_of(name.begin(), name.end(), [](char ch) {
    return (ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') || ch == '_';
  });
}

template <typename Info>
class NamedRegistry {
 public:
  // kind: what the entries are, for messages ("planner", "tracker").
  NamedRegistry(std::string kind, const std::vector<Info>& built_in)
      : kind_(std::move(kind)), entries_(built_in.begin(), built_in.end()) {}

  // Adds `info`. False with *why (when not null) for a malformed name, no
  // factory, or a name already taken.
  bool Register(Info info, std::string* why) {
    auto fail = [why](std::string message) {
      if (why != nullptr) *why = std::move(message);
      return false;
    };
    if (!IsComponentName(info.name)) {
      return fail(kind_ + " name '" + info.name + "': must be non-empty, of a-z, 0-9 and _");
    }
    if (!info.create) return fail(kind_ + " '" + info.name + "': no factory");
    const std::lock_guard<std::mutex> lock(mutex_);
    for (const Info& e : entries_) {
      if (e.name == info.name) return fail(kind_ + " '" + info.name + "' is already registered");
    }
    entries_.push_back(std::move(info));
    return true;
  }

  // The entry called `name`; null when none is registered.
  const Info* Find(std::string_view name) {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (const Info& e : entries_) {
      if (e.name == name) return &e;
    }
    return nullptr;
  }

  // Every name: the built-ins in their table order, then the registered ones.
  std::vector<std::string> Names() {
    const std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::string> names;
    for (const Info& e : entries_) names.push_back(e.name);
    return names;
  }

  // Find(name)->create(args...); null with *why ("unknown KIND 'x': must be
  // one of a, b, c") when the name is not registered.
  template <typename Product, typename... Args>
  std::unique_ptr<Product> Create(std::string_view name, std::string* why, const Args&... args) {
    const Info* info = Find(name);
    if (info == nullptr) {
      if (why != nullptr) {
        std::string list;
        for (const std::string& n : Names()) list += (list.empty() ? "" : ", ") + n;
        *why = "unknown " + kind_ + " '" + std::string(name) + "': must be one of " + list;
      }
      return nullptr;
    }
    return info->create(args...);
  }

 private:
  const std::string kind_;
  std::mutex mutex_;
  std::deque<Info> entries_;  // a deque: push_back keeps the addresses Find handed out valid
};

}  // namespace bisac

#endif  // BISAC_CORE_NAMED_REGISTRY_H_
