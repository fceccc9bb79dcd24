// What every subcommand of the command line (montecarlo/cli/command_line.h)
// shares: the exit statuses, the one-line usage error, the interrupted line,
// the --help example footer and the option checks CLI11 lacks.
#ifndef BISAC_MONTECARLO_CLI_COMMAND_SUPPORT_H_
#define BISAC_MONTECARLO_CLI_COMMAND_SUPPORT_H_

#include <initializer_list>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

namespace bisac {

constexpr int kUsageError = 2;
constexpr int kRuntimeError = 1;

// Prints "bisac CMD: error: MESSAGE" to stderr; returns kUsageError.
int Usage(const std::string& cmd, const std::string& message);

// Prints "bisac CMD: interrupted by SIG: WHAT" to stderr; returns the exit
// status of a run stopped by a signal, 128 + signal (130 SIGINT, 143 SIGTERM).
int Interrupted(const std::string& cmd, const std::string& what);

// The footer of a subcommand's --help: "Example:" and commands that work as
// written from the source tree (tests/cli_help_test.cc runs them).
std::string Example(std::initializer_list<const char*> commands);

// A non-negative integer option, with a message saying so (CLI11's
// NonNegativeNumber prints its range as 0 to 1.8e308 in full).
const CLI::Validator& NonNegativeInteger();

// --progress-every S: absent, or a finite number of seconds > 0.
bool ProgressEveryIsValid(const std::optional<double>& seconds, std::string* why);

// CLI11's conversion errors name the option and the value but not what is
// allowed: "Could not convert: --slot = x" gets ": must be an integer".
std::string WithAllowed(CLI::App& app, const CLI::ParseError& e);

}  // namespace bisac

#endif  // BISAC_MONTECARLO_CLI_COMMAND_SUPPORT_H_
