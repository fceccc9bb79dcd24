// `mpirun -n K bisac run CAMPAIGN.toml --mpi` (issue 7; compiled only with
// BISAC_WITH_MPI). Every rank prepares the campaign (psi = "calibrate":
// every rank calibrates, deterministically; rank 0's psi and campaign hash
// are broadcast and every rank checks that its own agree). Rank r runs the
// blocks b with b mod K == r at every point, with its own OpenMP team
// (--threads). The blocks go in rounds: in round j rank r runs block
// j K + r and sends its encoded partial (shard.h's exact encoding) to rank
// 0, which folds its own block j K and then the others' j K + 1 ...
// j K + K - 1 in block order. Rank 0 thus holds at most one round of
// partials, and writes the same files as `bisac run` (meta.json adds a
// `distribution` entry). A rank that fails or is interrupted aborts the job.
//
// Checkpoints (issue 15): rank 0 writes the checkpoint of `bisac run`
// (montecarlo/checkpoint.h) every S seconds and, when it is interrupted,
// before the abort. With --resume every rank reads it (same verdict, psi and
// start block everywhere); rank 0 receives the blocks before each of its own
// in block order from their owners, so the run may start at any block and
// the rank count may differ from the checkpoint's.
#ifndef BISAC_MONTECARLO_MPI_RUNNER_H_
#define BISAC_MONTECARLO_MPI_RUNNER_H_

#include <string>

#include "montecarlo/campaign.h"
#include "montecarlo/runner.h"
#include "montecarlo/shard.h"

namespace bisac {

// Calls MPI_Init/MPI_Finalize itself. Returns the exit status (the same on
// every rank).
// Rank 0 takes DIR's lock (montecarlo/output_lock.h; `command` is recorded
// in it) and reads the checkpoint; it broadcasts the refusal, or the
// checkpoint's bytes, to every rank.
int MpiRunCommand(const CampaignSource& src, const Campaign& campaign, const RunOptions& options,
                  const std::string& dir, bool quiet, const std::string& command = "bisac run --mpi");

}  // namespace bisac

#endif  // BISAC_MONTECARLO_MPI_RUNNER_H_
