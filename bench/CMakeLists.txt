# Google Benchmark programs, one per area. Run with
#   build/bench/NAME --benchmark_out=results/bench/NAME.json --benchmark_out_format=json
function(bisac_add_benchmark name)
  add_executable(${name} ${name}.cc ${ARGN})
  target_link_libraries(${name} PRIVATE bisac::core bisac::montecarlo benchmark::benchmark)
endfunction()

bisac_add_benchmark(model_benchmark)
