# GoogleTest suites: one executable per file, registered with ctest.
include(GoogleTest)

function(bisac_add_test name)
  add_executable(${name} ${name}.cc ${ARGN})
  target_link_libraries(${name} PRIVATE bisac::core bisac::montecarlo GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE BISAC_BINARY_DIR="${PROJECT_BINARY_DIR}"
                                             BISAC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

# Core model (issue 2).
# Optimizer and schemes (issue 3).
# Monte Carlo runner (issue 4).
