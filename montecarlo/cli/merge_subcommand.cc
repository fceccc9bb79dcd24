// `bisac merge`: the shard files of `bisac run --shard` into the files of
// `bisac run` (montecarlo/cluster_command.h).
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "montecarlo/cli/command_line.h"
#include "montecarlo/cli/command_support.h"
#include "montecarlo/cluster_command.h"

namespace bisac {
namespace {

struct MergeCommandOptions {
  std::vector<std::string> inputs;  // shard files, or folders of them
  std::string out_dir;              // "" = the campaign's output
  bool quiet = false;
};

}  // namespace

Subcommand AddMergeCommand(CLI::App& app, const Invocation&) {
  auto o = std::make_shared<MergeCommandOptions>();
  CLI::App* cmd = app.add_subcommand("merge", "merge the shard files of `bisac run --shard`: summary.csv, timing.csv, trajectories.csv, meta.json");
  cmd->add_option("inputs", o->inputs, "shard files, or folders of *.bisacshard files")->required();
  cmd->add_option("--out", o->out_dir, "output folder (default: the campaign's output)");
  cmd->add_flag("--quiet", o->quiet, "no summary line on stderr");
  cmd->footer(Example({"bisac run montecarlo/campaigns/smoke.toml --trials 128 --shard 0/2 --out shards",
                       "bisac run montecarlo/campaigns/smoke.toml --trials 128 --shard 1/2 --out shards",
                       "bisac merge shards --out smoke"}));
  return {cmd, [o] { return MergeCommand(o->inputs, o->out_dir, o->quiet); }};
}

}  // namespace bisac
