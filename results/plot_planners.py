#!/usr/bin/env python3
"""The planners table and figure (issue 13) from the planners campaign alone.

    python3 results/plot_planners.py [--run results/planners] [--out results]

Input (written by `bisac run montecarlo/campaigns/planners.toml`):
RUN/summary.csv, RUN/trials.csv (per_trial = true), RUN/meta.json.
Outputs (overwritten, temp file + rename): OUT/tables/planners.md,
OUT/tables/planners.csv, OUT/figures/planners.png and .pdf (3.5 in wide,
vector PDF, commit / seed / trials in the PDF metadata).

The pcrb-vs-crb column is paired: both objectives run on the same draws
(common random numbers), so the difference of the per-trial position MSE
(mean over slots 2..N) is averaged over trials and given with its 95 %
normal interval (mean +- 1.96 sd / sqrt(trials)).
"""

import argparse
import csv
import json
import os

import campaign_data  # noqa: E402
from campaign_data import read_csv, write_atomically  # noqa: E402
import figstyle  # noqa: E402  (results/figstyle.py: IEEE sizes, PNG + PDF with metadata)
from table import Column, Table  # noqa: E402  (Markdown, CSV and booktabs LaTeX from one table)

SCHEMES = ["maneuverable", "semi_dynamic_f1", "semi_dynamic_f2", "geometric"]


