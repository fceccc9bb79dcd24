#!/usr/bin/env python3
"""The lookahead table and figure from the lookahead campaign alone.

    python3 results/plot_lookahead.py [--run results/lookahead] [--out results]

Input (written by `bisac run montecarlo/campaigns/lookahead.toml`):
RUN/summary.csv, RUN/trials.csv (per_trial = true), RUN/meta.json.
Outputs (overwritten, temp file + rename): OUT/tables/lookahead.md,
OUT/tables/lookahead.csv and .tex, OUT/figures/lookahead.png and .pdf
(position RMSE against the horizon K, one panel per gamma_c).

Each receding-horizon scheme is paired with its greedy peer (lookahead with
maneuverable, lookahead_semi_dynamic_fX with semi_dynamic_fX) on the same
draws (common random numbers): the per-trial position MSE (mean over slots
2..N) of the two is differenced trial by trial, averaged, and given with its
95 % normal interval (mean +- 1.96 sd / sqrt(trials)); negative: planning
ahead better.
"""

import argparse
import math
import os

from campaign_data import paired_difference, read_csv, write_atomically  # noqa: E402
import figstyle  # noqa: E402  (results/figstyle.py: IEEE sizes, PNG + PDF with metadata)
from table import Column, Table  # noqa: E402  (Markdown, CSV and booktabs LaTeX from one table)

PAIRS = [("lookahead", "maneuverable"), ("lookahead_semi_dynamic_f1", "semi_dynamic_f1"),
         ("lookahead_semi_dynamic_f2", "semi_dynamic_f2")]
LABEL = {"lookahead": "both UAVs", "lookahead_semi_dynamic_f1": "UAV-2 at f1",
         "lookahead_semi_dynamic_f2": "UAV-2 at f2"}


