#include "montecarlo/campaign.h"

#include <algorithm>
#include <cctype>
#include <limits>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "core/planner_registry.h"
#include "montecarlo/scenario_file.h"
#include "montecarlo/text_file.h"

namespace bisac {
namespace {

constexpr std::int64_t kMaxTrials = 1'000'000'000;

std::string NodeText(const toml::node& n) {
  std::ostringstream os;
  n.visit([&os](const auto& v) { os << v; });
  return os.str();
}

int LineOf(const toml::node& n) { return static_cast<int>(n.source().begin.line); }

const FieldInfo* FindFieldInfo(std::string_view key) {
  for (const FieldInfo& f : ScenarioFields()) {
    if (f.name == key) return &f;
  }
  return nullptr;
}

// The entries of a table in file order (toml++ tables are sorted by key).
struct Entry {
  std::string key;
  const toml::node* node;
  int line;
  int column;
};
std::vector<Entry> InFileOrder(const toml::table& t) {
  std::vector<Entry> v;
  for (const auto& [k, n] : t) {
    v.push_back({std::string(k.str()), &n, static_cast<int>(k.source().begin.line),
                 static_cast<int>(k.source().begin.column)});
  }
  std::sort(v.begin(), v.end(), [](const Entry& a, const Entry& b) {
    return a.line != b.line ? a.line < b.line : a.column < b.column;
  });
  return v;
}

// The field a Scenario::IsValid message is about ("field = value: rule").
std::string FieldOfMessage(const std::string& msg) {
  const std::size_t eq = msg.find(" = ");
  return eq == std::string::npos ? std::string() : msg.substr(0, eq);
}

class Parser {
 public:
  Parser(const std::string& source, Campaign* c, std::string* why)
      : source_(source), c_(c), why_(why) {}

  bool Fail(int line, const std::string& msg) {
    if (why_ != nullptr) *why_ = fmt::format("{}:{}: {}", source_, line, msg);
    return false;
  }

  bool Integer(const Entry& e, std::int64_t lo, std::int64_t hi, std::int64_t* out) {
    if (!e.node->is_integer()) {
      return Fail(e.line, fmt::format("{} = {}: must be an integer in [{}, {}]", e.key,
                                      NodeText(*e.node), lo, hi));
    }
    const std::int64_t v = *e.node->value<std::int64_t>();
    if (v < lo || v > hi) {
      return Fail(e.line, fmt::format("{} = {}: must be an integer in [{}, {}]", e.key, v, lo, hi));
    }
    *out = v;
    return true;
  }

  // psi_confidence (SPEC section 3): a number in (0, 1), only where psi is
  // calibrated on psi's own bound.
  bool PsiConfidence(const Entry& e) {
    const std::optional<double> v = e.node->value<double>();
    if (!e.node->is_number() || !v || !(*v > 0.0 && *v < 1.0)) {
      return Fail(e.line, fmt::format("psi_confidence = {}: must be a number in (0, 1), the "
                                      "confidence of the coverage's lower bound",
                                      NodeText(*e.node)));
    }
    if (c_->scenario.channel_error_bound != ChannelErrorBound::kPsi) {
      return Fail(e.line, fmt::format("psi_confidence = {}: scenario.channel_error_bound = "
                                      "\"per_slot\" uses no psi, so there is none to calibrate "
                                      "with a confidence", *v));
    }
    if (!c_->CalibratesPsi()) {
      return Fail(e.line, fmt::format("psi_confidence = {}: needs psi = \"calibrate\" or "
                                      "\"calibrate_once\" (a given psi is not calibrated, so "
                                      "it has no coverage bound to meet)", *v));
    }
    c_->psi_confidence = *v;
    return true;
  }

