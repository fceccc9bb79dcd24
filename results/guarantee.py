"""Coverage with stated confidence against the point estimate (SPEC section 3).

    python3 results/guarantee.py --run results/guarantee --out results

Reads RUN/confidence-seedS/ and RUN/point-seedS/ (bisac run of
montecarlo/campaigns/guarantee.toml and guarantee_point_estimate.toml with
--seed S, S = 101, 202, 303: scripts/run.sh) and writes OUT/tables/guarantee.csv,
.tex and .md (temp file + rename): per seed and gamma_c the psi and the
campaign's out-of-sample coverage of both rules (maneuverable, slots 2..N,
standard error clustered by trial), the calibration's lower bound, and the
verdict: with the confidence every point's coverage >= p - 1 s.e. of the
campaign, and at least 7 of the 9 points >= p. Exit status 1 when the verdict
fails (the table is written either way).
"""

import argparse
import csv
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from table import Column, Table, _atomic  # noqa: E402

SEEDS = [101, 202, 303]


def load(run, rule, seed):
    d = os.path.join(run, f"{rule}-seed{seed}")
    with open(os.path.join(d, "meta.json")) as f:
        meta = json.load(f)
    with open(os.path.join(d, "summary.csv")) as f:
        rows = [r for r in csv.DictReader(f) if r["slot"] == "all" and r["scheme"] == "maneuverable"]
    out = {}
    for point, r in zip(meta["points"], rows):
        assert point["values"]["snr_threshold_db"] == r["snr_threshold_db"]
        out[r["snr_threshold_db"]] = {"psi": point["psi"], "cal": point["calibration"], "row": r}
    return meta, out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", default="results/guarantee")
    ap.add_argument("--out", default="results")
    args = ap.parse_args()
    t = Table("guarantee", "Coverage with stated confidence (c = 0.95) against the point estimate", [
        Column("seed", "seed", ["seed"], kind="int"),
        Column("γc [dB]", "$\\gamma_c$ [dB]", ["snr_threshold_db"], kind="text"),
        Column("ψ point", "$\\psi$ point", ["psi_point"], digits=5),
        Column("coverage point", "coverage point", ["coverage_point", "coverage_point_se"], kind="pm"),
        Column("ψ c=0.95", "$\\psi$ $c{=}0.95$", ["psi_confidence"], digits=5),
        Column("calibration bound", "calibration bound", ["calibration_lower_bound"], digits=5),
        Column("coverage c=0.95", "coverage $c{=}0.95$", ["coverage_confidence", "coverage_confidence_se"],
               kind="pm"),
        Column("≥ p − 1 s.e.", "$\\geq p - 1$ s.e.", ["above_p_minus_se"], kind="text"),
        Column("≥ p", "$\\geq p$", ["above_p"], kind="text")])
    p = None
    for seed in SEEDS:
        meta_c, conf = load(args.run, "confidence", seed)
        _, point = load(args.run, "point", seed)
        p = meta_c["campaign"]["scenario"]["confidence_p"]
        for g, c in conf.items():
            cov, se = float(c["row"]["coverage"]), float(c["row"]["coverage_se"])
            t.add({"seed": seed, "snr_threshold_db": g,
                   "psi_point": repr(point[g]["psi"]),
                   "coverage_point": point[g]["row"]["coverage"],
                   "coverage_point_se": point[g]["row"]["coverage_se"],
                   "psi_confidence": repr(c["psi"]),
                   "calibration_lower_bound": repr(c["cal"]["coverage_lower_bound"]),
                   "coverage_confidence": c["row"]["coverage"], "coverage_confidence_se": c["row"]["coverage_se"],
                   "above_p_minus_se": "yes" if cov >= p - se else "no",
                   "above_p": "yes" if cov >= p else "no"})
    n = len(t.rows)
    all_within = all(r["above_p_minus_se"] == "yes" for r in t.rows)
    at_p = sum(r["above_p"] == "yes" for r in t.rows)
    at_p_point = sum(float(r["coverage_point"]) >= p for r in t.rows)
    within_point = sum(float(r["coverage_point"]) >= p - float(r["coverage_point_se"]) for r in t.rows)
    verdict = all_within and at_p >= 7
    out_dir = os.path.join(args.out, "tables")
    # The run folder as results/NAME, wherever it was read from (the freshness check reads a
    # recomputed copy elsewhere), so the table does not depend on the reader's paths.
    note = "python3 results/guarantee.py --run results/" + os.path.basename(os.path.normpath(args.run))
    t.write(out_dir, note)
    camp = meta_c["campaign"]
    md = [f"# {t.title}", "",
          f"Written by `{note}` from `bisac run montecarlo/campaigns/guarantee.toml` and "
          f"`guarantee_point_estimate.toml` with `--seed` {', '.join(map(str, SEEDS))} "
          f"({camp['trials']} campaign trials per point, ψ calibrated at each point on "
          f"{camp['calibration_trials']} trials of seed + 1; maneuverable, slots 2..N, p = {p}). "
          "Coverage: the campaign's P(|Δh| ≤ ε), out of sample, ± its standard error clustered by "
          "trial. Calibration bound: ĉ − z_c s.e. at the calibrated ψ on the calibration's slots.", ""]
    md += t.markdown()
    md += ["",
           f"Verdict (c = 0.95): {n - sum(r['above_p_minus_se'] == 'no' for r in t.rows)} of {n} points "
           f"≥ p − 1 s.e. (needed: all), {at_p} of {n} ≥ p (needed: 7): "
           f"{'met' if verdict else 'NOT met'}. The point estimate on the same seeds: "
           f"{within_point} of {n} ≥ p − 1 s.e., {at_p_point} of {n} ≥ p."]
    _atomic(os.path.join(out_dir, "guarantee.md"), "\n".join(md) + "\n")
    return 0 if verdict else 1


if __name__ == "__main__":
    sys.exit(main())
