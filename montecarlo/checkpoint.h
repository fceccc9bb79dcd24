// Checkpoints of a campaign run and `bisac run --resume` (issue 15).
//
// What is kept. The runner folds block partials in (point, block) order
// (montecarlo/runner.h); the state of that left fold after k blocks is the
// exact value of the running totals (SchemeStatistics, every accumulator to
// the bit), the trial-0 traces and the per-trial rows so far. Continuing the
// fold from that state with block k performs the same floating-point
// operations in the same order as a run that never stopped, so the final
// summary.csv, trajectories.csv and meta.json (timing aside) are
// byte-identical, whatever the thread counts before and after.
//
//   `bisac run`            DIR/checkpoint.bisackpt: one record per started
//                          point: its running total after its first k blocks
//                          (block = k), traces and per-trial rows; a few
//                          tens of kB per point whatever the trial count.
//                          `bisac run --mpi`: rank 0 writes the same file (it
//                          folds every rank's blocks); either resumes the other.
//   `bisac run --shard I/N` DIR/shard-I-of-N.bisackpt: every block partial the
//                          shard has finished (block = its index), because
//                          the merge needs them apart (montecarlo/shard.h);
//                          it grows like the shard file.
//
// The file is a shard file (montecarlo/shard.h: header JSON, 'B' records in
// EncodeBlockPartial's exact encoding, 'T' timing, 'E' record count and
// FNV-1a checksum) under its own magic "BISACCK2", so neither is taken for
// the other. The header adds `checkpoint`: the kind ("fold" or "blocks"), the
// trials kept, and the campaign as given (Campaign::ToJson), which a resume
// compares with its own field by field. Every point's psi (its bits,
// `point_psi_bits`) and, with psi = "calibrate" or "calibrate_once", the
// calibration records are stored and reused on resume, not recomputed (a
// checkpoint is written as soon as the calibrations end). Format 2
// ("BISACCK2", issue 12: psi per sweep point) replaces "BISACCK1" (one psi
// for the campaign); a BISACCK1 checkpoint is refused, saying so.
//
// How it is written: temporary file DIR/NAME.tmp.PID, fsync, rename over
// DIR/NAME, fsync of DIR. A kill or a full disk at any moment leaves the
// previous checkpoint whole; a failed write is reported and the run goes on.
// On success the outputs are written and the checkpoint removed.
//
// Test hook (documented in docs/checkpoints.md): with the environment
// variable BISAC_TEST_KILL_IN_CHECKPOINT=N the process sends itself SIGKILL
// in the middle of its N-th checkpoint write (header and first record in the
// temporary file, nothing synced or renamed), to test that a kill during the
// write leaves the previous checkpoint usable.
#ifndef BISAC_MONTECARLO_CHECKPOINT_H_
#define BISAC_MONTECARLO_CHECKPOINT_H_

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "montecarlo/campaign.h"
#include "montecarlo/progress.h"
#include "montecarlo/runner.h"
#include "montecarlo/shard.h"

