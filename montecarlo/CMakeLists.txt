# bisac::montecarlo - scenario/campaign files, runner, statistics; the
# `bisac` command line is in cli/ (bisac::cli).
add_library(bisac_montecarlo STATIC
  atomic_file.cc
  build_info.cc
  campaign.cc
  checkpoint.cc
  cluster_command.cc
  episode_command.cc
  eval_command.cc
  output_lock.cc
  pcrb.cc
  progress.cc
  psi_calibration.cc
  report_command.cc
  runner.cc
  scenario_file.cc
  scheme_statistics.cc
  shard.cc
  signals.cc
  statistics.cc
  summary_writer.cc
  text_file.cc
)
add_library(bisac::montecarlo ALIAS bisac_montecarlo)
target_link_libraries(bisac_montecarlo
  PUBLIC bisac::core tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json
         OpenMP::OpenMP_CXX fmt::fmt
  PRIVATE CLI11::CLI11)  # eval_command.cc: the eval options (issue 6)
# Build cost (issue 11, item 5): the third-party headers most units include (nlohmann-json,
# fmt, toml++, Eigen: 1-4 s of CPU each, per unit) are parsed once, into a precompiled header.
target_precompile_headers(bisac_montecarlo PRIVATE
  <nlohmann/json.hpp> <fmt/format.h> <toml++/toml.h> <Eigen/Core>)
# Build cost (issue 11, item 5): most units instantiate the same nlohmann-json, toml++ and fmt
# templates, which the precompiled header cannot share; compiled as two unity units (CMake's
# UNITY_BUILD, GROUP mode), each instantiates them once. A unit is in a group only if listed
# here (a new file compiles on its own until added); two files with the same name in an
# anonymous namespace (campaign.cc and scenario_file.cc: NodeText; statistics.cc and
# scheme_statistics.cc: kNaN) must be in different groups. shard.cc and build_info.cc have
# definitions of their own, so CMake compiles them apart. BISAC_UNITY_BUILD=OFF: one unit per file.
option(BISAC_UNITY_BUILD "Compile montecarlo/ as two unity units (build cost, issue 11)" ON)
if(BISAC_UNITY_BUILD)
  set_target_properties(bisac_montecarlo PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
  set_source_files_properties(eval_command.cc checkpoint.cc campaign.cc pcrb.cc cluster_command.cc
                              statistics.cc PROPERTIES UNITY_GROUP montecarlo_a)
  set_source_files_properties(summary_writer.cc runner.cc episode_command.cc psi_calibration.cc
                              scenario_file.cc scheme_statistics.cc atomic_file.cc text_file.cc
                              progress.cc signals.cc mpi_runner.cc PROPERTIES UNITY_GROUP montecarlo_b)
endif()

# The git commit for meta.json, taken at configure time ("unknown" outside a
# git checkout).
execute_process(COMMAND git rev-parse HEAD
                WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE BISAC_GIT_COMMIT
                OUTPUT_STRIP_TRAILING_WHITESPACE
                RESULT_VARIABLE BISAC_GIT_RESULT
                ERROR_QUIET)
if(NOT BISAC_GIT_RESULT EQUAL 0 OR BISAC_GIT_COMMIT STREQUAL "")
  set(BISAC_GIT_COMMIT "unknown")
endif()
# The bisac version for shard files' campaign hash (issue 7).
set_source_files_properties(shard.cc PROPERTIES
  COMPILE_DEFINITIONS "BISAC_VERSION=\"${PROJECT_VERSION}\"")
# build_info.cc: the version, the commit and glog's version (glog's headers
# carry none; Ceres' package config found glog and set glog_VERSION).
set(BISAC_GLOG_VERSION "${glog_VERSION}")
if(BISAC_GLOG_VERSION STREQUAL "")
  set(BISAC_GLOG_VERSION "unknown")
endif()
set_source_files_properties(build_info.cc PROPERTIES
  COMPILE_DEFINITIONS "BISAC_GIT_COMMIT=\"${BISAC_GIT_COMMIT}\";BISAC_VERSION=\"${PROJECT_VERSION}\";BISAC_GLOG_VERSION=\"${BISAC_GLOG_VERSION}\"")

# Build identity (cmake/BisacBuildId.cmake): the libraries' id hashes every source and header of
# core/, montecarlo/ and montecarlo/cli/ (globbed, so a new file counts at once) and the compiler and flags
# of both libraries, at build time; bisac_library_build_id() returns it and
# bisac_libraries.buildid holds it for the programs built on them (bisac_add_build_id).
file(GLOB BISAC_BUILD_ID_INPUTS CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/core/*.h ${PROJECT_SOURCE_DIR}/core/*.cc
     ${PROJECT_SOURCE_DIR}/montecarlo/*.h ${PROJECT_SOURCE_DIR}/montecarlo/*.cc
     ${PROJECT_SOURCE_DIR}/montecarlo/cli/*.h ${PROJECT_SOURCE_DIR}/montecarlo/cli/*.cc)
set(bisac_id_dir ${CMAKE_CURRENT_BINARY_DIR}/build_id)
bisac_build_id_flags(bisac_core ${bisac_id_dir}/core_flags.txt)
bisac_build_id_flags(bisac_montecarlo ${bisac_id_dir}/montecarlo_flags.txt)
bisac_build_id_flags(bisac_cli ${bisac_id_dir}/cli_flags.txt)  # montecarlo/cli/CMakeLists.txt
set(BISAC_LIBRARIES_BUILD_ID_FILE ${PROJECT_BINARY_DIR}/bisac_libraries.buildid
    CACHE INTERNAL "the bisac libraries' build id (bisac_add_build_id)")
bisac_build_id_command(${bisac_id_dir}/bisac_library_build_id.cc bisac_library_build_id
                       ${PROJECT_SOURCE_DIR}
                       "${BISAC_BUILD_ID_INPUTS};${bisac_id_dir}/core_flags.txt;${bisac_id_dir}/montecarlo_flags.txt;${bisac_id_dir}/cli_flags.txt"
                       ${BISAC_LIBRARIES_BUILD_ID_FILE})
target_sources(bisac_montecarlo PRIVATE ${bisac_id_dir}/bisac_library_build_id.cc)
set_source_files_properties(${bisac_id_dir}/bisac_library_build_id.cc PROPERTIES
                            SKIP_PRECOMPILE_HEADERS ON SKIP_UNITY_BUILD_INCLUSION ON)

# MPI (issue 7): `mpirun -n K bisac run CAMPAIGN.toml --mpi`. Optional:
# needs an MPI (Debian: libopenmpi-dev).
option(BISAC_WITH_MPI "Build `bisac run --mpi` (needs MPI, e.g. libopenmpi-dev)" OFF)
if(BISAC_WITH_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  target_sources(bisac_montecarlo PRIVATE mpi_runner.cc)
  target_link_libraries(bisac_montecarlo PUBLIC MPI::MPI_CXX)
  target_compile_definitions(bisac_montecarlo PUBLIC BISAC_WITH_MPI)
endif()

# The command line as a library (bisac::cli), and `bisac`: one line over it.
add_subdirectory(cli)
add_executable(bisac bisac_main.cc)
target_link_libraries(bisac PRIVATE bisac::cli)
bisac_add_build_id(bisac)  # `bisac --version`'s build id; checkpoints and shards record it
