// Checkpoints (issue 15): the fold state they keep continues to the same
// summary from any block; a kill or a full disk during a checkpoint write
// leaves the previous checkpoint usable; a checkpoint of another campaign,
// seed, trial count, psi, scenario or bisac version, or a truncated or
// corrupt one, is refused with exit 2, naming what differs, and nothing in
// its folder changes.
#include "montecarlo/checkpoint.h"

#include <signal.h>

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bisac_process.h"
#include "checkpoint_helpers.h"
#include "montecarlo/output_lock.h"
#include "montecarlo/summary_writer.h"

namespace bisac {
namespace {

using namespace bisac::testing;

// In process: a fold cut after any block, its state encoded, decoded and
// restored into a fresh folder, then continued, gives the uninterrupted
// summary and per-trial rows to the byte (the state is exact, not rounded).
TEST(CheckpointTest, TheFoldStateContinuesToTheSameBytesFromEveryBlock) {
  Campaign c;
  std::string why;
  ASSERT_TRUE(ParseCampaign(kResumable, "resumable.toml", &c, &why)) << why;
  c.trials = 200;  // 4 blocks per point, the last one short
  c.per_trial = true;
  RunOptions o;
  PreparedCampaign prepared;
  ASSERT_EQ(PrepareCampaign(c, o, nullptr, &prepared, &why), RunStatus::kOk) << why;
  std::vector<BlockPartial> partials;
  ASSERT_EQ(RunCampaignBlocks(
                prepared, o, [](std::uint64_t) { return true; }, nullptr,
                [&](BlockPartial&& p) { partials.push_back(std::move(p)); }, nullptr),
            RunStatus::kOk);
  ASSERT_EQ(partials.size(), 2u * 4u);
  auto fold = [&](SummaryFolder* f, std::size_t from, std::size_t to) {
    for (std::size_t i = from; i < to; ++i) {
      BlockPartial p = partials[i];
      ASSERT_TRUE(f->Add(std::move(p), &why)) << why;
    }
  };
  SummaryFolder whole(prepared);
  fold(&whole, 0, partials.size());
  CampaignSummary want;
  ASSERT_TRUE(whole.Finish(&want, &why)) << why;

  for (std::size_t cut = 0; cut <= partials.size(); ++cut) {
    SCOPED_TRACE("cut after " + std::to_string(cut) + " block(s)");
    SummaryFolder first(prepared);
    fold(&first, 0, cut);
    // Blocks of 64, 64, 64 and 8 trials at each of the two points.
    const std::uint64_t sizes[] = {64, 64, 64, 8};
    std::uint64_t folded = 0;
    for (std::size_t i = 0; i < cut; ++i) folded += sizes[i % 4];
    EXPECT_EQ(first.TrialsFolded(), folded);
    std::vector<BlockPartial> restored;
    for (const BlockPartial& p : first.Snapshot()) {
      std::string bytes;
      EncodeBlockPartial(p, &bytes);
      BlockPartial d;
      ASSERT_TRUE(DecodeBlockPartial(bytes, prepared, &d, &why)) << why;
      restored.push_back(std::move(d));
    }
    SummaryFolder second(prepared);
    ASSERT_TRUE(second.Restore(std::move(restored), &why)) << why;
    const BlockPosition next = second.Next();
    EXPECT_EQ(next.point, cut == 0 ? 0 : (cut - 1) / 4);
    EXPECT_EQ(next.block, cut == 0 ? 0 : cut - 4 * ((cut - 1) / 4));
    EXPECT_EQ(second.TrialsFolded(), folded);
    fold(&second, cut, partials.size());
    CampaignSummary got;
    ASSERT_TRUE(second.Finish(&got, &why)) << why;
    EXPECT_EQ(SummaryCsv(got), SummaryCsv(want));
    EXPECT_EQ(TrajectoriesCsv(got), TrajectoriesCsv(want));
    EXPECT_EQ(PerTrialCsv(got), PerTrialCsv(want));
  }
}

// A folder with complete results of an earlier run and the checkpoint of an
// interrupted one (killed in its fourth checkpoint write: three blocks kept).
class CheckpointRefusalTest : public ::testing::Test {
 protected:
  void SetUp() override {
    file_ = dir_ / "resumable.toml";
    WriteText(file_, kResumable);
    out_ = dir_ / "out";
    const auto done = RunBisac({"run", file_, "--out", out_, "--trials", "64", "--quiet"}, dir_.path());
    ASSERT_EQ(done.status, 0) << done.err;
    const auto killed = KilledInCheckpointWrite(
        4, {"run", file_, "--out", out_, "--quiet", "--checkpoint-every", "0.000001"}, dir_.path());
    ASSERT_EQ(killed.status, 128 + SIGKILL) << killed.err;
    checkpoint_ = out_ + "/" + kCheckpointName;
    ASSERT_TRUE(std::filesystem::exists(checkpoint_));
  }

