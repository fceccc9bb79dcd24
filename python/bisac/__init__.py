"""bisac from Python: the CRB at one geometry, one closed-loop episode, and a
Monte Carlo campaign, computed by bisac's C++ core with the command line's
own code paths, so the numbers are the command line's, bit for bit; and
planners written in Python, scored beside the built-in schemes on the same
draws.

    import bisac
    bisac.eval((100, 100), (140, 100), (120, 200))["crb_m2"]
    trace = bisac.episode("maneuverable", gamma_c_db=25)     # dict of numpy arrays
    summary = bisac.run("montecarlo/campaigns/smoke.toml", trials=4)
    bisac.report("results/smoke")        # figures + index.html of a campaign folder

bisac.report and bisac.figstyle are pure Python (matplotlib): they import
without the compiled extension _bisac, which the other functions need.

    def hold(ctx):                                           # a planner: ctx -> (q1, q2)
        return ctx.q1_prev, ctx.q2_prev
    bisac.register_planner("hold", hold, description="stay put")
    summary = bisac.run("montecarlo/campaigns/smoke.toml", trials=4,
                        schemes=["hold", "maneuverable"])

The built-in schemes: static, semi_dynamic_f1, semi_dynamic_f2 (bisac.episode:
"semi_dynamic" with fixed="f1" or "f2"), maneuverable, non_robust, geometric, and
the receding-horizon lookahead, lookahead_semi_dynamic_f1 and
lookahead_semi_dynamic_f2; bisac.schemes() lists them with every registered
planner.

Arguments are checked by the command line's checks: a bad one raises
ValueError with the command line's message, naming the Python argument
(gamma_c_db, not --gamma-c-db). Numbers reach the C++ core as their shortest
round-trip text (repr), which it reads back to the same double. See
docs/python.md.
"""

import csv as _csv
import io as _io
import numbers as _numbers
import os as _os
import re as _re

try:
    import numpy as _np
except ImportError:  # python3 -m bisac.report then says matplotlib (which needs numpy) is missing
    _np = None


class _Missing:
    """Stands for the compiled extension where it is not importable."""

    def __init__(self, error):
        self.error = error

    def __getattr__(self, name):
        raise ImportError(f"bisac.{name} needs the compiled extension bisac._bisac, which is not "
                          f"importable here ({self.error}); build it (cmake --build build --target "
                          "bisac_python) and put build/python on PYTHONPATH")


try:
    from . import _bisac
except ImportError as _error:  # e.g. the source tree's python/: bisac.report still draws
    _bisac = _Missing(_error)

__version__ = "unknown" if isinstance(_bisac, _Missing) else _bisac.__version__
__all__ = ["eval", "episode", "run", "build_info", "RunSummary", "register_planner", "schemes",
           "SlotContext", "report", "tracker_names", "tracker_update"]


def __dir__():
    """The module's names, bisac.report (imported on first use) included."""
    return sorted(set(globals()) | {"report"})


def __getattr__(name):
    """bisac.report (the submodule, callable: bisac.report(dir)) on first use."""
    if name == "report":
        import importlib
        return importlib.import_module(".report", __name__)
    raise AttributeError(f"module 'bisac' has no attribute {name!r}")


def build_info():
    """bisac's version, the git commit it was built from and its libraries' versions."""
    return _bisac.build_info()


def _text(value):
    """A scalar argument as the command line would receive it ("" = not given)."""
    if value is None:
        return ""
    if isinstance(value, str):
        return value
    if isinstance(value, _numbers.Integral) and not isinstance(value, bool):
        return str(int(value))
    if isinstance(value, _numbers.Real):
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
    if isinstance(scenario, (str, _os.PathLike)):
        return _os.fspath(scenario), None
    raise TypeError("scenario must be a dict of scenario fields or a path to a scenario TOML file, "
                    f"not {type(scenario).__name__}")


