// The Monte Carlo runner (issue 4): every scheme of a campaign at every sweep
// point, over the campaign's trials, reduced to per-slot statistics.
//
// Trials run in fixed blocks of kTrialBlockSize (trial_blocks.h): within a
// block the (trial, scheme) episodes run in parallel into a buffer; the buffer
// is reduced in trial order into a block partial (one SchemeStatistics per
// scheme, a mergeable value type); block partials are merged in block order
// into the point's total. All schemes of a trial share its truth and
// measurement draws (Episode::Run(seed, trial)). The summary is therefore
// bit-identical for any thread count; only timing differs.
//
// Issue 7 splits this into its parts so that blocks can run in other
// processes: PrepareCampaign (points, psi), RunCampaignBlocks (a subset of
// the blocks, each block partial handed to a sink in (point, block) order)
// and SummaryFolder (the fold of block partials in block order and the
// summary). RunCampaign is the three in one process; montecarlo/shard.h and
// montecarlo/mpi_runner.h are the others.
//
// Issue 15: the fold's state after any block is exact and can be kept
// (SummaryFolder::Snapshot) and continued (Restore, RunCampaignBlocks from a
// BlockPosition): checkpoints and --resume, montecarlo/checkpoint.h.
#ifndef BISAC_MONTECARLO_RUNNER_H_
#define BISAC_MONTECARLO_RUNNER_H_

#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/episode.h"
#include "montecarlo/campaign.h"
#include "montecarlo/psi_calibration.h"
#include "montecarlo/run_status.h"
#include "montecarlo/progress.h"
#include "montecarlo/scheme_statistics.h"

namespace bisac {

// Checkpoints and --resume (issue 15; montecarlo/checkpoint.h).
struct CheckpointOptions {
  std::string path;        // the checkpoint file; empty: no checkpoint
  double every_s = 30.0;   // seconds between checkpoints; 0: none written
  bool resume = false;     // continue from `path` when it exists
  std::function<void(const std::string&)> log;  // one-line notes (may be empty)
  std::string resume_command;  // the command that resumes this run (for messages)
};

// What a run did with its checkpoint.
struct CheckpointReport {
  std::string path;
  bool resumed = false;              // a checkpoint was found and continued
  std::uint64_t trials_recovered = 0;  // trials x points found in it
  std::uint64_t trials_kept = 0;     // in the checkpoint on disk at the end
  std::uint64_t trials_total = 0;    // trials x points of the run (or shard)
};

struct RunOptions {
  int threads = 2;
  bool progress = false;                   // progress line on stderr (terminal form)
  double progress_every_s = 0.0;           // > 0: a progress line every this many seconds
                                           // (log form, for job logs; montecarlo/progress.h)
  const std::atomic<int>* stop = nullptr;  // interrupt flag (may be null)
  CheckpointOptions checkpoint;            // off unless checkpoint.path is set

  bool IsValid(std::string* why) const;
};

// One trial of one scheme at one point, kept only when the campaign asks
// (per_trial = true): averages over slots 2..N.
struct PerTrialRow {
  std::size_t point = 0;
  std::size_t scheme = 0;
  std::uint64_t trial = 0;
  double mse_pos_m2 = 0.0;
  double mse_vel_m2ps2 = 0.0;
  double max_err_pos_m = 0.0;
  double nees_mean = 0.0;
  double coverage = 0.0;
  double outage = 0.0;  // NaN when gamma_c is off
  int infeasible_slots = 0;
};

struct SchemeSummary {
  SchemeConfig scheme;
  std::vector<SummaryRow> rows;   // slots 1..N, then the `all` row
  std::vector<SlotRecord> trace;  // trial 0, every slot (trajectories.csv)

