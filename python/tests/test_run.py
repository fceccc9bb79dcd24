"""bisac.run against `bisac run` on the same campaign: the same summary.csv,
byte for byte when written, and column by column as numpy arrays; the
command line's messages for bad arguments; Ctrl-C stops a run."""

import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import bisac
from conftest import (SMOKE, assert_columns_equal, cli, cli_error, interrupt_python_child,
                      read_csv_columns)


def test_summary_is_the_command_lines(tmp_path):
    cli("run", SMOKE, "--trials", "4", "--out", tmp_path / "cli", "--quiet")
    got = bisac.run(SMOKE, trials=4, out=tmp_path / "py")
    assert (tmp_path / "py" / "summary.csv").read_bytes() == (tmp_path / "cli" / "summary.csv").read_bytes()
    want = read_csv_columns(tmp_path / "cli" / "summary.csv")
    assert_columns_equal(got, want)
    assert got["scheme"].dtype.kind == "U" and got["slot"].dtype.kind == "U"
    assert got["crb_true_m2"].dtype == np.float64
    meta = json.loads((tmp_path / "cli" / "meta.json").read_text())
    for key in ("campaign", "psi_used", "psi_source", "seed", "trials", "statistics", "git_commit"):
        assert got.meta[key] == meta[key], key
    assert got.psi == meta["psi_used"] == 3e-7


def test_nothing_is_written_without_out(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # where the campaign's own output folder would go
    got = bisac.run(SMOKE, trials=2, seed=5, threads=1)
    assert os.listdir(tmp_path) == []
    assert got.meta["seed"] == 5 and got.meta["trials"] == 2


def test_threads_do_not_change_the_summary():
    one = bisac.run(SMOKE, trials=3, threads=1)
    two = bisac.run(SMOKE, trials=3, threads=2)
    for name in one:
        assert np.array_equal(one[name], two[name], equal_nan=one[name].dtype.kind == "f"), name


@pytest.mark.parametrize("kwargs, args", [
    ({"trials": 0}, ["--trials", "0"]),
    ({"seed": -3}, ["--seed", "-3"]),
    ({"threads": 0}, ["--threads", "0"]),
])
def test_bad_argument_raises_the_command_lines_message(kwargs, args):
    want = cli_error("run", SMOKE, *args)
    with pytest.raises(ValueError) as e:
        bisac.run(SMOKE, **kwargs)
    # The same message, naming the Python argument instead of the option.
    assert str(e.value) == want.replace(args[0], next(iter(kwargs)))
    assert "--" not in str(e.value)


def test_bad_campaign_raises_the_command_lines_message(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('trials = 4\nschemes = ["sideways"]\n')
    for path in (bad, tmp_path / "missing.toml"):
        want = cli_error("run", path)
        with pytest.raises(ValueError) as e:
            bisac.run(path)
        assert str(e.value) == want


CHILD = textwrap.dedent("""
    import sys, bisac
    print("running", flush=True)
    try:
        bisac.run(sys.argv[1], threads=2, out=sys.argv[2])
    except KeyboardInterrupt:
        print("KeyboardInterrupt", flush=True)
        sys.exit(3)
    print("finished", flush=True)
""")


def test_ctrl_c_interrupts_a_run(tmp_path):
    # A campaign of a million trials (hours): only an honoured SIGINT ends it
    # within the test's time. The runner stops within about one trial (ms);
    # the budget of 10 s covers a loaded machine.
    campaign = tmp_path / "long.toml"
    campaign.write_text('trials = 1000000\npsi = 3e-7\nschemes = ["maneuverable"]\n'
                        "[scenario]\nnum_slots = 10\n")
    out = tmp_path / "out"
    returncode, stdout, stderr, waited_s = interrupt_python_child(
        CHILD, campaign, out, settle_s=1.0)  # 1 s: well inside bisac.run
    assert returncode == 3, stderr
    assert stdout.strip() == "KeyboardInterrupt"
    assert waited_s < 10
    assert not out.exists()  # an interrupted run writes nothing


def _lock_text(pid, host):
    return f"pid {pid}\nhost {host}\nstarted 2026-01-01T00:00:00Z\ncommand bisac run other.toml\n"


def test_a_locked_out_folder_is_refused_naming_the_holder(tmp_path):
    import socket
    out = tmp_path / "out"
    out.mkdir()
    (out / "bisac-run.lock").write_text(_lock_text(os.getpid(), socket.gethostname()))
    with pytest.raises(RuntimeError, match=f"pid {os.getpid()} on host {socket.gethostname()}"):
        bisac.run(SMOKE, trials=2, out=out)
    assert not (out / "summary.csv").exists()


def test_a_stale_lock_is_taken_over_and_said(tmp_path):
    import socket
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()  # its pid is dead now
    out = tmp_path / "out"
    out.mkdir()
    (out / "bisac-run.lock").write_text(_lock_text(child.pid, socket.gethostname()))
    with pytest.warns(RuntimeWarning, match=f"took over .* pid {child.pid}"):
        bisac.run(SMOKE, trials=2, out=out)
    assert (out / "summary.csv").exists()
    assert not (out / "bisac-run.lock").exists()  # released when the run ended
