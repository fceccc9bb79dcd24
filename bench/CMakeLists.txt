# Google Benchmark programs, one per area, and the peer comparison.
#   bash bench/run_benchmarks.sh   every benchmark -> results/bench/NAME.json
#   bash bench/run_peers.sh        the peer table  -> results/bench/peers.md
#
# Slot problems drawn from seeded episodes, shared by the benchmarks and the
# peer comparison.
add_library(bisac_bench_problems STATIC slot_problem_set.cc)
target_link_libraries(bisac_bench_problems PUBLIC bisac::core bisac::montecarlo)

function(bisac_add_benchmark name)
  add_executable(${name} ${name}.cc ${ARGN})
  target_link_libraries(${name} PRIVATE bisac::core bisac::montecarlo
                                        bisac_bench_problems benchmark::benchmark)
endfunction()

bisac_add_benchmark(model_benchmark)
bisac_add_benchmark(sca_benchmark)
bisac_add_benchmark(episode_benchmark)
bisac_add_benchmark(montecarlo_benchmark)
bisac_add_benchmark(lookahead_benchmark)  # the receding-horizon slot beside the greedy one

# NLopt (SLSQP, found at the top level: the lookahead planner's solver) is a peer here.
add_executable(peer_comparison peer_comparison.cc slsqp_peer.cc)
target_link_libraries(peer_comparison PRIVATE bisac::core bisac::montecarlo
                                              bisac_bench_problems ${BISAC_NLOPT_TARGET})
