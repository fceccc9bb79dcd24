"""The one figure style of every bisac figure: the paper's scripts (results/*.py,
through results/figstyle.py) and `bisac report` (bisac.report).

Sizes and fonts for an IEEE two-column paper, one colour per scheme, and
`save`, which writes each figure twice: FIGURES/NAME.png (for the README) and
FIGURES/NAME.pdf (vector, fonts embedded as TrueType, `pdf.fonttype = 42`),
with the run's commit, seed and trial count in the PDF's document
information, never on the plot.

    from bisac import figstyle
    meta = figstyle.run_meta("results/paper")          # reads RUN/meta.json
    fig, ax = figstyle.figure()                        # 3.5 in column width
    fig, axes = figstyle.figure("page", nrows=2, ncols=3, height_in=3.6)
    ax.plot(x, y, color=figstyle.scheme_color("maneuverable"))
    ...
    figstyle.save(fig, "fig2_convergence", meta, out_dir="results/figures")

The width of a saved figure is exactly COLUMN_IN or PAGE_IN (no tight bounding
box: constrained layout fits the labels inside the page), so a paper can
`\\includegraphics` the PDF at its natural size, unscaled, and every font is
FONT_PT at print size.
"""

import json
import os
import sys
import warnings
import zlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402

COLUMN_IN = 3.5    # IEEE column width [in]
PAGE_IN = 7.16     # IEEE page (two-column) width [in]
WIDTHS_IN = {"column": COLUMN_IN, "page": PAGE_IN}
FONT_PT = 8        # every text at print size: IEEE captions are 8 pt
PNG_DPI = 200      # 700 px across a column figure

RC = {
    # Times-like text (STIX ships with matplotlib) to match an IEEE body.
    "font.family": "STIXGeneral",
    "mathtext.fontset": "stix",
    "font.size": FONT_PT,
    "axes.titlesize": FONT_PT,
    "axes.labelsize": FONT_PT,
    "xtick.labelsize": FONT_PT,
    "ytick.labelsize": FONT_PT,
    "legend.fontsize": FONT_PT,
    "figure.titlesize": FONT_PT,
    "legend.framealpha": 0.85,
    "legend.borderaxespad": 0.3,
    "legend.handlelength": 1.8,
    "lines.linewidth": 1.0,
    "lines.markersize": 3.5,
    "axes.linewidth": 0.6,
    "grid.linewidth": 0.4,
    "xtick.major.width": 0.6,
    "ytick.major.width": 0.6,
    "pdf.fonttype": 42,   # TrueType (Type 42), embedded: no Type 3 bitmaps
    "ps.fonttype": 42,
    "svg.fonttype": "none",
    "savefig.dpi": PNG_DPI,
}
matplotlib.rcParams.update(RC)


def figure(width="column", height_in=None, nrows=1, ncols=1, **kwargs):
    """plt.subplots at an IEEE width ("column" or "page") with constrained layout.

    height_in defaults to 0.75 of the column width per row of panels.
    """
    if width not in WIDTHS_IN:
        raise ValueError(f"figstyle.figure: width = {width!r}: must be 'column' or 'page'")
    w = WIDTHS_IN[width]
    h = height_in if height_in is not None else 0.75 * COLUMN_IN * nrows
    return plt.subplots(nrows, ncols, figsize=(w, h), constrained_layout=True, **kwargs)


# One colour per scheme in every figure (matplotlib's default cycle, C0..C9):
# the letter's five schemes first, in the letter's order, then the other
# registered planners; a scheme not listed gets one of the last colours by a
# hash of its name, the same in every figure and every run.
SCHEME_COLORS = {s: f"C{i}" for i, s in enumerate(
    ["static", "semi_dynamic_f1", "semi_dynamic_f2", "maneuverable", "non_robust", "geometric",
     "lookahead"])}
SPARE_COLORS = ["C7", "C8", "C9"]


