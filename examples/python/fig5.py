#!/usr/bin/env python3
"""The letter's Fig. 5 from Python: mean CRB and mean communication SNR versus
time slot for each scheme at gamma_c = 25 dB, from one bisac.run.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/fig5.py --trials 50 --out /tmp/fig5

Writes OUT/fig5_crb_snr.png and OUT/fig5_crb_snr.pdf (3.5 in wide per panel,
fonts embedded; bisac's version, git commit, seed and trial count in the PDF
metadata). Needs the module (docs/python.md) and matplotlib.
"""

import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import bisac  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
LABELS = {
    "static": "static",
    "semi_dynamic_f1": "semi-dynamic ($q_2^{f1}$)",
    "semi_dynamic_f2": "semi-dynamic ($q_2^{f2}$)",
    "maneuverable": "maneuverable (proposed)",
    "non_robust": "maneuverable, non-robust",
}
GAMMA_C_DB = 25


def scheme_label(summary):
    """The campaign label of every row: semi_dynamic rows carry their placement."""
    return np.array([s + "_" + f if s == "semi_dynamic" else s
                     for s, f in zip(summary["scheme"], summary["fixed"])])


def per_slot(summary, label, column):
    """(slots, values) of `column` for scheme `label` at gamma_c = 25 dB."""
    gamma = summary["snr_threshold_db"]  # float64 when every swept value is a number, else str
    at_gamma = gamma == (GAMMA_C_DB if gamma.dtype.kind == "f" else str(GAMMA_C_DB))
    rows = (scheme_label(summary) == label) & (summary["slot"] != "all") & at_gamma
    slots = summary["slot"][rows].astype(int)
    order = np.argsort(slots)
    return slots[order], summary[column][rows][order]


def draw(summary, out):
    plt.rcParams.update({"font.size": 8, "pdf.fonttype": 42})  # TrueType: fonts embedded
    fig, (crb_ax, snr_ax) = plt.subplots(1, 2, figsize=(7.16, 2.8), constrained_layout=True)
    for label in summary.meta["campaign"]["schemes"]:
        style = {"ls": "--", "marker": "x"} if label == "non_robust" else {"marker": "."}
        crb_ax.plot(*per_slot(summary, label, "crb_true_m2"), label=LABELS.get(label, label), **style)
        snr_ax.plot(*per_slot(summary, label, "snr_mean_db"), label=LABELS.get(label, label), **style)
    crb_ax.set_yscale("log")
    crb_ax.set_ylabel("mean CRB at the true $u[n]$ [m$^2$]")
    snr_ax.axhline(GAMMA_C_DB, color="gray", ls=":", label=f"$\\gamma_c$ = {GAMMA_C_DB} dB")
    snr_ax.set_ylabel("mean SNR [dB]")
    for ax in (crb_ax, snr_ax):
        ax.set_xlabel("time slot n")
        ax.grid(True, which="both", alpha=0.3)
    snr_ax.legend(fontsize=6)
    os.makedirs(out, exist_ok=True)
    meta = summary.meta
    info = {"Title": "bisac: the letter's Fig. 5 (CRB and SNR vs slot, gamma_c = 25 dB)",
            "Subject": f"bisac {bisac.__version__}, commit {meta['git_commit']}, seed {meta['seed']}, "
                       f"{meta['trials']} trials, psi {summary.psi:.6g} ({meta['psi_source']})"}
    paths = [os.path.join(out, "fig5_crb_snr." + ext) for ext in ("png", "pdf")]
    fig.savefig(paths[0], dpi=200)
    fig.savefig(paths[1], metadata=info)
    plt.close(fig)
    return paths


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--campaign", default=os.path.join(HERE, "fig5.toml"))
    parser.add_argument("--trials", type=int, default=None, help="trials (default: the campaign's)")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--out", default="results/fig5", help="output folder")
    args = parser.parse_args()
    summary = bisac.run(args.campaign, trials=args.trials, threads=args.threads)
    for path in draw(summary, args.out):
        print("fig5.py: wrote", path)


if __name__ == "__main__":
    main()
