// Filter consistency on the default scenario: with the IEKF the NEES averaged
// over all trials and slots is 4 +- 0.3 for the maneuverable and semi-dynamic
// schemes (the EKF's is printed beside it). The static scheme loses
// consistency late in the episode in a few trials; its per-slot NEES and the
// diverged trials are printed, and only what is robust is asserted.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "montecarlo/campaign.h"
#include "montecarlo/runner.h"
#include "montecarlo/statistics.h"

namespace bisac {
namespace {

TEST(NeesConsistencyTest, IekfIsConsistentAndTheStaticSchemeIsReported) {
  // 400 trials: the average NEES over 29 slots has a standard error
  // (clustered by trial) of about 0.035 here (0.05 at 200 trials), an eighth
  // of the +-0.3 band; the test also asserts that SE <= 0.1, so a filter
  // whose true average NEES is outside 4 +- 0.6 fails with probability
  // > 0.998 (3 SE), and a consistent one passes unless its estimate is off by
  // > 3 SE. 4 schemes x 2 trackers x 400 trials take about 10 s.
  const char* text = R"(trials = 400
seed = 202
schemes = ["static", "semi_dynamic_f1", "semi_dynamic_f2", "maneuverable"]
[sweep]
tracker = ["ekf", "iekf"]
)";
  Campaign c;
  std::string why;
  ASSERT_TRUE(ParseCampaign(text, "nees.toml", &c, &why)) << why;
  CampaignSummary s;
  ASSERT_EQ(RunCampaign(c, RunOptions{}, &s, &why), RunStatus::kOk) << why;

  for (const char* label : {"maneuverable", "semi_dynamic_f1", "semi_dynamic_f2"}) {
    const SummaryRow& iekf = s.Find({"iekf"}, label)->All();
    const SummaryRow& ekf = s.Find({"ekf"}, label)->All();
    std::printf("  %-16s ANEES  IEKF %.4f +- %.4f   EKF %.4f +- %.4f   (chi-square 95 %% "
                "interval as if independent: [%.3f, %.3f])\n",
                label, iekf.nees_mean, iekf.nees_se, ekf.nees_mean, ekf.nees_se, iekf.nees_lo,
                iekf.nees_hi);
    EXPECT_LE(iekf.nees_se, 0.1) << label;
    EXPECT_NEAR(iekf.nees_mean, 4.0, 0.3) << label;
  }

  // The static scheme: reported per slot, not hidden.
  const double chi2_99 = ChiSquareQuantile(0.99, 4.0);
  for (const char* tracker : {"ekf", "iekf"}) {
    const SchemeSummary& st = *s.Find({tracker}, "static");
    std::printf("  static / %s: ANEES %.4g, diverged trials (|e| > 10 sqrt(PCRB) at some slot, "
                "largest slot count) %llu of %llu\n",
                tracker, st.All().nees_mean,
                static_cast<unsigned long long>(st.All().diverged_trials),
                static_cast<unsigned long long>(st.All().trials));
    std::printf("    slot  mean NEES  median NEES  diverged  RMSE [m]  sqrt(PCRB) [m]\n");
    std::uint64_t most = 0;
    const int n_slots = static_cast<int>(st.rows.size()) - 1;  // rows: slots 1..N, all
    for (int n = 2; n <= n_slots; ++n) {
      const SummaryRow& r = st.Slot(n);
      std::printf("    %4d  %9.4g  %11.4g  %8llu  %8.4g  %14.4g\n", n, r.nees_mean, r.nees_median,
                  static_cast<unsigned long long>(r.diverged_trials), r.rmse_pos_m,
                  std::sqrt(r.pcrb_pos_m2));
      // Robust: every slot is reported with a finite mean and median, and
      // the bulk stays consistent (the median below the chi-square(4) 99 %
      // point, 13.28, which a consistent filter's median, 3.36, is far from).
      EXPECT_TRUE(std::isfinite(r.nees_mean)) << n;
      EXPECT_LT(r.nees_median, chi2_99) << tracker << " slot " << n;
      most = std::max(most, r.diverged_trials);
    }
    EXPECT_EQ(st.All().diverged_trials, most);
  }
}

}  // namespace
}  // namespace bisac
