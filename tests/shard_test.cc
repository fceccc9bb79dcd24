// Shards and merge (issue 7): a campaign split over shards and merged gives
// the same summary as one process, to the byte; the merge refuses a missing
// block, a duplicate and a shard of another campaign, naming the file.
#include "montecarlo/shard.h"

#include <algorithm>
#include <filesystem>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "bisac_process.h"
#include "cluster_campaigns.h"
#include "montecarlo/byte_codec.h"
#include "montecarlo/statistics.h"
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

const char* const kCampaign = bisac::testing::kClusterCampaign;
const char* const kCalibrated = bisac::testing::kClusterCalibrated;

std::string ShardPath(const std::string& dir, int i, int n) {
  return dir + "/" + ShardFileName(ShardSpec{static_cast<std::uint64_t>(i), static_cast<std::uint64_t>(n)});
}

// Runs shards 0..n-1 of `file` into `dir` (--threads alternating 1 and 2).
void RunShards(const std::string& file, const std::string& dir, int n, const std::string& scratch) {
  for (int i = 0; i < n; ++i) {
    const auto r = RunBisac({"run", file, "--shard", std::to_string(i) + "/" + std::to_string(n),
                             "--out", dir, "--threads", i % 2 == 0 ? "1" : "2", "--quiet"},
                            scratch);
    ASSERT_EQ(r.status, 0) << r.err;
    ASSERT_TRUE(std::filesystem::exists(ShardPath(dir, i, n)));
  }
}

