# The installed package, run by ctest as `cmake -P`:
#   1. cmake --install BUILD_DIR --prefix WORK_DIR/prefix, then the prefix is
#      moved (the package must be relocatable);
#   2. examples/consumer is configured afresh against the moved prefix
#      (CMAKE_PREFIX_PATH), built and run; it links bisac::core and
#      bisac::montecarlo;
#   3. its "crb_m2 <value>" (bisac::core) and "eval_crb_m2 <value>"
#      (bisac::montecarlo) must equal, digit for digit, the crb_m2 that the
#      installed `bisac eval --u 100,100 --q1 140,100 --q2 120,200` prints
#      (all are the shortest text that reads back to the double);
#   4. examples/planner (a user's planner in one file, linking bisac::cli) is
#      built against the moved prefix: its executable runs an episode of
#      `toward_target` and a campaign with schemes = ["toward_target",
#      "maneuverable"]; its maneuverable episode trace, campaign trajectories and
#      summary rows must equal the installed `bisac`'s byte for byte, the
#      wall-time column solve_us aside;
#   5. with PYTHON set, the installed Python package gives the same value.
cmake_minimum_required(VERSION 3.25)

function(run_checked what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "install_test: ${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(run_out "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE "${WORK_DIR}")
set(installed "${WORK_DIR}/prefix")
set(prefix "${WORK_DIR}/moved-prefix")

run_checked("cmake --install" ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${installed}")
file(RENAME "${installed}" "${prefix}")
foreach(f include/bisac/core/crb.h include/bisac/montecarlo/runner.h
          include/bisac/montecarlo/cli/command_line.h ${LIBDIR}/libbisac_core.a
          ${LIBDIR}/libbisac_montecarlo.a ${LIBDIR}/libbisac_cli.a ${LIBDIR}/cmake/bisac/bisacConfig.cmake
          ${LIBDIR}/cmake/bisac/bisacConfigVersion.cmake ${LIBDIR}/cmake/bisac/bisacTargets.cmake bin/bisac)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "install_test: ${f} is not installed")
  endif()
endforeach()

set(launcher "")
if(CXX_LAUNCHER)
  set(launcher "-DCMAKE_CXX_COMPILER_LAUNCHER=${CXX_LAUNCHER}")
endif()
run_checked("configuring examples/consumer" ${CMAKE_COMMAND}
            -S "${SOURCE_DIR}/examples/consumer" -B "${WORK_DIR}/consumer"
            -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}" ${launcher}
            "-DCMAKE_PREFIX_PATH=${prefix}")
run_checked("building examples/consumer" ${CMAKE_COMMAND} --build "${WORK_DIR}/consumer")
run_checked("running crb_consumer" "${WORK_DIR}/consumer/crb_consumer")
if(NOT run_out MATCHES "^crb_m2 ([^\n]+)\neval_crb_m2 ([^\n]+)\n$")
  message(FATAL_ERROR "install_test: crb_consumer printed '${run_out}', not "
                      "'crb_m2 <value>' and 'eval_crb_m2 <value>'")
endif()
set(consumer_value "${CMAKE_MATCH_1}")
set(consumer_eval_value "${CMAKE_MATCH_2}")

run_checked("bisac eval" "${prefix}/bin/bisac" eval --u 100,100 --q1 140,100 --q2 120,200)
if(NOT run_out MATCHES "\"crb_m2\": ([^,\n]+),")
  message(FATAL_ERROR "install_test: no crb_m2 in bisac eval's output:\n${run_out}")
endif()
set(cli_value "${CMAKE_MATCH_1}")
if(NOT consumer_value STREQUAL cli_value OR NOT consumer_eval_value STREQUAL cli_value)
  message(FATAL_ERROR "install_test: crb_consumer printed crb_m2 ${consumer_value} and "
                      "eval_crb_m2 ${consumer_eval_value}, bisac eval ${cli_value}")
endif()
message(STATUS "install_test: crb_m2 ${consumer_value} from the consumer (core and montecarlo) "
               "and from bisac eval")

include("${CMAKE_CURRENT_LIST_DIR}/install_test_planner.cmake")

if(PYTHON)
  file(GLOB pydir "${prefix}/lib/python*/site-packages")
  if(NOT pydir)
    message(FATAL_ERROR "install_test: the Python package is not installed under ${prefix}/lib")
  endif()
  run_checked("import bisac from the prefix" ${CMAKE_COMMAND} -E env "PYTHONPATH=${pydir}"
              "${PYTHON}" -c "import bisac\nprint(repr(bisac.eval((100, 100), (140, 100), (120, 200))['crb_m2']))")
  string(STRIP "${run_out}" py_value)
  if(NOT py_value STREQUAL cli_value)
    message(FATAL_ERROR "install_test: the installed Python module gives crb_m2 ${py_value}, "
                        "bisac eval ${cli_value}")
  endif()
  message(STATUS "install_test: the installed Python module gives the same crb_m2")
endif()