  bool Run(const toml::table& root) {
    static const std::set<std::string> kKeys = {
        "name", "trials", "seed", "psi", "calibration_trials", "calibration_seed",
        "schemes", "output", "per_trial", "scenario", "sweep", "psi_confidence"};
    const std::vector<Entry> entries = InFileOrder(root);
    std::map<std::string, Entry> by_key;
    for (const Entry& e : entries) {
      if (kKeys.count(e.key) == 0) {
        return Fail(e.line, fmt::format(
                                "unknown key '{}' (allowed: name, trials, seed, psi, "
                                "calibration_trials, calibration_seed, schemes, output, "
                                "per_trial, psi_confidence, [scenario], [sweep])",
                                e.key));
      }
      by_key.emplace(e.key, e);
    }
    auto get = [&](const char* k) -> const Entry* {
      auto it = by_key.find(k);
      return it == by_key.end() ? nullptr : &it->second;
    };

    // [scenario] first: the base the sweep values are checked against.
    int scenario_psi_line = 0;
    if (const Entry* e = get("scenario")) {
      const toml::table* t = e->node->as_table();
      if (t == nullptr) {
        return Fail(e->line, fmt::format("scenario = {}: must be a table [scenario]",
                                         NodeText(*e->node)));
      }
      std::map<std::string, int> lines;
      for (const Entry& f : InFileOrder(*t)) {
        std::string inner;
        if (!SetScenarioField(f.key, *f.node, &c_->scenario, &inner)) {
          return Fail(f.line, (inner.rfind("unknown key", 0) == 0 ? "[scenario] " : "scenario.") + inner);
        }
        lines[f.key] = f.line;
      }
      std::string inner;
      if (!c_->scenario.IsValid(&inner)) {
        // The line of the field the message is about; when that field was
        // not set here (a cross-field rule), of a field the message names.
        int line = e->line;
        const auto it = lines.find(FieldOfMessage(inner));
        if (it != lines.end()) {
          line = it->second;
        } else {
          for (const auto& [key, l] : lines) {
            if (inner.find(key) != std::string::npos) line = l;
          }
        }
        return Fail(line, "scenario." + inner);
      }
      if (lines.count("psi")) scenario_psi_line = lines["psi"];
    }

    if (const Entry* e = get("name")) {
      const std::optional<std::string> v = e->node->value<std::string>();
      const bool ok = e->node->is_string() && v && !v->empty() &&
                      std::all_of(v->begin(), v->end(), [](char ch) {
                        return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' ||
                               ch == '-' || ch == '.';
                      });
      if (!ok) {
        return Fail(e->line, fmt::format("name = {}: must be a non-empty string of letters, "
                                         "digits, '_', '-', '.'",
                                         NodeText(*e->node)));
      }
      c_->name = *v;
    }
    std::int64_t v = 0;
    if (const Entry* e = get("trials")) {
      if (!Integer(*e, 1, kMaxTrials, &v)) return false;
      c_->trials = static_cast<std::uint64_t>(v);
    }
    if (const Entry* e = get("seed")) {
      if (!Integer(*e, 0, std::numeric_limits<std::int64_t>::max(), &v)) return false;
      c_->seed = static_cast<std::uint64_t>(v);
    }
    if (const Entry* e = get("calibration_trials")) {
      if (!Integer(*e, 1, kMaxTrials, &v)) return false;
      c_->calibration_trials = static_cast<std::uint64_t>(v);
    }
    if (const Entry* e = get("calibration_seed")) {
      if (!Integer(*e, 0, std::numeric_limits<std::int64_t>::max(), &v)) return false;
      c_->calibration_seed = static_cast<std::uint64_t>(v);
    }
    if (const Entry* e = get("psi")) {
      if (scenario_psi_line != 0) {
        return Fail(e->line, fmt::format("psi: given twice, here and in [scenario] (line {})",
                                         scenario_psi_line));
      }
      const std::optional<std::string> text = e->node->value<std::string>();
      if (e->node->is_string() && (*text == "calibrate" || *text == "calibrate_once")) {
        c_->psi_mode = *text == "calibrate" ? PsiMode::kCalibratePerPoint : PsiMode::kCalibrateOnce;
        if (c_->scenario.channel_error_bound != ChannelErrorBound::kPsi) {
          return Fail(e->line, fmt::format("psi = \"{}\": needs scenario.channel_error_bound = "
                                           "\"psi\" (per_slot does not use psi)", *text));
        }
      } else if (e->node->is_number() && std::isfinite(*e->node->value<double>()) &&
                 *e->node->value<double>() >= 0.0) {
        c_->scenario.psi = *e->node->value<double>();
      } else {
        return Fail(e->line, fmt::format("psi = {}: must be a number >= 0, \"calibrate\" (at "
                                         "every sweep point) or \"calibrate_once\" (on the base "
                                         "scenario)",
                                         NodeText(*e->node)));
      }
    }
    if (const Entry* e = get("psi_confidence")) {
      if (!PsiConfidence(*e)) return false;
    }
    if (const Entry* e = get("schemes")) {
      const toml::array* a = e->node->as_array();
      if (a == nullptr || a->empty()) {
        return Fail(e->line, fmt::format("schemes = {}: must be a non-empty array of "
                                         "scheme labels ({})",
                                         NodeText(*e->node), fmt::join(PlannerNames(), ", ")));
      }
      std::set<std::string> seen;
      for (const toml::node& n : *a) {
        SchemeConfig sc;
        const std::optional<std::string> label = n.value<std::string>();
        if (!n.is_string() || !ParseSchemeLabel(*label, &sc)) {
          return Fail(LineOf(n), fmt::format("schemes: {} is not a scheme label ({})",
                                             NodeText(n), fmt::join(PlannerNames(), ", ")));
        }
        if (!seen.insert(*label).second) {
          return Fail(LineOf(n), fmt::format("schemes: \"{}\" is listed twice", *label));
        }
        c_->schemes.push_back(sc);
      }
    } else {
      for (const std::string& l : SchemeLabels()) {
        SchemeConfig sc;
        ParseSchemeLabel(l, &sc);
        c_->schemes.push_back(sc);
      }
    }
    if (const Entry* e = get("output")) {
      const std::optional<std::string> o = e->node->value<std::string>();
      if (!e->node->is_string() || !o || o->empty()) {
        return Fail(e->line, fmt::format("output = {}: must be a non-empty string (a folder)",
                                         NodeText(*e->node)));
      }
      c_->output_dir = *o;
    }
    if (const Entry* e = get("per_trial")) {
      if (!e->node->is_boolean()) {
        return Fail(e->line, fmt::format("per_trial = {}: must be true or false",
                                         NodeText(*e->node)));
      }
      c_->per_trial = *e->node->value<bool>();
    }
    if (const Entry* e = get("sweep")) {
      if (!Sweep(*e)) return false;
    }
    if (c_->output_dir.empty()) c_->output_dir = "results/" + c_->name;
    // Combinations of individually valid values can still be invalid.
    std::vector<SweepPoint> points;
    std::string inner;
    if (!c_->Points(&points, &inner)) {
      // Name the line of the axis the failing field is (or else the last axis).
      const std::size_t colon = inner.find("): ");
      const std::string field =
          FieldOfMessage(colon == std::string::npos ? inner : inner.substr(colon + 3));
      int line = c_->sweeps.empty() ? 1 : c_->sweeps.back().line;
      for (const SweepAxis& a : c_->sweeps) {
        if (a.key == field) line = a.line;
      }
      return Fail(line, inner);
    }
    return true;
  }

