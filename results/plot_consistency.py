#!/usr/bin/env python3
"""The consistency figure and table: per-slot mean NEES of every scheme
against its 95 % chi-square band, EKF and IEKF (the tracker field of the
scenario, SPEC section 2), from `bisac run montecarlo/campaigns/consistency.toml`.

    python3 results/plot_consistency.py [--run results/consistency] [--out results]

(results/plot.py calls the same functions when RUN/../consistency exists.)

The band: at slot n, the N trials' NEES values e_i of the 4-dim state are, for
a consistent filter, independent chi-square(4); their mean (1/N) sum e_i is
chi-square(4N)/N, so its 95 % interval is
[chi2_{4N}(0.025) / N, chi2_{4N}(0.975) / N]. The quantiles are scipy's exact
chi-square quantiles (Debian's python3-scipy); summary.csv's nees_lo/nees_hi
(the C++ Wilson-Hilferty approximation, montecarlo/statistics.cc) must agree
to 1e-4 relative: for 4N >= 4000 degrees of freedom the approximation's
relative error is below 1e-5 (check_bands asserts it, per slot and for the
ANEES rows of the tables, N = trials x (num_slots - 1)).
"""

import argparse
import math
import os

import figstyle
from campaign_data import read_csv, scheme_of
from table import Column, Table, to_float as num

STATE_DIM = 4  # [x, y, vx, vy]
TRACKERS = [("ekf", "EKF"), ("iekf", "IEKF")]
BAND_REL_TOL = 1e-4

try:
    from scipy.stats import chi2 as _chi2

    def chi2_quantile(p, k):
        return float(_chi2.ppf(p, k))
except ImportError:  # Wilson-Hilferty, as montecarlo/statistics.cc
    from statistics import NormalDist

    def chi2_quantile(p, k):
        z = NormalDist().inv_cdf(p)
        a = 2.0 / (9.0 * k)
        return k * max(0.0, 1.0 - a + z * math.sqrt(a)) ** 3


def nees_band95(n, dim=STATE_DIM):
    """95 % interval of the mean of n chi-square(dim) NEES values."""
    return (chi2_quantile(0.025, dim * n) / n, chi2_quantile(0.975, dim * n) / n)


def check_bands(summary):
    """Raises if the campaign's nees_lo/nees_hi disagree with nees_band95."""
    slots = max(int(r["slot"]) for r in summary if r["slot"] != "all")
    for r in summary:
        if r["slot"] == "1":
            continue  # no measurement at slot 1: NEES undefined
        n = int(r["trials"]) * (slots - 1 if r["slot"] == "all" else 1)
        lo, hi = nees_band95(n)
        for mine, theirs, what in [(lo, num(r["nees_lo"]), "nees_lo"),
                                   (hi, num(r["nees_hi"]), "nees_hi")]:
            if not abs(mine - theirs) <= BAND_REL_TOL * mine:
                raise SystemExit(f"plot_consistency: {what} of {scheme_of(r)}/{r.get('tracker', '')} slot "
                                 f"{r['slot']} is {theirs}, the chi-square band gives {mine}")


def slot_series(summary, scheme, tracker):
    rows = sorted((r for r in summary if scheme_of(r) == scheme and r["tracker"] == tracker
                   and r["slot"] not in ("all", "1")), key=lambda r: int(r["slot"]))
    return [int(r["slot"]) for r in rows], [num(r["nees_mean"]) for r in rows], rows


