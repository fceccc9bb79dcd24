# A user's program on the installed bisac package with its own build identity
# (bisac_add_build_id; docs/cmake.md). Built, edited and rebuilt by
# tests/build_id_test.cmake in a copy of this folder.
cmake_minimum_required(VERSION 3.25)
project(bisac_build_id_probe LANGUAGES CXX)

find_package(bisac 0.1 REQUIRED)

add_executable(build_id_probe probe.cc)
target_link_libraries(build_id_probe PRIVATE bisac::montecarlo)
bisac_add_build_id(build_id_probe)  # its id: probe.cc, its flags and the libraries' id
