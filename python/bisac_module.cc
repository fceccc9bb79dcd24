// bisac._bisac: the pybind11 extension behind the Python module `bisac`
// (issue 14). Each function goes through the command line's own code path:
// its argument checks (so a bad argument raises ValueError with the command
// line's message), its model call and its writer (so the results are the
// command line's, bit for bit). python/bisac/__init__.py turns the texts the
// writers produce into numpy columns.
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "core/episode.h"
#include "core/planner_registry.h"
#include "montecarlo/campaign.h"
#include "montecarlo/build_info.h"
#include "montecarlo/episode_command.h"
#include "montecarlo/eval_command.h"
#include "montecarlo/output_lock.h"
#include "montecarlo/runner.h"
#include "montecarlo/summary_writer.h"
#include "python/interruptible_call.h"
#include "python/python_planner.h"
#include "python/python_values.h"
#include "python/tracker_binding.h"

namespace py = pybind11;

namespace bisac::python {
namespace {

// The defaults with `overrides` (a dict of scenario fields, or None) set; the
// command line's scenario options then apply over it (ResolveScenarioArgs).
Scenario WithOverrides(const py::object& overrides) {
  Scenario s;
  std::string why;
  if (!overrides.is_none() && !ApplyScenarioOverrides(overrides.cast<py::dict>(), &s, &why)) {
    throw py::value_error(why);
  }
  return s;
}

// `bisac eval`: the JSON object as a dict.
py::object Eval(const std::string& u, const std::string& q1, const std::string& q2,
                const std::string& eps, const std::string& gamma_text, const std::string& pt_text,
                const std::string& scenario_path, const py::object& overrides,
                const std::string& objective_text, const std::string& mpp_text) {
  const EvalArgs a{u, q1, q2, eps, scenario_path, gamma_text, pt_text, objective_text, mpp_text};
  Scenario s = WithOverrides(overrides);
  EvalInput in;
  std::string why;
  if (!ResolveEvalArgs(a, &s, &in, &why)) throw py::value_error(why);
  return ToPython(Evaluate(s, in));
}

// CLI11's message for a negative --seed / --trial (kNonNegativeInteger).
void CheckNonNegative(const char* option, std::int64_t v) {
  if (v < 0) {
    throw py::value_error(std::string(option) + ": '" + std::to_string(v) + "': must be an integer >= 0");
  }
}

// `bisac episode`: the trace CSV text (EpisodeCsv), GIL released while it
// runs; Ctrl-C stops it at the next slot (KeyboardInterrupt).
std::string EpisodeTrace(const std::string& scheme_text, const std::string& fixed_text,
                         std::int64_t seed, std::int64_t trial, const std::string& gamma_text,
                         const std::string& pt_text, const std::string& scenario_path,
                         const py::object& overrides) {
  CheckNonNegative("--seed", seed);
  CheckNonNegative("--trial", trial);
  Scenario s = WithOverrides(overrides);
  std::string why;
  if (!ResolveScenarioArgs(scenario_path, gamma_text, pt_text, &s, &why)) throw py::value_error(why);
  SchemeConfig scheme;
  if (!ParseSchemeArgs(scheme_text, fixed_text, &scheme, &why)) throw py::value_error(why);
  std::unique_ptr<Planner> planner = CreatePlanner(scheme.planner, s, &why);
  if (planner == nullptr) throw py::value_error(why);
  std::atomic<int> stop{0};
  const Episode episode(s, StoppablePlanner(std::move(planner), &stop), scheme.planner);
  std::string csv;
  CallInterruptibly([&] {
    csv = EpisodeCsv(episode.Run(static_cast<std::uint64_t>(seed), static_cast<std::uint64_t>(trial)));
  }, &stop);
  return csv;
}

// `schemes`: the campaign's schemes replaced by these (checked as the
// campaign file's list is).
void OverrideSchemes(const std::vector<std::string>& schemes, Campaign* campaign) {
  campaign->schemes.clear();
  for (const std::string& label : schemes) {
    SchemeConfig sc;
    if (!ParseSchemeLabel(label, &sc)) {
      std::string list;
      for (const std::string& n : PlannerNames()) list += (list.empty() ? "" : ", ") + n;
      throw py::value_error("schemes: '" + label + "' is not a scheme label (" + list + ")");
    }
    campaign->schemes.push_back(sc);
  }
  std::string why;
  if (!campaign->IsValid(&why)) throw py::value_error(why);
}

// `bisac run`: (summary.csv text, meta.json as a dict, psi); with `out`, the
// campaign's files are written there as the command line writes them, once the
// whole run has succeeded (a planner's exception or Ctrl-C writes nothing).
py::tuple Run(const std::string& campaign_path, std::optional<std::int64_t> trials,
              std::optional<std::int64_t> seed, int threads, const std::string& out,
              const std::optional<std::vector<std::string>>& schemes,
              const std::optional<std::string>& tracker) {
  Campaign campaign;
  std::string why;
  if (!LoadRunCampaign({campaign_path, trials, seed, threads, tracker}, &campaign, &why)) {
    throw py::value_error(why);
  }
  if (schemes) OverrideSchemes(*schemes, &campaign);
  std::vector<std::string> labels;
  for (const SchemeConfig& sc : campaign.schemes) labels.push_back(sc.Label());
  nlohmann::json python_planners = PythonPlannerSources(labels);
  // One process per output folder (montecarlo/output_lock.h): refused with
  // RuntimeError naming the holder's pid and host.
  OutputLock lock;
  if (!out.empty()) {
    std::string note;
    if (!lock.Acquire(OutputLockPath(out), "python bisac.run(" + campaign_path + ", out=" + out + ")",
                      &why, &note)) {
      if (!lock.io_error()) throw std::runtime_error(why);  // in use by another run
      PyErr_SetString(PyExc_OSError, why.c_str());
      throw py::error_already_set();
    }
    if (!note.empty()) PyErr_WarnEx(PyExc_RuntimeWarning, note.c_str(), 1);
  }
  std::atomic<int> stop{0};
  RunOptions options;
  options.threads = threads;
  options.stop = &stop;
  CampaignSummary summary;
  RunStatus status = RunStatus::kOk;
  CallInterruptibly([&] { status = RunCampaign(campaign, options, &summary, &why); }, &stop);
  if (status == RunStatus::kInvalid) throw py::value_error(why);
  summary.python_planners = std::move(python_planners);
  std::string csv;
  nlohmann::json meta;
  bool written = true;
  {
    py::gil_scoped_release release;
    csv = SummaryCsv(summary);
    meta = MetaJson(summary);
    if (!out.empty()) written = WriteCampaignOutputs(out, summary, &why);
  }
  if (!written) {
    PyErr_SetString(PyExc_OSError, why.c_str());
    throw py::error_already_set();
  }
  return py::make_tuple(csv, ToPython(meta), summary.psi);
}

}  // namespace
}  // namespace bisac::python

