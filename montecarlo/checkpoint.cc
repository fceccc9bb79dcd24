#include "montecarlo/checkpoint.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "montecarlo/atomic_file.h"
#include "montecarlo/build_info.h"
#include "montecarlo/summary_writer.h"
#include "montecarlo/trial_blocks.h"

namespace bisac {
namespace {

const char* KindName(CheckpointKind kind) {
  return kind == CheckpointKind::kFold ? "fold" : "blocks";
}

// Trials x points held by decoded checkpoint records.
std::uint64_t TrialsInRecords(const std::vector<BlockPartial>& records, CheckpointKind kind,
                              std::uint64_t trials) {
  std::uint64_t n = 0;
  for (const BlockPartial& r : records) {
    n += kind == CheckpointKind::kFold
             ? TrialsInBlocks(r.block, trials)
             : std::min(kTrialBlockSize, trials - std::min(trials, r.block * kTrialBlockSize));
  }
  return n;
}

std::string Text(const nlohmann::json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

// "key X in the checkpoint, Y here" for every top-level campaign field (and
// every scenario field) that differs.
void CampaignDifferences(nlohmann::json was, nlohmann::json is, std::vector<std::string>* out) {
  for (nlohmann::json* j : {&was, &is}) {
    j->erase("source");  // places, not the experiment
    j->erase("output");
  }
  const nlohmann::json null;
  for (auto it = is.begin(); it != is.end(); ++it) {
    const nlohmann::json& old = was.contains(it.key()) ? was[it.key()] : null;
    if (old == it.value()) continue;
    if (it.key() == "scenario" && old.is_object() && it.value().is_object()) {
      for (auto f = it.value().begin(); f != it.value().end(); ++f) {
        const nlohmann::json& o = old.contains(f.key()) ? old[f.key()] : null;
        if (o != f.value()) {
          out->push_back(fmt::format("scenario.{} {} in the checkpoint, {} here", f.key(), Text(o),
                                     Text(f.value())));
        }
      }
      continue;
    }
    const std::string name = it.key() == "name" ? "campaign" : it.key();
    out->push_back(fmt::format("{} {} in the checkpoint, {} here", name, Text(old), Text(it.value())));
  }
}

// The prepared campaign of a resumed run: `campaign` with the checkpoint's
// psi and calibrations (never recalibrated); its hash must be the header's.
bool PrepareResumed(const Campaign& campaign, const ShardHeader& h, const RunOptions& options,
                    PreparedCampaign* prepared, std::string* why) {
  StoredPsi stored;
  if (!StoredPsiOf(h, &stored, why)) return false;
  PreparedCampaign pc;
  RunOptions o = options;
  o.stop = nullptr;
  if (PrepareCampaign(campaign, o, nullptr, &pc, why, &stored) != RunStatus::kOk) return false;
  const std::string hash = CampaignHash(pc);
  if (hash != h.campaign_hash) {
    if (why != nullptr) {
      *why = fmt::format("campaign hash {} in the header, {} for this run with the stored psi: the "
                         "checkpoint is corrupt", h.campaign_hash, hash);
    }
    return false;
  }
  *prepared = std::move(pc);
  return true;
}

// Reads every record of a checkpoint file (checksum and end marker checked).
bool ReadCheckpointFile(const std::string& path, const CheckpointBytes* preloaded,
                        ShardHeader* header, std::vector<std::string>* records,
                        nlohmann::json* timing, std::string* why, bool* other_version) {
  ShardReader reader;
  if (preloaded != nullptr && !preloaded->error.empty()) {
    if (why != nullptr) *why = path + ": " + preloaded->error;
    return false;
  }
  if (preloaded != nullptr ? !reader.OpenBytes(path, preloaded->bytes, why, kCheckpointMagic)
                           : !reader.Open(path, why, kCheckpointMagic)) {
    *other_version = reader.other_version();
    return false;
  }
  std::string payload;
  while (true) {
    const char tag = reader.Next(&payload, why);
    if (tag == 0) return false;
    if (tag == 'E') break;
    if (tag == 'B') records->push_back(payload);
    if (tag == 'T') *timing = nlohmann::json::parse(payload, nullptr, false);
  }
  if (!reader.header().checkpoint.is_object()) {
    if (why != nullptr) *why = path + ": header without a checkpoint state";
    return false;
  }
  *header = reader.header();
  return true;
}

// Blocks kind: the records are the shard's blocks, each once, in
// (point, block) order. Returns "" or what is wrong.
std::string CheckBlockOrder(const std::vector<BlockPartial>& records, const ShardSpec& spec,
                            std::uint64_t blocks) {
  for (std::size_t i = 0; i < records.size(); ++i) {
    const BlockPartial& r = records[i];
    const bool after = i == 0 || r.point > records[i - 1].point ||
                       (r.point == records[i - 1].point && r.block > records[i - 1].block);
    if (r.block >= blocks || !spec.Has(r.block) || !after) {
      return fmt::format("record {} (block {} of point {}) is not the shard's next block", i,
                         r.block, r.point);
    }
  }
  return "";
}

RunStatus Refuse(const std::string& path, const std::string& what, std::string* why) {
  if (why != nullptr) {
    *why = fmt::format("cannot resume from {}: {}; the checkpoint and the results in its folder "
                       "are left as they are (run without --resume to start clean)",
                       path, what);
  }
  return RunStatus::kRefused;
}

}  // namespace

std::string CheckpointFileName(const ShardSpec& spec, bool shard) {
  if (!shard) return "checkpoint.bisackpt";
  return fmt::format("shard-{}-of-{}.bisackpt", spec.index, spec.count);
}

std::string CheckpointMismatch(const ShardHeader& h, const Campaign& campaign,
                               const ShardSpec& spec, CheckpointKind kind) {
  std::vector<std::string> diffs;
  const std::string was_kind = h.checkpoint.value("kind", "");
  if (was_kind != KindName(kind)) {
    diffs.push_back(fmt::format("a checkpoint of {}, not of {}",
                                was_kind == "fold" ? "`bisac run`" : "`bisac run --shard`",
                                kind == CheckpointKind::kFold ? "`bisac run`" : "`bisac run --shard`"));
  } else if (kind == CheckpointKind::kBlocks &&
             (h.spec.index != spec.index || h.spec.count != spec.count)) {
    diffs.push_back(fmt::format("shard {}/{} in the checkpoint, {}/{} here", h.spec.index,
                                h.spec.count, spec.index, spec.count));
  }
  if (h.bisac_version != BisacVersion() || h.git_commit != GitCommit()) {
    diffs.push_back(fmt::format("bisac version {} (commit {}) in the checkpoint, {} (commit {}) here",
                                h.bisac_version, h.git_commit, BisacVersion(), GitCommit()));
  }
  if (h.build_id != BuildId()) {
    diffs.push_back(fmt::format("build id {} in the checkpoint, {} here (another build: its "
                                "sources, headers, compiler or flags differ)", h.build_id, BuildId()));
  }
  CampaignDifferences(h.checkpoint.value("campaign", nlohmann::json::object()), campaign.ToJson(),
                      &diffs);
  std::string out;
  for (const std::string& d : diffs) out += (out.empty() ? "" : "; ") + d;
  return out;
}

CheckpointBytes ReadCheckpointBytes(const std::string& path) {
  CheckpointBytes out;
  std::error_code ec;
  out.exists = !path.empty() && std::filesystem::exists(path, ec);
  if (!out.exists) return out;
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in.good() && !in.eof()) out.error = std::string("cannot read: ") + std::strerror(errno);
  out.bytes = text.str();
  return out;
}

RunStatus OpenCheckpointedRun(const Campaign& campaign, const ShardSpec& spec, CheckpointKind kind,
                              const RunOptions& options, ProgressMeter* progress,
                              PreparedCampaign* prepared, ResumedRun* resumed, std::string* why,
                              const CheckpointBytes* preloaded) {
  const CheckpointOptions& ck = options.checkpoint;
  auto log = [&](const std::string& m) {
    if (ck.log) ck.log(m);
  };
  *resumed = ResumedRun{};
  std::error_code ec;
  const bool exists = preloaded != nullptr ? preloaded->exists : std::filesystem::exists(ck.path, ec);
  if (!ck.resume || ck.path.empty() || !exists) {
    if (ck.resume) log(fmt::format("--resume: no checkpoint at {}; starting clean", ck.path));
    return PrepareCampaign(campaign, options, progress, prepared, why);
  }
  if (!options.IsValid(why)) return RunStatus::kInvalid;
  ShardHeader h;
  std::vector<std::string> payloads;
  std::string e;
  bool other_version = false;
  if (!ReadCheckpointFile(ck.path, preloaded, &h, &payloads, &resumed->timing, &e, &other_version)) {
    return Refuse(ck.path, (other_version ? "" : "damaged: ") + e, why);
  }
  const std::string diff = CheckpointMismatch(h, campaign, spec, kind);
  if (!diff.empty()) return Refuse(ck.path, "it is of another run: " + diff, why);
  PreparedCampaign pc;
  if (!PrepareResumed(campaign, h, options, &pc, &e)) return Refuse(ck.path, e, why);
  for (const std::string& p : payloads) {
    BlockPartial d;
    if (!DecodeBlockPartial(p, pc, &d, &e)) return Refuse(ck.path, "damaged: " + e, why);
    resumed->records.push_back(std::move(d));
  }
  if (kind == CheckpointKind::kBlocks) {
    e = CheckBlockOrder(resumed->records, spec, BlockCount(campaign.trials));
    if (!e.empty()) return Refuse(ck.path, "damaged: " + e, why);
  }
  const std::uint64_t n = TrialsInRecords(resumed->records, kind, campaign.trials);
  log(fmt::format("resuming from {}: recovered {} of {} trials (trials x points), {} {}",
                  ck.path, n, pc.points.size() * ShardTrials(campaign.trials, spec),
                  PsiValueText(pc.summary, pc.PointPsi()),
                  campaign.CalibratesPsi() ? "as calibrated and stored (not recomputed)" : "as given"));
  resumed->found = true;
  *prepared = std::move(pc);
  return RunStatus::kOk;
}

// --- Checkpointer ---

Checkpointer::Checkpointer(const CheckpointOptions& options, const PreparedCampaign& prepared,
                           const Campaign& campaign_as_given, const ShardSpec& spec,
                           CheckpointKind kind, int threads)
    : options_(options), last_(std::chrono::steady_clock::now()) {
  enabled_ = !options_.path.empty() && options_.every_s > 0.0;
  const Campaign& c = prepared.summary.campaign;
  trials_total_ = prepared.points.size() * ShardTrials(c.trials, spec);
  header_ = MakeShardHeader(prepared, CampaignSource{"", c.source, c.trials, c.seed}, spec, threads);
  header_.checkpoint = {{"kind", KindName(kind)},
                        {"campaign", campaign_as_given.ToJson()},
                        {"trials_done", 0},
                        {"trials_total", trials_total_}};
  if (const char* k = std::getenv("BISAC_TEST_KILL_IN_CHECKPOINT")) kill_at_write_ = std::atoi(k);
  if (!enabled_) return;
  RemoveStaleTemporaries(options_.path);  // left by a writer that was killed
}

CheckpointReport Checkpointer::Report(bool resumed, std::uint64_t recovered) const {
  CheckpointReport r;
  r.path = options_.path;
  r.resumed = resumed;
  r.trials_recovered = resumed ? recovered : 0;
  r.trials_kept = trials_kept_;
  r.trials_total = trials_total_;
  return r;
}

bool Checkpointer::Due() const {
  return enabled_ && std::chrono::duration<double>(std::chrono::steady_clock::now() - last_).count() >=
                         options_.every_s;
}

bool Checkpointer::Write(const std::vector<std::string>& records, std::uint64_t trials_done,
                         const nlohmann::json& timing) {
  if (!enabled_) return false;
  ++writes_;
  last_ = std::chrono::steady_clock::now();
  header_.checkpoint["trials_done"] = trials_done;
  std::string why;
  std::error_code ec;
  const std::filesystem::path dir = std::filesystem::path(options_.path).parent_path();
  if (!dir.empty()) std::filesystem::create_directories(dir, ec);
  ShardWriter writer;
  bool ok = !ec && writer.Open(options_.path, header_, &why, kCheckpointMagic);
  if (ec) why = "cannot create " + dir.string() + ": " + ec.message();
  for (std::size_t i = 0; ok && i < records.size(); ++i) {
    ok = writer.AddEncoded(records[i], &why);
    if (i == 0 && writes_ == kill_at_write_) std::raise(SIGKILL);  // test hook, see the header
  }
  if (ok && records.empty() && writes_ == kill_at_write_) std::raise(SIGKILL);
  ok = ok && writer.Close(timing, &why);
  if (!ok) {
    writer.Abandon();
    if (options_.log) {
      options_.log(fmt::format("warning: cannot write the checkpoint: {}; the previous one ({} "
                               "trials) is kept and the run goes on", why, trials_kept_));
    }
    return false;
  }
  trials_kept_ = trials_done;
  return true;
}

nlohmann::json TimingSoFar(std::vector<double> point_wall_s, std::size_t points, double wall_s,
                           double calibration_wall_s, const nlohmann::json& earlier) {
  point_wall_s.resize(points, 0.0);
  AddEarlierTiming(earlier, &point_wall_s, &wall_s, &calibration_wall_s);
  return {{"point_wall_s", point_wall_s}, {"wall_s", wall_s},
          {"calibration_wall_s", calibration_wall_s}};
}

std::vector<std::string> EncodeRecords(const std::vector<BlockPartial>& partials) {
  std::vector<std::string> out(partials.size());
  for (std::size_t i = 0; i < partials.size(); ++i) EncodeBlockPartial(partials[i], &out[i]);
  return out;
}

void AddEarlierTiming(const nlohmann::json& t, std::vector<double>* point_wall_s, double* wall_s,
                      double* calibration_wall_s) {
  if (!t.is_object()) return;
  const std::vector<double> w = t.value("point_wall_s", std::vector<double>{});
  for (std::size_t k = 0; k < w.size() && k < point_wall_s->size(); ++k) (*point_wall_s)[k] += w[k];
  *wall_s += t.value("wall_s", 0.0);
  *calibration_wall_s = t.value("calibration_wall_s", *calibration_wall_s);
}

bool RemoveCheckpoint(const std::string& path, std::string* why) {
  if (::unlink(path.c_str()) != 0) {
    if (errno == ENOENT) return true;
    if (why != nullptr) *why = "cannot remove " + path + ": " + std::strerror(errno);
    return false;
  }
  return SyncParentDirectory(path, why);
}

std::string ResumeCommand(int argc, char** argv) {
  std::string out;
  bool has_resume = false;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    has_resume = has_resume || a == "--resume";
    const bool plain = !a.empty() && a.find_first_not_of(
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_./=:,+-@%") == std::string::npos;
    std::string q = a;
    if (!plain) {
      q = "'";
      for (char c : a) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
      q += "'";
    }
    out += (i ? " " : "") + q;
  }
  return has_resume ? out : out + " --resume";
}

std::string InterruptedCheckpointNote(const CheckpointReport& report,
                                      const std::string& resume_command) {
  std::error_code ec;
  if (report.path.empty() || !std::filesystem::exists(report.path, ec)) {
    return "no checkpoint kept (no block had finished, or --checkpoint-every 0)";
  }
  return fmt::format("the checkpoint {} keeps {} of {} trials (trials x points); resume with:\n  {}",
                     report.path, report.trials_kept, report.trials_total, resume_command);
}

}  // namespace bisac
