"""Planners written in Python (bisac.register_planner, bisac.SlotContext):
a planner that holds the UAVs reproduces `static` bit for bit; the context's
helpers against bisac.eval (the C++ evaluator behind `bisac eval`) and
closed forms; the returned value checked; a planner's exception stops the
run with the trial and slot added and writes nothing; 1 vs 2 threads."""

import json
import textwrap

import numpy as np
import pytest

import bisac
from conftest import SMOKE, interrupt_python_child, read_csv_columns

GAMMAS = (25, 38)  # 38 dB: slots where holding UAV-1 misses the SNR constraint


def held(ctx):
    return ctx.q1_prev, ctx.q2_prev


bisac.register_planner("held", held, description="q[n] = q[n-1] from Python")


def toward_target(ctx):
    """UAV-1 one full step toward u_hat (may break separation or SNR: scored)."""
    d = ctx.u_hat - ctx.q1_prev
    step = min(ctx.max_step_m, float(np.hypot(*d)))
    return ctx.q1_prev + step * d / max(np.hypot(*d), 1e-12), ctx.q2_prev


bisac.register_planner("toward_target_py", toward_target, description="UAV-1 toward u_hat")


def assert_traces_equal(a, b, skip=("solve_us",)):
    assert list(a) == list(b)
    for name in a:
        if name not in skip:
            assert np.array_equal(a[name], b[name], equal_nan=a[name].dtype.kind == "f"), name


@pytest.mark.parametrize("gamma", GAMMAS)
@pytest.mark.parametrize("seed, trial", [(1, 0), (7, 3)])
def test_held_planner_reproduces_static_trace(gamma, seed, trial):
    want = bisac.episode("static", gamma_c_db=gamma, seed=seed, trial=trial)
    got = bisac.episode("held", gamma_c_db=gamma, seed=seed, trial=trial)
    assert_traces_equal(got, want)
    if gamma == 38:  # the infeasible path (unmet, violation_m) is exercised
        assert (want["feasible"][1:] == 0).any()


def test_held_planner_reproduces_static_summary_and_trajectories(tmp_path):
    scenario = tmp_path / "c.toml"
    scenario.write_text('trials = 40\npsi = 3e-7\n[scenario]\nnum_slots = 12\n'
                        '[sweep]\nsnr_threshold_db = [25.0, 38.0]\n')
    want = bisac.run(scenario, schemes=["static"], out=tmp_path / "static")
    got = bisac.run(scenario, schemes=["held"], out=tmp_path / "held")
    assert set(got["scheme"]) == {"held"}
    for name in want:
        if name != "scheme":
            assert np.array_equal(got[name], want[name], equal_nan=want[name].dtype.kind == "f"), name
    a = read_csv_columns(tmp_path / "static" / "trajectories.csv")
    b = read_csv_columns(tmp_path / "held" / "trajectories.csv")
    assert list(a) == list(b)
    for name in a:
        if name not in ("scheme", "solve_us"):
            assert a[name] == b[name], name
    assert (np.array(a["feasible"], dtype=float) == 0).any()
    meta = json.loads((tmp_path / "held" / "meta.json").read_text())
    assert meta["python_planners"] == {"held": {"module": held.__module__, "function": "held",
                                                "robust": True,
                                                "description": "q[n] = q[n-1] from Python"}}
    assert got.meta["python_planners"] == meta["python_planners"]
    assert want.meta["python_planners"] == {}


def contexts(scheme_fn, scenario, slots=6, seed=2):
    """(ctx, its values) of every slot of one episode of scheme_fn."""
    seen = []

    def record(ctx):
        seen.append(ctx)
        return scheme_fn(ctx)

    bisac.register_planner("recorder", record)
    bisac.episode("recorder", seed=seed, scenario={"num_slots": slots, **scenario})
    assert [c.slot for c in seen] == list(range(2, slots + 1))
    return seen


@pytest.mark.parametrize("objective", ["crb", "pcrb"])
def test_objective_is_bisac_evals(objective):
    checked = 0
    for ctx in contexts(toward_target, {"objective": objective}):
        for q1, q2 in [(ctx.q1_prev, ctx.q2_prev), (ctx.q1_prev + (3.0, -4.0), ctx.q2_prev + (1, 2))]:
            want = bisac.eval(ctx.u_hat, q1, q2, eps=ctx.eps, objective=objective,
                              mpp=ctx.m_pred[:2, :2], scenario={"objective": objective})
            assert ctx.objective(q1, q2) == want["objective_value_m2"]
            assert ctx.objective(q1, q2) == want["pcrb_m2" if objective == "pcrb" else "crb_m2"]
            checked += 1
    assert checked == 10
    ctx = contexts(held, {})[0]
    assert ctx.objective(ctx.q1_prev, ctx.q2_prev) != ctx.objective(ctx.q1_prev + 1, ctx.q2_prev)


