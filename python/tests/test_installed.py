"""From an installed (and moved) prefix: `cmake --install` the build into a
temporary prefix, move the prefix, import bisac from its site-packages in a
fresh interpreter, register a Python planner and run an episode and a
campaign with it: the planner that holds the UAVs reproduces `static`."""

import os
import shutil
import subprocess
import sys
import textwrap

BUILD_DIR = os.environ.get("BISAC_BUILD_DIR", "build")

CHILD = textwrap.dedent("""
    import sys
    import numpy as np
    import bisac
    assert bisac.__file__.startswith(sys.argv[1]), bisac.__file__
    bisac.register_planner("held", lambda ctx: (ctx.q1_prev, ctx.q2_prev), description="hold")
    a, b = bisac.episode("held", gamma_c_db=38), bisac.episode("static", gamma_c_db=38)
    for name in a:
        if name != "solve_us":
            assert np.array_equal(a[name], b[name], equal_nan=a[name].dtype.kind == "f"), name
    s = bisac.run(sys.argv[2], trials=3, schemes=["held", "static"])
    assert s.meta["python_planners"]["held"]["description"] == "hold"
    held, static = s["scheme"] == "held", s["scheme"] == "static"
    assert np.array_equal(s["crb_true_m2"][held], s["crb_true_m2"][static])
    print("ok", bisac.schemes()["held"])
""")


def test_python_planner_from_a_moved_install_prefix(tmp_path):
    prefix = tmp_path / "prefix"
    done = subprocess.run(["cmake", "--install", BUILD_DIR, "--prefix", str(prefix)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    moved = tmp_path / "moved"
    shutil.move(str(prefix), str(moved))
    site = list(moved.glob("lib/python*/site-packages"))
    assert len(site) == 1, list(moved.rglob("bisac"))
    campaign = os.path.join(os.environ.get("BISAC_SOURCE_DIR", os.getcwd()),
                            "montecarlo", "campaigns", "smoke.toml")
    env = {**os.environ, "PYTHONPATH": str(site[0])}
    done = subprocess.run([sys.executable, "-c", CHILD, str(site[0]), campaign], env=env,
                          capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "ok hold"
