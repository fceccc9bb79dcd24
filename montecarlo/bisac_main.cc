// The bisac command line: every subcommand and option is in bisac::cli
// (montecarlo/cli/command_line.h); `bisac --help` lists them.
#include "montecarlo/cli/command_line.h"

int main(int argc, char** argv) { return bisac::RunCommandLine(argc, argv); }
