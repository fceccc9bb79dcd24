// The robust guarantee where no robust operating point exists (issue 12;
// SPEC section 5, "Infeasibility policy"): at gamma_c = 40 dB the default
// infeasibility policy keeps tracking in closed loop, and least_violation
// (the letter's implicit choice) loses it.
//
// Why 40 dB: the robust SNR needs |h_hat| >= eps + sqrt(gamma_c sigma_c^2 /
// Pt) = eps + 3.16e-6 and the largest |h_hat| (UAV-1 at the zenith of u_hat)
// is 4.49e-6, so eps <= 1.33e-6; with a healthy filter |M[n|n-1]|_F is about
// 4 and the calibrated psi about 3.4e-7, so eps ~ 1.4e-6: almost every slot is
// out of reach and the policy decides what is flown.
//
// Setting: the default scenario at 40 dB, maneuverable scheme; psi
// calibrated at 40 dB under relaxed_threshold, the default (SPEC section 3;
// 200 trials, seed 41: 3.37e-7), then 300 trials scored out of sample (seed 40) with that
// psi under each policy, so both fly the same channel-error bound. (Under
// least_violation the fixed-point search itself finds another psi, 2.74e-7
// at this seed, where eps ~ 1.1e-6 fits under the zenith and the constraint
// is met in 96.6 % of the slots; there least_violation tracks too. The
// comparison here is at the bound the default's calibration gives.)
//
// Error budget (the assertions, with what they would cost a healthy tracker):
//  * diverged_trials (montecarlo/summary_writer: a trial whose error at some
//    slot exceeds 10 sqrt(pcrb_pos_m2)) == 0. While the filter tracks, the
//    error is close to N(0, C) with tr C = MSE; measured (1000 trials, seed
//    3) MSE = 1.35 pcrb at 40 dB with the default policy. Even with all of C
//    on one axis and MSE = 2 pcrb, a slot exceeds the threshold with
//    probability P(chi2_1 > 50) = 1.5e-12: over 300 x 29 slots, 1.3e-8
//    expected false alarms. One diverged trial is a real loss of track.
//  * MSE <= 2 pcrb_known_start_pos_m2 (the bound for an ensemble whose start
//    is known, as here): measured 1.35 with a standard error of about 0.03
//    at 300 trials, so the margin is > 15 standard errors.
//  * outage <= (1 - p) + (share of slots flagged infeasible) + 3 SE, the
//    target of issue 12 (on a feasible slot with |dh| <= eps the closed form
//    guarantees gamma >= gamma_c).
//  * coverage P(|dh| <= eps) >= p - 3 SE with the calibrated psi.
// least_violation on the same draws (measured: 846 of 1000 trials diverged,
// RMSE 44.5 m at seed 11) must break the first two by far: at least 100 of
// 300 trials diverged and MSE > 100 pcrb, so the assertions above can fail.
#include <cstdio>
#include <string>

#include <fmt/format.h>

#include <gtest/gtest.h>

#include "core/scenario.h"
#include "montecarlo/campaign.h"
#include "montecarlo/psi_calibration.h"
#include "montecarlo/runner.h"
#include "montecarlo/scheme_statistics.h"

namespace bisac {
namespace {

constexpr double kGammaDb = 40.0;
constexpr int kTrials = 300;
constexpr int kNumSlotsScored = 29;  // slots 2..30 of the default scenario

// The maneuverable scheme's `all` row at 40 dB under `policy`, psi
// calibrated at 40 dB under relaxed_threshold (so that the test of the
// default fails if the default becomes least_violation).
SummaryRow RunAt40dB(InfeasiblePolicy policy) {
  Scenario s;
  s.snr_threshold_db = kGammaDb;
  s.infeasible_policy = InfeasiblePolicy::kRelaxedThreshold;
  PsiCalibrationOptions copt;
  copt.trials = 200;
  copt.seed = 41;
  PsiCalibration cal;
  std::string why;
  EXPECT_EQ(CalibratePsi(s, copt, &cal, &why), RunStatus::kOk) << why;
  s.infeasible_policy = policy;
  const std::string text = "trials = " + std::to_string(kTrials) +
                           "\nseed = 40\nschemes = [\"maneuverable\"]\n"
                           "[scenario]\nsnr_threshold_db = 40\npsi = " +
                           fmt::format("{:.17g}", cal.psi) + "\ninfeasible_policy = \"" +
                           std::string(ToString(policy)) + "\"\n";
  Campaign c;
  EXPECT_TRUE(ParseCampaign(text, "robust_guarantee.toml", &c, &why)) << why;
  CampaignSummary sum;
  EXPECT_EQ(RunCampaign(c, RunOptions{}, &sum, &why), RunStatus::kOk) << why;
  const SummaryRow row = sum.points.at(0).schemes.at(0).All();
  std::printf("  %s at %.0f dB: psi %.5g (relaxed_threshold's: %zu iterations, converged %d), RMSE %.4f m, "
              "MSE/PCRB %.3f, diverged %llu of %d, outage %.4f +- %.4f, coverage %.4f +- "
              "%.4f, infeasible %.1f %%\n",
              std::string(ToString(policy)).c_str(), kGammaDb, cal.psi, cal.iterations.size(),
              cal.converged ? 1 : 0, row.rmse_pos_m,
              row.mse_pos_m2 / row.pcrb_known_start_pos_m2,
              static_cast<unsigned long long>(row.diverged_trials), kTrials, row.outage,
              row.outage_se, row.coverage, row.coverage_se,
              100.0 * static_cast<double>(row.infeasible_slots) / (kTrials * kNumSlotsScored));
  return row;
}

TEST(RobustGuarantee, DefaultPolicyKeepsTrackWhereNoRobustPointExists) {
  const Scenario defaults;
  const SummaryRow row = RunAt40dB(defaults.infeasible_policy);
  const double p = defaults.confidence_p;
  EXPECT_EQ(row.diverged_trials, 0u);
  EXPECT_LE(row.mse_pos_m2, 2.0 * row.pcrb_known_start_pos_m2);
  const double infeasible_share =
      static_cast<double>(row.infeasible_slots) / (kTrials * kNumSlotsScored);
  EXPECT_LE(row.outage, (1.0 - p) + infeasible_share + 3.0 * row.outage_se);
  EXPECT_GE(row.coverage, p - 3.0 * row.coverage_se);
}

TEST(RobustGuarantee, LeastViolationLosesTrackThere) {
  const SummaryRow row = RunAt40dB(InfeasiblePolicy::kLeastViolation);
  EXPECT_GE(row.diverged_trials, 100u);
  EXPECT_GT(row.mse_pos_m2, 100.0 * row.pcrb_known_start_pos_m2);
}

}  // namespace
}  // namespace bisac
