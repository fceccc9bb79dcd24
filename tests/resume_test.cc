// Resume (issue 15): a campaign killed any number of times, at any moment
// (SIGKILL included), and resumed with --resume ends with the same
// summary.csv, trajectories.csv and meta.json (timing aside) as a run that
// was never stopped, whatever the thread counts; SIGINT / SIGTERM keep a last
// checkpoint and print the command that resumes; a shard resumes and merges
// to the same bytes; a calibrated psi is stored, not recomputed.
//
// No timing is asserted: the moments of the kills are drawn (seeded) relative
// to the reference run's duration, only so that most land inside the run.
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "bisac_process.h"
#include "checkpoint_helpers.h"

namespace bisac {
namespace {

using namespace bisac::testing;
using namespace std::chrono_literals;

TEST(ResumeTest, TwentySigkillsAtRandomMomentsThenResumeGiveTheUninterruptedBytes) {
  ScratchDir dir("resume_kill");
  const std::string file = dir / "resumable.toml";
  WriteText(file, kResumable);
  const auto t0 = std::chrono::steady_clock::now();
  const auto ref = RunBisac({"run", file, "--out", dir / "ref", "--threads", "2", "--quiet",
                             "--checkpoint-every", "0"}, dir.path());
  ASSERT_EQ(ref.status, 0) << ref.err;
  const auto ref_ms = std::chrono::duration_cast<std::chrono::milliseconds>(
      std::chrono::steady_clock::now() - t0).count();
  EXPECT_FALSE(std::filesystem::exists(dir / "ref" + "/" + kCheckpointName));
  const Outputs want = ReadOutputs(dir / "ref", /*drop_threads=*/true);

  // Kills drawn uniformly in [5 ms, ref/4]: each process gets a share of the
  // work. Every other process checkpoints after every block (so that kills
  // make progress on any machine), the others every 0.02 s. A process that
  // finishes before its kill is checked like the end, and a new campaign
  // (folder) starts. On a loaded machine a process may start more slowly than
  // the reference did, so that its kill lands before its first checkpoint:
  // each such kill stretches the later delays by 1.5 (the draws stay seeded),
  // so resume is exercised on any machine and the count below still fails
  // when resume recovers nothing. A process that finishes before its kill
  // shrinks them again by 1.2 (not below the drawn ones): with a campaign of
  // a few tens of ms the stretch otherwise outgrew the run, and 200 rounds
  // ended with 19 kills, most processes finishing first.
  std::mt19937 rng(15);
  std::uniform_int_distribution<long long> delay_ms(5, std::max<long long>(60, ref_ms / 4));
  double delay_scale = 1.0;
  int kills = 0, completed = 0, resumed_with_work = 0;
  std::string out = dir / "run0";
  for (int round = 0; (kills < 20 || resumed_with_work < 5) && round < 200; ++round) {
    const std::string threads = std::to_string(1 + rng() % 2);
    const std::string every = rng() % 2 == 0 ? "0.000001" : "0.02";
    const auto after = std::chrono::milliseconds(
        static_cast<long long>(static_cast<double>(delay_ms(rng)) * delay_scale));
    const RunResult f = RunAndSignal({"run", file, "--out", out, "--threads", threads, "--quiet",
                                      "--checkpoint-every", every, "--resume"},
                                     dir.path(), SIGKILL, after);
    if (RecoveredTrials(f.err) > 0) ++resumed_with_work;
    if (f.status == 128 + SIGKILL) {
      ++kills;
      if (!std::filesystem::exists(out + "/" + kCheckpointName)) delay_scale *= 1.5;
      continue;
    }
    ASSERT_EQ(f.status, 0) << f.err;
    delay_scale = std::max(1.0, delay_scale / 1.2);
    SCOPED_TRACE("a campaign that completed between kills: " + out);
    ExpectSameOutputs(want, ReadOutputs(out, true));
    out = dir / ("run" + std::to_string(++completed));
  }
  ASSERT_GE(kills, 20);
  const auto last = RunBisac({"run", file, "--out", out, "--threads", "1", "--quiet",
                              "--checkpoint-every", "0.05", "--resume"}, dir.path());
  ASSERT_EQ(last.status, 0) << last.err;
  ExpectSameOutputs(want, ReadOutputs(out, true));
  EXPECT_FALSE(std::filesystem::exists(out + "/" + kCheckpointName)) << "removed when complete";
  EXPECT_FALSE(HasTemporaryFiles(out));
  std::cout << "  " << kills << " SIGKILLs, " << completed << " campaign(s) completed between them, "
            << resumed_with_work << " resume(s) recovered trials (reference run " << ref_ms
            << " ms, kill delays stretched " << delay_scale << "x)\n";
  // Otherwise every kill came before the first checkpoint and resume was
  // never exercised.
  EXPECT_GE(resumed_with_work, 5);
}

// The command printed after "resume with:", split at spaces (the scratch
// paths have none).
std::vector<std::string> PrintedResumeCommand(const std::string& err) {
  const std::size_t at = err.find("resume with:\n  ");
  if (at == std::string::npos) return {};
  const std::size_t from = at + std::string("resume with:\n  ").size();
  std::istringstream in(err.substr(from, err.find('\n', from) - from));
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

TEST(ResumeTest, SigintAndSigtermKeepACheckpointAndPrintTheCommandThatResumes) {
  for (const int sig : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(sig == SIGINT ? "SIGINT" : "SIGTERM");
    ScratchDir dir("resume_sig");
    const std::string file = dir / "resumable.toml";
    WriteText(file, kResumable);
    const auto t0 = std::chrono::steady_clock::now();
    const auto ref = RunBisac({"run", file, "--out", dir / "ref", "--quiet"}, dir.path());
    ASSERT_EQ(ref.status, 0) << ref.err;
    const auto ref_time = std::chrono::steady_clock::now() - t0;
    // Stopped half-way (some blocks done); the first periodic checkpoint is
    // 30 s away, so what is kept is the one written at the signal. A run that
    // finishes before its signal (the reference ran under a load spike) is
    // tried again, in a new folder, up to three times.
    std::string out, err;
    int status = 0;
    for (int attempt = 0; attempt < 3 && status == 0; ++attempt) {
      out = dir / ("out" + std::to_string(attempt));
      const std::string err_path = dir / "sig_stderr.txt";
      Child child({BisacBinary(), "run", file, "--out", out, "--quiet", "--checkpoint-every", "30"},
                  err_path);
      std::this_thread::sleep_for(ref_time / 2);
      child.Signal(sig);
      status = child.Wait(std::chrono::minutes(1));
      err = ReadText(err_path);
    }
    if (status == 0) GTEST_SKIP() << "three runs finished before their signal (a very fast machine)";
    EXPECT_EQ(status, 128 + sig) << err;
    EXPECT_FALSE(std::filesystem::exists(out + "/summary.csv"));
    EXPECT_FALSE(HasTemporaryFiles(out));
    ASSERT_TRUE(std::filesystem::exists(out + "/" + kCheckpointName)) << err;
    const std::vector<std::string> cmd = PrintedResumeCommand(err);
    ASSERT_GE(cmd.size(), 2u) << err;
    EXPECT_EQ(cmd.front(), BisacBinary()) << err;
    EXPECT_EQ(cmd.back(), "--resume") << err;

    // The printed command, run as printed.
    const std::vector<std::string> args(cmd.begin() + 1, cmd.end());
    const auto resumed = RunBisac(args, dir.path());
    ASSERT_EQ(resumed.status, 0) << resumed.err;
    EXPECT_GT(RecoveredTrials(resumed.err), 0) << resumed.err;
    ExpectSameOutputs(ReadOutputs(dir / "ref", false), ReadOutputs(out, false));
  }
}

TEST(ResumeTest, ResumeWithoutACheckpointStartsCleanAndSaysSo) {
  ScratchDir dir("resume_clean");
  const std::string file = dir / "resumable.toml";
  WriteText(file, kResumable);
  const auto r = RunBisac({"run", file, "--out", dir / "out", "--trials", "64", "--resume"}, dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("--resume: no checkpoint at " + dir / "out" + "/" + kCheckpointName +
                       "; starting clean"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "out/meta.json"));
}

TEST(ResumeTest, AShardResumesAndTheMergeGivesTheOneProcessBytes) {
  ScratchDir dir("resume_shard");
  const std::string file = dir / "resumable.toml";
  WriteText(file, kResumable);
  const auto one = RunBisac({"run", file, "--out", dir / "one", "--quiet"}, dir.path());
  ASSERT_EQ(one.status, 0) << one.err;
  const std::string shards = dir / "shards";
  // Shard 0/2 holds blocks 0, 2, 4, 6, 8 of both points; killed in its
  // fourth checkpoint write, it keeps three blocks.
  const std::vector<std::string> shard0 = {"run", file, "--shard", "0/2", "--out", shards,
                                           "--quiet", "--checkpoint-every", "0.000001"};
  const RunResult k = KilledInCheckpointWrite(4, shard0, dir.path());
  ASSERT_EQ(k.status, 128 + SIGKILL) << k.err;
  EXPECT_TRUE(std::filesystem::exists(shards + "/shard-0-of-2.bisackpt"));
  EXPECT_FALSE(std::filesystem::exists(shards + "/shard-0-of-2.bisacshard"));
  std::vector<std::string> resume = shard0;
  resume.push_back("--resume");
  resume.insert(resume.end(), {"--threads", "1"});
  const auto r = RunBisac(resume, dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  // Three blocks of 64 trials were kept (the third write's).
  EXPECT_EQ(RecoveredTrials(r.err), 3 * 64) << r.err;
  EXPECT_FALSE(std::filesystem::exists(shards + "/shard-0-of-2.bisackpt"));
  EXPECT_FALSE(HasTemporaryFiles(shards));
  const auto s1 = RunBisac({"run", file, "--shard", "1/2", "--out", shards, "--quiet"}, dir.path());
  ASSERT_EQ(s1.status, 0) << s1.err;
  const auto m = RunBisac({"merge", shards, "--out", dir / "merged", "--quiet"}, dir.path());
  ASSERT_EQ(m.status, 0) << m.err;
  EXPECT_EQ(ReadText(dir / "merged/summary.csv"), ReadText(dir / "one/summary.csv"));
  EXPECT_EQ(DropColumn(ReadText(dir / "merged/trajectories.csv"), "solve_us"),
            DropColumn(ReadText(dir / "one/trajectories.csv"), "solve_us"));
}

// psi = "calibrate" (every point's psi and calibration, issue 12) and
// "calibrate_once" are stored by the first checkpoint and reused on resume.
TEST(ResumeTest, ACalibratedPsiIsStoredInTheCheckpointAndNotRecomputed) {
  for (const std::string& text :
       {std::string(kResumableCalibrated), CalibrateOnceVariant(kResumableCalibrated)}) {
    const bool per_point = text.find("\"calibrate\"") != std::string::npos;
    SCOPED_TRACE(per_point ? "calibrate" : "calibrate_once");
    ScratchDir dir(per_point ? "resume_cal" : "resume_cal_once");
    const std::string file = dir / "resumable_cal.toml";
    WriteText(file, text);
    const auto ref = RunBisac({"run", file, "--out", dir / "ref", "--quiet"}, dir.path());
    ASSERT_EQ(ref.status, 0) << ref.err;
    const std::vector<std::string> cmd = {"run", file, "--out", dir / "out", "--quiet",
                                          "--checkpoint-every", "0.000001"};
    // Write 1 keeps the calibrations (no trial yet), write 2 the first
    // block; killed in write 3.
    const RunResult k = KilledInCheckpointWrite(3, cmd, dir.path());
    ASSERT_EQ(k.status, 128 + SIGKILL) << k.err;
    std::vector<std::string> resume = cmd;
    resume.push_back("--resume");
    const auto r = RunBisac(resume, dir.path());
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(RecoveredTrials(r.err), 64) << r.err;
    EXPECT_NE(r.err.find("as calibrated and stored (not recomputed)"), std::string::npos) << r.err;
    ExpectSameOutputs(ReadOutputs(dir / "ref", false), ReadOutputs(dir / "out", false));
    const auto meta = nlohmann::json::parse(ReadText(dir / "out/meta.json"));
    EXPECT_EQ(meta["psi_source"], "calibrated");
    ASSERT_EQ(meta["points"].size(), 2u);
    EXPECT_EQ(meta["points"][0]["psi"] != meta["points"][1]["psi"], per_point);

    // Killed in write 1 (the calibration is all it would keep): nothing is
    // kept, and the resume calibrates afresh, to the same bits.
    const RunResult k1 = KilledInCheckpointWrite(1, cmd, dir.path());
    ASSERT_EQ(k1.status, 128 + SIGKILL) << k1.err;
    const auto r1 = RunBisac(resume, dir.path());
    ASSERT_EQ(r1.status, 0) << r1.err;
    EXPECT_NE(r1.err.find("no checkpoint at"), std::string::npos) << r1.err;
    ExpectSameOutputs(ReadOutputs(dir / "ref", false), ReadOutputs(dir / "out", false));
  }
}

// A resumed shard records the stored calibrations in its header, so the
// merge says what a one-process run says about psi, at every point.
TEST(ResumeTest, AResumedCalibratedShardMergesWithTheCalibration) {
  ScratchDir dir("resume_cal_shard");
  const std::string file = dir / "resumable_cal.toml";
  WriteText(file, kResumableCalibrated);
  const auto ref = RunBisac({"run", file, "--out", dir / "ref", "--quiet"}, dir.path());
  ASSERT_EQ(ref.status, 0) << ref.err;
  const std::vector<std::string> shard = {"run", file, "--shard", "0/1", "--out", dir / "shards",
                                          "--quiet", "--checkpoint-every", "0.000001"};
  ASSERT_EQ(KilledInCheckpointWrite(3, shard, dir.path()).status, 128 + SIGKILL);
  std::vector<std::string> resume = shard;
  resume.push_back("--resume");
  const auto r = RunBisac(resume, dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(RecoveredTrials(r.err), 64) << r.err;
  const auto m = RunBisac({"merge", dir / "shards", "--out", dir / "merged", "--quiet"}, dir.path());
  ASSERT_EQ(m.status, 0) << m.err;
  EXPECT_EQ(ReadText(dir / "merged/summary.csv"), ReadText(dir / "ref/summary.csv"));
  EXPECT_EQ(ReadText(dir / "merged/trials.csv"), ReadText(dir / "ref/trials.csv"));
  const auto want = nlohmann::json::parse(ReadText(dir / "ref/meta.json"));
  const auto got = nlohmann::json::parse(ReadText(dir / "merged/meta.json"));
  EXPECT_EQ(got["psi_source"], "calibrated");
  EXPECT_EQ(got["calibration"], want["calibration"]);
  EXPECT_EQ(got["histograms"], want["histograms"]);
  ASSERT_EQ(got["points"].size(), 2u);
  ExpectSamePointPsi(want, got);
}

TEST(ResumeTest, ABadCheckpointIntervalIsAUsageError) {
  ScratchDir dir("resume_bad");
  WriteText(dir / "resumable.toml", kResumable);
  const auto bad = RunBisac({"run", dir / "resumable.toml", "--checkpoint-every", "-1"}, dir.path());
  EXPECT_EQ(bad.status, 2) << bad.err;
  EXPECT_NE(bad.err.find("--checkpoint-every = -1: must be a finite number of seconds >= 0"),
            std::string::npos) << bad.err;
}

}  // namespace
}  // namespace bisac
