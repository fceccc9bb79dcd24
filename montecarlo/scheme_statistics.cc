#include "montecarlo/scheme_statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/motion.h"
#include "montecarlo/byte_codec.h"
#include "montecarlo/pcrb.h"

namespace bisac {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// z_0.975 for the 95 % normal intervals of the MSE.
constexpr double kZ95 = 1.959963984540054;

double SqrtClamped(double v) { return std::isnan(v) ? kNaN : std::sqrt(std::max(v, 0.0)); }

void RmseInterval(const RunningMean& m, double* rmse, double* lo, double* hi) {
  const double mean = m.Mean();
  const double se = m.StandardError();
  *rmse = SqrtClamped(mean);
  *lo = SqrtClamped(mean - kZ95 * se);
  *hi = SqrtClamped(mean + kZ95 * se);
}

}  // namespace

Histogram HistogramLayouts::SnrDb() { return Histogram::Linear(-100.0, 150.0, 0.05); }
Histogram HistogramLayouts::PositionError2() { return Histogram::Log10(1e-8, 1e8, 0.01); }
Histogram HistogramLayouts::Nees() { return Histogram::Log10(1e-6, 1e10, 0.01); }

TrialResult MakeTrialResult(std::uint64_t trial, const std::vector<SlotRecord>& records) {
  TrialResult t;
  t.trial = trial;
  t.slots.reserve(records.size());
  for (const SlotRecord& r : records) {
    TrialSlot s;
    s.err_pos2_m2 = (r.x_true.head<2>() - r.x_hat.head<2>()).squaredNorm();
    s.err_vel2_m2ps2 = (r.x_true.tail<2>() - r.x_hat.tail<2>()).squaredNorm();
    s.crb_pred_m2 = r.crb_pred_m2;
    s.crb_true_m2 = r.crb_true_m2;
    s.fim_true = r.fim_true;
    s.nees = r.nees;
    s.snr_db = r.snr_db;
    s.dh_norm = r.dh_norm;
    s.eps = r.eps;
    s.sca_iters = r.sca_iters;
    s.feasible = r.feasible;
    s.solve_us = r.solve_us;
    t.slots.push_back(s);
  }
  return t;
}

void SchemeStatistics::Slot::Merge(const Slot& o) {
  err_pos2.Merge(o.err_pos2);
  err_vel2.Merge(o.err_vel2);
  crb_pred.Merge(o.crb_pred);
  crb_true.Merge(o.crb_true);
  fim_pa.Merge(o.fim_pa);
  fim_pb.Merge(o.fim_pb);
  fim_pc.Merge(o.fim_pc);
  nees.Merge(o.nees);
  snr_db.Merge(o.snr_db);
  outage.Merge(o.outage);
  coverage.Merge(o.coverage);
  sca_iters.Merge(o.sca_iters);
  solve_us.Merge(o.solve_us);
  infeasible += o.infeasible;
  solve_us_max = std::max(solve_us_max, o.solve_us_max);
  snr_hist.Merge(o.snr_hist);
  err2_hist.Merge(o.err2_hist);
  nees_hist.Merge(o.nees_hist);
}

void SchemeStatistics::TrialAverages::Merge(const TrialAverages& o) {
  err_pos2.Merge(o.err_pos2);
  err_vel2.Merge(o.err_vel2);
  crb_pred.Merge(o.crb_pred);
  crb_true.Merge(o.crb_true);
  nees.Merge(o.nees);
  snr_db.Merge(o.snr_db);
  outage.Merge(o.outage);
  coverage.Merge(o.coverage);
  sca_iters.Merge(o.sca_iters);
  solve_us.Merge(o.solve_us);
  infeasible += o.infeasible;
  solve_us_max = std::max(solve_us_max, o.solve_us_max);
}

SchemeStatistics::SchemeStatistics(int num_slots, std::optional<double> snr_threshold_db)
    : gamma_c_db_(snr_threshold_db), slots_(static_cast<std::size_t>(std::max(num_slots, 0))) {}