  const SummaryRow& Slot(int n) const { return rows.at(static_cast<std::size_t>(n - 1)); }
  const SummaryRow& All() const { return rows.back(); }
};

struct PointSummary {
  std::vector<std::string> values;  // one per sweep key (SweepValue::Text)
  Scenario scenario;                // the point's resolved scenario
  std::vector<SchemeSummary> schemes;  // in campaign order
  double wall_s = 0.0;
};

struct CampaignSummary {
  Campaign campaign;                        // as run (its scenario.psi: the base psi used)
  std::vector<std::string> sweep_keys;
  std::vector<PointSummary> points;         // cartesian order; each scenario.psi as used
  // The psi every point used when they share one (a given psi, "calibrate_once",
  // or "calibrate" where all points calibrate to the same bits); NaN when the
  // points' psi differ (then see each point's scenario.psi).
  double psi = 0.0;
  std::optional<PsiCalibration> calibration;   // psi = "calibrate_once"
  std::vector<PsiCalibration> point_calibrations;  // psi = "calibrate": one per point
  int threads = 0;
  double wall_s = 0.0;
  double calibration_wall_s = 0.0;
  std::vector<PerTrialRow> per_trial;       // only with campaign.per_trial
  // Set by `bisac merge` and `--mpi` (issue 7): how the run was distributed
  // (meta.json's `distribution`). Null otherwise.
  nlohmann::json distribution;
  // Set by the Python module's run: for each scheme whose planner is a Python
  // function (bisac.register_planner), where it came from ({name: {module,
  // function, robust, description}}; meta.json's `python_planners`). Null
  // otherwise (the key is then not written).
  nlohmann::json python_planners;

  bool Calibrated() const { return calibration.has_value() || !point_calibrations.empty(); }

  // The scheme `label` at the point whose values are `values`; null if none.
  const SchemeSummary* Find(const std::vector<std::string>& values,
                            const std::string& label) const;
};

// The number of trial blocks of `trials` trials.
std::uint64_t BlockCount(std::uint64_t trials);

// A campaign ready to run: its points and psi (calibrated when asked).
// summary has the campaign (psi set), sweep keys, psi, calibrations, threads;
// no points yet.
struct PreparedCampaign {
  CampaignSummary summary;
  std::vector<SweepPoint> points;  // each scenario.psi: the psi the point runs with

  // Every point's psi, in point order.
  std::vector<double> PointPsi() const;
};

// psi as an earlier process decided it (a checkpoint's or a shard's header,
// montecarlo/shard.h): PrepareCampaign then takes it and calibrates nothing.
struct StoredPsi {
  double base_psi = 0.0;               // the campaign scenario's psi as used
  std::vector<double> point_psi;       // one per point, as used
  std::optional<PsiCalibration> once;  // psi = "calibrate_once"
  std::vector<PsiCalibration> points;  // psi = "calibrate": one per point
};

// The block partial of trial block `block` (trials 64 block ...) at one point.
struct BlockPartial {
  std::size_t point = 0;
  std::uint64_t block = 0;
  std::vector<SchemeStatistics> schemes;  // campaign order, trials added in trial order
  std::vector<PerTrialRow> per_trial;     // campaign.per_trial: in (trial, scheme) order
  std::vector<std::vector<SlotRecord>> traces;  // block 0: trial 0 of every scheme
};
using BlockSink = std::function<void(BlockPartial&&)>;

// The first block a run has not done yet: block `block` of point `point`
// (a resumed run starts there; blocks before it are skipped).
struct BlockPosition {
  std::size_t point = 0;
  std::uint64_t block = 0;
};

// Validates the campaign, builds its points and calibrates psi when asked
// (deterministic: same campaign, same psi, for any thread count).
// psi = "calibrate_once": one calibration on the base scenario, every point
// takes it. psi = "calibrate": each point's calibration on that point's
// scenario (every field of it: snr_threshold_db, infeasible_policy, ...),
// all with the campaign's calibration seed and trials (Campaign::
// CalibrationSeed), one point after the other, each parallel over its trials
// on options.threads threads (so the result does not depend on the thread
// count). With `stored` (non-null) nothing is calibrated: its psi is taken
// (kInvalid when its point count does not match).
RunStatus PrepareCampaign(const Campaign& campaign, const RunOptions& options,
                          ProgressMeter* progress, PreparedCampaign* prepared,
                          std::string* why = nullptr, const StoredPsi* stored = nullptr);

// Runs the blocks b with select(b) at every point, point by point, handing
// each block partial to `sink` (on the calling thread, in (point, block)
// order). A sink that throws stops the run (the exception propagates).
// point_wall_s (may be null) gets the wall time of every point. Points
// before from.point, and blocks before from.block at from.point, are skipped.
RunStatus RunCampaignBlocks(const PreparedCampaign& prepared, const RunOptions& options,
                            const std::function<bool(std::uint64_t)>& select,
                            ProgressMeter* progress, const BlockSink& sink,
                            std::vector<double>* point_wall_s, BlockPosition from = {});

// Folds block partials into the summary. They must come in (point, block)
// order, every block of every point exactly once: the point's total is then
// the same left fold of the same partials as in one process, bit for bit.
class SummaryFolder {
 public:
  explicit SummaryFolder(const PreparedCampaign& prepared);
  // False with *why when `partial` is not the next block.
  bool Add(BlockPartial&& partial, std::string* why);
  bool Complete() const;
  // The summary (points with rows and trial 0 traces; wall times are left 0).
  bool Finish(CampaignSummary* summary, std::string* why);

