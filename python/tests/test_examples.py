"""examples/python/fig5.py draws the letter's Fig. 5 from bisac.run: run with
2 trials into a temporary folder, it writes a PNG and a PDF whose metadata
names the commit, the seed and the trial count."""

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
