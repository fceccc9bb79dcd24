// psi calibration (SPEC section 3): the fixed point covers |dh| in a fraction
// p of the slots it is measured on, within Monte Carlo error; it also does so
// out of sample; the command line gives the same numbers. psi per sweep point
// (issue 12, SPEC section 3 "psi belongs to an operating point"): each
// point's psi is the fixed point of the map at that point's own scenario, and
// psi = "calibrate_once" runs exactly what a campaign given that psi runs.
#include "montecarlo/psi_calibration.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <utility>
#include <random>
#include <fstream>
#include <vector>

#include <fmt/format.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "bisac_process.h"
#include "core/episode.h"
#include "montecarlo/runner.h"
#include "montecarlo/statistics.h"
#include "montecarlo/summary_writer.h"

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

// --- psi per sweep point (issue 12) ---

// Two infeasibility policies x two gamma_c. At 25 dB the robust SNR
// constraint never binds on these episodes (checked below), at 38 dB it does
// (the approach from the start position, SPEC section 3).
constexpr const char* kPerPointCampaign = R"(trials = 1
seed = 21
psi = "calibrate"
calibration_trials = 100
schemes = ["maneuverable"]
[scenario]
num_slots = 12
[sweep]
infeasible_policy = ["least_violation", "nominal"]
snr_threshold_db = [25, 38]
)";

// Error budget of a fixed point: the calibration stops when its histogram
// quantile is within rel_tolerance (1 %) of psi, and that quantile is the
// order statistic to within half a bin (0.00025 decade, 0.058 %); the map is
// deterministic (common random numbers), so nothing else enters.
const double kFixedPointBound = 0.01 + (std::pow(10.0, 0.00025) - 1.0);

struct MapValue {
  double quantile = 0.0;     // exact p order statistic of |dh| / |M[n|n-1]|_F
  double coverage = 0.0;     // mean over trials of the covered share of slots
  bool all_feasible = true;  // no slot of any episode was infeasible
};

// One step of the section-3 map at scenario `s` (run with s.psi), computed
// apart from CalibratePsi: the same episodes (trials 0..n-1 of `seed`), the
// order statistic ceil(p n) of the sorted ratios (no histogram).
MapValue SectionThreeMap(const Scenario& s, std::uint64_t seed, std::uint64_t trials, double p) {
  const Episode episode(s, SchemeConfig{"maneuverable"});
  std::vector<double> ratios;
  MapValue out;
  RunningMean coverage;
  for (std::uint64_t t = 0; t < trials; ++t) {
    int covered = 0, slots = 0;
    for (const SlotRecord& r : episode.Run(seed, t)) {
      if (r.slot < 2) continue;
      ++slots;
      ratios.push_back(r.dh_norm / r.m_pred.norm());
      if (r.dh_norm <= r.eps) ++covered;
      out.all_feasible = out.all_feasible && r.feasible;
    }
    coverage.Add(static_cast<double>(covered) / slots);
  }
  std::sort(ratios.begin(), ratios.end());
  const auto k = static_cast<std::size_t>(std::ceil(p * static_cast<double>(ratios.size()))) - 1;
  out.quantile = ratios.at(k);
  out.coverage = coverage.Mean();
  return out;
}

