#!/usr/bin/env python3
"""`bisac report`'s index.html in a real browser: headless Chromium renders the page of a small
two-key campaign (`bisac run --report`; a numeric key with "off" and a text key, psi calibrated
at every point) and of a one-scheme campaign without a sweep (`bisac report DIR`), and from the
rendered DOM (--dump-dom) this checks that

- every table (run, psi, summary) and every figure of report/figures.json is there, one <img>
  per PNG written, embedded (data:image/png), and none failed to load: the page's inline script
  sets body data-images-failed and each image's data-natural-width once the page has loaded; a
  copy of the page with one image's bytes broken must be caught (the check can fail);
- every number of the summary and psi tables equals summary.csv's, recomputed here from the
  file at the rounding the table states (data-digits significant digits);
- the figures chosen are those the folder calls for (per sweep key, panels by the other key,
  "off" and text values as categories on the axis; no sweep: the per-slot figure only).

A screenshot of each page is kept in --work (a test artifact in the build tree). Chromium is
installed by the test command's set-up (scripts/setup.sh --tests): its absence fails the test.

    report_browser_test.py --bisac BUILD/montecarlo/bisac --work SCRATCH [--chromium PATH]
"""
import argparse
import csv
import html.parser
import json
import math
import os
import shutil
import subprocess
import sys

TWO_KEYS = """name = "two_keys"
trials = 8
seed = 11
psi = "calibrate"
calibration_trials = 8
schemes = ["maneuverable", "non_robust"]
[scenario]
num_slots = 5
[sweep]
snr_threshold_db = ["off", 40]
tracker = ["ekf", "iekf"]
"""
NO_SWEEP = """name = "no_sweep"
trials = 6
seed = 4
psi = 3e-7
schemes = ["semi_dynamic_f1"]
[scenario]
num_slots = 4
"""
Z95 = 1.959964
FAILURES = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        FAILURES.append(what)


class Dom(html.parser.HTMLParser):
    """The parts of a rendered page this test reads: body attributes, images, and per table
    its attributes and rows of (cell attributes, cell text)."""

    def __init__(self):
        super().__init__()
        self.body, self.images, self.tables, self.figures = {}, [], {}, []
        self._table, self._cell = None, None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "body":
            self.body = a
        elif tag == "img":
            self.images.append(a)
        elif tag == "figure":
            self.figures.append(a.get("id", ""))
        elif tag == "table":
            self._table = self.tables.setdefault(a.get("id"), {"attrs": a, "rows": []})
        elif tag == "tr" and self._table is not None:
            self._table["rows"].append([])
        elif tag == "td" and self._table is not None:
            self._cell = [a, ""]

    def handle_data(self, data):
        if self._cell is not None:
            self._cell[1] += data

    def handle_endtag(self, tag):
        if tag == "td" and self._cell is not None:
            self._table["rows"][-1].append((self._cell[0], self._cell[1]))
            self._cell = None
        elif tag == "tr" and self._table is not None and not self._table["rows"][-1]:
            self._table["rows"].pop()  # a header row: no <td>
        elif tag == "table":
            self._table = None


def chromium_command(args, *extra):
    cmd = [args.chromium, "--headless", "--disable-gpu", "--no-first-run", "--hide-scrollbars",
           f"--user-data-dir={os.path.join(args.work, 'chromium-profile')}",
           "--virtual-time-budget=10000"]
    if os.geteuid() == 0:
        cmd.append("--no-sandbox")  # Chromium refuses to run as root with its sandbox
    return cmd + list(extra)


def render(args, page):
    r = subprocess.run(chromium_command(args, "--dump-dom", "file://" + os.path.abspath(page)),
                       capture_output=True, text=True, timeout=300)
    if r.returncode != 0:
        raise SystemExit(f"chromium --dump-dom {page} exited {r.returncode}:\n{r.stderr[-2000:]}")
    dom = Dom()
    dom.feed(r.stdout)
    return dom


def screenshot(args, page, name):
    path = os.path.join(args.work, name)
    subprocess.run(chromium_command(args, "--window-size=1280,3000", f"--screenshot={path}",
                                    "file://" + os.path.abspath(page)),
                   capture_output=True, timeout=300)
    with open(path, "rb") as f:
        check(f.read(8) == b"\x89PNG\r\n\x1a\n", f"screenshot {path} is a PNG")


