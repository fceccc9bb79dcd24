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
bisac_add_test(channel_test)
bisac_add_test(channel_error_test)
bisac_add_test(measurement_test)
bisac_add_test(crb_test)
bisac_add_test(ekf_test)
bisac_add_test(robust_snr_test)
bisac_add_test(random_test)
bisac_add_test(scenario_test)
bisac_add_test(eval_command_test)
add_dependencies(eval_command_test bisac)  # runs the binary
# Optimizer and schemes (issue 3).
bisac_add_test(sca_optimizer_test)
bisac_add_test(reference_solver_test)
# Monte Carlo runner (issue 4).
bisac_add_test(statistics_test)
bisac_add_test(scheme_statistics_test)
bisac_add_test(runner_test)
add_dependencies(runner_test bisac)  # runs the binary
bisac_add_test(interrupt_test)
add_dependencies(interrupt_test bisac)  # runs the binary
bisac_add_test(calibration_test)
add_dependencies(calibration_test bisac)  # runs the binary
bisac_add_test(pcrb_bound_test)
bisac_add_test(nees_consistency_test)
bisac_add_test(outage_test)
bisac_add_test(campaign_test)
add_dependencies(campaign_test bisac)  # runs the binary
# Shards, merge and MPI (issue 7).
bisac_add_test(shard_test)
add_dependencies(shard_test bisac)  # runs the binary
if(BISAC_WITH_MPI)
  bisac_add_test(mpi_test)
  target_compile_definitions(mpi_test PRIVATE BISAC_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(mpi_test bisac)  # runs the binary under mpirun
endif()
# Hardening (issue 6).
bisac_add_test(robustness_test)
bisac_add_test(cli_bad_input_test)
add_dependencies(cli_bad_input_test bisac)  # runs the binary
bisac_add_test(faults_test)
add_dependencies(faults_test bisac)  # runs the binary
# The installed CMake package and Python module (issue 14): install into a
# temporary prefix, build and run examples/consumer against it.
include(GNUInstallDirs)
if(TARGET bisac_python)
  set(BISAC_INSTALL_TEST_PYTHON ${BISAC_PYTHON_EXECUTABLE})
endif()
add_test(NAME install_consumer_test
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_test -DLIBDIR=${CMAKE_INSTALL_LIBDIR}
                 -DCXX_COMPILER=${CMAKE_CXX_COMPILER} -DCXX_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
                 -DPYTHON=${BISAC_INSTALL_TEST_PYTHON}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
set_tests_properties(install_consumer_test PROPERTIES TIMEOUT 300)
# The Python module (issue 14): python/tests/test_*.py under pytest, with the
# interpreter the module was built for (Debian's python3, python/CMakeLists.txt).
if(TARGET bisac_python)
  foreach(suite eval episode run examples)
    add_test(NAME python_${suite}_test
             COMMAND ${BISAC_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     ${PROJECT_SOURCE_DIR}/python/tests/test_${suite}.py)
    set_tests_properties(python_${suite}_test PROPERTIES TIMEOUT 600 ENVIRONMENT
      "PYTHONPATH=${BISAC_PYTHON_DIR};BISAC_BINARY=$<TARGET_FILE:bisac>;BISAC_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  endforeach()
endif()
