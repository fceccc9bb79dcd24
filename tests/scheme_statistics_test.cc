// SchemeStatistics (the runner's mergeable per-scheme accumulator) against a
// brute-force two-pass computation over stored episodes.
#include "montecarlo/scheme_statistics.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "core/episode.h"
#include "core/motion.h"

namespace bisac {
namespace {

struct Moments {
  double mean = 0.0;
  double se = 0.0;
};
Moments TwoPass(const std::vector<double>& x) {
  double s = 0.0;
  for (double v : x) s += v;
  const double m = s / x.size();
  double ss = 0.0;
  for (double v : x) ss += (v - m) * (v - m);
  return {m, std::sqrt(ss / (x.size() - 1) / x.size())};
}

double OrderStatistic(std::vector<double> x, double p) {
  std::sort(x.begin(), x.end());
  const auto k = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(p * x.size())));
  return x[k - 1];
}

void ExpectClose(double got, double want, const char* what, int slot) {
  EXPECT_NEAR(got, want, 1e-10 * std::max(1.0, std::abs(want))) << what << " slot " << slot;
}

class SchemeStatisticsTest : public ::testing::TestWithParam<std::string> {};

TEST_P(SchemeStatisticsTest, MatchesBruteForceOverStoredEpisodes) {
  Scenario s;
  s.num_slots = 12;
  s.snr_threshold_db = 30.0;  // static: outage in about a third of the slots
  const SchemeConfig scheme{GetParam()};
  const Episode episode(s, scheme);
  const int trials = 150;  // blocks of 64, 64 and 22, as the runner cuts them
  const std::uint64_t seed = 5;

  std::vector<std::vector<SlotRecord>> rec;
  SchemeStatistics total(s.num_slots, s.snr_threshold_db);
  SchemeStatistics single(s.num_slots, s.snr_threshold_db);
  for (int first = 0; first < trials; first += 64) {
    SchemeStatistics block(s.num_slots, s.snr_threshold_db);
    for (int t = first; t < std::min(trials, first + 64); ++t) {
      rec.push_back(episode.Run(seed, t));
      const TrialResult r = MakeTrialResult(t, rec.back());
      block.Add(r);
      single.Add(r);
    }
    total.Merge(block);
  }
  const std::vector<SummaryRow> rows = total.Finish(s);
  const std::vector<SummaryRow> rows_single = single.Finish(s);
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(s.num_slots + 1));

  // The PCRB recursion written out with explicit inverses.
  const MotionModel motion(s);
  Cov4 p = motion.InitialCov();
  std::vector<double> pcrb = {p(0, 0) + p(1, 1)};
  for (int n = 2; n <= s.num_slots; ++n) {
    Mat2 f = Mat2::Zero();
    for (const auto& r : rec) f += r[n - 1].fim_true.Matrix();
    f /= trials;
    Cov4 j = (motion.G() * p * motion.G().transpose() + motion.Q()).inverse();
    j.topLeftCorner<2, 2>() += f;
    p = j.inverse();
    pcrb.push_back(p(0, 0) + p(1, 1));
  }

  std::vector<double> trial_pos(trials, 0.0), trial_nees(trials, 0.0), trial_out(trials, 0.0),
      trial_cov(trials, 0.0);
  std::uint64_t infeasible_total = 0;
  std::vector<double> all_snr, all_nees;
  for (int n = 1; n <= s.num_slots; ++n) {
    std::vector<double> e2, v2, nees, snr, out, cov, iters, crbp, crbt;
    std::uint64_t infeasible = 0;
    for (int t = 0; t < trials; ++t) {
      const SlotRecord& r = rec[t][n - 1];
      const double pe = (r.x_true.head<2>() - r.x_hat.head<2>()).squaredNorm();
      e2.push_back(pe);
      v2.push_back((r.x_true.tail<2>() - r.x_hat.tail<2>()).squaredNorm());
      snr.push_back(r.snr_db);
      out.push_back(r.snr_db < *s.snr_threshold_db ? 1.0 : 0.0);
      crbp.push_back(r.crb_pred_m2);
      crbt.push_back(r.crb_true_m2);
      if (!r.feasible) ++infeasible;
      if (n >= 2) {
        nees.push_back(r.nees);
        cov.push_back(r.dh_norm <= r.eps ? 1.0 : 0.0);
        iters.push_back(r.sca_iters);
        trial_pos[t] += pe / (s.num_slots - 1);
        trial_nees[t] += r.nees / (s.num_slots - 1);
        trial_out[t] += out.back() / (s.num_slots - 1);
        trial_cov[t] += cov.back() / (s.num_slots - 1);
        if (!r.feasible) ++infeasible_total;
        all_snr.push_back(r.snr_db);
        all_nees.push_back(r.nees);
      }
    }
    const SummaryRow& row = rows[n - 1];
    ASSERT_EQ(row.slot, n);
    EXPECT_EQ(row.trials, static_cast<std::uint64_t>(trials));
    const Moments m = TwoPass(e2);
    ExpectClose(row.mse_pos_m2, m.mean, "mse", n);
    if (n >= 2) ExpectClose(row.mse_pos_se_m2, m.se, "mse se", n);
    ExpectClose(row.rmse_vel_mps, std::sqrt(TwoPass(v2).mean), "rmse vel", n);
    ExpectClose(row.crb_pred_m2, TwoPass(crbp).mean, "crb pred", n);
    ExpectClose(row.crb_true_m2, TwoPass(crbt).mean, "crb true", n);
    ExpectClose(row.pcrb_pos_m2, pcrb[n - 1], "pcrb", n);
    ExpectClose(row.outage, TwoPass(out).mean, "outage", n);
    EXPECT_EQ(row.infeasible_slots, infeasible) << n;
    EXPECT_NEAR(row.snr_p05_db, OrderStatistic(snr, 0.05), 0.5 * 0.05 + 1e-9) << n;
    // Divergence count: exact but for trials within one log bin of the threshold.
    const double thr = 100.0 * pcrb[n - 1];
    const long brute = std::count_if(e2.begin(), e2.end(), [&](double v) { return v > thr; });
    const long near = std::count_if(e2.begin(), e2.end(), [&](double v) {
      return v > thr / std::pow(10.0, 0.01) && v < thr * std::pow(10.0, 0.01);
    });
    EXPECT_LE(std::abs(static_cast<long>(row.diverged_trials) - brute), near) << n;
    if (n >= 2) {
      ExpectClose(row.nees_mean, TwoPass(nees).mean, "nees", n);
      ExpectClose(row.coverage, TwoPass(cov).mean, "coverage", n);
      ExpectClose(row.sca_iters_mean, TwoPass(iters).mean, "sca iters", n);
      EXPECT_NEAR(std::log10(row.nees_median), std::log10(OrderStatistic(nees, 0.5)), 0.005 + 1e-12);
    } else {
      EXPECT_TRUE(std::isnan(row.nees_mean));
    }
    // One accumulator or block partials merged: the same up to rounding.
    EXPECT_NEAR(rows_single[n - 1].mse_pos_m2, row.mse_pos_m2, 1e-13 * row.mse_pos_m2 + 1e-300);
    EXPECT_EQ(rows_single[n - 1].snr_p05_db, row.snr_p05_db);
  }

  const SummaryRow& all = rows.back();
  EXPECT_EQ(all.slot, 0);
  const Moments pos = TwoPass(trial_pos);
  ExpectClose(all.mse_pos_m2, pos.mean, "all mse", 0);
  ExpectClose(all.mse_pos_se_m2, pos.se, "all mse se (clustered by trial)", 0);
  ExpectClose(all.nees_mean, TwoPass(trial_nees).mean, "all nees", 0);
  ExpectClose(all.nees_se, TwoPass(trial_nees).se, "all nees se", 0);
  ExpectClose(all.outage, TwoPass(trial_out).mean, "all outage", 0);
  ExpectClose(all.outage_se, TwoPass(trial_out).se, "all outage se", 0);
  ExpectClose(all.coverage, TwoPass(trial_cov).mean, "all coverage", 0);
  EXPECT_EQ(all.infeasible_slots, infeasible_total);
  EXPECT_NEAR(all.snr_p05_db, OrderStatistic(all_snr, 0.05), 0.025 + 1e-9);
  EXPECT_NEAR(std::log10(all.nees_median), std::log10(OrderStatistic(all_nees, 0.5)), 0.005 + 1e-12);
  double pcrb_mean = 0.0;
  for (int n = 2; n <= s.num_slots; ++n) pcrb_mean += pcrb[n - 1] / (s.num_slots - 1);
  ExpectClose(all.pcrb_pos_m2, pcrb_mean, "all pcrb", 0);
}

INSTANTIATE_TEST_SUITE_P(Schemes, SchemeStatisticsTest,
                         ::testing::Values("static", "maneuverable"),
                         [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });

TEST(SchemeStatisticsOffTest, OutageIsNanWhenTheThresholdIsOff) {
  Scenario s;
  s.num_slots = 4;
  s.snr_threshold_db.reset();
  const Episode episode(s, SchemeConfig{});
  SchemeStatistics st(s.num_slots, s.snr_threshold_db);
  for (int t = 0; t < 3; ++t) st.Add(MakeTrialResult(t, episode.Run(1, t)));
  for (const SummaryRow& r : st.Finish(s)) EXPECT_TRUE(std::isnan(r.outage));
}

}  // namespace
}  // namespace bisac
