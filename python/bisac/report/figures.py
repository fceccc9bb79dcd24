"""The report's figures, chosen from what a campaign folder holds (no code per
campaign), each saved as NAME.png and NAME.pdf in the paper's style
(bisac.figstyle: IEEE widths, 8 pt STIX, one colour per scheme everywhere).

Against every sweep key that takes two or more values (the x axis), from the
`all` rows (slots 2..N):

  rmse_vs_KEY      position RMSE with its 95 % interval, beside sqrt(PCRB)
                   (known start) and sqrt(mean CRB at the true u)
  outage_vs_KEY    outage P(gamma < gamma_c) +- 1.96 s.e., and the share of
                   infeasible slots
  anees_vs_KEY     ANEES with both intervals: the chi-square 95 % band (grey)
                   and +- 1.96 of its per-trial standard error (bars)
  coverage_vs_KEY  coverage P(|dh| <= eps) +- 1.96 s.e. against the target p,
                   with the calibration's own coverage, where psi was calibrated

A second key gives one panel per value (_by_KEY2), a third key or more one
figure per combination of their values. A numeric key is a numeric axis, its
"off" a category of its own left of the numbers; a text key (objective,
tracker, infeasible_policy, ...) is categorical. At every point (also without
a sweep): slots_pNN, per scheme the per-slot RMSE (95 % band), sqrt(PCRB) and
sqrt(mean CRB).
"""

import itertools
import math
import re
from dataclasses import dataclass, field

import matplotlib.pyplot as plt
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.ticker import MaxNLocator

from .. import figstyle
from .folder import to_float

Z95 = 1.959964     # the 95 % normal quantile (summary.csv's intervals use it too)
STATE_DIM = 4      # [x, y, vx, vy]: a consistent filter's mean NEES
PANEL_H_IN = 1.9   # height of one row of panels [in]
CREATOR = "bisac report (bisac.report)"


@dataclass
class Figure:
    """One figure of the report, as the page lists it."""
    name: str                  # report/NAME.png and NAME.pdf
    kind: str                  # rmse, outage, anees, coverage, slots
    caption: str
    x_key: str = None          # the swept key on the x axis (None: slot)
    x_labels: list = field(default_factory=list)   # its tick labels, left to right
    panels: list = field(default_factory=list)     # the panels' titles
    point: tuple = None        # slots figures: the sweep point


class Axis:
    """Where a key's values sit on an x axis: numbers at their value, "off"
    one step left of them, text values at 0, 1, 2, ... in campaign order."""

    def __init__(self, key, values):
        self.key, self.values = key, list(values)
        numbers = [v for v in self.values if v != "off"]
        self.categorical = any(math.isnan(to_float(v)) for v in numbers) or not numbers
        if self.categorical:
            self.x = {v: float(i) for i, v in enumerate(self.values)}
            self.step = 1.0
        else:
            xs = sorted(to_float(v) for v in numbers)
            gaps = [b - a for a, b in zip(xs, xs[1:])]
            self.step = min(gaps) if gaps else 1.0
            self.x = {v: to_float(v) for v in numbers}
            if "off" in self.values:
                self.x["off"] = xs[0] - max(self.step, 0.15 * (xs[-1] - xs[0]))

    def labels(self):
        """The tick labels, left to right."""
        return [v for v in sorted(self.values, key=lambda v: self.x[v])]

    def segments(self, values):
        """Groups of values drawn as one joined line: the numbers; "off" and
        each category alone."""
        if self.categorical:
            return [[v] for v in values]
        nums = sorted((v for v in values if v != "off"), key=lambda v: self.x[v])
        return [g for g in ([v for v in values if v == "off"], nums) if g]

    def decorate(self, ax, label):
        ticks = self.labels()
        ax.set_xticks([self.x[v] for v in ticks])
        if sum(len(t) for t in ticks) > 24:  # long category names: slanted, not overlapping
            ax.set_xticklabels(ticks, rotation=30, ha="right", rotation_mode="anchor")
        else:
            ax.set_xticklabels(ticks)
        ax.set_xlabel(label)
        lo, hi = min(self.x.values()), max(self.x.values())
        pad = 0.5 * self.step if self.categorical else 0.08 * max(hi - lo, self.step)
        ax.set_xlim(lo - pad, hi + pad)


