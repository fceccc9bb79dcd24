"""What the letter's section IV claims, measured on the committed paper campaign.

    python3 results/letter_claims.py --run results/paper --out results

Reads RUN/summary.csv (1000 trials per scheme and gamma_c), RUN/trajectories.csv
(trial 0 of every scheme and gamma_c) and RUN/convergence.csv (Fig. 2's SCA
iterations), and writes OUT/tables/letter_claims.csv, .tex and .md (temp file
+ rename): one row per measured quantity, keyed by `quantity`, so that the
README's and docs/letter_claims.md's numbers can be checked against it.
Geometry is horizontal (the UAVs fly at H = 50 m above the ground target);
"slots >= 5" leaves out the first four slots, in which the UAVs fly from their
start positions to the geometry they then keep.
"""

import argparse
import csv
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from table import Column, Table, _atomic  # noqa: E402

GAMMAS = ["off", "20", "25", "30", "35", "38", "40"]
FIRST_SLOT = 5  # slots >= 5: after the flight from the start positions


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def horizontal(r, a, b):
    """|a - b| horizontally; a, b in {"u", "q1", "q2"}."""
    xy = {"u": ("x_m", "y_m"), "q1": ("q1x_m", "q1y_m"), "q2": ("q2x_m", "q2y_m")}
    (ax, ay), (bx, by) = xy[a], xy[b]
    return math.hypot(float(r[ax]) - float(r[bx]), float(r[ay]) - float(r[by]))


def mean(v):
    return sum(v) / len(v)


def trajectory(traj, scheme, gamma):
    return [r for r in traj if r["scheme"] == scheme and r["snr_threshold_db"] == gamma]


def all_row(summary, scheme, gamma):
    for r in summary:
        if r["scheme"] == scheme and r["snr_threshold_db"] == gamma and r["slot"] == "all":
            return r
    raise KeyError((scheme, gamma))


def fig2_rows(conv):
    """CRB per SCA iteration at slot 2: iterations to within 1 % of the last, the last per Pt."""
    out = []
    for pt in sorted({r["tx_power_dbm"] for r in conv}, key=float):
        crb = [float(r["crb_m2"]) for r in conv if r["tx_power_dbm"] == pt]
        within = next(k for k, c in enumerate(crb) if abs(c - crb[-1]) <= 0.01 * crb[-1])
        out.append((f"fig2_iterations_to_1pct_pt{pt}dbm", within, "iterations",
                    f"Fig. 2: SCA iterations until the CRB is within 1 percent of its last value, Pt = {pt} dBm"))
        out.append((f"fig2_final_crb_pt{pt}dbm", crb[-1], "m²",
                    f"Fig. 2: CRB after the last SCA iteration (slot 2), Pt = {pt} dBm"))
    return out


def fig3_rows(summary, traj, d_min_m, altitude_m):
    out = []
    for g in GAMMAS:
        rs = [r for r in trajectory(traj, "maneuverable", g) if int(r["slot"]) >= FIRST_SLOT]
        out.append((f"fig3_uav1_target_m_gamma{g}", mean([horizontal(r, "q1", "u") for r in rs]), "m",
                    f"Fig. 3: UAV-1 to target, mean over slots >= 5 of trial 0, γc = {g}"))
        out.append((f"fig3_uav2_target_m_gamma{g}", mean([horizontal(r, "q2", "u") for r in rs]), "m",
                    f"Fig. 3: UAV-2 to target, mean over slots >= 5 of trial 0, γc = {g}"))
        out.append((f"fig3_separation_m_gamma{g}", mean([horizontal(r, "q1", "q2") for r in rs]), "m",
                    f"Fig. 3: UAV-1 to UAV-2, mean over slots >= 5 of trial 0, γc = {g}"))
    rs = trajectory(traj, "maneuverable", "25")
    err = [math.hypot(float(r["xhat_m"]) - float(r["x_m"]), float(r["yhat_m"]) - float(r["y_m"]))
           for r in rs]
    out.append(("fig3_trial0_max_estimate_error_m_gamma25", max(err), "m",
                "Fig. 3: largest distance from û to u over the slots of trial 0, maneuverable, γc = 25"))
    out.append(("fig3_rmse_m_gamma25", float(all_row(summary, "maneuverable", "25")["rmse_pos_m"]), "m",
                "Fig. 3: position RMSE over 1000 trials, maneuverable, γc = 25"))
    out.append(("d_min_m", d_min_m, "m", "the minimum UAV separation d_min"))
    # Range information of one UAV per unit of its delay noise: w r r^T with
    # w ~ 1 / d^6 (sigma_tau^2 ~ d^4, eq. 19-22), |r_h|^2 / d^6 largest at
    # rho = H / sqrt(2).
    out.append(("range_information_optimum_m", altitude_m / math.sqrt(2.0), "m",
                "horizontal distance H/√2 that maximizes one UAV's range information ρ²/(ρ²+H²)³"))
    return out


