// Planners written in Python (SPEC section 6, "A user's planner, from outside
// the source tree", (a)): bisac.register_planner(name, fn) puts `name` into
// the planner registry (core/planner_registry.h), so that episodes, campaign
// files and bisac.run(schemes=[...]) find it like a built-in scheme. At every
// slot n >= 2 the planner takes the GIL, calls fn(ctx) with a
// bisac.SlotContext (the slot's PlannerContext and helpers that evaluate the
// slot problem with the C++ slot evaluator), checks what comes back (two
// finite 2-vectors) and scores it like any planner's positions.
#ifndef BISAC_PYTHON_PYTHON_PLANNER_H_
#define BISAC_PYTHON_PYTHON_PLANNER_H_

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <pybind11/pybind11.h>

#include "core/planner.h"

namespace bisac::python {

// Adds SlotContext, register_planner and schemes to the extension module.
void DefinePythonPlanners(pybind11::module_& m);

// {name: {"module", "function", "robust", "description"}} for each of
// `names` that is a Python planner (an empty object when none is): meta.json's
// `python_planners`.
nlohmann::json PythonPlannerSources(const std::vector<std::string>& names);

// `planner`, except that Plan throws (std::runtime_error) once *stop is
// non-zero: how bisac.episode stops within one slot on Ctrl-C.
std::shared_ptr<const Planner> StoppablePlanner(std::shared_ptr<const Planner> planner,
                                                const std::atomic<int>* stop);

}  // namespace bisac::python

#endif  // BISAC_PYTHON_PYTHON_PLANNER_H_
