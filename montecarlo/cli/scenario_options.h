// The scenario options that several subcommands take (episode, convergence,
// calibrate-psi): --scenario FILE and the overrides over it. A new shared
// scenario option is one field here, one line in Add and its check in
// Resolve; every subcommand that adds these options then has it.
// (`bisac eval` has its own, fuzzed, argument handling: montecarlo/eval_command.h.)
#ifndef BISAC_MONTECARLO_CLI_SCENARIO_OPTIONS_H_
#define BISAC_MONTECARLO_CLI_SCENARIO_OPTIONS_H_

#include <optional>
#include <string>

#include "core/scenario.h"

namespace CLI { class App; }

namespace bisac {

struct ScenarioOptions {
  std::string scenario_path;     // --scenario: TOML file ("" = the paper scenario)
  std::string gamma_text;        // --gamma-c-db: gamma_c [dB] or "off" ("" = the scenario's)
  std::optional<double> pt_dbm;  // --pt-dbm: transmit power Pt [dBm] (absent = the scenario's)

  // Adds the options to `cmd` (--pt-dbm only when with_pt: `convergence`
  // takes a list of powers of its own).
  void Add(CLI::App* cmd, bool with_pt);

  // The scenario file over the defaults, then the overrides, then
  // Scenario::IsValid. False with *why = the command line's message (without
  // "bisac CMD: error: ").
  bool Resolve(Scenario* s, std::string* why) const;
};

}  // namespace bisac

#endif  // BISAC_MONTECARLO_CLI_SCENARIO_OPTIONS_H_
