# bisac::cli - the `bisac` command line as a library (command_line.h):
# RunCommandLine and one file per subcommand. `bisac` is a one-line main over
# it (montecarlo/bisac_main.cc); a user's program that links it and registers
# one more planner is a `bisac` with that planner (docs/extending.md).
add_library(bisac_cli STATIC
  command_line.cc
  command_support.cc
  scenario_options.cc
  eval_subcommand.cc
  episode_subcommand.cc
  convergence_subcommand.cc
  run_subcommand.cc
  merge_subcommand.cc
  calibrate_psi_subcommand.cc
)
add_library(bisac::cli ALIAS bisac_cli)
# CLI11 is public: a program that adds a subcommand of its own includes <CLI/CLI.hpp>.
target_link_libraries(bisac_cli PUBLIC bisac::montecarlo CLI11::CLI11 PRIVATE fmt::fmt)
# Build cost: every unit parses CLI11 and fmt (~20 s of CPU for the one unit the
# command line was); compiled as one unity unit they are parsed once. Names in
# the files' anonymous namespaces are distinct, so the files can share a unit.
if(BISAC_UNITY_BUILD)
  set_target_properties(bisac_cli PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
endif()
if(BISAC_SANITIZE)  # the sanitizer build's command line at -O0 (CMakeLists.txt, BISAC_O0_DRIVERS)
  target_compile_options(bisac_cli PRIVATE ${BISAC_DRIVER_COMPILE_OPTIONS})
endif()