def summary_rows(folder):
    with open(os.path.join(folder, "summary.csv"), newline="") as f:
        return list(csv.DictReader(f))


def expected(row, cols, op, num_slots, digits):
    """A cell's text, recomputed from summary.csv's values (independently of the page's code)."""
    def fmt(x):
        return "–" if math.isnan(x) else f"{x:.{digits}g}"
    values = [float(row[c]) for c in cols.split(",")]
    if op == "sqrt":
        return fmt(math.sqrt(values[0]))
    if op == "hw95":
        return fmt(Z95 * values[0])
    if op == "share":
        return fmt(values[0] / (float(row["trials"]) * (num_slots - 1)))
    if len(values) == 2:
        return f"[{fmt(values[0])}, {fmt(values[1])}]"
    if cols in ("trials", "infeasible_slots", "diverged_trials"):
        return row[cols]
    return fmt(values[0])


def check_table_numbers(dom, tid, rows, keys, num_slots):
    """Every cell with a data-col of a summary.csv column equals the file's value."""
    table = dom.tables.get(tid)
    check(table is not None, f"table #{tid} is on the page")
    if table is None:
        return 0
    digits = int(table["attrs"].get("data-digits", "0"))
    check(digits > 0, f"table #{tid} states its rounding (data-digits = {digits})")
    by_key = {}
    for r in rows:
        if r["slot"] == "all":
            by_key.setdefault(tuple(r[k] for k in keys), []).append(r)
    checked = 0
    for cells in table["rows"]:
        named = {a.get("data-col"): text for a, text in cells if a.get("data-col")}
        point = tuple(named.get(k) for k in keys)
        candidates = [r for r in by_key.get(point, []) if r["scheme"] == named.get("scheme",
                                                                                  r["scheme"])]
        check(len(candidates) >= 1, f"#{tid}: row {point} {named.get('scheme', '')} is in summary.csv")
        if not candidates:
            continue
        for a, text in cells:
            col = a.get("data-col")
            if col and col != "scheme" and col not in keys:
                want = expected(candidates[0], col, a.get("data-op"), num_slots, digits)
                if text != want:
                    check(False, f"#{tid} {point} {col}: page {text!r}, summary.csv {want!r}")
                checked += 1
    return checked


def check_images(dom, report, names):
    pngs = sorted(n[:-4] for n in os.listdir(report) if n.endswith(".png"))
    check(sorted(names) == pngs, f"figures.json lists every PNG written ({len(pngs)})")
    check(all(os.path.isfile(os.path.join(report, n + ".pdf")) for n in names),
          "every figure has its PDF")
    check(dom.figures == ["fig-" + n for n in names], "the page shows every figure, in order")
    check(len(dom.images) == len(names), f"one <img> per figure ({len(dom.images)})")
    check(all(i.get("src", "").startswith("data:image/png;base64,") for i in dom.images),
          "every image is embedded (data:image/png;base64)")
    check(dom.body.get("data-images") == str(len(names)), "the page's script saw every image")
    check(dom.body.get("data-images-failed") == "0", "no image failed to load "
          f"(data-images-failed = {dom.body.get('data-images-failed')})")
    check(all(int(i.get("data-natural-width", "0")) > 0 for i in dom.images),
          "every image has naturalWidth > 0")