TEST(CalibrationTest, EveryPointsPsiIsTheFixedPointAtItsOwnScenario) {
  Campaign c;
  std::string why;
  ASSERT_TRUE(ParseCampaign(kPerPointCampaign, "per_point.toml", &c, &why)) << why;
  PreparedCampaign pc;
  ASSERT_EQ(PrepareCampaign(c, RunOptions{}, nullptr, &pc, &why), RunStatus::kOk) << why;
  ASSERT_EQ(pc.points.size(), 4u);
  ASSERT_EQ(pc.summary.point_calibrations.size(), 4u);
  const double bound = kFixedPointBound;
  std::vector<double> psi;
  for (std::size_t i = 0; i < pc.points.size(); ++i) {
    const PsiCalibration& cal = pc.summary.point_calibrations[i];
    const Scenario& s = pc.points[i].scenario;
    SCOPED_TRACE(fmt::format("point {}: {}", i, fmt::join(pc.points[i].values, ", ")));
    ASSERT_TRUE(cal.converged);
    EXPECT_EQ(s.psi, cal.psi);
    EXPECT_EQ(cal.seed, c.CalibrationSeed());
    EXPECT_EQ(cal.trials, 100u);
    const MapValue m = SectionThreeMap(s, cal.seed, cal.trials, cal.p);
    std::cout << fmt::format("  {}: psi {:.6g} ({} iterations), map -> {:.6g}, coverage {:.4f}\n",
                             fmt::join(pc.points[i].values, ", "), cal.psi, cal.iterations.size(),
                             m.quantile, m.coverage);
    EXPECT_LT(std::abs(m.quantile - cal.psi), bound * cal.psi);
    // The coverage the calibration reports is that of its own slots at psi.
    EXPECT_NEAR(m.coverage, cal.coverage, 1e-12);
    psi.push_back(cal.psi);
  }
  // Points: 0 (least_violation, 25), 1 (least_violation, 38), 2 (nominal, 25),
  // 3 (nominal, 38). At 25 dB no slot is infeasible, so the policy never acts
  // and the two policies run the same episodes: the same psi, to the bit, and
  // the psi calibrate_once finds on the base (also 25 dB, same seed).
  Scenario at25 = pc.points[0].scenario;
  EXPECT_TRUE(SectionThreeMap(at25, c.CalibrationSeed(), 100, 0.95).all_feasible);
  EXPECT_EQ(psi[0], psi[2]);
  PsiCalibrationOptions o;
  o.trials = 100;
  o.seed = c.CalibrationSeed();
  PsiCalibration base;
  ASSERT_EQ(CalibratePsi(c.scenario, o, &base, &why), RunStatus::kOk) << why;
  EXPECT_EQ(psi[0], base.psi);
  // At 38 dB the constraint binds: the 25 dB psi is not a fixed point there
  // (the map moves it by more than the bound), and the point's own psi differs
  // from it; the policy then changes the trajectories, hence psi.
  Scenario at38 = pc.points[1].scenario;
  at38.psi = psi[0];
  const MapValue moved = SectionThreeMap(at38, c.CalibrationSeed(), 100, 0.95);
  EXPECT_FALSE(moved.all_feasible);
  EXPECT_GT(std::abs(moved.quantile - psi[0]), bound * psi[0]);
  EXPECT_GT(std::abs(psi[1] - psi[0]), bound * psi[0]);
  EXPECT_NE(psi[1], psi[3]);
}

// Where the robust constraint binds hard (40 dB, least_violation, 12 slots,
// 100 trials of seed 4) the plain iteration psi <- q(psi) falls into the
// 2-cycle 2.24e-7 <-> 3.83e-7 (coverage 0.99 / 0.75) and never converges;
// the search sees the oscillation grow, bisects the bracket, and ends at a
// psi inside it that is its own fixed point within the error budget above.
TEST(CalibrationTest, WhereThePlainIterationCyclesTheBracketConverges) {
  Scenario s;
  s.num_slots = 12;
  s.snr_threshold_db = 40.0;
  s.infeasible_policy = InfeasiblePolicy::kLeastViolation;
  PsiCalibrationOptions o;
  o.trials = 100;
  o.seed = 4;
  PsiCalibration c;
  std::string why;
  ASSERT_EQ(CalibratePsi(s, o, &c, &why), RunStatus::kOk) << why;
  for (const PsiIteration& it : c.iterations) {
    std::cout << "    psi_in " << it.psi_in << " -> quantile " << it.quantile << "\n";
  }
  ASSERT_TRUE(c.converged);
  // The plain iteration (each psi_in the previous quantile) until g = q - psi
  // has changed sign twice in a row without shrinking; the result lies in
  // the bracket of the last two plain iterates.
  std::size_t cycle = 0;
  auto g = [&](std::size_t k) { return c.iterations[k].quantile - c.iterations[k].psi_in; };
  for (std::size_t k = 2; k < c.iterations.size() && cycle == 0; ++k) {
    if ((g(k) > 0) != (g(k - 1) > 0) && (g(k - 1) > 0) != (g(k - 2) > 0) &&
        std::abs(g(k)) >= std::abs(g(k - 2))) {
      cycle = k;
    }
  }
  ASSERT_GT(cycle, 0u) << "no growing oscillation: the plain iteration alone converged here";
  for (std::size_t k = 1; k <= cycle; ++k) {
    EXPECT_EQ(c.iterations[k].psi_in, c.iterations[k - 1].quantile) << k;
  }
  const double a = c.iterations[cycle - 1].psi_in, b = c.iterations[cycle].psi_in;
  EXPECT_GT(c.psi, std::min(a, b));
  EXPECT_LT(c.psi, std::max(a, b));
  s.psi = c.psi;
  const MapValue m = SectionThreeMap(s, o.seed, o.trials, o.p);
  EXPECT_LT(std::abs(m.quantile - c.psi), kFixedPointBound * c.psi);
  EXPECT_NEAR(m.coverage, c.coverage, 1e-12);
}