  // `bisac run FILE ARGS --resume` is refused (exit 2) naming `what`, and
  // nothing in the folder changes.
  // The SIGKILLed run of SetUp left its lock (DIR/bisac-run.lock, a dead pid):
  // the refused run takes that stale lock over and releases it, so the lock is
  // the one file that may change, and it must not be left behind.
  void ExpectRefused(const std::string& file, const std::vector<std::string>& args,
                     const std::string& what) {
    const std::string lock = std::filesystem::path(OutputLockPath(out_)).filename().string();
    auto before = FolderSnapshot(out_);
    before.erase(lock);
    std::vector<std::string> cmd = {"run", file, "--out", out_, "--quiet", "--resume"};
    cmd.insert(cmd.end(), args.begin(), args.end());
    const auto r = RunBisac(cmd, dir_.path());
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("cannot resume from " + checkpoint_), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
    const auto after = FolderSnapshot(out_);
    EXPECT_EQ(after.count(lock), 0u) << "the refused run left its lock behind";
    EXPECT_TRUE(after == before) << "the folder changed";
  }

  // Rewrites the checkpoint, validly (checksum and all), with its header
  // changed by `edit`.
  void RewriteCheckpoint(const std::function<void(ShardHeader*)>& edit) {
    ShardReader reader;
    std::string why, payload;
    ASSERT_TRUE(reader.Open(checkpoint_, &why, kCheckpointMagic)) << why;
    ShardHeader h = reader.header();
    edit(&h);
    std::vector<std::string> records;
    nlohmann::json timing;
    for (char tag; (tag = reader.Next(&payload, &why)) != 'E';) {
      ASSERT_NE(tag, 0) << why;
      if (tag == 'B') records.push_back(payload);
      if (tag == 'T') timing = nlohmann::json::parse(payload);
    }
    ShardWriter writer;
    ASSERT_TRUE(writer.Open(checkpoint_, h, &why, kCheckpointMagic)) << why;
    for (const std::string& r : records) ASSERT_TRUE(writer.AddEncoded(r, &why)) << why;
    ASSERT_TRUE(writer.Close(timing, &why)) << why;
  }

  // The campaign file with one line replaced (same name: same campaign).
  std::string Variant(const std::string& from, const std::string& to) {
    std::string text = kResumable;
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos);
    text.replace(at, from.size(), to);
    const std::string dir = dir_ / ("variant" + std::to_string(++variants_));
    std::filesystem::create_directories(dir);
    WriteText(dir + "/resumable.toml", text);
    return dir + "/resumable.toml";
  }

