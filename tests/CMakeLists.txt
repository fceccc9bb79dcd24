# GoogleTest suites: one executable per file, registered with ctest.
include(GoogleTest)

# Build cost (issue 11, item 5; docs/performance.md, "Build cost of the test command"):
# - the suites are test drivers, compiled at -O1 in Release (the code under test, the
#   libraries, keeps -O3); -O3 made ekf_test.cc alone cost 64 s of CPU;
# - the third-party and standard headers that most suites include (GoogleTest, Eigen,
#   nlohmann-json: 5-7 s of CPU per unit) are precompiled once, in bisac_test_pch, and
#   every suite reuses them. A precompiled header is used only with the flags it was made
#   with, so the suites and bisac_test_pch share bisac_test_settings.
function(bisac_test_settings target)
  target_link_libraries(${target} PRIVATE bisac::core bisac::montecarlo GTest::gtest)
  target_compile_definitions(${target} PRIVATE BISAC_BINARY_DIR="${PROJECT_BINARY_DIR}"
                                               BISAC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_options(${target} PRIVATE $<$<CONFIG:Release>:-O1>)
endfunction()
# - the suites that drive the bisac binary or the campaign functions, whose run time is in the
#   code under test, compile at -O0 (BISAC_O0_DRIVERS, CMakeLists.txt), with a precompiled
#   header of their own (GCC uses one only with the optimisation level it was made with).
set(BISAC_O0_SUITES eval_command_test runner_test interrupt_test calibration_test campaign_test
    shard_test mpi_test cli_bad_input_test faults_test cli_help_test example_planner_test
    checkpoint_test resume_test scenario_test output_lock_test)
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/bisac_test_pch.cc
     CONTENT "// Host of the suites' precompiled headers (tests/CMakeLists.txt).\n")
add_library(bisac_test_pch OBJECT ${CMAKE_CURRENT_BINARY_DIR}/bisac_test_pch.cc)
bisac_test_settings(bisac_test_pch)
set(BISAC_TEST_PCH_HEADERS <gtest/gtest.h> <Eigen/Dense> <nlohmann/json.hpp>
  <algorithm> <chrono> <cmath> <filesystem> <limits> <random> <sstream> <string> <vector>)
target_precompile_headers(bisac_test_pch PRIVATE ${BISAC_TEST_PCH_HEADERS})
if(BISAC_DRIVER_COMPILE_OPTIONS)
  add_library(bisac_test_pch_o0 OBJECT ${CMAKE_CURRENT_BINARY_DIR}/bisac_test_pch.cc)
  bisac_test_settings(bisac_test_pch_o0)
  target_compile_options(bisac_test_pch_o0 PRIVATE ${BISAC_DRIVER_COMPILE_OPTIONS})
  target_precompile_headers(bisac_test_pch_o0 PRIVATE ${BISAC_TEST_PCH_HEADERS})
endif()

function(bisac_add_test name)
  add_executable(${name} ${name}.cc ${ARGN})
  bisac_test_settings(${name})
  target_link_libraries(${name} PRIVATE GTest::gtest_main)
  if(BISAC_DRIVER_COMPILE_OPTIONS AND name IN_LIST BISAC_O0_SUITES)
    target_compile_options(${name} PRIVATE ${BISAC_DRIVER_COMPILE_OPTIONS})
    target_precompile_headers(${name} REUSE_FROM bisac_test_pch_o0)
  else()
    target_precompile_headers(${name} REUSE_FROM bisac_test_pch)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