// psi = "calibrate_once" runs what a campaign given the base calibration's
// psi runs: the same summary.csv to the byte (the psi_used column included).
// The reference psi comes from CalibratePsi on the base scenario with the
// campaign's calibration seed and trials, not from the campaign machinery.
TEST(CalibrationTest, CalibrateOnceRunsTheGivenPsiCampaign) {
  const std::string body = R"(trials = 64
seed = 4
calibration_trials = 60
schemes = ["maneuverable", "static"]
[scenario]
num_slots = 8
[sweep]
snr_threshold_db = [25, 38]
)";
  Campaign once, given, per_point;
  std::string why;
  ASSERT_TRUE(ParseCampaign("psi = \"calibrate_once\"\n" + body, "once.toml", &once, &why)) << why;
  PsiCalibrationOptions o;
  o.trials = 60;
  o.seed = 5;  // seed + 1
  PsiCalibration ref;
  ASSERT_EQ(CalibratePsi(once.scenario, o, &ref, &why), RunStatus::kOk) << why;
  ASSERT_TRUE(ParseCampaign(fmt::format("psi = {:.17g}\n", ref.psi) + body, "given.toml", &given,
                            &why))
      << why;
  ASSERT_TRUE(ParseCampaign("psi = \"calibrate\"\n" + body, "per_point.toml", &per_point, &why))
      << why;
  CampaignSummary a, b, p;
  ASSERT_EQ(RunCampaign(once, RunOptions{}, &a, &why), RunStatus::kOk) << why;
  ASSERT_EQ(RunCampaign(given, RunOptions{}, &b, &why), RunStatus::kOk) << why;
  ASSERT_EQ(RunCampaign(per_point, RunOptions{}, &p, &why), RunStatus::kOk) << why;
  EXPECT_EQ(a.psi, ref.psi);
  EXPECT_EQ(SummaryCsv(a), SummaryCsv(b));
  EXPECT_EQ(PerTrialCsv(a), PerTrialCsv(b));
  // Per point, the 25 dB point gets the same psi (same seed and trials, the
  // base is that point) and the 38 dB point its own: its rows differ.
  EXPECT_EQ(p.points[0].scenario.psi, ref.psi);
  EXPECT_NE(p.points[1].scenario.psi, ref.psi);
  EXPECT_NE(SummaryCsv(p), SummaryCsv(a));
}


// --- coverage with stated confidence (SPEC section 3) ---

// SmallestConfidentPsi against a brute force: random per-trial ratios (trials
// of unequal length, ties included); for every distinct ratio in ascending
// order the brute force counts each trial's covered fraction, takes the
// sample mean and the sample standard deviation / sqrt(T) by the two-pass
// formula, and stops at the first ratio whose mean - z se >= p. Asserted:
// the same ratio (up to the function's 1e-12 relative nudge), its bound to
// 1e-12, the bound >= p, and the next-smaller ratio's bound < p (smallest).
TEST(ConfidentPsiTest, MatchesABruteForceOverTheSortedRatios) {
  std::mt19937_64 gen(2512);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int nontrivial = 0;
  for (int round = 0; round < 40; ++round) {
    const int trials = 2 + static_cast<int>(60 * unit(gen));
    std::vector<std::vector<double>> ratios(trials);
    for (auto& t : ratios) {
      const int n = 1 + static_cast<int>(12 * unit(gen));
      const double scale = 0.5 + unit(gen);  // trials differ: clustering
      for (int k = 0; k < n; ++k) t.push_back(std::round(100 * scale * -std::log(unit(gen))) / 100);
    }
    const double p = 0.5 + 0.45 * unit(gen), z = 2.5 * unit(gen);
    auto bound = [&](double psi) {
      std::vector<double> f;
      for (const auto& t : ratios) {
        f.push_back(static_cast<double>(std::count_if(t.begin(), t.end(), [&](double r) { return r <= psi; })) /
                    static_cast<double>(t.size()));
      }
      double mean = 0.0, ss = 0.0;
      for (double x : f) mean += x / f.size();
      for (double x : f) ss += (x - mean) * (x - mean);
      return mean - z * std::sqrt(ss / (f.size() - 1.0) / f.size());
    };
    std::vector<double> all;
    for (const auto& t : ratios) all.insert(all.end(), t.begin(), t.end());
    std::sort(all.begin(), all.end());
    all.erase(std::unique(all.begin(), all.end()), all.end());
    std::size_t k = 0;
    while (bound(all[k]) < p) ++k;
    double got_bound = 0.0;
    const double got = SmallestConfidentPsi(ratios, p, z, &got_bound);
    SCOPED_TRACE(fmt::format("round {}: {} trials, p {:.3f}, z {:.3f}", round, trials, p, z));
    EXPECT_NEAR(got, all[k] * (1 + 1e-12), 1e-15 * all[k]);
    EXPECT_NEAR(got_bound, bound(all[k]), 1e-12);
    EXPECT_GE(got_bound, p);
    if (k > 0) {
      EXPECT_LT(bound(all[k - 1]), p);
      ++nontrivial;
    }
    double se = 0.0;
    EXPECT_NEAR(TrialCoverage(ratios, got, &se) - z * se, got_bound, 1e-12);
  }
  EXPECT_GT(nontrivial, 30);  // not only the smallest ratio
}

