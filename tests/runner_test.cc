// The Monte Carlo runner: bit-identical summaries for any thread count and
// across reruns, the layout of the files it writes, common random numbers
// across schemes.
#include "montecarlo/runner.h"

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "bisac_process.h"
#include "montecarlo/summary_writer.h"
#include "montecarlo/trial_blocks.h"

namespace bisac {
namespace {

using bisac::testing::DropColumn;
using bisac::testing::Lines;
using bisac::testing::ReadText;
using bisac::testing::RunBisac;
using bisac::testing::ScratchDir;
using bisac::testing::Split;
using bisac::testing::WriteText;

// 130 trials: two full blocks of 64 and a partial one, so the block fold is
// exercised; short episodes keep it fast.
const char* kSmall = R"(name = "small"
trials = 130
seed = 3
psi = 3.5e-7
schemes = ["static", "semi_dynamic_f1", "semi_dynamic_f2", "maneuverable", "non_robust"]
[scenario]
num_slots = 8
[sweep]
snr_threshold_db = ["off", 35]
)";

TEST(RunnerTest, SummaryIsByteIdenticalForOneAndTwoThreadsAndReruns) {
  ScratchDir dir("runner");
  const std::string file = dir / "small.toml";
  WriteText(file, kSmall);
  std::vector<std::string> summaries, trajectories;
  for (const auto& [threads, out] : std::vector<std::pair<std::string, std::string>>{
           {"1", dir / "t1"}, {"2", dir / "t2"}, {"2", dir / "t2b"}}) {
    const auto r = RunBisac({"run", file, "--out", out, "--threads", threads, "--quiet"}, dir.path());
    ASSERT_EQ(r.status, 0) << r.err;
    summaries.push_back(ReadText(out + "/summary.csv"));
    trajectories.push_back(ReadText(out + "/trajectories.csv"));
    const nlohmann::json meta = nlohmann::json::parse(ReadText(out + "/meta.json"));
    EXPECT_EQ(meta["threads"], std::stoi(threads));
    EXPECT_EQ(meta["block_size_trials"], kTrialBlockSize);
    EXPECT_EQ(meta["trials"], 130);
    EXPECT_EQ(meta["psi_used"], 3.5e-7);
    EXPECT_TRUE(meta.contains("git_commit"));
    EXPECT_EQ(meta["versions"]["eigen"].get<std::string>().substr(0, 2), "3.");
    EXPECT_TRUE(std::filesystem::exists(out + "/timing.csv"));
  }
  ASSERT_FALSE(summaries[0].empty());
  EXPECT_EQ(summaries[0], summaries[1]) << "1 vs 2 threads";
  EXPECT_EQ(summaries[1], summaries[2]) << "rerun";
  // trajectories.csv is deterministic except for its wall-time column.
  EXPECT_EQ(DropColumn(trajectories[0], "solve_us"), DropColumn(trajectories[1], "solve_us"));
  EXPECT_EQ(DropColumn(trajectories[1], "solve_us"), DropColumn(trajectories[2], "solve_us"));
}

// `--progress-every S` prints whole progress lines into a stderr that is not a
// terminal (a job log); without it such a stderr gets none. Neither changes
// the summary.
TEST(RunnerTest, ProgressEveryWritesLogLinesAndLeavesTheSummaryAlone) {
  ScratchDir dir("runner_progress");
  const std::string file = dir / "small.toml";
  WriteText(file, kSmall);
  const auto quiet = RunBisac({"run", file, "--out", dir / "quiet", "--quiet"}, dir.path());
  ASSERT_EQ(quiet.status, 0) << quiet.err;
  const auto count_progress = [](const std::string& err) {
    int n = 0;
    for (const std::string& line : Lines(err)) {
      if (line.rfind("progress: ", 0) != 0) continue;
      ++n;
      EXPECT_NE(line.find(" trials/s; overall "), std::string::npos) << line;
      EXPECT_NE(line.find(", ETA "), std::string::npos) << line;
    }
    return n;
  };
  const auto plain = RunBisac({"run", file, "--out", dir / "plain"}, dir.path());
  ASSERT_EQ(plain.status, 0) << plain.err;
  EXPECT_EQ(count_progress(plain.err), 0) << plain.err;
  EXPECT_EQ(plain.err.find('\r'), std::string::npos);

  const auto logged = RunBisac({"run", file, "--out", dir / "logged", "--progress-every", "0.001"}, dir.path());
  ASSERT_EQ(logged.status, 0) << logged.err;
  EXPECT_GE(count_progress(logged.err), 2) << logged.err;
  EXPECT_EQ(logged.err.find('\r'), std::string::npos) << "log form: no carriage returns";
  EXPECT_EQ(ReadText(dir / "logged/summary.csv"), ReadText(dir / "quiet/summary.csv"));

  const auto shard = RunBisac({"run", file, "--out", dir / "shard", "--shard", "0/2", "--progress-every", "0.001"},
                              dir.path());
  ASSERT_EQ(shard.status, 0) << shard.err;
  EXPECT_GE(count_progress(shard.err), 1) << shard.err;

  const auto silenced =
      RunBisac({"run", file, "--out", dir / "silenced", "--quiet", "--progress-every", "0.001"}, dir.path());
  ASSERT_EQ(silenced.status, 0) << silenced.err;
  EXPECT_EQ(count_progress(silenced.err), 0) << "--quiet wins";
}

TEST(RunnerTest, InProcessRunsAgreeForOneAndThreeThreads) {
  Campaign c;
  std::string why;
  ASSERT_TRUE(ParseCampaign(kSmall, "small.toml", &c, &why)) << why;
  c.trials = 70;
  CampaignSummary a, b;
  RunOptions o;
  o.threads = 1;
  ASSERT_EQ(RunCampaign(c, o, &a, &why), RunStatus::kOk) << why;
  o.threads = 3;
  ASSERT_EQ(RunCampaign(c, o, &b, &why), RunStatus::kOk) << why;
  EXPECT_EQ(SummaryCsv(a), SummaryCsv(b));
}

TEST(RunnerTest, SummaryLayout) {
  Campaign c;
  std::string why;
  ASSERT_TRUE(ParseCampaign(kSmall, "small.toml", &c, &why)) << why;
  c.trials = 5;
  c.per_trial = true;
  CampaignSummary s;
  ASSERT_EQ(RunCampaign(c, RunOptions{}, &s, &why), RunStatus::kOk) << why;
  const std::vector<std::string> lines = Lines(SummaryCsv(s));
  const std::vector<std::string> header = Split(lines[0]);
  EXPECT_EQ(header[0], "scheme");
  EXPECT_EQ(header[1], "fixed");
  EXPECT_EQ(header[2], "snr_threshold_db");
  EXPECT_EQ(header[3], "slot");
  for (const char* col : {"rmse_pos_m", "rmse_pos_lo_m", "rmse_pos_hi_m", "rmse_vel_mps",
                          "pcrb_pos_m2", "crb_pred_m2", "crb_true_m2", "nees_mean", "nees_lo",
                          "nees_hi", "snr_mean_db", "snr_p05_db", "outage", "coverage",
                          "sca_iters_mean", "infeasible_slots", "diverged_trials"}) {
    EXPECT_NE(std::find(header.begin(), header.end(), col), header.end()) << col;
  }
  EXPECT_EQ(std::find(header.begin(), header.end(), "solve_us_mean"), header.end())
      << "timing belongs in timing.csv";
  // points x schemes x (N slots + all)
  ASSERT_EQ(lines.size(), 1u + 2 * 5 * (8 + 1));
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string> cells = Split(lines[i]);
    ASSERT_EQ(cells.size(), header.size()) << lines[i];
    const std::size_t slot_index = (i - 1) % 9;
    EXPECT_EQ(cells[3], slot_index == 8 ? "all" : std::to_string(slot_index + 1));
  }
  EXPECT_EQ(Split(lines[1])[0], "static");
  EXPECT_EQ(Split(lines[1])[1], "none");
  EXPECT_EQ(Split(lines[1])[2], "off");
  EXPECT_EQ(Split(lines[1 + 9])[0], "semi_dynamic_f1");
  EXPECT_EQ(Split(lines[1 + 9])[1], "f1");
  EXPECT_EQ(Split(lines[1 + 45])[2], "35");
  // Outage is NaN without a threshold and a number with one.
  const SchemeSummary* off = s.Find({"off"}, "maneuverable");
  const SchemeSummary* on = s.Find({"35"}, "maneuverable");
  ASSERT_NE(off, nullptr);
  ASSERT_NE(on, nullptr);
  EXPECT_TRUE(std::isnan(off->All().outage));
  EXPECT_FALSE(std::isnan(on->All().outage));
  // Trajectories: trial 0 of every scheme x point, every slot.
  EXPECT_EQ(Lines(TrajectoriesCsv(s)).size(), 1u + 2 * 5 * 8);
  EXPECT_EQ(Lines(PerTrialCsv(s)).size(), 1u + 2 * 5 * 5);
  EXPECT_EQ(Lines(TimingCsv(s)).size(), 1u + 2 * 5 * 8);  // slots 2..8 and all
}

