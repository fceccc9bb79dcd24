"""One results table, written three ways from the same rows: Markdown (for
results/tables.md), CSV (full precision, results/tables/NAME.csv) and a LaTeX
booktabs tabular (results/tables/NAME.tex, rounded as its header comment
states), so the three never disagree.

    t = Table("schemes_gamma25", "Per scheme, γc = 25 dB", [
            Column("scheme", "scheme", ["scheme"], kind="text"),
            Column("RMSE pos [m]", "RMSE [m]", ["rmse_pos_m"]),
            Column("95 % CI [m]", "95\\,\\% CI [m]", ["rmse_pos_lo_m", "rmse_pos_hi_m"],
                   kind="interval")])
    t.add({"scheme": "static", "rmse_pos_m": "4.7089", ...})
    md_lines = t.markdown(); t.write(out_dir, note)

Cell kinds: "text" (escaped), "int", "value" (DIGITS significant digits),
"interval" ([lo, hi], two keys) and "pm" (value ± half-width, two keys).
tests/results_tables_test.py checks every .tex against its CSV.
"""

import math
import os


def _atomic(path, text):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)
    print("wrote", path)


def to_float(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def md_number(v, digits):
    x = to_float(v)
    return "-" if math.isnan(x) else f"{x:.{digits}g}"


def tex_number(v, digits):
    """DIGITS significant digits; 1.2e+04 as $1.2\\times10^{4}$, inf as $\\infty$, NaN as --."""
    x = to_float(v)
    if math.isnan(x):
        return "--"
    if math.isinf(x):
        return "$\\infty$" if x > 0 else "$-\\infty$"
    s = f"{x:.{digits}g}"
    if "e" in s:
        mant, exp = s.split("e")
        return f"${mant}\\times10^{{{int(exp)}}}$"
    return s


def tex_text(s):
    for a, b in [("\\", "\\textbackslash{}"), ("_", "\\_"), ("%", "\\%"), ("&", "\\&"),
                 ("#", "\\#"), ("$", "\\$")]:
        s = s.replace(a, b)
    return s


class Column:
    def __init__(self, md_header, tex_header, keys, digits=4, kind="value"):
        assert kind in ("text", "int", "value", "interval", "pm")
        assert len(keys) == (2 if kind in ("interval", "pm") else 1)
        self.md_header, self.tex_header = md_header, tex_header
        self.keys, self.digits, self.kind = keys, digits, kind

    def md(self, row):
        v = [row[k] for k in self.keys]
        if self.kind in ("text", "int"):
            return str(v[0])
        if self.kind == "interval":
            return f"[{md_number(v[0], self.digits)}, {md_number(v[1], self.digits)}]"
        if self.kind == "pm":
            return f"{md_number(v[0], self.digits)} ± {md_number(v[1], 2)}"
        return md_number(v[0], self.digits)

    def tex(self, row):
        v = [row[k] for k in self.keys]
        if self.kind == "text":
            return tex_text(str(v[0]))
        if self.kind == "int":
            return str(int(v[0]))
        if self.kind == "interval":
            return f"[{tex_number(v[0], self.digits)}, {tex_number(v[1], self.digits)}]"
        if self.kind == "pm":
            return f"{tex_number(v[0], self.digits)} $\\pm$ {tex_number(v[1], 2)}"
        return tex_number(v[0], self.digits)

    def spec(self):
        """This column in the .tex's '% columns:' line: keys=rounding."""
        rounding = {"text": "text", "int": "int", "pm": f"{self.digits}pm2"}.get(
            self.kind, str(self.digits))
        return ",".join(self.keys) + "=" + rounding


class Table:
    def __init__(self, name, title, columns):
        self.name, self.title, self.columns, self.rows = name, title, columns, []

    def add(self, row):
        self.rows.append(row)

    def keys(self):
        return [k for c in self.columns for k in c.keys]

    def markdown(self):
        lines = ["| " + " | ".join(c.md_header for c in self.columns) + " |",
                 "|" + "---|" * len(self.columns)]
        lines += ["| " + " | ".join(c.md(r) for c in self.columns) + " |" for r in self.rows]
        return lines

    def csv(self):
        lines = [",".join(self.keys())]
        lines += [",".join(str(r[k]) for k in self.keys()) for r in self.rows]
        return "\n".join(lines) + "\n"

    def latex(self, note):
        align = "".join("l" if c.kind == "text" else "r" for c in self.columns)
        out = [f"% bisac results table {self.name}: {self.title}",
               f"% From {self.name}.csv (same folder), written by results/plot.py; {note}.",
               "% Numbers: the CSV's values to the significant digits of the columns line",
               "% ('4pm2': value to 4, half-width to 2); -- is NaN. Needs \\usepackage{booktabs}.",
               "% A bare tabular: \\input it inside your table (or table*) with your caption.",
               "% columns: " + " | ".join(c.spec() for c in self.columns),
               f"\\begin{{tabular}}{{@{{}}{align}@{{}}}}",
               "\\toprule",
               " & ".join(c.tex_header for c in self.columns) + " \\\\",
               "\\midrule"]
        out += [" & ".join(c.tex(r) for c in self.columns) + " \\\\" for r in self.rows]
        out += ["\\bottomrule", "\\end{tabular}"]
        return "\n".join(out) + "\n"

    def write(self, out_dir, note):
        """OUT_DIR/NAME.csv and OUT_DIR/NAME.tex."""
        os.makedirs(out_dir, exist_ok=True)
        _atomic(os.path.join(out_dir, self.name + ".csv"), self.csv())
        _atomic(os.path.join(out_dir, self.name + ".tex"), self.latex(note))