def check_page(args, folder, shot, n_rows):
    """Renders FOLDER/report/index.html and checks it; returns figures.json."""
    report = os.path.join(folder, "report")
    page = os.path.join(report, "index.html")
    dom = render(args, page)
    with open(os.path.join(report, "figures.json")) as f:
        manifest = json.load(f)
    with open(os.path.join(folder, "meta.json")) as f:
        meta = json.load(f)
    check_images(dom, report, [e["name"] for e in manifest["figures"]])
    for tid in ("run", "psi", "summary"):
        check(tid in dom.tables, f"table #{tid} is there")
    run = {a.get("data-run"): t for row in dom.tables["run"]["rows"] for a, t in row}
    check(run.get("seed") == str(meta["seed"]) and run.get("trials per point") == str(meta["trials"])
          and run.get("commit") == meta["git_commit"], "the run table's seed, trials and commit")
    keys = [s["key"] for s in meta["campaign"]["sweep"]]
    rows = summary_rows(folder)
    num_slots = meta["campaign"]["scenario"]["num_slots"]
    check(len(dom.tables["summary"]["rows"]) == n_rows, f"the summary has {n_rows} rows")
    n = check_table_numbers(dom, "summary", rows, keys, num_slots)
    check(n >= 20 * n_rows, f"{n} summary numbers equal summary.csv's")
    n = check_table_numbers(dom, "psi", rows, keys, num_slots)
    check(n == len(dom.tables["psi"]["rows"]) >= 1, f"{n} psi values equal summary.csv's psi_used")
    screenshot(args, page, shot)
    return manifest, page


def check_broken_image_is_caught(args, page):
    """The same page with one image's bytes broken: the check above must see it."""
    with open(page) as f:
        text = f.read()
    start = text.index("data:image/png;base64,") + len("data:image/png;base64,")
    broken = os.path.join(args.work, "broken_image.html")
    with open(broken, "w") as f:
        f.write(text[:start] + "AAAAAAAA" + text[start + 8:])
    dom = render(args, broken)
    check(dom.body.get("data-images-failed") == "1",
          "a broken image is caught (data-images-failed = "
          f"{dom.body.get('data-images-failed')} on the broken copy)")


def campaign(args, name, text, *extra):
    toml = os.path.join(args.work, name + ".toml")
    with open(toml, "w") as f:
        f.write(text)
    out = os.path.join(args.work, name)
    r = subprocess.run([args.bisac, "run", toml, "--out", out, "--quiet", *extra],
                       capture_output=True, text=True, timeout=900)
    if r.returncode != 0:
        raise SystemExit(f"bisac run {name} exited {r.returncode}:\n{r.stderr}")
    return out


def figure(manifest, name):
    return next((e for e in manifest["figures"] if e["name"] == name), {})


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bisac", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--chromium", default=shutil.which("chromium") or "/usr/bin/chromium")
    args = ap.parse_args()
    if not os.access(args.chromium, os.X_OK):
        print(f"FAIL chromium not found ({args.chromium}): the test command's set-up installs it "
              "(bash scripts/setup.sh --tests)")
        return 1
    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    two = campaign(args, "two_keys", TWO_KEYS, "--report")          # bisac run ... --report
    manifest, page = check_page(args, two, "two_keys_screenshot.png", 2 * 4)
    kinds = ["rmse", "outage", "anees", "coverage"]
    want = [f"{k}_vs_{x}" for k in kinds
            for x in ("snr_threshold_db_by_tracker", "tracker_by_snr_threshold_db")]
    want += [f"slots_p0{i}" for i in range(1, 5)]
    check([e["name"] for e in manifest["figures"]] == want, "the figures of two keys: "
          + ", ".join(e["name"] for e in manifest["figures"]))
    f = figure(manifest, "rmse_vs_snr_threshold_db_by_tracker")
    check(f.get("x_labels") == ["off", "40"] and f.get("panels") == ["tracker = ekf",
                                                                     "tracker = iekf"],
          f"gamma_c on x with 'off' its own category, a panel per tracker: {f}")
    f = figure(manifest, "anees_vs_tracker_by_snr_threshold_db")
    check(f.get("x_labels") == ["ekf", "iekf"], f"tracker values as categories: {f.get('x_labels')}")
    check_broken_image_is_caught(args, page)
    one = campaign(args, "no_sweep", NO_SWEEP)
    r = subprocess.run([args.bisac, "report", one], capture_output=True, text=True, timeout=900)
    check(r.returncode == 0, f"bisac report {one}: exit {r.returncode} {r.stderr.strip()}")
    manifest, _ = check_page(args, one, "no_sweep_screenshot.png", 1)
    check([e["name"] for e in manifest["figures"]] == ["slots_p01"],
          "no sweep: the per-slot figure only")
    print(f"{len(FAILURES)} failure(s); screenshots in {args.work}")
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
