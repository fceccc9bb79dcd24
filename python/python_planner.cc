#include "python/python_planner.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <utility>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "core/planner_registry.h"
#include "core/robust_snr.h"
#include "core/slot_problem.h"
#include "montecarlo/scenario_file.h"
#include "python/python_values.h"

namespace py = pybind11;

namespace bisac::python {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// One registration: the callable and where it came from.
struct Registration {
  py::object fn;
  bool robust = true;
  std::string description;
  std::string module;    // fn.__module__
  std::string function;  // fn.__qualname__ (or its type's, for a callable object)
};

// Registrations are shared with the planners built from them; the last owner
// may be a runner thread without the GIL, so the deleter takes it.
using RegistrationPtr = std::shared_ptr<const Registration>;
RegistrationPtr MakeRegistration(Registration r) {
  return RegistrationPtr(new Registration(std::move(r)), [](const Registration* p) {
    if (Py_IsInitialized() == 0) return;  // at exit: leave it
    const py::gil_scoped_acquire gil;
    delete p;
  });
}

// The Python planners by name. Never destroyed: planners may outlive the
// module's teardown at exit.
struct PythonRegistry {
  std::mutex mutex;
  std::map<std::string, RegistrationPtr> planners;
};
PythonRegistry& ThePythonRegistry() {
  static auto* registry = new PythonRegistry;
  return *registry;
}

RegistrationPtr FindRegistration(const std::string& name) {
  PythonRegistry& r = ThePythonRegistry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  const auto it = r.planners.find(name);
  return it == r.planners.end() ? nullptr : it->second;
}

// What a slot's context helpers need of the scenario, built once per planner
// (per campaign point) and shared by every SlotContext of it.
struct ScenarioModels {
  explicit ScenarioModels(const Scenario& s)
      : scenario(s), model(scenario), scenario_json(ScenarioToJson(scenario)) {}
  Scenario scenario;
  SlotModel model;
  nlohmann::json scenario_json;
};

// bisac.SlotContext: the slot's PlannerContext and its problem's evaluator
// (built on first use: a planner that never asks pays nothing for it).
class SlotContext {
 public:
  SlotContext(std::shared_ptr<const ScenarioModels> models, const PlannerContext& c)
      : models_(std::move(models)), c_(c) {
    c_.scenario = &models_->scenario;
  }

  const PlannerContext& context() const { return c_; }
  const Scenario& scenario() const { return models_->scenario; }
  py::object ScenarioDict() const { return ToPython(models_->scenario_json); }

  const SlotEvaluator& Evaluator() const {
    if (!eval_) eval_.emplace(models_->model, MakeSlotProblem(c_, /*move_uav2=*/true));
    return *eval_;
  }

  // The scenario's objective (crb or pcrb) at q [m^2] (ObjectiveValue).
  double Objective(const UavPair& q) const {
    return ObjectiveValue(scenario(), models_->model.crb(), c_.u_hat, c_.m_pred, q);
  }

  // Signed margins [m]: > 0 met by that much, < 0 missed by that much;
  // max(0, -margin) is the SlotViolations entry of the same name.
  py::dict Margins(const UavPair& q) const {
    const SlotEvaluator& eval = Evaluator();
    const SlotProblem& p = eval.problem();
    py::dict d;
    d["mobility1_m"] = p.max_step_m - (q.q1 - p.previous.q1).norm();
    d["mobility2_m"] = p.max_step_m - (q.q2 - p.previous.q2).norm();
    d["separation_m"] = (q.q1 - q.q2).norm() - p.min_separation_m;
    d["snr_m"] = SnrMargin((q.q1 - p.u_hat).norm());
    return d;
  }

  py::dict Violations(const UavPair& q) const {
    const SlotViolations v = Evaluator().Violations(q);
    py::dict d;
    d["mobility1_m"] = v.mobility1_m;
    d["mobility2_m"] = v.mobility2_m;
    d["separation_m"] = v.separation_m;
    d["snr_m"] = v.snr_m;
    d["snr_met"] = v.snr_met;
    d["snr_margin_db"] = v.snr_margin_db;
    return d;
  }