TEST(RunnerTest, SchemesShareTheTruthOfATrial) {
  Campaign c;
  std::string why;
  ASSERT_TRUE(ParseCampaign(kSmall, "small.toml", &c, &why)) << why;
  c.trials = 20;
  CampaignSummary s;
  ASSERT_EQ(RunCampaign(c, RunOptions{}, &s, &why), RunStatus::kOk) << why;
  for (const PointSummary& p : s.points) {
    for (const SchemeSummary& sc : p.schemes) {
      ASSERT_EQ(sc.trace.size(), 8u);
      for (int n = 0; n < 8; ++n) {
        EXPECT_EQ(sc.trace[n].x_true, p.schemes[0].trace[n].x_true) << sc.scheme.Label();
      }
    }
  }
  // Without an SNR threshold eps enters nothing but the coverage, so the
  // non-robust ablation is the maneuverable scheme draw for draw.
  const SchemeSummary* m = s.Find({"off"}, "maneuverable");
  const SchemeSummary* nr = s.Find({"off"}, "non_robust");
  for (std::size_t i = 0; i < m->rows.size(); ++i) {
    EXPECT_EQ(m->rows[i].mse_pos_m2, nr->rows[i].mse_pos_m2);
    if (m->rows[i].slot != 1) {  // slot 1 has no NEES (NaN)
      EXPECT_EQ(m->rows[i].nees_mean, nr->rows[i].nees_mean) << i;
    }
  }
}

