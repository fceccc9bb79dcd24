# bisac::montecarlo - scenario/campaign files, runner, statistics; and the
# `bisac` command line.
add_library(bisac_montecarlo STATIC
  eval_command.cc
  scenario_file.cc
)
add_library(bisac::montecarlo ALIAS bisac_montecarlo)
target_link_libraries(bisac_montecarlo
  PUBLIC bisac::core tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json
         OpenMP::OpenMP_CXX fmt::fmt)

add_executable(bisac bisac_main.cc)
target_link_libraries(bisac PRIVATE bisac::montecarlo CLI11::CLI11)