# Axis labels with units of the keys a user most often sweeps; any other key is
# labelled by its name (its unit is in the name: tx_power_dbm, slot_s, ...).
KEY_LABELS = {
    "snr_threshold_db": "SNR threshold $\\gamma_c$ [dB]",
    "tx_power_dbm": "transmit power $P_t$ [dBm]",
    "psi": "channel-error scale $\\psi$ ($\\epsilon = \\psi\\,|M|_F$)",
    "num_slots": "slots $N$",
    "confidence_p": "confidence $p$",
}


def key_label(key):
    return KEY_LABELS.get(key, key)


def safe_name(text):
    return re.sub(r"[^A-Za-z0-9_.-]+", "-", text).strip("-")


def scheme_style(scheme):
    """Colour and marker of a scheme's series (the same in every figure)."""
    return {"color": figstyle.scheme_color(scheme),
            "marker": "x" if scheme == "non_robust" else "o", "ms": 3}


# --- the numbers of a row, as (y, lo, hi) --------------------------------------------------

def _rmse(f, r):
    return f.num(r, "rmse_pos_m"), f.num(r, "rmse_pos_lo_m"), f.num(r, "rmse_pos_hi_m")


def _sqrt_of(column):
    def value(f, r):
        v = f.num(r, column)
        return (math.sqrt(v) if v >= 0 else math.nan), math.nan, math.nan
    return value


def _with_se(column, se_column, scale=1.0):
    """value +- 1.96 s.e., times scale."""
    def value(f, r):
        y, se = f.num(r, column), f.num(r, se_column)
        return scale * y, scale * (y - Z95 * se), scale * (y + Z95 * se)
    return value


def infeasible_share(f, r):
    """infeasible_slots of an `all` row over its trials x (N - 1) slots."""
    slots = f.num(r, "trials") * max(f.num_slots - 1, 1)
    return f.num(r, "infeasible_slots") / slots if slots > 0 else math.nan


def _infeasible_pct(f, r):
    return 100.0 * infeasible_share(f, r), math.nan, math.nan


def _band(f, r):
    return math.nan, f.num(r, "nees_lo"), f.num(r, "nees_hi")


# --- layout ---------------------------------------------------------------------------------