@pytest.mark.parametrize("gamma", GAMMAS)
def test_margins_and_violations_are_the_slot_evaluators(gamma):
    ctxs = contexts(toward_target, {"snr_threshold_db": gamma})
    rng = np.random.default_rng(5)
    for ctx in ctxs:
        assert ctx.max_step_m == 10.0 and ctx.d_min_m == 40.0
        assert ctx.m_pred.shape == (4, 4) and ctx.u_hat.shape == (2,)
        geo = bisac.eval(ctx.u_hat, ctx.q1_prev, ctx.q2_prev, eps=ctx.eps, gamma_c_db=gamma)
        r_max = geo["r_max_m"]  # None (JSON null) where no distance meets the constraint
        if r_max is None:
            assert np.isnan(ctx.robust_radius_m)
        else:
            assert ctx.robust_radius_m == r_max
        for _ in range(20):
            q1 = ctx.q1_prev + rng.normal(0, 12, 2)
            q2 = ctx.q2_prev + rng.normal(0, 12, 2)
            m, v = ctx.margins(q1, q2), ctx.violations(q1, q2)
            # Closed forms of the mobility and separation margins.
            assert m["mobility1_m"] == 10.0 - np.linalg.norm(q1 - ctx.q1_prev)
            assert m["mobility2_m"] == 10.0 - np.linalg.norm(q2 - ctx.q2_prev)
            assert m["separation_m"] == np.linalg.norm(q1 - q2) - 40.0
            # The SNR margin against bisac eval's r_max (the disc with this eps).
            r = np.linalg.norm(q1 - ctx.u_hat)
            if r_max is None:
                assert m["snr_m"] == -r
            else:
                assert m["snr_m"] == pytest.approx(r_max - r, rel=0, abs=1e-9)
            for name in ("mobility1_m", "mobility2_m", "separation_m", "snr_m"):
                assert v[name] == max(0.0, -m[name]), name
            ok = bisac.eval(ctx.u_hat, q1, q2, eps=ctx.eps, gamma_c_db=gamma)
            assert v["snr_met"] == ok["robust_snr_ok"]
            assert v["snr_margin_db"] == pytest.approx(ok["snr_worst_db"] - gamma, abs=1e-9)


def test_robust_radius_without_constraint_and_out_of_reach():
    assert contexts(held, {"snr_threshold_db": "off"})[0].robust_radius_m == float("inf")
    ctx = contexts(held, {"snr_threshold_db": 90})[0]
    assert np.isnan(ctx.robust_radius_m)
    assert ctx.violations(ctx.q1_prev, ctx.q2_prev)["snr_m"] == pytest.approx(
        np.linalg.norm(ctx.q1_prev - ctx.u_hat), abs=0)


def test_scoring_reports_a_missed_constraint():
    # UAV-1 jumps 30 m (the step is 10 m): every slot misses mobility by 20 m.
    def jump(ctx):
        return ctx.q1_prev + (30.0, 0.0), ctx.q2_prev

    bisac.register_planner("jump", jump)
    t = bisac.episode("jump", gamma_c_db="off", scenario={"num_slots": 5})
    assert list(t["feasible"]) == [1, 0, 0, 0, 0]
    assert list(t["unmet_constraint"][1:]) == ["mobility1"] * 4
    assert np.allclose(t["violation_m"][1:], 20.0, rtol=0, atol=1e-9)


def test_context_fields():
    ctxs = contexts(held, {"snr_threshold_db": 25}, slots=4, seed=3)
    trace = bisac.episode("held", seed=3, scenario={"num_slots": 4, "snr_threshold_db": 25})
    assert [c.slot for c in ctxs] == [2, 3, 4] and {c.trial for c in ctxs} == {0}
    for c in ctxs:
        k = c.slot - 1
        assert c.eps == trace["eps"][k] > 0
        assert list(c.u_hat) == [trace["xpred_m"][k], trace["ypred_m"][k]]
        assert c.m_pred[0, 0] == trace["mpp_xx_m2"][k] and c.m_pred[0, 1] == trace["mpp_xy_m2"][k]
        assert list(c.q1_prev) == [trace["q1x_m"][k - 1], trace["q1y_m"][k - 1]]
        assert c.scenario["num_slots"] == 4 and c.scenario["snr_threshold_db"] == 25
    # robust=False: eps = 0, as non_robust.
    bisac.register_planner("held_nr", held, robust=False)
    t = bisac.episode("held_nr", seed=3, scenario={"num_slots": 4, "snr_threshold_db": 25})
    assert (t["eps"] == 0).all()


def test_trial_and_threads():
    def trial_marker(ctx):
        assert ctx.trial in range(70)
        return toward_target(ctx)

    bisac.register_planner("trial_marker", trial_marker)
    one = bisac.run(SMOKE, trials=70, threads=1, schemes=["trial_marker", "maneuverable"])
    two = bisac.run(SMOKE, trials=70, threads=2, schemes=["trial_marker", "maneuverable"])
    for name in one:
        assert np.array_equal(one[name], two[name], equal_nan=one[name].dtype.kind == "f"), name
    # The same draws as maneuverable run alone.
    alone = bisac.run(SMOKE, trials=70, threads=2, schemes=["maneuverable"])
    rows = two["scheme"] == "maneuverable"
    assert np.array_equal(two["rmse_pos_m"][rows], alone["rmse_pos_m"])


