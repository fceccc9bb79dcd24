"""examples/python/fig5.py draws the letter's Fig. 5 from bisac.run: run with
2 trials into a temporary folder, it writes a PNG and a PDF whose metadata
names the commit, the seed and the trial count. examples/python/scipy_planner.py
scores its SLSQP planner beside maneuverable (2 trials)."""

import os
import subprocess
import sys

from conftest import SOURCE_DIR


def test_fig5_draws_png_and_pdf(tmp_path):
    script = os.path.join(SOURCE_DIR, "examples", "python", "fig5.py")
    done = subprocess.run([sys.executable, script, "--trials", "2", "--out", str(tmp_path)],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    png, pdf = tmp_path / "fig5_crb_snr.png", tmp_path / "fig5_crb_snr.pdf"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    data = pdf.read_bytes()
    assert data[:5] == b"%PDF-"
    assert b"2 trials" in data and b"seed 1" in data and b"commit " in data
    assert f"wrote {png}" in done.stdout


def test_scipy_planner_scores_slsqp_beside_maneuverable():
    # Reduced to 2 trials through the example's one knob. SLSQP on the same
    # slot problem reaches maneuverable's mean CRB (within 5 %) at both gamma_c.
    script = os.path.join(SOURCE_DIR, "examples", "python", "scipy_planner.py")
    done = subprocess.run([sys.executable, script], capture_output=True, text=True, timeout=600,
                          env={**os.environ, "BISAC_EXAMPLE_TRIALS": "2"})
    assert done.returncode == 0, done.stderr
    lines = done.stdout.strip().splitlines()
    assert lines[0].startswith("2 trials per gamma_c, seed 1") and "slsqp from __main__.slsqp" in lines[0]
    assert lines[1].split() == ["gamma_c_db", "scheme", "rmse_pos_m", "crb_true_m2", "outage",
                                "infeasible", "us_per_slot"]
    rows = {(r.split()[0], r.split()[1]): [float(v) for v in r.split()[2:]] for r in lines[2:]}
    assert sorted(rows) == [("25", "maneuverable"), ("25", "slsqp"), ("38", "maneuverable"),
                            ("38", "slsqp")]
    for gamma in ("25", "38"):
        slsqp, man = rows[(gamma, "slsqp")], rows[(gamma, "maneuverable")]
        assert 0 < slsqp[1] <= 1.05 * man[1], (gamma, slsqp, man)
        assert slsqp[4] > 0 and man[4] > 0