def per_trial(trials, scheme, gamma, k):
    return {r["trial"]: float(r["mse_pos_m2"]) for r in trials
            if r["scheme"] == scheme and r["snr_threshold_db"] == gamma and r["horizon_slots"] == k}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", default="results/lookahead")
    ap.add_argument("--out", default="results")
    a = ap.parse_args()
    summary = [r for r in read_csv(os.path.join(a.run, "summary.csv")) if r["slot"] == "all"]
    trials = read_csv(os.path.join(a.run, "trials.csv"))
    meta = figstyle.run_meta(a.run)
    gammas = sorted({r["snr_threshold_db"] for r in summary}, key=float)
    ks = sorted({r["horizon_slots"] for r in summary}, key=int)

    def row_of(scheme, g, k):
        sel = [r for r in summary if r["scheme"] == scheme and r["snr_threshold_db"] == g
               and r["horizon_slots"] == k]
        return sel[0] if sel else None

    head = ["scheme", "gamma_c_db", "horizon_slots", "trials", "rmse_pos_m", "rmse_pos_lo_m",
            "rmse_pos_hi_m", "sqrt_pcrb_m", "outage", "infeasible_slots", "dmse_vs_greedy_m2",
            "dmse_vs_greedy_ci95_m2"]
    rows = []
    for look, greedy in PAIRS:
        for g in gammas:
            r0 = row_of(greedy, g, ks[0])
            rows.append([greedy, g, "greedy", r0["trials"], r0["rmse_pos_m"], r0["rmse_pos_lo_m"],
                         r0["rmse_pos_hi_m"], math.sqrt(float(r0["pcrb_pos_m2"])), r0["outage"],
                         r0["infeasible_slots"], "", ""])
            for k in ks:
                r = row_of(look, g, k)
                d, hw = paired_difference(per_trial(trials, look, g, k),
                                          per_trial(trials, greedy, g, k))
                rows.append([look, g, k, r["trials"], r["rmse_pos_m"], r["rmse_pos_lo_m"],
                             r["rmse_pos_hi_m"], math.sqrt(float(r["pcrb_pos_m2"])), r["outage"],
                             r["infeasible_slots"], d, hw])
    table = Table("lookahead", "Planning ahead: receding horizon K against the greedy schemes", [
        Column("scheme", "scheme", ["scheme"], kind="text"),
        Column("γc [dB]", "$\\gamma_c$ [dB]", ["gamma_c_db"], kind="text"),
        Column("K", "$K$", ["horizon_slots"], kind="text"),
        Column("RMSE [m]", "RMSE [m]", ["rmse_pos_m"]),
        Column("95 % CI [m]", "RMSE 95\\,\\% CI [m]", ["rmse_pos_lo_m", "rmse_pos_hi_m"],
               kind="interval"),
        Column("√PCRB [m]", "$\\sqrt{\\mathrm{PCRB}}$ [m]", ["sqrt_pcrb_m"]),
        Column("outage", "outage", ["outage"], digits=3),
        Column("infeasible slots", "infeasible slots", ["infeasible_slots"], kind="int"),
        Column("dMSE vs greedy [m²]", "$\\Delta$MSE vs greedy [m$^2$]",
               ["dmse_vs_greedy_m2", "dmse_vs_greedy_ci95_m2"], digits=4, kind="pm")])
    for r in rows:
        table.add({k: ("nan" if v == "" else str(v)) for k, v in zip(head, r)})
    table.write(os.path.join(a.out, "tables"),
                f"montecarlo/campaigns/lookahead.toml, seed {meta['seed']}, {meta['trials']} trials")
    md = ["# Planning ahead: receding horizon K against the greedy schemes", "",
          f"`bisac run montecarlo/campaigns/lookahead.toml` (commit "
          f"{str(meta.get('git_commit', '?'))[:10]}, seed {meta['seed']}, {meta['trials']} "
          "trials per point, psi calibrated at every gamma_c). RMSE: position, mean over slots "
          "2..N, 95 % interval; sqrt(PCRB): the posterior CRB of the scheme's positions, mean "
          "over slots 2..N; K = greedy: the letter's scheme (objective crb); K = 1: the same "
          "scheme with objective pcrb. dMSE vs greedy: paired mean of per-trial MSE(lookahead) "
          "- MSE(greedy) on the same draws +- its 95 % half-width (negative: planning ahead "
          "better). LaTeX: results/tables/lookahead.tex.", ""]
    md += table.markdown()
    write_atomically(os.path.join(a.out, "tables", "lookahead.md"), "\n".join(md) + "\n")

    fig, axes = figstyle.figure("page", 2.3, 1, len(gammas), sharey=True, squeeze=False)
    colors = {"lookahead": "tab:blue", "lookahead_semi_dynamic_f1": "tab:green",
              "lookahead_semi_dynamic_f2": "tab:red"}
    kx = [int(k) for k in ks]
    for ax, g in zip(axes[0], gammas):
        for look, greedy in PAIRS:
            sel = [r for r in rows if r[0] == look and r[1] == g]
            y = [float(r[4]) for r in sel]
            lo = [yy - float(r[5]) for yy, r in zip(y, sel)]
            hi = [float(r[6]) - yy for yy, r in zip(y, sel)]
            ax.errorbar(kx, y, yerr=[lo, hi], fmt="o-", ms=3, capsize=2, color=colors[look],
                        label=LABEL[look])
            gr = [r for r in rows if r[0] == greedy and r[1] == g][0]
            ax.axhline(float(gr[4]), color=colors[look], ls=":", lw=0.8)
        ax.set_xscale("log")
        ax.set_xticks(kx)
        ax.set_xticklabels([str(k) for k in kx])
        ax.set_xlabel("horizon K [slots]")
        ax.set_title(f"γc = {g} dB")
    axes[0][0].set_ylabel("position RMSE [m]")
    axes[0][0].legend(frameon=False, title="dotted: greedy (crb)", loc="lower right",
                      bbox_to_anchor=(1.0, 0.06))
    figstyle.save(fig, "lookahead", meta, out_dir=os.path.join(a.out, "figures"),
                  title="Position RMSE against the planning horizon K")


if __name__ == "__main__":
    main()