def fig_consistency(summary, meta, schemes, labels, style, out):
    """Top: every scheme, log axis; bottom: zoom on the band (linear)."""
    fig, axes = figstyle.figure("page", 4.2, 2, 2, sharex=True,
                                gridspec_kw={"height_ratios": [1.2, 1]})
    n = int(summary[0]["trials"])
    for col, (tracker, name) in enumerate(TRACKERS):
        top, zoom = axes[0][col], axes[1][col]
        for scheme in schemes:
            slots, nees, _ = slot_series(summary, scheme, tracker)
            for ax in (top, zoom):
                ax.plot(slots, nees, label=labels[scheme], **style(scheme))
        lo, hi = nees_band95(n)
        for ax in (top, zoom):
            ax.axhspan(lo, hi, color="0.5", alpha=0.35, lw=0,
                       label=f"95 % $\\chi^2_{{{STATE_DIM * n}}}/{n}$ band")
            ax.axhline(STATE_DIM, color="0.3", lw=0.6)
            ax.grid(True, which="both", alpha=0.3)
        top.set_yscale("log")
        top.set_title(f"{name}: mean NEES over {n} trials")
        zoom.set_ylim(STATE_DIM - 1.5, STATE_DIM + 3.0)
        zoom.set_xlabel("slot $n$")
    axes[0][0].set_ylabel("mean NEES (log)")
    axes[1][0].set_ylabel("mean NEES (zoom)")
    handles, labels_ = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels_, loc="lower center", ncol=3, bbox_to_anchor=(0.5, 0.0))
    fig.get_layout_engine().set(rect=(0, 0.11, 1, 0.89))
    figstyle.save(fig, "consistency_nees", meta, out,
                  "Per-slot mean NEES against its 95 % chi-square band, EKF and IEKF")


def anees_table(summary, schemes):
    measured = max(int(r["slot"]) for r in summary if r["slot"] != "all") - 1
    cols = [Column("scheme", "scheme", ["scheme"], kind="text")]
    for tracker, name in TRACKERS:
        cols += [Column(f"ANEES {name}", f"ANEES {name}", [f"nees_mean_{tracker}"]),
                 Column(f"slots in band {name} (of {measured})",
                        f"in band {name} (of {measured})",
                        [f"slots_in_band_{tracker}"], kind="int"),
                 Column(f"RMSE {name} [m]", f"RMSE {name} [m]", [f"rmse_pos_{tracker}_m"]),
                 Column(f"diverged trials {name}", f"diverged {name}",
                        [f"diverged_trials_{tracker}"], kind="int")]
    cols.append(Column("ANEES 95 % χ²", "ANEES 95\\,\\% $\\chi^2$", ["nees_lo", "nees_hi"],
                       kind="interval"))
    t = Table("anees_trackers", "ANEES and per-slot consistency, EKF against IEKF, slots 2..N",
              cols)
    for scheme in schemes:
        row = {"scheme": scheme}
        for tracker, _ in TRACKERS:
            a = [r for r in summary if scheme_of(r) == scheme and r["tracker"] == tracker
                 and r["slot"] == "all"]
            if not a:
                break
            _, _, per_slot = slot_series(summary, scheme, tracker)
            row[f"nees_mean_{tracker}"] = a[0]["nees_mean"]
            row[f"slots_in_band_{tracker}"] = sum(
                1 for r in per_slot if num(r["nees_lo"]) <= num(r["nees_mean"]) <= num(r["nees_hi"]))
            row[f"rmse_pos_{tracker}_m"] = a[0]["rmse_pos_m"]
            row[f"diverged_trials_{tracker}"] = a[0]["diverged_trials"]
            row["nees_lo"], row["nees_hi"] = a[0]["nees_lo"], a[0]["nees_hi"]
        else:
            t.add(row)
    return t


def main():
    import plot  # the scheme names and styles of every figure

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", default="results/consistency", help="consistency campaign folder")
    ap.add_argument("--out", default="results", help="where figures/ and tables/ go")
    args = ap.parse_args()
    summary = read_csv(os.path.join(args.run, "summary.csv"))
    meta = figstyle.run_meta(args.run)
    check_bands(summary)
    fig_consistency(summary, meta, plot.SCHEMES, plot.LABELS, plot.style,
                    os.path.join(args.out, "figures"))
    t = anees_table(summary, plot.SCHEMES)
    print("\n".join(t.markdown()))
    t.write(os.path.join(args.out, "tables"), f"consistency campaign, commit {meta['commit']}, "
            f"seed {meta['seed']}, {meta['trials']} trials")


if __name__ == "__main__":
    main()
