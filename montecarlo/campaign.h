// Campaign files (issue 4): a TOML description of a Monte Carlo campaign.
//
//   name = "paper"                 # optional; default: the file stem
//   trials = 1000                  # integer >= 1 (default 100)
//   seed = 1                       # integer >= 0 (default 1)
//   psi = "calibrate"              # a number >= 0, "calibrate" or "calibrate_once"
//                                  # (default: the scenario's psi); see PsiMode
//   calibration_trials = 300       # integer >= 1, when calibrating (default 200)
//   calibration_seed = 2           # integer >= 0 (default: seed + 1, so the
//                                  # campaign is scored out of sample)
//   psi_confidence = 0.95          # in (0, 1), with psi = "calibrate" or
//                                  # "calibrate_once": psi is the smallest whose
//                                  # coverage's one-sided lower bound at this
//                                  # confidence reaches p (SPEC section 3);
//                                  # default: none, the p-quantile
//   schemes = ["static", "semi_dynamic_f1", "semi_dynamic_f2",
//              "maneuverable", "non_robust"]     # default: all five
//   output = "results/paper"       # output folder (default: results/NAME),
//                                  # relative to the working directory
//   per_trial = false              # also write DIR/trials.csv (one row per
//                                  # scheme x point x trial)
//
//   [scenario]                     # overrides of core/scenario.h fields by name
//   snr_threshold_db = 25.0
//
//   [sweep]                        # cartesian product, keys in file order
//   snr_threshold_db = ["off", 20, 25, 30, 35, 38, 40]
//   tx_power_dbm = [35, 40]
//   tracker = ["ekf", "iekf"]      # any scenario field except [x, y] pairs
//
// Unknown keys, wrong types, out-of-range values, empty or duplicate sweeps
// are errors that read "FILE:LINE: key ...".
#ifndef BISAC_MONTECARLO_CAMPAIGN_H_
#define BISAC_MONTECARLO_CAMPAIGN_H_

#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/scenario.h"
#include "core/scheme.h"

namespace bisac {

// Where a campaign's psi comes from (SPEC section 3, "psi belongs to an
// operating point").
enum class PsiMode {
  kGiven,              // psi = <number>, or the scenario's psi: no calibration
  kCalibratePerPoint,  // psi = "calibrate": the fixed point at every sweep point,
                       // on that point's scenario
  kCalibrateOnce,      // psi = "calibrate_once": the fixed point once, on the base
                       // scenario ([scenario] without the sweep); every point takes it
};
// "calibrate", "calibrate_once" ("given" for kGiven, which files write as a number).
const char* PsiModeName(PsiMode mode);

// One value of a sweep axis: a number, or a name ("off", "iekf").
struct SweepValue {
  std::variant<double, std::string> value;
  // How it prints in summary.csv: shortest round-trip number, or the name.
  std::string Text() const;
};

struct SweepAxis {
  std::string key;               // a Scenario field name
  std::vector<SweepValue> values;
  int line = 0;                  // where the key is in the file (0: not from a file)
};

// One point of the sweep: the values (one per axis) and the scenario.
struct SweepPoint {
  std::vector<std::string> values;  // SweepValue::Text, one per axis
  Scenario scenario;
};

struct Campaign {
  std::string name = "campaign";
  std::string source;                  // the file it came from ("" if built in code)
  Scenario scenario;                   // the base: defaults + [scenario] (+ psi)
  std::vector<SchemeConfig> schemes;   // in file order
  std::vector<SweepAxis> sweeps;       // in file order
  std::uint64_t trials = 100;
  std::uint64_t seed = 1;
  PsiMode psi_mode = PsiMode::kGiven;
  std::uint64_t calibration_trials = 200;
  std::optional<std::uint64_t> calibration_seed;  // default seed + 1
  std::optional<double> psi_confidence;           // none: the point estimate
  std::string output_dir;
  bool per_trial = false;

  // Every calibration of the campaign (each point's with "calibrate") runs
  // the trials 0..calibration_trials-1 of this seed: common random numbers,
  // so a point's psi depends on its scenario alone, not on its index or on
  // the other points (a point equal to the base scenario gets the
  // "calibrate_once" psi to the bit).
  std::uint64_t CalibrationSeed() const {
    return calibration_seed ? *calibration_seed : seed + 1;
  }
  bool CalibratesPsi() const { return psi_mode != PsiMode::kGiven; }

  // Every point of the sweep, the cartesian product of the axes, the first
  // axis varying slowest. One point (no values) without sweeps. Sets *why
  // and returns false when a value cannot be applied or a point's scenario
  // is invalid.
  bool Points(std::vector<SweepPoint>* points, std::string* why) const;

  // Checks what parsing checks, for campaigns built in code.
  bool IsValid(std::string* why) const;

  // The resolved campaign (every scenario field, the sweeps, ...).
  nlohmann::json ToJson() const;
};

// The scheme labels of campaign files: the names of the registered planners
// (core/planner_registry.h: static, semi_dynamic_f1, semi_dynamic_f2,
// maneuverable, non_robust, geometric, and any a build registers).
bool ParseSchemeLabel(std::string_view label, SchemeConfig* scheme);
// What a campaign without `schemes` runs: the letter's five schemes.
const std::vector<std::string>& SchemeLabels();

// Applies one sweep value of field `key` to *s (no validity check).
bool ApplySweepValue(const std::string& key, const SweepValue& v, Scenario* s,
                     std::string* why);

// Reads a campaign file. On error returns false with *why = "FILE:LINE: ...".
bool LoadCampaignFile(const std::string& path, Campaign* c, std::string* why);
// The same from text; `source` names it in messages.
bool ParseCampaign(std::string_view text, const std::string& source, Campaign* c,
                   std::string* why);

}  // namespace bisac

#endif  // BISAC_MONTECARLO_CAMPAIGN_H_