namespace bisac {

inline constexpr std::string_view kCheckpointMagic = "BISACCK2";

// checkpoint.bisackpt (spec.count == 1 and !shard) or shard-I-of-N.bisackpt.
std::string CheckpointFileName(const ShardSpec& spec, bool shard);

// How a checkpoint's records are to be read.
enum class CheckpointKind {
  kFold,    // one running total per started point (`bisac run`)
  kBlocks,  // every finished block partial (`bisac run --shard`)
};

// What the opening of a run found (OpenCheckpointedRun).
struct ResumedRun {
  bool found = false;                // --resume and a checkpoint was accepted
  std::vector<BlockPartial> records;  // decoded, in file order
  nlohmann::json timing;             // the earlier processes' wall times
};

// A checkpoint file as one process read it (MPI: rank 0 reads it once and
// broadcasts these bytes, so every rank decodes the same file and reaches the
// same verdict; ranks that would each read the file could see different ones).
struct CheckpointBytes {
  bool exists = false;  // there was a file at the path
  std::string bytes;    // its content
  std::string error;    // why it could not be read ("" when it was)
};
// Reads the checkpoint at `path` whole.
CheckpointBytes ReadCheckpointBytes(const std::string& path);

// Opens a run. With options.checkpoint.resume and a checkpoint at its path:
// reads it, checks it is of this run (campaign, seed, trials, psi, scenario,
// shard, bisac version and commit) and whole, and prepares the campaign with
// the stored psi; kRefused with *why naming what differs or what is damaged.
// Otherwise prepares the campaign clean (PrepareCampaign, calibrating psi
// when asked). Says what it did through options.checkpoint.log. With
// `preloaded`, the checkpoint is those bytes (the file is not read here).
RunStatus OpenCheckpointedRun(const Campaign& campaign, const ShardSpec& spec, CheckpointKind kind,
                              const RunOptions& options, ProgressMeter* progress,
                              PreparedCampaign* prepared, ResumedRun* resumed, std::string* why,
                              const CheckpointBytes* preloaded = nullptr);

// Names every difference between the run a checkpoint header describes and
// this one ("" when none).
std::string CheckpointMismatch(const ShardHeader& h, const Campaign& campaign,
                               const ShardSpec& spec, CheckpointKind kind);

// Writes the checkpoints of one run: when they are due, atomically.
class Checkpointer {
 public:
  Checkpointer(const CheckpointOptions& options, const PreparedCampaign& prepared,
               const Campaign& campaign_as_given, const ShardSpec& spec, CheckpointKind kind,
               int threads);

  bool enabled() const { return enabled_; }
  // every_s has passed since the last write (or the start).
  bool Due() const;
  // Writes `records` (encoded block partials) holding `trials_done` trials
  // (summed over points). A failure keeps the previous checkpoint, is
  // reported through the log and returns false.
  bool Write(const std::vector<std::string>& records, std::uint64_t trials_done,
             const nlohmann::json& timing);
  // The trials in the checkpoint on disk (0 if none was written or recovered).
  std::uint64_t trials_kept() const { return trials_kept_; }
  void set_trials_kept(std::uint64_t n) { trials_kept_ = n; }
  std::uint64_t trials_total() const { return trials_total_; }
  // What the run did with its checkpoint (`recovered`: the trials resumed).
  CheckpointReport Report(bool resumed, std::uint64_t recovered) const;

 private:
  CheckpointOptions options_;
  ShardHeader header_;
  bool enabled_ = false;
  int writes_ = 0;
  int kill_at_write_ = 0;  // BISAC_TEST_KILL_IN_CHECKPOINT
  std::uint64_t trials_kept_ = 0;
  std::uint64_t trials_total_ = 0;
  std::chrono::steady_clock::time_point last_;
};

// A checkpoint's (or shard file's) 'T' record: the wall times so far, the
// earlier processes' (a resumed checkpoint's `earlier` timing) included;
// informational. AddEarlierTiming adds `earlier` to this process's times (a
// resumed run keeps the stored calibration time).
nlohmann::json TimingSoFar(std::vector<double> point_wall_s, std::size_t points, double wall_s,
                           double calibration_wall_s, const nlohmann::json& earlier);
void AddEarlierTiming(const nlohmann::json& earlier, std::vector<double>* point_wall_s,
                      double* wall_s, double* calibration_wall_s);

// The records of a checkpoint: each partial encoded (EncodeBlockPartial).
std::vector<std::string> EncodeRecords(const std::vector<BlockPartial>& partials);

// Removes the checkpoint at `path` (after the outputs are written).
bool RemoveCheckpoint(const std::string& path, std::string* why);

// The command that resumes this one: argv, shell-quoted, with --resume.
std::string ResumeCommand(int argc, char** argv);

// The line an interrupted run prints about its checkpoint: where it is, what
// it keeps and the command that resumes it.
std::string InterruptedCheckpointNote(const CheckpointReport& report,
                                      const std::string& resume_command);

}  // namespace bisac

#endif  // BISAC_MONTECARLO_CHECKPOINT_H_
