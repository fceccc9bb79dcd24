// Scenario files: TOML tables whose keys are the field names of
// bisac::Scenario (core/scenario.h). Every key is optional (the default of the
// paper scenario stays); unknown keys, wrong types and invalid values are
// errors that name the key, its line and what is allowed.
//
//   num_slots = 30
//   tx_power_dbm = 40.0
//   snr_threshold_db = "off"        # or a number [dB]
//   uav1_start_m = [140.0, 100.0]
//   los_angle = "elevation"         # or "letter"
#ifndef BISAC_MONTECARLO_SCENARIO_FILE_H_
#define BISAC_MONTECARLO_SCENARIO_FILE_H_

#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "core/scenario.h"

namespace bisac {

// What a field holds, for messages and for sweeps.
enum class FieldKind { kReal, kInteger, kVec2, kChoice, kRealOrOff };

struct FieldInfo {
  std::string name;
  FieldKind kind;
  std::string allowed;  // human text: "a number", "elevation | letter", ...
};

// Every settable field of Scenario, in declaration order.
const std::vector<FieldInfo>& ScenarioFields();

// Sets field `key` of *s from a TOML value. On failure returns false and sets
// *why to "key = value: what is allowed" (no line number; the caller adds it).
bool SetScenarioField(std::string_view key, const toml::node& value,
                      Scenario* s, std::string* why);

// Sets a scalar (kReal, kInteger, kRealOrOff) field from a number, for sweeps.
bool SetScenarioScalar(std::string_view key, double value, Scenario* s,
                       std::string* why);

// Applies every key of `table` to *s, then checks Scenario::IsValid. `where`
// prefixes messages (a file name). Errors read "FILE:LINE: key = value: ...".
bool ApplyScenarioTable(const toml::table& table, std::string_view where,
                        Scenario* s, std::string* why);

// Reads a scenario file over the defaults.
bool LoadScenarioFile(const std::string& path, Scenario* s, std::string* why);

// The resolved scenario, every field, for meta files and --print-scenario.
nlohmann::json ScenarioToJson(const Scenario& s);

}  // namespace bisac

#endif  // BISAC_MONTECARLO_SCENARIO_FILE_H_
