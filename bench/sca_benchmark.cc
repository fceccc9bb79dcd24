// Microbenchmarks of the per-slot optimizer (core/sca_optimizer.h, SPEC
// section 5) on a fixed set of slot problems drawn from seeded episodes of
// the default scenario (bench/slot_problem_set.h, DrawSpec::Micro: seed 2024,
// gamma_c off and 25 dB, trial 0 of semi_dynamic_f1 and of maneuverable,
// slots 2..30: 58 semi-dynamic and 58 maneuverable problems). Each benchmark
// iteration solves the next problem of its set, so times are per slot.
//
//   BM_ScaOneStep/<surrogate>/<class>    one SCA step: max_iterations = 1 and
//                                        max_restarts = 0 (set-up, feasibility
//                                        analysis, one convex subproblem)
//   BM_ScaSlotSolve/<surrogate>/<class>  a whole slot solve, ScaOptions from
//                                        the scenario (k_max 20, eta 1e-4,
//                                        2 restarts for proximal)
//   BM_ScaSlotSolve/proximal_<variant>/<class>  the same with Ceres TinySolver
//                                        for every KKT system (ceres_tiny_solver),
//                                        the first-order tau I surrogate
//                                        (first_order), or both
//   BM_ReferenceSolve/<class>            the exhaustive reference solver
//
// Counters (per solve): sca_iters, subproblems (KKT solver runs),
// starts, rejections (majorization rejections); for whole solves crb_gap_mean / crb_gap_max = CRB / CRB_reference
// - 1 over the set (computed once, outside the timed loop), and
// off_0.1pct = problems more than 0.1 % above the reference.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "bench/slot_problem_set.h"
#include "core/reference_solver.h"
#include "core/sca_optimizer.h"
#include "core/scenario.h"

