#include "montecarlo/cli/scenario_options.h"

#include <cmath>

#include <CLI/CLI.hpp>

#include "montecarlo/eval_command.h"
#include "montecarlo/scenario_file.h"

namespace bisac {

void ScenarioOptions::Add(CLI::App* cmd, bool with_pt) {
  cmd->add_option("--scenario", scenario_path, "scenario TOML file (default: the paper scenario)");
  cmd->add_option("--gamma-c-db", gamma_text, "SNR threshold gamma_c [dB] or 'off' (default: scenario)");
  if (with_pt) cmd->add_option("--pt-dbm", pt_dbm, "transmit power Pt [dBm] (default: scenario)");
}

bool ScenarioOptions::Resolve(Scenario* s, std::string* why) const {
  if (!scenario_path.empty() && !LoadScenarioFile(scenario_path, s, why)) {
    *why = "--scenario: " + *why;
    return false;
  }
  if (!gamma_text.empty() && !ParseGammaC(gamma_text, "--gamma-c-db", &s->snr_threshold_db, why)) {
    return false;
  }
  if (pt_dbm) {
    if (!std::isfinite(*pt_dbm)) {
      *why = "--pt-dbm = " + std::to_string(*pt_dbm) + ": must be a finite number [dBm]";
      return false;
    }
    s->tx_power_dbm = *pt_dbm;
  }
  std::string inner;
  if (!s->IsValid(&inner)) {
    *why = "scenario: " + inner;
    return false;
  }
  return true;
}

}  // namespace bisac
