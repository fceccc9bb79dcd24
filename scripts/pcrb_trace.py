"""The pcrb anomaly of semi_dynamic_f2 at 25 dB, per slot (docs/optimizer.md, "Why `pcrb` hurts").

    python3 scripts/pcrb_trace.py [--bisac build/montecarlo/bisac] [--trials 200]

Runs `bisac episode --scheme semi_dynamic --fixed f2` for trials 0..T-1 of seed 13 with both
objectives at psi 3.305597717794631e-07 (results/planners' calibrated psi) in a temporary folder,
and prints per slot: the angle between UAV-1's and UAV-2's bearings from the prediction, the angle
between UAV-1's bearing and the prior's largest-variance axis, tr M[n|n-1]_pos, |M|_F, the median
and mean CRB(u) and the infeasible slots; then when the infeasible slots start. Numbers only (no
committed output).
"""
import argparse
import csv
import math
import os
import statistics as st
import subprocess
import tempfile

import numpy as np


def bearing_deg(r, m):
    dx = float(r["xpred_m"]) - float(r[f"q{m}x_m"])
    dy = float(r["ypred_m"]) - float(r[f"q{m}y_m"])
    return math.degrees(math.atan2(dy, dx)) % 180.0


def axis_gap_deg(a, b):
    d = abs(a - b) % 180.0
    return min(d, 180.0 - d)


def weak_axis_deg(r):
    m = np.array([[float(r["mpp_xx_m2"]), float(r["mpp_xy_m2"])],
                  [float(r["mpp_xy_m2"]), float(r["mpp_yy_m2"])]])
    _, v = np.linalg.eigh(m)
    return math.degrees(math.atan2(v[1, 1], v[0, 1])) % 180.0


def episodes(bisac, objective, trials, tmp):
    scen = os.path.join(tmp, "scenario.toml")
    with open(scen, "w") as f:
        f.write("psi = 3.305597717794631e-07\nsnr_threshold_db = 25\n")
    out = []
    for t in range(trials):
        path = os.path.join(tmp, f"{objective}_{t}.csv")
        subprocess.run([bisac, "episode", "--scenario", scen, "--scheme", "semi_dynamic", "--fixed", "f2",
                        "--objective", objective, "--seed", "13", "--trial", str(t), "--trace", path],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        with open(path) as f:
            out.append(list(csv.DictReader(f)))
    return out


def report(name, data):
    print(f"== {name}: slot, bearing gap UAV-1/UAV-2 [deg], UAV-1 bearing vs prior's weak axis [deg], "
          "tr M_pos [m^2], |M|_F, median CRB(u), mean CRB(u) [m^2], infeasible")
    for n in range(2, len(data[0]) + 1):
        rs = [d[n - 1] for d in data]
        gap = st.mean(axis_gap_deg(bearing_deg(r, 1), bearing_deg(r, 2)) for r in rs)
        weak = st.mean(axis_gap_deg(bearing_deg(r, 1), weak_axis_deg(r)) for r in rs)
        trpos = st.mean(float(r["mpp_xx_m2"]) + float(r["mpp_yy_m2"]) for r in rs)
        fro = st.mean(float(r["mpred_fro"]) for r in rs)
        crb = [float(r["crb_true_m2"]) for r in rs]
        bad = sum(r["feasible"] == "0" for r in rs)
        print(f"{n:3d} {gap:6.1f} {weak:6.1f} {trpos:7.2f} {fro:7.2f} {st.median(crb):9.3g} {st.mean(crb):9.3g} {bad:4d}")
    first = [next((int(r["slot"]) for r in d if r["feasible"] == "0"), None) for d in data]
    hit = [f for f in first if f]
    if hit:
        eps = st.median(float(d[f - 1]["eps"]) for d, f in zip(data, first) if f)
        fro = st.median(float(d[f - 1]["mpred_fro"]) for d, f in zip(data, first) if f)
        print(f"infeasible slots in {len(hit)} of {len(data)} trials; the first at slot {min(hit)} "
              f"(median {st.median(hit)}, quartiles {np.percentile(hit, [25, 75])}); there median eps "
              f"{eps:.3g}, median |M|_F {fro:.3g}")
    feas = [float(r["eps"]) for d in data for r in d if r["feasible"] == "1" and int(r["slot"]) >= 2]
    print(f"largest eps of a feasible slot: {max(feas):.3g}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bisac", default="build/montecarlo/bisac")
    ap.add_argument("--trials", type=int, default=200)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        for objective in ["crb", "pcrb"]:
            report(objective, episodes(args.bisac, objective, args.trials, tmp))


if __name__ == "__main__":
    main()
