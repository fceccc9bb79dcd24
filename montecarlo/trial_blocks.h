// Deterministic parallel execution of Monte Carlo trials in fixed blocks
// (issue 4).
//
// Trials 0..T-1 are cut into blocks of kTrialBlockSize consecutive trials
// (the last block may be shorter). Within a block the (trial, task) pairs run
// in parallel (OpenMP, schedule(dynamic)) into a per-block buffer; the buffer
// is then handed to `reduce` sequentially, in trial order, on the calling
// thread; blocks are processed in block order. Whatever the thread count, the
// reduction sees the same values in the same order, so its result is
// bit-identical. Memory is one block's buffer.
//
// Every trial draws from its own counter-based stream keyed by (seed, trial)
// (core/random.h), so which thread runs a trial does not change its numbers.
#ifndef BISAC_MONTECARLO_TRIAL_BLOCKS_H_
#define BISAC_MONTECARLO_TRIAL_BLOCKS_H_

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <exception>
#include <utility>
#include <vector>

#include "montecarlo/progress.h"

namespace bisac {

// Trials per block: the unit of the deterministic reduction (and, later, of
// sharding across processes). Stated in meta.json.
inline constexpr std::uint64_t kTrialBlockSize = 64;

// Runs compute(trial, task) -> Result for every trial in [0, trials) and task
// in [0, tasks). After each block, calls reduce(first_trial, count, results)
// with results[(t - first_trial) * tasks + task]. `stop` (may be null) is
// checked before every (trial, task): once it is non-zero no new work starts
// and the function returns false without reducing the unfinished block.
// `progress` (may be null) is told of every finished trial (all its tasks).
// An exception thrown by compute is rethrown on the calling thread after the
// block.
//
// RunSelectedTrialBlocks does the same for the blocks b (trials
// [64 b, 64 b + 64)) with select(b) only, in block order (issue 7: a shard
// or an MPI rank runs its blocks; the fold of all of them happens elsewhere).
template <class Result, class Select, class Compute, class Reduce>
bool RunSelectedTrialBlocks(std::uint64_t trials, int tasks, int threads,
                            const std::atomic<int>* stop, ProgressMeter* progress,
                            Select&& select, Compute&& compute, Reduce&& reduce) {
  const auto n_tasks = static_cast<std::uint64_t>(std::max(tasks, 1));
  std::vector<Result> buffer;
  for (std::uint64_t first = 0; first < trials; first += kTrialBlockSize) {
    if (!select(first / kTrialBlockSize)) continue;
    const std::uint64_t count = std::min(kTrialBlockSize, trials - first);
    const auto jobs = static_cast<long long>(count * n_tasks);
    buffer.assign(static_cast<std::size_t>(jobs), Result{});
    std::exception_ptr error;
    std::atomic<bool> failed{false};
    std::vector<std::atomic<int>> left(count);
    for (auto& l : left) l.store(static_cast<int>(n_tasks));
#pragma omp parallel for schedule(dynamic) num_threads(std::max(threads, 1))
    for (long long j = 0; j < jobs; ++j) {
      if ((stop != nullptr && stop->load(std::memory_order_relaxed) != 0) ||
          failed.load(std::memory_order_relaxed)) {
        continue;
      }
      const std::uint64_t t = static_cast<std::uint64_t>(j) / n_tasks;
      const int task = static_cast<int>(static_cast<std::uint64_t>(j) % n_tasks);
      try {
        buffer[static_cast<std::size_t>(j)] = compute(first + t, task);
      } catch (...) {
#pragma omp critical(bisac_trial_blocks_error)
        {
          if (!error) error = std::current_exception();
        }
        failed = true;
      }
      if (progress != nullptr && --left[t] == 0) progress->TrialDone(n_tasks);
    }
    if (error) std::rethrow_exception(error);
    if (stop != nullptr && stop->load() != 0) return false;
    reduce(first, count, buffer);
  }
  return true;
}

template <class Result, class Compute, class Reduce>
bool RunTrialBlocks(std::uint64_t trials, int tasks, int threads,
                    const std::atomic<int>* stop, ProgressMeter* progress,
                    Compute&& compute, Reduce&& reduce) {
  return RunSelectedTrialBlocks<Result>(
      trials, tasks, threads, stop, progress, [](std::uint64_t) { return true; },
      std::forward<Compute>(compute), std::forward<Reduce>(reduce));
}

}  // namespace bisac

#endif  // BISAC_MONTECARLO_TRIAL_BLOCKS_H_
