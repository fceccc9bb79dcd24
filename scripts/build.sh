#!/usr/bin/env bash
# Configures and builds bisac (Release) into build/, with `bisac run --mpi` (BISAC_WITH_MPI; Open MPI
# is installed by scripts/setup.sh), so the MPI tests run wherever the test command does.
# Extra arguments go to cmake (for example -DBISAC_WITH_MPI=OFF). BISAC_BUILD_TARGET=T builds
# target T instead of everything (scripts/test.sh: bisac_test_programs, all but bench/).
set -euo pipefail
cd "$(dirname "$0")/.."
# A new build folder uses Ninja when it is installed (scripts/setup.sh installs it): it starts a
# unit as soon as its inputs exist, where make waits for each library to be linked (issue 11,
# item 5). CMake reads CMAKE_GENERATOR for new folders only; a configured one keeps its own.
if [ -z "${CMAKE_GENERATOR:-}" ] && command -v ninja >/dev/null 2>&1; then
  export CMAKE_GENERATOR=Ninja
fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DBISAC_WITH_MPI=ON "$@" >/dev/null
cmake --build build -j"$(nproc)" ${BISAC_BUILD_TARGET:+--target "$BISAC_BUILD_TARGET"}