def _columns(csv_text):
    """A CSV text as {column: numpy array}: float64 where every value is a
    number (nan included; integers are exact), str otherwise."""
    rows = list(_csv.reader(_io.StringIO(csv_text)))
    header, body = rows[0], rows[1:]
    columns = {}
    for k, name in enumerate(header):
        values = [row[k] for row in body]
        try:
            columns[name] = _np.array([float(v) for v in values], dtype=_np.float64)
        except ValueError:
            columns[name] = _np.array(values, dtype=str)
    return columns


# The command line's option names in its messages -> the Python argument names.
_OPTION_NAMES = {"--u": "u", "--q1": "q1", "--q2": "q2", "--eps": "eps",
                 "--gamma-c-db": "gamma_c_db", "--pt-dbm": "pt_dbm", "--scenario": "scenario",
                 "--objective": "objective", "--mpp": "mpp", "--scheme": "scheme",
                 "--fixed": "fixed", "--seed": "seed", "--trial": "trial", "--trials": "trials",
                 "--threads": "threads"}
_OPTION = _re.compile(r"(?<![\w-])--[a-z0-9-]+(?![\w-])")


def _python_names(message):
    """A command-line message with its option names as Python argument names."""
    return _OPTION.sub(lambda m: _OPTION_NAMES.get(m.group(0), m.group(0)), message)


def _call(function, *args):
    """function(*args), a bad-argument ValueError reworded with Python's names
    (an exception raised inside a Python planner passes as it is)."""
    try:
        return function(*args)
    except ValueError as e:
        message = str(e)
        if not message.startswith("--") or getattr(e, "__notes__", None):
            raise
        raise ValueError(_python_names(message)) from None


def _mpp(mpp):
    """The position block of M[n|n-1] as the command line's "XX,XY,YY" text."""
    if mpp is None:
        return ""
    if isinstance(mpp, str):
        return mpp
    a = _np.asarray(mpp, dtype=_np.float64)
    if a.shape == (2, 2):
        a = _np.array([a[0, 0], a[0, 1], a[1, 1]])
    return _vec2(a)


def eval(u, q1, q2, *, eps=None, gamma_c_db=None, pt_dbm=None, scenario=None,  # noqa: A001
         objective=None, mpp=None):
    """The model at one geometry: the dict of `bisac eval`'s JSON (crb_m2, fim,
    snr_db, r_max_m, objective_value_m2, ...). u, q1, q2: (x, y) [m]; eps:
    channel-error bound (default 0); gamma_c_db: SNR threshold [dB] or "off";
    pt_dbm: transmit power [dBm]; scenario: dict of scenario fields or a
    scenario TOML file; objective: "crb" or "pcrb" (default: the scenario's),
    the one objective_value_m2 reports; mpp: the position block of
    M[n|n-1] [m^2], a 2x2 array or (xx, xy, yy), which adds pcrb_m2
    (objective="pcrb" needs it)."""
    path, overrides = _scenario(scenario)
    return _call(_bisac.eval, _vec2(u), _vec2(q1), _vec2(q2), _text(eps), _text(gamma_c_db),
                 _text(pt_dbm), path, overrides, _text(objective), _mpp(mpp))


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
    """One closed-loop episode of `scheme`: {trace column: numpy array}, one
    entry per slot, the columns of `bisac episode --trace`. scheme: static,
    semi_dynamic (UAV-2 held at `fixed`, "f1" or "f2"; or semi_dynamic_f1,
    semi_dynamic_f2), maneuverable, non_robust, geometric, lookahead,
    lookahead_semi_dynamic_f1, lookahead_semi_dynamic_f2, or a planner
    registered with register_planner. tracker: "ekf", "iekf", "ukf" or a
    registered tracker (default: the scenario's). The GIL is released while
    it runs (a Python planner takes it for its calls); Ctrl-C stops it at the
    next slot (KeyboardInterrupt)."""
    path, overrides = _with_tracker(*_scenario(scenario), tracker)
    if isinstance(seed, bool) or isinstance(trial, bool):
        raise TypeError("seed and trial must be integers")
    return _columns(_call(_bisac.episode, str(scheme), str(fixed), int(seed), int(trial),
                          _text(gamma_c_db), _text(pt_dbm), path, overrides))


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