def scheme_color(scheme):
    """The colour of `scheme` in every bisac figure."""
    if scheme in SCHEME_COLORS:
        return SCHEME_COLORS[scheme]
    return SPARE_COLORS[zlib.crc32(scheme.encode()) % len(SPARE_COLORS)]


def plain_log_labels(axis, minor=True):
    """Labels a log axis as 0.2, 1, 10 (not 2x10^-1); minor ticks too if minor
    (for an axis spanning under about 1.5 decades)."""
    fmt = matplotlib.ticker.FuncFormatter(lambda v, _: f"{v:g}")
    axis.set_major_formatter(fmt)
    if minor:
        axis.set_minor_formatter(fmt)


def run_meta(run_dir):
    """{commit, seed, trials, campaign, source} of a campaign folder's meta.json."""
    path = os.path.join(run_dir, "meta.json")
    with open(path) as f:
        m = json.load(f)
    campaign = m.get("campaign", {})
    return {
        "commit": m.get("git_commit", "unknown"),
        "seed": m.get("seed", campaign.get("seed")),
        "trials": m.get("trials", campaign.get("trials")),
        "campaign": campaign.get("name", os.path.basename(os.path.normpath(run_dir))),
        "source": path,
    }


def pdf_metadata(name, meta, title=None, creator=None):
    """The PDF document information of figure NAME: commit, seed, trials;
    creator: the program named in it (default: bisac results/SCRIPT)."""
    desc = (f"bisac {meta.get('campaign', '')} campaign: commit {meta['commit']}, "
            f"seed {meta['seed']}, {meta['trials']} trials")
    return {
        "Title": title or name,
        "Subject": desc,
        "Keywords": f"bisac; commit={meta['commit']}; seed={meta['seed']}; "
                    f"trials={meta['trials']}",
        "Creator": creator or "bisac results/" + os.path.basename(sys.argv[0] or "python"),
        "CreationDate": None,  # no timestamp: the same data give the same bytes
        # Custom keys of the information dictionary (PDF 1.7, section 14.3.3).
        "BisacCommit": str(meta["commit"]),
        "BisacSeed": str(meta["seed"]),
        "BisacTrials": str(meta["trials"]),
        "BisacCampaign": str(meta.get("campaign", "")),
    }


def _replace(tmp, path, quiet=False):
    os.replace(tmp, path)
    if not quiet:
        print("wrote", path)


def save(fig, name, meta, out_dir, title=None, creator=None, quiet=False):
    """Writes OUT_DIR/NAME.png and OUT_DIR/NAME.pdf (temp file + rename); closes fig.

    meta: run_meta(...) of the campaign the figure plots (commit, seed, trials).
    creator: the program named in the PDF (pdf_metadata); quiet: no "wrote" lines.
    """
    w, _ = fig.get_size_inches()
    if not any(abs(w - v) < 1e-6 for v in WIDTHS_IN.values()):
        raise ValueError(f"figstyle.save({name}): width {w:g} in: must be {COLUMN_IN} "
                         f"(column) or {PAGE_IN} (page); make it with figstyle.figure")
    for key in ("commit", "seed", "trials"):
        if meta.get(key) is None:
            raise ValueError(f"figstyle.save({name}): meta has no {key!r} (use run_meta)")
    os.makedirs(out_dir, exist_ok=True)
    base = os.path.join(out_dir, name)
    fig.savefig(base + ".tmp.png", format="png", dpi=PNG_DPI)
    _replace(base + ".tmp.png", base + ".png", quiet)
    with warnings.catch_warnings():
        # The Bisac* keys are custom information-dictionary keys, allowed by
        # the PDF standard; matplotlib warns about any key it does not know.
        warnings.filterwarnings("ignore", message="Unknown infodict keyword")
        fig.savefig(base + ".tmp.pdf", format="pdf", metadata=pdf_metadata(name, meta, title, creator))
    _replace(base + ".tmp.pdf", base + ".pdf", quiet)
    plt.close(fig)
    return base + ".png", base + ".pdf"