  bool Sweep(const Entry& e) {
    const toml::table* t = e.node->as_table();
    if (t == nullptr) {
      return Fail(e.line, fmt::format("sweep = {}: must be a table [sweep]", NodeText(*e.node)));
    }
    for (const Entry& f : InFileOrder(*t)) {
      const FieldInfo* info = FindFieldInfo(f.key);
      if (info == nullptr) {
        return Fail(f.line, fmt::format("sweep.{}: unknown key: not a scenario field "
                                        "(see core/scenario.h)",
                                        f.key));
      }
      if (info->kind == FieldKind::kVec2) {
        return Fail(f.line, fmt::format("sweep.{}: an [x, y] field cannot be swept", f.key));
      }
      if (f.key == "psi" && c_->CalibratesPsi()) {
        return Fail(f.line, fmt::format("sweep.psi: cannot sweep psi with psi = \"{}\"",
                                        PsiModeName(c_->psi_mode)));
      }
      const toml::array* a = f.node->as_array();
      if (a == nullptr) {
        return Fail(f.line, fmt::format("sweep.{} = {}: must be an array of values",
                                        f.key, NodeText(*f.node)));
      }
      if (a->empty()) {
        return Fail(f.line, fmt::format("sweep.{}: empty sweep (give at least one value)", f.key));
      }
      SweepAxis axis;
      axis.key = f.key;
      axis.line = f.line;
      std::set<std::string> seen;
      for (const toml::node& n : *a) {
        SweepValue sv;
        if (n.is_number()) {
          sv.value = *n.value<double>();
        } else if (n.is_string()) {
          sv.value = *n.value<std::string>();
        } else {
          return Fail(LineOf(n), fmt::format("sweep.{}: value {} must be {}", f.key,
                                             NodeText(n), info->allowed));
        }
        Scenario s = c_->scenario;
        std::string inner;
        if (!ApplySweepValue(f.key, sv, &s, &inner)) {
          return Fail(LineOf(n), "sweep." + inner);
        }
        if (!s.IsValid(&inner)) {
          return Fail(LineOf(n), fmt::format("sweep.{} value {}: {}", f.key, sv.Text(), inner));
        }
        if (!seen.insert(sv.Text()).second) {
          return Fail(LineOf(n), fmt::format("sweep.{}: value {} is listed twice", f.key, sv.Text()));
        }
        axis.values.push_back(std::move(sv));
      }
      c_->sweeps.push_back(std::move(axis));
    }
    return true;
  }

