// The `bisac` command line as a library: RunCommandLine runs bisac's argument
// list, so a program of one line (montecarlo/bisac_main.cc) is `bisac`, and a
// user's program that links bisac::cli and one more registered planner
// (BISAC_REGISTER_PLANNER, core/planner_registry.h) is a `bisac` that knows
// that planner in every subcommand and campaign file (docs/extending.md).
//
// The subcommands are a table (BisacSubcommands), one entry per subcommand;
// each Add*Command function, in its own file beside its action, adds the
// subcommand's options, help text and example to the CLI11 app and returns the
// action to run when that subcommand is the one parsed. Options that several
// subcommands share (the scenario file and its overrides) are added in one
// place: montecarlo/cli/scenario_options.h.
//
// Exit status: 0 done, 1 runtime error (a file not written, psi not
// converged), 2 usage error (one line "bisac CMD: error: ..." naming the
// argument, the value and what is allowed), 128 + signal when interrupted.
#ifndef BISAC_MONTECARLO_CLI_COMMAND_LINE_H_
#define BISAC_MONTECARLO_CLI_COMMAND_LINE_H_

#include <functional>
#include <vector>

namespace CLI { class App; }  // CLI11 (<CLI/CLI.hpp>), needed only to add a subcommand

namespace bisac {

// Runs `bisac ARGS...`: argv[0] is the program, argv[1...] its arguments.
// Returns the process exit status (above); prints to stdout and stderr.
int RunCommandLine(int argc, char** argv);

// The process's argument list, for subcommands that print a command line
// (`bisac run` prints the command that resumes it).
struct Invocation {
  int argc = 0;
  char** argv = nullptr;
};

// A subcommand added to the app: its CLI11 subcommand and what runs it after
// a successful parse (returns the exit status; may print and write files).
struct Subcommand {
  CLI::App* command = nullptr;
  std::function<int()> run;
};

// Adds one subcommand to `app`. The options it parses live in the returned
// action (captured), so they outlive the parse.
using AddSubcommandFunction = Subcommand (*)(CLI::App& app, const Invocation& invocation);

// bisac's subcommands, in the order `bisac --help` lists them.
Subcommand AddEvalCommand(CLI::App& app, const Invocation& invocation);         // eval
Subcommand AddEpisodeCommand(CLI::App& app, const Invocation& invocation);      // episode
Subcommand AddConvergenceCommand(CLI::App& app, const Invocation& invocation);  // convergence
Subcommand AddRunCommand(CLI::App& app, const Invocation& invocation);          // run
Subcommand AddMergeCommand(CLI::App& app, const Invocation& invocation);        // merge
Subcommand AddCalibratePsiCommand(CLI::App& app, const Invocation& invocation); // calibrate-psi

// The table RunCommandLine(argc, argv) uses: the functions above, in order.
const std::vector<AddSubcommandFunction>& BisacSubcommands();

// RunCommandLine with another table (a program with a subcommand of its own
// passes BisacSubcommands() plus its Add function).
int RunCommandLine(int argc, char** argv, const std::vector<AddSubcommandFunction>& subcommands);

}  // namespace bisac

#endif  // BISAC_MONTECARLO_CLI_COMMAND_LINE_H_
