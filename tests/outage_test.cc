// The robust SNR constraint with a calibrated psi: where the constraint is
// active, the robust (maneuverable) scheme's outage P(gamma < gamma_c) does
// not exceed 1 - p beyond Monte Carlo error. The non-robust ablation's outage
// is printed beside it.
//
// Why 1 - p: on a feasible slot with |dh| <= eps the closed form |h_hat| >=
// eps + sqrt(gamma_c sigma^2 / Pt) guarantees |h^H f| >= |h_hat| - |dh| >=
// sqrt(gamma_c sigma^2 / Pt), i.e. no outage; so outage <= P(|dh| > eps) +
// P(infeasible), and a calibrated psi makes P(|dh| > eps) about 1 - p.
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "montecarlo/campaign.h"
#include "montecarlo/runner.h"

namespace bisac {
namespace {

class OutageTest : public ::testing::TestWithParam<double> {};

TEST_P(OutageTest, RobustOutageDoesNotExceedOneMinusP) {
  // gamma_c = 35 and 38 dB: where the robust constraint binds (SPEC section
  // 1). psi is calibrated at the same gamma_c (200 trials, seed 304), the
  // outage measured on 300 other trials (seed 303). If the true outage were
  // 1 - p = 0.05, its estimate over 300 trials x 29 slots would have a
  // standard error of about sqrt(0.05 0.95 / 8700) ~ 0.0023 times the design
  // effect of the within-trial correlation; the test allows 3 measured SE.
  const double gamma = GetParam();
  const std::string text = "trials = 300\nseed = 303\npsi = \"calibrate_once\"\n"
                           "calibration_trials = 200\ncalibration_seed = 304\n"
                           "schemes = [\"maneuverable\", \"non_robust\"]\n[scenario]\n"
                           "snr_threshold_db = " + std::to_string(gamma) + "\n";
  Campaign c;
  std::string why;
  ASSERT_TRUE(ParseCampaign(text, "outage.toml", &c, &why)) << why;
  CampaignSummary s;
  ASSERT_EQ(RunCampaign(c, RunOptions{}, &s, &why), RunStatus::kOk) << why;
  ASSERT_TRUE(s.calibration && s.calibration->converged);
  const SummaryRow& robust = s.points[0].schemes[0].All();
  const SummaryRow& ablation = s.points[0].schemes[1].All();
  const double p = c.scenario.confidence_p;
  std::printf("  gamma_c %.0f dB: psi %.5g (%zu iterations, calibration coverage %.4f +- %.4f)\n",
              gamma, s.psi, s.calibration->iterations.size(), s.calibration->coverage,
              s.calibration->coverage_se);
  std::printf("    robust:     outage %.5f +- %.5f, coverage %.4f, infeasible slots %llu, "
              "SNR p05 %.2f dB, RMSE %.4f m\n",
              robust.outage, robust.outage_se, robust.coverage,
              static_cast<unsigned long long>(robust.infeasible_slots), robust.snr_p05_db,
              robust.rmse_pos_m);
  std::printf("    non-robust: outage %.5f +- %.5f, infeasible slots %llu, SNR p05 %.2f dB, "
              "RMSE %.4f m\n",
              ablation.outage, ablation.outage_se,
              static_cast<unsigned long long>(ablation.infeasible_slots), ablation.snr_p05_db,
              ablation.rmse_pos_m);
  // Active: with an inactive constraint both schemes solve the same problems
  // on the same draws and their statistics coincide exactly.
  EXPECT_NE(robust.mse_pos_m2, ablation.mse_pos_m2) << "the SNR constraint never binds";
  const double se = std::isfinite(robust.outage_se) ? robust.outage_se : 0.0;
  EXPECT_LE(robust.outage, (1.0 - p) + 3.0 * se);
}

INSTANTIATE_TEST_SUITE_P(ActiveThresholds, OutageTest, ::testing::Values(35.0, 38.0),
                         [](const ::testing::TestParamInfo<double>& i) {
                           return "gamma_c_" + std::to_string(static_cast<int>(i.param)) + "dB";
                         });

}  // namespace
}  // namespace bisac