  // r_max of the robust disc about u_hat; inf without constraint, NaN where
  // no distance meets it. (A set that is not a disc: its largest distance.)
  double RobustRadius_m() const {
    const SlotEvaluator& eval = Evaluator();
    if (!eval.snr_on()) return kInf;
    if (!eval.disc().reachable) return std::numeric_limits<double>::quiet_NaN();
    return eval.disc().r_max_m;
  }

 private:
  // The SNR margin at horizontal distance r: inside a feasible interval the
  // distance to its nearest boundary (0 is no boundary), outside minus
  // SnrDistanceViolation_m; unreachable: -r (as SlotViolations::snr_m).
  double SnrMargin(double r) const {
    const SlotEvaluator& eval = Evaluator();
    if (!eval.snr_on()) return kInf;
    for (const auto& [lo, hi] : eval.snr_intervals_m()) {
      if (r >= lo && r <= hi) return std::min(lo > 0.0 ? r - lo : kInf, hi - r);
    }
    return -eval.SnrDistanceViolation_m(r);
  }

  std::shared_ptr<const ScenarioModels> models_;
  PlannerContext c_;
  mutable std::optional<SlotEvaluator> eval_;
};

py::array_t<double> Vec2Array(const Vec2& v) {
  const double xy[2] = {v.x(), v.y()};
  return py::array_t<double>(2, xy);  // a copy
}

py::array_t<double> Cov4Array(const Cov4& m) {
  py::array_t<double> a({4, 4});
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) a.mutable_at(i, j) = m(i, j);
  }
  return a;
}

// A position argument of a helper: any sequence of two numbers.
Vec2 ToVec2(const py::handle& v, const char* what) {
  const py::sequence s = py::reinterpret_borrow<py::sequence>(v);
  if (!py::isinstance<py::sequence>(v) || py::len(s) != 2) {
    throw py::value_error(std::string(what) + " must be a position (x, y) [m], not " +
                          py::repr(v).cast<std::string>());
  }
  return Vec2(s[0].cast<double>(), s[1].cast<double>());
}

// One returned position: a float64 numpy array of two (the usual answer,
// read in place) or any sequence of two numbers; nullopt otherwise.
std::optional<Vec2> ReturnedPosition(const py::handle& e) {
  if (py::array_t<double>::check_(e)) {
    const auto a = py::reinterpret_borrow<py::array_t<double>>(e);
    if (a.ndim() != 1 || a.shape(0) != 2) return std::nullopt;
    return Vec2(a.at(0), a.at(1));
  }
  if (!py::isinstance<py::sequence>(e) || py::isinstance<py::str>(e)) return std::nullopt;
  const auto xy = py::reinterpret_borrow<py::sequence>(e);
  if (py::len(xy) != 2) return std::nullopt;
  return Vec2(xy[0].cast<double>(), xy[1].cast<double>());
}

// The planner's return value as q[n]; nullopt unless it is two finite 2-vectors.
std::optional<UavPair> ReturnedPositions(const py::handle& result) {
  try {
    if (!py::isinstance<py::sequence>(result) || py::isinstance<py::str>(result)) return std::nullopt;
    const auto pair = py::reinterpret_borrow<py::sequence>(result);
    if (py::len(pair) != 2) return std::nullopt;
    const std::optional<Vec2> q1 = ReturnedPosition(pair[0]);
    const std::optional<Vec2> q2 = q1 ? ReturnedPosition(pair[1]) : std::nullopt;
    if (!q2 || !q1->allFinite() || !q2->allFinite()) return std::nullopt;
    return UavPair{*q1, *q2};
  } catch (const py::error_already_set&) {
    return std::nullopt;
  } catch (const py::cast_error&) {
    return std::nullopt;
  }
}