  ScratchDir dir_{"checkpoint_refusal"};
  std::string file_, out_, checkpoint_;
  int variants_ = 0;
};

TEST_F(CheckpointRefusalTest, TheSameRunResumes) {
  const auto r = RunBisac({"run", file_, "--out", out_, "--quiet", "--resume"}, dir_.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(RecoveredTrials(r.err), 3 * 64) << r.err;
}

TEST_F(CheckpointRefusalTest, AnotherSeed) {
  ExpectRefused(file_, {"--seed", "12"}, "seed 11 in the checkpoint, 12 here");
}

TEST_F(CheckpointRefusalTest, AnotherTrialCount) {
  ExpectRefused(file_, {"--trials", "600"}, "trials 640 in the checkpoint, 600 here");
}

TEST_F(CheckpointRefusalTest, AnotherPsi) {
  ExpectRefused(Variant("psi = 3e-7", "psi = 4e-7"), {}, "psi 3e-07 in the checkpoint, 4e-07 here");
  ExpectRefused(Variant("psi = 3e-7", "psi = \"calibrate\""), {}, "psi 3e-07 in the checkpoint, calibrate here");
  ExpectRefused(Variant("psi = 3e-7", "psi = \"calibrate_once\""), {},
                "psi 3e-07 in the checkpoint, calibrate_once here");
}

TEST_F(CheckpointRefusalTest, AnotherScenario) {
  ExpectRefused(Variant("num_slots = 5", "num_slots = 6"), {}, "scenario.num_slots 5 in the checkpoint, 6 here");
}

TEST_F(CheckpointRefusalTest, AnotherCampaign) {
  ExpectRefused(Variant("name = \"resumable\"", "name = \"other\""), {},
                "campaign resumable in the checkpoint, other here");
  ExpectRefused(Variant("schemes = [\"static\", \"maneuverable\"]", "schemes = [\"static\"]"), {},
                "schemes [\"static\",\"maneuverable\"] in the checkpoint, [\"static\"] here");
}

// The checkpoint rewritten, validly (checksum and all), as another bisac
// version would have written it.
TEST_F(CheckpointRefusalTest, AnotherBisacVersion) {
  RewriteCheckpoint([](ShardHeader* h) { h->bisac_version = "0.0.1-elsewhere"; });
  ExpectRefused(file_, {}, "bisac version 0.0.1-elsewhere (commit ");
}

// A checkpoint of format 1 ("BISACCK1": one psi for the campaign, before
// issue 12) is refused as such, not as damaged.
TEST_F(CheckpointRefusalTest, AFormatOneCheckpoint) {
  std::string bytes = ReadText(checkpoint_);
  ASSERT_EQ(bytes.substr(0, 8), "BISACCK2");
  bytes[7] = '1';
  WriteText(checkpoint_, bytes);
  ExpectRefused(file_, {}, "format BISACCK1 was written by an older or newer bisac; this build reads "
                           "BISACCK2 (format 2 and later keep every sweep point's psi)");
  const auto r = RunBisac({"run", file_, "--out", out_, "--quiet", "--resume"}, dir_.path());
  EXPECT_EQ(r.err.find("damaged"), std::string::npos) << r.err;
}

// Every point's psi is in the campaign hash: a checkpoint whose stored psi
// of one point was changed (checksum redone) is refused as corrupt.
TEST_F(CheckpointRefusalTest, AChangedPointPsi) {
  RewriteCheckpoint([](ShardHeader* h) {
    ASSERT_EQ(h->point_psi.size(), 2u);
    EXPECT_EQ(h->point_psi[0], 3e-7);
    EXPECT_EQ(h->point_psi[1], 3e-7);
    h->point_psi[1] = 4e-7;
  });
  ExpectRefused(file_, {}, "for this run with the stored psi: the checkpoint is corrupt");
}

TEST_F(CheckpointRefusalTest, ATruncatedCheckpoint) {
  const std::string bytes = ReadText(checkpoint_);
  for (const std::size_t keep : {std::size_t{0}, std::size_t{5}, bytes.size() / 2, bytes.size() - 1}) {
    SCOPED_TRACE("truncated to " + std::to_string(keep) + " bytes");
    WriteText(checkpoint_, bytes.substr(0, keep));
    ExpectRefused(file_, {}, "damaged: ");
  }
}

TEST_F(CheckpointRefusalTest, ACorruptCheckpoint) {
  std::string bytes = ReadText(checkpoint_);
  bytes[bytes.size() * 3 / 4] ^= 0x10;  // inside a record
  WriteText(checkpoint_, bytes);
  ExpectRefused(file_, {}, "checksum mismatch: the file is corrupt");
}

TEST_F(CheckpointRefusalTest, AShardFileIsNotACheckpoint) {
  const std::string shards = dir_ / "shards";
  const auto s = RunBisac({"run", file_, "--shard", "0/1", "--out", shards, "--quiet"}, dir_.path());
  ASSERT_EQ(s.status, 0) << s.err;
  WriteText(checkpoint_, ReadText(shards + "/shard-0-of-1.bisacshard"));
  ExpectRefused(file_, {}, "bad magic");
}

// The resumable campaign, its uninterrupted outputs in ref/, and the command
// that checkpoints it after every block into out/.
class CheckpointFaultTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string file = dir_ / "resumable.toml";
    WriteText(file, kResumable);
    const auto ref = RunBisac({"run", file, "--out", dir_ / "ref", "--quiet"}, dir_.path());
    ASSERT_EQ(ref.status, 0) << ref.err;
    out_ = dir_ / "out";
    cmd_ = {"run", file, "--out", out_, "--quiet", "--checkpoint-every", "0.000001"};
    resume_ = cmd_;
    resume_.push_back("--resume");
  }
  ScratchDir dir_{"checkpoint_fault"};
  std::string out_;
  std::vector<std::string> cmd_, resume_;
};

