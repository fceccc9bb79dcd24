"""bisac.tracker_update against the update written out here in numpy from the
model's equations (docs/model.md section 2: the EKF's eq. 13-15 in Joseph form,
the UKF's scaled sigma points), R = diag(d^4 / kappa) at the prediction; and
tracker= on bisac.episode and bisac.run as the scenario field and --tracker."""

import numpy as np
import pytest

import bisac
from conftest import assert_columns_equal, cli, read_csv_columns

H = 50.0
# kappa = G Pt Nt Nr |xi|^2 / (c^2 a_tau^2 sigma_r^2) of the paper scenario [1/m^2].
KAPPA = 10 * 10 * 256 * 1e-6 / (299792458.0 ** 2 * 1.2e-7 ** 2 * 1e-14)
Q1, Q2 = np.array([140.0, 100.0]), np.array([120.0, 200.0])
MEAN = np.array([103.5355, 103.5355, 7.071, 7.071])
COV = np.array([[2.125, 0, .25, 0], [0, 2.125, 0, .25], [.25, 0, 1, 0], [0, .25, 0, 1]])
Y = np.array([62.3, 110.1])


def ranges(x):
    return np.array([np.sqrt(np.sum((x[:2] - q) ** 2) + H * H) for q in (Q1, Q2)])


def r_at(x):
    return np.diag(ranges(x) ** 4 / KAPPA)


def ekf(mean, cov, y):
    d = ranges(mean)
    e = np.zeros((2, 4))
    e[0, :2], e[1, :2] = (mean[:2] - Q1) / d[0], (mean[:2] - Q2) / d[1]
    r = r_at(mean)
    s = e @ cov @ e.T + r
    k = cov @ e.T @ np.linalg.inv(s)
    ike = np.eye(4) - k @ e
    return mean + k @ (y - d), ike @ cov @ ike.T + k @ r @ k.T, y - d, s


def ukf(mean, cov, y, alpha=1.0, beta=2.0, kappa=0.0):
    n = 4
    lam = alpha ** 2 * (n + kappa) - n
    l = np.linalg.cholesky((n + lam) * cov)
    chi = [mean] + [mean + l[:, i] for i in range(n)] + [mean - l[:, i] for i in range(n)]
    wm = np.full(2 * n + 1, 0.5 / (n + lam))
    wc = wm.copy()
    wm[0] = lam / (n + lam)
    wc[0] = wm[0] + 1 - alpha ** 2 + beta
    ys = np.array([ranges(c) for c in chi])
    y_hat = wm @ ys
    s = sum(w * np.outer(v - y_hat, v - y_hat) for w, v in zip(wc, ys)) + r_at(mean)
    c = sum(w * np.outer(x - mean, v - y_hat) for w, x, v in zip(wc, chi, ys))
    k = c @ np.linalg.inv(s)
    m = cov - k @ s @ k.T
    return mean + k @ (y - y_hat), 0.5 * (m + m.T), y - y_hat, s


@pytest.mark.parametrize("name, reference, params", [
    ("ekf", ekf, {}), ("ukf", ukf, {}),
    ("ukf", ukf, {"alpha": 0.5, "beta": 0.0, "kappa": 1.0})])
def test_update_equals_the_equations(name, reference, params):
    scenario = {f"ukf_{k}": v for k, v in params.items()} or None
    got = bisac.tracker_update(name, MEAN, COV, Y, Q1, Q2, scenario=scenario)
    mean, cov, innovation, s = reference(MEAN, COV, Y, **params)
    np.testing.assert_allclose(got["mean"], mean, rtol=0, atol=1e-10)
    np.testing.assert_allclose(got["cov"], cov, rtol=0, atol=1e-12)
    np.testing.assert_allclose(got["innovation_m"], innovation, rtol=0, atol=1e-10)
    np.testing.assert_allclose(got["innovation_cov_m2"], s, rtol=0, atol=1e-12)
    assert got["iterations"] == 1
    assert got["mean"].shape == (4,) and got["cov"].shape == (4, 4)


def test_iekf_reaches_the_map_stationary_point():
    # The IEKF's fixed point: the gradient of the MAP cost
    # (x - m)^T M^-1 (x - m) + (y - e(x))^T R^-1 (y - e(x)), R at the prediction, vanishes.
    got = bisac.tracker_update("iekf", MEAN, COV, Y, Q1, Q2, scenario={"iekf_iterations": 50})
    x = got["mean"]
    d = ranges(x)
    e = np.zeros((2, 4))
    e[0, :2], e[1, :2] = (x[:2] - Q1) / d[0], (x[:2] - Q2) / d[1]
    grad = np.linalg.solve(COV, x - MEAN) - e.T @ np.linalg.solve(r_at(MEAN), Y - d)
    assert np.max(np.abs(grad)) < 1e-6
    assert 1 < got["iterations"] < 50


def test_bad_input_is_a_value_error():
    with pytest.raises(ValueError, match="tracker = 'kalman': must be \"ekf\", \"iekf\" or \"ukf\""):
        bisac.tracker_update("kalman", MEAN, COV, Y, Q1, Q2)
    with pytest.raises(ValueError, match="cov: must have shape"):
        bisac.tracker_update("ekf", MEAN, COV[:2, :2], Y, Q1, Q2)
    with pytest.raises(ValueError, match="cov: must be a symmetric positive definite"):
        bisac.tracker_update("ekf", MEAN, -COV, Y, Q1, Q2)
    with pytest.raises(ValueError, match="ukf_kappa"):
        bisac.tracker_update("ukf", MEAN, COV, Y, Q1, Q2, scenario={"ukf_kappa": -4.0})


def test_episode_tracker_is_the_scenario_field_and_the_option(tmp_path):
    py = bisac.episode("maneuverable", seed=2, tracker="ukf")
    field = bisac.episode("maneuverable", seed=2, scenario={"tracker": "ukf"})
    for name in py:
        if name != "solve_us":
            np.testing.assert_array_equal(py[name], field[name], err_msg=name)
    cli("episode", "--seed", "2", "--tracker", "ukf", "--trace", str(tmp_path / "t.csv"))
    assert_columns_equal(py, read_csv_columns(tmp_path / "t.csv"), skip=("solve_us",))
    ekf_run = bisac.episode("maneuverable", seed=2)
    assert not np.array_equal(ekf_run["xhat_m"], py["xhat_m"])


def test_run_tracker_sets_every_point(tmp_path):
    import os
    campaign = os.path.join(os.environ["BISAC_SOURCE_DIR"], "montecarlo", "campaigns", "smoke.toml")
    got = bisac.run(campaign, trials=4, tracker="ukf")
    assert got.meta["campaign"]["scenario"]["tracker"] == "ukf"
    with pytest.raises(ValueError, match="--tracker = 'kalman'"):
        bisac.run(campaign, trials=4, tracker="kalman")