// The confidence rule on the calibration itself (default scenario, 25 dB,
// 300 trials of seed 102): its psi is above the point estimate's, its own
// slots' bound c_hat - z se at that psi reaches p (to the convergence gap of
// 0.1 z se), meta-style JSON records c, z and the bound and reads back.
TEST(ConfidentPsiTest, CalibrationMeetsItsBoundAndRecordsIt) {
  Scenario s;
  PsiCalibrationOptions o;
  o.trials = 300;
  o.seed = 102;
  PsiCalibration point, conf;
  std::string why;
  ASSERT_EQ(CalibratePsi(s, o, &point, &why), RunStatus::kOk) << why;
  o.confidence = 0.95;
  ASSERT_EQ(CalibratePsi(s, o, &conf, &why), RunStatus::kOk) << why;
  ASSERT_TRUE(conf.converged);
  const double z = NormalQuantile(0.95);
  EXPECT_GT(conf.psi, point.psi);
  EXPECT_EQ(conf.z, z);
  EXPECT_GE(conf.coverage_lower_bound, 0.95 - kConfidenceGapFraction * z * conf.coverage_se);
  // The bound counts r <= psi, the coverage |dh| <= psi |M|_F: a slot at the
  // boundary may round either way (one slot of 300 x 29 = 1.1e-4).
  EXPECT_NEAR(conf.coverage_lower_bound, conf.coverage - z * conf.coverage_se, 1.01 / conf.slots);
  const nlohmann::json j = conf.ToJson();
  EXPECT_EQ(j.at("confidence").get<double>(), 0.95);
  EXPECT_FALSE(point.ToJson().contains("confidence"));  // the point estimate's record is unchanged
  PsiCalibration back;
  ASSERT_TRUE(PsiCalibration::FromJson(j, &back, &why)) << why;
  EXPECT_EQ(back.ToJson(), j);
}

// psi_confidence is refused where nothing is calibrated (exit 2, saying why),
// and --confidence outside (0, 1) is a usage error.
TEST(ConfidentPsiTest, RefusedWithAGivenPsiOrPerSlot) {
  ScratchDir dir("psi_confidence_bad");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"trials = 2\npsi = 3e-7\npsi_confidence = 0.95\n", "a given psi is not calibrated"},
      {"trials = 2\npsi_confidence = 0.95\n", "a given psi is not calibrated"},
      {"trials = 2\npsi = \"calibrate\"\npsi_confidence = 1.5\n", "must be a number in (0, 1)"},
      {"trials = 2\npsi_confidence = 0.95\n[scenario]\nchannel_error_bound = \"per_slot\"\n",
       "uses no psi"}};
  for (const auto& [text, message] : cases) {
    const std::string path = dir / "c.toml";
    std::ofstream(path) << text;
    const auto r = RunBisac({"run", path, "--quiet", "--out", dir / "out"}, dir.path());
    EXPECT_EQ(r.status, 2) << text << r.err;
    EXPECT_NE(r.err.find("psi_confidence"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  }
  const auto r = RunBisac({"calibrate-psi", "--quiet", "--trials", "2", "--confidence", "1"}, dir.path());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("confidence"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace bisac
