#!/usr/bin/env python3
"""The infeasibility-policy trade-off figure (issue 12) from the infeasible_policies campaign.

    python3 results/plot_policies.py [--run results/infeasible_policies] [--out results]
        [--scheme maneuverable]

Input (written by `bisac run montecarlo/campaigns/infeasible_policies.toml`):
RUN/summary.csv and RUN/meta.json. Output (overwritten, temp file + rename):
OUT/figures/policies.png and .pdf (3.5 in wide, vector PDF, commit / seed /
trials in the PDF metadata).

One panel: for the scheme (maneuverable by default) and each infeasibility
policy of the campaign, outage P(gamma < gamma_c) over slots 2..N against
the position RMSE (mean over slots 2..N, log axis), one point per gamma_c,
joined in gamma_c order and labelled by gamma_c [dB]. Points of one policy
that coincide (gamma_c where the constraint never binds, so every policy
flies the same) carry one label ("20-30"), and a point where an earlier
policy's label already stands gets none. Error bars: the 95 % interval of
the RMSE (rmse_pos_lo_m, rmse_pos_hi_m) and 1.96 standard errors of the
outage.
"""

import argparse
import os

from campaign_data import read_csv, scheme_of  # noqa: E402
import figstyle  # noqa: E402  (results/figstyle.py: IEEE sizes, PNG + PDF with metadata)

POLICIES = ["least_violation", "relaxed_threshold", "nominal", "distance_slack"]
MARKERS = {"least_violation": "o", "relaxed_threshold": "s", "nominal": "^",
           "distance_slack": "D"}


def points_of(rows, scheme, policy):
    """[(gamma_c, rmse, lo, hi, outage, outage_se)] of the `all` rows, by gamma_c."""
    out = []
    for r in rows:
        if (r["slot"] != "all" or scheme_of(r) != scheme or r["infeasible_policy"] != policy
                or r["snr_threshold_db"] == "off"):
            continue
        out.append((float(r["snr_threshold_db"]), float(r["rmse_pos_m"]),
                    float(r["rmse_pos_lo_m"]), float(r["rmse_pos_hi_m"]),
                    float(r["outage"]), float(r["outage_se"])))
    return sorted(out)


def labels_of(points):
    """One label per run of coinciding points: ("20-30", x, y) or ("38", x, y)."""
    groups = []
    for g, x, _, _, y, _ in points:
        if groups and abs(groups[-1][2] - x) <= 1e-9 * x and abs(groups[-1][3] - y) <= 1e-12:
            groups[-1][1] = g
        else:
            groups.append([g, g, x, y])
    return [(f"{a:g}" if a == b else f"{a:g}-{b:g}", x, y) for a, b, x, y in groups]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", default="results/infeasible_policies")
    ap.add_argument("--out", default="results")
    ap.add_argument("--scheme", default="maneuverable")
    a = ap.parse_args()
    rows = read_csv(os.path.join(a.run, "summary.csv"))
    policies = [p for p in POLICIES if any(r.get("infeasible_policy") == p for r in rows)]
    if not policies:
        raise SystemExit(f"plot_policies: {a.run}/summary.csv has no infeasible_policy column "
                         "(run montecarlo/campaigns/infeasible_policies.toml)")
    fig, ax = figstyle.figure("column", 2.8)
    placed = []
    for policy in policies:
        pts = points_of(rows, a.scheme, policy)
        if not pts:
            continue
        xs = [p[1] for p in pts]
        ys = [100.0 * p[4] for p in pts]
        xerr = [[p[1] - p[2] for p in pts], [p[3] - p[1] for p in pts]]
        yerr = [100.0 * 1.96 * p[5] for p in pts]
        line = ax.errorbar(xs, ys, xerr=xerr, yerr=yerr, marker=MARKERS[policy], capsize=1.5,
                           elinewidth=0.5, label=policy.replace("_", " "))
        color = line.lines[0].get_color()
        for text, x, y in labels_of(pts):
            # One label where policies coincide (gamma_c where the constraint
            # does not bind): within 5 % in RMSE and 1 point of outage.
            if any(abs(x / px - 1) < 0.05 and abs(100.0 * y - py) < 1.0 for px, py in placed):
                continue
            placed.append((x, 100.0 * y))
            below = len(placed) % 2 == 0  # alternate above / below: neighbours at outage 0
            ax.annotate(text, (x, 100.0 * y), textcoords="offset points",
                        xytext=(3, -8 if below else 3),
                        fontsize=6, color=color)
    ax.set_xscale("log")
    ax.set_xlabel("position RMSE [m] (slots 2..N)")
    ax.set_ylabel("outage P(γ < γc) [%]")
    ax.grid(True, which="major", alpha=0.4)
    ax.legend(loc="upper center", title=f"{a.scheme}; labels: γc [dB]", title_fontsize=7)
    figstyle.save(fig, "policies", figstyle.run_meta(a.run),
                  out_dir=os.path.join(a.out, "figures"),
                  title=f"Outage against position RMSE per gamma_c and infeasibility policy, "
                        f"{a.scheme}")


if __name__ == "__main__":
    main()
