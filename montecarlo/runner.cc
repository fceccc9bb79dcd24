#include "montecarlo/runner.h"

#include "core/tracker_registry.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include <fmt/format.h>

#include "montecarlo/checkpoint.h"
#include "montecarlo/progress.h"
#include "montecarlo/trial_blocks.h"

namespace bisac {
namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// One (trial, scheme) task's output.
struct TaskResult {
  TrialResult trial;
  std::vector<SlotRecord> trace;  // trial 0 only
};

PerTrialRow MakePerTrialRow(std::size_t point, std::size_t scheme, const TrialResult& t,
                            const std::optional<double>& gamma_c_db) {
  PerTrialRow row;
  row.point = point;
  row.scheme = scheme;
  row.trial = t.trial;
  double pos = 0, vel = 0, nees = 0, cov = 0, out = 0, max_err2 = 0;
  int infeasible = 0;
  const std::size_t n = t.slots.size();
  for (std::size_t i = 1; i < n; ++i) {
    const TrialSlot& s = t.slots[i];
    pos += s.err_pos2_m2;
    vel += s.err_vel2_m2ps2;
    nees += s.nees;
    cov += s.dh_norm <= s.eps ? 1.0 : 0.0;
    if (gamma_c_db) out += s.snr_db < *gamma_c_db ? 1.0 : 0.0;
    max_err2 = std::max(max_err2, s.err_pos2_m2);
    if (!s.feasible) ++infeasible;
  }
  const double k = n >= 2 ? static_cast<double>(n - 1) : std::numeric_limits<double>::quiet_NaN();
  row.mse_pos_m2 = pos / k;
  row.mse_vel_m2ps2 = vel / k;
  row.max_err_pos_m = std::sqrt(max_err2);
  row.nees_mean = nees / k;
  row.coverage = cov / k;
  row.outage = gamma_c_db ? out / k : std::numeric_limits<double>::quiet_NaN();
  row.infeasible_slots = infeasible;
  return row;
}

}  // namespace

bool RunOptions::IsValid(std::string* why) const {
  if (threads < 1) {
    if (why != nullptr) *why = fmt::format("threads = {}: must be an integer >= 1", threads);
    return false;
  }
  if (!(std::isfinite(progress_every_s) && progress_every_s >= 0.0)) {
    if (why != nullptr) {
      *why = fmt::format("progress-every = {}: must be a finite number of seconds > 0", progress_every_s);
    }
    return false;
  }
  if (!(std::isfinite(checkpoint.every_s) && checkpoint.every_s >= 0.0)) {
    if (why != nullptr) {
      *why = fmt::format("checkpoint-every = {}: must be a finite number of seconds >= 0 "
                         "(0: no checkpoints)", checkpoint.every_s);
    }
    return false;
  }
  return true;
}

const SchemeSummary* CampaignSummary::Find(const std::vector<std::string>& values,
                                           const std::string& label) const {
  for (const PointSummary& p : points) {
    if (p.values != values) continue;
    for (const SchemeSummary& s : p.schemes) {
      if (s.scheme.Label() == label) return &s;
    }
  }
  return nullptr;
}

std::uint64_t BlockCount(std::uint64_t trials) {
  return (trials + kTrialBlockSize - 1) / kTrialBlockSize;
}

std::uint64_t TrialsInBlocks(std::uint64_t blocks, std::uint64_t trials) {
  return std::min(trials, blocks * kTrialBlockSize);
}

std::vector<double> PreparedCampaign::PointPsi() const {
  std::vector<double> out;
  for (const SweepPoint& p : points) out.push_back(p.scenario.psi);
  return out;
}