void SchemeStatistics::Add(const TrialResult& t) {
  ++trials_;
  const std::size_t n_slots = std::min(t.slots.size(), slots_.size());
  // Per-trial sums over slots 2..N (in slot order).
  double s_pos = 0, s_vel = 0, s_crbp = 0, s_crbt = 0, s_nees = 0, s_snr = 0;
  double s_out = 0, s_cov = 0, s_iter = 0, s_us = 0;
  std::uint64_t infeasible = 0;
  double us_max = 0.0;
  for (std::size_t i = 0; i < n_slots; ++i) {
    const TrialSlot& r = t.slots[i];
    Slot& s = slots_[i];
    const bool measured = i >= 1;  // slot n >= 2
    const double outage = gamma_c_db_ ? (r.snr_db < *gamma_c_db_ ? 1.0 : 0.0) : kNaN;
    const double covered = r.dh_norm <= r.eps ? 1.0 : 0.0;
    s.err_pos2.Add(r.err_pos2_m2);
    s.err_vel2.Add(r.err_vel2_m2ps2);
    s.crb_pred.Add(r.crb_pred_m2);
    s.crb_true.Add(r.crb_true_m2);
    s.fim_pa.Add(r.fim_true.pa);
    s.fim_pb.Add(r.fim_true.pb);
    s.fim_pc.Add(r.fim_true.pc);
    s.snr_db.Add(r.snr_db);
    s.snr_hist.Add(r.snr_db);
    s.err2_hist.Add(r.err_pos2_m2);
    if (gamma_c_db_) s.outage.Add(outage);
    if (!r.feasible) ++s.infeasible;
    if (!measured) continue;
    s.nees.Add(r.nees);
    s.nees_hist.Add(r.nees);
    s.coverage.Add(covered);
    s.sca_iters.Add(r.sca_iters);
    s.solve_us.Add(r.solve_us);
    s.solve_us_max = std::max(s.solve_us_max, r.solve_us);

    s_pos += r.err_pos2_m2;
    s_vel += r.err_vel2_m2ps2;
    s_crbp += r.crb_pred_m2;
    s_crbt += r.crb_true_m2;
    s_nees += r.nees;
    s_snr += r.snr_db;
    s_out += outage;
    s_cov += covered;
    s_iter += r.sca_iters;
    s_us += r.solve_us;
    us_max = std::max(us_max, r.solve_us);
    if (!r.feasible) ++infeasible;
  }
  if (n_slots >= 2) {
    const double k = static_cast<double>(n_slots - 1);
    all_.err_pos2.Add(s_pos / k);
    all_.err_vel2.Add(s_vel / k);
    all_.crb_pred.Add(s_crbp / k);
    all_.crb_true.Add(s_crbt / k);
    all_.nees.Add(s_nees / k);
    all_.snr_db.Add(s_snr / k);
    if (gamma_c_db_) all_.outage.Add(s_out / k);
    all_.coverage.Add(s_cov / k);
    all_.sca_iters.Add(s_iter / k);
    all_.solve_us.Add(s_us / k);
    all_.infeasible += infeasible;
    all_.solve_us_max = std::max(all_.solve_us_max, us_max);
  }
}

void SchemeStatistics::Merge(const SchemeStatistics& o) {
  trials_ += o.trials_;
  for (std::size_t i = 0; i < slots_.size() && i < o.slots_.size(); ++i) {
    slots_[i].Merge(o.slots_[i]);
  }
  all_.Merge(o.all_);
}

std::vector<Fim2> SchemeStatistics::MeanFim() const {
  std::vector<Fim2> f(slots_.size());
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    f[i].pa = slots_[i].fim_pa.Mean();
    f[i].pb = slots_[i].fim_pb.Mean();
    f[i].pc = slots_[i].fim_pc.Mean();
  }
  return f;
}

