// The bisac command line (CLI11). Subcommands:
//   eval      the model at one geometry (JSON)
//   episode   one closed-loop episode of a scheme, traced per slot (CSV)
//   run       a Monte Carlo campaign (TOML) -> DIR/summary.csv, timing.csv,
//             trajectories.csv, meta.json
//   calibrate-psi  the fixed-point calibration of psi (SPEC section 3)
//   merge     the shard files of `run --shard I/N` -> the files of `run` (issue 7;
//             `run --mpi` under mpirun: montecarlo/cluster_command.h)
// Bad arguments print one line naming the argument and exit with status 2.
// `bisac --version` prints the version, commit and library versions; every --help ends with an
// example (issue 14).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <iostream>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "core/episode.h"
#include "core/planner_registry.h"
#include "montecarlo/atomic_file.h"
#include "montecarlo/build_info.h"
#include "montecarlo/campaign.h"
#include "montecarlo/checkpoint.h"
#include "montecarlo/cluster_command.h"
#include "montecarlo/episode_command.h"
#include "montecarlo/eval_command.h"
#include "montecarlo/output_lock.h"
#include "montecarlo/progress.h"
#include "montecarlo/psi_calibration.h"
#include "montecarlo/runner.h"
#include "montecarlo/scenario_file.h"
#include "montecarlo/signals.h"
#include "montecarlo/summary_writer.h"

namespace {

constexpr int kUsageError = 2;
constexpr int kRuntimeError = 1;

// Exit status of a run stopped by a signal: 128 + signal (130 SIGINT, 143 SIGTERM).
int Interrupted(const std::string& cmd, const std::string& what) {
  const int sig = bisac::InterruptSignal();
  std::cerr << "bisac " << cmd << ": interrupted by " << bisac::SignalName(sig) << ": " << what
            << "\n";
  return 128 + sig;
}

// CLI11's conversion errors name the option and the value but not what is
// allowed (issue 6): "Could not convert: --slot = x" gets ": must be an integer".
std::string WithAllowed(CLI::App& app, const CLI::ParseError& e) {
  std::string msg = e.what();
  const std::string prefix = "Could not convert: ";
  if (msg.rfind(prefix, 0) != 0) return msg;
  const std::size_t eq = msg.find(" = ", prefix.size());
  const std::string name = msg.substr(prefix.size(), eq == std::string::npos ? std::string::npos : eq - prefix.size());
  for (CLI::App* sub : app.get_subcommands()) {
    const CLI::Option* opt = sub->get_option_no_throw(name);
    if (opt == nullptr) continue;
    const std::string type = opt->get_type_name();
    const bool list = opt->get_expected_max() > 1;
    if (type.find("INT") != std::string::npos) return msg + (list ? ": must be integers" : ": must be an integer");
    if (type.find("FLOAT") != std::string::npos) {
      return msg + (list ? ": must be finite numbers, comma-separated" : ": must be a finite number");
    }
  }
  return msg;
}

// Issue 6: a non-negative integer option, with a message saying so (CLI11's
// NonNegativeNumber prints its range as 0 to 1.8e308 in full).
const CLI::Validator kNonNegativeInteger(
    [](std::string& v) -> std::string {
      std::int64_t x = 0;
      if (!CLI::detail::lexical_cast(v, x) || x < 0) return "'" + v + "': must be an integer >= 0";
      return std::string();
    },
    "INT>=0");

// The footer of a subcommand's --help (issue 14): "Example:" and commands that
// work as written from the source tree (tests/cli_help_test.cc runs them).
std::string Example(std::initializer_list<const char*> commands) {
  std::string text = "Example:";
  for (const char* c : commands) text += std::string("\n  ") + c;
  return text;
}

int Usage(const std::string& cmd, const std::string& message) {
  std::cerr << "bisac " << cmd << ": error: " << message << "\n";
  return kUsageError;
}

// --progress-every S: absent, or a finite number of seconds > 0.
bool ProgressEveryIsValid(const std::optional<double>& seconds, std::string* why) {
  if (!seconds || (std::isfinite(*seconds) && *seconds > 0.0)) return true;
  *why = fmt::format("--progress-every = {}: must be a finite number of seconds > 0", *seconds);
  return false;
}

// Options every model subcommand shares: the scenario file and the overrides.
struct ScenarioArgs {
  std::string scenario_path;
  std::string gamma_text;
  std::optional<double> pt_dbm;

