"""bisac.report from Python: bisac.run(..., out=d, report=True), bisac.report(d) (the module,
callable) and python3 -m bisac.report, against the files `bisac run` writes."""

import json
import os
import subprocess
import sys

import pytest

import bisac
from conftest import cli

CAMPAIGN = """name = "pyreport"
trials = 3
seed = 2
psi = 3e-7
schemes = ["maneuverable", "static"]
[scenario]
num_slots = 4
[sweep]
tx_power_dbm = [35, 40]
"""


@pytest.fixture
def campaign(tmp_path):
    path = tmp_path / "pyreport.toml"
    path.write_text(CAMPAIGN)
    return path


def names(folder):
    with open(os.path.join(folder, "report", "figures.json")) as f:
        return [e["name"] for e in json.load(f)["figures"]]


def test_run_with_report_draws_the_folder(campaign, tmp_path):
    out = tmp_path / "run"
    bisac.run(campaign, out=out, report=True)
    assert os.path.isfile(out / "report" / "index.html")
    assert names(out) == ["rmse_vs_tx_power_dbm", "outage_vs_tx_power_dbm",
                          "anees_vs_tx_power_dbm", "slots_p01", "slots_p02"]
    with pytest.raises(ValueError, match="report=True: needs out="):
        bisac.run(campaign, report=True)


def test_report_is_a_callable_module(campaign, tmp_path):
    out = tmp_path / "cli"
    cli("run", campaign, "--out", out, "--quiet")
    import bisac.report  # noqa: F401  (the submodule import keeps bisac.report callable)
    index = bisac.report(out)
    assert index == os.path.join(str(out), "report", "index.html")
    assert bisac.report.report is not None and callable(bisac.report)
    with pytest.raises(bisac.report.ReportError, match="no summary.csv"):
        bisac.report(tmp_path)


def test_module_main_matches_the_function(campaign, tmp_path):
    out = tmp_path / "main"
    cli("run", campaign, "--out", out, "--quiet")
    r = subprocess.run([sys.executable, "-m", "bisac.report", str(out), "--out", str(tmp_path / "r")],
                       capture_output=True, text=True, env=os.environ)
    assert r.returncode == 0, r.stderr
    assert os.path.isfile(tmp_path / "r" / "index.html")