namespace {

// The psi every point shares, or NaN when they differ (CampaignSummary::psi).
double SharedPsi(const std::vector<SweepPoint>& points, double base) {
  if (points.empty()) return base;
  const double first = points[0].scenario.psi;
  for (const SweepPoint& p : points) {
    if (std::bit_cast<std::uint64_t>(p.scenario.psi) != std::bit_cast<std::uint64_t>(first)) {
      return std::numeric_limits<double>::quiet_NaN();
    }
  }
  return first;
}

// The progress label of a point: "point 2/7 snr_threshold_db=35".
std::string PointLabel(const std::vector<std::string>& keys, const SweepPoint& point,
                       std::size_t index, std::size_t count) {
  std::string out = fmt::format("point {}/{}", index + 1, count);
  for (std::size_t k = 0; k < point.values.size() && k < keys.size(); ++k) {
    out += fmt::format(" {}={}", keys[k], point.values[k]);
  }
  return out;
}

// psi = "calibrate" or "calibrate_once" (SPEC section 3): the fixed point on
// each point's scenario, or once on the base. Same seed and trials for every
// calibration (Campaign::CalibrationSeed).
RunStatus CalibrateCampaignPsi(const RunOptions& options, ProgressMeter* progress,
                               PreparedCampaign* pc, std::string* why) {
  CampaignSummary& out = pc->summary;
  Campaign& campaign = out.campaign;
  PsiCalibrationOptions copt;
  copt.trials = campaign.calibration_trials;
  copt.seed = campaign.CalibrationSeed();
  copt.confidence = campaign.psi_confidence;
  copt.threads = options.threads;
  copt.stop = options.stop;
  copt.progress = progress;
  if (campaign.psi_mode == PsiMode::kCalibrateOnce) {
    copt.p = campaign.scenario.confidence_p;
    PsiCalibration cal;
    const RunStatus st = CalibratePsi(campaign.scenario, copt, &cal, why);
    if (st != RunStatus::kOk) return st;
    campaign.scenario.psi = cal.psi;
    out.calibration = cal;
    // The sweep cannot touch psi (checked), so every point takes it.
    for (SweepPoint& p : pc->points) p.scenario.psi = cal.psi;
    return RunStatus::kOk;
  }
  for (std::size_t i = 0; i < pc->points.size(); ++i) {
    SweepPoint& point = pc->points[i];
    copt.p = point.scenario.confidence_p;  // the point's own p (it may be swept)
    copt.progress_label = PointLabel(out.sweep_keys, point, i, pc->points.size());
    if (progress != nullptr && i > 0) progress->AddTotal(copt.trials);
    PsiCalibration cal;
    std::string inner;
    const RunStatus st = CalibratePsi(point.scenario, copt, &cal, &inner);
    if (st == RunStatus::kInvalid && why != nullptr) *why = copt.progress_label + ": " + inner;
    if (st != RunStatus::kOk) return st;
    point.scenario.psi = cal.psi;
    out.point_calibrations.push_back(std::move(cal));
  }
  return RunStatus::kOk;
}

// Takes the psi an earlier process stored (a checkpoint or a shard header).
bool TakeStoredPsi(const StoredPsi& stored, PreparedCampaign* pc, std::string* why) {
  CampaignSummary& out = pc->summary;
  const bool per_point = out.campaign.psi_mode == PsiMode::kCalibratePerPoint;
  if (stored.point_psi.size() != pc->points.size() ||
      (per_point && stored.points.size() != pc->points.size()) ||
      (out.campaign.psi_mode == PsiMode::kCalibrateOnce && !stored.once)) {
    if (why != nullptr) {
      *why = fmt::format("the stored psi has {} point(s) and {} calibration(s); the campaign has {} "
                         "point(s) with psi = {}", stored.point_psi.size(),
                         stored.points.size() + (stored.once ? 1 : 0), pc->points.size(),
                         out.campaign.CalibratesPsi() ? PsiModeName(out.campaign.psi_mode) : "a number");
    }
    return false;
  }
  out.campaign.scenario.psi = stored.base_psi;
  for (std::size_t i = 0; i < pc->points.size(); ++i) pc->points[i].scenario.psi = stored.point_psi[i];
  out.calibration = stored.once;
  if (per_point) out.point_calibrations = stored.points;
  return true;
}

}  // namespace

RunStatus PrepareCampaign(const Campaign& campaign_in, const RunOptions& options,
                          ProgressMeter* progress, PreparedCampaign* prepared,
                          std::string* why, const StoredPsi* stored) {
  if (!options.IsValid(why)) return RunStatus::kInvalid;
  std::string inner;
  if (!campaign_in.IsValid(&inner)) {
    if (why != nullptr) *why = inner;
    return RunStatus::kInvalid;
  }
  PreparedCampaign pc;
  CampaignSummary& out = pc.summary;
  out.campaign = campaign_in;
  out.threads = options.threads;
  for (const SweepAxis& a : out.campaign.sweeps) out.sweep_keys.push_back(a.key);
  if (!out.campaign.Points(&pc.points, why)) return RunStatus::kInvalid;

  // psi: stored, given, or calibrated first (deterministic: the same
  // campaign gives the same psi in every process).
  if (stored != nullptr) {
    if (!TakeStoredPsi(*stored, &pc, why)) return RunStatus::kInvalid;
  } else if (out.campaign.CalibratesPsi()) {
    const auto t0 = std::chrono::steady_clock::now();
    const RunStatus st = CalibrateCampaignPsi(options, progress, &pc, why);
    if (st != RunStatus::kOk) return st;
    out.calibration_wall_s = Seconds(t0);
  }
  out.psi = SharedPsi(pc.points, out.campaign.scenario.psi);
  *prepared = std::move(pc);
  return RunStatus::kOk;
}

