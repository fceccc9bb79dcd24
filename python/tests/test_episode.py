"""bisac.episode against `bisac episode --trace` on the same inputs: the same
columns in the same order, value for value (the trace is the same writer's
17-significant-digit text), except solve_us (a wall time)."""

import threading
import time

import numpy as np
import pytest

import bisac
from conftest import assert_columns_equal, cli, cli_error, read_csv_columns


@pytest.mark.parametrize("scheme, kwargs, args", [
    ("maneuverable", {}, []),
    ("maneuverable", {"seed": 3, "trial": 2, "gamma_c_db": 25}, ["--seed", "3", "--trial", "2",
                                                                 "--gamma-c-db", "25"]),
    ("semi_dynamic", {"fixed": "f2", "pt_dbm": 35.0}, ["--fixed", "f2", "--pt-dbm", "35.0"]),
    ("static", {"gamma_c_db": "off"}, ["--gamma-c-db", "off"]),
    ("non_robust", {"seed": 9}, ["--seed", "9"]),
])
def test_trace_is_the_command_lines(tmp_path, scheme, kwargs, args):
    trace = tmp_path / "trace.csv"
    cli("episode", "--scheme", scheme, *args, "--trace", trace)
    got = bisac.episode(scheme, **kwargs)
    assert_columns_equal(got, read_csv_columns(trace), skip={"solve_us"})
    assert got["slot"].tolist() == list(range(1, len(got["slot"]) + 1))


def test_scenario_dict_equals_the_same_scenario_file(tmp_path, scenario_file):
    path = scenario_file('num_slots = 12\ntracker = "iekf"\nuav1_start_m = [150.0, 90.0]\n')
    trace = tmp_path / "trace.csv"
    cli("episode", "--scheme", "maneuverable", "--scenario", path, "--trace", trace)
    want = read_csv_columns(trace)
    assert len(want["slot"]) == 12
    fields = {"num_slots": 12, "tracker": "iekf", "uav1_start_m": np.array([150.0, 90.0])}
    assert_columns_equal(bisac.episode("maneuverable", scenario=fields), want, skip={"solve_us"})
    assert_columns_equal(bisac.episode("maneuverable", scenario=path), want, skip={"solve_us"})


@pytest.mark.parametrize("kwargs, args", [
    ({"scheme": "zigzag"}, ["--scheme", "zigzag"]),
    ({"fixed": "f3"}, ["--fixed", "f3"]),
    ({"gamma_c_db": "loud"}, ["--gamma-c-db", "loud"]),
    ({"seed": -1}, ["--seed", "-1"]),
    ({"trial": -2}, ["--trial", "-2"]),
])
def test_bad_argument_raises_the_command_lines_message(tmp_path, kwargs, args):
    want = cli_error("episode", *args, "--trace", tmp_path / "never.csv")
    call = {"scheme": "maneuverable", **kwargs}
    with pytest.raises(ValueError) as e:
        bisac.episode(call.pop("scheme"), **call)
    # The same message, naming the Python argument instead of the option.
    assert str(e.value) == want.replace(args[0], next(iter(kwargs)))
    assert "--" not in str(e.value)


def test_gil_is_released_while_an_episode_runs():
    # The extension's episode call (bisac._bisac.episode: the C++ episode and
    # its trace text; bisac.episode then parses the text, in Python, holding
    # the GIL as Python code must) for 10000 slots on a thread, timed there
    # (span_s, 0.1 s or more), while this thread ticks every ~1 ms. With the
    # GIL held through the call this thread could not run during it: one gap
    # of about span_s. Released, the gaps are milliseconds. Budget: half of
    # span_s, far above a scheduler stall.
    span = []

    def worker_run():
        start = time.monotonic()
        bisac._bisac.episode("maneuverable", "f1", 1, 0, "", "", "", {"num_slots": 10000})
        span.append(time.monotonic() - start)

    worker = threading.Thread(target=worker_run)
    ticks = [time.monotonic()]
    worker.start()
    while worker.is_alive():
        time.sleep(0.001)
        ticks.append(time.monotonic())
    worker.join()
    span_s = span[0]
    assert span_s > 0.1, "the episode is too short to show anything"
    assert max(np.diff(ticks)) < 0.5 * span_s
