// Monte Carlo throughput (montecarlo/runner.h, issue 4): one campaign of the
// default scenario (gamma_c 25 dB, psi as given, no sweep), all five schemes,
// 64 trials (one trial block), at 1 and 2 threads. Wall time (UseRealTime:
// the work runs on the runner's OpenMP threads, not the benchmark thread).
//
// BM_ManeuverableEpisodes: the same with the maneuverable scheme alone.
//
// Counters: episodes_per_s (scheme x trial episodes of 30 slots per second
// of wall time), trials.
#include <benchmark/benchmark.h>

#include <string>

#include "montecarlo/campaign.h"
#include "montecarlo/runner.h"

namespace bisac::bench {
namespace {

// The campaign of schemes `only` (every scheme when empty).
void RunCampaignBenchmark(benchmark::State& state, const std::string& only) {
  Campaign c;
  c.name = "bench";
  c.trials = 64;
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

}  // namespace
}  // namespace bisac::bench

BENCHMARK_MAIN();
