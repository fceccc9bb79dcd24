// Deterministic parallel execution of Monte Carlo trials in fixed blocks
// (issue 4).
//
// Trials 0..T-1 are cut into blocks of kTrialBlockSize consecutive trials
// (the last block may be shorter). The (trial, task) pairs run in parallel
// (OpenMP threads taking the next pair, block after block) into per-block
// buffers; each finished block's buffer is handed to `reduce` on the calling
// thread, in block order. Whatever the thread count, the reduction sees the
// same values in the same order, so its result is bit-identical.
//
// Pipelined (issue 11): up to kBlocksInFlight blocks are computed at once, so
// the threads go on with block b + 1 while the calling thread (which also
// computes) reduces block b. There is no barrier between blocks: the serial
// reduction and the end-of-block tail (one thread idle while the other
// finishes the block's last episode) no longer hold the other threads.
// Memory is kBlocksInFlight blocks' buffers.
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
#include <memory>
#include <thread>
#include <utility>
#include <vector>

#include "montecarlo/progress.h"

namespace bisac {

// Trials per block: the unit of the deterministic reduction (and, later, of
// sharding across processes). Stated in meta.json.
inline constexpr std::uint64_t kTrialBlockSize = 64;

// Blocks computed at once by RunSelectedTrialBlocks (the reduction of one
// overlaps the computation of the next).
inline constexpr std::size_t kBlocksInFlight = 2;

namespace internal {

// One block's buffer and its completion counts.
template <class Result>
struct BlockBuffer {
  std::uint64_t first = 0;  // first trial
  std::uint64_t count = 0;  // trials
  std::vector<Result> results;  // results[(t - first) * tasks + task]
  std::unique_ptr<std::atomic<int>[]> left{new std::atomic<int>[kTrialBlockSize]};  // per trial
  std::atomic<std::uint64_t> pending{0};  // jobs not yet finished

  void Reset(std::uint64_t first_trial, std::uint64_t trials, std::uint64_t tasks) {
    first = first_trial;
    count = trials;
    results.assign(static_cast<std::size_t>(trials * tasks), Result{});
    for (std::uint64_t t = 0; t < trials; ++t) left[t].store(static_cast<int>(tasks));
    pending.store(trials * tasks);
  }
};

}  // namespace internal

// Runs compute(trial, task) -> Result for every trial in [0, trials) and task
// in [0, tasks). For each block, calls reduce(first_trial, count, results)
// with results[(t - first_trial) * tasks + task], on the calling thread, in
// block order. `stop` (may be null) is checked before every (trial, task):
// once it is non-zero no new work starts, no further block is reduced and
// the function returns false unless every block was already reduced (the
// blocks reduced before stay reduced).
// `progress` (may be null) is told of every finished trial (all its tasks).
// An exception thrown by compute or by reduce stops the run and is rethrown
// on the calling thread.
//
// RunSelectedTrialBlocks does the same for the blocks b (trials
// [64 b, 64 b + 64)) with select(b) only, in block order (issue 7: a shard
// or an MPI rank runs its blocks; the fold of all of them happens elsewhere).
template <class Result, class Select, class Compute, class Reduce>
bool RunSelectedTrialBlocks(std::uint64_t trials, int tasks, int threads,
                            const std::atomic<int>* stop, ProgressMeter* progress,
                            Select&& select, Compute&& compute, Reduce&& reduce) {
  const auto n_tasks = static_cast<std::uint64_t>(std::max(tasks, 1));
  std::vector<std::uint64_t> firsts;  // the selected blocks' first trials
  for (std::uint64_t first = 0; first < trials; first += kTrialBlockSize) {
    if (select(first / kTrialBlockSize)) firsts.push_back(first);
  }
  const std::uint64_t n_blocks = firsts.size();
  if (n_blocks == 0) return true;
  const std::uint64_t block_jobs = kTrialBlockSize * n_tasks;  // all blocks but the last
  auto trials_in = [&](std::uint64_t b) { return std::min(kTrialBlockSize, trials - firsts[b]); };
  const std::uint64_t jobs = (n_blocks - 1) * block_jobs + trials_in(n_blocks - 1) * n_tasks;

  internal::BlockBuffer<Result> ring[kBlocksInFlight];
  for (std::uint64_t b = 0; b < std::min<std::uint64_t>(n_blocks, kBlocksInFlight); ++b) {
    ring[b].Reset(firsts[b], trials_in(b), n_tasks);
  }
  std::atomic<std::uint64_t> next_job{0};
  std::atomic<std::uint64_t> reduced{0};  // blocks reduced (and their buffers reused)
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  auto halted = [&] {
    return failed.load(std::memory_order_relaxed) ||
           (stop != nullptr && stop->load(std::memory_order_relaxed) != 0);
  };
  auto fail = [&] {
#pragma omp critical(bisac_trial_blocks_error)
    {
      if (!error) error = std::current_exception();
    }
    failed = true;
  };
  // The calling thread: reduces the finished blocks at the head of the order
  // and readies their buffers for the blocks kBlocksInFlight later.
  auto reduce_ready = [&] {
    for (std::uint64_t r = reduced.load(); r < n_blocks && !halted(); ++r) {
      internal::BlockBuffer<Result>& buf = ring[r % kBlocksInFlight];
      if (buf.pending.load(std::memory_order_acquire) != 0) return;
      try {
        reduce(buf.first, buf.count, buf.results);
      } catch (...) {
        fail();
        return;
      }
      if (r + kBlocksInFlight < n_blocks) {
        buf.Reset(firsts[r + kBlocksInFlight], trials_in(r + kBlocksInFlight), n_tasks);
      }
      reduced.store(r + 1, std::memory_order_release);
    }
  };

#pragma omp parallel num_threads(std::max(threads, 1))
  {
    const bool caller = omp_get_thread_num() == 0;
    for (std::uint64_t g = next_job.fetch_add(1); g < jobs && !halted(); g = next_job.fetch_add(1)) {
      const std::uint64_t b = g / block_jobs;
      // Block b's buffer is free once block b - kBlocksInFlight is reduced.
      while (b >= reduced.load(std::memory_order_acquire) + kBlocksInFlight && !halted()) {
        if (caller) reduce_ready();
        if (b >= reduced.load(std::memory_order_acquire) + kBlocksInFlight) std::this_thread::yield();
      }
      if (halted()) break;
      internal::BlockBuffer<Result>& buf = ring[b % kBlocksInFlight];
      const std::uint64_t j = g - b * block_jobs;
      const std::uint64_t t = j / n_tasks;
      try {
        buf.results[static_cast<std::size_t>(j)] =
            compute(buf.first + t, static_cast<int>(j % n_tasks));
      } catch (...) {
        fail();
      }
      if (progress != nullptr && --buf.left[t] == 0) progress->TrialDone(n_tasks);
      buf.pending.fetch_sub(1, std::memory_order_acq_rel);
      if (caller) reduce_ready();
    }
    // Every job is taken; the calling thread reduces the blocks still in
    // flight as they finish (a thread waiting for a free buffer needs it).
    while (caller && reduced.load() < n_blocks && !halted()) {
      reduce_ready();
      if (reduced.load() < n_blocks) std::this_thread::yield();
    }
  }
  if (error) std::rethrow_exception(error);
  return reduced.load() == n_blocks;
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
