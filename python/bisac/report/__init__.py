"""`bisac report`: a campaign folder's figures and one self-contained HTML page.

    import bisac
    bisac.report("results/smoke")              # -> "results/smoke/report/index.html"
    python3 -m bisac.report results/smoke      # the same from a shell
    bisac report results/smoke                 # the same from the command line (C++)

Reads DIR/summary.csv and DIR/meta.json (what `bisac run` and `bisac merge`
write; checked first, bisac.report.ReportError for a bad folder) and writes
DIR/report/: every figure as NAME.png and NAME.pdf (bisac.report.figures
chooses them from what the folder holds), figures.json (the list, with
each figure's axes) and index.html, which embeds every PNG so that the one
file can be mailed. Pure Python: matplotlib, no compiled extension.
"""

import json
import os
import sys
import types

from .folder import Folder, ReportError  # noqa: F401  (bisac.report.ReportError)

__all__ = ["report", "ReportError", "Folder"]


def _remove_stale(out_dir, names):
    """Deletes the figures an earlier report of this folder listed and this one does not."""
    try:
        with open(os.path.join(out_dir, "figures.json"), encoding="utf-8") as f:
            old = [e["name"] for e in json.load(f).get("figures", [])]
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return
    for name in set(old) - set(names):
        for ext in (".png", ".pdf"):
            path = os.path.join(out_dir, os.path.basename(name) + ext)
            if os.path.isfile(path):
                os.remove(path)


def _write(path, text):
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, path)


def report(folder, out=None):
    """Draws the report of campaign folder `folder` into `out` (default
    FOLDER/report/); returns the path of its index.html."""
    from . import figures, page  # matplotlib only when drawing

    f = Folder.load(folder)
    out = os.fspath(out) if out is not None else os.path.join(os.fspath(folder), "report")
    os.makedirs(out, exist_ok=True)
    drawn = figures.draw_all(f, out)
    _remove_stale(out, [d.name for d in drawn])
    manifest = {"folder": os.path.abspath(f.path), "figures": [vars(d) for d in drawn]}
    _write(os.path.join(out, "figures.json"), json.dumps(manifest, indent=2) + "\n")
    index = os.path.join(out, "index.html")
    _write(index, page.render(f, drawn, out))
    return index


class _CallableModule(types.ModuleType):
    """bisac.report is this module and, called, its function report()."""

    def __call__(self, folder, out=None):
        return report(folder, out)


sys.modules[__name__].__class__ = _CallableModule
