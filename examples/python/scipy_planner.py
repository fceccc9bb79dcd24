#!/usr/bin/env python3
"""A planner written in Python with scipy, scored beside the letter's
`maneuverable` on the same draws.

Each slot, `slsqp` minimizes the slot's objective ctx.objective(q1, q2) (the
CRB at u_hat, eq. 24) over both UAVs' positions with scipy.optimize.minimize
(SLSQP), subject to ctx.margins(q1, q2) >= 0 (mobility, separation and the
robust SNR disc, in metres), started from q[n-1]. Both schemes run in one
bisac.run on 200 trials at gamma_c = 25 and 38 dB (psi = 3e-7, the smoke
campaign's); the script prints, for each, the RMSE, the mean CRB and the
outage (the `all` rows of summary.csv) and the planner's time per slot
(timing.csv).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/scipy_planner.py

BISAC_EXAMPLE_TRIALS=N (or TRIALS below) runs N trials instead (the test
runs 4). docs/python.md shows the output of a full run.
"""

import os
import sys
import tempfile

import numpy as np
from scipy.optimize import minimize

import bisac

TRIALS = int(os.environ.get("BISAC_EXAMPLE_TRIALS", "200"))  # the one knob: trials per gamma_c

CAMPAIGN = """
name = "scipy_planner"
trials = {trials}
seed = 1
psi = 3e-7
schemes = ["slsqp", "maneuverable"]

[sweep]
snr_threshold_db = [25.0, 38.0]
"""

# A margin that is +inf (no bound on that side) as a large finite number:
# SLSQP needs finite constraint values.
BIG_M = 1e6
# Met by this much inside SLSQP, so that its last iterate meets each constraint
# to the scoring tolerance (1e-9 relative) too.
SAFETY_M = 1e-6
NAMES = ("mobility1_m", "mobility2_m", "separation_m", "snr_m")


def forward_jacobian(f, x, h=1e-6):
    """d f / d x by forward differences (cheaper than scipy's own for 4 variables)."""
    f0 = np.atleast_1d(f(x))
    jac = np.empty((f0.size, x.size))
    for k in range(x.size):
        xk = x.copy()
        xk[k] += h
        jac[:, k] = (np.atleast_1d(f(xk)) - f0) / h
    return jac


def slsqp(ctx):
    """q[n] by SLSQP on the slot problem, from q[n-1]. The SNR constraint is
    left out where UAV-1 cannot reach its disc this slot (the miss is then
    scored, as for every planner); q[n-1] is kept when SLSQP ends worse."""
    x0 = np.concatenate([ctx.q1_prev, ctx.q2_prev])
    r_max = ctx.robust_radius_m
    reach = np.linalg.norm(ctx.q1_prev - ctx.u_hat) - ctx.max_step_m
    names = NAMES if r_max >= reach else NAMES[:3]  # NaN (no distance meets it): False

    def objective(x):
        return ctx.objective(x[:2], x[2:])

    def margins(x):
        m = ctx.margins(x[:2], x[2:])
        return np.minimum([m[name] for name in names], BIG_M) - SAFETY_M

    result = minimize(objective, x0, jac=lambda x: forward_jacobian(objective, x)[0],
                      method="SLSQP",
                      constraints=[{"type": "ineq", "fun": margins,
                                    "jac": lambda x: forward_jacobian(margins, x)}],
                      options={"maxiter": 100, "ftol": 1e-10})
    x = result.x
    ok = np.all(np.isfinite(x)) and np.all(margins(x) >= -SAFETY_M)
    if not ok or (np.all(margins(x0) >= -SAFETY_M) and objective(x) > objective(x0)):
        x = x0
    return x[:2], x[2:]


bisac.register_planner("slsqp", slsqp, description="scipy SLSQP on ctx.objective, ctx.margins")


def main():
    with tempfile.TemporaryDirectory() as tmp:
        campaign = os.path.join(tmp, "scipy_planner.toml")
        with open(campaign, "w") as f:
            f.write(CAMPAIGN.format(trials=TRIALS))
        out = os.path.join(tmp, "out")
        # One thread: a Python planner holds the GIL, so its time per slot is its own.
        s = bisac.run(campaign, threads=1, out=out)
        timing = np.genfromtxt(os.path.join(out, "timing.csv"), delimiter=",", names=True,
                               dtype=None, encoding="utf-8")
    print(f"{TRIALS} trials per gamma_c, seed 1, psi {s.psi:g}, {s.meta['campaign']['scenario']['num_slots']} slots; "
          f"slsqp from {s.meta['python_planners']['slsqp']['module']}."
          f"{s.meta['python_planners']['slsqp']['function']}")
    print(f"{'gamma_c_db':>10} {'scheme':>13} {'rmse_pos_m':>11} {'crb_true_m2':>12} "
          f"{'outage':>7} {'infeasible':>10} {'us_per_slot':>12}")
    for gamma in ("25", "38"):
        for scheme in ("slsqp", "maneuverable"):
            row = (s["scheme"] == scheme) & (s["slot"] == "all") & (s["snr_threshold_db"] == float(gamma))
            k = int(np.flatnonzero(row)[0])
            t = timing[(timing["scheme"] == scheme) & (timing["snr_threshold_db"] == float(gamma))]
            print(f"{gamma:>10} {scheme:>13} {s['rmse_pos_m'][k]:11.4f} {s['crb_true_m2'][k]:12.5f} "
                  f"{s['outage'][k]:7.4f} {int(s['infeasible_slots'][k]):10d} "
                  f"{np.mean(t['solve_us_mean']):12.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
