#include "montecarlo/cluster_command.h"

#include <iostream>
#include <stdexcept>

#include <fmt/format.h>

#include "montecarlo/checkpoint.h"
#include "montecarlo/output_lock.h"
#include "montecarlo/progress.h"
#include "montecarlo/runner.h"
#include "montecarlo/shard.h"
#include "montecarlo/signals.h"
#include "montecarlo/summary_writer.h"
#ifdef BISAC_WITH_MPI
#include "montecarlo/mpi_runner.h"
#endif

namespace bisac {
namespace {

constexpr int kUsageError = 2;
constexpr int kRuntimeError = 1;

int Usage(const std::string& cmd, const std::string& message) {
  std::cerr << "bisac " << cmd << ": error: " << message << "\n";
  return kUsageError;
}

int Failure(const std::string& cmd, const std::string& message) {
  std::cerr << "bisac " << cmd << ": error: " << message << "\n";
  return kRuntimeError;
}

int Interrupted(const std::string& cmd, const std::string& what) {
  const int sig = InterruptSignal();
  std::cerr << "bisac " << cmd << ": interrupted by " << SignalName(sig) << ": " << what << "\n";
  return 128 + (sig != 0 ? sig : 2);
}

}  // namespace

bool BuiltWithMpi() {
#ifdef BISAC_WITH_MPI
  return true;
#else
  return false;
#endif
}

int ClusterRunCommand(const ClusterRunArgs& args, const Campaign& loaded) {
  std::string why;
  if (!args.shard.empty() && args.mpi) return Usage("run", "--shard and --mpi exclude each other");
  CampaignSource src;
  Campaign campaign;
  if (!LoadCampaignSource(args.campaign_path, args.trials, args.seed, &src, &campaign, &why)) {
    return Usage("run", why);
  }
  if (campaign.ToJson() != loaded.ToJson()) {
    return Failure("run", args.campaign_path + ": the file changed while it was read");
  }
  InstallInterruptHandlers();
  RunOptions options;
  options.threads = args.threads;
  options.progress = !args.quiet && StderrIsTerminal();
  options.progress_every_s = args.quiet ? 0.0 : args.progress_every_s;
  options.stop = &InterruptFlag();

  options.checkpoint.every_s = args.checkpoint_every_s;
  options.checkpoint.resume = args.resume;
  options.checkpoint.log = [](const std::string& m) { std::cerr << "bisac run: " << m << "\n"; };
  options.checkpoint.resume_command = args.resume_command;
  if (!args.shard.empty()) {
    ShardSpec spec;
    if (!ParseShardSpec(args.shard, &spec, &why)) return Usage("run", why);
    OutputLock lock;  // one process per shard of a folder (montecarlo/output_lock.h)
    if (const int rc = LockForCommand(ShardLockPath(args.dir, spec.index, spec.count), "run", args.command, &lock)) {
      return rc;
    }
    options.checkpoint.path = args.dir + "/" + CheckpointFileName(spec, true);
    std::string path;
    RunStatus st;
    CheckpointReport report;
    try {
      st = RunShard(src, campaign, spec, args.dir, options, &path, &why, &report);
    } catch (const std::exception& e) {
      return Failure("run", std::string(e.what()) + "; no shard file written");
    }
    if (st == RunStatus::kInvalid || st == RunStatus::kRefused) return Usage("run", why);
    if (st == RunStatus::kInterrupted || InterruptSignal() != 0) {
      return Interrupted("run", "stopped; no shard file written to " + args.dir + "; " +
                                    InterruptedCheckpointNote(report, args.resume_command));
    }
    if (!args.quiet) {
      std::cerr << fmt::format("bisac run: {}: shard {}/{} of {} block(s) per point; wrote {}\n",
                               campaign.name, spec.index, spec.count, BlockCount(campaign.trials),
                               path);
    }
    return 0;
  }
#ifdef BISAC_WITH_MPI
  // Rank 0 keeps the checkpoint of `bisac run` (issue 15): either resumes the other.
  options.checkpoint.path = args.dir + "/" + CheckpointFileName({}, false);
  return MpiRunCommand(src, campaign, options, args.dir, args.quiet, args.command);
#else
  return Usage("run", "--mpi: this bisac was built without MPI (configure with -DBISAC_WITH_MPI=ON)");
#endif
}

int MergeCommand(const std::vector<std::string>& inputs, const std::string& out_dir, bool quiet) {
  std::string why;
  CampaignSummary summary;
  try {
    if (!MergeShards(inputs, &summary, &why)) return Failure("merge", why + "; nothing written");
  } catch (const std::exception& e) {
    return Failure("merge", std::string(e.what()) + "; nothing written");
  }
  const std::string dir = out_dir.empty() ? summary.campaign.output_dir : out_dir;
  OutputLock lock;  // one process per output folder (montecarlo/output_lock.h)
  std::string command = "bisac merge";
  for (const std::string& in : inputs) command += " " + in;
  if (const int rc = LockForCommand(OutputLockPath(dir), "merge", command + " --out " + dir, &lock)) return rc;
  if (!WriteCampaignOutputs(dir, summary, &why)) return Failure("merge", why);
  for (const std::string& w : PsiCalibrationWarnings(summary)) std::cerr << "bisac merge: warning: " << w << "\n";
  if (!quiet) {
    std::cerr << fmt::format("bisac merge: {}: {} shard file(s), {} point(s) x {} scheme(s) x {} "
                             "trials, {}; wrote {}/summary.csv, timing.csv, "
                             "trajectories.csv, meta.json\n",
                             summary.campaign.name, summary.distribution["shards"].size(),
                             summary.points.size(), summary.campaign.schemes.size(),
                             summary.campaign.trials, PsiText(summary), dir);
  }
  return 0;
}

}  // namespace bisac
