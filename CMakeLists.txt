cmake_minimum_required(VERSION 3.25)
project(bisac VERSION 0.1.0 LANGUAGES CXX)

# Release by default: Monte Carlo campaigns are the main job.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BISAC_BUILD_TESTS "Build the GoogleTest suites under tests/" ON)
option(BISAC_BUILD_BENCHMARKS "Build the Google Benchmark programs under bench/" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)

# Random123 is header-only and ships no CMake config.
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
add_library(bisac_random123 INTERFACE)
target_include_directories(bisac_random123 SYSTEM INTERFACE ${RANDOM123_INCLUDE_DIR})
add_library(bisac::random123 ALIAS bisac_random123)

# Warnings and standard per target (no global flags).
add_library(bisac_options INTERFACE)
target_compile_features(bisac_options INTERFACE cxx_std_20)
target_compile_options(bisac_options INTERFACE -Wall -Wextra -Wpedantic)
add_library(bisac::options ALIAS bisac_options)

add_subdirectory(core)
add_subdirectory(montecarlo)

if(BISAC_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(BISAC_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
