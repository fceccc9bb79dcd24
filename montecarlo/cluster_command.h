// The cluster side of the command line (issue 7): `bisac run --shard I/N`,
// `bisac run --mpi` and `bisac merge`. Kept apart from bisac_main.cc; they
// return the process exit status (0, 1 runtime error, 2 usage error,
// 128 + signal when interrupted).
#ifndef BISAC_MONTECARLO_CLUSTER_COMMAND_H_
#define BISAC_MONTECARLO_CLUSTER_COMMAND_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "montecarlo/campaign.h"

namespace bisac {

struct ClusterRunArgs {
  std::string campaign_path;
  std::optional<std::uint64_t> trials;  // --trials, validated
  std::optional<std::uint64_t> seed;    // --seed, validated
  std::string shard;                    // "I/N" or empty
  bool mpi = false;
  std::string dir;                      // --out (or the campaign's output)
  int threads = 2;
  bool quiet = false;
  double progress_every_s = 0.0;        // --progress-every, validated
  // Checkpoints (issue 15): DIR/shard-I-of-N.bisackpt, or for --mpi rank 0's
  // DIR/checkpoint.bisackpt (the one of `bisac run`).
  double checkpoint_every_s = 30.0;     // --checkpoint-every, validated
  bool resume = false;                  // --resume
  std::string resume_command;           // printed when interrupted
  std::string command;                  // the command line (recorded in the output folder's lock)
};

// `campaign` is what `bisac run` loaded (overrides applied); the file is
// read again for the shard header and must give the same campaign.
int ClusterRunCommand(const ClusterRunArgs& args, const Campaign& campaign);

// `bisac merge INPUT... [--out DIR]`: INPUT a shard file or a folder of them.
int MergeCommand(const std::vector<std::string>& inputs, const std::string& out_dir, bool quiet);

// Whether this binary was built with MPI (BISAC_WITH_MPI).
bool BuiltWithMpi();

}  // namespace bisac

#endif  // BISAC_MONTECARLO_CLUSTER_COMMAND_H_