 private:
  std::string source_;
  Campaign* c_;
  std::string* why_;
};

}  // namespace

const char* PsiModeName(PsiMode mode) {
  switch (mode) {
    case PsiMode::kCalibratePerPoint: return "calibrate";
    case PsiMode::kCalibrateOnce: return "calibrate_once";
    case PsiMode::kGiven: break;
  }
  return "given";
}

std::string SweepValue::Text() const {
  if (const double* d = std::get_if<double>(&value)) return fmt::format("{}", *d);
  return std::get<std::string>(value);
}

const std::vector<std::string>& SchemeLabels() { return LetterSchemeNames(); }

bool ParseSchemeLabel(std::string_view label, SchemeConfig* scheme) {
  if (FindPlanner(label) == nullptr) return false;
  scheme->planner = std::string(label);
  return true;
}

bool ApplySweepValue(const std::string& key, const SweepValue& v, Scenario* s,
                     std::string* why) {
  if (const double* d = std::get_if<double>(&v.value)) {
    return SetScenarioScalar(key, *d, s, why);
  }
  const toml::value<std::string> node(std::get<std::string>(v.value));
  return SetScenarioField(key, node, s, why);
}

bool Campaign::Points(std::vector<SweepPoint>* points, std::string* why) const {
  points->clear();
  std::size_t total = 1;
  for (const SweepAxis& a : sweeps) {
    if (a.values.empty()) {
      if (why != nullptr) *why = "sweep." + a.key + ": empty sweep";
      return false;
    }
    total *= a.values.size();
  }
  std::vector<std::size_t> index(sweeps.size(), 0);
  for (std::size_t p = 0; p < total; ++p) {
    // Mixed-radix index, the last axis fastest.
    std::size_t rest = p;
    for (std::size_t k = sweeps.size(); k-- > 0;) {
      index[k] = rest % sweeps[k].values.size();
      rest /= sweeps[k].values.size();
    }
    SweepPoint point;
    point.scenario = scenario;
    for (std::size_t k = 0; k < sweeps.size(); ++k) {
      const SweepValue& v = sweeps[k].values[index[k]];
      std::string inner;
      if (!ApplySweepValue(sweeps[k].key, v, &point.scenario, &inner)) {
        if (why != nullptr) *why = "sweep." + inner;
        return false;
      }
      point.values.push_back(v.Text());
    }
    std::string inner;
    if (!point.scenario.IsValid(&inner)) {
      if (why != nullptr) {
        std::string at;
        for (std::size_t k = 0; k < sweeps.size(); ++k) {
          at += (k ? ", " : "") + sweeps[k].key + " = " + point.values[k];
        }
        *why = "sweep point (" + at + "): " + inner;
      }
      return false;
    }
    points->push_back(std::move(point));
  }
  return true;
}

bool Campaign::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (trials < 1 || trials > static_cast<std::uint64_t>(kMaxTrials)) {
    return fail(fmt::format("trials = {}: must be an integer in [1, {}]", trials, kMaxTrials));
  }
  if (CalibratesPsi() && calibration_trials < 1) {
    return fail("calibration_trials = 0: must be an integer >= 1");
  }
  if (schemes.empty()) return fail("schemes: must name at least one scheme");
  std::set<std::string> labels;
  for (const SchemeConfig& s : schemes) {
    if (!labels.insert(s.Label()).second) return fail("schemes: \"" + s.Label() + "\" is listed twice");
    if (FindPlanner(s.planner) == nullptr) {
      return fail("schemes: \"" + s.Label() + "\" is not a registered planner");
    }
  }
  std::string inner;
  if (!scenario.IsValid(&inner)) return fail("scenario." + inner);
  if (CalibratesPsi() && scenario.channel_error_bound != ChannelErrorBound::kPsi) {
    return fail(fmt::format("psi = \"{}\": needs scenario.channel_error_bound = \"psi\"",
                            PsiModeName(psi_mode)));
  }
  if (psi_confidence && !(*psi_confidence > 0.0 && *psi_confidence < 1.0)) {
    return fail(fmt::format("psi_confidence = {}: must lie in (0, 1)", *psi_confidence));
  }
  if (psi_confidence && scenario.channel_error_bound != ChannelErrorBound::kPsi) {
    return fail(fmt::format("psi_confidence = {}: channel_error_bound = per_slot uses no psi",
                            *psi_confidence));
  }
  if (psi_confidence && !CalibratesPsi()) {
    return fail(fmt::format("psi_confidence = {}: needs psi = \"calibrate\" or "
                            "\"calibrate_once\" (a given psi is not calibrated)", *psi_confidence));
  }
  std::set<std::string> keys;
  for (const SweepAxis& a : sweeps) {
    if (!keys.insert(a.key).second) return fail("sweep." + a.key + ": swept twice");
    if (CalibratesPsi() && a.key == "psi") {
      return fail(fmt::format("sweep.psi: cannot sweep psi with psi = \"{}\"", PsiModeName(psi_mode)));
    }
    std::set<std::string> seen;
    for (const SweepValue& v : a.values) {
      if (!seen.insert(v.Text()).second) {
        return fail("sweep." + a.key + ": value " + v.Text() + " is listed twice");
      }
    }
  }
  std::vector<SweepPoint> points;
  return Points(&points, why);
}

