// Conversions between Python values and the values bisac's command line
// reads and writes (issue 14): a dict of scenario-field overrides, and the
// JSON objects of `bisac eval` and meta.json.
#ifndef BISAC_PYTHON_PYTHON_VALUES_H_
#define BISAC_PYTHON_PYTHON_VALUES_H_

#include <string>

#include <nlohmann/json.hpp>
#include <pybind11/pybind11.h>

#include "core/scenario.h"

namespace bisac::python {

// Sets every key of `overrides` (field name -> number, "off"/choice text or
// [x, y]) on *s through the scenario file's own field parser
// (montecarlo/scenario_file.h), so the checks and the messages are the file's:
// false with *why = "scenario: KEY = VALUE: must be ...". Scenario::IsValid is
// left to the caller (ResolveScenarioArgs), as for a file.
bool ApplyScenarioOverrides(const pybind11::dict& overrides, Scenario* s, std::string* why);

// A JSON value as Python: objects -> dict (key order kept), arrays -> list,
// numbers -> int / float (the same double), null -> None.
pybind11::object ToPython(const nlohmann::json& j);

}  // namespace bisac::python

#endif  // BISAC_PYTHON_PYTHON_VALUES_H_
