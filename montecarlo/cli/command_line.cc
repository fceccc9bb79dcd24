// RunCommandLine: the app (name, --version, footer), every subcommand of the
// table, the parse (help, version and one-line usage errors), then the action
// of the subcommand that was parsed.
#include "montecarlo/cli/command_line.h"

#include <string>

#include <CLI/CLI.hpp>

#include "montecarlo/build_info.h"
#include "montecarlo/cli/command_support.h"

namespace bisac {

const std::vector<AddSubcommandFunction>& BisacSubcommands() {
  static const std::vector<AddSubcommandFunction> table = {
      AddEvalCommand, AddEpisodeCommand, AddConvergenceCommand,
      AddRunCommand,  AddMergeCommand,   AddCalibratePsiCommand,
  };
  return table;
}

int RunCommandLine(int argc, char** argv) { return RunCommandLine(argc, argv, BisacSubcommands()); }

int RunCommandLine(int argc, char** argv, const std::vector<AddSubcommandFunction>& subcommands) {
  CLI::App app{"bisac: Monte Carlo harness for an airborne maneuverable bi-static ISAC system"};
  app.require_subcommand(1);
  app.set_version_flag("--version", VersionText());  // version, commit, libraries
  app.footer(Example({"bisac eval --u 100,100 --q1 140,100 --q2 120,200"}));
  const Invocation invocation{argc, argv};
  std::vector<Subcommand> added;
  for (AddSubcommandFunction add : subcommands) added.push_back(add(app, invocation));

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string sub = "command";
    for (const CLI::App* s : app.get_subcommands()) sub = s->get_name();
    return Usage(sub, WithAllowed(app, e));
  }
  for (const Subcommand& s : added) {
    if (s.command->parsed()) return s.run();
  }
  return 0;
}

}  // namespace bisac
