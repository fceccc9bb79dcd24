"""index.html of a report: one self-contained page (standard library only, no
JavaScript framework, nothing from the network): the run (campaign file, seed,
trials, commit, build), psi per point, the summary table (a row per scheme and
sweep point, units in the headers) and every figure, its PNG embedded as a
data: URI so that the one file can be mailed.

Every number is printed at DIGITS significant digits (the page says so) from
summary.csv's text; a cell names its source in data-col (and data-op for a
derived value: sqrt, hw95 = 1.96 x, share = / (trials (N - 1))), so a reader
or a test can recompute it. A short inline script marks, once the page has
loaded, how many images failed to decode (body data-images-failed) and each
image's naturalWidth.
"""

import base64
import html
import math
import os

from .folder import to_float

DIGITS = 4
Z95 = 1.959964
NAN_TEXT = "–"

CSS = """
body { font-family: "STIX Two Text", "Times New Roman", serif; margin: 2em auto; max-width: 80em;
       padding: 0 1em; color: #111; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; margin-top: 2em; }
table { border-collapse: collapse; margin: 0.5em 0 1em; font-size: 0.85em; }
th, td { border-bottom: 1px solid #ccc; padding: 0.2em 0.5em; text-align: right; }
th { border-bottom: 2px solid #444; vertical-align: bottom; }
td.text, th.text { text-align: left; }
table.run th { text-align: left; border-bottom: 1px solid #ccc; font-weight: normal; color: #444; }
table.run td { text-align: left; }
figure { margin: 1.5em 0; } figure img { max-width: 100%; height: auto; border: 1px solid #eee; }
figcaption { font-size: 0.9em; color: #333; max-width: 60em; }
div.wide { overflow-x: auto; } td { white-space: nowrap; }
.note { color: #444; font-size: 0.9em; max-width: 60em; }
"""

IMAGE_CHECK = """
(function () {
  function mark() {
    var imgs = document.images, failed = 0;
    for (var i = 0; i < imgs.length; i++) {
      var ok = imgs[i].complete && imgs[i].naturalWidth > 0;
      imgs[i].setAttribute("data-natural-width", String(imgs[i].naturalWidth));
      if (!ok) { failed++; imgs[i].setAttribute("data-failed", "1"); }
    }
    document.body.setAttribute("data-images", String(imgs.length));
    document.body.setAttribute("data-images-failed", String(failed));
  }
  if (document.readyState === "complete") { mark(); } else { window.addEventListener("load", mark); }
})();
"""


def number(value):
    """A value at the page's rounding: DIGITS significant digits, nan as NAN_TEXT."""
    x = to_float(value)
    return NAN_TEXT if math.isnan(x) else f"{x:.{DIGITS}g}"


def esc(text):
    return html.escape(str(text), quote=True)


def _attrs(**kw):
    return "".join(f' {k.rstrip("_").replace("_", "-")}="{esc(v)}"' for k, v in kw.items()
                   if v is not None)


def td(text, cls=None, **data):
    return f"<td{_attrs(class_=cls, **data)}>{esc(text)}</td>"


def table(tid, headers, rows, caption=None, **data):
    """An HTML table: headers [(text, css class)], rows of ready <td> strings."""
    head = "".join(f"<th{_attrs(class_=c)}>{esc(h)}</th>" for h, c in headers or [])
    head = f"<thead><tr>{head}</tr></thead>" if head else ""
    body = "\n".join(f"<tr>{''.join(r)}</tr>" for r in rows)
    cap = f"<caption class=\"note\">{esc(caption)}</caption>" if caption else ""
    return (f"<table id=\"{esc(tid)}\"{_attrs(**data)}>{cap}{head}"
            f"<tbody>\n{body}\n</tbody></table>")


# --- the summary table ----------------------------------------------------------------------

# (header with unit, summary.csv column(s), op, kind); op: None, "sqrt", "hw95", "share".
SUMMARY_COLUMNS = [
    ("trials", ("trials",), None, "int"),
    ("RMSE [m]", ("rmse_pos_m",), None, "num"),
    ("RMSE 95 % interval [m]", ("rmse_pos_lo_m", "rmse_pos_hi_m"), None, "interval"),
    ("√PCRB, known start [m]", ("pcrb_known_start_pos_m2",), "sqrt", "num"),
    ("mean CRB(u) [m²]", ("crb_true_m2",), None, "num"),
    ("mean CRB(û) [m²]", ("crb_pred_m2",), None, "num"),
    ("outage P(γ < γc) [1]", ("outage",), None, "num"),
    ("outage ± 1.96 s.e. [1]", ("outage_se",), "hw95", "num"),
    ("infeasible slots [count]", ("infeasible_slots",), None, "int"),
    ("infeasible share of slots 2..N [1]", ("infeasible_slots",), "share", "num"),
    ("ANEES [1]", ("nees_mean",), None, "num"),
    ("ANEES χ² 95 % band [1]", ("nees_lo", "nees_hi"), None, "interval"),
    ("ANEES ± 1.96 s.e., by trial [1]", ("nees_se",), "hw95", "num"),
    ("coverage P(|Δh| ≤ ε) [1]", ("coverage",), None, "num"),
    ("coverage ± 1.96 s.e. [1]", ("coverage_se",), "hw95", "num"),
    ("mean SNR [dB]", ("snr_mean_db",), None, "num"),
    ("SNR 5th percentile [dB]", ("snr_p05_db",), None, "num"),
    ("SCA iterations per slot [1]", ("sca_iters_mean",), None, "num"),
    ("diverged trials [count]", ("diverged_trials",), None, "int"),
    ("ψ [|Δh| per unit |M|F]", ("psi_used",), None, "num"),
]