RunStatus RunCampaignBlocks(const PreparedCampaign& prepared, const RunOptions& options,
                            const std::function<bool(std::uint64_t)>& select,
                            ProgressMeter* progress, const BlockSink& sink,
                            std::vector<double>* point_wall_s, BlockPosition from) {
  const Campaign& campaign = prepared.summary.campaign;
  const std::vector<SweepPoint>& points = prepared.points;
  const int n_schemes = static_cast<int>(campaign.schemes.size());
  std::uint64_t selected_trials = 0;
  for (std::uint64_t b = 0; b < BlockCount(campaign.trials); ++b) {
    if (select(b)) {
      selected_trials += std::min(kTrialBlockSize, campaign.trials - b * kTrialBlockSize);
    }
  }
  if (point_wall_s != nullptr) point_wall_s->assign(points.size(), 0.0);
  for (std::size_t pi = from.point; pi < points.size(); ++pi) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto todo = [&](std::uint64_t b) { return (pi > from.point || b >= from.block) && select(b); };
    const SweepPoint& point = points[pi];
    const Scenario& s = point.scenario;
    if (progress != nullptr) {
      progress->SetStage(PointLabel(prepared.summary.sweep_keys, point, pi, points.size()),
                         selected_trials);
    }

    std::vector<std::unique_ptr<Episode>> episodes;
    for (const SchemeConfig& sc : campaign.schemes) {
      episodes.push_back(std::make_unique<Episode>(s, sc));
    }

    const bool done = RunSelectedTrialBlocks<TaskResult>(
        campaign.trials, n_schemes, options.threads, options.stop, progress, todo,
        [&](std::uint64_t trial, int scheme) {
          TaskResult r;
          std::vector<SlotRecord> rec = episodes[scheme]->Run(campaign.seed, trial);
          r.trial = MakeTrialResult(trial, rec);
          if (trial == 0) r.trace = std::move(rec);
          return r;
        },
        [&](std::uint64_t first, std::uint64_t count, std::vector<TaskResult>& block) {
          // The block partial: per-trial results in trial order.
          BlockPartial partial;
          partial.point = pi;
          partial.block = first / kTrialBlockSize;
          for (int k = 0; k < n_schemes; ++k) {
            partial.schemes.emplace_back(s.num_slots, s.snr_threshold_db);
          }
          if (first == 0) partial.traces.resize(static_cast<std::size_t>(n_schemes));
          for (std::uint64_t t = 0; t < count; ++t) {
            for (int k = 0; k < n_schemes; ++k) {
              TaskResult& r = block[t * n_schemes + k];
              partial.schemes[k].Add(r.trial);
              if (campaign.per_trial) {
                partial.per_trial.push_back(MakePerTrialRow(pi, k, r.trial, s.snr_threshold_db));
              }
              if (first + t == 0) partial.traces[k] = std::move(r.trace);
            }
          }
          sink(std::move(partial));
        });
    if (!done) return RunStatus::kInterrupted;
    if (point_wall_s != nullptr) (*point_wall_s)[pi] = Seconds(t0);
  }
  return RunStatus::kOk;
}

// --- SummaryFolder ---

SummaryFolder::SummaryFolder(const PreparedCampaign& prepared)
    : summary_(prepared.summary), points_(&prepared.points),
      trials_(prepared.summary.campaign.trials), blocks_(BlockCount(trials_)) {
  summary_.points.clear();
  summary_.per_trial.clear();
}

void SummaryFolder::StartPoint() {
  const SweepPoint& point = (*points_)[summary_.points.size()];
  total_.clear();
  for (std::size_t k = 0; k < summary_.campaign.schemes.size(); ++k) {
    total_.emplace_back(point.scenario.num_slots, point.scenario.snr_threshold_db);
  }
  PointSummary ps;
  ps.values = point.values;
  ps.scenario = point.scenario;
  ps.schemes.resize(summary_.campaign.schemes.size());
  summary_.points.push_back(std::move(ps));
  next_block_ = 0;
}

void SummaryFolder::FinishPoint() {
  PointSummary& ps = summary_.points.back();
  for (std::size_t k = 0; k < total_.size(); ++k) {
    ps.schemes[k].scheme = summary_.campaign.schemes[k];
    ps.schemes[k].rows = total_[k].Finish(ps.scenario);
  }
  finished_totals_.push_back(std::move(total_));
  total_.clear();
}