# Core model (issue 2).
bisac_add_test(channel_test)
bisac_add_test(channel_error_test)
bisac_add_test(measurement_test)
bisac_add_test(crb_test)
bisac_add_test(ekf_test)
bisac_add_test(ukf_test)
# docs/extending.md's example tracker, linked into the test as an object (its registration line).
bisac_add_test(tracker_registry_test ${PROJECT_SOURCE_DIR}/examples/tracker/sequential_ekf_tracker.cc)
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
# Paper-ready outputs (issue 16): results/tables/*.tex against their CSVs and
# results/figures/*.pdf (size, embedded fonts, metadata); Python standard
# library only, compiles nothing. Python test drivers: Debian's /usr/bin/python3
# first, as scripts/find_python.sh picks it.
find_program(BISAC_TEST_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(BISAC_TEST_PYTHON3 NAMES python3)
if(BISAC_TEST_PYTHON3)
  add_test(NAME results_outputs_test
           COMMAND ${BISAC_TEST_PYTHON3} ${PROJECT_SOURCE_DIR}/tests/results_outputs_test.py -v
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()
# results/ is what the code computes: every committed campaign (results/*/meta.json) recomputed
# with this build and compared byte for byte, every table and figure redrawn by the scripts of
# scripts/run.sh and compared, the README's numbers checked against the tables. A stale results/
# fails here; `bash scripts/run.sh` regenerates it.
if(BISAC_TEST_PYTHON3)
  add_test(NAME results_fresh_test
           COMMAND ${BISAC_TEST_PYTHON3} ${PROJECT_SOURCE_DIR}/tests/results_fresh_test.py
                   --bisac $<TARGET_FILE:bisac> --work ${CMAKE_CURRENT_BINARY_DIR}/results_fresh
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(results_fresh_test PROPERTIES TIMEOUT 600 LABELS results)
endif()
# The command line's --version and every subcommand's --help example (issue 14).
bisac_add_test(cli_help_test)
target_link_libraries(cli_help_test PRIVATE CLI11::CLI11)  # CLI11_VERSION, the reference
set(BISAC_TEST_GLOG_VERSION "${glog_VERSION}")
if(BISAC_TEST_GLOG_VERSION STREQUAL "")
  set(BISAC_TEST_GLOG_VERSION "unknown")
endif()
target_compile_definitions(cli_help_test PRIVATE BISAC_EXPECTED_VERSION="${PROJECT_VERSION}"
                                                 BISAC_EXPECTED_GLOG_VERSION="${BISAC_TEST_GLOG_VERSION}")
add_dependencies(cli_help_test bisac)  # runs the binary
# Docs (issue 14): every ```sh block of README.md and docs/*.md runs with the build's bisac
# (docs/README.md states the rule). Python: Debian's /usr/bin/python3 first, as
# scripts/find_python.sh picks it; any python3 will do (the test needs no module).
if(BISAC_TEST_PYTHON3)
  # One ctest test per page (a page that does not exist yet is skipped, status 77), and one for
  # every page added later that is not in this list.
  set(BISAC_DOCS_PAGES README.md docs/README.md docs/model.md docs/campaigns.md
      docs/reliability.md docs/clusters.md docs/cli.md docs/optimizer.md docs/performance.md
      docs/extending.md docs/python.md docs/cmake.md docs/checkpoints.md docs/trackers.md)
  set(BISAC_DOCS_TEST ${BISAC_TEST_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/docs_commands_test.py
      --source ${PROJECT_SOURCE_DIR} --bisac $<TARGET_FILE:bisac>)
  foreach(page IN LISTS BISAC_DOCS_PAGES)
    string(REGEX REPLACE "[/.]" "_" name "${page}")
    add_test(NAME docs_commands.${name} COMMAND ${BISAC_DOCS_TEST} --page ${page})
    # A listed page that is missing fails (77 is not a skip here): nothing vanishes silently.
    set_tests_properties(docs_commands.${name} PROPERTIES LABELS docs)
  endforeach()
  add_test(NAME docs_commands.unlisted COMMAND ${BISAC_DOCS_TEST} --unlisted ${BISAC_DOCS_PAGES})
  set_tests_properties(docs_commands.unlisted PROPERTIES SKIP_RETURN_CODE 77 LABELS docs)
endif()
# Planners (issue 13).
bisac_add_test(planner_test)
bisac_add_test(geometric_planner_test)
# docs/extending.md's example planner (examples/planner/, a project of its own against the
# installed package: install_consumer_test builds it so), here built from the tree: its one file
# is the planner, its registration and main. It includes <bisac/core/...> as a user does; in the
# tree that prefix holds links to the source's core/ and montecarlo/ (the installed layout), not
# one link to the source folder, which holds the build folder: a cycle that recursive walkers of
# the build tree (glob's **) never leave.
set(bisac_example_prefix ${CMAKE_CURRENT_BINARY_DIR}/example_include/bisac)
if(IS_SYMLINK ${bisac_example_prefix})  # a build folder configured when it was that one link
  file(REMOVE ${bisac_example_prefix})
endif()
file(MAKE_DIRECTORY ${bisac_example_prefix})
foreach(dir core montecarlo)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${dir} ${bisac_example_prefix}/${dir} SYMBOLIC)
endforeach()
add_executable(bisac_example_planner ${PROJECT_SOURCE_DIR}/examples/planner/toward_target_planner.cc)
target_include_directories(bisac_example_planner PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/example_include)
target_link_libraries(bisac_example_planner PRIVATE bisac::cli)
bisac_add_test(example_planner_test)
add_dependencies(example_planner_test bisac bisac_example_planner)  # runs both binaries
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
# Build identity on the installed package: a copied program rebuilt after one edit refuses the
# checkpoint its first build wrote, naming both build ids (tests/build_id_test.cmake).
add_test(NAME build_id_test
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/build_id_test
                 -DCXX_COMPILER=${CMAKE_CXX_COMPILER} -DCXX_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/build_id_test.cmake)
set_tests_properties(build_id_test PROPERTIES TIMEOUT 300)
# The Python module (issue 14): python/tests/test_*.py under pytest, with the
# interpreter the module was built for (Debian's python3, python/CMakeLists.txt).
if(TARGET bisac_python)
  foreach(suite eval episode run examples planner installed notebook trackers)
    add_test(NAME python_${suite}_test
             COMMAND ${BISAC_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     ${PROJECT_SOURCE_DIR}/python/tests/test_${suite}.py)
    set_tests_properties(python_${suite}_test PROPERTIES TIMEOUT 600 ENVIRONMENT
      "PYTHONPATH=${BISAC_PYTHON_DIR};BISAC_BINARY=$<TARGET_FILE:bisac>;BISAC_SOURCE_DIR=${PROJECT_SOURCE_DIR};BISAC_BUILD_DIR=${PROJECT_BINARY_DIR}")
  endforeach()
endif()
# What the set-up installed (pybind11, Jupyter) must not vanish from the suite: a
# failure, not a skip, when the module was not built or the notebook kernel is missing.
if(BISAC_TEST_PYTHON3)
  if(TARGET bisac_python)
    set(BISAC_SETUP_PYTHON_MODULE ON)
  elseif(NOT BISAC_BUILD_PYTHON OR BISAC_SANITIZE OR BISAC_BUILD_FUZZERS)
    set(BISAC_SETUP_PYTHON_MODULE LEFT_OUT)  # left out on purpose (top-level CMakeLists.txt)
  else()
    set(BISAC_SETUP_PYTHON_MODULE OFF)
  endif()
  add_test(NAME setup_complete_test
           COMMAND ${BISAC_TEST_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/setup_complete_test.py
                   --python-module ${BISAC_SETUP_PYTHON_MODULE} --python "${BISAC_PYTHON_EXECUTABLE}")
endif()
# Checkpoints and --resume (issue 15).
bisac_add_test(checkpoint_test)
add_dependencies(checkpoint_test bisac)  # runs the binary
bisac_add_test(resume_test)
add_dependencies(resume_test bisac)  # runs the binary
# One process per output folder: the lock, its takeover, another host's (montecarlo/output_lock.h).
bisac_add_test(output_lock_test)
add_dependencies(output_lock_test bisac)  # runs the binary
# Infeasibility policies (issue 12).
bisac_add_test(infeasible_policy_test)
bisac_add_test(robust_guarantee_test)
# The sanitizer build's negative check (issue 11, item 5): with the preset's flags
# (optimisation and debug level included), a heap-buffer overflow and a signed integer
# overflow are still reported, with the source line. Sanitizer builds only.
if(BISAC_SANITIZE)
  add_executable(sanitizer_canary sanitizer_canary.cc)
  target_link_libraries(sanitizer_canary PRIVATE bisac::options)
  add_test(NAME SanitizerCanary.HeapBufferOverflow COMMAND sanitizer_canary heap 4)
  # abort_on_error=0: the report ends the process by exit(1), not by abort(), which ctest
  # would count as a failure whatever the output says.
  set_tests_properties(SanitizerCanary.HeapBufferOverflow PROPERTIES
    PASS_REGULAR_EXPRESSION "AddressSanitizer: heap-buffer-overflow.*sanitizer_canary.cc:[0-9]+"
    ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1:abort_on_error=0")
  add_test(NAME SanitizerCanary.SignedIntegerOverflow COMMAND sanitizer_canary int 1)
  set_tests_properties(SanitizerCanary.SignedIntegerOverflow PROPERTIES
    PASS_REGULAR_EXPRESSION "sanitizer_canary.cc:[0-9]+:[0-9]+: runtime error: signed integer overflow")
endif()
# The per-slot log line's fast exact number format (issue 11).
bisac_add_test(scientific_format_test)
# The surrogate's curvature, [H]_+ (issue 11).
bisac_add_test(sca_surrogate_test)
# The per-slot evaluator from the scenario's shared constants, SlotModel (issue 11).
bisac_add_test(slot_problem_test)
# The basin check's screen against the brute-force reference (issue 11).
bisac_add_test(sca_starts_test)
# `bisac report` (the Python package's bisac.report, run by the bisac binary with Debian's
# python3): bad folders and set-ups exit 2 saying what is wrong; the page renders in headless
# Chromium with every table, image and number (Debian's chromium, installed by the test
# command's set-up, scripts/setup.sh --tests: its absence fails the test). Screenshots stay in
# build/tests/report_browser/. (Not with -DBISAC_BUILD_PYTHON=OFF: no package beside bisac.)
if(BISAC_TEST_PYTHON3 AND EXISTS ${PROJECT_BINARY_DIR}/python/bisac/report/__main__.py)
  add_test(NAME report_errors_test
           COMMAND ${BISAC_TEST_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/report_errors_test.py
                   --bisac $<TARGET_FILE:bisac> --source ${PROJECT_SOURCE_DIR}
                   --work ${CMAKE_CURRENT_BINARY_DIR}/report_errors)
  add_test(NAME report_browser_test
           COMMAND ${BISAC_TEST_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/report_browser_test.py
                   --bisac $<TARGET_FILE:bisac> --work ${CMAKE_CURRENT_BINARY_DIR}/report_browser)
  set_tests_properties(report_errors_test report_browser_test PROPERTIES TIMEOUT 900)
endif()
if(TARGET bisac_python)
  add_test(NAME python_report_test
           COMMAND ${BISAC_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${PROJECT_SOURCE_DIR}/python/tests/test_report.py)
  set_tests_properties(python_report_test PROPERTIES TIMEOUT 900 ENVIRONMENT
    "PYTHONPATH=${BISAC_PYTHON_DIR};BISAC_BINARY=$<TARGET_FILE:bisac>;BISAC_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()

# The receding-horizon planner (SPEC section 6, "lookahead").
bisac_add_test(horizon_covariance_test)
bisac_add_test(horizon_solver_test)
bisac_add_test(lookahead_planner_test)