def derived(folder, row, column, op):
    """The value a cell shows before rounding: summary.csv's, or its sqrt,
    1.96 x (a 95 % half-width) or share of the trials x (N - 1) slots."""
    x = to_float(row[column])
    if op == "sqrt":
        return math.sqrt(x) if x >= 0 else math.nan
    if op == "hw95":
        return Z95 * x
    if op == "share":
        slots = to_float(row["trials"]) * max(folder.num_slots - 1, 1)
        return x / slots if slots > 0 else math.nan
    return x


def _cell(folder, row, columns, op, kind):
    col = ",".join(columns)
    if kind == "int":
        return td(row[columns[0]], data_col=col)
    if kind == "interval":
        lo, hi = (number(row[c]) for c in columns)
        return td(f"[{lo}, {hi}]", data_col=col)
    return td(number(derived(folder, row, columns[0], op)), data_col=col, data_op=op)


def summary_table(folder):
    headers = [("scheme", "text")] + [(k, "text") for k in folder.keys]
    headers += [(h, None) for h, _, _, _ in SUMMARY_COLUMNS]
    rows = []
    for point in folder.points:
        for s in folder.schemes:
            r = folder.row(s, point)
            if r is None:
                continue
            cells = [td(s, "text", data_col="scheme")]
            cells += [td(v, "text", data_col=k) for k, v in zip(folder.keys, point)]
            cells += [_cell(folder, r, c, op, kind) for _, c, op, kind in SUMMARY_COLUMNS]
            rows.append(cells)
    caption = (f"Slots 2..N (summary.csv's `all` rows), a row per sweep point and scheme. Numbers "
               f"to {DIGITS} significant digits, {NAN_TEXT} for nan (outage without γc, NEES "
               "where undefined); [1] marks a dimensionless value.")
    return table("summary", headers, rows, caption, data_digits=DIGITS)


# --- psi per point, the run -----------------------------------------------------------------

def _psi_source(folder, point):
    mode = folder.meta["campaign"].get("psi")
    if mode == "calibrate":
        return "calibrated at this point"
    if mode == "calibrate_once":
        return "calibrated once, on the base scenario"
    return "given"


def _calibration_cells(folder, point):
    cal = folder.point_meta(point).get("calibration") or folder.meta.get("calibration") or {}
    if not cal:
        return [td(NAN_TEXT, data_src="meta.json") for _ in range(4)]
    c, se = to_float(cal.get("coverage")), to_float(cal.get("coverage_se"))
    iters = cal.get("iterations")
    iters = len(iters) if isinstance(iters, list) else iters
    return [td(f"{number(c)} ± {number(Z95 * se)}", data_src="meta.json"),
            td(number(cal.get("p")), data_src="meta.json"),
            td(iters if iters is not None else NAN_TEXT, data_src="meta.json"),
            td({True: "yes", False: "NO"}.get(cal.get("converged"), NAN_TEXT), data_src="meta.json")]


def psi_table(folder):
    headers = [(k, "text") for k in folder.keys] or [("point", "text")]
    headers += [("ψ [|Δh| per unit |M|F]", None), ("ψ source", "text"),
                ("calibration coverage ± 1.96 s.e. [1]", None), ("target p [1]", None),
                ("iterations", None), ("converged", None)]
    rows = []
    for point in folder.points:
        first = next(folder.row(s, point) for s in folder.schemes if folder.row(s, point))
        cells = [td(v, "text", data_col=k) for k, v in zip(folder.keys, point)] or \
            [td("base scenario (no sweep)", "text")]
        cells += [td(number(first["psi_used"]), data_col="psi_used"),
                  td(_psi_source(folder, point), "text")] + _calibration_cells(folder, point)
        rows.append(cells)
    caption = ("ε = ψ |M[n|n−1]|F at every slot; the calibration's coverage is measured on its "
               "own trials (calibration_seed), the summary's on the campaign's.")
    return table("psi", headers, rows, caption, data_digits=DIGITS)