  void Add(CLI::App* cmd, bool with_pt) {
    cmd->add_option("--scenario", scenario_path, "scenario TOML file (default: the paper scenario)");
    cmd->add_option("--gamma-c-db", gamma_text, "SNR threshold gamma_c [dB] or 'off' (default: scenario)");
    if (with_pt) cmd->add_option("--pt-dbm", pt_dbm, "transmit power Pt [dBm] (default: scenario)");
  }

  // Loads and validates; on failure sets *why to the message.
  bool Resolve(bisac::Scenario* s, std::string* why) const {
    if (!scenario_path.empty() && !bisac::LoadScenarioFile(scenario_path, s, why)) {
      *why = "--scenario: " + *why;
      return false;
    }
    if (!gamma_text.empty() && !bisac::ParseGammaC(gamma_text, "--gamma-c-db", &s->snr_threshold_db, why)) {
      return false;
    }
    if (pt_dbm) {
      if (!std::isfinite(*pt_dbm)) {
        *why = "--pt-dbm = " + std::to_string(*pt_dbm) + ": must be a finite number [dBm]";
        return false;
      }
      s->tx_power_dbm = *pt_dbm;
    }
    std::string inner;
    if (!s->IsValid(&inner)) {
      *why = "scenario: " + inner;
      return false;
    }
    return true;
  }
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bisac: Monte Carlo harness for an airborne maneuverable bi-static ISAC system"};
  app.require_subcommand(1);
  app.set_version_flag("--version", bisac::VersionText());  // version, commit, libraries (issue 14)
  app.footer(Example({"bisac eval --u 100,100 --q1 140,100 --q2 120,200"}));

  // --- eval ---
  bisac::EvalArgs eval_args;  // montecarlo/eval_command.h (in-process, fuzzed)
  CLI::App* eval = app.add_subcommand("eval", "CRB, FIM, SNR and robust-SNR radius at one geometry (JSON)");
  bisac::AddEvalOptions(eval, &eval_args);
  eval->footer(Example({"bisac eval --u 100,100 --q1 140,100 --q2 120,200 --gamma-c-db 25"}));

  // --- episode ---
  ScenarioArgs episode_args;
  std::string scheme_text = "maneuverable", fixed_text = "f1", trace_path, objective_text;
  std::int64_t seed = 1, trial = 0;
  CLI::App* episode = app.add_subcommand("episode", "one closed-loop episode of a scheme (per-slot CSV trace)");
  episode->add_option("--scheme", scheme_text,
                      "a registered planner: " + fmt::format("{}", fmt::join(bisac::PlannerNames(), " | ")) +
                          " (semi_dynamic with --fixed: semi_dynamic_f1 or _f2)");
  episode->add_option("--fixed", fixed_text, "semi_dynamic UAV-2 placement: f1 | f2");
  episode->add_option("--objective", objective_text, "planner objective: crb | pcrb (default: scenario)");
  episode->add_option("--seed", seed, "campaign seed >= 0 (common random numbers across schemes)")
      ->check(kNonNegativeInteger);
  episode->add_option("--trial", trial, "trial index >= 0 within the seed")->check(kNonNegativeInteger);
  episode->add_option("--trace", trace_path, "output CSV, one row per slot")->required();
  episode_args.Add(episode, /*with_pt=*/true);
  episode->footer(Example({"bisac episode --scheme semi_dynamic --fixed f2 --seed 1 --trace f2.csv"}));

