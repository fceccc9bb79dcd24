// On the default scenario the position MSE of every scheme is not below the
// posterior CRB beyond Monte Carlo error (both trackers).
//
// Two bounds are reported (montecarlo/pcrb.h): pcrb_pos_m2 with the issue's
// J[1] = M[1]^-1, which treats the start as random, x[1] ~ N(x_hat[1], M[1]);
// and pcrb_known_start_pos_m2 with J[1]^-1 = 0. The simulation starts the EKF
// at the true state (SPEC section 1: x_hat[1] = true x[1]), so only the
// known-start recursion bounds the simulated MSE at every slot; the M[1]
// version can exceed the MSE in early slots where the measurements carry
// little information (semi-dynamic, UAV-2 far away). The test asserts the
// known-start bound slot by slot and both bounds on the all-slots average,
// and prints where the M[1] bound lies above the MSE.
#include <cmath>
#include <cstdio>
#include <iostream>

#include <gtest/gtest.h>

#include "montecarlo/campaign.h"
#include "montecarlo/runner.h"
#include "montecarlo/statistics.h"

namespace bisac {
namespace {

TEST(PcrbBoundTest, MseIsNotBelowThePcrbBeyondMonteCarloError) {
  // 300 trials: the per-slot standard error of the MSE is about
  // MSE sqrt(2 / 300) = 8 % of the MSE (err^2 of a 2-D Gaussian error has
  // variance 2 MSE^2 / ... at most), the all-slots one (clustered by trial)
  // about 1-2 %; 300 x 5 schemes x 2 trackers runs in about 10 s.
  const char* text = R"(trials = 300
seed = 101
schemes = ["static", "semi_dynamic_f1", "semi_dynamic_f2", "maneuverable", "non_robust"]
[sweep]
tracker = ["ekf", "iekf"]
)";
  Campaign c;
  std::string why;
  ASSERT_TRUE(ParseCampaign(text, "pcrb.toml", &c, &why)) << why;
  CampaignSummary s;
  ASSERT_EQ(RunCampaign(c, RunOptions{}, &s, &why), RunStatus::kOk) << why;

  // Error bounds. D = MSE - PCRB; under "MSE >= PCRB" D >= 0 and the estimate
  // of D is below -z SE with probability <= Phi(-z) (normal approximation of
  // the mean of 300 i.i.d. per-trial values). The PCRB's own Monte Carlo
  // error (it averages the FIM over trials) is neglected: the FIM is a smooth
  // function of the geometry and its average varied by <= 0.02 % between
  // independent seeds for the maneuverable scheme (the one at the bound) and
  // by <= 1.5 % for the others, which lie >= 20 SE above it.
  // - all-slots rows: 10 comparisons per bound at z = 3 (family-wise < 1.4 %);
  // - slot rows: K = 29 slots x 5 schemes x 2 trackers = 290 comparisons,
  //   Bonferroni z = Phi^-1(1 - 0.00135 / K) (family-wise <= 0.135 %, i.e.
  //   a one-sided 3-sigma level for the whole family).
  const int n_slots = s.points[0].scenario.num_slots;
  const int k = (n_slots - 1) * 5 * 2;
  const double z_slot = NormalQuantile(1.0 - 0.00135 / k);
  std::cout << "  per-slot z = " << z_slot << " (K = " << k << ")\n";

  for (const PointSummary& p : s.points) {
    for (const SchemeSummary& sc : p.schemes) {
      const std::string label = sc.scheme.Label() + " / " + p.values[0];
      const SummaryRow& all = sc.All();
      std::printf("  %-16s %-4s all slots: MSE %.6g +- %.2g m^2, PCRB %.6g, known-start PCRB %.6g, "
                  "RMSE %.4g m vs sqrt(PCRB) %.4g m\n",
                  sc.scheme.Label().c_str(), p.values[0].c_str(), all.mse_pos_m2,
                  all.mse_pos_se_m2, all.pcrb_pos_m2, all.pcrb_known_start_pos_m2,
                  all.rmse_pos_m, std::sqrt(all.pcrb_pos_m2));
      EXPECT_GE(all.mse_pos_m2, all.pcrb_pos_m2 - 3.0 * all.mse_pos_se_m2) << label;
      EXPECT_GE(all.mse_pos_m2, all.pcrb_known_start_pos_m2 - 3.0 * all.mse_pos_se_m2) << label;
      for (int n = 2; n <= n_slots; ++n) {
        const SummaryRow& r = sc.Slot(n);
        EXPECT_GE(r.mse_pos_m2, r.pcrb_known_start_pos_m2 - z_slot * r.mse_pos_se_m2)
            << label << " slot " << n;
        if (r.mse_pos_m2 < r.pcrb_pos_m2 - z_slot * r.mse_pos_se_m2) {
          std::printf("    (M[1]-start PCRB above the MSE at slot %d: MSE %.4g +- %.2g, PCRB %.4g, "
                      "known-start %.4g)\n",
                      n, r.mse_pos_m2, r.mse_pos_se_m2, r.pcrb_pos_m2, r.pcrb_known_start_pos_m2);
        }
      }
    }
  }
}

}  // namespace
}  // namespace bisac