def paired_difference(trials, a, b, gamma):
    """Mean and 95 % half-width of mse(a) - mse(b) over the shared trials;
    a and b are (scheme, objective)."""
    by = {}
    for r in trials:
        if r["snr_threshold_db"] == gamma:
            by.setdefault((r["scheme"], r["objective"]), {})[r["trial"]] = float(r["mse_pos_m2"])
    return campaign_data.paired_difference(by.get(a, {}), by.get(b, {}))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", default="results/planners")
    ap.add_argument("--out", default="results")
    a = ap.parse_args()
    summary = [r for r in read_csv(os.path.join(a.run, "summary.csv")) if r["slot"] == "all"]
    trials = read_csv(os.path.join(a.run, "trials.csv"))
    with open(os.path.join(a.run, "meta.json")) as f:
        meta = json.load(f)
    meta.setdefault("seed", meta.get("campaign", {}).get("seed", "?"))
    meta.setdefault("trials", meta.get("campaign", {}).get("trials", "?"))
    gammas = sorted({r["snr_threshold_db"] for r in summary}, key=float)

    head = ["scheme", "gamma_c_db", "objective", "trials", "rmse_pos_m", "rmse_pos_lo_m",
            "rmse_pos_hi_m", "crb_true_m2", "outage", "infeasible_slots",
            "dmse_pcrb_minus_crb_m2", "dmse_ci95_m2", "dmse_minus_maneuverable_m2",
            "dmse_minus_maneuverable_ci95_m2", "pcrb_pos_m2"]
    rows = []
    for scheme in SCHEMES:
        for g in gammas:
            for obj in ("crb", "pcrb"):
                sel = [r for r in summary if r["scheme"] == scheme and
                       r["snr_threshold_db"] == g and r["objective"] == obj]
                if not sel:
                    continue
                r = sel[0]
                d, hw = (paired_difference(trials, (scheme, "pcrb"), (scheme, "crb"), g)
                         if obj == "pcrb" else ("", ""))
                dm, hm = (paired_difference(trials, (scheme, obj), ("maneuverable", obj), g)
                          if scheme != "maneuverable" else ("", ""))
                rows.append([scheme, g, obj, r["trials"], r["rmse_pos_m"], r["rmse_pos_lo_m"],
                             r["rmse_pos_hi_m"], r["crb_true_m2"], r["outage"],
                             r["infeasible_slots"], d, hw, dm, hm, r["pcrb_pos_m2"]])
    table = Table("planners", "Planners: crb vs pcrb objective, and the geometric baseline", [
        Column("scheme", "scheme", ["scheme"], kind="text"),
        Column("γc [dB]", "$\\gamma_c$ [dB]", ["gamma_c_db"], kind="text"),
        Column("objective", "objective", ["objective"], kind="text"),
        Column("RMSE [m]", "RMSE [m]", ["rmse_pos_m"]),
        Column("95 % CI [m]", "RMSE 95\\,\\% CI [m]", ["rmse_pos_lo_m", "rmse_pos_hi_m"],
               kind="interval"),
        Column("CRB(u) [m²]", "CRB$(u)$ [m$^2$]", ["crb_true_m2"]),
        Column("PCRB [m²]", "PCRB [m$^2$]", ["pcrb_pos_m2"]),
        Column("outage", "outage", ["outage"], digits=3),
        Column("infeasible slots", "infeasible slots", ["infeasible_slots"], kind="int"),
        Column("dMSE pcrb-crb [m²]", "$\\Delta$MSE pcrb$-$crb [m$^2$]",
               ["dmse_pcrb_minus_crb_m2", "dmse_ci95_m2"], digits=3, kind="pm"),
        Column("dMSE vs man. [m²]", "$\\Delta$MSE vs man. [m$^2$]",
               ["dmse_minus_maneuverable_m2", "dmse_minus_maneuverable_ci95_m2"], digits=5,
               kind="pm")])
    for r in rows:
        table.add({k: ("nan" if v == "" else str(v)) for k, v in zip(head, r)})
    table.write(os.path.join(a.out, "tables"),
                f"montecarlo/campaigns/planners.toml, seed {meta['seed']}, {meta['trials']} trials")

    md = ["# Planners: crb vs pcrb objective, and the geometric baseline", "",
          f"`bisac run montecarlo/campaigns/planners.toml` (commit "
          f"{meta.get('git_commit', '?')[:10]}, seed {meta['seed']}, {meta['trials']} trials "
          f"per point, psi {meta.get('psi_used', '?')} ({meta.get('psi_source', '?')})). RMSE: position, mean over slots 2..N, 95 % "
          "interval. dMSE: paired mean of per-trial MSE(pcrb) - MSE(crb) on the same draws, "
          "+- its 95 % half-width (negative: pcrb better); dMSE vs man.: the same for "
          "MSE(scheme) - MSE(maneuverable) at the same objective (positive: the SCA's "
          "maneuverable scheme better). CRB(u): the mean over slots and trials, which a few "
          "near-singular slots dominate under pcrb (single slots reach 1e5-1e6 m^2); PCRB: the "
          "posterior bound of the trials' mean FIM (Tichavsky), the measure of a prior-aware "
          "objective (docs/optimizer.md, \"Why pcrb hurts\"). LaTeX: results/tables/planners.tex.", ""]
    md += table.markdown()
    write_atomically(os.path.join(a.out, "tables", "planners.md"), "\n".join(md) + "\n")

    fig, axes = figstyle.figure("column", 2.4, 1, len(gammas), sharey=True, squeeze=False)
    colors = {"crb": "tab:blue", "pcrb": "tab:orange"}
    for ax, g in zip(axes[0], gammas):
        for k, scheme in enumerate(SCHEMES):
            for j, obj in enumerate(("crb", "pcrb")):
                sel = [r for r in rows if r[0] == scheme and r[1] == g and r[2] == obj]
                if not sel:
                    continue
                r = sel[0]
                y, lo, hi = float(r[4]), float(r[5]), float(r[6])
                ax.errorbar(k + (j - 0.5) * 0.3, y, yerr=[[y - lo], [hi - y]], fmt="o", ms=3,
                            color=colors[obj], capsize=2,
                            label=obj if (k == 0 and ax is axes[0][0]) else None)
        ax.set_yscale("log")
        ax.set_xticks(range(len(SCHEMES)))
        ax.set_xticklabels(["man.", "semi f1", "semi f2", "geom."], rotation=30)
        ax.set_title(f"γc = {g} dB")
    axes[0][0].set_ylabel("position RMSE [m]")
    axes[0][0].legend(frameon=False)
    figstyle.save(fig, "planners", figstyle.run_meta(a.run), out_dir=os.path.join(a.out, "figures"),
                  title="Position RMSE per planner and objective")


if __name__ == "__main__":
    main()