TEST(RunnerTest, CalibratesPsiOnceFirstWhenAsked) {
  Campaign c;
  std::string why;
  ASSERT_TRUE(ParseCampaign("trials = 4\npsi = \"calibrate_once\"\ncalibration_trials = 20\n"
                            "schemes = [\"maneuverable\"]\n[scenario]\nnum_slots = 6\n",
                            "cal.toml", &c, &why))
      << why;
  CampaignSummary s;
  ASSERT_EQ(RunCampaign(c, RunOptions{}, &s, &why), RunStatus::kOk) << why;
  ASSERT_TRUE(s.calibration.has_value());
  EXPECT_TRUE(s.point_calibrations.empty());
  EXPECT_EQ(s.psi, s.calibration->psi);
  EXPECT_EQ(s.points[0].scenario.psi, s.calibration->psi);
  EXPECT_EQ(s.calibration->seed, c.seed + 1);  // scored out of sample
  EXPECT_EQ(s.calibration->trials, 20u);
  const nlohmann::json meta = MetaJson(s);
  EXPECT_EQ(meta["psi_source"], "calibrated");
  EXPECT_EQ(meta["calibration"]["psi"], s.psi);
  EXPECT_EQ(meta["points"][0]["psi"], s.psi);
  EXPECT_TRUE(meta["points"][0]["calibration"].is_null());
}

// psi = "calibrate" (issue 12): one calibration per point, with the same
// seed and trials as "calibrate_once"; a campaign of one point (the base
// scenario) therefore gets the "calibrate_once" psi to the bit.
TEST(RunnerTest, CalibratesPsiAtEveryPointWhenAsked) {
  const std::string text =
      "trials = 4\npsi = \"calibrate\"\ncalibration_trials = 20\nschemes = [\"maneuverable\"]\n"
      "[scenario]\nnum_slots = 6\n";
  Campaign per_point, once;
  std::string why;
  ASSERT_TRUE(ParseCampaign(text, "cal.toml", &per_point, &why)) << why;
  ASSERT_TRUE(ParseCampaign(std::string(text).replace(text.find("\"calibrate\""), 11,
                                                      "\"calibrate_once\""),
                            "cal.toml", &once, &why))
      << why;
  CampaignSummary s, o;
  ASSERT_EQ(RunCampaign(per_point, RunOptions{}, &s, &why), RunStatus::kOk) << why;
  ASSERT_EQ(RunCampaign(once, RunOptions{}, &o, &why), RunStatus::kOk) << why;
  EXPECT_FALSE(s.calibration.has_value());
  ASSERT_EQ(s.point_calibrations.size(), 1u);
  EXPECT_EQ(s.point_calibrations[0].seed, per_point.seed + 1);
  EXPECT_EQ(s.points[0].scenario.psi, s.point_calibrations[0].psi);
  EXPECT_EQ(s.points[0].scenario.psi, o.calibration->psi);
  EXPECT_EQ(s.psi, o.psi);  // one point: its psi is the campaign's
  const nlohmann::json meta = MetaJson(s);
  EXPECT_EQ(meta["psi_source"], "calibrated");
  EXPECT_TRUE(meta["calibration"].is_null());
  EXPECT_EQ(meta["points"][0]["psi"], s.psi);
  EXPECT_EQ(meta["points"][0]["calibration"]["psi"], s.psi);
  EXPECT_EQ(meta["points"][0]["calibration"]["iterations"].size(),
            s.point_calibrations[0].iterations.size());
  // summary.csv: the psi_used column, last, the same on every row.
  const std::vector<std::string> lines = bisac::testing::Lines(SummaryCsv(s));
  ASSERT_GE(lines.size(), 2u);
  EXPECT_EQ(lines[0].substr(lines[0].rfind(',') + 1), "psi_used");
  for (std::size_t i = 1; i < lines.size(); ++i) {
    EXPECT_EQ(std::stod(lines[i].substr(lines[i].rfind(',') + 1)), s.psi) << lines[i];
  }
}

TEST(RunnerTest, InvalidOptionsAreRejected) {
  Campaign c;
  CampaignSummary s;
  RunOptions o;
  o.threads = 0;
  std::string why;
  EXPECT_EQ(RunCampaign(c, o, &s, &why), RunStatus::kInvalid);
  EXPECT_NE(why.find("threads"), std::string::npos);
  c.schemes.clear();
  EXPECT_EQ(RunCampaign(c, RunOptions{}, &s, &why), RunStatus::kInvalid);
  EXPECT_NE(why.find("schemes"), std::string::npos);
}

}  // namespace
}  // namespace bisac
