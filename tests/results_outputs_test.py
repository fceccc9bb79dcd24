#!/usr/bin/env python3
"""Checks the paper-ready outputs under results/ against the data they came
from, compiling nothing (Python standard library only):

- every results/tables/NAME.tex against NAME.csv: the booktabs rules in order
  (\\toprule, header, \\midrule, rows, \\bottomrule; no \\hline), one header
  cell per column with the unit its CSV key names (_m -> [m], _m2 -> [m$^2$],
  _db -> [dB], ...), and every CSV row and number present, rounded to the
  significant digits the .tex's '% columns:' line states: a printed number x
  of a value v with d digits has at most d significant digits and
  |x - v| <= 0.5 * 10^(floor(log10 |v|) - d + 1) (half a unit in the last
  printed place; nothing else, so a changed digit fails);
- the per-scheme table CSVs against the campaign's summary.csv (same strings);
- every table tables.md links to exists as .tex and .csv;
- every results/figures/NAME.png has NAME.pdf: 3.5 in or 7.16 in wide, fonts
  embedded as TrueType (no Type 3 or Type 1), the commit, seed and trial count
  of its campaign's meta.json in the PDF's document information.
The checker itself is tested on altered copies (a digit, a rule, a unit).

    python3 tests/results_outputs_test.py [-v]     (from the repository root)
"""

import csv
import glob
import json
import math
import os
import re
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RESULTS = os.path.join(ROOT, "results")
TABLES = os.path.join(RESULTS, "tables")
FIGURES = os.path.join(RESULTS, "figures")

# CSV key suffix -> the unit its header must show.
UNITS = [("_m2", "[m$^2$]"), ("_mps", "[m/s]"), ("_dbm", "[dBm]"), ("_db", "[dB]"),
         ("_m", "[m]"), ("_s", "[s]")]


class TableError(AssertionError):
    pass


def unit_of(key):
    for suffix, unit in UNITS:
        if key.endswith(suffix):
            return unit
    return None


def parse_number(token):
    """A printed number: 0.0458, -3, $2.061\\times10^{4}$, $\\infty$, -- (NaN).
    Returns (value, significant digits or None)."""
    t = token.strip()
    if t == "--":
        return math.nan, None
    if t in ("$\\infty$", "$-\\infty$"):
        return (math.inf if t[1] != "-" else -math.inf), None
    m = re.fullmatch(r"\$(-?[0-9.]+)\\times10\^\{(-?[0-9]+)\}\$", t)
    mant, exp = (m.group(1), int(m.group(2))) if m else (t, 0)
    if not re.fullmatch(r"-?[0-9]+(\.[0-9]+)?", mant):
        raise TableError(f"not a number: {token!r}")
    digits = mant.lstrip("-").replace(".", "").lstrip("0")
    return float(mant) * 10.0 ** exp, max(1, len(digits))


def check_rounded(token, value, digits, where):
    x, sig = parse_number(token)
    if math.isnan(value) or math.isinf(value):
        if not (x == value or (math.isnan(x) and math.isnan(value))):
            raise TableError(f"{where}: {token!r} for {value!r}")
        return
    if sig is None or sig > digits:
        raise TableError(f"{where}: {token!r} has more than {digits} significant digits")
    if value == 0.0:
        ok = x == 0.0
    else:
        half_ulp = 0.5 * 10.0 ** (math.floor(math.log10(abs(value))) - digits + 1)
        ok = abs(x - value) <= half_ulp * (1 + 1e-9)
    if not ok:
        raise TableError(f"{where}: {token!r} is not {value!r} to {digits} digits")


def split_row(line):
    if not line.endswith("\\\\"):
        raise TableError(f"row does not end with \\\\: {line!r}")
    return [c.strip() for c in line[:-2].split(" & ")]


def parse_tex(text):
    """(columns [(keys, rounding)], header cells, body rows of cells)."""
    spec = [ln for ln in text.splitlines() if ln.startswith("% columns: ")]
    if len(spec) != 1:
        raise TableError("no single '% columns:' line")
    columns = []
    for part in spec[0][len("% columns: "):].split(" | "):
        keys, rounding = part.rsplit("=", 1)
        columns.append((keys.split(","), rounding))
    lines = [ln.strip() for ln in text.splitlines() if ln.strip() and not ln.startswith("%")]
    if "\\hline" in text:
        raise TableError("\\hline in a booktabs table")
    rules = [i for i, ln in enumerate(lines) if ln in ("\\toprule", "\\midrule", "\\bottomrule")]
    names = [lines[i] for i in rules]
    if names != ["\\toprule", "\\midrule", "\\bottomrule"]:
        raise TableError(f"booktabs rules {names}: want \\toprule, \\midrule, \\bottomrule")
    top, mid, bottom = rules
    if not lines[0].startswith("\\begin{tabular}") or lines[-1] != "\\end{tabular}" \
            or top != 1 or mid != 3 or bottom != len(lines) - 2:
        raise TableError("want \\begin{tabular}, \\toprule, header, \\midrule, rows, "
                         "\\bottomrule, \\end{tabular}")
    return columns, split_row(lines[2]), [split_row(ln) for ln in lines[mid + 1:bottom]]


