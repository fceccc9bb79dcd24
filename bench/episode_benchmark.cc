// Microbenchmarks of one whole episode (core/episode.h, Algorithm 1: N = 30
// slots of EKF predict, channel-error bound, slot solve, measurement draw and
// update) per scheme of SPEC section 6, default scenario (gamma_c 25 dB).
// `static` does no optimization: it times the EKF loop alone. Each iteration
// runs Episode::Run(seed 2024, trial), trial cycling over 0..7, so every
// scheme sees the same eight truth/measurement draws.
//
// Counters: slots_per_s (slots 2..N per CPU second of the benchmark thread:
// Google Benchmark divides rates by CPU time unless UseRealTime), sca_iters_per_slot,
// solve_us_per_slot (the optimizer's wall-time share, SlotRecord::solve_us),
// infeasible_slots per episode (static: slots whose SNR constraint is unmet).
#include <benchmark/benchmark.h>

#include <cstdint>
#include <string>
#include <vector>

#include "core/episode.h"
#include "core/planner_registry.h"
#include "core/scenario.h"
#include "core/scheme.h"

namespace bisac::bench {
namespace {

void EpisodeBench(benchmark::State& state, SchemeConfig scheme) {
  const Scenario s;
  const Episode episode(s, scheme);
  std::uint64_t trial = 0;
  double slots = 0, iters = 0, solve_us = 0, infeasible = 0;
  for (auto _ : state) {
    std::vector<SlotRecord> rec = episode.Run(2024, trial);
    benchmark::DoNotOptimize(rec.data());
    for (const SlotRecord& r : rec) {
      if (r.slot < 2) continue;
      slots += 1;
      iters += r.sca_iters;
      solve_us += r.solve_us;
      infeasible += r.feasible ? 0 : 1;
    }
    trial = (trial + 1) % 8;
  }
  state.counters["slots_per_s"] = benchmark::Counter(slots, benchmark::Counter::kIsRate);
  state.counters["sca_iters_per_slot"] = slots > 0 ? iters / slots : 0.0;
  state.counters["solve_us_per_slot"] = slots > 0 ? solve_us / slots : 0.0;
  state.counters["infeasible_slots"] =
      benchmark::Counter(infeasible, benchmark::Counter::kAvgIterations);
}

void Register() {
  // Every registered planner (core/planner_registry.h).
  for (const std::string& name : PlannerNames()) {
    const SchemeConfig sc{name};
    benchmark::RegisterBenchmark(("BM_Episode/" + sc.Label()).c_str(), EpisodeBench, sc)
        ->Unit(benchmark::kMillisecond);
  }
}

}  // namespace
}  // namespace bisac::bench

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  bisac::bench::Register();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
