#!/usr/bin/env python3
"""`bisac report` on bad folders and bad set-ups: exit status 2 and one line saying what is wrong
(no summary.csv, shard or checkpoint folders, missing columns, another format_version, a
meta.json of another kind, an episode trace, no python3 with matplotlib, no package beside the
binary, --report with --shard), and the drawing without the compiled extension (the source
tree's python/, which has no _bisac).

    report_errors_test.py --bisac BUILD/montecarlo/bisac --source SOURCE --work SCRATCH
"""
import argparse
import csv
import json
import os
import shutil
import subprocess
import sys
import unittest

ARGS = None
CAMPAIGN = """name = "one"
trials = 2
seed = 5
psi = 3e-7
schemes = ["maneuverable"]
[scenario]
num_slots = 3
"""


def run(*cmd, env=None):
    return subprocess.run([str(c) for c in cmd], capture_output=True, text=True, timeout=600,
                          env=env)


class ReportErrors(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.work = ARGS.work
        shutil.rmtree(cls.work, ignore_errors=True)
        os.makedirs(cls.work)
        toml = os.path.join(cls.work, "one.toml")
        with open(toml, "w") as f:
            f.write(CAMPAIGN)
        cls.good = os.path.join(cls.work, "good")
        r = run(ARGS.bisac, "run", toml, "--out", cls.good, "--quiet")
        assert r.returncode == 0, r.stderr

    def folder(self, name):
        """A copy of the good campaign folder, without its report."""
        d = os.path.join(self.work, name)
        shutil.rmtree(d, ignore_errors=True)
        shutil.copytree(self.good, d, ignore=shutil.ignore_patterns("report"))
        return d

    def assert_refused(self, folder, *needles, env=None, bisac=None):
        r = run(bisac or ARGS.bisac, "report", folder, env=env)
        self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        line = r.stderr.strip().splitlines()[-1]
        self.assertTrue(line.startswith("bisac report: error: "), line)
        for n in needles:
            self.assertIn(n, line)
        self.assertFalse(os.path.exists(os.path.join(folder, "report", "index.html")), line)

    def test_the_good_folder_is_reported(self):
        d = self.folder("good_copy")
        r = run(ARGS.bisac, "report", d)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertTrue(os.path.isfile(os.path.join(d, "report", "index.html")))
        with open(os.path.join(d, "meta.json")) as f:
            self.assertEqual(json.load(f)["format_version"], 1)

    def test_no_such_folder(self):
        self.assert_refused(os.path.join(self.work, "absent"), "no such folder")

    def test_no_summary(self):
        d = os.path.join(self.work, "empty")
        os.makedirs(d, exist_ok=True)
        self.assert_refused(d, "no summary.csv", "bisac run")

    def test_shard_and_checkpoint_folders_are_named(self):
        d = os.path.join(self.work, "shards")
        os.makedirs(d, exist_ok=True)
        open(os.path.join(d, "shard-0-of-2.bisacshard"), "w").close()
        self.assert_refused(d, "no summary.csv", "shard files", "bisac merge")
        d = os.path.join(self.work, "checkpoint")
        os.makedirs(d, exist_ok=True)
        open(os.path.join(d, "checkpoint.bisackpt"), "w").close()
        self.assert_refused(d, "checkpoint", "--resume")

    def test_missing_columns_are_named(self):
        d = self.folder("columns")
        path = os.path.join(d, "summary.csv")
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
        drop = [rows[0].index("nees_se"), rows[0].index("coverage")]
        with open(path, "w", newline="") as f:
            csv.writer(f).writerows([[c for k, c in enumerate(r) if k not in drop] for r in rows])
        self.assert_refused(d, "missing column(s) nees_se, coverage")

    def test_another_format_version(self):
        d = self.folder("format2")
        path = os.path.join(d, "meta.json")
        with open(path) as f:
            meta = json.load(f)
        meta["format_version"] = 2
        with open(path, "w") as f:
            json.dump(meta, f)
        self.assert_refused(d, "format_version = 2", "reads format_version 1")

    def test_meta_of_another_kind(self):
        d = self.folder("calibration_json")
        with open(os.path.join(d, "meta.json"), "w") as f:
            json.dump({"psi": 3e-7, "iterations": []}, f)
        self.assert_refused(d, "not the meta.json of `bisac run`")
        d = self.folder("no_meta")
        os.remove(os.path.join(d, "meta.json"))
        self.assert_refused(d, "meta.json: missing")

    def test_an_episode_trace_is_not_a_summary(self):
        d = self.folder("trace")
        shutil.copy(os.path.join(d, "trajectories.csv"), os.path.join(d, "summary.csv"))
        self.assert_refused(d, "an episode trace")

    def test_a_truncated_row(self):
        d = self.folder("truncated")
        path = os.path.join(d, "summary.csv")
        with open(path) as f:
            text = f.read()
        with open(path, "w") as f:
            f.write(text[:text.rfind(",")] + "\n")
        self.assert_refused(d, "summary.csv:", "values, the header has")

    def test_no_python_with_matplotlib(self):
        # A python3 without its site-packages (-S): matplotlib cannot be imported.
        wrapper = os.path.join(self.work, "python-without-site")
        with open(wrapper, "w") as f:
            f.write(f"#!/bin/sh\nexec {sys.executable} -S \"$@\"\n")
        os.chmod(wrapper, 0o755)
        env = dict(os.environ, BISAC_PYTHON=wrapper)
        self.assert_refused(self.folder("nompl"), "matplotlib is missing", wrapper, env=env)
        env = dict(os.environ, BISAC_PYTHON=os.path.join(self.work, "absent-python"))
        self.assert_refused(self.folder("nopython"), "BISAC_PYTHON", "not an executable", env=env)

    def test_no_package_beside_the_binary(self):
        bindir = os.path.join(self.work, "lonely", "bin")
        os.makedirs(bindir, exist_ok=True)
        lonely = os.path.join(bindir, "bisac")
        shutil.copy(ARGS.bisac, lonely)
        self.assert_refused(self.folder("nopackage"), "the Python package bisac", "is missing",
                            os.path.join(self.work, "lonely", "python"), bisac=lonely)

    def test_report_is_refused_with_a_shard(self):
        toml = os.path.join(self.work, "one.toml")
        r = run(ARGS.bisac, "run", toml, "--shard", "0/2", "--report",
                "--out", os.path.join(self.work, "sharded"))
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("--report: not with --shard", r.stderr)

    def test_python_module_draws_without_the_extension(self):
        src = os.path.join(ARGS.source, "python")
        self.assertFalse([n for n in os.listdir(os.path.join(src, "bisac")) if n.endswith(".so")])
        d = self.folder("no_extension")
        env = dict(os.environ, PYTHONPATH=src)
        r = run(sys.executable, "-m", "bisac.report", d, env=env)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(d, "report", "figures.json")) as f:
            names = [e["name"] for e in json.load(f)["figures"]]
        self.assertEqual(names, ["slots_p01"])  # no sweep: the per-slot figure only
        r = run(sys.executable, "-m", "bisac.report", os.path.join(self.work, "absent"), env=env)
        self.assertEqual(r.returncode, 2)
        self.assertIn("python3 -m bisac.report: error: ", r.stderr)

    def test_python_module_says_matplotlib_is_missing(self):
        env = dict(os.environ, PYTHONPATH=os.path.join(ARGS.source, "python"))
        r = run(sys.executable, "-S", "-m", "bisac.report", self.folder("module_nompl"), env=env)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("python3 -m bisac.report: error: matplotlib is missing", r.stderr)

    def test_three_keys_give_one_figure_per_value_of_the_third(self):
        toml = os.path.join(self.work, "three.toml")
        with open(toml, "w") as f:
            f.write(CAMPAIGN + "[sweep]\ntx_power_dbm = [35, 40]\ntracker = [\"ekf\", \"iekf\"]\n"
                    "objective = [\"crb\", \"pcrb\"]\nnum_tx_antennas = [16]\n")
        d = os.path.join(self.work, "three")
        r = run(ARGS.bisac, "run", toml, "--out", d, "--quiet")
        self.assertEqual(r.returncode, 0, r.stderr)
        code = ("import sys; from bisac.report import Folder; from bisac.report.figures import "
                "sweep_layouts, Axis; f = Folder.load(sys.argv[1]); "
                "print(repr([(x, p, sorted(r.items())) for x, p, r in sweep_layouts(f)])); "
                "print(repr(Axis('tx_power_dbm', ['off', '35', '40']).labels()))")
        r = run(sys.executable, "-c", code, d, env=dict(os.environ, PYTHONPATH=os.path.join(
            ARGS.source, "python")))
        self.assertEqual(r.returncode, 0, r.stderr)
        layouts, labels = (eval(line) for line in r.stdout.strip().splitlines())
        one = [("num_tx_antennas", "16")]  # a key of one value: fixed, in no name
        self.assertEqual(layouts, [
            ("tx_power_dbm", "tracker", [("num_tx_antennas", "16"), ("objective", "crb")]),
            ("tx_power_dbm", "tracker", [("num_tx_antennas", "16"), ("objective", "pcrb")]),
            ("tracker", "tx_power_dbm", one + [("objective", "crb")]),
            ("tracker", "tx_power_dbm", one + [("objective", "pcrb")]),
            ("objective", "tx_power_dbm", one + [("tracker", "ekf")]),
            ("objective", "tx_power_dbm", one + [("tracker", "iekf")])])
        self.assertEqual(labels, ["off", "35", "40"])


def main():
    global ARGS
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bisac", required=True)
    ap.add_argument("--source", required=True)
    ap.add_argument("--work", required=True)
    ARGS, rest = ap.parse_known_args()
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)


if __name__ == "__main__":
    main()