  // --- convergence ---
  ScenarioArgs conv_args;
  std::vector<double> conv_pt = {30.0, 35.0, 40.0, 45.0};
  int conv_slot = 2;
  std::int64_t conv_seed = 1;
  std::string conv_out;
  CLI::App* conv = app.add_subcommand(
      "convergence", "CRB at every SCA iterate of one slot, per transmit power (the letter's Fig. 2; CSV)");
  conv->add_option("--pt-dbm", conv_pt, "transmit powers Pt [dBm]")->delimiter(',');
  conv->add_option("--slot", conv_slot, "slot n >= 2 of the maneuverable episode");
  conv->add_option("--seed", conv_seed, "campaign seed >= 0 (trial 0)")->check(kNonNegativeInteger);
  conv->add_option("--out", conv_out, "output CSV")->required();
  conv_args.Add(conv, /*with_pt=*/false);
  conv->footer(Example({"bisac convergence --pt-dbm 30,35,40,45 --slot 2 --seed 1 --out convergence.csv"}));

  // --- run ---
  std::string campaign_path, out_dir;
  int run_threads = 2;
  std::optional<std::int64_t> run_trials, run_seed;  // signed: "-5" is an error, not 2^64 - 5
  bool run_quiet = false;
  CLI::App* run = app.add_subcommand("run", "a Monte Carlo campaign (TOML): summary.csv, timing.csv, trajectories.csv, meta.json");
  run->add_option("campaign", campaign_path, "campaign TOML file")->required();
  run->add_option("--out", out_dir, "output folder (default: the campaign's output)");
  run->add_option("--threads", run_threads, "OpenMP threads (default 2; results do not depend on it)");
  run->add_option("--trials", run_trials, "trials per sweep point (default: the campaign's; calibration_trials unchanged)");
  run->add_option("--seed", run_seed, "campaign seed (default: the campaign's)");
  run->add_flag("--quiet", run_quiet, "no progress on stderr");
  std::optional<double> run_progress_s;
  run->add_option("--progress-every", run_progress_s,
                  "S: a progress line every S seconds even when stderr is not a terminal (job logs)");
  // Cluster runs (issue 7; montecarlo/cluster_command.h).
  std::string run_shard;
  bool run_mpi = false;
  run->add_option("--shard", run_shard, "I/N: run only blocks b with b mod N == I; write DIR/shard-I-of-N.bisacshard (see `bisac merge`)");
  run->add_flag("--mpi", run_mpi, "spread the blocks over the MPI ranks (under mpirun; needs a BISAC_WITH_MPI build)");
  // Checkpoints and --resume (issue 15; montecarlo/checkpoint.h, docs/checkpoints.md).
  double run_checkpoint_s = 30.0;
  bool run_resume = false;
  run->add_option("--checkpoint-every", run_checkpoint_s,
                  "S: keep the finished trials in DIR/checkpoint.bisackpt every S seconds and when "
                  "interrupted (default 30; fractions allowed; 0: no checkpoint)");
  run->add_flag("--resume", run_resume, "continue from DIR's checkpoint (refused when it is of another run); "
                                        "without one, start clean");
  run->footer(Example({"bisac run montecarlo/campaigns/smoke.toml --trials 16 --out smoke"}));

  // --- merge ---
  std::vector<std::string> merge_inputs;
  std::string merge_out;
  bool merge_quiet = false;
  CLI::App* merge = app.add_subcommand("merge", "merge the shard files of `bisac run --shard`: summary.csv, timing.csv, trajectories.csv, meta.json");
  merge->add_option("inputs", merge_inputs, "shard files, or folders of *.bisacshard files")->required();
  merge->add_option("--out", merge_out, "output folder (default: the campaign's output)");
  merge->add_flag("--quiet", merge_quiet, "no summary line on stderr");
  merge->footer(Example({"bisac run montecarlo/campaigns/smoke.toml --trials 128 --shard 0/2 --out shards",
                         "bisac run montecarlo/campaigns/smoke.toml --trials 128 --shard 1/2 --out shards",
                         "bisac merge shards --out smoke"}));

