// Faults (issue 6): SIGINT / SIGTERM during a campaign and a full disk (a file
// size limit, RLIMIT_FSIZE, in the child with SIGXFSZ ignored so write()
// fails with EFBIG) leave every earlier result intact and no partial or
// temporary file; a rerun of the same command after an interrupt says on
// stderr that it starts clean, and completes.
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "bisac_process.h"

namespace bisac {
namespace {

using bisac::testing::Child;
using bisac::testing::ReadText;
using bisac::testing::RunBisac;
using bisac::testing::ScratchDir;
using bisac::testing::WriteText;
using namespace std::chrono_literals;

using bisac::testing::RunAndSignal;
using bisac::testing::RunWithFileSizeLimit;

// Every file of a folder with its content, but the checkpoint an interrupted
// run keeps (issue 15: a new file beside the results, not a change to them;
// tests/checkpoint_test.cc tests it).
std::map<std::string, std::string> Snapshot(const std::string& dir) {
  std::map<std::string, std::string> m;
  if (!std::filesystem::exists(dir)) return m;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().filename() == "checkpoint.bisackpt") continue;
    m[e.path().filename().string()] = ReadText(e.path().string());
  }
  return m;
}

bool HasTemporaryFiles(const std::string& dir) {
  if (!std::filesystem::exists(dir)) return false;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp.") != std::string::npos) return true;
  }
  return false;
}

const char* kSmall = "trials = 2\nschemes = [\"maneuverable\"]\n[scenario]\nnum_slots = 3\n";
// Larger outputs (per-trial rows): the size limit is hit after the first files.
const char* kLarger =
    "trials = 40\nschemes = [\"static\", \"maneuverable\"]\nper_trial = true\n[scenario]\nnum_slots = 4\n"
    "[sweep]\nsnr_threshold_db = [\"off\", 20]\n";
const char* kLong = "trials = 100000\nseed = 1\npsi = 3e-7\n[sweep]\nsnr_threshold_db = [\"off\", 25]\n";

TEST(FaultsTest, FullDiskLeavesTheEarlierResultsIntact) {
  ScratchDir dir("faults_disk");
  const std::string out = dir / "out";
  WriteText(dir / "small.toml", kSmall);
  WriteText(dir / "larger.toml", kLarger);
  const auto first = RunBisac({"run", dir / "small.toml", "--out", out, "--quiet"}, dir.path());
  ASSERT_EQ(first.status, 0) << first.err;
  const auto before = Snapshot(out);
  ASSERT_EQ(before.count("meta.json"), 1u);

  // The sizes of the new outputs, from a run with room (in another folder).
  const auto probe = RunBisac({"run", dir / "larger.toml", "--out", dir / "probe", "--quiet"}, dir.path());
  ASSERT_EQ(probe.status, 0) << probe.err;
  std::size_t largest = 0;
  for (const auto& [name, text] : Snapshot(dir / "probe")) largest = std::max(largest, text.size());
  ASSERT_GT(largest, 4096u);
  // Limits from "nothing fits" to "all but the largest file fits".
  for (const rlim_t limit : {rlim_t{0}, rlim_t{512}, rlim_t{4096}, rlim_t(largest / 2), rlim_t(largest - 1)}) {
    SCOPED_TRACE("RLIMIT_FSIZE = " + std::to_string(limit));
    const auto r = RunWithFileSizeLimit({"run", dir / "larger.toml", "--out", out, "--quiet"}, limit);
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_NE(r.err.find("bisac run: error: cannot write"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("File too large"), std::string::npos) << r.err;
    EXPECT_TRUE(Snapshot(out) == before) << "the earlier results changed";
    EXPECT_FALSE(HasTemporaryFiles(out));
  }
  // With room again the same command completes.
  const auto ok = RunBisac({"run", dir / "larger.toml", "--out", out, "--quiet"}, dir.path());
  EXPECT_EQ(ok.status, 0) << ok.err;
  EXPECT_FALSE(Snapshot(out) == before);
  EXPECT_EQ(Snapshot(out).count("trials.csv"), 1u);
}

TEST(FaultsTest, FullDiskOnEpisodeAndCalibrationWritesNoPartialFile) {
  ScratchDir dir("faults_disk2");
  const std::string trace = dir / "trace.csv";
  WriteText(trace, "earlier\n");
  const auto r = RunWithFileSizeLimit({"episode", "--trace", trace}, 256);
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("bisac episode: error: cannot write"), std::string::npos) << r.err;
  EXPECT_EQ(ReadText(trace), "earlier\n");
  EXPECT_FALSE(HasTemporaryFiles(dir.path()));
  const std::string conv = dir / "conv.csv";
  const auto c = RunWithFileSizeLimit({"convergence", "--pt-dbm", "40", "--out", conv}, 16);
  EXPECT_EQ(c.status, 1) << c.err;
  EXPECT_FALSE(std::filesystem::exists(conv));
  EXPECT_FALSE(HasTemporaryFiles(dir.path()));
}

TEST(FaultsTest, InterruptKeepsEarlierResultsAndTheRerunSaysItStartsClean) {
  for (const int sig : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(sig == SIGINT ? "SIGINT" : "SIGTERM");
    ScratchDir dir("faults_sig");
    const std::string out = dir / "out";
    WriteText(dir / "long.toml", kLong);
    const std::vector<std::string> cmd = {"run", dir / "long.toml", "--out", out, "--quiet"};

    // No earlier results: interrupted, nothing written; the rerun says it starts clean.
    const auto a = RunAndSignal(cmd, dir.path(), sig, 700ms, 30s);
    EXPECT_EQ(a.status, 128 + sig) << a.err;
    EXPECT_NE(a.err.find("no complete results in " + out + " from an earlier run; starting clean"),
              std::string::npos) << a.err;
    EXPECT_FALSE(std::filesystem::exists(out + "/meta.json"));
    EXPECT_FALSE(HasTemporaryFiles(out));
    const auto b = RunAndSignal(cmd, dir.path(), sig, 700ms, 30s);
    EXPECT_EQ(b.status, 128 + sig) << b.err;
    EXPECT_NE(b.err.find("starting clean"), std::string::npos) << b.err;

    // Earlier complete results: the interrupted rerun leaves them byte for byte.
    WriteText(dir / "small.toml", kSmall);
    const auto done = RunBisac({"run", dir / "small.toml", "--out", out, "--quiet"}, dir.path());
    ASSERT_EQ(done.status, 0) << done.err;
    const auto before = Snapshot(out);
    const auto c = RunAndSignal(cmd, dir.path(), sig, 700ms, 30s);
    EXPECT_EQ(c.status, 128 + sig) << c.err;
    EXPECT_NE(c.err.find("holds complete results of an earlier run; starting clean"), std::string::npos)
        << c.err;
    EXPECT_TRUE(Snapshot(out) == before) << "the earlier results changed";
    EXPECT_FALSE(HasTemporaryFiles(out));
  }
}

}  // namespace
}  // namespace bisac