def _versions(meta):
    v = meta.get("versions") or {}
    text = ", ".join(f"{k} {v[k]}" for k in sorted(v))
    build = meta.get("build")
    if build:
        text = (f"{build}; " if not isinstance(build, dict) else
                ", ".join(f"{k} {build[k]}" for k in sorted(build)) + "; ") + text
    return text or NAN_TEXT


def run_table(folder):
    m, c = folder.meta, folder.meta["campaign"]
    sweep = "; ".join(f"{k}: {', '.join(folder.values[k])}" for k in folder.keys) or "none"
    fv = folder.format_version
    items = [("campaign", c.get("name")), ("campaign file", c.get("source")),
             ("folder", os.path.abspath(folder.path)), ("schemes", ", ".join(folder.schemes)),
             ("sweep", sweep), ("trials per point", m.get("trials")), ("seed", m.get("seed")),
             ("ψ", c.get("psi")), ("slots N", folder.num_slots), ("threads", m.get("threads")),
             ("commit", m.get("git_commit")), ("build", _versions(m)),
             ("wall time [s]", number(m.get("wall_time_s"))),
             ("format", f"format_version {fv}" if fv is not None else
              "format 1 (meta.json predates format_version)")]
    rows = [[f"<th>{esc(k)}</th>", td(NAN_TEXT if v is None else v, data_run=k)] for k, v in items]
    return table("run", None, rows, None, class_="run")


# --- figures and the page -------------------------------------------------------------------

def figure_html(fig, out_dir):
    """A figure with its PNG embedded (data: URI) and a link to the PDF beside the page."""
    with open(os.path.join(out_dir, fig.name + ".png"), "rb") as f:
        data = base64.b64encode(f.read()).decode("ascii")
    return (f"<figure id=\"fig-{esc(fig.name)}\" data-kind=\"{esc(fig.kind)}\">"
            f"<img src=\"data:image/png;base64,{data}\" alt=\"{esc(fig.caption)}\">"
            f"<figcaption><b>{esc(fig.name)}</b>: {esc(fig.caption)} "
            f"(<a href=\"{esc(fig.name)}.pdf\">PDF</a>)</figcaption></figure>")


SECTIONS = [("rmse", "Position RMSE against the sweep"),
            ("outage", "Outage and infeasible slots against the sweep"),
            ("anees", "Filter consistency (ANEES) against the sweep"),
            ("coverage", "Coverage of the channel-error bound (ψ calibrated)"),
            ("slots", "Per slot, at each sweep point")]


def figures_html(figures, out_dir):
    parts = []
    for kind, title in SECTIONS:
        mine = [f for f in figures if f.kind == kind]
        if mine:
            parts.append(f"<h2 id=\"{kind}\">{esc(title)}</h2>")
            parts += [figure_html(f, out_dir) for f in mine]
    return "\n".join(parts)


def notes(folder):
    """What the page cannot show from this folder, said."""
    out = []
    if not folder.keys:
        out.append("No sweep: the per-slot figures only.")
    if not folder.calibrated():
        out.append("ψ was given, not calibrated: no coverage figure (the table has the coverage).")
    files = {"trajectories.csv": "trial 0's trajectories",
             "timing.csv": "solver wall times, which differ from run to run",
             "trials.csv": "one row per trial"}
    held = [f"{n} ({what})" for n, what in files.items()
            if os.path.isfile(os.path.join(folder.path, n))]
    if held:
        out.append("Not drawn, beside summary.csv in the folder: " + "; ".join(held) + ".")
    return "".join(f"<p class=\"note\">{esc(n)}</p>" for n in out)


def render(folder, figures, out_dir):
    """index.html's text."""
    name = folder.meta["campaign"].get("name", "")
    return "\n".join([
        "<!DOCTYPE html>", "<html lang=\"en\">", "<head>", "<meta charset=\"utf-8\">",
        f"<title>bisac report: {esc(name)}</title>", f"<style>{CSS}</style>", "</head>",
        "<body data-images-failed=\"unknown\">",
        f"<h1>bisac report: {esc(name)}</h1>", run_table(folder), notes(folder),
        "<h2 id=\"psi-per-point\">ψ per point</h2>", psi_table(folder),
        "<h2 id=\"summary-table\">Summary per scheme and point</h2>",
        f"<div class=\"wide\">{summary_table(folder)}</div>",
        figures_html(figures, out_dir),
        f"<p class=\"note\">Written by bisac report from {esc(os.path.abspath(folder.path))}: "
        "summary.csv and meta.json; every figure is also a PDF beside this page.</p>",
        f"<script>{IMAGE_CHECK}</script>", "</body>", "</html>", ""])
