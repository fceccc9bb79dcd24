cmake_minimum_required(VERSION 3.25)
project(bisac VERSION 0.1.0 LANGUAGES CXX)

# Release by default: Monte Carlo campaigns are the main job.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BISAC_BUILD_TESTS "Build the GoogleTest suites under tests/" ON)
option(BISAC_BUILD_BENCHMARKS "Build the Google Benchmark programs under bench/" ON)
option(BISAC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (issue 6)" OFF)
option(BISAC_BUILD_FUZZERS "Build the libFuzzer targets under fuzz/ (needs clang; issue 6)" OFF)
option(BISAC_BUILD_PYTHON "Build the Python module under python/ when pybind11 is found (issue 14)" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
# NLopt (SLSQP): the lookahead planner's solver (core/horizon_solver.cc) and a
# peer in bench/. Debian ships two configs named NLopt (cmake/nlopt:
# NLopt::nlopt, cmake/nlopt_cxx: NLopt::nlopt_cxx); prefer the C++ one (its
# library also exports the C API that core/ calls).
if(NOT DEFINED NLopt_DIR AND
   EXISTS "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt_cxx/NLoptConfig.cmake")
  set(NLopt_DIR "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt_cxx")
endif()
find_package(NLopt REQUIRED)
if(TARGET NLopt::nlopt_cxx)
  set(BISAC_NLOPT_TARGET NLopt::nlopt_cxx)
else()
  set(BISAC_NLOPT_TARGET NLopt::nlopt)
endif()

# Random123 is header-only and ships no CMake config.
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
add_library(bisac_random123 INTERFACE)
# Build tree only: an installed bisac finds the headers again (cmake/bisacConfig.cmake.in).
target_include_directories(bisac_random123 SYSTEM INTERFACE $<BUILD_INTERFACE:${RANDOM123_INCLUDE_DIR}>)
add_library(bisac::random123 ALIAS bisac_random123)

# Warnings and standard per target (no global flags).
add_library(bisac_options INTERFACE)
target_compile_features(bisac_options INTERFACE cxx_std_20)
# Warnings for bisac's own code only, not for the users of an installed bisac.
target_compile_options(bisac_options INTERFACE "$<BUILD_INTERFACE:-Wall;-Wextra;-Wpedantic>")
add_library(bisac::options ALIAS bisac_options)
if(BISAC_SANITIZE)
  set(BISAC_SANITIZE_FLAGS -fsanitize=address,undefined -fno-omit-frame-pointer
                           -fno-sanitize-recover=undefined)
  target_compile_options(bisac_options INTERFACE ${BISAC_SANITIZE_FLAGS})
  target_link_options(bisac_options INTERFACE ${BISAC_SANITIZE_FLAGS})
endif()
# Build cost (issue 11, item 5; docs/performance.md, "Build cost of the test command"): test
# drivers whose run time is in the code under test (the suites that run the bisac binary or the
# campaign functions: tests/CMakeLists.txt, BISAC_O0_SUITES; the fuzz replays) compile at -O0,
# 20-45 % less CPU than -O1; so does the command line (montecarlo/cli/) in the sanitizer build.
# The sanitizers check -O0 code at least as closely as -O1. The libraries under test keep
# their level, and so do the suites whose reference loops run in the suite itself
# (robust_snr_test's brute force under the sanitizers: 67 s at -O1, 245 s at -O0).
option(BISAC_O0_DRIVERS "Compile the process-driving test suites and fuzz replays at -O0" ON)
set(BISAC_DRIVER_COMPILE_OPTIONS "")
if(BISAC_O0_DRIVERS)
  set(BISAC_DRIVER_COMPILE_OPTIONS -O0)
endif()
if(BISAC_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "BISAC_BUILD_FUZZERS needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  # Coverage instrumentation for everything the fuzz targets reach.
  target_compile_options(bisac_options INTERFACE -fsanitize=fuzzer-no-link)
endif()

include(cmake/BisacBuildId.cmake)  # bisac_add_build_id: the build identity of a program
add_subdirectory(core)
add_subdirectory(montecarlo)
# The Python module `bisac`; its extension not in sanitizer or fuzzer builds (an
# instrumented extension does not load into an uninstrumented python3; python/CMakeLists.txt),
# its pure-Python part (bisac.report, which `bisac report` runs) in every build.
if(BISAC_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(BISAC_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(BISAC_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# Fuzz targets (issue 6): libFuzzer binaries with BISAC_BUILD_FUZZERS; with the
# tests, replay programs that run the corpus through the same entry functions.
if(BISAC_BUILD_FUZZERS OR BISAC_BUILD_TESTS)
  add_subdirectory(fuzz)
endif()

# bisac_test_programs: everything ctest runs, that is every target but bench/'s (scripts/test.sh
# builds it; the benchmark scripts build their own programs; issue 11, item 5).
if(BISAC_BUILD_TESTS)
  add_custom_target(bisac_test_programs)
  get_property(bisac_subdirs DIRECTORY PROPERTY SUBDIRECTORIES)
  foreach(dir IN LISTS bisac_subdirs)
    if(NOT dir STREQUAL "${PROJECT_SOURCE_DIR}/bench")
      get_property(bisac_dir_targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
      if(bisac_dir_targets)  # python/ has none in a sanitizer build (files only)
        add_dependencies(bisac_test_programs ${bisac_dir_targets})
      endif()
    endif()
  endforeach()
endif()

# `cmake --install`: headers, libraries, the binary, the CMake package (issue 14).
include(cmake/BisacInstall.cmake)
