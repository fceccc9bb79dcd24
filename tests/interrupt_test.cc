// An interrupted run (SIGINT / SIGTERM) stops within a second, says so, exits
// 130 / 143, and leaves no partial output: no summary.csv, no temporary file,
// an earlier summary untouched.
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "bisac_process.h"
#include "montecarlo/runner.h"
#include "montecarlo/signals.h"

namespace bisac {
namespace {

using bisac::testing::Child;
using bisac::testing::ReadText;
using bisac::testing::RunBisac;
using bisac::testing::ScratchDir;
using bisac::testing::WriteText;
using namespace std::chrono_literals;

// Far more work than the test waits for (minutes on two cores).
const char* kLong = R"(trials = 100000
seed = 1
psi = 3e-7
[sweep]
snr_threshold_db = ["off", 25]
)";
const char* kLongCalibration = R"(trials = 10
psi = "calibrate"
calibration_trials = 1000000
)";
const char* kShort = R"(trials = 3
schemes = ["maneuverable"]
[scenario]
num_slots = 4
)";

bool HasTemporaryFiles(const std::string& dir) {
  if (!std::filesystem::exists(dir)) return false;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp.") != std::string::npos) return true;
  }
  return false;
}

struct Outcome {
  int status;
  double stop_s;  // from the signal to the exit
  std::string err;
};

Outcome InterruptAfter(const std::string& campaign, const std::string& out,
                       const std::string& scratch, int sig) {
  const std::string err_path = scratch + "/interrupt_stderr.txt";
  Child child({bisac::testing::BisacBinary(), "run", campaign, "--out", out, "--quiet"}, err_path);
  std::this_thread::sleep_for(1000ms);  // well inside the run (and its calibration)
  const auto t0 = std::chrono::steady_clock::now();
  child.Signal(sig);
  Outcome o;
  o.status = child.Wait(10s);
  o.stop_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  o.err = ReadText(err_path);
  return o;
}

TEST(InterruptTest, SigintStopsWithinASecondAndWritesNothing) {
  ScratchDir dir("interrupt");
  const std::string file = dir / "long.toml";
  WriteText(file, kLong);
  const std::string out = dir / "out";
  const Outcome o = InterruptAfter(file, out, dir.path(), SIGINT);
  std::cout << "  stopped " << o.stop_s << " s after SIGINT; stderr: " << o.err;
  EXPECT_EQ(o.status, 130) << o.err;
  EXPECT_LT(o.stop_s, 1.0);
  EXPECT_NE(o.err.find("interrupted by SIGINT"), std::string::npos) << o.err;
  EXPECT_FALSE(std::filesystem::exists(out + "/summary.csv"));
  EXPECT_FALSE(std::filesystem::exists(out + "/meta.json"));
  EXPECT_FALSE(HasTemporaryFiles(out));
}

TEST(InterruptTest, SigtermKeepsTheEarlierSummaryIntact) {
  ScratchDir dir("interrupt_keep");
  const std::string out = dir / "out";
  WriteText(dir / "short.toml", kShort);
  const auto first = RunBisac({"run", dir / "short.toml", "--out", out, "--quiet"}, dir.path());
  ASSERT_EQ(first.status, 0) << first.err;
  const std::string summary = ReadText(out + "/summary.csv");
  const std::string meta = ReadText(out + "/meta.json");
  ASSERT_FALSE(summary.empty());

  WriteText(dir / "long.toml", kLong);
  const Outcome o = InterruptAfter(dir / "long.toml", out, dir.path(), SIGTERM);
  std::cout << "  stopped " << o.stop_s << " s after SIGTERM; stderr: " << o.err;
  EXPECT_EQ(o.status, 143) << o.err;
  EXPECT_LT(o.stop_s, 1.0);
  EXPECT_NE(o.err.find("interrupted by SIGTERM"), std::string::npos) << o.err;
  EXPECT_EQ(ReadText(out + "/summary.csv"), summary);
  EXPECT_EQ(ReadText(out + "/meta.json"), meta);
  EXPECT_FALSE(HasTemporaryFiles(out));
}

TEST(InterruptTest, InterruptDuringCalibrationWritesNothing) {
  ScratchDir dir("interrupt_cal");
  WriteText(dir / "cal.toml", kLongCalibration);
  const std::string out = dir / "out";
  const Outcome o = InterruptAfter(dir / "cal.toml", out, dir.path(), SIGINT);
  EXPECT_EQ(o.status, 130) << o.err;
  EXPECT_LT(o.stop_s, 1.0);
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(InterruptTest, RunnerReturnsInterruptedWhenTheFlagIsSet) {
  Campaign c;
  c.trials = 50;
  c.schemes = {SchemeConfig{}};
  SetInterruptForTesting(SIGINT);
  RunOptions o;
  o.stop = &InterruptFlag();
  CampaignSummary s;
  EXPECT_EQ(RunCampaign(c, o, &s), RunStatus::kInterrupted);
  EXPECT_TRUE(s.points.empty());
  SetInterruptForTesting(0);
  c.trials = 2;
  c.scenario.num_slots = 3;
  EXPECT_EQ(RunCampaign(c, o, &s), RunStatus::kOk);
}

}  // namespace
}  // namespace bisac