def test_campaign_file_lists_a_python_planner(tmp_path):
    c = tmp_path / "c.toml"
    c.write_text('trials = 3\npsi = 3e-7\nschemes = ["held", "static"]\n[scenario]\nnum_slots = 6\n')
    s = bisac.run(c)
    assert sorted(set(s["scheme"])) == ["held", "static"]
    assert list(s.meta["python_planners"]) == ["held"]


@pytest.mark.parametrize("value", [
    None, (1.0, 2.0), ((1.0, 2.0), (3.0, float("nan"))), ((1.0, 2.0), (3.0,)),
    ((1.0, 2.0), (3.0, 4.0), (5.0, 6.0)), "ab", ((1.0, 2.0), ("x", 4.0)),
])
def test_bad_return_value_is_a_value_error(value, tmp_path):
    bisac.register_planner("bad_value", lambda ctx: value if ctx.slot == 3 else held(ctx))
    with pytest.raises(ValueError) as e:
        bisac.episode("bad_value", trial=4)
    assert str(e.value).startswith("planner 'bad_value' at trial 4, slot 3 returned ")
    with pytest.raises(ValueError, match="planner 'bad_value' at trial [0-9]+, slot 3 returned"):
        bisac.run(SMOKE, trials=3, schemes=["bad_value"], out=tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_numpy_and_list_returns_are_accepted():
    for fn in (lambda c: np.array([c.q1_prev, c.q2_prev]), lambda c: [list(c.q1_prev), list(c.q2_prev)]):
        bisac.register_planner("shape", fn)
        assert_traces_equal(bisac.episode("shape"), bisac.episode("static"))


class Boom(RuntimeError):
    pass


def test_exception_stops_the_run_and_writes_nothing(tmp_path):
    def boom(ctx):
        if ctx.trial == 37 and ctx.slot == 4:
            raise Boom("no plan here")
        return held(ctx)

    bisac.register_planner("boom", boom)
    for threads in (1, 2):
        with pytest.raises(Boom) as e:
            bisac.run(SMOKE, trials=100, threads=threads, schemes=["maneuverable", "boom"],
                      out=tmp_path / "out")
        assert str(e.value) == "no plan here"
        assert e.value.__notes__ == ["in bisac planner 'boom' at trial 37, slot 4"]
        assert not (tmp_path / "out").exists()
    with pytest.raises(Boom) as e:
        bisac.episode("boom", trial=37)
    assert e.value.__notes__ == ["in bisac planner 'boom' at trial 37, slot 4"]


def test_reregistering_replaces_and_builtins_are_refused():
    bisac.register_planner("cell", held, description="first")
    first = bisac.episode("cell")
    bisac.register_planner("cell", toward_target, description="second")
    assert bisac.schemes()["cell"] == "second"
    assert_traces_equal(bisac.episode("cell"), bisac.episode("toward_target_py"))
    assert not np.array_equal(first["q1x_m"], bisac.episode("cell")["q1x_m"])
    for name in ("static", "maneuverable", "geometric", "non_robust"):
        with pytest.raises(ValueError, match=f"name = '{name}': a built-in"):
            bisac.register_planner(name, held)
    with pytest.raises(ValueError, match="must be non-empty, of a-z, 0-9 and _"):
        bisac.register_planner("Bad-Name", held)
    with pytest.raises(TypeError, match="must be callable"):
        bisac.register_planner("not_callable", 42)
    assert "not_callable" not in bisac.schemes() and "Bad-Name" not in bisac.schemes()


def test_schemes_lists_builtins_and_registered():
    s = bisac.schemes()
    assert list(s)[:6] == ["static", "semi_dynamic_f1", "semi_dynamic_f2", "maneuverable",
                           "non_robust", "geometric"]
    assert s["held"] == "q[n] = q[n-1] from Python"
    assert s["maneuverable"] == "both UAVs by SCA (the letter's proposal)"


def test_unknown_scheme_in_schemes_override():
    with pytest.raises(ValueError, match="schemes: 'nowhere' is not a scheme label"):
        bisac.run(SMOKE, trials=2, schemes=["nowhere"])
    with pytest.raises(ValueError, match="schemes: must name at least one scheme"):
        bisac.run(SMOKE, trials=2, schemes=[])


CHILD = textwrap.dedent("""
    import sys, time, bisac
    def slow(ctx):
        time.sleep(0.01)
        return ctx.q1_prev, ctx.q2_prev
    bisac.register_planner("slow", slow)
    print("running", flush=True)
    try:
        bisac.episode("slow", scenario={"num_slots": 10000})
    except KeyboardInterrupt:
        print("KeyboardInterrupt", flush=True)
        sys.exit(3)
    print("finished", flush=True)
""")


def test_ctrl_c_interrupts_an_episode():
    # 10000 slots of 10 ms: 100 s; the episode stops at the next slot.
    returncode, stdout, stderr, waited_s = interrupt_python_child(CHILD, settle_s=0.5)
    assert returncode == 3, stderr
    assert stdout.strip() == "KeyboardInterrupt"
    assert waited_s < 5
