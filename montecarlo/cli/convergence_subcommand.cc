// `bisac convergence`: the CRB at every SCA iterate of one slot, per transmit
// power (the letter's Fig. 2), as CSV.
#include <cmath>
#include <cstdint>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "montecarlo/atomic_file.h"
#include "montecarlo/cli/command_line.h"
#include "montecarlo/cli/command_support.h"
#include "montecarlo/cli/scenario_options.h"
#include "montecarlo/episode_command.h"

namespace bisac {
namespace {

struct ConvergenceCommandOptions {
  ScenarioOptions scenario;
  std::vector<double> pt_dbm = {30.0, 35.0, 40.0, 45.0};  // transmit powers Pt [dBm]
  int slot = 2;
  std::int64_t seed = 1;
  std::string out_path;
};

int RunConvergence(const ConvergenceCommandOptions& o) {
  std::string why;
  Scenario s;
  if (!o.scenario.Resolve(&s, &why)) return Usage("convergence", why);
  if (o.slot < 2 || o.slot > s.num_slots) {  // a huge slot would run out of memory
    return Usage("convergence", "--slot = " + std::to_string(o.slot) +
                                    ": must be an integer >= 2 and <= num_slots = " +
                                    std::to_string(s.num_slots));
  }
  for (double pt : o.pt_dbm) {
    if (!std::isfinite(pt)) return Usage("convergence", "--pt-dbm: every power must be a finite number [dBm]");
  }
  const std::string csv = ConvergenceCsv(s, o.pt_dbm, o.slot, static_cast<std::uint64_t>(o.seed), 0);
  if (!WriteFileAtomically(o.out_path, csv, &why)) {
    std::cerr << "bisac convergence: error: " << why << "\n";
    return kRuntimeError;
  }
  return 0;
}

}  // namespace

Subcommand AddConvergenceCommand(CLI::App& app, const Invocation&) {
  auto o = std::make_shared<ConvergenceCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "convergence", "CRB at every SCA iterate of one slot, per transmit power (the letter's Fig. 2; CSV)");
  cmd->add_option("--pt-dbm", o->pt_dbm, "transmit powers Pt [dBm]")->delimiter(',');
  cmd->add_option("--slot", o->slot, "slot n >= 2 of the maneuverable episode");
  cmd->add_option("--seed", o->seed, "campaign seed >= 0 (trial 0)")->check(NonNegativeInteger());
  cmd->add_option("--out", o->out_path, "output CSV")->required();
  o->scenario.Add(cmd, /*with_pt=*/false);
  cmd->footer(Example({"bisac convergence --pt-dbm 30,35,40,45 --slot 2 --seed 1 --out convergence.csv"}));
  return {cmd, [o] { return RunConvergence(*o); }};
}

}  // namespace bisac
