// `bisac eval`: the model at one geometry, as JSON. The options and their
// checks are montecarlo/eval_command.h's (callable in-process, fuzzed).
#include <iostream>
#include <memory>

#include <CLI/CLI.hpp>

#include "montecarlo/cli/command_line.h"
#include "montecarlo/cli/command_support.h"
#include "montecarlo/eval_command.h"

namespace bisac {

Subcommand AddEvalCommand(CLI::App& app, const Invocation&) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand("eval", "CRB, FIM, SNR and robust-SNR radius at one geometry (JSON)");
  AddEvalOptions(cmd, args.get());
  cmd->footer(Example({"bisac eval --u 100,100 --q1 140,100 --q2 120,200 --gamma-c-db 25"}));
  return {cmd, [args] { return RunEval(*args, std::cout, std::cerr); }};
}

}  // namespace bisac