nlohmann::json Campaign::ToJson() const {
  nlohmann::json j;
  j["name"] = name;
  j["source"] = source;
  j["trials"] = trials;
  j["seed"] = seed;
  if (CalibratesPsi()) {
    j["psi"] = PsiModeName(psi_mode);
    j["calibration_trials"] = calibration_trials;
    j["calibration_seed"] = CalibrationSeed();
    if (psi_confidence) j["psi_confidence"] = *psi_confidence;
  } else {
    j["psi"] = scenario.psi;
  }
  nlohmann::json labels = nlohmann::json::array();
  for (const SchemeConfig& s : schemes) labels.push_back(s.Label());
  j["schemes"] = labels;
  j["output"] = output_dir;
  j["per_trial"] = per_trial;
  j["scenario"] = ScenarioToJson(scenario);
  nlohmann::json sw = nlohmann::json::array();
  for (const SweepAxis& a : sweeps) {
    nlohmann::json values = nlohmann::json::array();
    for (const SweepValue& v : a.values) {
      if (const double* d = std::get_if<double>(&v.value)) {
        values.push_back(*d);
      } else {
        values.push_back(std::get<std::string>(v.value));
      }
    }
    sw.push_back({{"key", a.key}, {"values", values}});
  }
  j["sweep"] = sw;
  return j;
}

bool ParseCampaign(std::string_view text, const std::string& source, Campaign* out,
                   std::string* why) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    if (why != nullptr) {
      *why = fmt::format("{}:{}: {}", source, e.source().begin.line, e.description());
    }
    return false;
  }
  Campaign c;
  c.source = source;
  const std::string stem = std::filesystem::path(source).stem().string();
  if (!stem.empty()) c.name = stem;
  Parser parser(source, &c, why);
  if (!parser.Run(root)) return false;
  *out = std::move(c);
  return true;
}

bool LoadCampaignFile(const std::string& path, Campaign* c, std::string* why) {
  std::string text;
  if (!ReadConfigFile(path, &text, why)) return false;
  return ParseCampaign(text, path, c, why);
}

}  // namespace bisac
