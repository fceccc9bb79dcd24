#!/usr/bin/env bash
# Installs, with apt-get, the Debian 12 packages bisac needs that are not there yet.
# Idempotent: it asks dpkg first and installs only what is missing, saying what.
#
#   bash scripts/setup.sh           the main job's packages (build, run, figures)
#   bash scripts/setup.sh --tests   those and the test command's own (scripts/test.sh)
set -euo pipefail

PACKAGES=(
  cmake g++ make ninja-build pkg-config git  # ninja: the build scripts' generator (issue 11)
  libeigen3-dev            # Eigen 3.4: dense linear algebra
  libceres-dev             # Ceres Solver 2.1: SCA subproblems
  libgoogle-glog-dev libgflags-dev
  libgtest-dev             # GoogleTest: tests/
  libbenchmark-dev         # Google Benchmark: bench/
  libcli11-dev             # CLI11: the bisac command line
  libtomlplusplus-dev      # toml++: scenario and campaign files
  librandom123-dev         # Random123: counter-based random streams
  libfmt-dev               # fmt: formatting
  nlohmann-json3-dev       # nlohmann-json: JSON output
  python3-matplotlib       # figures under results/ (Debian's python3)
  python3-scipy            # exact chi-square quantiles of the NEES band (results/plot_consistency.py)
  libnlopt-cxx-dev         # NLopt SLSQP: the lookahead planner (core/) and a peer in bench/
  python3-cvxopt           # cvxopt: the letter's conic route, a peer in bench/
  libopenmpi-dev openmpi-bin  # Open MPI: `bisac run --mpi` (BISAC_WITH_MPI, issue 7)
  pybind11-dev python3-dev  # the Python module `bisac` (python/, issue 14)
  python3-numpy python3-pytest  # its arrays and its tests
)
# Only the test command needs these (scripts/test.sh passes --tests).
TEST_PACKAGES=(
  python3-nbclient python3-ipykernel python3-nbformat  # Jupyter: executes examples/notebooks/tour.ipynb
  chromium                 # headless browser: renders `bisac report`'s index.html (tests/report_browser_test.py)
  universal-ctags          # function extents: docs/README.md runs scripts/function_lengths.sh
)
case "${1:-}" in
  "") ;;
  --tests) PACKAGES+=("${TEST_PACKAGES[@]}") ;;
  *) echo "setup: error: unknown argument '$1' (allowed: --tests)" >&2; exit 2 ;;
esac

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "setup: error: need root (or sudo) to apt-get install: ${missing[*]}" >&2; exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
if ! $SUDO apt-get update -qq; then
  echo "setup: error: apt-get update failed; cannot install ${missing[*]}" >&2; exit 1
fi
if ! $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"; then
  echo "setup: error: apt-get install failed for: ${missing[*]}" >&2; exit 1
fi
echo "setup: done"
