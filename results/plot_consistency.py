#!/usr/bin/env python3
"""The consistency figure and table: per-slot mean NEES of every scheme
against its 95 % chi-square band, EKF, IEKF and UKF (the tracker field of the
scenario, SPEC section 2), from `bisac run montecarlo/campaigns/consistency.toml`,
and each ANEES (slots 2..N) with both of its intervals.

Convention: the NEES of the 4-dim state, whose mean is 4 for a consistent
filter (not NEES / n, whose mean is 1).

The two intervals of an ANEES:
- the chi-square band of trials x (N - 1) independent slots (nees_lo, nees_hi):
  too narrow, since one trial's slots share its estimation error;
- the per-trial interval ANEES +- 1.96 nees_se, nees_se the standard error of
  the mean of the per-trial averages (montecarlo/scheme_statistics.cc), which
  the within-trial correlation does not bias. Verdicts rest on this one: a
  tracker is consistent when 4 lies in it, over- (ANEES > 4) or
  underconfident otherwise.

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
TRACKERS = [("ekf", "EKF"), ("iekf", "IEKF"), ("ukf", "UKF")]
Z95 = 1.959963984540054  # two-sided 95 % normal quantile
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


def trackers_in(summary):
    present = {r["tracker"] for r in summary}
    return [(t, name) for t, name in TRACKERS if t in present]


def anees_row(summary, scheme, tracker):
    """The `all` row of (scheme, tracker), or None."""
    a = [r for r in summary if scheme_of(r) == scheme and r["tracker"] == tracker
         and r["slot"] == "all"]
    return a[0] if a else None


def se_interval(row):
    """ANEES -+ 1.96 nees_se: the per-trial 95 % interval."""
    m, se = num(row["nees_mean"]), num(row["nees_se"])
    return m - Z95 * se, m + Z95 * se


def verdict(lo, hi):
    if lo <= STATE_DIM <= hi:
        return "consistent"
    return "overconfident" if lo > STATE_DIM else "underconfident"


def fig_consistency(summary, meta, schemes, labels, style, out):
    """Top: every scheme, log axis; middle: zoom on the band (linear);
    bottom: each scheme's ANEES with its per-trial 95 % interval (bars)
    against the chi-square band of independent slots (grey)."""
    trackers = trackers_in(summary)
    fig, axes = figstyle.figure("page", 5.6, 3, len(trackers), sharex=False,
                                gridspec_kw={"height_ratios": [1.2, 1, 0.9]})
    n = int(summary[0]["trials"])
    for col, (tracker, name) in enumerate(trackers):
        top, zoom, bars = axes[0][col], axes[1][col], axes[2][col]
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
        shown = [s for s in schemes if anees_row(summary, s, tracker) is not None]
        for k, scheme in enumerate(shown):
            row = anees_row(summary, scheme, tracker)
            m = num(row["nees_mean"])
            slo, shi = se_interval(row)
            st = style(scheme)
            bars.errorbar([k], [m], yerr=[[m - slo], [shi - m]], fmt="o", ms=3, capsize=2,
                          color=st.get("color"))
            bars.fill_between([k - 0.3, k + 0.3], num(row["nees_lo"]), num(row["nees_hi"]),
                              color="0.5", alpha=0.35, lw=0)
            if m > STATE_DIM + 1.5:  # off the axis: say where
                bars.annotate(f"↑ {m:.3g}", (k, STATE_DIM + 1.35), ha="center", fontsize=6)
        bars.axhline(STATE_DIM, color="0.3", lw=0.6)
        bars.set_xticks(range(len(shown)))
        bars.set_xticklabels([labels[s] for s in shown], rotation=30, ha="right", fontsize=6)
        bars.set_ylim(STATE_DIM - 1.0, STATE_DIM + 1.5)
        bars.grid(True, axis="y", alpha=0.3)
    axes[0][0].set_ylabel("mean NEES (log)")
    axes[1][0].set_ylabel("mean NEES (zoom)")
    axes[2][0].set_ylabel("ANEES, 2..N\n(bar: ±1.96 s.e. of trials;\ngrey: χ² of slots)")
    handles, labels_ = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels_, loc="lower center", ncol=3, bbox_to_anchor=(0.5, 0.0))
    fig.get_layout_engine().set(rect=(0, 0.08, 1, 0.92))
    figstyle.save(fig, "consistency_nees", meta, out,
                  "Per-slot mean NEES against its 95 % chi-square band and each ANEES with both "
                  "intervals, " + ", ".join(name for _, name in trackers))


def anees_rows_table(name, title, summary, schemes, with_pcrb=False):
    """One row per (scheme, tracker): ANEES, its per-trial 95 % interval (the
    verdict's), the chi-square band of independent slots, slots in band, RMSE
    (and with_pcrb: sqrt of the mean PCRB and the ratio), diverged trials."""
    measured = max(int(r["slot"]) for r in summary if r["slot"] != "all") - 1
    cols = [Column("scheme", "scheme", ["scheme"], kind="text"),
            Column("tracker", "tracker", ["tracker"], kind="text"),
            Column("ANEES", "ANEES", ["nees_mean"]),
            Column("95 % per-trial (±1.96 s.e.)", "95\\,\\% trials", ["se_lo", "se_hi"],
                   kind="interval"),
            Column("95 % χ² of slots", "95\\,\\% $\\chi^2$ slots", ["nees_lo", "nees_hi"],
                   kind="interval"),
            Column("verdict (per-trial)", "verdict", ["verdict"], kind="text"),
            Column(f"slots in band (of {measured})", f"in band (of {measured})",
                   ["slots_in_band"], kind="int"),
            Column("RMSE [m]", "RMSE [m]", ["rmse_pos_m"])]
    if with_pcrb:
        cols += [Column("√PCRB [m]", "$\\sqrt{\\mathrm{PCRB}}$ [m]", ["sqrt_pcrb_m"]),
                 Column("RMSE / √PCRB", "RMSE$/\\sqrt{\\mathrm{PCRB}}$", ["rmse_over_pcrb"])]
    cols.append(Column("diverged trials", "diverged", ["diverged_trials"], kind="int"))
    t = Table(name, title, cols)
    for scheme in schemes:
        for tracker, tname in trackers_in(summary):
            a = anees_row(summary, scheme, tracker)
            if a is None:
                continue
            _, _, per_slot = slot_series(summary, scheme, tracker)
            lo, hi = se_interval(a)
            pcrb = num(a["pcrb_pos_m2"])
            t.add({"scheme": scheme, "tracker": tname, "nees_mean": a["nees_mean"],
                   "se_lo": repr(lo), "se_hi": repr(hi),
                   "nees_lo": a["nees_lo"], "nees_hi": a["nees_hi"], "verdict": verdict(lo, hi),
                   "slots_in_band": sum(1 for r in per_slot
                                        if num(r["nees_lo"]) <= num(r["nees_mean"]) <= num(r["nees_hi"])),
                   "rmse_pos_m": a["rmse_pos_m"], "sqrt_pcrb_m": repr(math.sqrt(pcrb)),
                   "rmse_over_pcrb": repr(num(a["rmse_pos_m"]) / math.sqrt(pcrb)),
                   "diverged_trials": a["diverged_trials"]})
    return t


def anees_table(summary, schemes):
    return anees_rows_table(
        "anees_trackers", "ANEES (slots 2..N) with both 95 % intervals, EKF, IEKF and UKF; "
        "mean NEES of the 4-dim state (consistent: 4)", summary, schemes)


def unit_reflection_table(summary, schemes):
    return anees_rows_table(
        "unit_reflection", "|ξ|² = 1 (range noise far below the prediction error): RMSE against "
        "√PCRB and ANEES with both 95 % intervals, slots 2..N", summary, schemes, with_pcrb=True)


def main():
    import plot  # the scheme names and styles of every figure

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", default="results/consistency", help="consistency campaign folder")
    ap.add_argument("--unit-reflection", default="results/unit_reflection",
                    help="|xi|^2 = 1 campaign folder (skipped when absent)")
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
    unit = os.path.join(args.unit_reflection, "summary.csv")
    if os.path.exists(unit):
        usum = read_csv(unit)
        check_bands(usum)
        umeta = figstyle.run_meta(args.unit_reflection)
        u = unit_reflection_table(usum, plot.SCHEMES)
        print("\n".join(u.markdown()))
        u.write(os.path.join(args.out, "tables"), f"unit_reflection campaign, commit "
                f"{umeta['commit']}, seed {umeta['seed']}, {umeta['trials']} trials")


if __name__ == "__main__":
    main()