// A runner thread's Python thread state, kept from its first planner call to
// the thread's end: pybind11's gil_scoped_acquire on a thread without one
// creates it and deletes it again at every call (tens of microseconds).
struct KeptThreadState {
  KeptThreadState() {
    py::gil_scoped_acquire gil;
    gil.inc_ref();
  }
  ~KeptThreadState() {
    if (Py_IsInitialized() == 0) return;
    py::gil_scoped_acquire gil;
    gil.dec_ref();
  }
};

std::string Where(const std::string& name, const PlannerContext& c) {
  return "planner '" + name + "' at trial " + std::to_string(c.trial) + ", slot " +
         std::to_string(c.slot);
}

// Scores q like any planner's positions (core/static_planner.cc's test when
// q = q[n-1]): mobility and separation to kSlotFeasibilityRelTol, the robust
// SNR closed form at q1 (SPEC section 4); when one is missed, the slot
// evaluator's violations. Needs no GIL.
void Score(const ScenarioModels& models, const PlannerContext& c, const UavPair& q,
           PlannerSummary* summary) {
  const Scenario& s = models.scenario;
  const double max_step_m = s.max_speed_mps * s.slot_s;
  constexpr double kTol = kSlotFeasibilityRelTol;
  bool feasible = (q.q1 - c.previous.q1).norm() <= max_step_m * (1.0 + kTol) &&
                  (q.q2 - c.previous.q2).norm() <= max_step_m * (1.0 + kTol) &&
                  (q.q1 - q.q2).norm() >= s.min_separation_m * (1.0 - kTol);
  if (feasible && s.snr_threshold_db) {
    const ChannelModel& channel = models.model.channel();
    const SnrRequirement req = models.model.Requirement(*s.snr_threshold_db);
    feasible = RobustSnrClosedForm(channel.Vector(c.u_hat, q.q1).norm(), c.eps, req);
  }
  summary->iterations = 0;
  summary->feasible = feasible;
  if (feasible) return;
  PlannerContext local = c;
  local.scenario = &s;
  const SlotEvaluator eval(models.model, MakeSlotProblem(local, /*move_uav2=*/true));
  const SlotViolations v = eval.Violations(q);
  summary->unmet = v.Worst() == SlotConstraint::kNone ? SlotConstraint::kSnr : v.Worst();
  summary->max_violation_m = v.MaxViolation_m();
}

class PythonPlanner : public Planner {
 public:
  PythonPlanner(const Scenario& s, std::string name, RegistrationPtr registration)
      : models_(std::make_shared<const ScenarioModels>(s)),
        name_(std::move(name)),
        registration_(std::move(registration)) {}

  bool robust() const override { return registration_->robust; }

  UavPair Plan(const PlannerContext& c, PlannerSummary* summary) const override {
    const auto start = std::chrono::steady_clock::now();
    UavPair q;
    thread_local const KeptThreadState kept;
    {
      const py::gil_scoped_acquire gil;
      py::object result;
      try {
        result = registration_->fn(py::cast(std::make_shared<SlotContext>(models_, c)));
      } catch (py::error_already_set& e) {
        if (py::hasattr(e.value(), "add_note")) e.value().attr("add_note")("in bisac " + Where(name_, c));
        throw;
      }
      const std::optional<UavPair> got = ReturnedPositions(result);
      if (!got) {
        std::string shown = py::repr(result).cast<std::string>();
        if (shown.size() > 200) shown = shown.substr(0, 200) + "...";
        throw py::value_error(Where(name_, c) + " returned " + shown +
                              ": must be two finite positions (q1, q2), each (x, y) [m]");
      }
      q = *got;
    }
    Score(*models_, c, q, summary);
    summary->solve_time_us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
    return q;
  }

 private:
  std::shared_ptr<const ScenarioModels> models_;
  std::string name_;
  RegistrationPtr registration_;
};

