#!/usr/bin/env bash
# The main job on the default ("paper") scenario: installs what is missing,
# builds, then reproduces the letter's results and regenerates every table and
# figure under results/ (overwriting what is there):
#   results/episodes/   one seed-1 episode of every scheme (bisac episode)
#   results/paper/      the paper campaign: psi calibration, 1000 trials x 5
#                       schemes x 7 gamma_c points (bisac run paper.toml), and
#                       the SCA convergence data of Fig. 2 (bisac convergence)
#   results/consistency/  per-slot NEES of every scheme, tracker = ekf, iekf, ukf;
#                       results/unit_reflection/ the same at |xi|^2 = 1
#                       (bisac run consistency.toml)
#   results/guarantee/  psi with stated confidence beside the point estimate,
#                       three seeds (guarantee.toml; results/guarantee.py)
#   results/figures/, results/tables.md, results/tables/   (results/plot.py;
#                       results/README.md lists every file)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
BISAC=build/montecarlo/bisac

echo "== bisac eval at the default start geometry"
"$BISAC" eval --u 100,100 --q1 140,100 --q2 120,200

echo "== one episode of every scheme (seed 1)"
mkdir -p results/episodes
for scheme in static "semi_dynamic --fixed f1" "semi_dynamic --fixed f2" maneuverable non_robust; do
  name=$(echo "$scheme" | sed 's/ --fixed /_/')
  # shellcheck disable=SC2086
  "$BISAC" episode --scheme $scheme --seed 1 --trace "results/episodes/${name}.csv"
done

echo "== the paper campaign (montecarlo/campaigns/paper.toml)"
"$BISAC" run montecarlo/campaigns/paper.toml --out results/paper
"$BISAC" convergence --pt-dbm 30,35,40,45 --slot 2 --seed 1 --out results/paper/convergence.csv

echo "== filter consistency, EKF, IEKF and UKF (montecarlo/campaigns/consistency.toml)"
"$BISAC" run montecarlo/campaigns/consistency.toml --out results/consistency
echo "== the trackers where the EKF fails: |xi|^2 = 1 (montecarlo/campaigns/unit_reflection.toml)"
"$BISAC" run montecarlo/campaigns/unit_reflection.toml --out results/unit_reflection

echo "== figures and tables"
PY=$(bash scripts/find_python.sh)
"$PY" results/plot.py --run results/paper --consistency results/consistency --out results

echo "== the planners campaign (montecarlo/campaigns/planners.toml): crb vs pcrb, geometric"
"$BISAC" run montecarlo/campaigns/planners.toml --out results/planners
"$PY" results/plot_planners.py --run results/planners --out results

echo "== coverage with stated confidence (montecarlo/campaigns/guarantee.toml) beside the point estimate, three seeds"
for seed in 101 202 303; do
  "$BISAC" run montecarlo/campaigns/guarantee.toml --seed "$seed" --out "results/guarantee/confidence-seed$seed"
  "$BISAC" run montecarlo/campaigns/guarantee_point_estimate.toml --seed "$seed" --out "results/guarantee/point-seed$seed"
done
"$PY" results/guarantee.py --run results/guarantee --out results

echo "== the letter's section IV measured on results/paper"
"$PY" results/letter_claims.py --run results/paper --out results

echo "== the infeasibility policies (montecarlo/campaigns/infeasible_policies.toml): outage against RMSE"
"$BISAC" run montecarlo/campaigns/infeasible_policies.toml --trials 1000 --out results/infeasible_policies
"$PY" results/plot_policies.py --run results/infeasible_policies --out results
