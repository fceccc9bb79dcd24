# Build identity on the installed package, run by ctest as `cmake -P`
# (docs/checkpoints.md, "Build identity"):
#   1. cmake --install BUILD_DIR --prefix WORK_DIR/prefix;
#   2. tests/build_id_project is copied to WORK_DIR (the checkout is never
#      edited), configured against the prefix, built; its probe writes a
#      checkpoint, and the same build resumes it;
#   3. one source file of the copy (probe.cc) is changed and rebuilt in the
#      same build folder, without reconfiguring: only it and the generated
#      id recompile, the id changes, and the resume is refused (exit 2),
#      naming both ids.
# Arguments (-D): BUILD_DIR, SOURCE_DIR, WORK_DIR, CXX_COMPILER, CXX_LAUNCHER.
cmake_minimum_required(VERSION 3.25)

function(run what expect_rc)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL expect_rc)
    message(FATAL_ERROR "build_id_test: ${what} exited ${rc}, not ${expect_rc}:\n${out}\n${err}")
  endif()
  set(run_out "${out}" PARENT_SCOPE)
  set(run_err "${err}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")
run("cmake --install" 0 ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")
file(COPY "${SOURCE_DIR}/tests/build_id_project/" DESTINATION "${WORK_DIR}/project")
set(launcher "")
if(CXX_LAUNCHER)
  set(launcher "-DCMAKE_CXX_COMPILER_LAUNCHER=${CXX_LAUNCHER}")
endif()
set(build "${WORK_DIR}/build")
# No build type: no optimisation, the cheapest compile of probe.cc.
run("configuring the probe" 0 ${CMAKE_COMMAND} -S "${WORK_DIR}/project" -B "${build}"
    "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}" ${launcher} "-DCMAKE_PREFIX_PATH=${prefix}")
run("building the probe" 0 ${CMAKE_COMMAND} --build "${build}")
set(probe "${build}/build_id_probe")
run("probe id" 0 "${probe}" id)
string(STRIP "${run_out}" id_before)
if(NOT id_before MATCHES "^[0-9a-f]+$")
  message(FATAL_ERROR "build_id_test: the probe's build id is '${id_before}'")
endif()
file(READ "${prefix}/lib/cmake/bisac/bisac_libraries.buildid" library_id)
string(STRIP "${library_id}" library_id)
if(id_before STREQUAL library_id)
  message(FATAL_ERROR "build_id_test: the probe's id is the libraries' (${library_id}): its own "
                      "source is not in it")
endif()
run("probe write" 0 "${probe}" write "${WORK_DIR}/ck")
run("probe resume, same build" 0 "${probe}" resume "${WORK_DIR}/ck")

# One source file changes; the same build folder is rebuilt.
file(APPEND "${WORK_DIR}/project/probe.cc" "// changed after the first build\n")
run("rebuilding the probe" 0 ${CMAKE_COMMAND} --build "${build}" --verbose)
string(REGEX MATCHALL "-c [^\n]*\\.cc" compiled "${run_out}")
list(LENGTH compiled n_compiled)
if(NOT n_compiled EQUAL 2)
  message(FATAL_ERROR "build_id_test: the rebuild compiled ${n_compiled} files, not 2 (probe.cc "
                      "and its generated id):\n${compiled}")
endif()
run("probe id after the change" 0 "${probe}" id)
string(STRIP "${run_out}" id_after)
if(id_after STREQUAL id_before)
  message(FATAL_ERROR "build_id_test: the build id ${id_before} did not change with probe.cc")
endif()
run("probe resume, another build" 2 "${probe}" resume "${WORK_DIR}/ck")
if(NOT run_err MATCHES "build id ${id_before} in the checkpoint, ${id_after} here")
  message(FATAL_ERROR "build_id_test: the refusal does not name both ids "
                      "(${id_before}, ${id_after}):\n${run_err}")
endif()
message(STATUS "build_id_test: ${id_before} -> ${id_after}, the checkpoint refused:\n${run_err}")
