#!/usr/bin/env bash
# Runs every Google Benchmark program of bench/ and writes
# results/bench/NAME.json (Google Benchmark's JSON, with the machine context
# it records plus commit= and machine=):
#   bash bench/run_benchmarks.sh [extra Google Benchmark flags]
# e.g. --benchmark_filter=Episode or --benchmark_repetitions=5.
#
# Build directory: $BISAC_BUILD_DIR (default: build), configured Release if
# absent. Default flags: 3 repetitions, aggregates (mean/median/stddev/cv) only.
set -euo pipefail
cd "$(dirname "$0")/.."

build_dir="${BISAC_BUILD_DIR:-build}"
if [[ ! -f "$build_dir/CMakeCache.txt" ]]; then
  cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release -DBISAC_BUILD_TESTS=OFF
fi

# Every bisac_add_benchmark() target of bench/CMakeLists.txt.
mapfile -t programs < <(sed -n 's/^bisac_add_benchmark(\([a-z0-9_]*\).*/\1/p' bench/CMakeLists.txt)
cmake --build "$build_dir" -j2 --target "${programs[@]}"

commit="$(git rev-parse --short HEAD 2>/dev/null || echo unknown)"
if [[ -n "$(git --no-optional-locks status --porcelain 2>/dev/null)" ]]; then
  commit="${commit}+uncommitted"
fi
machine="$(uname -srm | tr ' ,' '__')"
cpu="$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//' | tr ' ,' '__')"

mkdir -p results/bench
for name in "${programs[@]}"; do
  echo "== $name" >&2
  "$build_dir/bench/$name" \
    --benchmark_out="results/bench/$name.json" \
    --benchmark_out_format=json \
    --benchmark_context="commit=$commit,machine=$machine,cpu=$cpu" \
    --benchmark_repetitions=3 \
    --benchmark_report_aggregates_only=true \
    "$@"
done
