// The statistics of one scheme at one sweep point of a campaign (issue 4):
// a mergeable value type holding, per slot, streaming moments and fixed-bin
// histograms of what the episodes produce, and the finished summary rows.
//
// Per slot n the unit is the trial (one sample per trial). The `all` row
// covers slots 2..N; its unit is also the trial: each trial contributes the
// average of its slots 2..N, so the standard errors of the `all` row are
// clustered by trial (slots within one trial are correlated) while its means
// equal the pooled means over all (trial, slot) pairs (every trial has the
// same slots).
#ifndef BISAC_MONTECARLO_SCHEME_STATISTICS_H_
#define BISAC_MONTECARLO_SCHEME_STATISTICS_H_

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/crb.h"
#include "core/episode.h"
#include "core/scenario.h"
#include "montecarlo/statistics.h"

namespace bisac {

// The fixed histogram layouts of the runner (stated in meta.json).
struct HistogramLayouts {
  // SNR [dB]: linear bins of 0.05 dB over [-100, 150) dB.
  static Histogram SnrDb();
  // Squared position error [m^2]: log bins of 0.01 decade (a ratio of
  // 10^0.01 = 1.023 between edges) over [1e-8, 1e8) m^2.
  static Histogram PositionError2();
  // NEES: log bins of 0.01 decade over [1e-6, 1e10).
  static Histogram Nees();
};

// What the statistics need from one slot of an episode.
struct TrialSlot {
  double err_pos2_m2 = 0.0;   // |u - u_hat|^2
  double err_vel2_m2ps2 = 0.0;  // |v - v_hat|^2
  double crb_pred_m2 = 0.0;
  double crb_true_m2 = 0.0;
  Fim2 fim_true;
  double nees = 0.0;
  double snr_db = 0.0;
  double dh_norm = 0.0;
  double eps = 0.0;
  int sca_iters = 0;
  bool feasible = true;
  double solve_us = 0.0;
};

// One episode, reduced to what the statistics need. slots[n - 1] is slot n.
struct TrialResult {
  std::uint64_t trial = 0;
  std::vector<TrialSlot> slots;
};
TrialResult MakeTrialResult(std::uint64_t trial, const std::vector<SlotRecord>& records);

// One row of the summary: one slot (slot >= 1) or the `all` row (slot = 0).
struct SummaryRow {
  int slot = 0;                    // 0: all slots 2..N
  std::uint64_t trials = 0;
  double mse_pos_m2 = 0.0;         // mean |u - u_hat|^2
  double mse_pos_se_m2 = 0.0;      // its standard error
  double rmse_pos_m = 0.0;         // sqrt(mse)
  double rmse_pos_lo_m = 0.0;      // 95 % interval: sqrt(mse -+ 1.96 se)
  double rmse_pos_hi_m = 0.0;
  double rmse_vel_mps = 0.0;
  double rmse_vel_lo_mps = 0.0;
  double rmse_vel_hi_mps = 0.0;
  double pcrb_pos_m2 = 0.0;        // slot: PCRB_pos[n]; all: mean over 2..N
  double pcrb_known_start_pos_m2 = 0.0;  // the same with J[1]^-1 = 0 (x[1] known)
  double crb_pred_m2 = 0.0;        // mean CRB at u_hat[n|n-1]
  double crb_true_m2 = 0.0;        // mean CRB at u[n]
  double nees_mean = 0.0;
  double nees_se = 0.0;
  double nees_lo = 0.0;            // chi-square 95 % interval of the mean
  double nees_hi = 0.0;
  double nees_median = 0.0;        // from the NEES histogram
  double snr_mean_db = 0.0;        // mean of the SNR in dB
  double snr_p05_db = 0.0;         // 5th percentile, from the SNR histogram
  double outage = 0.0;             // P(gamma < gamma_c); NaN when off
  double outage_se = 0.0;
  double coverage = 0.0;           // P(|dh| <= eps)
  double coverage_se = 0.0;
  double sca_iters_mean = 0.0;
  std::uint64_t infeasible_slots = 0;  // slot: trials infeasible; all: total
  std::uint64_t diverged_trials = 0;   // slot: trials with |e| > 10 sqrt(PCRB[n]);
                                       // all: the largest slot count over 2..N
  // Timing: not deterministic, written to timing.csv only.
  double solve_us_mean = 0.0;
  double solve_us_max = 0.0;
};

// Divergence: a position error above this many sqrt(PCRB).
inline constexpr double kDivergenceFactor = 10.0;

class SchemeStatistics {
 public:
  // num_slots N; gamma_c as in the scenario (nullopt: outage is NaN).
  SchemeStatistics(int num_slots, std::optional<double> snr_threshold_db);

  // One trial's episode; trials must be added in trial order (the runner
  // does), then blocks merged in block order, for bit-identical output.
  void Add(const TrialResult& trial);
  void Merge(const SchemeStatistics& other);

  std::uint64_t trials() const { return trials_; }
  int num_slots() const { return static_cast<int>(slots_.size()); }

  // E[FIM at the true state] per slot (index n - 1).
  std::vector<Fim2> MeanFim() const;

  // Rows for slots 1..N, then the `all` row (slot 0). The PCRB uses the
  // scenario's motion model (G, Q, M[1]).
  std::vector<SummaryRow> Finish(const Scenario& scenario) const;

  // Exact binary form for shard files (issue 7): every accumulator, doubles
  // as raw bits, histograms sparse. Decode needs *this constructed with the
  // same slot count and gamma_c; the decoded value merges exactly as the
  // encoded one.
  void Encode(std::string* out) const;
  bool Decode(std::string_view* in);

 private:
  struct Slot {
    RunningMean err_pos2, err_vel2, crb_pred, crb_true, fim_pa, fim_pb, fim_pc;
    RunningMean nees, snr_db, outage, coverage, sca_iters, solve_us;
    std::uint64_t infeasible = 0;
    double solve_us_max = 0.0;
    Histogram snr_hist = HistogramLayouts::SnrDb();
    Histogram err2_hist = HistogramLayouts::PositionError2();
    Histogram nees_hist = HistogramLayouts::Nees();
    void Merge(const Slot& o);
  };
  // Per-trial averages over slots 2..N.
  struct TrialAverages {
    RunningMean err_pos2, err_vel2, crb_pred, crb_true, nees, snr_db, outage,
        coverage, sca_iters, solve_us;
    std::uint64_t infeasible = 0;
    double solve_us_max = 0.0;
    void Merge(const TrialAverages& o);
  };

  std::optional<double> gamma_c_db_;
  std::uint64_t trials_ = 0;
  std::vector<Slot> slots_;
  TrialAverages all_;
};

}  // namespace bisac

#endif  // BISAC_MONTECARLO_SCHEME_STATISTICS_H_
