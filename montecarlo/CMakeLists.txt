# bisac::montecarlo - scenario/campaign files, runner, statistics; and the
# `bisac` command line.
add_library(bisac_montecarlo STATIC
  atomic_file.cc
  build_info.cc
  campaign.cc
  episode_command.cc
  eval_command.cc
  pcrb.cc
  progress.cc
  psi_calibration.cc
  runner.cc
  scenario_file.cc
  scheme_statistics.cc
  signals.cc
  statistics.cc
  summary_writer.cc
)
add_library(bisac::montecarlo ALIAS bisac_montecarlo)
target_link_libraries(bisac_montecarlo
  PUBLIC bisac::core tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json
         OpenMP::OpenMP_CXX fmt::fmt)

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
set_source_files_properties(build_info.cc PROPERTIES
  COMPILE_DEFINITIONS "BISAC_GIT_COMMIT=\"${BISAC_GIT_COMMIT}\"")

add_executable(bisac bisac_main.cc)
target_link_libraries(bisac PRIVATE bisac::montecarlo CLI11::CLI11)