bool SummaryFolder::Add(BlockPartial&& partial, std::string* why) {
  auto fail = [&](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (summary_.points.empty() || next_block_ == blocks_) {
    if (!summary_.points.empty()) FinishPoint();
    if (summary_.points.size() == points_->size()) {
      return fail(fmt::format("block {} of point {}: every block is already folded",
                              partial.block, partial.point));
    }
    StartPoint();
  }
  const std::size_t pi = summary_.points.size() - 1;
  if (partial.point != pi || partial.block != next_block_) {
    return fail(fmt::format("block {} of point {} out of order: expected block {} of point {}",
                            partial.block, partial.point, next_block_, pi));
  }
  if (partial.schemes.size() != total_.size()) {
    return fail(fmt::format("block {} of point {}: {} schemes, expected {}", partial.block,
                            partial.point, partial.schemes.size(), total_.size()));
  }
  // Folded into the total in block order.
  for (std::size_t k = 0; k < total_.size(); ++k) total_[k].Merge(partial.schemes[k]);
  for (PerTrialRow& r : partial.per_trial) summary_.per_trial.push_back(r);
  if (partial.block == 0) {
    for (std::size_t k = 0; k < partial.traces.size() && k < total_.size(); ++k) {
      summary_.points.back().schemes[k].trace = std::move(partial.traces[k]);
    }
  }
  ++next_block_;
  return true;
}

bool SummaryFolder::Complete() const {
  return summary_.points.size() == points_->size() &&
         (points_->empty() || next_block_ == blocks_);
}

bool SummaryFolder::Finish(CampaignSummary* summary, std::string* why) {
  if (!Complete()) {
    if (why != nullptr) {
      *why = fmt::format("incomplete: {} of {} point(s) started, next block {} of {}",
                         summary_.points.size(), points_->size(), next_block_, blocks_);
    }
    return false;
  }
  if (!total_.empty()) FinishPoint();
  *summary = std::move(summary_);
  return true;
}

std::vector<BlockPartial> SummaryFolder::Snapshot() const {
  std::vector<BlockPartial> out;
  for (std::size_t pi = 0; pi < summary_.points.size(); ++pi) {
    const bool finished = pi < finished_totals_.size();
    BlockPartial p;
    p.point = pi;
    p.block = finished ? blocks_ : next_block_;
    if (p.block == 0) continue;  // restored, nothing folded yet
    p.schemes = finished ? finished_totals_[pi] : total_;
    for (const SchemeSummary& sc : summary_.points[pi].schemes) p.traces.push_back(sc.trace);
    for (const PerTrialRow& r : summary_.per_trial) {
      if (r.point == pi) p.per_trial.push_back(r);
    }
    out.push_back(std::move(p));
  }
  return out;
}

bool SummaryFolder::Restore(std::vector<BlockPartial>&& records, std::string* why) {
  auto fail = [&](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (!summary_.points.empty()) return fail("Restore: the fold has already started");
  for (std::size_t i = 0; i < records.size(); ++i) {
    BlockPartial& r = records[i];
    const bool last = i + 1 == records.size();
    if (r.point != i || r.point >= points_->size() || r.block > blocks_ ||
        (!last && r.block != blocks_) || r.block == 0 || r.schemes.size() != summary_.campaign.schemes.size()) {
      return fail(fmt::format("record {} (point {}, {} block(s) folded) does not continue the fold "
                              "of {} point(s) x {} block(s)", i, r.point, r.block, points_->size(), blocks_));
    }
    StartPoint();
    total_ = std::move(r.schemes);
    for (std::size_t k = 0; k < r.traces.size() && k < total_.size(); ++k) {
      summary_.points.back().schemes[k].trace = std::move(r.traces[k]);
    }
    for (PerTrialRow& row : r.per_trial) summary_.per_trial.push_back(row);
    next_block_ = r.block;
    if (!last) FinishPoint();
  }
  return true;
}

BlockPosition SummaryFolder::Next() const {
  if (summary_.points.empty()) return {};
  return {summary_.points.size() - 1, next_block_};
}

std::uint64_t SummaryFolder::TrialsFolded() const {
  if (summary_.points.empty()) return 0;
  return (summary_.points.size() - 1) * trials_ + TrialsInBlocks(next_block_, trials_);
}

std::uint64_t PlannedCalibrationEpisodes(const Campaign& campaign) {
  return campaign.CalibratesPsi() ? campaign.calibration_trials : 0;
}

bool ApplyTrackerOption(const std::string& name, Scenario* s, std::string* why) {
  if (FindTracker(name) == nullptr) {
    *why = "--tracker = '" + name + "': must be " + TrackerNamesText();
    return false;
  }
  s->tracker = name;
  return true;
}

bool LoadRunCampaign(const RunArgs& args, Campaign* campaign, std::string* why) {
  if (!LoadCampaignFile(args.campaign_path, campaign, why)) return false;
  if (args.tracker) {
    for (const SweepAxis& axis : campaign->sweeps) {
      if (axis.key == "tracker") {
        *why = "--tracker: the campaign sweeps tracker (drop the option or the sweep)";
        return false;
      }
    }
    if (!ApplyTrackerOption(*args.tracker, &campaign->scenario, why)) return false;
  }
  if (args.threads < 1) {
    *why = "--threads = " + std::to_string(args.threads) + ": must be an integer >= 1";
    return false;
  }
  if (args.trials) {
    if (*args.trials < 1) {
      *why = "--trials = " + std::to_string(*args.trials) + ": must be an integer >= 1";
      return false;
    }
    campaign->trials = static_cast<std::uint64_t>(*args.trials);
  }
  if (args.seed) {
    if (*args.seed < 0) {
      *why = "--seed = " + std::to_string(*args.seed) + ": must be an integer >= 0";
      return false;
    }
    campaign->seed = static_cast<std::uint64_t>(*args.seed);
  }
  return campaign->IsValid(why);
}

RunStatus RunCampaign(const Campaign& campaign_in, const RunOptions& options,
                      CampaignSummary* summary, std::string* why, CheckpointReport* report) {
  const auto start = std::chrono::steady_clock::now();
  if (!options.IsValid(why)) return RunStatus::kInvalid;
  std::string inner;
  if (!campaign_in.IsValid(&inner)) {
    if (why != nullptr) *why = inner;
    return RunStatus::kInvalid;
  }
  std::vector<SweepPoint> planned_points;
  if (!campaign_in.Points(&planned_points, why)) return RunStatus::kInvalid;
  // Planned episodes: every point's trials x schemes, and one calibration
  // iteration (more are added as they start).
  const std::uint64_t planned =
      planned_points.size() * campaign_in.trials * campaign_in.schemes.size() +
      PlannedCalibrationEpisodes(campaign_in);
  ProgressMeter progress(options.progress, planned, options.progress_every_s);

  PreparedCampaign prepared;
  ResumedRun resumed;
  RunStatus st = OpenCheckpointedRun(campaign_in, ShardSpec{}, CheckpointKind::kFold, options,
                                     &progress, &prepared, &resumed, why);
  if (st != RunStatus::kOk) return st;
  SummaryFolder folder(prepared);
  if (!folder.Restore(std::move(resumed.records), &inner)) {
    if (why != nullptr) *why = options.checkpoint.path + ": " + inner + "; nothing changed";
    return RunStatus::kRefused;
  }
  Checkpointer checkpoint(options.checkpoint, prepared, campaign_in, ShardSpec{},
                          CheckpointKind::kFold, options.threads);
  const std::uint64_t recovered = folder.TrialsFolded();
  checkpoint.set_trials_kept(resumed.found ? recovered : 0);
  std::vector<double> wall;
  auto write = [&] {
    return checkpoint.Write(EncodeRecords(folder.Snapshot()), folder.TrialsFolded(),
                            TimingSoFar(wall, prepared.points.size(), Seconds(start),
                                        prepared.summary.calibration_wall_s, resumed.timing));
  };
  // A fresh calibration is kept at once: a resume never recomputes psi.
  if (checkpoint.enabled() && prepared.summary.Calibrated()) write();
  st = RunCampaignBlocks(
      prepared, options, [](std::uint64_t) { return true; }, &progress,
      [&](BlockPartial&& p) {
        std::string w;
        if (!folder.Add(std::move(p), &w)) throw std::logic_error("RunCampaign: " + w);
        if (checkpoint.Due()) write();
      },
      &wall, folder.Next());
  progress.Finish();
  if (st == RunStatus::kInterrupted && checkpoint.enabled() &&
      folder.TrialsFolded() + (prepared.summary.Calibrated() ? 1 : 0) > 0) {
    write();
  }
  if (report != nullptr) *report = checkpoint.Report(resumed.found, recovered);
  if (st != RunStatus::kOk) return st;
  CampaignSummary out;
  if (!folder.Finish(&out, why)) throw std::logic_error("RunCampaign: folder incomplete");
  out.wall_s = Seconds(start);
  AddEarlierTiming(resumed.timing, &wall, &out.wall_s, &out.calibration_wall_s);
  for (std::size_t i = 0; i < out.points.size() && i < wall.size(); ++i) out.points[i].wall_s = wall[i];
  *summary = std::move(out);
  return RunStatus::kOk;
}

}  // namespace bisac
