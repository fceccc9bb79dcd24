#!/usr/bin/env bash
# The main job on the default ("paper") scenario: installs what is missing,
# builds, and runs it. Outputs go to out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
BISAC=build/montecarlo/bisac
mkdir -p out/episodes

echo "== bisac eval at the default start geometry"
"$BISAC" eval --u 100,100 --q1 140,100 --q2 120,200 > out/eval_start.json
cat out/eval_start.json

echo "== one episode of every scheme (seed 1)"
for scheme in static "semi_dynamic --fixed f1" "semi_dynamic --fixed f2" maneuverable non_robust; do
  name=$(echo "$scheme" | sed 's/ --fixed /_/')
  # shellcheck disable=SC2086
  "$BISAC" episode --scheme $scheme --seed 1 --trace "out/episodes/${name}.csv"
done
echo "traces in out/episodes/"
