# A user's planner against an installed bisac (docs/extending.md): one file,
# toward_target_planner.cc, with the planner, its registration and a main that
# runs bisac's command line; the executable is a full `bisac` that also knows
# `toward_target`.
#
#   cmake --install build --prefix $HOME/opt/bisac
#   cmake -S examples/planner -B /tmp/planner -DCMAKE_PREFIX_PATH=$HOME/opt/bisac
#   cmake --build /tmp/planner
#   /tmp/planner/bisac_toward_target episode --scheme toward_target --trace t.csv
cmake_minimum_required(VERSION 3.25)
project(bisac_planner_example LANGUAGES CXX)

find_package(bisac 0.1 REQUIRED)

add_executable(bisac_toward_target toward_target_planner.cc)
# bisac::cli: the command line (and through it bisac::montecarlo, bisac::core).
# The planner's registration runs because its object file is linked directly.
target_link_libraries(bisac_toward_target PRIVATE bisac::cli)
