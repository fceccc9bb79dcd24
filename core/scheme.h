// A trajectory scheme (SPEC section 6): the name of a registered planner
// (core/planner_registry.h), e.g. "static", "semi_dynamic_f1",
// "maneuverable", "geometric". The episode builds the planner from it.
#ifndef BISAC_CORE_SCHEME_H_
#define BISAC_CORE_SCHEME_H_

#include <string>

namespace bisac {

struct SchemeConfig {
  std::string planner = "maneuverable";
  // The label of tables and files: the planner's name.
  const std::string& Label() const { return planner; }
};

}  // namespace bisac

#endif  // BISAC_CORE_SCHEME_H_
