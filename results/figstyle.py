"""The figure style of the paper's scripts (results/*.py): the Python package's
bisac.figstyle (python/bisac/figstyle.py), which `bisac report` draws with
too, so the paper's figures and a report's share sizes, fonts and the colour
of every scheme. Imported from this source tree (python/), which needs no
compiled extension; `save` writes into results/figures/ unless told otherwise.

    import figstyle
    meta = figstyle.run_meta("results/paper")
    fig, ax = figstyle.figure()
    figstyle.save(fig, "fig2_convergence", meta, out_dir="results/figures")
"""

import os
import sys

_HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(_HERE), "python"))

from bisac import figstyle as _style  # noqa: E402
from bisac.figstyle import *  # noqa: E402,F401,F403  (COLUMN_IN, figure, run_meta, ...)


def save(fig, name, meta, out_dir=None, title=None):
    """bisac.figstyle.save, into results/figures/ by default."""
    return _style.save(fig, name, meta, out_dir or os.path.join(_HERE, "figures"), title)
