// The files of a campaign run (issue 4), all written atomically into DIR:
//
//   summary.csv       long format, one row per scheme x sweep point x slot
//                     (slot `all` = slots 2..N); deterministic: byte-identical
//                     for any thread count
//   timing.csv        solver time per slot and wall time per point (not
//                     deterministic, hence apart)
//   trajectories.csv  trial 0 of every scheme x point, slot by slot (the
//                     `bisac episode` trace columns, prefixed)
//   trials.csv        one row per scheme x point x trial (per_trial = true)
//   meta.json         format_version (kCampaignFormatVersion), the resolved
//                     campaign, psi (and its calibration), each point's psi
//                     (and, with psi = "calibrate", its calibration), seed,
//                     threads, trials, block size, histogram layouts, git
//                     commit, library versions, wall time
#ifndef BISAC_MONTECARLO_SUMMARY_WRITER_H_
#define BISAC_MONTECARLO_SUMMARY_WRITER_H_

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "montecarlo/runner.h"

namespace bisac {

// meta.json's "format_version": the layout of a campaign folder's files (summary.csv's
// columns and their meaning, meta.json's keys). Adding a column or a key keeps it; changing
// or removing one raises it, and a reader (bisac report) refuses a version it does not know.
inline constexpr int kCampaignFormatVersion = 1;

// The summary.csv header: scheme,fixed,<sweep keys>,slot,<statistics>,psi_used.
std::string SummaryCsvHeader(const CampaignSummary& s);
std::string SummaryCsv(const CampaignSummary& s);
std::string TimingCsv(const CampaignSummary& s);
std::string TrajectoriesCsv(const CampaignSummary& s);
std::string PerTrialCsv(const CampaignSummary& s);
nlohmann::json MetaJson(const CampaignSummary& s);

// How the run's psi reads in one-line messages: "psi 3.317e-07 (calibrated
// once)", "psi 3.1e-07..4.4e-07 over 7 points (calibrated at every point)".
std::string PsiText(const CampaignSummary& s);
// Without the "(how)": "psi 3e-07", "psi 3.1e-07..4.4e-07 over 7 points"
// (`point_psi`: every point's psi, for a summary whose points are not folded yet).
std::string PsiValueText(const CampaignSummary& s, const std::vector<double>& point_psi);

// One line for every calibration that did not converge (its psi is the last
// iterate's, and its coverage may be far from p): "psi calibration at
// snr_threshold_db = 40 did not converge in 20 iterations (...)".
std::vector<std::string> PsiCalibrationWarnings(const CampaignSummary& s);

// Creates `dir` (and parents) and writes every file atomically: each is
// written to a temporary name and renamed. False with *why on failure.
bool WriteCampaignOutputs(const std::string& dir, const CampaignSummary& s,
                          std::string* why);

}  // namespace bisac

#endif  // BISAC_MONTECARLO_SUMMARY_WRITER_H_