def check_cell(cell, keys, rounding, row, where):
    vals = [row[k] for k in keys]
    if rounding == "text":
        if cell.replace("\\_", "_") != vals[0]:
            raise TableError(f"{where}: {cell!r} is not {vals[0]!r}")
    elif rounding == "int":
        if cell != str(int(vals[0])):
            raise TableError(f"{where}: {cell!r} is not {vals[0]!r}")
    elif "pm" in rounding:
        d, d_hw = (int(x) for x in rounding.split("pm"))
        parts = cell.split(" $\\pm$ ")
        if len(parts) != 2:
            raise TableError(f"{where}: {cell!r} is not 'value $\\pm$ half-width'")
        check_rounded(parts[0], float(vals[0]), d, where)
        check_rounded(parts[1], float(vals[1]), d_hw, where)
    elif len(keys) == 2:
        m = re.fullmatch(r"\[(.*), (.*)\]", cell)
        if not m:
            raise TableError(f"{where}: {cell!r} is not an interval [lo, hi]")
        for token, v in zip(m.groups(), vals):
            check_rounded(token, float(v), int(rounding), where)
    else:
        check_rounded(cell, float(vals[0]), int(rounding), where)


def check_table(tex_text, csv_rows, name="table"):
    """Raises TableError where the .tex disagrees with its CSV rows."""
    columns, header, body = parse_tex(tex_text)
    if len(header) != len(columns):
        raise TableError(f"{name}: {len(header)} header cells, {len(columns)} columns")
    for cell, (keys, _) in zip(header, columns):
        for unit in {unit_of(k) for k in keys} - {None}:
            if unit not in cell:
                raise TableError(f"{name}: header {cell!r} lacks the unit {unit} of {keys}")
    if len(body) != len(csv_rows):
        raise TableError(f"{name}: {len(body)} rows, the CSV has {len(csv_rows)}")
    for i, (cells, row) in enumerate(zip(body, csv_rows)):
        if len(cells) != len(columns):
            raise TableError(f"{name} row {i + 1}: {len(cells)} cells, {len(columns)} columns")
        for j, (cell, (keys, rounding)) in enumerate(zip(cells, columns)):
            check_cell(cell, keys, rounding, row, f"{name} row {i + 1} column {j + 1} ({keys})")


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def read(path):
    with open(path) as f:
        return f.read()


def tex_files():
    return sorted(glob.glob(os.path.join(TABLES, "*.tex")))


class TablesTest(unittest.TestCase):
    def test_there_are_tables(self):
        self.assertGreaterEqual(len(tex_files()), 5, "run results/plot.py (scripts/run.sh)")

    def test_every_tex_matches_its_csv(self):
        for tex in tex_files():
            with self.subTest(tex=os.path.basename(tex)):
                text = read(tex)
                m = re.search(r"^% From (\S+\.csv) ", text, re.M)
                self.assertIsNotNone(m, "no '% From NAME.csv' line")
                self.assertEqual(m.group(1), os.path.basename(tex)[:-4] + ".csv")
                check_table(text, read_csv(os.path.join(TABLES, m.group(1))), tex)

    def test_every_table_of_tables_md_has_tex_and_csv(self):
        md = read(os.path.join(RESULTS, "tables.md"))
        tables = md.count("\n| scheme |")
        links = re.findall(r"\(LaTeX: \[tables/(\S+)\.tex\]", md)
        self.assertEqual(len(links), tables, "a table of tables.md without its .tex")
        for name in links:
            for ext in (".tex", ".csv"):
                self.assertTrue(os.path.exists(os.path.join(TABLES, name + ext)), name + ext)

    def test_scheme_tables_are_the_campaign_summary(self):
        summary = read_csv(os.path.join(RESULTS, "paper", "summary.csv"))
        for path in glob.glob(os.path.join(TABLES, "schemes_gamma*.csv")):
            gamma = os.path.basename(path)[len("schemes_gamma"):-4]
            rows = read_csv(path)
            self.assertTrue(rows)
            for r in rows:
                s = [x for x in summary if x["snr_threshold_db"] == gamma and x["slot"] == "all"
                     and (x["scheme"] if x["scheme"] != "semi_dynamic"
                          else "semi_dynamic_" + x["fixed"]) == r["scheme"]]
                self.assertEqual(len(s), 1, (path, r["scheme"]))
                for k in r:
                    if k in s[0]:
                        self.assertEqual(r[k], s[0][k], (path, r["scheme"], k))
                self.assertAlmostEqual(float(r["sqrt_pcrb_m"]) ** 2,
                                       float(s[0]["pcrb_known_start_pos_m2"]), delta=1e-12 *
                                       float(s[0]["pcrb_known_start_pos_m2"]))


