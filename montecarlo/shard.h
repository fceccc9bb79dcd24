// Campaigns beyond one machine (issue 7): shard files of block partials, the
// campaign hash, and the merge.
//
// The reduction. Trials are cut into blocks of kTrialBlockSize (64); inside
// a block the per-trial results are added in trial order into a block
// partial (one SchemeStatistics per scheme); the point's total is the left
// fold  ((empty + p_0) + p_1) + ... + p_{B-1}  of the block partials in block
// order. The fold is not associative in floating point (the Chan-Welford
// merge of means rounds differently when regrouped), so a shard does NOT
// pre-fold its blocks: it stores every block partial exactly, and the merge
// replays the same left fold in block order. One process, N shards merged in
// any order, or K MPI ranks therefore perform the same floating-point
// operations in the same order and write the same bytes.
//
// Block assignment: shard I of N runs the blocks b with b mod N == I, at
// every sweep point (round robin: the shards get the same share of every
// point and of the short last block). Shards with no block (N > blocks) are
// valid and hold no records.
//
// psi = "calibrate" (every point's) or "calibrate_once": every shard
// calibrates psi itself, deterministically (calibration_seed,
// calibration_trials: the same psi to the bit in every process, whatever its
// thread count); every point's psi enters the campaign hash, so shards that
// disagree refuse to merge.
//
// The shard file, DIR/shard-I-of-N.bisacshard (binary, little endian):
//
//   "BISACSH2"                      8-byte magic (format version 2: psi per
//                                   point; version 1 files are refused)
//   varint n, n bytes               header: JSON text (see ShardHeader)
//   per record:  'B', varint n, n bytes   one block partial (EncodeBlockPartial),
//                                          in (point, block) order
//   'T', varint n, n bytes          JSON: the shard's wall times (informational)
//   'E', u64 records, u64 FNV-1a 64 of every byte before the 'E'
//
// Doubles are written as their raw IEEE-754 bits (the header's psi as
// "psi_bits", each point's as "point_psi_bits", 16 hex digits), counts as LEB128 varints, histograms sparsely
// (non-empty bins only), so the merged summary is byte-identical and a block
// costs a few tens of kB whatever the campaign's trial count. The file is
// written to a temporary name and renamed when complete.
//
// The campaign hash: FNV-1a 64 of the resolved campaign (Campaign::ToJson
// without its `source` and `output`, which name places, not the
// experiment), the psi used (its bits) and every point's, the block size, the shard format
// version, the bisac version, the git commit and the build id (BuildId(): the
// hash of the sources, compiler and flags) it was built from. Shards of
// a different campaign, psi, or bisac build refuse to merge.
#ifndef BISAC_MONTECARLO_SHARD_H_
#define BISAC_MONTECARLO_SHARD_H_

#include <cstdint>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "montecarlo/campaign.h"
#include "montecarlo/runner.h"

namespace bisac {

// "I/N": shard I (0-based) of N.
struct ShardSpec {
  std::uint64_t index = 0;
  std::uint64_t count = 1;
  bool Has(std::uint64_t block) const { return block % count == index; }
};
bool ParseShardSpec(std::string_view text, ShardSpec* spec, std::string* why);
std::string ShardFileName(const ShardSpec& spec);  // shard-I-of-N.bisacshard
// The trials of shard `spec`'s blocks at one point of `trials` trials.
std::uint64_t ShardTrials(std::uint64_t trials, const ShardSpec& spec);

// 16 hex digits. `campaign` must carry the psi used in its scenario, and
// `point_psi` every point's psi as used (PreparedCampaign::PointPsi).
std::string CampaignHash(const Campaign& campaign, const std::vector<double>& point_psi);
std::string CampaignHash(const PreparedCampaign& prepared);

// The bisac version (CMake project version).
std::string BisacVersion();

// Exact binary form of a block partial; Decode needs the prepared campaign
// (the schemes' slot counts and gamma_c).
void EncodeBlockPartial(const BlockPartial& p, std::string* out);
bool DecodeBlockPartial(std::string_view in, const PreparedCampaign& prepared,
                        BlockPartial* p, std::string* why);

// What a campaign run needs to be rebuilt by the merge: the campaign file's
// text, where it came from, and the command-line overrides.
struct CampaignSource {
  std::string text;    // the TOML text
  std::string source;  // its path, as given
  std::uint64_t trials = 0;  // after --trials
  std::uint64_t seed = 0;    // after --seed
};
// Reads `path` and applies the overrides; *campaign is what runs.
bool LoadCampaignSource(const std::string& path, std::optional<std::uint64_t> trials,
                        std::optional<std::uint64_t> seed, CampaignSource* src,
                        Campaign* campaign, std::string* why);

// The header of a shard file.
struct ShardHeader {
  std::string campaign_hash;
  ShardSpec spec;
  std::uint64_t points = 0;
  std::uint64_t blocks_per_point = 0;
  std::uint64_t schemes = 0;
  double psi = 0.0;                 // the campaign scenario's psi as used
  std::vector<double> point_psi;    // every point's psi as used
  nlohmann::json calibration;       // psi = "calibrate_once": its record; else null
  nlohmann::json point_calibrations;  // psi = "calibrate": one record per point; else null
  CampaignSource campaign;
  std::string bisac_version;
  std::string git_commit;
  std::string build_id;  // BuildId() of the writer ("none" in files from before build ids)
  int threads = 0;
  // A checkpoint's state (montecarlo/checkpoint.h); null in a shard file.
  nlohmann::json checkpoint;

