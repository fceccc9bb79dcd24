#include "montecarlo/shard.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include "montecarlo/atomic_file.h"
#include "montecarlo/build_info.h"
#include "montecarlo/checkpoint.h"
#include "montecarlo/byte_codec.h"
#include "montecarlo/progress.h"
#include "montecarlo/text_file.h"
#include "montecarlo/trial_blocks.h"

#ifndef BISAC_VERSION
#define BISAC_VERSION "unknown"
#endif

namespace bisac {
namespace {

constexpr int kFormatVersion = 2;  // 2: psi per point (issue 12)
constexpr const char* kExtension = ".bisacshard";

std::string Hex64(std::uint64_t v) { return fmt::format("{:016x}", v); }

bool ParseHex64(const std::string& s, std::uint64_t* v) {
  if (s.size() != 16) return false;
  std::uint64_t r = 0;
  for (char c : s) {
    r <<= 4;
    if (c >= '0' && c <= '9') r |= static_cast<std::uint64_t>(c - '0');
    else if (c >= 'a' && c <= 'f') r |= static_cast<std::uint64_t>(c - 'a' + 10);
    else return false;
  }
  *v = r;
  return true;
}

template <class M>
void PutMatrix(std::string* out, const M& m) {
  for (Eigen::Index i = 0; i < m.size(); ++i) codec::PutDouble(out, m.data()[i]);
}
template <class M>
bool GetMatrix(std::string_view* in, M* m) {
  for (Eigen::Index i = 0; i < m->size(); ++i) {
    if (!codec::GetDouble(in, m->data() + i)) return false;
  }
  return true;
}

void PutSlotRecord(std::string* out, const SlotRecord& r) {
  codec::PutVarint(out, static_cast<std::uint64_t>(r.slot));
  codec::PutDouble(out, r.t_s);
  PutMatrix(out, r.x_true);
  PutMatrix(out, r.x_pred);
  PutMatrix(out, r.m_pred);
  PutMatrix(out, r.x_hat);
  PutMatrix(out, r.m_post);
  PutMatrix(out, r.q.q1);
  PutMatrix(out, r.q.q2);
  for (double v : {r.crb_pred_m2, r.crb_true_m2, r.fim_true.pa, r.fim_true.pb, r.fim_true.pc,
                   r.snr_db, r.snr_worst_db, r.eps, r.dh_norm, r.h_hat_norm,
                   r.violation_m, r.objective_value}) {
    codec::PutDouble(out, v);
  }
  codec::PutVarint(out, static_cast<std::uint64_t>(r.sca_iters));
  codec::PutVarint(out, r.feasible ? 1 : 0);
  codec::PutVarint(out, static_cast<std::uint64_t>(r.unmet));
  codec::PutDouble(out, r.solve_us);
  codec::PutDouble(out, r.nees);
  codec::PutVarint(out, r.crb_history_m2.size());
  for (double v : r.crb_history_m2) codec::PutDouble(out, v);
}

bool GetSlotRecord(std::string_view* in, SlotRecord* r) {
  std::uint64_t feasible = 0, n_hist = 0;
  if (!codec::GetInt(in, &r->slot) || !codec::GetDouble(in, &r->t_s) ||
      !GetMatrix(in, &r->x_true) || !GetMatrix(in, &r->x_pred) || !GetMatrix(in, &r->m_pred) ||
      !GetMatrix(in, &r->x_hat) || !GetMatrix(in, &r->m_post) || !GetMatrix(in, &r->q.q1) ||
      !GetMatrix(in, &r->q.q2)) {
    return false;
  }
  for (double* v : {&r->crb_pred_m2, &r->crb_true_m2, &r->fim_true.pa, &r->fim_true.pb,
                    &r->fim_true.pc, &r->snr_db, &r->snr_worst_db, &r->eps, &r->dh_norm,
                    &r->h_hat_norm, &r->violation_m, &r->objective_value}) {
    if (!codec::GetDouble(in, v)) return false;
  }
  std::uint64_t unmet = 0;
  if (!codec::GetInt(in, &r->sca_iters) || !codec::GetVarint(in, &feasible) || feasible > 1 ||
      !codec::GetVarint(in, &unmet) || unmet > static_cast<std::uint64_t>(SlotConstraint::kSnr) ||
      !codec::GetDouble(in, &r->solve_us) || !codec::GetDouble(in, &r->nees) ||
      !codec::GetVarint(in, &n_hist) || n_hist > in->size() / 8) {
    return false;
  }
  r->feasible = feasible == 1;
  r->unmet = static_cast<SlotConstraint>(unmet);
  r->crb_history_m2.resize(static_cast<std::size_t>(n_hist));
  for (double& v : r->crb_history_m2) {
    if (!codec::GetDouble(in, &v)) return false;
  }
  return true;
}

}  // namespace

bool ParseShardSpec(std::string_view text, ShardSpec* spec, std::string* why) {
  auto fail = [&] {
    if (why != nullptr) {
      *why = fmt::format("--shard = '{}': must be I/N with integers 0 <= I < N", text);
    }
    return false;
  };
  const std::size_t slash = text.find('/');
  if (slash == std::string_view::npos || slash == 0 || slash + 1 == text.size()) return fail();
  auto parse = [](std::string_view s, std::uint64_t* v) {
    if (s.empty() || s.size() > 18) return false;
    std::uint64_t r = 0;
    for (char c : s) {
      if (c < '0' || c > '9') return false;
      r = r * 10 + static_cast<std::uint64_t>(c - '0');
    }
    *v = r;
    return true;
  };
  ShardSpec s;
  if (!parse(text.substr(0, slash), &s.index) || !parse(text.substr(slash + 1), &s.count) ||
      s.count < 1 || s.index >= s.count) {
    return fail();
  }
  *spec = s;
  return true;
}

std::uint64_t ShardTrials(std::uint64_t trials, const ShardSpec& spec) {
  std::uint64_t n = 0;
  for (std::uint64_t b = spec.index; b < BlockCount(trials); b += spec.count) {
    n += std::min(kTrialBlockSize, trials - b * kTrialBlockSize);
  }
  return n;
}

std::string ShardFileName(const ShardSpec& spec) {
  return fmt::format("shard-{}-of-{}{}", spec.index, spec.count, kExtension);
}

std::string BisacVersion() { return BISAC_VERSION; }

std::string CampaignHash(const Campaign& campaign, const std::vector<double>& point_psi) {
  nlohmann::json j = campaign.ToJson();
  j.erase("source");
  j.erase("output");
  std::string points;
  for (double psi : point_psi) points += Hex64(std::bit_cast<std::uint64_t>(psi)) + ",";
  const std::string text = fmt::format(
      "{}\npsi_bits={:016x}\npoint_psi_bits={}\nblock_size={}\nshard_format={}\nversion={}\n"
      "commit={}\nbuild={}\n",
      j.dump(), std::bit_cast<std::uint64_t>(campaign.scenario.psi), points, kTrialBlockSize,
      kFormatVersion, BisacVersion(), GitCommit(), BuildId());
  return Hex64(codec::Fnv1a64(text));
}

std::string CampaignHash(const PreparedCampaign& prepared) {
  return CampaignHash(prepared.summary.campaign, prepared.PointPsi());
}

void EncodeBlockPartial(const BlockPartial& p, std::string* out) {
  codec::PutVarint(out, p.point);
  codec::PutVarint(out, p.block);
  codec::PutVarint(out, p.schemes.size());
  for (const SchemeStatistics& s : p.schemes) s.Encode(out);
  codec::PutVarint(out, p.per_trial.size());
  for (const PerTrialRow& r : p.per_trial) {
    codec::PutVarint(out, r.point);
    codec::PutVarint(out, r.scheme);
    codec::PutVarint(out, r.trial);
    for (double v : {r.mse_pos_m2, r.mse_vel_m2ps2, r.max_err_pos_m, r.nees_mean, r.coverage,
                     r.outage}) {
      codec::PutDouble(out, v);
    }
    codec::PutVarint(out, static_cast<std::uint64_t>(r.infeasible_slots));
  }
  codec::PutVarint(out, p.traces.size());
  for (const std::vector<SlotRecord>& t : p.traces) {
    codec::PutVarint(out, t.size());
    for (const SlotRecord& r : t) PutSlotRecord(out, r);
  }
}

bool DecodeBlockPartial(std::string_view in, const PreparedCampaign& prepared, BlockPartial* p,
                        std::string* why) {
  auto fail = [&](const std::string& m) {
    if (why != nullptr) *why = "malformed block record: " + m;
    return false;
  };
  BlockPartial d;
  std::uint64_t point = 0, n_schemes = 0, n_rows = 0, n_traces = 0;
  if (!codec::GetVarint(&in, &point) || !codec::GetVarint(&in, &d.block) ||
      !codec::GetVarint(&in, &n_schemes)) {
    return fail("truncated");
  }
  if (point >= prepared.points.size()) return fail(fmt::format("point {} out of range", point));
  d.point = static_cast<std::size_t>(point);
  if (n_schemes != prepared.summary.campaign.schemes.size()) return fail("scheme count");
  const Scenario& s = prepared.points[d.point].scenario;
  for (std::uint64_t k = 0; k < n_schemes; ++k) {
    d.schemes.emplace_back(s.num_slots, s.snr_threshold_db);
    if (!d.schemes.back().Decode(&in)) return fail(fmt::format("statistics of scheme {}", k));
  }
  if (!codec::GetVarint(&in, &n_rows) || n_rows > in.size()) return fail("per-trial rows");
  d.per_trial.resize(static_cast<std::size_t>(n_rows));
  for (PerTrialRow& r : d.per_trial) {
    std::uint64_t pt = 0, sc = 0;
    if (!codec::GetVarint(&in, &pt) || !codec::GetVarint(&in, &sc) ||
        !codec::GetVarint(&in, &r.trial)) {
      return fail("per-trial row");
    }
    r.point = static_cast<std::size_t>(pt);
    r.scheme = static_cast<std::size_t>(sc);
    for (double* v : {&r.mse_pos_m2, &r.mse_vel_m2ps2, &r.max_err_pos_m, &r.nees_mean,
                      &r.coverage, &r.outage}) {
      if (!codec::GetDouble(&in, v)) return fail("per-trial row");
    }
    if (!codec::GetInt(&in, &r.infeasible_slots)) return fail("per-trial row");
    if (r.point >= prepared.points.size() || r.scheme >= n_schemes) return fail("per-trial row");
  }
  if (!codec::GetVarint(&in, &n_traces) || n_traces > n_schemes) return fail("traces");
  d.traces.resize(static_cast<std::size_t>(n_traces));
  for (std::vector<SlotRecord>& t : d.traces) {
    std::uint64_t n = 0;
    if (!codec::GetVarint(&in, &n) || n > in.size()) return fail("trace");
    t.resize(static_cast<std::size_t>(n));
    for (SlotRecord& r : t) {
      if (!GetSlotRecord(&in, &r)) return fail("trace");
    }
  }
  if (!in.empty()) return fail("trailing bytes");
  *p = std::move(d);
  return true;
}

bool LoadCampaignSource(const std::string& path, std::optional<std::uint64_t> trials,
                        std::optional<std::uint64_t> seed, CampaignSource* src,
                        Campaign* campaign, std::string* why) {
  CampaignSource s;
  if (!ReadConfigFile(path, &s.text, why)) return false;
  s.source = path;
  Campaign c;
  if (!ParseCampaign(s.text, path, &c, why)) return false;
  if (trials) c.trials = *trials;
  if (seed) c.seed = *seed;
  s.trials = c.trials;
  s.seed = c.seed;
  *src = std::move(s);
  *campaign = std::move(c);
  return true;
}

nlohmann::json ShardHeader::ToJson() const {
  nlohmann::json j;
  j["format"] = "bisac-shard";
  j["format_version"] = kFormatVersion;
  j["campaign_hash"] = campaign_hash;
  j["shard"] = spec.index;
  j["shards"] = spec.count;
  j["block_assignment"] = "round robin: blocks b with b mod shards == shard, at every point";
  j["block_size_trials"] = kTrialBlockSize;
  j["points"] = points;
  j["blocks_per_point"] = blocks_per_point;
  j["schemes"] = schemes;
  j["psi"] = psi;
  j["psi_bits"] = Hex64(std::bit_cast<std::uint64_t>(psi));
  nlohmann::json bits = nlohmann::json::array();
  for (double v : point_psi) bits.push_back(Hex64(std::bit_cast<std::uint64_t>(v)));
  j["point_psi"] = point_psi;  // informational; point_psi_bits are read back
  j["point_psi_bits"] = bits;
  j["calibration"] = calibration;
  j["point_calibrations"] = point_calibrations;
  j["campaign_toml"] = campaign.text;
  j["campaign_source"] = campaign.source;
  j["trials"] = campaign.trials;
  j["seed"] = campaign.seed;
  j["bisac_version"] = bisac_version;
  j["git_commit"] = git_commit;
  j["build_id"] = build_id;
  j["threads"] = threads;
  if (!checkpoint.is_null()) j["checkpoint"] = checkpoint;
  return j;
}

bool ShardHeader::FromJson(const nlohmann::json& j, ShardHeader* h, std::string* why) {
  try {
    if (j.at("format").get<std::string>() != "bisac-shard" ||
        j.at("format_version").get<int>() != kFormatVersion) {
      if (why != nullptr) *why = fmt::format("not a bisac shard of format version {}", kFormatVersion);
      return false;
    }
    if (j.at("block_size_trials").get<std::uint64_t>() != kTrialBlockSize) {
      if (why != nullptr) *why = "another block size";
      return false;
    }
    ShardHeader r;
    r.campaign_hash = j.at("campaign_hash").get<std::string>();
    r.spec.index = j.at("shard").get<std::uint64_t>();
    r.spec.count = j.at("shards").get<std::uint64_t>();
    r.points = j.at("points").get<std::uint64_t>();
    r.blocks_per_point = j.at("blocks_per_point").get<std::uint64_t>();
    r.schemes = j.at("schemes").get<std::uint64_t>();
    std::uint64_t bits = 0;
    if (!ParseHex64(j.at("psi_bits").get<std::string>(), &bits)) {
      if (why != nullptr) *why = "psi_bits: not 16 hex digits";
      return false;
    }
    r.psi = std::bit_cast<double>(bits);
    for (const nlohmann::json& b : j.at("point_psi_bits")) {
      if (!ParseHex64(b.get<std::string>(), &bits)) {
        if (why != nullptr) *why = "point_psi_bits: not 16 hex digits";
        return false;
      }
      r.point_psi.push_back(std::bit_cast<double>(bits));
    }
    r.calibration = j.at("calibration");
    r.point_calibrations = j.at("point_calibrations");
    r.campaign.text = j.at("campaign_toml").get<std::string>();
    r.campaign.source = j.at("campaign_source").get<std::string>();
    r.campaign.trials = j.at("trials").get<std::uint64_t>();
    r.campaign.seed = j.at("seed").get<std::uint64_t>();
    r.bisac_version = j.at("bisac_version").get<std::string>();
    r.git_commit = j.at("git_commit").get<std::string>();
    r.build_id = j.value("build_id", std::string("none"));
    r.threads = j.at("threads").get<int>();
    r.checkpoint = j.value("checkpoint", nlohmann::json());
    if (r.spec.count < 1 || r.spec.index >= r.spec.count) {
      if (why != nullptr) *why = "shard index out of range";
      return false;
    }
    *h = std::move(r);
    return true;
  } catch (const nlohmann::json::exception& e) {
    if (why != nullptr) *why = e.what();
    return false;
  }
}

ShardHeader MakeShardHeader(const PreparedCampaign& prepared, const CampaignSource& src,
                            const ShardSpec& spec, int threads) {
  const CampaignSummary& s = prepared.summary;
  ShardHeader h;
  h.campaign_hash = CampaignHash(prepared);
  h.spec = spec;
  h.points = prepared.points.size();
  h.blocks_per_point = BlockCount(s.campaign.trials);
  h.schemes = s.campaign.schemes.size();
  h.psi = s.campaign.scenario.psi;
  h.point_psi = prepared.PointPsi();
  if (s.calibration) h.calibration = s.calibration->ToJson();
  if (!s.point_calibrations.empty()) {
    h.point_calibrations = nlohmann::json::array();
    for (const PsiCalibration& c : s.point_calibrations) h.point_calibrations.push_back(c.ToJson());
  }
  h.campaign = src;
  h.bisac_version = BisacVersion();
  h.git_commit = GitCommit();
  h.build_id = BuildId();
  h.threads = threads;
  return h;
}

bool StoredPsiOf(const ShardHeader& h, StoredPsi* stored, std::string* why) {
  StoredPsi out;
  out.base_psi = h.psi;
  out.point_psi = h.point_psi;
  if (!h.calibration.is_null()) {
    PsiCalibration c;
    if (!PsiCalibration::FromJson(h.calibration, &c, why)) return false;
    out.once = std::move(c);
  }
  if (h.point_calibrations.is_array()) {
    for (const nlohmann::json& j : h.point_calibrations) {
      PsiCalibration c;
      if (!PsiCalibration::FromJson(j, &c, why)) return false;
      out.points.push_back(std::move(c));
    }
  }
  *stored = std::move(out);
  return true;
}

bool PrepareFromHeader(const ShardHeader& h, PreparedCampaign* prepared, std::string* why) {
  Campaign c;
  if (!ParseCampaign(h.campaign.text, h.campaign.source, &c, why)) return false;
  c.trials = h.campaign.trials;
  c.seed = h.campaign.seed;
  StoredPsi stored;
  if (!StoredPsiOf(h, &stored, why)) return false;
  PreparedCampaign pc;
  if (PrepareCampaign(c, RunOptions{}, nullptr, &pc, why, &stored) != RunStatus::kOk) return false;
  const std::string hash = CampaignHash(pc);
  if (hash != h.campaign_hash) {
    if (why != nullptr) {
      *why = fmt::format(
          "campaign hash {} does not match the rebuilt campaign's {} (written by another bisac "
          "build: version {}, commit {}, build id {}; this is version {}, commit {}, build id {})",
          h.campaign_hash, hash, h.bisac_version, h.git_commit, h.build_id, BisacVersion(),
          GitCommit(), BuildId());
    }
    return false;
  }
  if (pc.points.size() != h.points || BlockCount(c.trials) != h.blocks_per_point ||
      c.schemes.size() != h.schemes) {
    if (why != nullptr) *why = "header counts do not match the campaign";
    return false;
  }
  *prepared = std::move(pc);
  return true;
}

// --- ShardReader ---

bool ShardReader::Open(const std::string& path, std::string* why, std::string_view magic) {
  path_ = path;
  file_.open(path, std::ios::binary);
  in_ = &file_;
  if (!file_) return Fail(why, "cannot open: " + std::string(std::strerror(errno)));
  return OpenStream(why, magic);
}

bool ShardReader::OpenBytes(const std::string& path, std::string bytes, std::string* why,
                            std::string_view magic) {
  path_ = path;
  bytes_.str(std::move(bytes));
  in_ = &bytes_;
  return OpenStream(why, magic);
}

bool ShardReader::OpenStream(std::string* why, std::string_view magic) {
  std::string head(8, '\0');
  if (!Read(head.data(), 8) || head != magic) {
    if (head.compare(0, 7, magic.substr(0, 7)) == 0) {
      other_version_ = true;
      return Fail(why, fmt::format(
                           "format {} was written by an older or newer bisac; this build reads {} "
                           "(format 2 and later keep every sweep point's psi): run it again "
                           "with this build",
                           head, magic));
    }
    return Fail(why, magic == kShardMagic ? "not a bisac shard file (bad magic)"
                                          : "bad magic: not a file of this kind (truncated?)");
  }
  std::string header;
  if (!ReadBytes(&header)) return Fail(why, "truncated header");
  nlohmann::json j = nlohmann::json::parse(header, nullptr, false);
  if (j.is_discarded()) return Fail(why, "header is not JSON");
  std::string inner;
  if (!ShardHeader::FromJson(j, &header_, &inner)) return Fail(why, "header: " + inner);
  return true;
}

char ShardReader::Next(std::string* payload, std::string* why) {
  const std::uint64_t before = hash_;
  char tag = 0;
  if (!Read(&tag, 1)) return Fail(why, "truncated: no end marker (an unfinished shard?)"), 0;
  if (tag == 'E') {
    std::string tail(16, '\0');
    if (!in_->read(tail.data(), 16)) return Fail(why, "truncated end marker"), 0;
    std::string_view v(tail);
    std::uint64_t records = 0, hash = 0;
    codec::GetU64(&v, &records);
    codec::GetU64(&v, &hash);
    if (hash != before) return Fail(why, "checksum mismatch: the file is corrupt"), 0;
    if (records != records_) {
      return Fail(why, fmt::format("{} records, the end marker says {}", records_, records)), 0;
    }
    if (in_->peek() != std::char_traits<char>::eof()) {
      return Fail(why, "bytes after the end marker"), 0;
    }
    return 'E';
  }
  if (tag != 'B' && tag != 'T') return Fail(why, fmt::format("bad record tag {}", int(tag))), 0;
  if (!ReadBytes(payload)) return Fail(why, "truncated record"), 0;
  if (tag == 'B') ++records_;
  return tag;
}

bool ShardReader::Fail(std::string* why, const std::string& m) {
  if (why != nullptr) *why = path_ + ": " + m;
  return false;
}

bool ShardReader::Read(char* p, std::size_t n) {
  if (!in_->read(p, static_cast<std::streamsize>(n))) return false;
  hash_ = codec::Fnv1a64(std::string_view(p, n), hash_);
  return true;
}

bool ShardReader::ReadBytes(std::string* out) {
  std::uint64_t n = 0;
  int shift = 0;
  while (true) {
    char c = 0;
    if (shift > 63 || !Read(&c, 1)) return false;
    const auto b = static_cast<unsigned char>(c);
    n |= static_cast<std::uint64_t>(b & 0x7f) << shift;
    shift += 7;
    if ((b & 0x80) == 0) break;
  }
  if (n > (std::uint64_t{1} << 34)) return false;
  out->resize(static_cast<std::size_t>(n));
  return n == 0 || Read(out->data(), out->size());
}

// --- ShardWriter ---

ShardWriter::~ShardWriter() { Abandon(); }

bool ShardWriter::Write(std::string_view bytes, std::string* why) {
  hash_ = codec::Fnv1a64(bytes, hash_);
  const char* p = bytes.data();
  std::size_t left = bytes.size();
  while (left > 0) {
    const ssize_t n = ::write(fd_, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (why != nullptr) *why = "cannot write " + tmp_ + ": " + std::strerror(errno);
      return false;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  return true;
}

bool ShardWriter::Open(const std::string& path, const ShardHeader& header, std::string* why,
                       std::string_view magic) {
  path_ = path;
  tmp_ = path + ".tmp." + std::to_string(::getpid());
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    if (why != nullptr) *why = "cannot create " + tmp_ + ": " + std::strerror(errno);
    return false;
  }
  hash_ = 0xcbf29ce484222325ull;
  records_ = 0;
  std::string head(magic.substr(0, 8));
  codec::PutString(&head, header.ToJson().dump());
  return Write(head, why);
}

bool ShardWriter::Add(const BlockPartial& p, std::string* why) {
  std::string payload;
  EncodeBlockPartial(p, &payload);
  return AddEncoded(payload, why);
}

bool ShardWriter::AddEncoded(std::string_view payload, std::string* why) {
  std::string rec(1, 'B');
  codec::PutString(&rec, payload);
  ++records_;
  return Write(rec, why);
}

bool ShardWriter::Close(const nlohmann::json& timing, std::string* why) {
  std::string rec(1, 'T');
  codec::PutString(&rec, timing.dump());
  if (!Write(rec, why)) return false;
  std::string end(1, 'E');
  codec::PutU64(&end, records_);
  codec::PutU64(&end, hash_);  // every byte before the 'E'
  if (!Write(end, why)) return false;
  if (::fsync(fd_) != 0) {
    if (why != nullptr) *why = "cannot sync " + tmp_ + ": " + std::strerror(errno);
    return false;
  }
  if (::close(fd_) != 0) {
    fd_ = -1;
    if (why != nullptr) *why = "cannot close " + tmp_ + ": " + std::strerror(errno);
    return false;
  }
  fd_ = -1;
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    if (why != nullptr) *why = "cannot rename " + tmp_ + " to " + path_ + ": " + std::strerror(errno);
    return false;
  }
  tmp_.clear();
  return SyncParentDirectory(path_, why);
}

void ShardWriter::Abandon() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!tmp_.empty()) ::unlink(tmp_.c_str());
  tmp_.clear();
}