def fig4_rows(summary, traj):
    out = []
    for s in ["semi_dynamic_f1", "semi_dynamic_f2", "maneuverable"]:
        out.append((f"fig4_rmse_m_{s}", float(all_row(summary, s, "25")["rmse_pos_m"]), "m",
                    f"Fig. 4: position RMSE over 1000 trials, {s}, γc = 25"))
    for s in ["semi_dynamic_f1", "semi_dynamic_f2"]:
        rs = trajectory(traj, s, "25")
        late = [r for r in rs if int(r["slot"]) >= FIRST_SLOT]
        speed = [math.hypot(float(b["q1x_m"]) - float(a["q1x_m"]), float(b["q1y_m"]) - float(a["q1y_m"]))
                 / (float(b["t_s"]) - float(a["t_s"])) for a, b in zip(rs, rs[1:])
                 if int(b["slot"]) >= FIRST_SLOT]
        out.append((f"fig4_uav1_target_m_{s}", mean([horizontal(r, "q1", "u") for r in late]), "m",
                    f"Fig. 4: UAV-1 to target, mean over slots >= 5 of trial 0, {s}, γc = 25"))
        out.append((f"fig4_uav1_speed_min_mps_{s}", min(speed), "m/s",
                    f"Fig. 4: UAV-1's slowest slot (slots >= 5, trial 0), {s}, γc = 25"))
        out.append((f"fig4_uav1_speed_mean_mps_{s}", mean(speed), "m/s",
                    f"Fig. 4: UAV-1's mean speed (slots >= 5, trial 0), {s}, γc = 25"))
        out.append((f"fig4_uav2_target_first_m_{s}", horizontal(rs[0], "q2", "u"), "m",
                    f"Fig. 4: fixed UAV-2 to target at slot 1, {s}"))
        out.append((f"fig4_uav2_target_last_m_{s}", horizontal(rs[-1], "q2", "u"), "m",
                    f"Fig. 4: fixed UAV-2 to target at the last slot, {s}"))
    return out


def fig5_rows(summary):
    """Per slot (2..N, 1000 trials): the maneuverable CRB against both semi-dynamic ones; the SNR."""
    def per_slot(s, key):
        return {int(r["slot"]): float(r[key]) for r in summary
                if r["scheme"] == s and r["snr_threshold_db"] == "25" and r["slot"] not in ("all", "1")}
    man = per_slot("maneuverable", "crb_true_m2")
    below = sum(all(man[n] < per_slot(s, "crb_true_m2")[n] for s in ["semi_dynamic_f1", "semi_dynamic_f2"])
                for n in man)
    man_all = all_row(summary, "maneuverable", "25")
    return [("fig5_slots_maneuverable_crb_lowest", below, "slots",
             f"Fig. 5: slots (of {len(man)}) where the maneuverable mean CRB(u) is below both semi-dynamic ones, γc = 25"),
            ("fig5_maneuverable_outage_gamma25", float(man_all["outage"]), "",
             "Fig. 5: P(SNR < γc) over slots 2..N and 1000 trials, maneuverable, γc = 25"),
            ("fig5_maneuverable_snr_p05_db_gamma25", float(man_all["snr_p05_db"]), "dB",
             "Fig. 5: 5th percentile of the true SNR, maneuverable, γc = 25"),
            ("fig5_maneuverable_infeasible_slots_gamma25", int(man_all["infeasible_slots"]), "slots",
             "Fig. 5: infeasible slots of 29 000, maneuverable, γc = 25")]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", default="results/paper")
    ap.add_argument("--out", default="results")
    args = ap.parse_args()
    summary = read_csv(os.path.join(args.run, "summary.csv"))
    traj = read_csv(os.path.join(args.run, "trajectories.csv"))
    conv = read_csv(os.path.join(args.run, "convergence.csv"))
    import json
    with open(os.path.join(args.run, "meta.json")) as f:
        scenario = json.load(f)["campaign"]["scenario"]
    rows = (fig2_rows(conv) + fig3_rows(summary, traj, scenario["min_separation_m"], scenario["altitude2_m"])
            + fig4_rows(summary, traj) + fig5_rows(summary))
    t = Table("letter_claims", "The letter's section IV, measured on results/paper", [
        Column("quantity", "quantity", ["quantity"], kind="text"),
        Column("value", "value", ["value"], digits=4),
        Column("unit", "unit", ["unit"], kind="text"),
        Column("what", "what", ["what"], kind="text")])
    for q, v, unit, what in rows:
        t.add({"quantity": q, "value": repr(float(v)) if isinstance(v, float) else v,
               "unit": unit, "what": what.replace(", ", "; ")})  # Table.csv does not quote
    out_dir = os.path.join(args.out, "tables")
    # The run folder as results/NAME, wherever it was read from (the freshness check reads a
    # recomputed copy elsewhere), so the table does not depend on the reader's paths.
    note = "python3 results/letter_claims.py --run results/" + os.path.basename(os.path.normpath(args.run))
    t.write(out_dir, note)
    md = [f"# {t.title}", "", f"Written by `{note}`.", ""] + t.markdown()
    _atomic(os.path.join(out_dir, "letter_claims.md"), "\n".join(md) + "\n")


if __name__ == "__main__":
    main()