  nlohmann::json ToJson() const;
  static bool FromJson(const nlohmann::json& j, ShardHeader* h, std::string* why);
};

// The header of a prepared campaign's shard (or checkpoint): its hash, counts,
// psi and calibration (run here, or stored by a checkpoint), the campaign
// source and this bisac build.
ShardHeader MakeShardHeader(const PreparedCampaign& prepared, const CampaignSource& src,
                            const ShardSpec& spec, int threads);

// Builds the prepared campaign (points, psi) of a shard header without
// running anything; checks that the rebuilt campaign has the header's hash.
bool PrepareFromHeader(const ShardHeader& h, PreparedCampaign* prepared, std::string* why);

// The psi a header stores (every point's, and the calibrations), for
// PrepareCampaign.
bool StoredPsiOf(const ShardHeader& h, StoredPsi* stored, std::string* why);

// The 8-byte magic of a shard file; a checkpoint (montecarlo/checkpoint.h)
// has the same layout under its own magic, so neither is taken for the other.
// The last character is the format version: a file of another version is
// refused with a message that says so.
inline constexpr std::string_view kShardMagic = "BISACSH2";

// Streams a shard file: header, then block partials, then the trailer.
class ShardWriter {
 public:
  ShardWriter() = default;
  ~ShardWriter();
  ShardWriter(const ShardWriter&) = delete;
  ShardWriter& operator=(const ShardWriter&) = delete;

  bool Open(const std::string& path, const ShardHeader& header, std::string* why,
            std::string_view magic = kShardMagic);
  bool Add(const BlockPartial& p, std::string* why);
  // A block record already encoded (EncodeBlockPartial).
  bool AddEncoded(std::string_view payload, std::string* why);
  // Writes the wall times and the trailer, syncs the file, renames it into
  // place and syncs the folder (the rename survives a power loss).
  bool Close(const nlohmann::json& timing, std::string* why);
  // Removes the temporary file (an interrupted or failed run).
  void Abandon();

 private:
  bool Write(std::string_view bytes, std::string* why);
  std::string path_, tmp_;
  int fd_ = -1;
  std::uint64_t hash_ = 0;
  std::uint64_t records_ = 0;
};

// Reads a file written by ShardWriter sequentially, hashing what it reads:
// the magic and header on Open, then record by record; the end marker's
// record count and checksum are checked when it is reached. Every error
// names the file.
class ShardReader {
 public:
  ShardReader() = default;
  ShardReader(const ShardReader&) = delete;  // in_ points into the object
  ShardReader& operator=(const ShardReader&) = delete;
  bool Open(const std::string& path, std::string* why, std::string_view magic = kShardMagic);
  // The same from the file's bytes, read elsewhere (MPI: rank 0 reads a
  // checkpoint once and broadcasts it); `path` names it in messages.
  bool OpenBytes(const std::string& path, std::string bytes, std::string* why,
                 std::string_view magic = kShardMagic);
  // Next record: 'B' (a block partial), 'T' (timing JSON) or 'E' (the end,
  // checked). 0 with *why on error.
  char Next(std::string* payload, std::string* why);

  const ShardHeader& header() const { return header_; }
  const std::string& path() const { return path_; }
  // Open failed on a magic of this kind but another format version.
  bool other_version() const { return other_version_; }

 private:
  bool Fail(std::string* why, const std::string& m);
  bool Read(char* p, std::size_t n);
  bool ReadBytes(std::string* out);

  bool OpenStream(std::string* why, std::string_view magic);

  std::string path_;
  std::ifstream file_;
  std::istringstream bytes_;
  std::istream* in_ = &file_;
  std::uint64_t hash_ = 0xcbf29ce484222325ull;
  std::uint64_t records_ = 0;
  ShardHeader header_;
  bool other_version_ = false;
};

// `bisac run --shard I/N`: runs the shard's blocks of `campaign` and writes
// DIR/shard-I-of-N.bisacshard. kInvalid with *why for bad input; throws
// std::runtime_error when the file cannot be written. With
// options.checkpoint.path (DIR/shard-I-of-N.bisackpt, montecarlo/checkpoint.h)
// the finished blocks are checkpointed, and with checkpoint.resume the shard
// continues from them (kRefused when the checkpoint is of another run).
RunStatus RunShard(const CampaignSource& src, const Campaign& campaign, const ShardSpec& spec,
                   const std::string& dir, const RunOptions& options, std::string* path,
                   std::string* why, CheckpointReport* report = nullptr);

// `bisac merge DIR...`: every argument is a shard file or a folder whose
// *.bisacshard files are taken. Checks that all are of one campaign (hash)
// and that every block of every point is present exactly once, folds them in
// block order and fills *summary as RunCampaign would (wall times: the sum of
// the shards'). False with *why naming the offending file.
bool MergeShards(const std::vector<std::string>& inputs, CampaignSummary* summary,
                 std::string* why);

}  // namespace bisac

#endif  // BISAC_MONTECARLO_SHARD_H_
