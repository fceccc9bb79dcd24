// `bisac calibrate-psi`: the fixed-point calibration of psi (SPEC section 3)
// on the maneuverable scheme (montecarlo/psi_calibration.h), printed to
// stdout and optionally written as JSON.
#include <algorithm>
#include <cstdint>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "montecarlo/atomic_file.h"
#include "montecarlo/cli/command_line.h"
#include "montecarlo/cli/command_support.h"
#include "montecarlo/cli/scenario_options.h"
#include "montecarlo/progress.h"
#include "montecarlo/psi_calibration.h"
#include "montecarlo/signals.h"

namespace bisac {
namespace {

struct CalibratePsiCommandOptions {
  ScenarioOptions scenario;
  std::int64_t trials = 200, seed = 1;  // signed: "-5" is an error, not 2^64 - 5
  std::optional<double> p;              // absent = the scenario's confidence_p
  int threads = 2;
  bool quiet = false;
  std::string json_path;                // "" = no JSON
  std::optional<double> progress_every_s;
};

void PrintCalibration(const PsiCalibration& result) {
  std::cout << fmt::format("psi = {:.17g}\n", result.psi);
  std::cout << fmt::format("converged: {} after {} iteration(s) (stop when psi changes by < {} %)\n",
                           result.converged ? "yes" : "NO", result.iterations.size(),
                           100.0 * result.rel_tolerance);
  for (std::size_t k = 0; k < result.iterations.size(); ++k) {
    const PsiIteration& it = result.iterations[k];
    std::cout << fmt::format("  iteration {}: psi_in = {:.6g}, {}-quantile of |dh|/|M|_F = {:.6g}, "
                             "coverage = {:.4f} +- {:.4f}\n",
                             k + 1, it.psi_in, result.p, it.quantile, it.coverage, it.coverage_se);
  }
  std::cout << fmt::format("coverage P(|dh| <= eps) = {:.6f} +- {:.6f} (standard error clustered by trial; "
                           "p = {}, {} trials x {} slots, seed {})\n",
                           result.coverage, result.coverage_se, result.p, result.trials,
                           result.slots / std::max<std::uint64_t>(result.trials, 1), result.seed);
}

int RunCalibratePsi(const CalibratePsiCommandOptions& o) {
  std::string why;
  Scenario s;
  if (!o.scenario.Resolve(&s, &why)) return Usage("calibrate-psi", why);
  if (!ProgressEveryIsValid(o.progress_every_s, &why)) return Usage("calibrate-psi", why);
  if (o.trials < 1) return Usage("calibrate-psi", "--trials = " + std::to_string(o.trials) + ": must be an integer >= 1");
  if (o.seed < 0) return Usage("calibrate-psi", "--seed = " + std::to_string(o.seed) + ": must be an integer >= 0");
  PsiCalibrationOptions options;
  options.trials = static_cast<std::uint64_t>(o.trials);
  options.p = o.p ? *o.p : s.confidence_p;
  options.seed = static_cast<std::uint64_t>(o.seed);
  options.threads = o.threads;
  if (!options.IsValid(&why)) return Usage("calibrate-psi", "--" + why);
  InstallInterruptHandlers();
  options.stop = &InterruptFlag();
  ProgressMeter progress(!o.quiet && StderrIsTerminal(), options.trials,
                         o.quiet ? 0.0 : o.progress_every_s.value_or(0.0));
  options.progress = &progress;
  PsiCalibration result;
  const RunStatus status = CalibratePsi(s, options, &result, &why);
  progress.Finish();
  if (status == RunStatus::kInvalid) return Usage("calibrate-psi", why);
  if (status == RunStatus::kInterrupted) return Interrupted("calibrate-psi", "stopped");
  PrintCalibration(result);
  if (!o.json_path.empty() && !WriteFileAtomically(o.json_path, result.ToJson().dump(2) + "\n", &why)) {
    std::cerr << "bisac calibrate-psi: error: " << why << "\n";
    return kRuntimeError;
  }
  return result.converged ? 0 : kRuntimeError;
}

}  // namespace

Subcommand AddCalibratePsiCommand(CLI::App& app, const Invocation&) {
  auto o = std::make_shared<CalibratePsiCommandOptions>();
  CLI::App* cmd = app.add_subcommand("calibrate-psi", "fixed-point calibration of psi (SPEC section 3) on the maneuverable scheme");
  cmd->add_option("--trials", o->trials, "trials per iteration (default 200)");
  cmd->add_option("--p", o->p, "quantile / confidence p (default: the scenario's confidence_p, 0.95)");
  cmd->add_option("--seed", o->seed, "seed of the calibration trials (default 1)");
  cmd->add_option("--threads", o->threads, "OpenMP threads (default 2)");
  cmd->add_option("--json", o->json_path, "also write the result as JSON to this file");
  cmd->add_flag("--quiet", o->quiet, "no progress on stderr");
  cmd->add_option("--progress-every", o->progress_every_s,
                  "S: a progress line every S seconds even when stderr is not a terminal (job logs)");
  o->scenario.Add(cmd, /*with_pt=*/true);
  cmd->footer(Example({"bisac calibrate-psi --trials 100 --seed 2"}));
  return {cmd, [o] { return RunCalibratePsi(*o); }};
}

}  // namespace bisac
