// Slot problems for the benchmarks (issue 5): drawn from seeded closed-loop
// episodes of a scenario, exactly as Episode::Run poses them (SPEC section 5),
// so that microbenchmarks and the peer comparison time realistic problems and
// every solver (C++ or Python) sees the same ones.
#ifndef BISAC_BENCH_SLOT_PROBLEM_SET_H_
#define BISAC_BENCH_SLOT_PROBLEM_SET_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/episode.h"
#include "core/scenario.h"
#include "core/scheme.h"
#include "core/slot_problem.h"

namespace bisac::bench {

// One slot problem and where it came from.
struct DrawnProblem {
  SlotProblem problem;
  std::string scheme;      // SchemeConfig::Label() of the episode
  std::string gamma;       // "off" or the threshold in dB, e.g. "25"
  std::uint64_t seed = 0;
  std::uint64_t trial = 0;
  int slot = 0;            // n (>= 2)
  // The positions the episode's own optimizer chose for this slot (q[n]):
  // re-solving `problem` with the episode's ScaOptimizer must reproduce them.
  UavPair episode_q{Vec2::Zero(), Vec2::Zero()};
};

// Which episodes to draw from.
struct DrawSpec {
  std::uint64_t seed = 2024;
  // gamma_c values (nullopt: off).
  std::vector<std::optional<double>> gammas_db{std::nullopt, 25.0};
  // Per scheme, the trials to run.
  struct Source {
    SchemeConfig scheme;
    std::vector<std::uint64_t> trials;
  };
  std::vector<Source> sources;

  // The default set of the peer comparison: per gamma, semi_dynamic_f1
  // (trial 0), semi_dynamic_f2 (trial 1) and maneuverable (trials 0, 1):
  // 2 x (29 + 29 + 58) = 232 problems, half semi-dynamic, half maneuverable.
  static DrawSpec PeerDefault();
  // A smaller set for microbenchmarks: one trial per scheme and gamma.
  static DrawSpec Micro();
};

// Reconstructs every slot problem n = 2..N of the episodes in `spec` from the
// SlotRecords (u_hat = x_pred position, previous = q[n-1], eps, gamma_c,
// Vmax dT, d_min, move flags as in Episode::Run).
std::vector<DrawnProblem> DrawSlotProblems(const Scenario& base,
                                           const DrawSpec& spec);

// "off" or e.g. "25".
std::string GammaLabel(const std::optional<double>& gamma_db);

// The file format read by bench/cvxopt_sca_peer.py: the scenario's model
// constants (linear units) and every problem with its robust-SNR disc.
nlohmann::json ToJson(const Scenario& s, const std::vector<DrawnProblem>& problems);

}  // namespace bisac::bench

#endif  // BISAC_BENCH_SLOT_PROBLEM_SET_H_