std::vector<SummaryRow> SchemeStatistics::Finish(const Scenario& scenario) const {
  const MotionModel motion(scenario);
  const std::vector<Fim2> mean_fim = MeanFim();
  const std::vector<double> pcrb =
      PcrbPosition(motion.G(), motion.Q(), motion.InitialCov(), mean_fim);
  const std::vector<double> pcrb0 = PcrbPosition(motion.G(), motion.Q(), Cov4::Zero(), mean_fim);
  std::vector<SummaryRow> rows;
  rows.reserve(slots_.size() + 1);
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    const Slot& s = slots_[i];
    SummaryRow r;
    r.slot = static_cast<int>(i + 1);
    r.trials = trials_;
    r.mse_pos_m2 = s.err_pos2.Mean();
    r.mse_pos_se_m2 = s.err_pos2.StandardError();
    RmseInterval(s.err_pos2, &r.rmse_pos_m, &r.rmse_pos_lo_m, &r.rmse_pos_hi_m);
    RmseInterval(s.err_vel2, &r.rmse_vel_mps, &r.rmse_vel_lo_mps, &r.rmse_vel_hi_mps);
    r.pcrb_pos_m2 = pcrb[i];
    r.pcrb_known_start_pos_m2 = pcrb0[i];
    r.crb_pred_m2 = s.crb_pred.Mean();
    r.crb_true_m2 = s.crb_true.Mean();
    r.nees_mean = s.nees.Mean();
    r.nees_se = s.nees.StandardError();
    const Interval iv = NeesInterval95(static_cast<double>(s.nees.count()));
    r.nees_lo = iv.lo;
    r.nees_hi = iv.hi;
    r.nees_median = s.nees_hist.count() > 0 ? s.nees_hist.Quantile(0.5) : kNaN;
    r.snr_mean_db = s.snr_db.Mean();
    r.snr_p05_db = s.snr_hist.Quantile(0.05);
    r.outage = s.outage.Mean();
    r.outage_se = s.outage.StandardError();
    r.coverage = s.coverage.Mean();
    r.coverage_se = s.coverage.StandardError();
    r.sca_iters_mean = s.sca_iters.Mean();
    r.infeasible_slots = s.infeasible;
    r.diverged_trials = std::isfinite(pcrb[i])
                            ? s.err2_hist.CountAbove(kDivergenceFactor * kDivergenceFactor * pcrb[i])
                            : 0;
    r.solve_us_mean = s.solve_us.Mean();
    r.solve_us_max = s.solve_us_max;
    rows.push_back(r);
  }

  // The `all` row: slots 2..N.
  SummaryRow a;
  a.slot = 0;
  a.trials = trials_;
  a.mse_pos_m2 = all_.err_pos2.Mean();
  a.mse_pos_se_m2 = all_.err_pos2.StandardError();
  RmseInterval(all_.err_pos2, &a.rmse_pos_m, &a.rmse_pos_lo_m, &a.rmse_pos_hi_m);
  RmseInterval(all_.err_vel2, &a.rmse_vel_mps, &a.rmse_vel_lo_mps, &a.rmse_vel_hi_mps);
  const std::size_t measured = slots_.size() >= 2 ? slots_.size() - 1 : 0;
  double pcrb_sum = 0.0, pcrb0_sum = 0.0;
  for (std::size_t i = 1; i < slots_.size(); ++i) {
    pcrb_sum += pcrb[i];
    pcrb0_sum += pcrb0[i];
  }
  a.pcrb_pos_m2 = measured > 0 ? pcrb_sum / static_cast<double>(measured) : kNaN;
  a.pcrb_known_start_pos_m2 = measured > 0 ? pcrb0_sum / static_cast<double>(measured) : kNaN;
  a.crb_pred_m2 = all_.crb_pred.Mean();
  a.crb_true_m2 = all_.crb_true.Mean();
  a.nees_mean = all_.nees.Mean();
  a.nees_se = all_.nees.StandardError();
  // The interval as if the trials x (N - 1) NEES samples were independent
  // (4 trials (N - 1) degrees of freedom); slots within a trial are
  // correlated, so this interval is narrower than the truth: nees_se (by
  // trial) is the honest Monte Carlo error.
  const Interval iv = NeesInterval95(static_cast<double>(trials_ * measured));
  a.nees_lo = iv.lo;
  a.nees_hi = iv.hi;
  if (measured > 0) {
    Histogram nees = slots_[1].nees_hist;
    Histogram snr = slots_[1].snr_hist;
    for (std::size_t i = 2; i < slots_.size(); ++i) {
      nees.Merge(slots_[i].nees_hist);
      snr.Merge(slots_[i].snr_hist);
    }
    a.nees_median = nees.count() > 0 ? nees.Quantile(0.5) : kNaN;
    a.snr_p05_db = snr.Quantile(0.05);
  } else {
    a.nees_median = kNaN;
    a.snr_p05_db = kNaN;
  }
  a.snr_mean_db = all_.snr_db.Mean();
  a.outage = all_.outage.Mean();
  a.outage_se = all_.outage.StandardError();
  a.coverage = all_.coverage.Mean();
  a.coverage_se = all_.coverage.StandardError();
  a.sca_iters_mean = all_.sca_iters.Mean();
  a.infeasible_slots = all_.infeasible;
  a.diverged_trials = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    a.diverged_trials = std::max(a.diverged_trials, rows[i].diverged_trials);
  }
  a.solve_us_mean = all_.solve_us.Mean();
  a.solve_us_max = all_.solve_us_max;
  rows.push_back(a);
  return rows;
}

