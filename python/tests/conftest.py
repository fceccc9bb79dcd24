"""Shared helpers of the Python module's tests (issue 14). ctest runs them with
the interpreter the module was built for, PYTHONPATH set to the built module
and BISAC_BINARY / BISAC_SOURCE_DIR naming the command line and the tree."""

import csv
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

BISAC = os.environ.get("BISAC_BINARY", "build/montecarlo/bisac")
SOURCE_DIR = os.environ.get("BISAC_SOURCE_DIR", os.getcwd())
SMOKE = os.path.join(SOURCE_DIR, "montecarlo", "campaigns", "smoke.toml")


def cli(*args, check=True):
    """Runs `bisac ARGS...`; returns the CompletedProcess (text)."""
    done = subprocess.run([BISAC, *map(str, args)], capture_output=True, text=True, timeout=600)
    if check and done.returncode != 0:
        raise AssertionError(f"bisac {' '.join(map(str, args))} failed: {done.stderr}")
    return done


def cli_error(command, *args):
    """The message `bisac COMMAND ARGS...` prints after "bisac COMMAND: error: " (exit 2)."""
    done = cli(command, *args, check=False)
    assert done.returncode == 2, done.stderr
    prefix = f"bisac {command}: error: "
    line = done.stderr.strip().splitlines()[-1]
    assert line.startswith(prefix), line
    return line[len(prefix):]


def cli_eval(*args):
    return json.loads(cli("eval", *args).stdout)


def read_csv_columns(path):
    """{column: list of text} of a CSV file, in header order."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return {name: [r[k] for r in rows[1:]] for k, name in enumerate(rows[0])}


def assert_columns_equal(py, cli_columns, skip=()):
    """Every column of the command line's CSV equals the module's array,
    value for value (float(text) is the double the text was printed from:
    17 significant digits round-trip), in the same order."""
    assert list(py) == list(cli_columns)
    for name, texts in cli_columns.items():
        if name in skip:
            continue
        got = py[name]
        if got.dtype.kind == "U":
            assert list(got) == texts, name
        else:
            want = np.array([float(t) for t in texts])
            assert np.array_equal(got, want, equal_nan=True), name


@pytest.fixture
def scenario_file(tmp_path):
    """Writes a scenario TOML file with `text`; returns its path."""
    def write(text):
        path = tmp_path / "scenario.toml"
        path.write_text(text)
        return str(path)
    return write


def interrupt_python_child(code, *args, settle_s):
    """Runs `python -c code args...`, waits for its "running" line and settle_s
    more, sends SIGINT and returns (returncode, stdout, stderr, seconds from the
    signal to its exit); the child is killed if it outlives the test."""
    child = subprocess.Popen([sys.executable, "-c", code, *map(str, args)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "running"
        time.sleep(settle_s)
        assert child.poll() is None
        sent = time.monotonic()
        child.send_signal(signal.SIGINT)
        stdout, stderr = child.communicate(timeout=60)
        waited_s = time.monotonic() - sent
    finally:
        if child.poll() is None:
            child.kill()
    return child.returncode, stdout, stderr, waited_s
