#!/usr/bin/env bash
# Regenerates the peer comparison of issue 5 in one command:
#   bash bench/run_peers.sh [extra peer_comparison flags, e.g. --repeats=5,
#     --peers-once: cvxopt and reference on the first repeat only]
# writes results/bench/slot_problems.json (the problems every solver reads),
# results/bench/peers.csv (one row per solver x problem) and
# results/bench/peers.md (the tables, with this command and the git commit).
#
# Build directory: $BISAC_BUILD_DIR (default: build), configured Release if
# absent. Python: $BISAC_PYTHON, else the first of /usr/bin/python3, python3
# that can `import cvxopt, matplotlib` (Debian's python3-cvxopt).
set -euo pipefail
cd "$(dirname "$0")/.."

build_dir="${BISAC_BUILD_DIR:-build}"
if [[ ! -f "$build_dir/CMakeCache.txt" ]]; then
  cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release -DBISAC_BUILD_TESTS=OFF
fi
cmake --build "$build_dir" -j2 --target peer_comparison

python=""
for candidate in "${BISAC_PYTHON:-}" /usr/bin/python3 python3; do
  [[ -n "$candidate" ]] || continue
  if "$candidate" -c 'import cvxopt, matplotlib' >/dev/null 2>&1; then
    python="$(command -v "$candidate")"
    break
  fi
done
if [[ -z "$python" ]]; then
  echo "run_peers.sh: no python3 with cvxopt and matplotlib (apt-get install python3-cvxopt python3-matplotlib)" >&2
  exit 1
fi

commit="$(git rev-parse --short HEAD 2>/dev/null || echo unknown)"
if [[ -n "$(git --no-optional-locks status --porcelain 2>/dev/null)" ]]; then
  commit="$commit (with uncommitted changes)"
fi

mkdir -p results/bench
"$build_dir/bench/peer_comparison" \
  --problems=results/bench/slot_problems.json \
  --csv=results/bench/peers.csv \
  --md=results/bench/peers.md \
  --python="$python" \
  --script=bench/cvxopt_sca_peer.py \
  --commit="$commit" \
  --command="bash bench/run_peers.sh${*:+ $*}" \
  "$@"
