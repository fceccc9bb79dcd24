#include "montecarlo/scenario_file.h"

#include <cmath>
#include <functional>
#include <limits>
#include <sstream>

#include "core/tracker_registry.h"
#include "montecarlo/text_file.h"

namespace bisac {
namespace {

std::string Num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

// How a node prints in a message: its TOML text.
std::string NodeText(const toml::node& n) {
  std::ostringstream os;
  n.visit([&os](const auto& v) { os << v; });
  return os.str();
}

struct Field {
  FieldInfo info;
  std::function<double*(Scenario*)> real;             // kReal
  std::function<int*(Scenario*)> integer;             // kInteger
  std::function<Vec2*(Scenario*)> vec2;               // kVec2
  std::function<bool(Scenario*, std::string_view)> choice;  // kChoice
  std::function<std::string(const Scenario&)> choice_get;
};

#define BISAC_REAL(name, allowed) \
  Field{{#name, FieldKind::kReal, allowed}, [](Scenario* s) { return &s->name; }, {}, {}, {}, {}}
#define BISAC_INT(name, allowed) \
  Field{{#name, FieldKind::kInteger, allowed}, {}, [](Scenario* s) { return &s->name; }, {}, {}, {}}
#define BISAC_VEC2(name) \
  Field{{#name, FieldKind::kVec2, "an array of two finite numbers [x, y] in metres"}, {}, {}, \
        [](Scenario* s) { return &s->name; }, {}, {}}
#define BISAC_CHOICE(name, allowed) \
  Field{{#name, FieldKind::kChoice, allowed}, {}, {}, {}, \
        [](Scenario* s, std::string_view v) { return FromString(v, &s->name); }, \
        [](const Scenario& s) { return std::string(ToString(s.name)); }}

const std::vector<Field>& Fields() {
  static const std::vector<Field> fields = {
      BISAC_REAL(slot_s, "a number > 0 [s]"),
      BISAC_INT(num_slots, "an integer >= 2"),
      BISAC_REAL(altitude1_m, "a number > 0 [m]"),
      BISAC_REAL(altitude2_m, "a number > 0 [m]"),
      BISAC_INT(num_tx_antennas, "an integer >= 1"),
      BISAC_INT(num_rx_antennas, "an integer >= 1"),
      BISAC_REAL(tx_power_dbm, "a finite number [dBm]"),
      BISAC_REAL(comm_noise_dbm, "a finite number [dBm]"),
      BISAC_REAL(radar_noise_dbm, "a finite number [dBm]"),
      BISAC_REAL(beta0_db, "a finite number [dB]"),
      BISAC_REAL(path_loss_exponent, "a number > 0"),
      BISAC_REAL(nlos_factor, "a number in [0, 1]"),
      BISAC_REAL(los_e1, "a number > 0"),
      BISAC_REAL(los_e2, "a number > 0"),
      BISAC_CHOICE(los_angle, "\"elevation\" or \"letter\""),
      BISAC_REAL(matched_filter_gain, "a number > 0"),
      BISAC_REAL(a_tau, "a number > 0"),
      BISAC_REAL(reflection_power, "a number > 0"),
      BISAC_REAL(speed_of_light_mps, "a number > 0 [m/s]"),
      BISAC_REAL(process_var_x_m2, "a number >= 0 [m^2]"),
      BISAC_REAL(process_var_y_m2, "a number >= 0 [m^2]"),
      BISAC_REAL(process_var_vx_m2ps2, "a number >= 0 [m^2/s^2]"),
      BISAC_REAL(process_var_vy_m2ps2, "a number >= 0 [m^2/s^2]"),
      BISAC_VEC2(target_start_m),
      BISAC_REAL(target_speed_mps, "a number >= 0 [m/s]"),
      BISAC_REAL(target_heading_deg, "a finite number [deg]"),
      BISAC_REAL(init_var_pos_m2, "a number > 0 [m^2]"),
      BISAC_REAL(init_var_vel_m2ps2, "a number > 0 [m^2/s^2]"),
      // A registered tracker's name; the message lists the names registered
      // when it is written (AllowedText), so a user's tracker shows too.
      Field{{"tracker", FieldKind::kChoice, "a registered tracker"}, {}, {}, {},
            [](Scenario* s, std::string_view v) {
              if (FindTracker(v) == nullptr) return false;
              s->tracker = std::string(v);
              return true;
            },
            [](const Scenario& s) { return s.tracker; }},
      BISAC_INT(iekf_iterations, "an integer >= 1"),
      BISAC_REAL(iekf_step_tol_m, "a number > 0 [m]"),
      BISAC_REAL(ukf_alpha, "a number in [1e-4, 1e3] (> 0)"),
      BISAC_REAL(ukf_beta, "a number in [-1e3, 1e3]"),
      BISAC_REAL(ukf_kappa, "a number in (-4, 1e3] with ukf_alpha^2 (4 + ukf_kappa) >= 1e-8"),
      BISAC_VEC2(uav1_start_m),
      BISAC_VEC2(uav2_start_m),
      BISAC_REAL(min_separation_m, "a number >= 0 [m]"),
      BISAC_REAL(max_speed_mps, "a number > 0 [m/s]"),
      BISAC_VEC2(uav2_fixed1_m),
      BISAC_VEC2(uav2_fixed2_m),
      Field{{"snr_threshold_db", FieldKind::kRealOrOff, "a finite number [dB] or \"off\""},
            {}, {}, {}, {}, {}},
      BISAC_REAL(confidence_p, "a number in (0, 1)"),
      BISAC_REAL(psi, "a number >= 0"),
      BISAC_CHOICE(channel_error_bound, "\"psi\" or \"per_slot\""),
      BISAC_INT(sca_max_iterations, "an integer >= 1"),
      BISAC_REAL(sca_rel_tolerance, "a number in (0, 1)"),
      BISAC_CHOICE(sca_surrogate, "\"proximal\" or \"letter\""),
      BISAC_CHOICE(objective, "\"crb\" or \"pcrb\""),
      BISAC_CHOICE(infeasible_policy,
                   "\"least_violation\", \"relaxed_threshold\", \"nominal\" or \"distance_slack\""),
      BISAC_REAL(infeasible_margin_db, "a number in [0, 300] [dB]"),
      BISAC_REAL(infeasible_slack_m, "a number in [0, 1e6] [m]"),
      BISAC_INT(horizon_slots, "an integer in [1, 20]"),
  };
  return fields;
}

#undef BISAC_REAL
#undef BISAC_INT
#undef BISAC_VEC2
#undef BISAC_CHOICE

// What a message says is allowed: the field's text, and for `tracker` the
// names registered now.
std::string AllowedText(const Field& f) {
  return f.info.name == "tracker" ? TrackerNamesText() : f.info.allowed;
}

const Field* FindField(std::string_view key) {
  for (const Field& f : Fields()) {
    if (f.info.name == key) return &f;
  }
  return nullptr;
}

bool Fail(std::string* why, std::string_view key, const std::string& value,
          const std::string& allowed) {
  if (why != nullptr) {
    *why = std::string(key) + " = " + value + ": must be " + allowed;
  }
  return false;
}

std::string UnknownKey(std::string_view key) {
  return std::string("unknown key '") + std::string(key) +
         "': not a scenario field (see core/scenario.h)";
}

}  // namespace

const std::vector<FieldInfo>& ScenarioFields() {
  static const std::vector<FieldInfo> infos = [] {
    std::vector<FieldInfo> v;
    for (const Field& f : Fields()) v.push_back(f.info);
    return v;
  }();
  return infos;
}

bool SetScenarioField(std::string_view key, const toml::node& value,
                      Scenario* s, std::string* why) {
  const Field* f = FindField(key);
  if (f == nullptr) {
    if (why != nullptr) *why = UnknownKey(key);
    return false;
  }
  const std::string text = NodeText(value);
  switch (f->info.kind) {
    case FieldKind::kReal: {
      // Integers are accepted where a real is expected (tx_power_dbm = 40).
      const std::optional<double> v = value.value<double>();
      if (!(value.is_floating_point() || value.is_integer()) || !v) {
        return Fail(why, key, text, f->info.allowed);
      }
      *f->real(s) = *v;
      return true;
    }
    case FieldKind::kInteger: {
      if (!value.is_integer()) return Fail(why, key, text, f->info.allowed);
      const int64_t v = *value.value<int64_t>();
      if (v < std::numeric_limits<int>::min() / 2 ||
          v > std::numeric_limits<int>::max() / 2) {
        return Fail(why, key, text, f->info.allowed);
      }
      *f->integer(s) = static_cast<int>(v);
      return true;
    }
    case FieldKind::kVec2: {
      const toml::array* a = value.as_array();
      if (a == nullptr || a->size() != 2) {
        return Fail(why, key, text, f->info.allowed);
      }
      Vec2 out;
      for (int i = 0; i < 2; ++i) {
        const toml::node& e = *a->get(i);
        if (!(e.is_floating_point() || e.is_integer())) {
          return Fail(why, key, text, f->info.allowed);
        }
        out[i] = *e.value<double>();
      }
      *f->vec2(s) = out;
      return true;
    }
    case FieldKind::kChoice: {
      const std::optional<std::string_view> v = value.value<std::string_view>();
      if (!value.is_string() || !f->choice(s, *v)) {
        return Fail(why, key, text, AllowedText(*f));
      }
      return true;
    }
    case FieldKind::kRealOrOff: {
      if (value.is_string() && *value.value<std::string_view>() == "off") {
        s->snr_threshold_db.reset();
        return true;
      }
      if (!(value.is_floating_point() || value.is_integer())) {
        return Fail(why, key, text, f->info.allowed);
      }
      s->snr_threshold_db = *value.value<double>();
      return true;
    }
  }
  return false;
}

bool SetScenarioScalar(std::string_view key, double value, Scenario* s,
                       std::string* why) {
  const Field* f = FindField(key);
  if (f == nullptr) {
    if (why != nullptr) *why = UnknownKey(key);
    return false;
  }
  switch (f->info.kind) {
    case FieldKind::kReal:
      *f->real(s) = value;
      return true;
    case FieldKind::kInteger:
      if (value != std::floor(value) || std::abs(value) > 1e9) {
        return Fail(why, key, Num(value), f->info.allowed);
      }
      *f->integer(s) = static_cast<int>(value);
      return true;
    case FieldKind::kRealOrOff:
      s->snr_threshold_db = value;
      return true;
    default:
      return Fail(why, key, Num(value), "a scalar field to be set from a number");
  }
}

bool ApplyScenarioTable(const toml::table& table, std::string_view where,
                        Scenario* s, std::string* why) {
  for (const auto& [k, v] : table) {
    std::string inner;
    if (!SetScenarioField(k.str(), v, s, &inner)) {
      if (why != nullptr) {
        *why = std::string(where) + ":" +
               std::to_string(v.source().begin.line) + ": " + inner;
      }
      return false;
    }
  }
  std::string inner;
  if (!s->IsValid(&inner)) {
    if (why != nullptr) *why = std::string(where) + ": " + inner;
    return false;
  }
  return true;
}

bool LoadScenarioFile(const std::string& path, Scenario* s, std::string* why) {
  std::string text;
  if (!ReadConfigFile(path, &text, why)) return false;
  toml::table table;
  try {
    table = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    if (why != nullptr) {
      *why = path + ":" + std::to_string(e.source().begin.line) + ": " +
             std::string(e.description());
    }
    return false;
  }
  return ApplyScenarioTable(table, path, s, why);
}

nlohmann::json ScenarioToJson(const Scenario& s) {
  nlohmann::json j = nlohmann::json::object();
  Scenario copy = s;
  for (const Field& f : Fields()) {
    switch (f.info.kind) {
      case FieldKind::kReal:
        j[f.info.name] = *f.real(&copy);
        break;
      case FieldKind::kInteger:
        j[f.info.name] = *f.integer(&copy);
        break;
      case FieldKind::kVec2: {
        const Vec2 v = *f.vec2(&copy);
        j[f.info.name] = {v.x(), v.y()};
        break;
      }
      case FieldKind::kChoice:
        j[f.info.name] = f.choice_get(s);
        break;
      case FieldKind::kRealOrOff:
        if (s.snr_threshold_db) {
          j[f.info.name] = *s.snr_threshold_db;
        } else {
          j[f.info.name] = "off";
        }
        break;
    }
  }
  return j;
}

}  // namespace bisac
