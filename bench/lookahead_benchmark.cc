// One slot of the receding-horizon planner (core/lookahead_planner.h; SPEC
// section 6, "lookahead") beside the greedy slot on the same inputs: the slot
// contexts (x_hat[n|n-1], M[n|n-1], eps_n, q[n-1]) of eight seeded
// maneuverable episodes (default scenario, gamma_c 25 dB, slots 2..21, so no
// horizon up to K = 10 is cut at slot N),
// cycled in the same order by every benchmark.
//   BM_GreedySlot       the maneuverable scheme's slot solve, objective pcrb (= lookahead K = 1)
//   BM_LookaheadSlot/K  LookaheadPlanner::PlanHorizon at horizon K, warm start = holding the
//                       positions (no previous plan: the first planned slot's case)
// Counter: solves_per_s (per CPU second).
#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>

#include "core/episode.h"
#include "core/lookahead_planner.h"
#include "core/planner_registry.h"
#include "core/scenario.h"

namespace bisac::bench {
namespace {

struct Contexts {
  Scenario scenario;
  std::vector<PlannerContext> slots;
};

const Contexts& TheContexts() {
  static const Contexts c = [] {
    Contexts out;
    const Episode episode(out.scenario, SchemeConfig{"maneuverable"});
    for (std::uint64_t trial = 0; trial < 8; ++trial) {
      const std::vector<SlotRecord> recs = episode.Run(2024, trial);
      for (int n = 2; n <= 21; ++n) {  // K = 10 fits before slot N = 30
        PlannerContext ctx;
        ctx.slot = n;
        ctx.u_hat = PositionOf(recs[n - 1].x_pred);
        ctx.x_pred = recs[n - 1].x_pred;
        ctx.m_pred = recs[n - 1].m_pred;
        ctx.eps = recs[n - 1].eps;
        ctx.previous = recs[n - 2].q;
        out.slots.push_back(ctx);
      }
    }
    return out;
  }();
  return c;
}

void BM_GreedySlot(benchmark::State& state) {
  const Contexts& c = TheContexts();
  Scenario s = c.scenario;
  s.objective = Objective::kPcrb;
  const auto planner = CreatePlanner("maneuverable", s);
  std::size_t i = 0;
  for (auto _ : state) {
    PlannerContext ctx = c.slots[i++ % c.slots.size()];
    ctx.scenario = &s;
    PlannerSummary summary;
    benchmark::DoNotOptimize(planner->Plan(ctx, &summary));
  }
  state.counters["solves_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                      benchmark::Counter::kIsRate);
}
BENCHMARK(BM_GreedySlot);

void BM_LookaheadSlot(benchmark::State& state) {
  const Contexts& c = TheContexts();
  Scenario s = c.scenario;
  s.horizon_slots = static_cast<int>(state.range(0));
  const LookaheadPlanner planner(s, LookaheadPlannerOptions{});
  std::size_t i = 0;
  for (auto _ : state) {
    PlannerContext ctx = c.slots[i++ % c.slots.size()];
    ctx.scenario = &s;
    PlannerSummary summary;
    benchmark::DoNotOptimize(planner.PlanHorizon(ctx, {}, &summary));
  }
  state.counters["solves_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                      benchmark::Counter::kIsRate);
}
BENCHMARK(BM_LookaheadSlot)->Arg(2)->Arg(5)->Arg(10);

}  // namespace
}  // namespace bisac::bench

BENCHMARK_MAIN();
