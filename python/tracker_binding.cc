// bisac._bisac.tracker_update: one measurement update of a registered tracker
// (core/tracker_registry.h), for users who check their own filters against
// bisac's. It is the episode's code path: Ekf (core/ekf.h) with the scenario's
// RangeMeasurementModel and the tracker the registry builds, R at the
// predicted state.
#include "python/tracker_binding.h"

#include <string>

#include <Eigen/Cholesky>
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "core/ekf.h"
#include "core/tracker_registry.h"
#include "montecarlo/eval_command.h"
#include "python/python_values.h"

namespace py = pybind11;

namespace bisac::python {
namespace {

py::dict TrackerUpdate(const std::string& name, const Eigen::Vector4d& mean,
                       const Eigen::Matrix4d& cov, const Eigen::Vector2d& y_m,
                       const Eigen::Vector2d& q1, const Eigen::Vector2d& q2,
                       const std::string& scenario_path, const py::object& overrides) {
  Scenario s;
  std::string why;
  if (!overrides.is_none() && !ApplyScenarioOverrides(overrides.cast<py::dict>(), &s, &why)) {
    throw py::value_error(why);
  }
  if (!ResolveScenarioArgs(scenario_path, "", "", &s, &why)) throw py::value_error(why);
  if (FindTracker(name) == nullptr) {
    throw py::value_error("tracker = '" + name + "': must be " + TrackerNamesText());
  }
  s.tracker = name;
  if (!s.IsValid(&why)) throw py::value_error("scenario: " + why);
  if (!mean.allFinite() || !cov.allFinite() || !y_m.allFinite() || !q1.allFinite() ||
      !q2.allFinite()) {
    throw py::value_error("mean, cov, y_m, q1 and q2 must be finite");
  }
  if (!(cov - cov.transpose()).isZero(1e-12 * cov.cwiseAbs().maxCoeff()) ||
      cov.llt().info() != Eigen::Success) {
    throw py::value_error("cov: must be a symmetric positive definite 4 x 4 matrix [m^2, m^2/s^2]");
  }
  const Ekf filter(s);
  TrackerSummary summary;
  const Belief post = filter.Update({mean, cov}, y_m, UavPair{q1, q2}, &summary);
  py::dict d;
  d["mean"] = Eigen::Vector4d(post.mean);
  d["cov"] = Eigen::Matrix4d(post.cov);
  d["innovation_m"] = Eigen::Vector2d(summary.innovation_m);
  d["innovation_cov_m2"] = Eigen::Matrix2d(summary.innovation_cov_m2);
  d["iterations"] = summary.iterations;
  d["covariance_repaired"] = summary.covariance_repaired;
  return d;
}

}  // namespace

void DefineTrackerUpdate(py::module_& m) {
  m.def("tracker_update", &TrackerUpdate, py::arg("name"), py::arg("mean"), py::arg("cov"),
        py::arg("y_m"), py::arg("q1"), py::arg("q2"), py::arg("scenario_path"),
        py::arg("overrides"));
  m.def("tracker_names", [] { return TrackerNames(); });
}

}  // namespace bisac::python
