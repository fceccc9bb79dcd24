// psi calibration (SPEC section 3): the fixed point covers |dh| in a fraction
// p of the slots it is measured on, within Monte Carlo error; it also does so
// out of sample; the command line gives the same numbers.
#include "montecarlo/psi_calibration.h"

#include <cmath>
#include <iostream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "bisac_process.h"
#include "core/episode.h"
#include "montecarlo/statistics.h"

namespace bisac {
namespace {

using bisac::testing::ReadText;
using bisac::testing::RunBisac;
using bisac::testing::ScratchDir;

// 200 trials x 29 slots: the clustered standard error of the coverage is
// about 0.003, so p +- 3 SE is 0.95 +- 0.008 -- tight enough to catch a wrong
// quantile (near the fixed point the coverage moves by about 0.003 per 1 % of
// psi: psi 3.0e-7 covers 0.917, 3.36e-7 covers 0.950, so a psi off by 10 %
// misses by about 10 SE), and the whole calibration takes about a second.
constexpr std::uint64_t kTrials = 200;

PsiCalibration Calibrate(std::uint64_t seed) {
  Scenario s;  // the default scenario (gamma_c = 25 dB)
  PsiCalibrationOptions o;
  o.trials = kTrials;
  o.seed = seed;
  o.p = 0.95;
  PsiCalibration c;
  std::string why;
  EXPECT_EQ(CalibratePsi(s, o, &c, &why), RunStatus::kOk) << why;
  return c;
}

TEST(CalibrationTest, CalibratedPsiCoversPWithinThreeStandardErrors) {
  const PsiCalibration c = Calibrate(1);
  std::cout << "  psi = " << c.psi << " after " << c.iterations.size()
            << " iteration(s); coverage " << c.coverage << " +- " << c.coverage_se << " ("
            << c.trials << " trials x " << c.slots / c.trials << " slots)\n";
  for (const PsiIteration& it : c.iterations) {
    std::cout << "    psi_in " << it.psi_in << " -> quantile " << it.quantile << ", coverage "
              << it.coverage << " +- " << it.coverage_se << "\n";
  }
  ASSERT_TRUE(c.converged);
  EXPECT_GT(c.psi, 0.0);
  // The coverage of the reported psi on its own closed-loop slots. Its
  // standard error is clustered by trial (slots within a trial correlate).
  ASSERT_GT(c.coverage_se, 0.0);
  EXPECT_LE(std::abs(c.coverage - c.p), 3.0 * c.coverage_se);
  // The fixed point: the last quantile moved psi by less than 1 %, and each
  // iteration started from the previous quantile.
  EXPECT_LT(std::abs(c.iterations.back().quantile - c.psi), 0.01 * c.psi);
  for (std::size_t k = 1; k < c.iterations.size(); ++k) {
    EXPECT_EQ(c.iterations[k].psi_in, c.iterations[k - 1].quantile);
  }
}

TEST(CalibrationTest, CalibratedPsiCoversPOutOfSample) {
  const PsiCalibration c = Calibrate(1);
  ASSERT_TRUE(c.converged);
  // Fresh trials (seed 2) with the calibrated psi. The deviation of their
  // coverage from p has two independent parts: the sampling error of the
  // calibration's quantile (about c.coverage_se in coverage terms) and the
  // sampling error of the new estimate (se2): 3 sqrt(se1^2 + se2^2).
  Scenario s;
  s.psi = c.psi;
  const SchemeConfig m{"maneuverable"};
  const Episode episode(s, m);
  RunningMean coverage;
  for (std::uint64_t t = 0; t < kTrials; ++t) {
    int covered = 0, slots = 0;
    for (const SlotRecord& r : episode.Run(2, t)) {
      if (r.slot < 2) continue;
      ++slots;
      if (r.dh_norm <= r.eps) ++covered;
    }
    coverage.Add(static_cast<double>(covered) / slots);
  }
  const double se = std::hypot(c.coverage_se, coverage.StandardError());
  std::cout << "  out of sample (seed 2): coverage " << coverage.Mean() << " +- "
            << coverage.StandardError() << "\n";
  EXPECT_LE(std::abs(coverage.Mean() - 0.95), 3.0 * se);
}

TEST(CalibrationTest, CommandLineMatchesAndDoesNotDependOnThreads) {
  ScratchDir dir("calibrate");
  nlohmann::json out[2];
  for (int k = 0; k < 2; ++k) {
    const std::string json = dir / ("cal" + std::to_string(k) + ".json");
    const auto r = RunBisac({"calibrate-psi", "--trials", "40", "--seed", "3", "--threads",
                             k == 0 ? "1" : "2", "--quiet", "--json", json},
                            dir.path());
    ASSERT_EQ(r.status, 0) << r.err;
    out[k] = nlohmann::json::parse(ReadText(json));
  }
  EXPECT_EQ(out[0]["psi"], out[1]["psi"]);
  EXPECT_EQ(out[0]["coverage"], out[1]["coverage"]);
  Scenario s;
  PsiCalibrationOptions o;
  o.trials = 40;
  o.seed = 3;
  PsiCalibration c;
  ASSERT_EQ(CalibratePsi(s, o, &c), RunStatus::kOk);
  EXPECT_EQ(out[0]["psi"].get<double>(), c.psi);
  EXPECT_EQ(out[0]["iterations"].size(), c.iterations.size());
}

TEST(CalibrationTest, BadArgumentsAreUsageErrors) {
  ScratchDir dir("calibrate_bad");
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"--p", "1.5"}, {"--trials", "0"}, {"--trials", "-5"},
        {"--seed", "-1"}, {"--threads", "0"},
        {"--gamma-c-db", "loud"}}) {
    std::vector<std::string> full = {"calibrate-psi", "--quiet"};
    full.insert(full.end(), args.begin(), args.end());
    const auto r = RunBisac(full, dir.path());
    EXPECT_EQ(r.status, 2) << args[0] << ": " << r.err;
    EXPECT_NE(r.err.find(args[0].substr(2)), std::string::npos) << r.err;
  }
  Scenario per_slot;
  per_slot.channel_error_bound = ChannelErrorBound::kPerSlot;
  PsiCalibration c;
  std::string why;
  EXPECT_EQ(CalibratePsi(per_slot, PsiCalibrationOptions{}, &c, &why), RunStatus::kInvalid);
  EXPECT_NE(why.find("per_slot"), std::string::npos);
}

}  // namespace
}  // namespace bisac
