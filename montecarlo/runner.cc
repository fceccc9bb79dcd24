#include "montecarlo/runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include <fmt/format.h>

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

RunStatus RunCampaign(const Campaign& campaign_in, const RunOptions& options,
                      CampaignSummary* summary, std::string* why) {
  const auto start = std::chrono::steady_clock::now();
  if (!options.IsValid(why)) return RunStatus::kInvalid;
  std::string inner;
  if (!campaign_in.IsValid(&inner)) {
    if (why != nullptr) *why = inner;
    return RunStatus::kInvalid;
  }
  CampaignSummary out;
  out.campaign = campaign_in;
  out.threads = options.threads;
  Campaign& campaign = out.campaign;
  for (const SweepAxis& a : campaign.sweeps) out.sweep_keys.push_back(a.key);

  std::vector<SweepPoint> points;
  if (!campaign.Points(&points, why)) return RunStatus::kInvalid;

  // Planned episodes: every point's trials x schemes, and one calibration
  // iteration (more are added as they start).
  const std::uint64_t planned =
      points.size() * campaign.trials * campaign.schemes.size() +
      (campaign.calibrate_psi ? campaign.calibration_trials : 0);
  ProgressMeter progress(options.progress, planned);

  // psi: given, or calibrated on the base scenario first.
  if (campaign.calibrate_psi) {
    const auto t0 = std::chrono::steady_clock::now();
    PsiCalibrationOptions copt;
    copt.trials = campaign.calibration_trials;
    copt.p = campaign.scenario.confidence_p;
    copt.seed = campaign.CalibrationSeed();
    copt.threads = options.threads;
    copt.stop = options.stop;
    copt.progress = &progress;
    PsiCalibration cal;
    const RunStatus st = CalibratePsi(campaign.scenario, copt, &cal, why);
    if (st != RunStatus::kOk) return st;
    campaign.scenario.psi = cal.psi;
    out.calibration = cal;
    out.calibration_wall_s = Seconds(t0);
    // The sweep cannot touch psi (checked), so every point takes it.
    for (SweepPoint& p : points) p.scenario.psi = cal.psi;
  }
  out.psi = campaign.scenario.psi;

  const int n_schemes = static_cast<int>(campaign.schemes.size());
  for (std::size_t pi = 0; pi < points.size(); ++pi) {
    const auto t0 = std::chrono::steady_clock::now();
    const SweepPoint& point = points[pi];
    const Scenario& s = point.scenario;
    std::string stage = fmt::format("point {}/{}", pi + 1, points.size());
    for (std::size_t k = 0; k < point.values.size(); ++k) {
      stage += fmt::format(" {}={}", out.sweep_keys[k], point.values[k]);
    }
    progress.SetStage(stage, campaign.trials);

    std::vector<std::unique_ptr<Episode>> episodes;
    std::vector<SchemeStatistics> total;
    for (const SchemeConfig& sc : campaign.schemes) {
      episodes.push_back(std::make_unique<Episode>(s, sc));
      total.emplace_back(s.num_slots, s.snr_threshold_db);
    }
    PointSummary ps;
    ps.values = point.values;
    ps.scenario = s;
    ps.schemes.resize(campaign.schemes.size());

    const bool done = RunTrialBlocks<TaskResult>(
        campaign.trials, n_schemes, options.threads, options.stop, &progress,
        [&](std::uint64_t trial, int scheme) {
          TaskResult r;
          std::vector<SlotRecord> rec = episodes[scheme]->Run(campaign.seed, trial);
          r.trial = MakeTrialResult(trial, rec);
          if (trial == 0) r.trace = std::move(rec);
          return r;
        },
        [&](std::uint64_t first, std::uint64_t count, std::vector<TaskResult>& block) {
          // The block partial: per-trial results in trial order...
          std::vector<SchemeStatistics> partial;
          for (int k = 0; k < n_schemes; ++k) partial.emplace_back(s.num_slots, s.snr_threshold_db);
          for (std::uint64_t t = 0; t < count; ++t) {
            for (int k = 0; k < n_schemes; ++k) {
              TaskResult& r = block[t * n_schemes + k];
              partial[k].Add(r.trial);
              if (campaign.per_trial) {
                out.per_trial.push_back(MakePerTrialRow(pi, k, r.trial, s.snr_threshold_db));
              }
              if (first + t == 0) ps.schemes[k].trace = std::move(r.trace);
            }
          }
          // ...then folded into the total in block order.
          for (int k = 0; k < n_schemes; ++k) total[k].Merge(partial[k]);
        });
    if (!done) return RunStatus::kInterrupted;
    for (int k = 0; k < n_schemes; ++k) {
      ps.schemes[k].scheme = campaign.schemes[k];
      ps.schemes[k].rows = total[k].Finish(s);
    }
    ps.wall_s = Seconds(t0);
    out.points.push_back(std::move(ps));
  }
  progress.Finish();
  out.wall_s = Seconds(start);
  *summary = std::move(out);
  return RunStatus::kOk;
}

}  // namespace bisac