class Stoppable : public Planner {
 public:
  Stoppable(std::shared_ptr<const Planner> p, const std::atomic<int>* stop)
      : p_(std::move(p)), stop_(stop) {}
  UavPair Start(const Scenario& s) const override { return p_->Start(s); }
  bool robust() const override { return p_->robust(); }
  UavPair Plan(const PlannerContext& c, PlannerSummary* summary) const override {
    if (stop_->load() != 0) throw std::runtime_error("interrupted");
    return p_->Plan(c, summary);
  }

 private:
  std::shared_ptr<const Planner> p_;
  const std::atomic<int>* stop_;
};

std::string AttrText(const py::handle& o, const char* name) {
  if (!py::hasattr(o, name)) return "";
  const py::object v = o.attr(name);
  return py::isinstance<py::str>(v) ? v.cast<std::string>() : "";
}

void RegisterPythonPlanner(const std::string& name, const py::object& fn, bool robust,
                           const std::string& description) {
  if (!PyCallable_Check(fn.ptr())) {
    throw py::type_error("register_planner: fn must be callable as fn(ctx) -> (q1, q2), not " +
                         py::repr(fn).cast<std::string>());
  }
  Registration r{fn, robust, description, AttrText(fn, "__module__"), AttrText(fn, "__qualname__")};
  if (r.function.empty()) {  // a callable object: its class
    r.function = AttrText(py::type::handle_of(fn), "__qualname__");
    r.module = AttrText(py::type::handle_of(fn), "__module__");
  }
  PythonRegistry& reg = ThePythonRegistry();
  RegistrationPtr old;  // released after the lock
  {
    const std::lock_guard<std::mutex> lock(reg.mutex);
    const auto it = reg.planners.find(name);
    if (it != reg.planners.end()) {  // a notebook cell run again: the new one replaces it
      old = std::exchange(it->second, MakeRegistration(std::move(r)));
      return;
    }
  }
  if (FindPlanner(name) != nullptr) {
    throw py::value_error("register_planner: name = '" + name +
                          "': a built-in (C++) planner; it cannot be replaced, choose another name");
  }
  PlannerInfo info;
  info.name = name;
  info.description = description;
  info.create = [name](const Scenario& s) -> std::unique_ptr<Planner> {
    return std::make_unique<PythonPlanner>(s, name, FindRegistration(name));
  };
  std::string why;
  {
    const std::lock_guard<std::mutex> lock(reg.mutex);
    reg.planners[name] = MakeRegistration(std::move(r));
  }
  if (!RegisterPlanner(std::move(info), &why)) {
    const std::lock_guard<std::mutex> lock(reg.mutex);
    old = reg.planners[name];
    reg.planners.erase(name);
    throw py::value_error("register_planner: name = '" + name + "': " + why);
  }
}

// [(name, description, source)], source "built-in" or "python MODULE.FUNCTION".
py::list Schemes() {
  py::list out;
  for (const std::string& name : PlannerNames()) {
    const RegistrationPtr r = FindRegistration(name);
    const PlannerInfo* info = FindPlanner(name);
    if (r) {
      out.append(py::make_tuple(name, r->description, "python " + r->module + "." + r->function));
    } else {
      out.append(py::make_tuple(name, info->description, "c++"));
    }
  }
  return out;
}

UavPair PairOf(const py::handle& q1, const py::handle& q2) {
  return {ToVec2(q1, "q1"), ToVec2(q2, "q2")};
}

}  // namespace

nlohmann::json PythonPlannerSources(const std::vector<std::string>& names) {
  nlohmann::json out = nlohmann::json::object();
  for (const std::string& name : names) {
    const RegistrationPtr r = FindRegistration(name);
    if (!r) continue;
    out[name] = {{"module", r->module}, {"function", r->function}, {"robust", r->robust},
                 {"description", r->description}};
  }
  return out;
}

std::shared_ptr<const Planner> StoppablePlanner(std::shared_ptr<const Planner> planner,
                                                const std::atomic<int>* stop) {
  return std::make_shared<const Stoppable>(std::move(planner), stop);
}

