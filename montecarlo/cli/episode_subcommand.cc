// `bisac episode`: one closed-loop episode of a scheme, traced slot by slot
// to a CSV file (montecarlo/episode_command.h), with a summary on stderr.
#include <cstdint>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "core/episode.h"
#include "core/planner_registry.h"
#include "montecarlo/atomic_file.h"
#include "montecarlo/cli/command_line.h"
#include "montecarlo/cli/command_support.h"
#include "montecarlo/cli/scenario_options.h"
#include "montecarlo/episode_command.h"

namespace bisac {
namespace {

struct EpisodeCommandOptions {
  ScenarioOptions scenario;
  std::string scheme_text = "maneuverable";
  std::string fixed_text = "f1";
  std::string trace_path;
  std::string objective_text;  // "" = the scenario's
  std::int64_t seed = 1;
  std::int64_t trial = 0;
};

int RunEpisode(const EpisodeCommandOptions& o) {
  std::string why;
  Scenario s;
  if (!o.scenario.Resolve(&s, &why)) return Usage("episode", why);
  if (!o.objective_text.empty() && !FromString(o.objective_text, &s.objective)) {
    return Usage("episode", "--objective = '" + o.objective_text + "': must be crb or pcrb");
  }
  SchemeConfig scheme;
  if (!ParseSchemeArgs(o.scheme_text, o.fixed_text, &scheme, &why)) return Usage("episode", why);
  const Episode runner(s, scheme);
  const std::vector<SlotRecord> slots =
      runner.Run(static_cast<std::uint64_t>(o.seed), static_cast<std::uint64_t>(o.trial));
  if (!WriteFileAtomically(o.trace_path, EpisodeCsv(slots), &why)) {
    std::cerr << "bisac episode: error: " << why << "\n";
    return kRuntimeError;
  }
  std::cerr << EpisodeSummaryText(scheme, slots);
  return 0;
}

}  // namespace

Subcommand AddEpisodeCommand(CLI::App& app, const Invocation&) {
  auto o = std::make_shared<EpisodeCommandOptions>();
  CLI::App* cmd = app.add_subcommand("episode", "one closed-loop episode of a scheme (per-slot CSV trace)");
  cmd->add_option("--scheme", o->scheme_text,
                  "a registered planner: " + fmt::format("{}", fmt::join(PlannerNames(), " | ")) +
                      " (semi_dynamic with --fixed: semi_dynamic_f1 or _f2)");
  cmd->add_option("--fixed", o->fixed_text, "semi_dynamic UAV-2 placement: f1 | f2");
  cmd->add_option("--objective", o->objective_text, "planner objective: crb | pcrb (default: scenario)");
  cmd->add_option("--seed", o->seed, "campaign seed >= 0 (common random numbers across schemes)")
      ->check(NonNegativeInteger());
  cmd->add_option("--trial", o->trial, "trial index >= 0 within the seed")->check(NonNegativeInteger());
  cmd->add_option("--trace", o->trace_path, "output CSV, one row per slot")->required();
  o->scenario.Add(cmd, /*with_pt=*/true);
  cmd->footer(Example({"bisac episode --scheme semi_dynamic --fixed f2 --seed 1 --trace f2.csv"}));
  return {cmd, [o] { return RunEpisode(*o); }};
}

}  // namespace bisac
