#include "montecarlo/summary_writer.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iterator>

#include <fmt/format.h>

#include "core/planner_registry.h"
#include "montecarlo/atomic_file.h"
#include "montecarlo/build_info.h"
#include "montecarlo/episode_command.h"
#include "montecarlo/trial_blocks.h"

namespace bisac {
namespace {

// The planner's summary.csv `fixed` column (core/planner_registry.h).
std::string FixedText(const SchemeConfig& s) {
  const PlannerInfo* info = FindPlanner(s.planner);
  return info != nullptr ? info->fixed : "none";
}

std::string SlotText(int slot) { return slot == 0 ? "all" : std::to_string(slot); }

// scheme,fixed,<sweep values>
std::string Prefix(const SchemeConfig& sc, const PointSummary& p) {
  std::string out = sc.Label() + "," + FixedText(sc);
  for (const std::string& v : p.values) out += "," + v;
  return out;
}

std::string KeysHeader(const CampaignSummary& s) {
  std::string out = "scheme,fixed";
  for (const std::string& k : s.sweep_keys) out += "," + k;
  return out;
}

}  // namespace

std::string SummaryCsvHeader(const CampaignSummary& s) {
  return KeysHeader(s) +
         ",slot,trials,rmse_pos_m,rmse_pos_lo_m,rmse_pos_hi_m,mse_pos_m2,mse_pos_se_m2,"
         "rmse_vel_mps,rmse_vel_lo_mps,rmse_vel_hi_mps,pcrb_pos_m2,"
         "pcrb_known_start_pos_m2,crb_pred_m2,"
         "crb_true_m2,nees_mean,nees_se,nees_lo,nees_hi,nees_median,snr_mean_db,"
         "snr_p05_db,outage,outage_se,coverage,coverage_se,sca_iters_mean,"
         "infeasible_slots,diverged_trials,psi_used\n";
}

std::string SummaryCsv(const CampaignSummary& s) {
  std::string out = SummaryCsvHeader(s);
  for (const PointSummary& p : s.points) {
    for (const SchemeSummary& sc : p.schemes) {
      const std::string prefix = Prefix(sc.scheme, p);
      for (const SummaryRow& r : sc.rows) {
        out += prefix;
        out += ',';
        out += SlotText(r.slot);
        fmt::format_to(std::back_inserter(out), ",{}", r.trials);
        for (double v : {r.rmse_pos_m, r.rmse_pos_lo_m, r.rmse_pos_hi_m, r.mse_pos_m2,
                         r.mse_pos_se_m2, r.rmse_vel_mps, r.rmse_vel_lo_mps,
                         r.rmse_vel_hi_mps, r.pcrb_pos_m2, r.pcrb_known_start_pos_m2,
                         r.crb_pred_m2, r.crb_true_m2,
                         r.nees_mean, r.nees_se, r.nees_lo, r.nees_hi, r.nees_median,
                         r.snr_mean_db, r.snr_p05_db, r.outage, r.outage_se, r.coverage,
                         r.coverage_se, r.sca_iters_mean}) {
          fmt::format_to(std::back_inserter(out), ",{:.17g}", v);
        }
        fmt::format_to(std::back_inserter(out), ",{},{},{:.17g}\n", r.infeasible_slots,
                       r.diverged_trials, p.scenario.psi);
      }
    }
  }
  return out;
}

std::string TimingCsv(const CampaignSummary& s) {
  std::string out = KeysHeader(s) + ",slot,solve_us_mean,solve_us_max,point_wall_s\n";
  for (const PointSummary& p : s.points) {
    for (const SchemeSummary& sc : p.schemes) {
      const std::string prefix = Prefix(sc.scheme, p);
      for (const SummaryRow& r : sc.rows) {
        if (r.slot == 1) continue;  // no solve at the start
        fmt::format_to(std::back_inserter(out), "{},{},{:.6g},{:.6g},{:.6g}\n", prefix,
                       SlotText(r.slot), r.solve_us_mean, r.solve_us_max, p.wall_s);
      }
    }
  }
  return out;
}

std::string TrajectoriesCsv(const CampaignSummary& s) {
  std::string out = KeysHeader(s) + "," + EpisodeCsvHeader();
  for (const PointSummary& p : s.points) {
    for (const SchemeSummary& sc : p.schemes) {
      const std::string prefix = Prefix(sc.scheme, p);
      const std::string csv = EpisodeCsv(sc.trace);
      // Skip EpisodeCsv's own header line, prefix every row.
      std::size_t pos = csv.find('\n');
      pos = pos == std::string::npos ? csv.size() : pos + 1;
      while (pos < csv.size()) {
        std::size_t end = csv.find('\n', pos);
        if (end == std::string::npos) end = csv.size();
        out += prefix;
        out += ',';
        out.append(csv, pos, end - pos);
        out += '\n';
        pos = end + 1;
      }
    }
  }
  return out;
}

std::string PerTrialCsv(const CampaignSummary& s) {
  std::string out = KeysHeader(s) +
                    ",trial,mse_pos_m2,mse_vel_m2ps2,max_err_pos_m,nees_mean,coverage,"
                    "outage,infeasible_slots\n";
  for (const PerTrialRow& r : s.per_trial) {
    const PointSummary& p = s.points.at(r.point);
    const SchemeSummary& sc = p.schemes.at(r.scheme);
    fmt::format_to(std::back_inserter(out),
                   "{},{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{}\n",
                   Prefix(sc.scheme, p), r.trial, r.mse_pos_m2, r.mse_vel_m2ps2,
                   r.max_err_pos_m, r.nees_mean, r.coverage, r.outage, r.infeasible_slots);
  }
  return out;
}

std::string PsiValueText(const CampaignSummary& s, const std::vector<double>& point_psi) {
  if (!std::isnan(s.psi) || point_psi.empty()) return fmt::format("psi {:.6g}", s.psi);
  const auto [lo, hi] = std::minmax_element(point_psi.begin(), point_psi.end());
  return fmt::format("psi {:.6g}..{:.6g} over {} points", *lo, *hi, point_psi.size());
}

std::string PsiText(const CampaignSummary& s) {
  const char* how = s.campaign.psi_mode == PsiMode::kCalibratePerPoint ? "calibrated at every point"
                    : s.campaign.psi_mode == PsiMode::kCalibrateOnce   ? "calibrated once"
                                                                       : "given";
  std::vector<double> point_psi;
  for (const PointSummary& p : s.points) point_psi.push_back(p.scenario.psi);
  return fmt::format("{} ({})", PsiValueText(s, point_psi), how);
}

std::vector<std::string> PsiCalibrationWarnings(const CampaignSummary& s) {
  std::vector<std::string> out;
  auto check = [&](const PsiCalibration& c, const std::string& where) {
    if (c.converged) return;
    const PsiIteration last = c.iterations.empty() ? PsiIteration{} : c.iterations.back();
    out.push_back(fmt::format(
        "psi calibration {} did not converge in {} iteration(s): psi {:.6g} (the last iterate), "
        "its {} {:.6g}, coverage {:.4f} +- {:.4f} against p = {} (meta.json has every "
        "iteration)",
        where, c.iterations.size(), c.psi,
        c.confidence ? "confident psi (the lower-bound rule's value)" : "quantile",
        c.confidence ? last.target : last.quantile, c.coverage, c.coverage_se, c.p));
  };
  if (s.calibration) check(*s.calibration, "on the base scenario");
  for (std::size_t i = 0; i < s.point_calibrations.size() && i < s.points.size(); ++i) {
    std::string at;
    for (std::size_t k = 0; k < s.sweep_keys.size(); ++k) {
      at += fmt::format("{}{} = {}", k ? ", " : "", s.sweep_keys[k], s.points[i].values[k]);
    }
    check(s.point_calibrations[i], fmt::format("at point {} ({})", i + 1, at.empty() ? "base" : at));
  }
  return out;
}

nlohmann::json MetaJson(const CampaignSummary& s) {
  nlohmann::json j;
  j["format_version"] = kCampaignFormatVersion;
  j["campaign"] = s.campaign.ToJson();
  // null (JSON has no NaN) when the points' psi differ: see points[k].psi.
  j["psi_used"] = s.psi;
  j["psi_source"] = s.Calibrated() ? "calibrated" : "given";
  j["calibration"] = s.calibration ? s.calibration->ToJson() : nlohmann::json();
  j["seed"] = s.campaign.seed;
  j["trials"] = s.campaign.trials;
  j["threads"] = s.threads;
  j["block_size_trials"] = kTrialBlockSize;
  j["histograms"] = {
      {"snr_db", HistogramLayouts::SnrDb().Describe()},
      {"position_error2_m2", HistogramLayouts::PositionError2().Describe()},
      {"nees", HistogramLayouts::Nees().Describe()},
      {"bin_width_snr_db", HistogramLayouts::SnrDb().width()},
      {"bin_width_position_error2_decades", HistogramLayouts::PositionError2().width()},
      {"bin_width_nees_decades", HistogramLayouts::Nees().width()},
  };
  if (s.calibration) {
    j["histograms"]["psi_ratio"] = s.calibration->histogram;
  } else if (!s.point_calibrations.empty()) {
    j["histograms"]["psi_ratio"] = s.point_calibrations[0].histogram;
  }
  j["statistics"] = {
      {"unit", "the trial: one sample per trial per slot; the `all` row (slots 2..N) "
               "uses each trial's average over its slots, so its standard errors are "
               "clustered by trial"},
      {"rmse_interval", "95 %: sqrt(mse -+ 1.959964 se(mse)), normal approximation"},
      {"pcrb", "Tichavsky recursion J[n] = (Q + G J[n-1]^-1 G^T)^-1 + E[FIM_true[n]], "
               "J[1] = M[1]^-1, E[] the mean over trials; pcrb_pos_m2 = tr(J^-1)_pos; "
               "`all` row: mean over slots 2..N. pcrb_known_start_pos_m2: the same "
               "recursion with J[1]^-1 = 0 (J[2] = Q^-1 + E[FIM_true[2]]): the bound for "
               "the simulated ensemble, whose start x[1] is known (x_hat[1] = x[1]); "
               "pcrb_pos_m2 (J[1] = M[1]^-1) assumes x[1] ~ N(x_hat[1], M[1]) and is not a "
               "lower bound of the simulated MSE at early slots"},
      {"nees_interval", "chi-square 95 % interval of the mean of n NEES samples, "
                        "[chi2_0.025(4n), chi2_0.975(4n)] / n, n = trials (slot rows) or "
                        "trials x (N - 1) (`all` row, as if slots were independent); "
                        "quantiles by the Wilson-Hilferty approximation"},
      {"percentiles", "nees_median and snr_p05_db: order statistic ceil(p n) resolved "
                      "to the centre of its histogram bin (within half a bin)"},
      {"diverged_trials", "slot rows: trials with |u - u_hat| > 10 sqrt(pcrb_pos_m2) at "
                          "that slot, counted from the histogram of |u - u_hat|^2 (exact "
                          "up to the trials in the bin holding the threshold); `all` row: "
                          "the largest slot count over slots 2..N (a lower bound on the "
                          "trials that diverge at some slot)"},
      {"outage", "P(snr_db < gamma_c) on the true channel; nan when gamma_c is off"},
      {"coverage", "P(|dh| <= eps) over slots >= 2; 0 for non_robust (eps = 0)"},
      {"psi_used", "summary.csv: the channel-error scale psi the point ran with (eps = psi "
                   "|M[n|n-1]|_F: |dh| per unit of the Frobenius norm of the prediction "
                   "covariance); the same on every row of a point"},
      {"infeasible_slots", "slot rows: trials whose slot was infeasible; `all`: total "
                           "over slots 2..N"},
      {"trajectories", "trajectories.csv: trial 0 of every scheme x point; its solve_us "
                       "column is wall time (not deterministic), every other column is"},
      {"timing", "timing.csv: solver wall time per slot (mean, max over trials) and per "
                 "point; kept out of summary.csv so that summary.csv is byte-identical for "
                 "any thread count"},
  };
  j["git_commit"] = GitCommit();
  j["build_id"] = BuildId();
  j["versions"] = LibraryVersions();
  j["wall_time_s"] = s.wall_s;
  j["calibration_wall_time_s"] = s.calibration_wall_s;
  nlohmann::json points = nlohmann::json::array();
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const PointSummary& p = s.points[i];
    nlohmann::json values = nlohmann::json::object();
    for (std::size_t k = 0; k < s.sweep_keys.size(); ++k) values[s.sweep_keys[k]] = p.values[k];
    // psi = "calibrate": the point's own calibration (its fixed-point
    // iterations and measured coverage); otherwise null (see `calibration`).
    const nlohmann::json cal =
        i < s.point_calibrations.size() ? s.point_calibrations[i].ToJson() : nlohmann::json();
    points.push_back({{"values", values}, {"psi", p.scenario.psi}, {"calibration", cal},
                      {"wall_s", p.wall_s}});
  }
  j["points"] = points;
  nlohmann::json files = {"summary.csv", "timing.csv", "trajectories.csv", "meta.json"};
  if (s.campaign.per_trial) files.push_back("trials.csv");
  j["files"] = files;
  if (!s.distribution.is_null()) j["distribution"] = s.distribution;
  if (!s.python_planners.is_null()) j["python_planners"] = s.python_planners;
  return j;
}

bool WriteCampaignOutputs(const std::string& dir, const CampaignSummary& s,
                          std::string* why) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    if (why != nullptr) *why = "cannot create " + dir + ": " + ec.message();
    return false;
  }
  const std::filesystem::path d(dir);
  // All or nothing (issue 6: a full disk leaves the earlier set intact);
  // meta.json last: a folder with meta.json has all its files.
  std::vector<std::pair<std::string, std::string>> files;
  files.emplace_back((d / "summary.csv").string(), SummaryCsv(s));
  files.emplace_back((d / "timing.csv").string(), TimingCsv(s));
  files.emplace_back((d / "trajectories.csv").string(), TrajectoriesCsv(s));
  if (s.campaign.per_trial) files.emplace_back((d / "trials.csv").string(), PerTrialCsv(s));
  files.emplace_back((d / "meta.json").string(), MetaJson(s).dump(2) + "\n");
  return WriteFilesAtomically(files, why);
}

}  // namespace bisac
