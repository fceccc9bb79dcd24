// MPI (issue 7; built with BISAC_WITH_MPI): `mpirun -n K bisac run --mpi`
// writes the same summary.csv as one process, to the byte.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "bisac_process.h"
#include "checkpoint_helpers.h"
#include "cluster_campaigns.h"

namespace bisac {
namespace {

using bisac::testing::BisacBinary;
using bisac::testing::Child;
using bisac::testing::ReadText;
using bisac::testing::RunBisac;
using bisac::testing::ScratchDir;
using bisac::testing::WriteText;

const char* const kCampaign = bisac::testing::kClusterCampaign;
const char* const kCalibrated = bisac::testing::kClusterCalibrated;

// mpirun -n K (oversubscribed; as root it needs --allow-run-as-root).
int MpiRun(int ranks, const std::vector<std::string>& args, const std::string& scratch,
           std::string* err) {
  std::vector<std::string> full = {BISAC_MPIEXEC, "-n", std::to_string(ranks), "--oversubscribe"};
  if (::geteuid() == 0) full.push_back("--allow-run-as-root");
  full.push_back(BisacBinary());
  full.insert(full.end(), args.begin(), args.end());
  const std::string err_path = scratch + "/mpi_stderr.txt";
  Child child(full, err_path);
  const int status = child.Wait(std::chrono::minutes(5));
  *err = ReadText(err_path);
  return status;
}

TEST(MpiTest, TwoAndThreeRanksWriteTheOneProcessSummary) {
  ScratchDir dir("mpi");
  const std::string file = dir / "mpi.toml";
  WriteText(file, kCampaign);
  const auto r = RunBisac({"run", file, "--out", dir / "one", "--quiet"}, dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string summary = ReadText(dir / "one/summary.csv");
  ASSERT_FALSE(summary.empty());
  for (int k : {2, 3}) {
    const std::string out = dir / ("mpi" + std::to_string(k));
    std::string err;
    ASSERT_EQ(MpiRun(k, {"run", file, "--mpi", "--threads", "1", "--out", out, "--quiet"},
                     dir.path(), &err),
              0)
        << err;
    EXPECT_EQ(ReadText(out + "/summary.csv"), summary) << k << " ranks";
    const nlohmann::json meta = nlohmann::json::parse(ReadText(out + "/meta.json"));
    EXPECT_EQ(meta["distribution"]["mode"], "mpi");
    EXPECT_EQ(meta["distribution"]["ranks"], k);
  }
}

// psi = "calibrate" (issue 12): every rank calibrates every point (psi
// differs between the two), to the one-process bytes.
TEST(MpiTest, CalibratedPsiAndPerTrialRowsUnderTwoRanks) {
  ScratchDir dir("mpi_cal");
  const std::string file = dir / "cal.toml";
  WriteText(file, kCalibrated);
  const auto r = RunBisac({"run", file, "--out", dir / "one", "--quiet"}, dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  std::string err;
  ASSERT_EQ(MpiRun(2, {"run", file, "--mpi", "--threads", "1", "--out", dir / "m", "--quiet"},
                   dir.path(), &err),
            0)
      << err;
  EXPECT_EQ(ReadText(dir / "m/summary.csv"), ReadText(dir / "one/summary.csv"));
  EXPECT_EQ(ReadText(dir / "m/trials.csv"), ReadText(dir / "one/trials.csv"));
  const nlohmann::json one = nlohmann::json::parse(ReadText(dir / "one/meta.json"));
  const nlohmann::json m = nlohmann::json::parse(ReadText(dir / "m/meta.json"));
  ASSERT_EQ(m["points"].size(), 2u);
  EXPECT_NE(one["points"][0]["psi"], one["points"][1]["psi"]);
  bisac::testing::ExpectSamePointPsi(one, m);
}

// Checkpoints (issue 15): rank 0 keeps the checkpoint of `bisac run`. Killed
// (rank 0 in its fourth write, 2 ranks: three rounds of two blocks kept), it
// resumes under another rank count (4: the first blocks are not rank 0's)
// and again in one process, to the one-process bytes.
TEST(MpiTest, RankZeroCheckpointsAndAnyRankCountResumes) {
  ScratchDir dir("mpi_resume");
  const std::string file = dir / "resumable.toml";
  WriteText(file, bisac::testing::kResumable);
  const auto one = RunBisac({"run", file, "--out", dir / "one", "--quiet"}, dir.path());
  ASSERT_EQ(one.status, 0) << one.err;
  const std::vector<std::string> cmd = {"run", file, "--mpi", "--threads", "1", "--out", dir / "m",
                                        "--quiet", "--checkpoint-every", "0.000001"};
  std::vector<std::string> resume = cmd;
  resume.push_back("--resume");
  std::string err;
  {
    bisac::testing::ScopedEnv hook("BISAC_TEST_KILL_IN_CHECKPOINT", "4");
    EXPECT_NE(MpiRun(2, cmd, dir.path(), &err), 0) << err;
  }
  {
    bisac::testing::ScopedEnv hook("BISAC_TEST_KILL_IN_CHECKPOINT", "2");  // one more round of 4
    EXPECT_NE(MpiRun(4, resume, dir.path(), &err), 0) << err;
  }
  EXPECT_EQ(bisac::testing::RecoveredTrials(err), 6 * 64) << err;
  const auto r = RunBisac({"run", file, "--out", dir / "m", "--quiet", "--resume"}, dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(bisac::testing::RecoveredTrials(r.err), 6 * 64 + 64 * 4) << r.err;
  EXPECT_EQ(ReadText(dir / "m/summary.csv"), ReadText(dir / "one/summary.csv"));
  EXPECT_EQ(bisac::testing::DropColumn(ReadText(dir / "m/trajectories.csv"), "solve_us"),
            bisac::testing::DropColumn(ReadText(dir / "one/trajectories.csv"), "solve_us"));
}

// Rank 0 reads the checkpoint and broadcasts it: ranks that see different
// folders (here each its own working directory: rank 0's holds a checkpoint,
// rank 1's none) still resume from rank 0's, to the one-process bytes. When
// every rank read the file itself, rank 1 started clean and sent blocks rank 0
// had already folded.
TEST(MpiTest, RankZeroReadsTheCheckpointForEveryRank) {
  ScratchDir dir("mpi_bcast");
  const std::string file = dir / "resumable.toml";
  WriteText(file, bisac::testing::kResumable);
  const auto one = RunBisac({"run", file, "--out", dir / "one", "--quiet"}, dir.path());
  ASSERT_EQ(one.status, 0) << one.err;
  std::filesystem::create_directories(dir / "a");
  std::filesystem::create_directories(dir / "b");
  {
    bisac::testing::ScopedEnv hook("BISAC_TEST_KILL_IN_CHECKPOINT", "3");
    const auto r = RunBisac({"run", file, "--out", dir / "a/out", "--quiet", "--checkpoint-every",
                             "0.000001"}, dir.path());
    ASSERT_NE(r.status, 0) << r.err;
  }
  ASSERT_TRUE(std::filesystem::exists(dir / "a/out/checkpoint.bisackpt"));
  std::vector<std::string> full = {BISAC_MPIEXEC, "--oversubscribe"};
  if (::geteuid() == 0) full.push_back("--allow-run-as-root");
  for (const char* wdir : {"a", "b"}) {
    for (const std::string& a : {std::string("-n"), std::string("1"), std::string("-wdir"),
                                 dir / wdir, BisacBinary(), std::string("run"), file,
                                 std::string("--mpi"), std::string("--threads"), std::string("1"),
                                 std::string("--out"), std::string("out"), std::string("--resume")}) {
      full.push_back(a);
    }
    if (std::string(wdir) == "a") full.push_back(":");
  }
  Child child(full, dir / "mpmd_stderr.txt");
  ASSERT_EQ(child.Wait(std::chrono::minutes(2)), 0) << ReadText(dir / "mpmd_stderr.txt");
  const std::string err = ReadText(dir / "mpmd_stderr.txt");
  EXPECT_GT(bisac::testing::RecoveredTrials(err), 0) << err;
  EXPECT_EQ(ReadText(dir / "a/out/summary.csv"), ReadText(dir / "one/summary.csv")) << err;
  EXPECT_FALSE(std::filesystem::exists(dir / "b/out/summary.csv"));
}

// One process per output folder, under MPI too: rank 0 finds DIR locked by a
// live process and every rank stops with exit status 2 (no hang), the holder named.
TEST(MpiTest, ALockedFolderIsRefusedOnEveryRank) {
  ScratchDir dir("mpi_lock");
  const std::string file = dir / "mpi.toml";
  WriteText(file, kCampaign);
  std::filesystem::create_directories(dir / "m");
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  WriteText(dir / "m/bisac-run.lock", "pid " + std::to_string(::getpid()) + "\nhost " + host +
                                          "\nstarted now\ncommand mpi_test\n");
  std::string err;
  EXPECT_EQ(MpiRun(2, {"run", file, "--mpi", "--threads", "1", "--out", dir / "m", "--quiet"},
                   dir.path(), &err),
            2)
      << err;
  EXPECT_NE(err.find("pid " + std::to_string(::getpid()) + " on host " + host), std::string::npos) << err;
  EXPECT_FALSE(std::filesystem::exists(dir / "m/summary.csv"));
}

}  // namespace
}  // namespace bisac
