"""bisac from Python: the CRB at one geometry, one closed-loop episode, and a
Monte Carlo campaign, computed by bisac's C++ core with the command line's
own code paths, so the numbers are the command line's, bit for bit.

    import bisac
    bisac.eval((100, 100), (140, 100), (120, 200))["crb_m2"]
    trace = bisac.episode("maneuverable", gamma_c_db=25)     # dict of numpy arrays
    summary = bisac.run("montecarlo/campaigns/smoke.toml", trials=4)

Arguments are checked by the command line's checks: a bad one raises
ValueError with the command line's message (which names the command-line
option, e.g. --gamma-c-db for gamma_c_db). Numbers reach the C++ core as
their shortest round-trip text (repr), which it reads back to the same double.
See docs/python.md.
"""

import csv
import io
import numbers
import os

import numpy as np

from . import _bisac

__version__ = _bisac.__version__
__all__ = ["eval", "episode", "run", "build_info", "RunSummary"]


def build_info():
    """bisac's version, the git commit it was built from and its libraries' versions."""
    return _bisac.build_info()


def _text(value):
    """A scalar argument as the command line would receive it ("" = not given)."""
    if value is None:
        return ""
    if isinstance(value, str):
        return value
    if isinstance(value, numbers.Integral) and not isinstance(value, bool):
        return str(int(value))
    if isinstance(value, numbers.Real):
        return repr(float(value))
    return str(value)


def _vec2(value):
    """A position (x, y) as the command line's "X,Y" text."""
    if isinstance(value, str):
        return value
    try:
        items = list(value)
    except TypeError:
        return _text(value)
    return ",".join(_text(v) for v in items)


def _scenario(scenario):
    """(scenario file path, dict of field overrides) from `scenario`."""
    if scenario is None:
        return "", None
    if isinstance(scenario, dict):
        return "", scenario
    if isinstance(scenario, (str, os.PathLike)):
        return os.fspath(scenario), None
    raise TypeError("scenario must be a dict of scenario fields or a path to a scenario TOML file, "
                    f"not {type(scenario).__name__}")


def _columns(csv_text):
    """A CSV text as {column: numpy array}: float64 where every value is a
    number (nan included; integers are exact), str otherwise."""
    rows = list(csv.reader(io.StringIO(csv_text)))
    header, body = rows[0], rows[1:]
    columns = {}
    for k, name in enumerate(header):
        values = [row[k] for row in body]
        try:
            columns[name] = np.array([float(v) for v in values], dtype=np.float64)
        except ValueError:
            columns[name] = np.array(values, dtype=str)
    return columns


def eval(u, q1, q2, *, eps=None, gamma_c_db=None, pt_dbm=None, scenario=None):  # noqa: A001
    """The model at one geometry: the dict of `bisac eval`'s JSON (crb_m2, fim,
    snr_db, r_max_m, ...). u, q1, q2: (x, y) [m]; eps: channel-error bound
    (default 0); gamma_c_db: SNR threshold [dB] or "off"; pt_dbm: transmit
    power [dBm]; scenario: dict of scenario fields or a scenario TOML file."""
    path, overrides = _scenario(scenario)
    return _bisac.eval(_vec2(u), _vec2(q1), _vec2(q2), _text(eps), _text(gamma_c_db),
                       _text(pt_dbm), path, overrides)


def _with_tracker(path, overrides, tracker):
    """Applies tracker= over a scenario given as a dict (a copy) or as a file
    (whose own tracker field it replaces)."""
    if tracker is None:
        return path, overrides
    if not isinstance(tracker, str):
        raise TypeError(f"tracker must be a tracker's name (str), not {type(tracker).__name__}")
    if path:
        import tomllib
        with open(path, "rb") as f:
            fields = tomllib.load(f)
        fields["tracker"] = tracker
        return "", fields
    fields = dict(overrides or {})
    fields["tracker"] = tracker
    return "", fields


def episode(scheme, *, fixed="f1", seed=1, trial=0, gamma_c_db=None, pt_dbm=None, scenario=None,
            tracker=None):
    """One closed-loop episode of `scheme` (static, semi_dynamic, maneuverable,
    non_robust): {trace column: numpy array}, one entry per slot, the columns
    of `bisac episode --trace`. tracker: "ekf", "iekf", "ukf" or a registered
    tracker (default: the scenario's). The GIL is released while it runs."""
    path, overrides = _with_tracker(*_scenario(scenario), tracker)
    if isinstance(seed, bool) or isinstance(trial, bool):
        raise TypeError("seed and trial must be integers")
    return _columns(_bisac.episode(str(scheme), str(fixed), int(seed), int(trial), _text(gamma_c_db),
                                   _text(pt_dbm), path, overrides))


class RunSummary(dict):
    """{summary.csv column: numpy array} of a campaign, one entry per
    (scheme, sweep point, slot) row: float64 where every value of the column
    is a number, else str (scheme, fixed, slot with its `all` row, a sweep
    column with "off"). Attributes: psi (the psi the run used) and meta
    (meta.json as a dict)."""

    def __init__(self, columns, psi, meta):
        super().__init__(columns)
        self.psi = psi
        self.meta = meta


def run(campaign, *, trials=None, seed=None, threads=2, out=None, tracker=None):
    """Runs a campaign TOML file as `bisac run` does and returns its
    RunSummary. trials / seed override the campaign's; threads: OpenMP threads
    (results do not depend on it); out: a folder to write summary.csv,
    timing.csv, trajectories.csv and meta.json into (default: nothing is
    written). The GIL is released while it runs; Ctrl-C stops it
    (KeyboardInterrupt) within about one trial. tracker: every point's tracker
    (as `bisac run --tracker`; refused when the campaign sweeps tracker)."""
    csv_text, meta, psi = _bisac.run(os.fspath(campaign), trials, seed, threads,
                                     "" if out is None else os.fspath(out), tracker=tracker)
    return RunSummary(_columns(csv_text), psi, meta)


def tracker_names():
    """The registered trackers' names: "ekf", "iekf", "ukf", then any a
    linked-in C++ file registered (core/tracker_registry.h)."""
    return list(_bisac.tracker_names())


def tracker_update(name, mean, cov, y_m, q1, q2, *, scenario=None):
    """One measurement update of tracker `name` (ekf, iekf, ukf, ...) with the
    episode's own code (R at the predicted state). mean (4,), cov (4, 4): the
    predicted belief x[n|n-1] = (x, y, vx, vy) [m, m/s] and M[n|n-1]; y_m: the
    range measurement c tau per leg (2,) [m]; q1, q2: the UAV positions (x, y)
    [m]; scenario: dict of scenario fields or a scenario TOML file (default:
    the paper scenario). Returns a dict: mean (4,), cov (4, 4) (the posterior),
    innovation_m (2,) [m], innovation_cov_m2 (2, 2) [m^2], iterations (int),
    covariance_repaired (bool)."""
    path, overrides = _scenario(scenario)
    arrays = []
    for what, value, shape in [("mean", mean, (4,)), ("cov", cov, (4, 4)), ("y_m", y_m, (2,)),
                               ("q1", q1, (2,)), ("q2", q2, (2,))]:
        a = np.asarray(value, dtype=np.float64)
        if a.shape != shape:
            raise ValueError(f"{what}: must have shape {shape}, not {a.shape}")
        arrays.append(a)
    return _bisac.tracker_update(str(name), *arrays, path, overrides)