// --- run --shard ---

RunStatus RunShard(const CampaignSource& src, const Campaign& campaign, const ShardSpec& spec,
                   const std::string& dir, const RunOptions& options, std::string* path,
                   std::string* why, CheckpointReport* report) {
  const auto start = std::chrono::steady_clock::now();
  if (!campaign.IsValid(why)) return RunStatus::kInvalid;
  std::vector<SweepPoint> planned_points;
  if (!campaign.Points(&planned_points, why)) return RunStatus::kInvalid;
  ProgressMeter progress(options.progress,
                         planned_points.size() * ShardTrials(campaign.trials, spec) *
                                 campaign.schemes.size() +
                             PlannedCalibrationEpisodes(campaign),
                         options.progress_every_s);
  PreparedCampaign prepared;
  ResumedRun resumed;
  RunStatus st = OpenCheckpointedRun(campaign, spec, CheckpointKind::kBlocks, options, &progress,
                                     &prepared, &resumed, why);
  if (st != RunStatus::kOk) return st;

  const ShardHeader h = MakeShardHeader(prepared, src, spec, options.threads);

  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create " + dir + ": " + ec.message());
  const std::string file = (std::filesystem::path(dir) / ShardFileName(spec)).string();
  RemoveStaleTemporaries(file);  // a shard killed before its rename
  ShardWriter writer;
  std::string err;
  if (!writer.Open(file, h, &err)) throw std::runtime_error(err);
  // The finished blocks (encoded), the checkpoint's records; a resumed
  // shard starts with the recovered ones.
  std::vector<std::string> done;
  std::uint64_t trials_done = 0;
  BlockPosition from;
  auto keep = [&](const BlockPartial& p) {
    done.emplace_back();
    EncodeBlockPartial(p, &done.back());
    if (!writer.AddEncoded(done.back(), &err)) throw std::runtime_error(err);
    trials_done += std::min(kTrialBlockSize, campaign.trials - p.block * kTrialBlockSize);
    from = {p.point, p.block + 1};
  };
  for (const BlockPartial& p : resumed.records) keep(p);
  const std::uint64_t recovered = trials_done;
  Checkpointer checkpoint(options.checkpoint, prepared, campaign, spec, CheckpointKind::kBlocks,
                          options.threads);
  checkpoint.set_trials_kept(trials_done);
  std::vector<double> wall;
  auto seconds = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  auto write = [&] {
    checkpoint.Write(done, trials_done,
                     TimingSoFar(wall, prepared.points.size(), seconds(),
                                 prepared.summary.calibration_wall_s, resumed.timing));
  };
  if (checkpoint.enabled() && prepared.summary.Calibrated()) write();
  st = RunCampaignBlocks(
      prepared, options, [&](std::uint64_t b) { return spec.Has(b); }, &progress,
      [&](BlockPartial&& p) {
        keep(p);
        if (checkpoint.Due()) write();
      },
      &wall, from);
  progress.Finish();
  if (st == RunStatus::kInterrupted && checkpoint.enabled() &&
      (!done.empty() || prepared.summary.Calibrated())) {
    write();
  }
  if (report != nullptr) *report = checkpoint.Report(resumed.found, recovered);
  if (st != RunStatus::kOk) {
    writer.Abandon();
    return st;
  }
  const nlohmann::json timing = TimingSoFar(wall, prepared.points.size(), seconds(),
                                            prepared.summary.calibration_wall_s, resumed.timing);
  if (!writer.Close(timing, &err)) throw std::runtime_error(err);
  if (!options.checkpoint.path.empty() && !RemoveCheckpoint(options.checkpoint.path, &err)) {
    throw std::runtime_error(err);
  }
  if (path != nullptr) *path = file;
  return RunStatus::kOk;
}