def run(campaign, *, trials=None, seed=None, threads=2, out=None, schemes=None, tracker=None,
        report=False):
    """Runs a campaign TOML file as `bisac run` does and returns its
    RunSummary. trials / seed override the campaign's; threads: OpenMP threads
    (results do not depend on it); out: a folder to write summary.csv,
    timing.csv, trajectories.csv and meta.json into once the whole run has
    succeeded (default: nothing is written); schemes: a list of scheme names
    run instead of the campaign's (built-in: static, semi_dynamic_f1,
    semi_dynamic_f2, maneuverable, non_robust, geometric, lookahead,
    lookahead_semi_dynamic_f1, lookahead_semi_dynamic_f2; and registered
    Python planners), all on the same draws; tracker: every point's tracker
    (as `bisac run --tracker`; refused when the campaign sweeps tracker); report: then also draw
    OUT/report/ (bisac.report(out)). meta["python_planners"] says which
    schemes are Python functions and where they come from. The GIL is
    released while it runs; Ctrl-C stops it (KeyboardInterrupt) within about
    one trial; an exception raised by a Python planner stops it and reaches
    the caller with the planner, trial and slot in a note; in both cases
    nothing is written."""
    if report and out is None:
        raise ValueError("report=True: needs out= (the folder the report reads and is written into)")
    if isinstance(schemes, str):
        schemes = [schemes]
    if schemes is not None:
        schemes = [str(name) for name in schemes]
    csv_text, meta, psi = _call(_bisac.run, _os.fspath(campaign), trials, seed, threads,
                                "" if out is None else _os.fspath(out), schemes, tracker)
    if report:
        from . import report as _report
        _report.report(out)
    return RunSummary(_columns(csv_text), psi, meta)


SlotContext = None if isinstance(_bisac, _Missing) else _bisac.SlotContext


def register_planner(name, fn, *, robust=True, description=""):
    """Registers fn(ctx) -> (q1, q2) as the planner `name` ([a-z0-9_]+): from
    now on, in this process, bisac.episode(name), bisac.run(...,
    schemes=[name]) and campaign files listing `name` run it at every slot
    n >= 2 with a bisac.SlotContext, and score the positions it returns like
    any planner's (constraint misses are counted, not hidden). Registering
    `name` again replaces the planner (a notebook cell run twice); a
    built-in name cannot be taken.

    fn must keep no state between calls (the runner calls it from several
    threads, one call at a time, in any trial order) and return two finite
    positions (x, y) [m]; anything else raises ValueError naming the planner,
    trial and slot.

    robust=True: ctx.eps is the slot's channel-error bound (the robust
    schemes' eps_n) and ctx.margins / ctx.violations / ctx.robust_radius_m
    and the scoring use it. robust=False: the planner trusts h_hat like
    non_robust, eps_n = 0 everywhere (ctx.eps, the helpers, the scoring and
    the coverage column). description: one line for schemes(). Returns fn."""
    if not isinstance(name, str):
        raise TypeError(f"register_planner: name must be a str, not {type(name).__name__}")
    _bisac.register_planner(name, fn, bool(robust), str(description))
    return fn


def schemes():
    """{name: description} of every scheme: the built-in ones (static,
    semi_dynamic_f1, semi_dynamic_f2, maneuverable, non_robust, geometric,
    lookahead, lookahead_semi_dynamic_f1, lookahead_semi_dynamic_f2), then
    the registered planners, in registration order."""
    return {name: description for name, description, _source in _bisac.schemes()}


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
        a = _np.asarray(value, dtype=_np.float64)
        if a.shape != shape:
            raise ValueError(f"{what}: must have shape {shape}, not {a.shape}")
        arrays.append(a)
    return _bisac.tracker_update(str(name), *arrays, path, overrides)
