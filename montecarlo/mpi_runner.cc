#include "montecarlo/mpi_runner.h"

#include <mpi.h>

#include <bit>
#include <chrono>
#include <cstring>
#include <iostream>
#include <stdexcept>

#include <fmt/format.h>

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

}  // namespace

int MpiRunCommand(const CampaignSource& src, const Campaign& campaign, const RunOptions& options_in,
                  const std::string& dir, bool quiet) {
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
                             (campaign.calibrate_psi ? campaign.calibration_trials : 0),
                         options.progress_every_s);

  PreparedCampaign prepared;
  RunStatus st;
  try {
    st = PrepareCampaign(campaign, options, &progress, &prepared, &why);
  } catch (const std::exception& e) {
    Abort(rank, e.what(), 1);
  }
  if (st == RunStatus::kInvalid) {
    // Every rank sees the same input, hence the same verdict.
    if (rank == 0) std::cerr << "bisac run: error: " << why << "\n";
    MPI_Finalize();
    return 2;
  }
  if (st == RunStatus::kInterrupted) Abort(rank, "interrupted during the psi calibration", 130);

  // Every rank must run the same campaign with the same psi, to the bit.
  const std::string hash = CampaignHash(prepared.summary.campaign);
  char root_hash[17] = {};
  std::memcpy(root_hash, hash.c_str(), std::min<std::size_t>(hash.size(), 16));
  MPI_Bcast(root_hash, 17, MPI_CHAR, 0, MPI_COMM_WORLD);
  if (hash != std::string(root_hash)) {
    Abort(rank, fmt::format("campaign hash {} differs from rank 0's {} (another psi or build)",
                            hash, root_hash),
          1);
  }

  SummaryFolder folder(prepared);
  std::vector<double> wall;
  std::string buffer;
  try {
    st = RunCampaignBlocks(
        prepared, options, [&](std::uint64_t b) { return b % ranks == static_cast<std::uint64_t>(rank); },
        &progress,
        [&](BlockPartial&& p) {
          if (rank != 0) {
            buffer.clear();
            EncodeBlockPartial(p, &buffer);
            MPI_Send(buffer.data(), static_cast<int>(buffer.size()), MPI_BYTE, 0, kPartialTag,
                     MPI_COMM_WORLD);
            return;
          }
          const std::size_t point = p.point;
          const std::uint64_t block = p.block;
          std::string w;
          if (!folder.Add(std::move(p), &w)) throw std::logic_error(w);
          // The round's other blocks, in block order.
          for (int k = 1; k < size; ++k) {
            const std::uint64_t b = block + static_cast<std::uint64_t>(k);
            if (b >= blocks) break;
            MPI_Status status;
            MPI_Probe(k, kPartialTag, MPI_COMM_WORLD, &status);
            int count = 0;
            MPI_Get_count(&status, MPI_BYTE, &count);
            buffer.resize(static_cast<std::size_t>(count));
            MPI_Recv(buffer.data(), count, MPI_BYTE, k, kPartialTag, MPI_COMM_WORLD,
                     MPI_STATUS_IGNORE);
            BlockPartial q;
            if (!DecodeBlockPartial(buffer, prepared, &q, &w)) {
              throw std::runtime_error(fmt::format("from rank {}: {}", k, w));
            }
            if (q.point != point || q.block != b) {
              throw std::runtime_error(fmt::format(
                  "rank {} sent block {} of point {}, expected block {} of point {}", k, q.block,
                  q.point, b, point));
            }
            if (!folder.Add(std::move(q), &w)) throw std::logic_error(w);
          }
        },
        &wall);
  } catch (const std::exception& e) {
    Abort(rank, e.what(), 1);
  }
  progress.Finish();
  if (st == RunStatus::kInterrupted || InterruptSignal() != 0) {
    const int sig = InterruptSignal();
    Abort(rank, fmt::format("interrupted by {}; nothing written to {}", SignalName(sig), dir),
          128 + (sig != 0 ? sig : 2));
  }

  int code = 0;
  if (rank == 0) {
    CampaignSummary summary;
    if (!folder.Finish(&summary, &why)) Abort(rank, why, 1);
    for (std::size_t i = 0; i < summary.points.size() && i < wall.size(); ++i) {
      summary.points[i].wall_s = wall[i];
    }
    summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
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
    } else if (!quiet) {
      std::cerr << fmt::format("bisac run: {}: {} point(s) x {} scheme(s) x {} trials over {} MPI "
                               "rank(s) x {} thread(s), psi {:.6g}{}, {:.1f} s; wrote "
                               "{}/summary.csv, timing.csv, trajectories.csv, meta.json\n",
                               campaign.name, summary.points.size(), campaign.schemes.size(),
                               campaign.trials, size, options.threads, summary.psi,
                               summary.calibration ? " (calibrated)" : "", summary.wall_s, dir);
    }
  }
  MPI_Bcast(&code, 1, MPI_INT, 0, MPI_COMM_WORLD);
  MPI_Finalize();
  return code;
}

}  // namespace bisac