void SchemeStatistics::Encode(std::string* out) const {
  codec::PutVarint(out, trials_);
  codec::PutVarint(out, slots_.size());
  for (const Slot& s : slots_) {
    for (const RunningMean* m : {&s.err_pos2, &s.err_vel2, &s.crb_pred, &s.crb_true, &s.fim_pa,
                                 &s.fim_pb, &s.fim_pc, &s.nees, &s.snr_db, &s.outage,
                                 &s.coverage, &s.sca_iters, &s.solve_us}) {
      m->Encode(out);
    }
    codec::PutVarint(out, s.infeasible);
    codec::PutDouble(out, s.solve_us_max);
    s.snr_hist.Encode(out);
    s.err2_hist.Encode(out);
    s.nees_hist.Encode(out);
  }
  for (const RunningMean* m : {&all_.err_pos2, &all_.err_vel2, &all_.crb_pred, &all_.crb_true,
                               &all_.nees, &all_.snr_db, &all_.outage, &all_.coverage,
                               &all_.sca_iters, &all_.solve_us}) {
    m->Encode(out);
  }
  codec::PutVarint(out, all_.infeasible);
  codec::PutDouble(out, all_.solve_us_max);
}

bool SchemeStatistics::Decode(std::string_view* in) {
  SchemeStatistics d(static_cast<int>(slots_.size()), gamma_c_db_);
  std::uint64_t n_slots = 0;
  if (!codec::GetVarint(in, &d.trials_) || !codec::GetVarint(in, &n_slots) ||
      n_slots != slots_.size()) {
    return false;
  }
  for (Slot& s : d.slots_) {
    for (RunningMean* m : {&s.err_pos2, &s.err_vel2, &s.crb_pred, &s.crb_true, &s.fim_pa,
                           &s.fim_pb, &s.fim_pc, &s.nees, &s.snr_db, &s.outage, &s.coverage,
                           &s.sca_iters, &s.solve_us}) {
      if (!m->Decode(in)) return false;
    }
    if (!codec::GetVarint(in, &s.infeasible) || !codec::GetDouble(in, &s.solve_us_max) ||
        !s.snr_hist.Decode(in) || !s.err2_hist.Decode(in) || !s.nees_hist.Decode(in)) {
      return false;
    }
  }
  for (RunningMean* m : {&d.all_.err_pos2, &d.all_.err_vel2, &d.all_.crb_pred, &d.all_.crb_true,
                         &d.all_.nees, &d.all_.snr_db, &d.all_.outage, &d.all_.coverage,
                         &d.all_.sca_iters, &d.all_.solve_us}) {
    if (!m->Decode(in)) return false;
  }
  if (!codec::GetVarint(in, &d.all_.infeasible) || !codec::GetDouble(in, &d.all_.solve_us_max)) {
    return false;
  }
  *this = std::move(d);
  return true;
}

}  // namespace bisac
