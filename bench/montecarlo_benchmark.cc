// Monte Carlo throughput (montecarlo/runner.h, issue 4): one campaign of the
// default scenario (gamma_c 25 dB, psi as given, no sweep), all five schemes,
// 64 trials (one trial block), at 1 and 2 threads. Wall time (UseRealTime:
// the work runs on the runner's OpenMP threads, not the benchmark thread).
//
// BM_ManeuverableEpisodes: the same with the maneuverable scheme alone.
// BM_ManeuverableEpisodesBatch: the maneuverable scheme over 512 trials
// (eight trial blocks) per iteration: the steady state of a long campaign,
// where the per-campaign set-up and the summary (Finish) are paid once per
// 512 trials instead of per 64 and each block's end-of-block barrier is
// 1/8 of the iteration's.
//
// Counters: episodes_per_s (scheme x trial episodes of 30 slots per second
// of wall time), trials, cpu_ms (CPU time of the whole process, every thread,
// user and system, per iteration: on a loaded machine the wall time says how
// many cores the run got, cpu_ms what the work costs; 1- and 2-thread cpu_ms
// equal means no cost from the second thread, such as contention or spinning).
#include <benchmark/benchmark.h>

#include <time.h>

#include <cstdint>
#include <string>

#include "montecarlo/campaign.h"
#include "montecarlo/runner.h"

namespace bisac::bench {
namespace {

// CPU time of the process (all threads, user and system) [s].
double ProcessCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The campaign of schemes `only` (every scheme when empty), `trials` trials.
void RunCampaignBenchmark(benchmark::State& state, const std::string& only,
                          std::uint64_t trials = 64) {
  Campaign c;
  c.name = "bench";
  c.trials = trials;
  c.seed = 1;
  for (const std::string& label : SchemeLabels()) {
    SchemeConfig sc;
    if ((only.empty() || label == only) && ParseSchemeLabel(label, &sc)) {
      c.schemes.push_back(sc);
    }
  }
  RunOptions opt;
  opt.threads = static_cast<int>(state.range(0));
  double episodes = 0;
  const double cpu0 = ProcessCpuSeconds();
  for (auto _ : state) {
    CampaignSummary summary;
    std::string why;
    if (RunCampaign(c, opt, &summary, &why) != RunStatus::kOk) {
      state.SkipWithError(why.c_str());
      break;
    }
    benchmark::DoNotOptimize(summary.points.data());
    episodes += static_cast<double>(c.trials * c.schemes.size());
  }
  state.counters["episodes_per_s"] = benchmark::Counter(episodes, benchmark::Counter::kIsRate);
  state.counters["trials"] = static_cast<double>(c.trials);
  state.counters["cpu_ms"] = benchmark::Counter(1e3 * (ProcessCpuSeconds() - cpu0),
                                                benchmark::Counter::kAvgIterations);
}

void BM_MonteCarloCampaign(benchmark::State& state) { RunCampaignBenchmark(state, ""); }
BENCHMARK(BM_MonteCarloCampaign)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// Maneuverable episodes only (issue 11's throughput figure: 30-slot
// maneuverable episodes per second on 2 threads).
void BM_ManeuverableEpisodes(benchmark::State& state) {
  RunCampaignBenchmark(state, "maneuverable");
}
BENCHMARK(BM_ManeuverableEpisodes)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// The same over 512 trials (eight blocks) per iteration.
void BM_ManeuverableEpisodesBatch(benchmark::State& state) {
  RunCampaignBenchmark(state, "maneuverable", 512);
}
BENCHMARK(BM_ManeuverableEpisodesBatch)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace bisac::bench

BENCHMARK_MAIN();
