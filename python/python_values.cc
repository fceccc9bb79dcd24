#include "python/python_values.h"

#include <memory>

#include <toml++/toml.h>

#include "montecarlo/scenario_file.h"

namespace py = pybind11;

namespace bisac::python {
namespace {

bool IsInteger(const py::handle& v) {
  return py::isinstance<py::int_>(v) || py::hasattr(v, "__index__");  // numpy.int64 too
}
bool IsReal(const py::handle& v) {
  return py::isinstance<py::float_>(v) || (!py::isinstance<py::str>(v) && py::hasattr(v, "__float__"));
}

std::unique_ptr<toml::node> ToTomlArray(const py::handle& v);

// A Python value as the TOML value a scenario file would hold; null when it
// has none (None, an integer beyond int64, a list of non-numbers).
std::unique_ptr<toml::node> ToToml(const py::handle& v) {
  if (py::isinstance<py::bool_>(v)) return std::make_unique<toml::value<bool>>(v.cast<bool>());
  if (py::isinstance<py::str>(v)) return std::make_unique<toml::value<std::string>>(v.cast<std::string>());
  // Before the numbers: a numpy array also has __index__ and __float__.
  if (py::isinstance<py::sequence>(v)) return ToTomlArray(v);
  if (IsInteger(v)) return std::make_unique<toml::value<std::int64_t>>(v.cast<std::int64_t>());
  if (IsReal(v)) return std::make_unique<toml::value<double>>(v.cast<double>());
  return nullptr;
}

// A sequence of numbers (a list, a tuple, a numpy array) as a TOML array.
std::unique_ptr<toml::node> ToTomlArray(const py::handle& v) {
  auto a = std::make_unique<toml::array>();
  for (const py::handle e : v) {
    if (py::isinstance<py::bool_>(e)) return nullptr;
    if (IsInteger(e)) {
      a->push_back(e.cast<std::int64_t>());
    } else if (IsReal(e)) {
      a->push_back(e.cast<double>());
    } else {
      return nullptr;
    }
  }
  return a;
}

}  // namespace

bool ApplyScenarioOverrides(const py::dict& overrides, Scenario* s, std::string* why) {
  for (const auto& [key, value] : overrides) {
    const std::string name = py::str(key).cast<std::string>();
    std::unique_ptr<toml::node> node;
    try {
      node = ToToml(value);
    } catch (const py::cast_error&) {  // an integer beyond int64
    } catch (const py::error_already_set&) {  // not iterable after all (a 0-d array)
    }
    // No TOML form: the field parser's message shows the value's repr.
    if (node == nullptr) node = std::make_unique<toml::value<std::string>>(py::repr(value).cast<std::string>());
    std::string inner;
    if (!SetScenarioField(name, *node, s, &inner)) {
      *why = "scenario: " + inner;
      return false;
    }
  }
  return true;
}

py::object ToPython(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (const auto& [k, v] : j.items()) d[py::str(k)] = ToPython(v);
      return d;
    }
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const nlohmann::json& v : j) l.append(ToPython(v));
      return l;
    }
    case nlohmann::json::value_t::string: return py::str(j.get<std::string>());
    case nlohmann::json::value_t::boolean: return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(j.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(j.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float: return py::float_(j.get<double>());
    default: return py::none();
  }
}

}  // namespace bisac::python