  // Checkpoints (issue 15): the state of the fold, one record per started
  // point with its running total after its first `block` blocks, its trial-0
  // traces and per-trial rows; Restore continues from such records (of this
  // campaign, in point order). TrialsFolded counts trials x points.
  std::vector<BlockPartial> Snapshot() const;
  bool Restore(std::vector<BlockPartial>&& records, std::string* why);
  BlockPosition Next() const;
  std::uint64_t TrialsFolded() const;

 private:
  void StartPoint();
  void FinishPoint();
  CampaignSummary summary_;
  const std::vector<SweepPoint>* points_;
  std::uint64_t trials_;
  std::uint64_t blocks_;
  std::uint64_t next_block_ = 0;
  std::vector<SchemeStatistics> total_;
  std::vector<std::vector<SchemeStatistics>> finished_totals_;  // kept for Snapshot
};

// The calibration episodes a progress meter plans at the start: the first
// iteration of the first calibration (the others are added as they start).
std::uint64_t PlannedCalibrationEpisodes(const Campaign& campaign);

// Trials x points in the first `blocks` blocks of a point of `trials` trials.
std::uint64_t TrialsInBlocks(std::uint64_t blocks, std::uint64_t trials);
// The arguments of `bisac run` that shape the campaign (issue 14: the command
// line and the Python module check them here, with the same messages).
struct RunArgs {
  std::string campaign_path;
  std::optional<std::int64_t> trials;  // signed: "-5" is an error, not 2^64 - 5
  std::optional<std::int64_t> seed;
  int threads = 2;
  std::optional<std::string> tracker;  // --tracker: every point's tracker
};

// --tracker NAME: sets s->tracker to a registered tracker; false with *why =
// "--tracker = 'x': must be \"ekf\", \"iekf\" or \"ukf\"" otherwise.
bool ApplyTrackerOption(const std::string& name, Scenario* s, std::string* why);

// Loads the campaign file, checks --threads, applies --trials, --seed and --tracker (refused
// when the campaign sweeps tracker) and
// checks the campaign. False with *why = the command line's message (without
// "bisac run: error: ").
bool LoadRunCampaign(const RunArgs& args, Campaign* campaign, std::string* why);

// Runs the campaign (calibrating psi first when asked). kInterrupted when
// options.stop was set: *summary is then incomplete and must not be written.
// With options.checkpoint.path: checkpoints every checkpoint.every_s seconds
// and when interrupted; with checkpoint.resume continues from the checkpoint
// (kRefused when it is of another run or damaged). *report (may be null)
// says what was recovered and kept.
RunStatus RunCampaign(const Campaign& campaign, const RunOptions& options,
                      CampaignSummary* summary, std::string* why = nullptr,
                      CheckpointReport* report = nullptr);

}  // namespace bisac

#endif  // BISAC_MONTECARLO_RUNNER_H_
