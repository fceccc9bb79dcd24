#include "montecarlo/mpi_runner.h"

#include <mpi.h>

#include <bit>
#include <chrono>
#include <cstring>
#include <iostream>
#include <stdexcept>

#include <fmt/format.h>

#include "montecarlo/checkpoint.h"
#include "montecarlo/output_lock.h"
#include "montecarlo/progress.h"
#include "montecarlo/signals.h"
#include "montecarlo/summary_writer.h"
#include "montecarlo/trial_blocks.h"

namespace bisac {
namespace {

constexpr int kPartialTag = 7;

[[noreturn]] void Abort(int rank, const std::string& message, int code) {
  std::cerr << fmt::format("bisac run --mpi: rank {}: error: {}\n", rank, message);
  std::cerr.flush();
  MPI_Abort(MPI_COMM_WORLD, code);
  std::abort();
}

// Rank 0's string, on every rank.
void BroadcastString(std::string* s, int rank) {
  std::uint64_t n = rank == 0 ? s->size() : 0;
  MPI_Bcast(&n, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
  if (rank != 0) s->assign(static_cast<std::size_t>(n), '\0');
  constexpr std::uint64_t kChunk = 1u << 30;  // MPI counts are int
  for (std::uint64_t at = 0; at < n; at += kChunk) {
    MPI_Bcast(s->data() + at, static_cast<int>(std::min(kChunk, n - at)), MPI_CHAR, 0, MPI_COMM_WORLD);
  }
}

// Rank 0 reads the checkpoint (when resuming) and every rank gets its bytes.
CheckpointBytes BroadcastCheckpoint(const CheckpointOptions& ck, int rank) {
  CheckpointBytes c;
  if (rank == 0 && ck.resume) c = ReadCheckpointBytes(ck.path);
  int exists = c.exists ? 1 : 0;
  MPI_Bcast(&exists, 1, MPI_INT, 0, MPI_COMM_WORLD);
  c.exists = exists != 0;
  BroadcastString(&c.bytes, rank);
  BroadcastString(&c.error, rank);
  return c;
}

}  // namespace

int MpiRunCommand(const CampaignSource& src, const Campaign& campaign, const RunOptions& options_in,
                  const std::string& dir, bool quiet, const std::string& command) {
  (void)src;
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const auto start = std::chrono::steady_clock::now();
  RunOptions options = options_in;
  if (rank != 0) {
    options.progress = false;
    options.progress_every_s = 0.0;
  }

  // One process per output folder: rank 0 (which writes DIR) takes its lock
  // and every rank learns whether it did.
  OutputLock lock;
  int lock_status = rank == 0 ? LockForCommand(OutputLockPath(dir), "run", command, &lock) : 0;
  MPI_Bcast(&lock_status, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (lock_status != 0) {
    MPI_Finalize();
    return lock_status;
  }

  const auto ranks = static_cast<std::uint64_t>(size);
  const std::uint64_t blocks = BlockCount(campaign.trials);
  std::vector<SweepPoint> planned_points;
  std::string why;
  if (!campaign.Points(&planned_points, &why)) {
    if (rank == 0) std::cerr << "bisac run: error: " << why << "\n";
    MPI_Finalize();
    return 2;
  }
  std::uint64_t mine = 0;
  for (std::uint64_t b = 0; b < blocks; ++b) {
    if (b % ranks == static_cast<std::uint64_t>(rank)) {
      mine += std::min(kTrialBlockSize, campaign.trials - b * kTrialBlockSize);
    }
  }
  ProgressMeter progress(options.progress,
                         planned_points.size() * mine * campaign.schemes.size() +
                             PlannedCalibrationEpisodes(campaign),
                         options.progress_every_s);

  // Rank 0 reads the checkpoint and broadcasts its bytes; every rank opens the
  // run from them (the same psi and start everywhere) and follows rank 0's
  // verdict; only rank 0 logs and writes checkpoints (one writer per folder).
  if (rank != 0) options.checkpoint.log = nullptr;
  const CheckpointBytes checkpoint_bytes = BroadcastCheckpoint(options.checkpoint, rank);
  PreparedCampaign prepared;
  ResumedRun resumed;
  RunStatus st;
  try {
    st = OpenCheckpointedRun(campaign, ShardSpec{}, CheckpointKind::kFold, options, &progress,
                             &prepared, &resumed, &why, &checkpoint_bytes);
  } catch (const std::exception& e) {
    Abort(rank, e.what(), 1);
  }
  const bool refused = st == RunStatus::kInvalid || st == RunStatus::kRefused;
  int root_refused = refused ? 1 : 0;
  MPI_Bcast(&root_refused, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (root_refused != 0) {  // rank 0's refusal, on every rank
    if (rank == 0) std::cerr << "bisac run: error: " << why << "\n";
    MPI_Finalize();
    return 2;
  }
  if (refused) Abort(rank, "refused what rank 0 accepted: " + why, 1);
  if (st == RunStatus::kInterrupted) Abort(rank, "interrupted during the psi calibration", 130);

  // Every rank must run the same campaign with the same psi, to the bit.
  const std::string hash = CampaignHash(prepared);
  char root_hash[17] = {};
  std::memcpy(root_hash, hash.c_str(), std::min<std::size_t>(hash.size(), 16));
  MPI_Bcast(root_hash, 17, MPI_CHAR, 0, MPI_COMM_WORLD);
  if (hash != std::string(root_hash)) {
    Abort(rank, fmt::format("campaign hash {} differs from rank 0's {} (another psi or build)",
                            hash, root_hash),
          1);
  }

  SummaryFolder folder(prepared);
  if (!folder.Restore(std::move(resumed.records), &why)) Abort(rank, why, 2);
  const std::uint64_t recovered = folder.TrialsFolded();
  RunOptions ck_options = options;
  if (rank != 0) ck_options.checkpoint.path.clear();
  Checkpointer checkpoint(ck_options.checkpoint, prepared, campaign, ShardSpec{},
                          CheckpointKind::kFold, options.threads);
  checkpoint.set_trials_kept(resumed.found ? recovered : 0);
  std::vector<double> wall;
  auto write_checkpoint = [&] {
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    checkpoint.Write(EncodeRecords(folder.Snapshot()), folder.TrialsFolded(),
                     TimingSoFar(wall, prepared.points.size(), wall_s,
                                 prepared.summary.calibration_wall_s, resumed.timing));
  };
  if (checkpoint.enabled() && prepared.summary.Calibrated()) write_checkpoint();
  // Rank 0 folds in (point, block) order: the blocks of other ranks before
  // `end` are received from their owners (block b from rank b mod K; each
  // rank sends in order), whatever block the run starts at.
  const auto points = prepared.points.size();
  auto receive_until = [&](BlockPosition end) {
    std::string buffer, w;
    for (BlockPosition n = folder.Next();;) {
      if (n.block == blocks) n = {n.point + 1, 0};
      if (n.point > end.point || (n.point == end.point && n.block >= end.block) || n.point >= points) return;
      const int from = static_cast<int>(n.block % ranks);
      MPI_Status status;
      MPI_Probe(from, kPartialTag, MPI_COMM_WORLD, &status);
      int count = 0;
      MPI_Get_count(&status, MPI_BYTE, &count);
      buffer.resize(static_cast<std::size_t>(count));
      MPI_Recv(buffer.data(), count, MPI_BYTE, from, kPartialTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      BlockPartial q;
      if (!DecodeBlockPartial(buffer, prepared, &q, &w)) {
        throw std::runtime_error(fmt::format("from rank {}: {}", from, w));
      }
      if (q.point != n.point || q.block != n.block) {
        throw std::runtime_error(fmt::format("rank {} sent block {} of point {}, expected block {} "
                                             "of point {}", from, q.block, q.point, n.block, n.point));
      }
      if (!folder.Add(std::move(q), &w)) throw std::logic_error(w);
      n = {n.point, n.block + 1};
    }
  };
  try {
    st = RunCampaignBlocks(
        prepared, options, [&](std::uint64_t b) { return b % ranks == static_cast<std::uint64_t>(rank); },
        &progress,
        [&](BlockPartial&& p) {
          if (rank != 0) {
            std::string buffer;
            EncodeBlockPartial(p, &buffer);
            MPI_Send(buffer.data(), static_cast<int>(buffer.size()), MPI_BYTE, 0, kPartialTag,
                     MPI_COMM_WORLD);
            return;
          }
          const BlockPosition own{p.point, p.block};
          receive_until(own);  // a resumed run's first blocks
          std::string w;
          if (!folder.Add(std::move(p), &w)) throw std::logic_error(w);
          receive_until({own.point, own.block + ranks});  // the round's other blocks
          if (checkpoint.Due()) write_checkpoint();
        },
        &wall, folder.Next());
    if (rank == 0 && st == RunStatus::kOk) receive_until({points, 0});
  } catch (const std::exception& e) {
    Abort(rank, e.what(), 1);
  }
  progress.Finish();
  if (st == RunStatus::kInterrupted || InterruptSignal() != 0) {
    const int sig = InterruptSignal();
    std::string note;
    if (rank == 0) {
      if (checkpoint.enabled() && folder.TrialsFolded() > 0) write_checkpoint();
      note = "; " + InterruptedCheckpointNote(checkpoint.Report(resumed.found, recovered),
                                              options.checkpoint.resume_command);
    }
    Abort(rank, fmt::format("interrupted by {}; no results written to {}{}", SignalName(sig), dir, note),
          128 + (sig != 0 ? sig : 2));
  }

  int code = 0;
  if (rank == 0) {
    CampaignSummary summary;
    if (!folder.Finish(&summary, &why)) Abort(rank, why, 1);
    summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    wall.resize(summary.points.size(), 0.0);
    AddEarlierTiming(resumed.timing, &wall, &summary.wall_s, &summary.calibration_wall_s);
    for (std::size_t i = 0; i < summary.points.size(); ++i) summary.points[i].wall_s = wall[i];
    summary.distribution = {
        {"mode", "mpi"},
        {"ranks", size},
        {"threads_per_rank", options.threads},
        {"campaign_hash", hash},
        {"block_assignment", "round robin: rank r runs blocks b with b mod ranks == r"},
        {"timing_note", "timing.csv solver times are folded from every rank's statistics; "
                        "point and wall times are rank 0's elapsed times"}};
    if (!WriteCampaignOutputs(dir, summary, &why)) {
      std::cerr << "bisac run: error: " << why << "\n";
      code = 1;
    } else if (!options.checkpoint.path.empty() && !RemoveCheckpoint(options.checkpoint.path, &why)) {
      std::cerr << "bisac run: warning: " << why << "\n";
    }
    for (const std::string& w : PsiCalibrationWarnings(summary)) std::cerr << "bisac run: warning: " << w << "\n";
    if (code == 0 && !quiet) {
      std::cerr << fmt::format("bisac run: {}: {} point(s) x {} scheme(s) x {} trials over {} MPI "
                               "rank(s) x {} thread(s), {}, {:.1f} s; wrote "
                               "{}/summary.csv, timing.csv, trajectories.csv, meta.json\n",
                               campaign.name, summary.points.size(), campaign.schemes.size(),
                               campaign.trials, size, options.threads, PsiText(summary),
                               summary.wall_s, dir);
    }
  }
  MPI_Bcast(&code, 1, MPI_INT, 0, MPI_COMM_WORLD);
  MPI_Finalize();
  return code;
}

}  // namespace bisac