PYBIND11_MODULE(_bisac, m) {
  namespace bp = bisac::python;
  m.doc() = "bisac's C++ core; use the Python package `bisac` (python/bisac/__init__.py).";
  m.attr("__version__") = BISAC_VERSION;
  m.def("build_info", [] {
    py::dict d;
    d["version"] = BISAC_VERSION;
    d["git_commit"] = bisac::GitCommit();
    d["build_id"] = bisac::BuildId();
    d["libraries"] = bp::ToPython(bisac::LibraryVersions());
    return d;
  });
  m.def("eval", &bp::Eval, py::arg("u"), py::arg("q1"), py::arg("q2"), py::arg("eps"),
        py::arg("gamma_c_db"), py::arg("pt_dbm"), py::arg("scenario_path"), py::arg("overrides"),
        py::arg("objective"), py::arg("mpp"));
  m.def("episode", &bp::EpisodeTrace, py::arg("scheme"), py::arg("fixed"), py::arg("seed"),
        py::arg("trial"), py::arg("gamma_c_db"), py::arg("pt_dbm"), py::arg("scenario_path"),
        py::arg("overrides"));
  m.def("run", &bp::Run, py::arg("campaign"), py::arg("trials"), py::arg("seed"),
        py::arg("threads"), py::arg("out"), py::arg("schemes"), py::arg("tracker") = py::none());
  bp::DefinePythonPlanners(m);
  bp::DefineTrackerUpdate(m);
}