TEST(ShardTest, OneProcessThreeShardsAndFourShuffledShardsGiveTheSameBytes) {
  ScratchDir dir("shard");
  const std::string file = dir / "sharded.toml";
  WriteText(file, kCampaign);
  // One process.
  auto r = RunBisac({"run", file, "--out", dir / "one", "--threads", "2", "--quiet"}, dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string summary = ReadText(dir / "one/summary.csv");
  const std::string traj = DropColumn(ReadText(dir / "one/trajectories.csv"), "solve_us");
  ASSERT_FALSE(summary.empty());

  // Three shards, merged from their folder.
  RunShards(file, dir / "s3", 3, dir.path());
  r = RunBisac({"merge", dir / "s3", "--out", dir / "m3", "--quiet"}, dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(ReadText(dir / "m3/summary.csv"), summary) << "3 shards";
  EXPECT_EQ(DropColumn(ReadText(dir / "m3/trajectories.csv"), "solve_us"), traj);

  // Four shards, given as files in shuffled order.
  RunShards(file, dir / "s4", 4, dir.path());
  r = RunBisac({"merge", ShardPath(dir / "s4", 3, 4), ShardPath(dir / "s4", 0, 4),
                ShardPath(dir / "s4", 2, 4), ShardPath(dir / "s4", 1, 4), "--out", dir / "m4",
                "--quiet"},
               dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(ReadText(dir / "m4/summary.csv"), summary) << "4 shards, shuffled";
  EXPECT_EQ(DropColumn(ReadText(dir / "m4/trajectories.csv"), "solve_us"), traj);

  // meta.json: the same campaign and psi, and how it was distributed.
  const nlohmann::json one = nlohmann::json::parse(ReadText(dir / "one/meta.json"));
  const nlohmann::json m4 = nlohmann::json::parse(ReadText(dir / "m4/meta.json"));
  EXPECT_EQ(m4["campaign"], one["campaign"]);
  EXPECT_EQ(m4["psi_used"], one["psi_used"]);
  EXPECT_EQ(m4["histograms"], one["histograms"]);
  EXPECT_EQ(m4["distribution"]["shards"].size(), 4u);
  EXPECT_TRUE(std::filesystem::exists(dir / "m4/timing.csv"));
}

// psi = "calibrate" (each point's psi, issue 12) and "calibrate_once": the
// shards (one with 1 thread, one with 2) calibrate every point themselves and
// merge to the one-process bytes, psi_used column included; meta.json has the
// same psi and calibration record at every point.
TEST(ShardTest, CalibratedPsiAndPerTrialRowsMergeToTheSameBytes) {
  for (const std::string& text :
       {std::string(kCalibrated), bisac::testing::CalibrateOnceVariant(kCalibrated)}) {
    const bool per_point = text.find("\"calibrate\"") != std::string::npos;
    SCOPED_TRACE(per_point ? "calibrate" : "calibrate_once");
    ScratchDir dir(per_point ? "shard_cal" : "shard_cal_once");
    const std::string file = dir / "calibrated.toml";
    WriteText(file, text);
    auto r = RunBisac({"run", file, "--out", dir / "one", "--threads", "2", "--quiet"}, dir.path());
    ASSERT_EQ(r.status, 0) << r.err;
    RunShards(file, dir / "s2", 2, dir.path());
    r = RunBisac({"merge", dir / "s2", "--out", dir / "m2", "--quiet"}, dir.path());
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(ReadText(dir / "m2/summary.csv"), ReadText(dir / "one/summary.csv"));
    EXPECT_EQ(ReadText(dir / "m2/trials.csv"), ReadText(dir / "one/trials.csv"));
    const nlohmann::json one = nlohmann::json::parse(ReadText(dir / "one/meta.json"));
    const nlohmann::json m2 = nlohmann::json::parse(ReadText(dir / "m2/meta.json"));
    EXPECT_EQ(m2["psi_source"], "calibrated");
    EXPECT_EQ(m2["psi_used"], one["psi_used"]);
    EXPECT_EQ(m2["calibration"], one["calibration"]);
    ASSERT_EQ(m2["points"].size(), 2u);
    bisac::testing::ExpectSamePointPsi(one, m2);
    // Per point the two psi differ (the constraint binds at 38 dB), so the
    // test would see a shard that took the other point's psi; once, they agree.
    EXPECT_EQ(one["points"][0]["psi"] != one["points"][1]["psi"], per_point);
    EXPECT_EQ(one["psi_used"].is_null(), per_point);
  }
}

// Shard files of format 1 (one psi for the campaign, before issue 12) are
// refused by the merge, saying which format and what to do.
TEST(ShardTest, AFormatOneShardIsRefusedWithAClearMessage) {
  ScratchDir dir("shard_v1");
  const std::string file = dir / "sharded.toml";
  WriteText(file, kCampaign);
  auto r = RunBisac({"run", file, "--trials", "10", "--shard", "0/1", "--out", dir / "s", "--quiet"},
                    dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  std::string bytes = ReadText(ShardPath(dir / "s", 0, 1));
  ASSERT_EQ(bytes.substr(0, 8), "BISACSH2");
  bytes[7] = '1';
  WriteText(ShardPath(dir / "s", 0, 1), bytes);
  r = RunBisac({"merge", dir / "s", "--out", dir / "m", "--quiet"}, dir.path());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("format BISACSH1 was written by an older or newer bisac; this build reads "
                       "BISACSH2"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "m/summary.csv"));
}

TEST(ShardTest, MoreShardsThanBlocksAndTrialOverrides) {
  ScratchDir dir("shard_many");
  const std::string file = dir / "sharded.toml";
  WriteText(file, kCampaign);
  // --trials 70: two blocks; shards 2..4 of 5 hold none.
  auto r = RunBisac({"run", file, "--trials", "70", "--seed", "8", "--out", dir / "one", "--quiet"},
                    dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  for (int i = 0; i < 5; ++i) {
    r = RunBisac({"run", file, "--trials", "70", "--seed", "8", "--shard",
                  std::to_string(i) + "/5", "--out", dir / "s", "--quiet"},
                 dir.path());
    ASSERT_EQ(r.status, 0) << r.err;
  }
  r = RunBisac({"merge", dir / "s", "--out", dir / "m", "--quiet"}, dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(ReadText(dir / "m/summary.csv"), ReadText(dir / "one/summary.csv"));
}

class MergeRejectsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir("shard_bad");
    WriteText(*dir_ / "sharded.toml", kCampaign);
    // Fewer trials keep it quick: 130 trials, three blocks.
    for (int i = 0; i < 3; ++i) {
      const auto r = RunBisac({"run", *dir_ / "sharded.toml", "--trials", "130", "--shard",
                               std::to_string(i) + "/3", "--out", *dir_ / "s", "--quiet"},
                              dir_->path());
      ASSERT_EQ(r.status, 0) << r.err;
    }
    // Shard 1/3 of another campaign (another seed).
    const auto r = RunBisac({"run", *dir_ / "sharded.toml", "--trials", "130", "--seed", "6",
                             "--shard", "1/3", "--out", *dir_ / "other", "--quiet"},
                            dir_->path());
    ASSERT_EQ(r.status, 0) << r.err;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::string S(int i) { return ShardPath(*dir_ / "s", i, 3); }
  static ScratchDir* dir_;
};
ScratchDir* MergeRejectsTest::dir_ = nullptr;

TEST_F(MergeRejectsTest, AllThreeMerge) {
  const auto r = RunBisac({"merge", S(0), S(1), S(2), "--out", *dir_ / "ok", "--quiet"}, dir_->path());
  EXPECT_EQ(r.status, 0) << r.err;
}

TEST_F(MergeRejectsTest, MissingBlockNamesTheMissingShard) {
  const auto r = RunBisac({"merge", S(0), S(2), "--out", *dir_ / "m", "--quiet"}, dir_->path());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("missing"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("block 1"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("shard-1-of-3.bisacshard"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(*dir_ / "m/summary.csv"));
}

TEST_F(MergeRejectsTest, DuplicateNamesBothFiles) {
  const std::string copy = *dir_ / "copy.bisacshard";
  std::filesystem::copy_file(S(1), copy, std::filesystem::copy_options::overwrite_existing);
  const auto r = RunBisac({"merge", S(0), S(1), S(2), copy, "--out", *dir_ / "d", "--quiet"},
                          dir_->path());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("duplicate"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(copy), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(S(1)), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(*dir_ / "d/summary.csv"));
}

TEST_F(MergeRejectsTest, ForeignShardNamesIt) {
  const std::string foreign = ShardPath(*dir_ / "other", 1, 3);
  const auto r = RunBisac({"merge", S(0), foreign, S(2), "--out", *dir_ / "f", "--quiet"},
                          dir_->path());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find(foreign + ": a shard of another campaign"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(*dir_ / "f/summary.csv"));
}

TEST_F(MergeRejectsTest, TruncatedAndForeignFilesNameThemselves) {
  const std::string data = ReadText(S(2));
  const std::string cut = *dir_ / "cut.bisacshard";
  WriteText(cut, data.substr(0, data.size() - 100));
  auto r = RunBisac({"merge", S(0), S(1), cut, "--out", *dir_ / "t", "--quiet"}, dir_->path());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find(cut + ":"), std::string::npos) << r.err;
  // A flipped byte in a record: the checksum.
  std::string flipped = data;
  flipped[flipped.size() / 2] ^= 0x01;
  const std::string bad = *dir_ / "flip.bisacshard";
  WriteText(bad, flipped);
  r = RunBisac({"merge", S(0), S(1), bad, "--out", *dir_ / "t", "--quiet"}, dir_->path());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find(bad + ":"), std::string::npos) << r.err;
  const std::string text = *dir_ / "text.bisacshard";
  WriteText(text, "not a shard\n");
  r = RunBisac({"merge", S(0), text, "--out", *dir_ / "t", "--quiet"}, dir_->path());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find(text + ": not a bisac shard file"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(*dir_ / "t/summary.csv"));
}

TEST(ShardTest, BadShardSpecIsAUsageError) {
  ScratchDir dir("shard_spec");
  WriteText(dir / "c.toml", kCampaign);
  for (const char* spec : {"3/3", "1", "-1/2", "a/b", "0/0", "1/"}) {
    const auto r = RunBisac({"run", dir / "c.toml", "--shard", spec, "--out", dir / "x", "--quiet"},
                            dir.path());
    EXPECT_EQ(r.status, 2) << spec;
    EXPECT_NE(r.err.find("--shard"), std::string::npos) << r.err;
  }
  ShardSpec s;
  std::string why;
  ASSERT_TRUE(ParseShardSpec("2/7", &s, &why)) << why;
  EXPECT_EQ(s.index, 2u);
  EXPECT_EQ(s.count, 7u);
  EXPECT_TRUE(s.Has(9));
  EXPECT_FALSE(s.Has(10));
}

// In process: any distribution of the blocks, encoded and decoded, folded in
// block order, gives the one-process summary.
TEST(ShardTest, EncodedBlockPartialsFoldToTheSameSummary) {
  Campaign c;
  std::string why;
  ASSERT_TRUE(ParseCampaign(kCampaign, "sharded.toml", &c, &why)) << why;
  c.trials = 200;  // four blocks
  RunOptions o;
  CampaignSummary one;
  ASSERT_EQ(RunCampaign(c, o, &one, &why), RunStatus::kOk) << why;

  PreparedCampaign prepared;
  ASSERT_EQ(PrepareCampaign(c, o, nullptr, &prepared, &why), RunStatus::kOk) << why;
  // Blocks run in an arbitrary assignment (shard of block b: b * 7 mod 3), each
  // partial stored encoded.
  std::vector<std::vector<std::string>> encoded(prepared.points.size(),
                                                std::vector<std::string>(BlockCount(c.trials)));
  for (std::uint64_t shard = 0; shard < 3; ++shard) {
    ASSERT_EQ(RunCampaignBlocks(
                  prepared, o, [&](std::uint64_t b) { return (b * 7) % 3 == shard; }, nullptr,
                  [&](BlockPartial&& p) { EncodeBlockPartial(p, &encoded[p.point][p.block]); },
                  nullptr),
              RunStatus::kOk);
  }
  SummaryFolder folder(prepared);
  for (std::size_t pi = 0; pi < encoded.size(); ++pi) {
    for (const std::string& e : encoded[pi]) {
      ASSERT_FALSE(e.empty());
      BlockPartial p;
      ASSERT_TRUE(DecodeBlockPartial(e, prepared, &p, &why)) << why;
      ASSERT_TRUE(folder.Add(std::move(p), &why)) << why;
    }
  }
  CampaignSummary merged;
  ASSERT_TRUE(folder.Finish(&merged, &why)) << why;
  EXPECT_EQ(SummaryCsv(merged), SummaryCsv(one));
  // Out of order is refused.
  SummaryFolder strict(prepared);
  BlockPartial p;
  ASSERT_TRUE(DecodeBlockPartial(encoded[0][1], prepared, &p, &why)) << why;
  EXPECT_FALSE(strict.Add(std::move(p), &why));
  EXPECT_NE(why.find("out of order"), std::string::npos) << why;
}

// Why the shards store every block partial instead of pre-folding them: the
// merge of running moments is not associative in floating point.
TEST(ShardTest, RegroupingTheFoldChangesBitsSoBlocksAreStoredApart) {
  std::mt19937_64 rng(42);
  std::lognormal_distribution<double> dist(0.0, 2.0);
  int differ = 0;
  for (int rep = 0; rep < 200; ++rep) {
    RunningMean a, b, c;
    for (int i = 0; i < 64; ++i) a.Add(dist(rng));
    for (int i = 0; i < 64; ++i) b.Add(dist(rng));
    for (int i = 0; i < 44; ++i) c.Add(dist(rng));
    RunningMean left;   // ((0 + a) + b) + c: the one-process fold
    left.Merge(a);
    left.Merge(b);
    left.Merge(c);
    RunningMean bc = b;  // (0 + a) + (b + c): a shard pre-folding b and c
    bc.Merge(c);
    RunningMean right;
    right.Merge(a);
    right.Merge(bc);
    if (left.Mean() != right.Mean() || left.Variance() != right.Variance()) ++differ;
  }
  EXPECT_GT(differ, 0);
}

TEST(ShardTest, AccumulatorsRoundTripExactly) {
  RunningMean m;
  for (double x : {1.0, 1e-300, -3.5, 0.1, std::numeric_limits<double>::infinity(),
                   std::numeric_limits<double>::quiet_NaN()}) {
    m.Add(x);
  }
  std::string bytes;
  m.Encode(&bytes);
  std::string_view in(bytes);
  RunningMean back;
  ASSERT_TRUE(back.Decode(&in));
  EXPECT_TRUE(in.empty());
  std::string again;
  back.Encode(&again);
  EXPECT_EQ(again, bytes);
  EXPECT_EQ(back.count(), m.count());

  Histogram h = Histogram::Log10(1e-8, 1e8, 0.01);
  for (double x : {1e-9, 0.0, 1.0, 3.0, 3.0, 1e9, -1.0}) h.Add(x);
  std::string hb;
  h.Encode(&hb);
  Histogram hback = Histogram::Log10(1e-8, 1e8, 0.01);
  std::string_view hin(hb);
  ASSERT_TRUE(hback.Decode(&hin));
  EXPECT_EQ(hback.Quantile(0.5), h.Quantile(0.5));
  EXPECT_EQ(hback.count(), h.count());
  EXPECT_LT(hb.size(), 40u) << "sparse";
  Histogram other = Histogram::Linear(0.0, 1.0, 0.5);
  std::string_view hin2(hb);
  EXPECT_FALSE(other.Decode(&hin2)) << "another layout";
}

}  // namespace
}  // namespace bisac