// --- merge ---

bool MergeShards(const std::vector<std::string>& inputs, CampaignSummary* summary,
                 std::string* why) {
  auto fail = [&](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  // The files: each argument, or the *.bisacshard files of a folder.
  std::vector<std::string> files;
  for (const std::string& in : inputs) {
    std::error_code ec;
    if (std::filesystem::is_directory(in, ec)) {
      std::vector<std::string> found;
      for (const auto& e : std::filesystem::directory_iterator(in, ec)) {
        if (e.is_regular_file() && e.path().extension() == kExtension) {
          found.push_back(e.path().string());
        }
      }
      if (ec) return fail(in + ": cannot list: " + ec.message());
      if (found.empty()) return fail(in + ": no *.bisacshard file in this folder");
      std::sort(found.begin(), found.end());
      files.insert(files.end(), found.begin(), found.end());
    } else if (std::filesystem::exists(in, ec)) {
      files.push_back(in);
    } else {
      return fail(in + ": no such file or folder");
    }
  }
  if (files.empty()) return fail("no shard files given");

  std::vector<std::unique_ptr<ShardReader>> readers;
  for (const std::string& f : files) {
    auto r = std::make_unique<ShardReader>();
    if (!r->Open(f, why)) return false;
    readers.push_back(std::move(r));
  }
  const ShardHeader& first = readers[0]->header();
  for (std::size_t i = 1; i < readers.size(); ++i) {
    const ShardHeader& h = readers[i]->header();
    if (h.build_id != first.build_id) {
      return fail(fmt::format("{}: a shard of another build: build id {} in it, {} in {} (each "
                              "build id hashes the sources, compiler and flags of the bisac "
                              "that wrote the shard; run every shard with one build)",
                              files[i], h.build_id, first.build_id, files[0]));
    }
    if (h.campaign_hash != first.campaign_hash) {
      return fail(fmt::format(
          "{}: a shard of another campaign: campaign hash {} (campaign '{}', {} trials, seed {}, "
          "psi {:.17g}, bisac {} commit {}) differs from {} of {} (campaign '{}', {} trials, "
          "seed {}, psi {:.17g}, bisac {} commit {})",
          files[i], h.campaign_hash, h.campaign.source, h.campaign.trials, h.campaign.seed, h.psi,
          h.bisac_version, h.git_commit, first.campaign_hash, files[0], first.campaign.source,
          first.campaign.trials, first.campaign.seed, first.psi, first.bisac_version,
          first.git_commit));
    }
  }
  PreparedCampaign prepared;
  {
    std::string inner;
    if (!PrepareFromHeader(first, &prepared, &inner)) return fail(files[0] + ": " + inner);
  }

  // Every block exactly once.
  const std::uint64_t blocks = first.blocks_per_point;
  std::vector<int> owner(static_cast<std::size_t>(blocks), -1);
  for (std::size_t i = 0; i < readers.size(); ++i) {
    const ShardSpec& s = readers[i]->header().spec;
    for (std::uint64_t b = s.index; b < blocks; b += s.count) {
      const int prev = owner[static_cast<std::size_t>(b)];
      if (prev >= 0) {
        return fail(fmt::format("{}: duplicate: block {} (trials {}..{}) is also in {} (shard "
                                "{}/{} and shard {}/{})",
                                files[i], b, b * kTrialBlockSize,
                                std::min(blocks * kTrialBlockSize, (b + 1) * kTrialBlockSize) - 1,
                                files[static_cast<std::size_t>(prev)], s.index, s.count,
                                readers[static_cast<std::size_t>(prev)]->header().spec.index,
                                readers[static_cast<std::size_t>(prev)]->header().spec.count));
      }
      owner[static_cast<std::size_t>(b)] = static_cast<int>(i);
    }
  }
  for (std::uint64_t b = 0; b < blocks; ++b) {
    if (owner[static_cast<std::size_t>(b)] < 0) {
      // Name the shard that should hold it, by the count the others use.
      const std::uint64_t n = first.spec.count;
      const ShardSpec want{b % n, n};
      return fail(fmt::format("missing: block {} (trials {}..) is in none of the {} shard file(s) "
                              "given; expected in {} (shard {}/{}) of campaign hash {}",
                              b, b * kTrialBlockSize, files.size(), ShardFileName(want),
                              want.index, want.count, first.campaign_hash));
    }
  }

  // The fold, in (point, block) order; each file is read sequentially.
  SummaryFolder folder(prepared);
  std::string payload;
  for (std::size_t pi = 0; pi < prepared.points.size(); ++pi) {
    for (std::uint64_t b = 0; b < blocks; ++b) {
      ShardReader& r = *readers[static_cast<std::size_t>(owner[static_cast<std::size_t>(b)])];
      const char tag = r.Next(&payload, why);
      if (tag == 0) return false;
      if (tag != 'B') {
        return fail(fmt::format("{}: ends before block {} of point {}", r.path(), b, pi));
      }
      BlockPartial p;
      std::string inner;
      if (!DecodeBlockPartial(payload, prepared, &p, &inner)) return fail(r.path() + ": " + inner);
      if (p.point != pi || p.block != b) {
        return fail(fmt::format("{}: holds block {} of point {} where block {} of point {} was "
                                "expected",
                                r.path(), p.block, p.point, b, pi));
      }
      if (!folder.Add(std::move(p), &inner)) return fail(r.path() + ": " + inner);
    }
  }
  // The ends: timing, then the checked end marker.
  std::vector<double> wall(prepared.points.size(), 0.0);
  double wall_s = 0.0, calibration_wall_s = 0.0;
  nlohmann::json shard_list = nlohmann::json::array();
  for (std::size_t i = 0; i < readers.size(); ++i) {
    ShardReader& r = *readers[i];
    char tag = r.Next(&payload, why);
    if (tag == 0) return false;
    double shard_wall = 0.0;
    if (tag == 'T') {
      const nlohmann::json t = nlohmann::json::parse(payload, nullptr, false);
      if (!t.is_discarded()) {
        const std::vector<double> w = t.value("point_wall_s", std::vector<double>{});
        for (std::size_t k = 0; k < w.size() && k < wall.size(); ++k) wall[k] += w[k];
        shard_wall = t.value("wall_s", 0.0);
        wall_s += shard_wall;
        calibration_wall_s += t.value("calibration_wall_s", 0.0);
      }
      tag = r.Next(&payload, why);
      if (tag == 0) return false;
    }
    if (tag != 'E') return fail(r.path() + ": more block records than its shard holds");
    shard_list.push_back({{"file", files[i]},
                          {"shard", fmt::format("{}/{}", r.header().spec.index,
                                                r.header().spec.count)},
                          {"threads", r.header().threads},
                          {"wall_s", shard_wall}});
  }
  CampaignSummary out;
  if (!folder.Finish(&out, why)) return false;
  for (std::size_t k = 0; k < out.points.size(); ++k) out.points[k].wall_s = wall[k];
  out.wall_s = wall_s;
  out.calibration_wall_s = calibration_wall_s;
  out.threads = first.threads;
  out.distribution = {
      {"mode", "merge"},
      {"campaign_hash", first.campaign_hash},
      {"block_assignment", "round robin: shard I of N runs blocks b with b mod N == I"},
      {"shards", shard_list},
      {"timing_note", "timing.csv: solver times are folded from the shards' statistics; "
                      "point_wall_s and wall_time_s are sums over the shards (machine time, "
                      "not elapsed time); threads is shard 0's (see shards)"}};
  *summary = std::move(out);
  return true;
}

}  // namespace bisac