def _layout(n_panels, metric_rows, legend_entries, sharey=True):
    """(fig, axes[metric row][panel], legend axis, legend columns): panels in
    rows of at most three, one block of them per metric row (its panels share
    y if sharey), a legend row at the bottom."""
    ncols = min(n_panels, 3)
    prow = math.ceil(n_panels / ncols)
    width = "page" if ncols > 1 else "column"
    per_row = 4 if width == "page" else 2
    legend_in = 0.12 + 0.15 * math.ceil(legend_entries / per_row)
    rows = prow * metric_rows
    fig = plt.figure(figsize=(figstyle.WIDTHS_IN[width], PANEL_H_IN * rows + legend_in),
                     constrained_layout=True)
    gs = fig.add_gridspec(rows + 1, ncols, height_ratios=[PANEL_H_IN] * rows + [legend_in])
    axes = []
    for m in range(metric_rows):
        row = []
        for p in range(prow * ncols):
            ax = fig.add_subplot(gs[m * prow + p // ncols, p % ncols],
                                 sharey=row[0] if row and sharey else None)
            if p >= n_panels:
                ax.axis("off")
            row.append(ax)
        axes.append(row[:n_panels])
    legend_ax = fig.add_subplot(gs[rows, :])
    legend_ax.axis("off")
    return fig, axes, legend_ax, per_row


def _legend(legend_ax, handles, ncol):
    legend_ax.legend(handles=handles, loc="center", ncol=ncol, frameon=False)


def _scheme_handles(schemes):
    return [Line2D([], [], lw=1.0, label=s, **scheme_style(s)) for s in schemes]


def _log_if_wide(axes, values):
    """Log y on every axis of a row when its positive values span over a decade."""
    pos = [v for v in values if v > 0 and math.isfinite(v)]
    if pos and max(pos) / min(pos) > 10:
        for ax in axes:
            ax.set_yscale("log")
            figstyle.plain_log_labels(ax.yaxis, minor=max(pos) / min(pos) < 30)



# --- series ---------------------------------------------------------------------------------

def _series(ax, axis, values, numbers, dodge=0.0, label=None, bars=True, **style):
    """Draws (y, lo, hi) per x value; nan y is skipped, lo/hi as error bars
    when bars; values joined within Axis.segments. Returns the y drawn."""
    data = {v: n for v, n in zip(values, numbers) if math.isfinite(n[0])}
    for seg in axis.segments([v for v in values if v in data]):
        xs = [axis.x[v] + dodge for v in seg]
        ys = [data[v][0] for v in seg]
        err = None
        if bars:
            err = [[max(0.0, y - data[v][1]) if math.isfinite(data[v][1]) else 0.0
                    for v, y in zip(seg, ys)],
                   [max(0.0, data[v][2] - y) if math.isfinite(data[v][2]) else 0.0
                    for v, y in zip(seg, ys)]]
        if len(seg) == 1 and not style.get("marker"):
            # A lone value of a line without markers (a category, "off"): a short dash.
            half = 0.12 * axis.step
            ax.plot([xs[0] - half, xs[0] + half], ys * 2, label=label,
                    **{k: v for k, v in style.items() if k not in ("marker", "ms")})
        else:
            ax.errorbar(xs, ys, yerr=err, capsize=1.5, elinewidth=0.6, label=label, **style)
        label = None
    return [n[0] for n in data.values()] + [n[2] for n in data.values() if math.isfinite(n[2])]


def _dodge(axis, i, n):
    """A scheme's small x offset, so that error bars at one value do not overlap."""
    width = 0.5 if axis.categorical else 0.05 * axis.step
    return 0.0 if n < 2 else (i - (n - 1) / 2) * width / n


def _panels(folder, x, panel, fixed):
    """[(panel title, {x value: point})] of one sweep figure."""
    out = []
    for pv in (folder.values[panel] if panel else [None]):
        points = {}
        for v in folder.values[x]:
            at = dict(fixed, **{x: v})
            if panel:
                at[panel] = pv
            points[v] = tuple(at[k] for k in folder.keys)
        out.append((f"{panel} = {pv}" if panel else "", points))
    return out


def _scheme_layers(ax, folder, axis, points, layers, schemes=None):
    """Every scheme's (or `schemes`') series of `layers` [(value fn, line style,
    bars, markers)] at `points`."""
    drawn = []
    n = len(folder.schemes)
    for i, s in enumerate(folder.schemes):
        if schemes is not None and s not in schemes:
            continue
        values = [v for v in axis.values if folder.row(s, points[v]) is not None]
        for fn, ls, bars, markers in layers:
            nums = [fn(folder, folder.row(s, points[v])) for v in values]
            st = scheme_style(s)
            if not markers:
                st["marker"] = ""
            drawn += _series(ax, axis, values, nums, _dodge(axis, i, n), ls=ls, bars=bars, **st)
    return drawn


# --- the sweep figures ----------------------------------------------------------------------

def sweep_layouts(folder):
    """[(x key, panel key or None, {other key: value})]: every key with two or
    more values on the x axis in turn; the next such key as panels; one figure
    per combination of the rest."""
    varied = [k for k in folder.keys if len(folder.values[k]) > 1]
    out = []
    for x in varied:
        others = [k for k in folder.keys if k != x]
        panel = next((k for k in others if k in varied), None)
        rest = [k for k in others if k != panel]
        for combo in itertools.product(*(folder.values[k] for k in rest)):
            out.append((x, panel, dict(zip(rest, combo))))
    return out


def _sweep_name(kind, x, panel, varied):
    """rmse_vs_X[_by_PANEL][_KEY-VALUE...] (only the keys that take two or more values)."""
    name = f"{kind}_vs_{x}" + (f"_by_{panel}" if panel else "")
    return safe_name(name + "".join(f"_{k}-{v}" for k, v in varied.items()))


def _draw_sweep(folder, layout, kind, rows, extra, caption, out_dir):
    """One sweep figure: rows [(draw(ax, axis, points) -> y drawn, y label, log ok)]."""
    x, panel, fixed = layout
    axis = Axis(x, folder.values[x])
    panels = _panels(folder, x, panel, fixed)
    handles = _scheme_handles(folder.schemes) + extra
    fig, axes, legend_ax, ncol = _layout(len(panels), len(rows), len(handles))
    for m, (draw, ylabel, log) in enumerate(rows):
        drawn = []
        for p, (title, points) in enumerate(panels):
            ax = axes[m][p]
            drawn += draw(ax, axis, points)
            axis.decorate(ax, key_label(x) if m == len(rows) - 1 else "")
            ax.set_title(title)
            ax.grid(True, which="both", alpha=0.3)
        for p in range(0, len(panels), 3):
            axes[m][p].set_ylabel(ylabel)
        if log:
            _log_if_wide(axes[m], drawn)
    _legend(legend_ax, handles, ncol)
    varied = {k: v for k, v in fixed.items() if len(folder.values[k]) > 1}
    name = _sweep_name(kind, x, panel, varied)
    if varied:
        caption += "; " + ", ".join(f"{k} = {v}" for k, v in varied.items())
    figstyle.save(fig, name, folder.run_meta(), out_dir, title=caption, creator=CREATOR, quiet=True)
    return Figure(name, kind, caption, x, axis.labels(), [t for t, _ in panels])


def _style_handle(ls, label, marker="", color="k"):
    return Line2D([], [], color=color, ls=ls, marker=marker, ms=3, lw=1.0, label=label)


def rmse_figure(folder, layout, out_dir):
    layers = [(_rmse, "-", True, True), (_sqrt_of("pcrb_known_start_pos_m2"), "--", False, False),
              (_sqrt_of("crb_true_m2"), ":", False, False)]
    draw = lambda ax, axis, pts: _scheme_layers(ax, folder, axis, pts, layers)  # noqa: E731
    extra = [_style_handle("-", "RMSE, 95 % interval", "o"),
             _style_handle("--", "$\\sqrt{\\mathrm{PCRB}}$ (known start)"),
             _style_handle(":", "$\\sqrt{\\mathrm{mean\\ CRB}(u)}$")]
    caption = (f"Position RMSE with its 95 % interval against {layout[0]}, beside √PCRB (known "
               "start) and √(mean CRB at the true u); slots 2..N")
    return _draw_sweep(folder, layout, "rmse", [(draw, "position error [m]", True)], extra,
                       caption, out_dir)


def outage_figure(folder, layout, out_dir):
    rows = []
    if any(math.isfinite(folder.num(r, "outage")) for r in folder.rows):
        outage = [(_with_se("outage", "outage_se", 100.0), "-", True, True)]
        rows.append((lambda ax, axis, pts: _scheme_layers(ax, folder, axis, pts, outage),
                     "outage P($\\gamma<\\gamma_c$) [%]", False))
    infeasible = [(_infeasible_pct, "-", False, True)]
    rows.append((lambda ax, axis, pts: _scheme_layers(ax, folder, axis, pts, infeasible),
                 "infeasible slots [% of slots 2..N]", False))
    caption = (f"Outage P(γ < γc) ± 1.96 s.e. (where γc is on) and the share of infeasible "
               f"slots against {layout[0]}; slots 2..N")
    return _draw_sweep(folder, layout, "outage", rows, [], caption, out_dir)


def _band_bars(ax, folder, axis, points):
    """The chi-square 95 % band of the mean NEES at each x (the same for every
    scheme of a point: it depends on the trials and N only)."""
    width = 0.6 if axis.categorical else 0.5 * axis.step
    drawn = []
    for v in axis.values:
        rows = [folder.row(s, points[v]) for s in folder.schemes]
        rows = [r for r in rows if r is not None]
        if not rows:
            continue
        lo, hi = folder.num(rows[0], "nees_lo"), folder.num(rows[0], "nees_hi")
        if math.isfinite(lo) and math.isfinite(hi):
            ax.bar(axis.x[v], hi - lo, bottom=lo, width=width, color="0.5", alpha=0.35, lw=0)
            drawn += [lo, hi]
    return drawn


def anees_figure(folder, layout, out_dir):
    layers = [(_with_se("nees_mean", "nees_se"), "-", True, True)]

    def draw(ax, axis, pts):
        ax.axhline(STATE_DIM, color="0.3", lw=0.6)
        return _band_bars(ax, folder, axis, pts) + _scheme_layers(ax, folder, axis, pts, layers)
    extra = [Patch(color="0.5", alpha=0.35, lw=0, label="95 % $\\chi^2$ band (slots independent)"),
             _style_handle("-", "ANEES ± 1.96 s.e. (by trial)", "o"),
             _style_handle("-", f"{STATE_DIM} (consistent)", color="0.3")]
    caption = (f"ANEES (mean NEES over slots 2..N) against {layout[0]} with both intervals: the "
               "χ² 95 % band of a consistent filter, as if the trials × (N − 1) NEES values were "
               "independent (grey), and ± 1.96 standard errors clustered by trial (bars)")
    return _draw_sweep(folder, layout, "anees", [(draw, "ANEES", True)], extra, caption, out_dir)


def _target_p(folder, point):
    """The confidence p of a point: its swept confidence_p, else the campaign's."""
    at = dict(zip(folder.keys, point))
    scenario = folder.meta["campaign"].get("scenario") or {}
    return to_float(at.get("confidence_p", scenario.get("confidence_p", math.nan)))


def _calibration_numbers(folder, point):
    """(coverage, lo, hi) of the point's own psi calibration (psi = "calibrate"),
    or of the one on the base scenario (psi = "calibrate_once"), +- 1.96 s.e."""
    cal = folder.point_meta(point).get("calibration") or folder.meta.get("calibration") or {}
    c, se = to_float(cal.get("coverage")), to_float(cal.get("coverage_se"))
    return c, c - Z95 * se, c + Z95 * se


def coverage_figure(folder, layout, out_dir):
    # Not the schemes whose eps is 0 (non_robust): their coverage is 0 by definition.
    covered = [s for s in folder.schemes
               if any(folder.num(folder.row(s, p), "coverage") > 0 for p in folder.points)]
    layers = [(_with_se("coverage", "coverage_se"), "-", True, True)]

    def draw(ax, axis, pts):
        values = list(axis.values)
        drawn = _series(ax, axis, values, [(_target_p(folder, pts[v]), math.nan, math.nan)
                                           for v in values], color="k", ls=":", marker="")
        drawn += _series(ax, axis, values, [_calibration_numbers(folder, pts[v]) for v in values],
                         color="k", ls="", marker="s", ms=3, mfc="none")
        return drawn + _scheme_layers(ax, folder, axis, pts, layers, covered)
    extra = [_style_handle(":", "target $p$"),
             _style_handle("", "calibration run ± 1.96 s.e.", "s")]
    caption = (f"Coverage P(|Δh| ≤ ε) ± 1.96 s.e. against {layout[0]} (slots 2..N), the target p "
               "and each point's own ψ calibration (its trials, ± 1.96 s.e.)")
    return _draw_sweep(folder, layout, "coverage", [(draw, "P($|\\Delta h| \\leq \\epsilon$)",
                                                    False)], extra, caption, out_dir)


# --- the per-slot figures -------------------------------------------------------------------

def _slot_panel(ax, folder, scheme, point):
    """RMSE (95 % band), sqrt(PCRB) and sqrt(mean CRB) of one scheme per slot, slots 2..N."""
    rows = [r for r in folder.slot_rows(scheme, point) if int(r["slot"]) >= 2]
    n = [int(r["slot"]) for r in rows]
    color = figstyle.scheme_color(scheme)
    rmse = [_rmse(folder, r) for r in rows]
    pcrb = [_sqrt_of("pcrb_known_start_pos_m2")(folder, r)[0] for r in rows]
    crb = [_sqrt_of("crb_true_m2")(folder, r)[0] for r in rows]
    ax.fill_between(n, [max(lo, 0.0) if math.isfinite(lo) else y for y, lo, _ in rmse],
                    [hi for _, _, hi in rmse], color=color, alpha=0.2, lw=0)
    ax.plot(n, [y for y, _, _ in rmse], color=color, ls="-", marker=".", ms=2.5)
    ax.plot(n, pcrb, color=color, ls="--")
    ax.plot(n, crb, color=color, ls=":")
    ax.set_title(scheme)
    ax.set_xlabel("slot $n$")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.grid(True, which="both", alpha=0.3)
    return [y for y, _, _ in rmse] + pcrb + crb


def slots_figure(folder, index, point, out_dir):
    """Per slot, one panel per scheme, at one sweep point (or the only point)."""
    schemes = [s for s in folder.schemes if folder.slot_rows(s, point)]
    extra = [_style_handle("-", "RMSE", "."), Patch(color="0.5", alpha=0.3, lw=0,
                                                      label="RMSE 95 % interval"),
             _style_handle("--", "$\\sqrt{\\mathrm{PCRB}}$ (known start)"),
             _style_handle(":", "$\\sqrt{\\mathrm{mean\\ CRB}(u)}$")]
    # y not shared: the schemes' errors can differ by decades.
    fig, axes, legend_ax, ncol = _layout(len(schemes), 1, len(extra), sharey=False)
    for ax, s in zip(axes[0], schemes):
        _log_if_wide([ax], _slot_panel(ax, folder, s, point))
    for p in range(0, len(schemes), 3):
        axes[0][p].set_ylabel("position error [m]")
    _legend(legend_ax, extra, ncol)
    at = folder.point_label(point)
    caption = ("Per slot: position RMSE (95 % band), √PCRB (known start) and √(mean CRB at the "
               "true u), per scheme in its colour" + (f"; {at}" if at else ""))
    name = f"slots_p{index + 1:02d}"
    figstyle.save(fig, name, folder.run_meta(), out_dir, title=caption, creator=CREATOR, quiet=True)
    return Figure(name, "slots", caption, None, [str(n) for n in folder.slots if n >= 2],
                  schemes, point)


def draw_all(folder, out_dir):
    """Every figure the folder's contents call for; [Figure] in page order: by
    kind (RMSE, outage, ANEES, coverage where psi was calibrated), then per slot."""
    kinds = [rmse_figure, outage_figure, anees_figure]
    if folder.calibrated():
        kinds.append(coverage_figure)
    figures = [draw(folder, layout, out_dir) for draw in kinds for layout in sweep_layouts(folder)]
    for i, point in enumerate(folder.points):
        figures.append(slots_figure(folder, i, point, out_dir))
    return figures