  // --- calibrate-psi ---
  ScenarioArgs cal_args;
  std::int64_t cal_trials = 200, cal_seed = 1;  // signed: "-5" is an error, not 2^64 - 5
  std::optional<double> cal_p;
  int cal_threads = 2;
  bool cal_quiet = false;
  std::string cal_json;
  CLI::App* calibrate = app.add_subcommand("calibrate-psi", "fixed-point calibration of psi (SPEC section 3) on the maneuverable scheme");
  calibrate->add_option("--trials", cal_trials, "trials per iteration (default 200)");
  calibrate->add_option("--p", cal_p, "quantile / confidence p (default: the scenario's confidence_p, 0.95)");
  calibrate->add_option("--seed", cal_seed, "seed of the calibration trials (default 1)");
  calibrate->add_option("--threads", cal_threads, "OpenMP threads (default 2)");
  calibrate->add_option("--json", cal_json, "also write the result as JSON to this file");
  calibrate->add_flag("--quiet", cal_quiet, "no progress on stderr");
  std::optional<double> cal_progress_s;
  calibrate->add_option("--progress-every", cal_progress_s,
                        "S: a progress line every S seconds even when stderr is not a terminal (job logs)");
  cal_args.Add(calibrate, /*with_pt=*/true);
  calibrate->footer(Example({"bisac calibrate-psi --trials 100 --seed 2"}));

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string sub = "command";
    for (const CLI::App* s : app.get_subcommands()) sub = s->get_name();
    return Usage(sub, WithAllowed(app, e));
  }

  std::string why;
  if (eval->parsed()) return bisac::RunEval(eval_args, std::cout, std::cerr);

  if (episode->parsed()) {
    bisac::Scenario s;
    if (!episode_args.Resolve(&s, &why)) return Usage("episode", why);
    if (!objective_text.empty() && !bisac::FromString(objective_text, &s.objective)) {
      return Usage("episode", "--objective = '" + objective_text + "': must be crb or pcrb");
    }
    bisac::SchemeConfig scheme;
    if (!bisac::ParseSchemeArgs(scheme_text, fixed_text, &scheme, &why)) return Usage("episode", why);
    const bisac::Episode runner(s, scheme);
    const std::vector<bisac::SlotRecord> slots = runner.Run(static_cast<std::uint64_t>(seed), static_cast<std::uint64_t>(trial));
    if (!bisac::WriteFileAtomically(trace_path, bisac::EpisodeCsv(slots), &why)) {
      std::cerr << "bisac episode: error: " << why << "\n";
      return kRuntimeError;
    }
    std::cerr << bisac::EpisodeSummaryText(scheme, slots);
    return 0;
  }
  if (conv->parsed()) {
    bisac::Scenario s;
    if (!conv_args.Resolve(&s, &why)) return Usage("convergence", why);
    if (conv_slot < 2 || conv_slot > s.num_slots) {  // issue 6: a huge slot ran out of memory
      return Usage("convergence", "--slot = " + std::to_string(conv_slot) +
                                      ": must be an integer >= 2 and <= num_slots = " +
                                      std::to_string(s.num_slots));
    }
    for (double pt : conv_pt) {
      if (!std::isfinite(pt)) return Usage("convergence", "--pt-dbm: every power must be a finite number [dBm]");
    }
    if (!bisac::WriteFileAtomically(conv_out, bisac::ConvergenceCsv(s, conv_pt, conv_slot, static_cast<std::uint64_t>(conv_seed), 0), &why)) {
      std::cerr << "bisac convergence: error: " << why << "\n";
      return kRuntimeError;
    }
    return 0;
  }

