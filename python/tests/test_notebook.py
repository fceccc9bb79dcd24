"""examples/notebooks/tour.ipynb runs from top to bottom in a fresh Jupyter
kernel (Debian's python3-nbclient and python3-ipykernel, which `setup.sh
--tests` installs), with its trials reduced through BISAC_NOTEBOOK_TRIALS;
any cell's error fails the test. The notebook is committed without outputs."""

import json
import os
import subprocess

import pytest

from conftest import SOURCE_DIR

NOTEBOOK = os.path.join(SOURCE_DIR, "examples", "notebooks", "tour.ipynb")


def debian_installed(package):
    done = subprocess.run(["dpkg-query", "-W", "-f=${Status}", package], capture_output=True, text=True)
    return done.returncode == 0 and "install ok installed" in done.stdout


def jupyter():
    """(nbformat, nbclient); a failure where the set-up installed them, a skip otherwise."""
    try:
        import nbclient
        import nbformat
    except ImportError as e:
        if debian_installed("python3-nbclient") or debian_installed("python3-ipykernel"):
            pytest.fail(f"Jupyter is installed (dpkg) but not importable here: {e}")
        pytest.skip("Jupyter is not installed (bash scripts/setup.sh --tests installs it)")
    return nbformat, nbclient


def test_committed_without_outputs():
    with open(NOTEBOOK) as f:
        nb = json.load(f)
    for cell in nb["cells"]:
        if cell["cell_type"] == "code":
            assert cell["outputs"] == [] and cell["execution_count"] is None, cell["source"][:60]


def test_tour_runs_without_a_cell_error(tmp_path, monkeypatch):
    nbformat, nbclient = jupyter()
    nb = nbformat.read(NOTEBOOK, as_version=4)
    monkeypatch.setenv("BISAC_NOTEBOOK_TRIALS", "3")  # the kernel inherits the environment
    client = nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                                     resources={"metadata": {"path": str(tmp_path)}})
    client.execute()  # raises CellExecutionError on any cell's error
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    text = "".join(o.get("text", "") for o in outputs)
    assert "3 trials" in text
    assert "toward_target  rmse" in text and "maneuverable   rmse" in text
    figures = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(figures) == 2  # the episode's trajectories, the campaign's CRB per slot
