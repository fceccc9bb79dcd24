// `bisac run`: a Monte Carlo campaign (TOML) -> DIR/summary.csv, timing.csv,
// trajectories.csv, meta.json. Written only when the run completes; a
// checkpoint keeps the finished trials (docs/checkpoints.md). With --shard or
// --mpi the cluster side runs it (montecarlo/cluster_command.h).
#include <cmath>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "montecarlo/atomic_file.h"
#include "montecarlo/campaign.h"
#include "montecarlo/checkpoint.h"
#include "montecarlo/cli/command_line.h"
#include "montecarlo/cli/command_support.h"
#include "montecarlo/cluster_command.h"
#include "montecarlo/output_lock.h"
#include "montecarlo/report_command.h"
#include "montecarlo/runner.h"
#include "montecarlo/signals.h"
#include "montecarlo/summary_writer.h"

namespace bisac {
namespace {

struct RunCommandOptions {
  std::string campaign_path;
  std::string out_dir;  // "" = the campaign's output
  int threads = 2;
  std::optional<std::int64_t> trials, seed;  // signed: "-5" is an error, not 2^64 - 5
  std::string tracker;  // "" = the campaign's
  bool quiet = false;
  std::optional<double> progress_every_s;
  std::string shard;  // "I/N" or ""
  bool mpi = false;
  double checkpoint_every_s = 30.0;
  bool resume = false;
  bool report = false;  // then `bisac report DIR` (montecarlo/report_command.h)
};

// --shard or --mpi: the blocks of this process only (montecarlo/cluster_command.h).
int RunOnCluster(const RunCommandOptions& o, const Campaign& campaign, const std::string& dir,
                 const Invocation& invocation) {
  ClusterRunArgs cargs;
  cargs.campaign_path = o.campaign_path;
  if (o.trials) cargs.trials = static_cast<std::uint64_t>(*o.trials);
  if (o.seed) cargs.seed = static_cast<std::uint64_t>(*o.seed);
  cargs.shard = o.shard;
  cargs.mpi = o.mpi;
  cargs.dir = dir;
  cargs.threads = o.threads;
  cargs.quiet = o.quiet;
  cargs.progress_every_s = o.progress_every_s.value_or(0.0);
  cargs.checkpoint_every_s = o.checkpoint_every_s;
  cargs.resume = o.resume;
  cargs.resume_command = ResumeCommand(invocation.argc, invocation.argv);
  cargs.command = CommandLine(invocation.argc, invocation.argv);
  return ClusterRunCommand(cargs, campaign);
}

// A run starts clean (results are written only when it completes) unless
// --resume finds a checkpoint; say which, and whether DIR holds an earlier
// run's results or checkpoint. Then removes the temporaries of the outputs
// left by a run killed while writing them.
void AnnounceStart(const RunCommandOptions& o, const std::string& dir, const std::string& checkpoint_path) {
  const bool has_checkpoint = std::filesystem::exists(checkpoint_path);
  if (!o.resume || !has_checkpoint) {
    if (std::filesystem::exists(std::filesystem::path(dir) / "meta.json")) {
      std::cerr << "bisac run: " << dir << " holds complete results of an earlier run; starting clean "
                << "(they are replaced only when this run completes)\n";
    } else {
      std::cerr << "bisac run: no complete results in " << dir << " from an earlier run; starting clean\n";
    }
  }
  if (!o.resume && has_checkpoint) {
    std::cerr << "bisac run: " << checkpoint_path << " is the checkpoint of an interrupted run; not "
              << "resumed without --resume (this run replaces it at its first checkpoint)\n";
  }
  for (const char* name : {"summary.csv", "timing.csv", "trajectories.csv", "trials.csv", "meta.json"}) {
    RemoveStaleTemporaries((std::filesystem::path(dir) / name).string());
  }
}

RunOptions LocalRunOptions(const RunCommandOptions& o, const std::string& checkpoint_path,
                           const Invocation& invocation) {
  RunOptions options;
  options.threads = o.threads;
  options.progress = !o.quiet && StderrIsTerminal();
  if (!o.quiet) options.progress_every_s = o.progress_every_s.value_or(0.0);
  options.stop = &InterruptFlag();
  options.checkpoint.path = checkpoint_path;
  options.checkpoint.every_s = o.checkpoint_every_s;
  options.checkpoint.resume = o.resume;
  options.checkpoint.log = [](const std::string& m) { std::cerr << "bisac run: " << m << "\n"; };
  options.checkpoint.resume_command = ResumeCommand(invocation.argc, invocation.argv);
  return options;
}

// The whole campaign in this process; the outputs when it completes.
int RunLocally(const RunCommandOptions& o, const Campaign& campaign, const std::string& dir,
               const Invocation& invocation) {
  OutputLock lock;  // one process per output folder (montecarlo/output_lock.h)
  if (const int rc = LockForCommand(OutputLockPath(dir), "run", invocation.argc, invocation.argv, &lock)) {
    return rc;
  }
  const std::string checkpoint_path = (std::filesystem::path(dir) / CheckpointFileName({}, false)).string();
  AnnounceStart(o, dir, checkpoint_path);
  InstallInterruptHandlers();
  const RunOptions options = LocalRunOptions(o, checkpoint_path, invocation);
  CampaignSummary summary;
  CheckpointReport checkpoint;
  RunStatus status;
  std::string why;
  try {
    status = RunCampaign(campaign, options, &summary, &why, &checkpoint);
  } catch (const std::exception& e) {
    std::cerr << "bisac run: error: " << e.what() << "; nothing written\n";
    return kRuntimeError;
  }
  if (status == RunStatus::kInvalid || status == RunStatus::kRefused) return Usage("run", why);
  if (status == RunStatus::kInterrupted || InterruptSignal() != 0) {
    return Interrupted("run", "stopped; no results written to " + dir + "; " +
                                  InterruptedCheckpointNote(checkpoint, options.checkpoint.resume_command));
  }
  if (!WriteCampaignOutputs(dir, summary, &why)) {
    std::cerr << "bisac run: error: " << why << "\n";
    return kRuntimeError;
  }
  if (!RemoveCheckpoint(checkpoint_path, &why)) std::cerr << "bisac run: warning: " << why << "\n";
  for (const std::string& w : PsiCalibrationWarnings(summary)) std::cerr << "bisac run: warning: " << w << "\n";
  if (!o.quiet) {
    std::cerr << fmt::format("bisac run: {}: {} point(s) x {} scheme(s) x {} trials, {}, "
                             "{:.1f} s; wrote {}/summary.csv, timing.csv, trajectories.csv, meta.json\n",
                             campaign.name, summary.points.size(), campaign.schemes.size(),
                             campaign.trials, PsiText(summary), summary.wall_s, dir);
  }
  return o.report ? ReportCommand({dir, o.quiet}, std::cerr) : 0;
}

int RunRun(const RunCommandOptions& o, const Invocation& invocation) {
  std::string why;
  Campaign campaign;
  if (!LoadRunCampaign({o.campaign_path, o.trials, o.seed, o.threads,
                        o.tracker.empty() ? std::nullopt : std::optional(o.tracker)},
                       &campaign, &why)) {
    return Usage("run", why);
  }
  if (!ProgressEveryIsValid(o.progress_every_s, &why)) return Usage("run", why);
  const std::string dir = o.out_dir.empty() ? campaign.output_dir : o.out_dir;
  if (!(std::isfinite(o.checkpoint_every_s) && o.checkpoint_every_s >= 0.0)) {
    return Usage("run", fmt::format("--checkpoint-every = {}: must be a finite number of seconds >= 0 "
                                    "(0: no checkpoint)", o.checkpoint_every_s));
  }
  if (o.report && (!o.shard.empty() || o.mpi)) {
    return Usage("run", "--report: not with --shard or --mpi (run `bisac report DIR` on the merged folder)");
  }
  if (!o.tracker.empty() && (!o.shard.empty() || o.mpi)) {
    return Usage("run", "--tracker: not with --shard or --mpi (set tracker in the campaign file)");
  }
  if (!o.shard.empty() || o.mpi) return RunOnCluster(o, campaign, dir, invocation);
  return RunLocally(o, campaign, dir, invocation);
}

}  // namespace

Subcommand AddRunCommand(CLI::App& app, const Invocation& invocation) {
  auto o = std::make_shared<RunCommandOptions>();
  CLI::App* cmd = app.add_subcommand("run", "a Monte Carlo campaign (TOML): summary.csv, timing.csv, trajectories.csv, meta.json");
  cmd->add_option("campaign", o->campaign_path, "campaign TOML file")->required();
  cmd->add_option("--out", o->out_dir, "output folder (default: the campaign's output)");
  cmd->add_option("--threads", o->threads, "OpenMP threads (default 2; results do not depend on it)");
  cmd->add_option("--trials", o->trials, "trials per sweep point (default: the campaign's; calibration_trials unchanged)");
  cmd->add_option("--seed", o->seed, "campaign seed (default: the campaign's)");
  cmd->add_option("--tracker", o->tracker, "tracker of every point: ekf | iekf | ukf or a registered one (default: the campaign's)");
  cmd->add_flag("--quiet", o->quiet, "no progress on stderr");
  cmd->add_option("--progress-every", o->progress_every_s,
                  "S: a progress line every S seconds even when stderr is not a terminal (job logs)");
  // Cluster runs (montecarlo/cluster_command.h, docs/clusters.md).
  cmd->add_option("--shard", o->shard, "I/N: run only blocks b with b mod N == I; write DIR/shard-I-of-N.bisacshard (see `bisac merge`)");
  cmd->add_flag("--mpi", o->mpi, "spread the blocks over the MPI ranks (under mpirun; needs a BISAC_WITH_MPI build)");
  // Checkpoints and --resume (montecarlo/checkpoint.h, docs/checkpoints.md).
  cmd->add_option("--checkpoint-every", o->checkpoint_every_s,
                  "S: keep the finished trials in DIR/checkpoint.bisackpt every S seconds and when "
                  "interrupted (default 30; fractions allowed; 0: no checkpoint)");
  cmd->add_flag("--resume", o->resume, "continue from DIR's checkpoint (refused when it is of another run); "
                                       "without one, start clean");
  cmd->add_flag("--report", o->report, "then draw DIR/report/: figures and index.html (as `bisac report DIR`)");
  cmd->footer(Example({"bisac run montecarlo/campaigns/smoke.toml --trials 16 --out smoke"}));
  return {cmd, [o, invocation] { return RunRun(*o, invocation); }};
}

}  // namespace bisac