TEST_F(CheckpointRefusalTest, AShardCheckpointIsNotARunCheckpoint) {
  const std::string shards = dir_ / "shards";
  const auto k = KilledInCheckpointWrite(
      2, {"run", file_, "--shard", "0/1", "--out", shards, "--quiet", "--checkpoint-every", "0.000001"},
      dir_.path());
  ASSERT_EQ(k.status, 128 + SIGKILL) << k.err;
  WriteText(checkpoint_, ReadText(shards + "/shard-0-of-1.bisackpt"));
  ExpectRefused(file_, {}, "a checkpoint of `bisac run --shard`, not of `bisac run`");
}

// SIGKILL in the middle of a checkpoint write (the test hook): the previous
// checkpoint is whole and resumes; the torn temporary file is removed.
TEST_F(CheckpointFaultTest, AKillDuringTheWriteLeavesThePreviousCheckpointUsable) {
  const auto k = KilledInCheckpointWrite(7, cmd_, dir_.path());  // six blocks kept
  ASSERT_EQ(k.status, 128 + SIGKILL) << k.err;
  EXPECT_TRUE(HasTemporaryFiles(out_)) << "the torn write is there";
  const auto k2 = KilledInCheckpointWrite(3, resume_, dir_.path());  // again: eight blocks kept
  ASSERT_EQ(k2.status, 128 + SIGKILL) << k2.err;
  EXPECT_EQ(RecoveredTrials(k2.err), 6 * 64) << k2.err;
  const auto r = RunBisac(resume_, dir_.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(RecoveredTrials(r.err), 8 * 64) << r.err;
  EXPECT_FALSE(HasTemporaryFiles(out_));
  ExpectSameOutputs(ReadOutputs(dir_ / "ref", false), ReadOutputs(out_, false));
}

// A full disk (a file size limit, as in tests/faults_test.cc) during every
// checkpoint write and the final outputs: each failure is reported, the run
// goes on, the previous checkpoint stays byte for byte, no temporary file is
// left; with room again --resume continues from it.
TEST_F(CheckpointFaultTest, AFullDiskDuringTheWriteLeavesThePreviousCheckpointUsable) {
  ASSERT_EQ(KilledInCheckpointWrite(3, cmd_, dir_.path()).status, 128 + SIGKILL);  // two blocks kept
  const std::string checkpoint = out_ + "/" + kCheckpointName;
  const std::string kept = ReadText(checkpoint);
  // Smaller than the checkpoint kept and than summary.csv: nothing fits.
  const rlim_t limit = std::min(kept.size(), ReadText(dir_ / "ref/summary.csv").size()) / 2;
  const auto full = RunWithFileSizeLimit(resume_, limit);
  EXPECT_EQ(full.status, 1) << full.err;
  EXPECT_EQ(RecoveredTrials(full.err), 2 * 64) << full.err;
  EXPECT_NE(full.err.find("warning: cannot write the checkpoint: cannot write"), std::string::npos) << full.err;
  EXPECT_NE(full.err.find("File too large; the previous one (128 trials) is kept and the run goes on"),
            std::string::npos) << full.err;
  EXPECT_EQ(ReadText(checkpoint), kept);
  EXPECT_FALSE(HasTemporaryFiles(out_));
  EXPECT_FALSE(std::filesystem::exists(out_ + "/summary.csv"));

  const auto r = RunBisac(resume_, dir_.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(RecoveredTrials(r.err), 2 * 64) << r.err;
  ExpectSameOutputs(ReadOutputs(dir_ / "ref", false), ReadOutputs(out_, false));
}

TEST(CheckpointTest, ResumeCommandQuotesWhatTheShellWouldSplit) {
  const char* args[] = {"bisac", "run", "my campaign.toml", "--out", "it's", "--threads", "2"};
  EXPECT_EQ(ResumeCommand(7, const_cast<char**>(args)),
            "bisac run 'my campaign.toml' --out 'it'\\''s' --threads 2 --resume");
  const char* again[] = {"bisac", "run", "c.toml", "--resume"};
  EXPECT_EQ(ResumeCommand(4, const_cast<char**>(again)), "bisac run c.toml --resume");
}

}  // namespace
}  // namespace bisac