class CheckerTest(unittest.TestCase):
    """The checker fails on what it must catch (a test that cannot fail is a defect)."""

    def setUp(self):
        path = os.path.join(TABLES, "schemes_gamma35.tex")
        if not os.path.exists(path):
            self.skipTest("no schemes_gamma35.tex: run results/plot.py")
        self.text = read(path)
        self.rows = read_csv(os.path.join(TABLES, "schemes_gamma35.csv"))
        check_table(self.text, self.rows)  # the original passes

    def altered(self, old, new):
        self.assertIn(old, self.text)
        return self.text.replace(old, new, 1)

    def test_changed_digit_fails(self):
        cells = split_row([ln for ln in self.text.splitlines() if ln.startswith("maneuverable")][0])
        token = cells[1]                         # the RMSE, e.g. 0.2268
        bumped = token[:-1] + str((int(token[-1]) + 1) % 10)
        text = self.text.replace("maneuverable & " + token, "maneuverable & " + bumped, 1)
        with self.assertRaises(TableError):
            check_table(text, self.rows)

    def test_changed_csv_value_fails(self):
        rows = [dict(r) for r in self.rows]
        rows[3]["nees_mean"] = repr(float(rows[3]["nees_mean"]) * 1.001)
        with self.assertRaises(TableError):
            check_table(self.text, rows)

    def test_extra_digit_fails(self):
        row = [r for r in self.rows if r["scheme"] == "maneuverable"][0]
        four = f"{float(row['rmse_pos_m']):.4g}"
        five = f"{float(row['rmse_pos_m']):.5g}"
        with self.assertRaises(TableError):
            check_table(self.altered("maneuverable & " + four, "maneuverable & " + five),
                        self.rows)

    def test_missing_rule_unit_or_row_fails(self):
        for old, new in [("\\midrule\n", ""), ("\\bottomrule", "\\hline"),
                         ("RMSE [m] &", "RMSE &"), ("CRB$(u)$ [m$^2$]", "CRB$(u)$ [m]")]:
            with self.subTest(old=old), self.assertRaises(TableError):
                check_table(self.altered(old, new), self.rows)
        with self.assertRaises(TableError):
            check_table(self.text, self.rows[:-1])

    def test_number_forms(self):
        self.assertEqual(parse_number("$2.061\\times10^{4}$"), (20610.0, 4))
        self.assertEqual(parse_number("0.04564"), (0.04564, 4))
        self.assertTrue(math.isinf(parse_number("$\\infty$")[0]))
        check_rounded("9.9", 9.94999, 2, "x")
        with self.assertRaises(TableError):
            check_rounded("9.9", 9.95001, 2, "x")  # rounds to 10


def pdf_info(data, key):
    m = re.search(rb"/" + key.encode() + rb" \(([^)]*)\)", data)
    return m.group(1).decode() if m else None


def campaign_meta(name):
    """meta.json under results/ of the campaign called NAME."""
    for path in sorted(glob.glob(os.path.join(RESULTS, "**", "meta.json"), recursive=True)):
        with open(path) as f:
            m = json.load(f)
        if m.get("campaign", {}).get("name") == name:
            return m
    return None


class FiguresTest(unittest.TestCase):
    def test_every_png_has_a_vector_pdf(self):
        pngs = sorted(glob.glob(os.path.join(FIGURES, "*.png")))
        self.assertGreaterEqual(len(pngs), 8, "run results/plot.py (scripts/run.sh)")
        for png in pngs:
            with self.subTest(figure=os.path.basename(png)):
                self.assertTrue(os.path.exists(png[:-4] + ".pdf"))

    def test_pdf_size_fonts_and_metadata(self):
        for pdf in sorted(glob.glob(os.path.join(FIGURES, "*.pdf"))):
            with self.subTest(figure=os.path.basename(pdf)):
                with open(pdf, "rb") as f:
                    data = f.read()
                box = re.search(rb"/MediaBox \[ *0 +0 +([0-9.]+) +([0-9.]+) *\]", data)
                self.assertIsNotNone(box)
                width_in = float(box.group(1)) / 72.0
                self.assertTrue(min(abs(width_in - 3.5), abs(width_in - 7.16)) < 1e-3,
                                f"width {width_in} in")
                self.assertNotIn(b"/Subtype /Type3", data, "Type 3 (bitmap) fonts")
                self.assertNotIn(b"/Subtype /Type1", data, "Type 1 font, maybe not embedded")
                descriptors = data.count(b"/Type /FontDescriptor")
                self.assertGreater(descriptors, 0)
                self.assertEqual(data.count(b"/FontFile2"), descriptors, "a font not embedded")
                name = pdf_info(data, "BisacCampaign")
                meta = campaign_meta(name)
                self.assertIsNotNone(meta, f"no results/**/meta.json of campaign {name!r}")
                self.assertEqual(pdf_info(data, "BisacCommit"), meta["git_commit"])
                self.assertEqual(pdf_info(data, "BisacSeed"), str(meta["seed"]))
                self.assertEqual(pdf_info(data, "BisacTrials"), str(meta["trials"]))
                self.assertIn(meta["git_commit"], pdf_info(data, "Subject"))


if __name__ == "__main__":
    unittest.main()