  if (run->parsed()) {
    bisac::Campaign campaign;
    if (!bisac::LoadRunCampaign({campaign_path, run_trials, run_seed, run_threads}, &campaign, &why)) {
      return Usage("run", why);
    }
    if (!ProgressEveryIsValid(run_progress_s, &why)) return Usage("run", why);
    const std::string dir = out_dir.empty() ? campaign.output_dir : out_dir;
    if (!(std::isfinite(run_checkpoint_s) && run_checkpoint_s >= 0.0)) {
      return Usage("run", fmt::format("--checkpoint-every = {}: must be a finite number of seconds >= 0 "
                                      "(0: no checkpoint)", run_checkpoint_s));
    }
    if (!run_shard.empty() || run_mpi) {
      bisac::ClusterRunArgs cargs;
      cargs.command = bisac::CommandLine(argc, argv);
      cargs.campaign_path = campaign_path;
      if (run_trials) cargs.trials = static_cast<std::uint64_t>(*run_trials);
      if (run_seed) cargs.seed = static_cast<std::uint64_t>(*run_seed);
      cargs.shard = run_shard;
      cargs.mpi = run_mpi;
      cargs.dir = dir;
      cargs.threads = run_threads;
      cargs.quiet = run_quiet;
      cargs.progress_every_s = run_progress_s.value_or(0.0);
      cargs.checkpoint_every_s = run_checkpoint_s;
      cargs.resume = run_resume;
      cargs.resume_command = bisac::ResumeCommand(argc, argv);
      return bisac::ClusterRunCommand(cargs, campaign);
    }

    // Issue 6: a run starts clean (results are written only when it
    // completes) unless --resume finds a checkpoint (issue 15); say which,
    // and whether DIR holds an earlier run's results or checkpoint.
    bisac::OutputLock lock;  // one process per output folder (montecarlo/output_lock.h)
    if (const int rc = bisac::LockForCommand(bisac::OutputLockPath(dir), "run", argc, argv, &lock)) return rc;
    const std::string checkpoint_path =
        (std::filesystem::path(dir) / bisac::CheckpointFileName({}, false)).string();
    const bool has_checkpoint = std::filesystem::exists(checkpoint_path);
    if (!run_resume || !has_checkpoint) {
      if (std::filesystem::exists(std::filesystem::path(dir) / "meta.json")) {
        std::cerr << "bisac run: " << dir << " holds complete results of an earlier run; starting clean "
                  << "(they are replaced only when this run completes)\n";
      } else {
        std::cerr << "bisac run: no complete results in " << dir << " from an earlier run; starting clean\n";
      }
    }
    if (!run_resume && has_checkpoint) {
      std::cerr << "bisac run: " << checkpoint_path << " is the checkpoint of an interrupted run; not "
                << "resumed without --resume (this run replaces it at its first checkpoint)\n";
    }
    // Temporaries of the outputs left by a run killed while writing them.
    for (const char* name : {"summary.csv", "timing.csv", "trajectories.csv", "trials.csv", "meta.json"}) {
      bisac::RemoveStaleTemporaries((std::filesystem::path(dir) / name).string());
    }
    bisac::InstallInterruptHandlers();
    bisac::RunOptions options;
    options.threads = run_threads;
    options.progress = !run_quiet && bisac::StderrIsTerminal();
    if (!run_quiet) options.progress_every_s = run_progress_s.value_or(0.0);
    options.stop = &bisac::InterruptFlag();
    options.checkpoint.path = checkpoint_path;
    options.checkpoint.every_s = run_checkpoint_s;
    options.checkpoint.resume = run_resume;
    options.checkpoint.log = [](const std::string& m) { std::cerr << "bisac run: " << m << "\n"; };
    options.checkpoint.resume_command = bisac::ResumeCommand(argc, argv);
    bisac::CampaignSummary summary;
    bisac::CheckpointReport checkpoint;
    bisac::RunStatus status;
    try {
      status = bisac::RunCampaign(campaign, options, &summary, &why, &checkpoint);
    } catch (const std::exception& e) {
      std::cerr << "bisac run: error: " << e.what() << "; nothing written\n";
      return kRuntimeError;
    }
    if (status == bisac::RunStatus::kInvalid || status == bisac::RunStatus::kRefused) {
      return Usage("run", why);
    }
    if (status == bisac::RunStatus::kInterrupted || bisac::InterruptSignal() != 0) {
      return Interrupted("run", "stopped; no results written to " + dir + "; " +
                                    bisac::InterruptedCheckpointNote(checkpoint, options.checkpoint.resume_command));
    }
    if (!bisac::WriteCampaignOutputs(dir, summary, &why)) {
      std::cerr << "bisac run: error: " << why << "\n";
      return kRuntimeError;
    }
    if (!bisac::RemoveCheckpoint(checkpoint_path, &why)) std::cerr << "bisac run: warning: " << why << "\n";
    for (const std::string& w : bisac::PsiCalibrationWarnings(summary)) std::cerr << "bisac run: warning: " << w << "\n";
    if (!run_quiet) {
      std::cerr << fmt::format("bisac run: {}: {} point(s) x {} scheme(s) x {} trials, {}, "
                               "{:.1f} s; wrote {}/summary.csv, timing.csv, trajectories.csv, meta.json\n",
                               campaign.name, summary.points.size(), campaign.schemes.size(),
                               campaign.trials, bisac::PsiText(summary), summary.wall_s, dir);
    }
    return 0;
  }

