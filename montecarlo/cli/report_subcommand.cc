// `bisac report DIR`: a campaign folder's figures and one HTML page, DIR/report/, drawn by the
// Python package's bisac.report (montecarlo/report_command.h).
#include <memory>

#include <CLI/CLI.hpp>

#include "montecarlo/cli/command_line.h"
#include "montecarlo/cli/command_support.h"
#include "montecarlo/report_command.h"

namespace bisac {

Subcommand AddReportCommand(CLI::App& app, const Invocation&) {
  auto o = std::make_shared<ReportOptions>();
  CLI::App* cmd = app.add_subcommand("report", "figures and one HTML page of a campaign folder: DIR/report/ (Python, matplotlib)");
  cmd->add_option("dir", o->dir, "campaign folder (summary.csv, meta.json: the output of `bisac run`)")->required();
  cmd->add_flag("--quiet", o->quiet, "no summary line on stderr");
  cmd->footer(Example({"bisac run montecarlo/campaigns/smoke.toml --trials 4 --out smoke --quiet",
                       "bisac report smoke"}));
  return {cmd, [o] { return ReportCommand(*o, std::cerr); }};
}

}  // namespace bisac