namespace bisac::bench {
namespace {

enum class Class { kSemiDynamic, kManeuverable };

struct ProblemSet {
  Scenario scenario;
  std::vector<SlotProblem> semi, man;
  std::vector<double> ref_semi, ref_man;  // reference CRB (NaN: none found)
  ProblemSet() {
    for (const DrawnProblem& d : DrawSlotProblems(scenario, DrawSpec::Micro())) {
      (d.problem.move_uav2 ? man : semi).push_back(d.problem);
    }
  }
  const std::vector<SlotProblem>& Get(Class c) const {
    return c == Class::kSemiDynamic ? semi : man;
  }
  // Reference optima, computed on first use.
  const std::vector<double>& Reference(Class c) {
    std::vector<double>& r = c == Class::kSemiDynamic ? ref_semi : ref_man;
    if (r.empty()) {
      const ReferenceSolver ref(scenario);
      for (const SlotProblem& p : Get(c)) {
        const ReferenceResult res = ref.Solve(p);
        r.push_back(res.found ? res.crb_m2 : std::nan(""));
      }
    }
    return r;
  }
};

ProblemSet& Set() {
  static ProblemSet set;
  return set;
}

// A variant of the proximal scheme (docs/optimizer.md compares them).
struct Variant {
  const char* name;
  ScaCurvature curvature;
  SubproblemSolver solver;
};
constexpr Variant kDefault{"", ScaCurvature::kHessian, SubproblemSolver::kNewton};

void ScaBench(benchmark::State& state, ScaSurrogate surrogate, Class c, bool one_step,
              Variant variant) {
  ProblemSet& set = Set();
  const std::vector<SlotProblem>& problems = set.Get(c);
  ScaOptions opt = ScaOptions::FromScenario(set.scenario);
  opt.surrogate = surrogate;
  opt.curvature = variant.curvature;
  opt.subproblem_solver = variant.solver;
  if (one_step) {
    opt.max_iterations = 1;
    opt.max_restarts = 0;
  }
  const ScaOptimizer sca(set.scenario, opt);
  std::size_t i = 0;
  double iters = 0, subproblems = 0, starts = 0, rejections = 0;
  for (auto _ : state) {
    ScaSummary sum;
    UavPair q = sca.Solve(problems[i], &sum);
    benchmark::DoNotOptimize(q);
    iters += sum.iterations;
    subproblems += sum.subproblem_solves;
    starts += sum.starts;
    rejections += sum.majorization_rejections;
    i = (i + 1) % problems.size();
  }
  state.counters["sca_iters"] = benchmark::Counter(iters, benchmark::Counter::kAvgIterations);
  state.counters["subproblems"] =
      benchmark::Counter(subproblems, benchmark::Counter::kAvgIterations);
  state.counters["starts"] = benchmark::Counter(starts, benchmark::Counter::kAvgIterations);
  state.counters["rejections"] =
      benchmark::Counter(rejections, benchmark::Counter::kAvgIterations);
  state.counters["problems"] = static_cast<double>(problems.size());
  if (!one_step) {
    // CRB gap to the reference over the whole set (untimed).
    const std::vector<double>& ref = set.Reference(c);
    double sum_gap = 0.0, max_gap = 0.0;
    int n = 0, off = 0;
    for (std::size_t k = 0; k < problems.size(); ++k) {
      if (std::isnan(ref[k])) continue;
      const UavPair q = sca.Solve(problems[k], nullptr);
      const SlotEvaluator ev(set.scenario, problems[k]);
      const double gap = ev.Crb(q) / ref[k] - 1.0;
      sum_gap += gap;
      max_gap = std::max(max_gap, gap);
      off += gap > 1e-3 ? 1 : 0;
      ++n;
    }
    state.counters["crb_gap_mean"] = n > 0 ? sum_gap / n : 0.0;
    state.counters["crb_gap_max"] = max_gap;
    state.counters["off_0.1pct"] = off;
  }
}

void ReferenceBench(benchmark::State& state, Class c) {
  ProblemSet& set = Set();
  const std::vector<SlotProblem>& problems = set.Get(c);
  const ReferenceSolver ref(set.scenario);
  std::size_t i = 0;
  double evals = 0;
  for (auto _ : state) {
    ReferenceResult r = ref.Solve(problems[i]);
    benchmark::DoNotOptimize(r);
    evals += static_cast<double>(r.evaluations);
    i = (i + 1) % problems.size();
  }
  state.counters["crb_evals"] = benchmark::Counter(evals, benchmark::Counter::kAvgIterations);
}

const char* Name(Class c) { return c == Class::kSemiDynamic ? "semi_dynamic" : "maneuverable"; }

void Register() {
  for (ScaSurrogate s : {ScaSurrogate::kProximal, ScaSurrogate::kLetter}) {
    for (Class c : {Class::kSemiDynamic, Class::kManeuverable}) {
      const std::string tail = std::string(ToString(s)) + "/" + Name(c);
      benchmark::RegisterBenchmark(("BM_ScaOneStep/" + tail).c_str(), ScaBench, s, c, true,
                                   kDefault)
          ->Unit(benchmark::kMicrosecond);
      benchmark::RegisterBenchmark(("BM_ScaSlotSolve/" + tail).c_str(), ScaBench, s, c, false,
                                   kDefault)
          ->Unit(benchmark::kMicrosecond);
    }
  }
  // The proximal scheme's alternatives: Ceres TinySolver for every KKT
  // system, and the first-order (tau I) surrogate.
  for (const Variant& v : {Variant{"ceres_tiny_solver", ScaCurvature::kHessian,
                                   SubproblemSolver::kCeresTinySolver},
                           Variant{"first_order", ScaCurvature::kIdentity,
                                   SubproblemSolver::kNewton},
                           Variant{"first_order_ceres", ScaCurvature::kIdentity,
                                   SubproblemSolver::kCeresTinySolver}}) {
    for (Class c : {Class::kSemiDynamic, Class::kManeuverable}) {
      const std::string name = std::string("BM_ScaSlotSolve/proximal_") + v.name + "/" + Name(c);
      benchmark::RegisterBenchmark(name.c_str(), ScaBench, ScaSurrogate::kProximal, c, false, v)
          ->Unit(benchmark::kMicrosecond);
    }
  }
  for (Class c : {Class::kSemiDynamic, Class::kManeuverable}) {
    benchmark::RegisterBenchmark((std::string("BM_ReferenceSolve/") + Name(c)).c_str(),
                                 ReferenceBench, c)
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