  if (merge->parsed()) return bisac::MergeCommand(merge_inputs, merge_out, merge_quiet);

  if (calibrate->parsed()) {
    bisac::Scenario s;
    if (!cal_args.Resolve(&s, &why)) return Usage("calibrate-psi", why);
    if (!ProgressEveryIsValid(cal_progress_s, &why)) return Usage("calibrate-psi", why);
    if (cal_trials < 1) {
      return Usage("calibrate-psi", "--trials = " + std::to_string(cal_trials) + ": must be an integer >= 1");
    }
    if (cal_seed < 0) {
      return Usage("calibrate-psi", "--seed = " + std::to_string(cal_seed) + ": must be an integer >= 0");
    }
    bisac::PsiCalibrationOptions options;
    options.trials = static_cast<std::uint64_t>(cal_trials);
    options.p = cal_p ? *cal_p : s.confidence_p;
    options.seed = static_cast<std::uint64_t>(cal_seed);
    options.threads = cal_threads;
    if (!options.IsValid(&why)) return Usage("calibrate-psi", "--" + why);
    bisac::InstallInterruptHandlers();
    options.stop = &bisac::InterruptFlag();
    bisac::ProgressMeter progress(!cal_quiet && bisac::StderrIsTerminal(), options.trials,
                                  cal_quiet ? 0.0 : cal_progress_s.value_or(0.0));
    options.progress = &progress;
    bisac::PsiCalibration result;
    const bisac::RunStatus status = bisac::CalibratePsi(s, options, &result, &why);
    progress.Finish();
    if (status == bisac::RunStatus::kInvalid) return Usage("calibrate-psi", why);
    if (status == bisac::RunStatus::kInterrupted) return Interrupted("calibrate-psi", "stopped");
    std::cout << fmt::format("psi = {:.17g}\n", result.psi);
    std::cout << fmt::format("converged: {} after {} iteration(s) (stop when psi changes by < {} %)\n",
                             result.converged ? "yes" : "NO", result.iterations.size(),
                             100.0 * result.rel_tolerance);
    for (std::size_t k = 0; k < result.iterations.size(); ++k) {
      const bisac::PsiIteration& it = result.iterations[k];
      std::cout << fmt::format("  iteration {}: psi_in = {:.6g}, {}-quantile of |dh|/|M|_F = {:.6g}, "
                               "coverage = {:.4f} +- {:.4f}\n",
                               k + 1, it.psi_in, result.p, it.quantile, it.coverage, it.coverage_se);
    }
    std::cout << fmt::format("coverage P(|dh| <= eps) = {:.6f} +- {:.6f} (standard error clustered by trial; "
                             "p = {}, {} trials x {} slots, seed {})\n",
                             result.coverage, result.coverage_se, result.p, result.trials,
                             result.slots / std::max<std::uint64_t>(result.trials, 1), result.seed);
    if (!cal_json.empty() &&
        !bisac::WriteFileAtomically(cal_json, result.ToJson().dump(2) + "\n", &why)) {
      std::cerr << "bisac calibrate-psi: error: " << why << "\n";
      return kRuntimeError;
    }
    return result.converged ? 0 : kRuntimeError;
  }
  return 0;
}
