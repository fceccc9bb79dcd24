# A user's own CMake project against an installed bisac (issue 14; docs/cmake.md):
#
#   cmake --install build --prefix $HOME/opt/bisac
#   cmake -S examples/consumer -B /tmp/consumer -DCMAKE_PREFIX_PATH=$HOME/opt/bisac
#   cmake --build /tmp/consumer && /tmp/consumer/crb_consumer
cmake_minimum_required(VERSION 3.25)
project(bisac_consumer LANGUAGES CXX)

find_package(bisac 0.1 REQUIRED)

add_executable(crb_consumer crb_consumer.cc)
# bisac::core brings C++20, Eigen, Random123; bisac::montecarlo the evaluation of `bisac eval`.
target_link_libraries(crb_consumer PRIVATE bisac::core bisac::montecarlo)
