#!/usr/bin/env bash
# Configures and builds bisac (Release) into build/, with `bisac run --mpi` (BISAC_WITH_MPI; Open MPI
# is installed by scripts/setup.sh), so the MPI tests run wherever the test command does.
# Extra arguments go to cmake (for example -DBISAC_WITH_MPI=OFF).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DBISAC_WITH_MPI=ON "$@" >/dev/null
cmake --build build -j"$(nproc)"