void DefinePythonPlanners(py::module_& m) {
  py::class_<SlotContext, std::shared_ptr<SlotContext>>(
      m, "SlotContext",
      "What a Python planner is given at slot n >= 2 (bisac.register_planner): the slot's "
      "prediction and previous positions, the scenario, and helpers that evaluate this slot's "
      "problem (eq. 23a-d) with the C++ slot evaluator. Valid only during the call.")
      .def_property_readonly("trial", [](const SlotContext& x) { return x.context().trial; }, "the trial of the episode (0-based)")
      .def_property_readonly("slot", [](const SlotContext& x) { return x.context().slot; }, "n, the slot being planned (2..num_slots)")
      .def_property_readonly("u_hat", [](const SlotContext& x) { return Vec2Array(x.context().u_hat); }, "u_hat[n|n-1], the predicted target position (2,) [m]")
      .def_property_readonly("m_pred", [](const SlotContext& x) { return Cov4Array(x.context().m_pred); }, "M[n|n-1], the prediction covariance (4, 4) [m^2, m^2/s, m^2/s^2]")
      .def_property_readonly("eps", [](const SlotContext& x) { return x.context().eps; }, "eps_n, the channel-error bound (0 for a planner registered with robust=False)")
      .def_property_readonly("q1_prev", [](const SlotContext& x) { return Vec2Array(x.context().previous.q1); }, "q1[n-1], UAV-1's previous position (2,) [m]")
      .def_property_readonly("q2_prev", [](const SlotContext& x) { return Vec2Array(x.context().previous.q2); }, "q2[n-1], UAV-2's previous position (2,) [m]")
      .def_property_readonly("scenario", &SlotContext::ScenarioDict,
                             "the scenario's fields, as a dict (the keys of a scenario file)")
      .def_property_readonly("max_step_m", [](const SlotContext& x) {
        return x.scenario().max_speed_mps * x.scenario().slot_s;
      }, "Vmax dT, the largest move per slot [m]")
      .def_property_readonly("d_min_m", [](const SlotContext& x) { return x.scenario().min_separation_m; }, "d_min, the least UAV separation [m]")
      .def_property_readonly("robust_radius_m", &SlotContext::RobustRadius_m,
                             "r_max [m] of the robust SNR disc about u_hat (UAV-1 must be within "
                             "it horizontally); inf with gamma_c off, NaN where no distance meets it")
      .def("objective", [](const SlotContext& x, const py::object& q1, const py::object& q2) {
        return x.Objective(PairOf(q1, q2));
      }, py::arg("q1"), py::arg("q2"),
      "The scenario's objective at (q1, q2) [m^2]: the CRB at u_hat (eq. 24), or with "
      "objective = pcrb trace((M_pos^-1 + P)^-1).")
      .def("margins", [](const SlotContext& x, const py::object& q1, const py::object& q2) {
        return x.Margins(PairOf(q1, q2));
      }, py::arg("q1"), py::arg("q2"),
      "{mobility1_m, mobility2_m, separation_m, snr_m}: signed margins [m] of the slot's "
      "constraints at (q1, q2), > 0 met by that much, < 0 missed (inf: no bound); hand them to "
      "an optimizer as inequality constraints.")
      .def("violations", [](const SlotContext& x, const py::object& q1, const py::object& q2) {
        return x.Violations(PairOf(q1, q2));
      }, py::arg("q1"), py::arg("q2"),
      "The C++ slot evaluator's SlotViolations at (q1, q2): mobility1_m, mobility2_m, "
      "separation_m, snr_m (each max(0, -margin)) [m], snr_met, snr_margin_db.");
  m.def("register_planner", &RegisterPythonPlanner, py::arg("name"), py::arg("fn"),
        py::arg("robust"), py::arg("description"));
  m.def("schemes", &Schemes);
}

}  // namespace bisac::python
