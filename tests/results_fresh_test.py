#!/usr/bin/env python3
"""results/ is what the code computes: recomputes every committed campaign
with the built binary and redraws every table and figure, then compares.

- Campaigns are discovered from results/**/meta.json: each is run again as
  `bisac run SOURCE --trials T --seed S` (SOURCE, T and S from its meta.json:
  the campaign file and the command-line overrides it records) into a
  temporary copy of results/, and its summary.csv (and trials.csv) must be
  byte-identical; trajectories.csv too, but for its wall-time column
  solve_us; meta.json's deterministic part (the campaign as run, every point's
  psi and calibration, psi_used, the statistics) must be equal.
- The main command's other outputs (results/episodes/*.csv,
  results/paper/convergence.csv) are recomputed by the commands
  scripts/run.sh runs (EXTRA_COMMANDS below), solve_us aside.
- The figure and table scripts that scripts/run.sh runs ("$PY" results/*.py
  lines) are run on the recomputed data, and every file they write
  (tables.md, tables/*.csv, *.tex, *.md, figures/*.png, *.pdf) must be the
  committed one, byte for byte; every committed table and figure must be
  written by one of them (no orphan).
- Every number results/README_NUMBERS (README_CLAIMS below) says the README
  quotes from a table must be in README.md, and be that table's value.

Too long for the test command (EXCLUDED, each named in results/README.md
with the command that checks it): results/scale (1e6 trials) and
results/bench (benchmarks, machine-specific).

    python3 tests/results_fresh_test.py --bisac build/montecarlo/bisac \
        [--work DIR] [--keep] [--campaign scale/million]   (from the repository root)
"""

import argparse
import concurrent.futures
import csv
import glob
import io
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RESULTS = os.path.join(ROOT, "results")

# results/ folders that hold a meta.json but are too long to recompute here,
# with the command that checks them (also in results/README.md).
EXCLUDED = {
    "scale": "the million-trial scale run (1e6 trials x 10 slots x 5 schemes x 2 points, 19 min "
             "on 2 cores): --campaign scale/million",
    "bench": "benchmarks (machine-specific timings): bash bench/run_benchmarks.sh, "
             "bash bench/run_peers.sh",
    "lookahead": "the receding-horizon campaign (40 trials: 18 min on 2 cores, K = 10 slots "
                 "take 50 ms each): --campaign lookahead, then results/plot_lookahead.py",
}

# Tables and figures drawn from an EXCLUDED campaign by a script that scripts/run.sh does not
# run (results/README.md, "Not written by the main command"): not expected from run.sh.
EXCLUDED_OUTPUTS = ("tables/lookahead.", "figures/lookahead.")

# The main command's outputs that are not campaigns (scripts/run.sh), as
# (output under results/, bisac arguments with OUT for the output path).
EXTRA_COMMANDS = [
    (f"episodes/{name}.csv", ["episode", "--scheme", *scheme.split(), "--seed", "1", "--trace", "OUT"])
    for name, scheme in [("static", "static"), ("semi_dynamic_f1", "semi_dynamic --fixed f1"),
                         ("semi_dynamic_f2", "semi_dynamic --fixed f2"),
                         ("maneuverable", "maneuverable"), ("non_robust", "non_robust")]
] + [("paper/convergence.csv", ["convergence", "--pt-dbm", "30,35,40,45", "--slot", "2",
                                "--seed", "1", "--out", "OUT"])]

# meta.json keys that vary from run to run (wall times, threads, build).
META_VOLATILE = {"wall_time_s", "calibration_wall_time_s", "threads", "git_commit", "build_id",
                 "versions"}
# CSV columns that are wall time.
WALL_COLUMNS = {"solve_us"}


class Failure(AssertionError):
    pass


def read(path, mode="r"):
    with open(path, mode) as f:
        return f.read()


def without_columns(text, columns):
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        return rows
    keep = [i for i, name in enumerate(rows[0]) if name not in columns]
    return [[r[i] for i in keep if i < len(r)] for r in rows]


def deterministic_meta(meta):
    m = {k: v for k, v in meta.items() if k not in META_VOLATILE}
    m["campaign"] = {k: v for k, v in m.get("campaign", {}).items() if k != "output"}
    m["points"] = [{k: v for k, v in p.items() if k != "wall_s"} for p in m.get("points", [])]
    return m


def with_committed_provenance(committed, path):
    """Gives the recomputed meta.json the committed one's commit, wall times,
    threads, build and versions (the figures and tables print them), so that
    what the scripts then write differs from the committed files only where
    the numbers do."""
    fresh = json.loads(read(path))
    for k in META_VOLATILE:
        if k in committed:
            fresh[k] = committed[k]
        else:
            fresh.pop(k, None)
    for p, q in zip(fresh.get("points", []), committed.get("points", [])):
        if "wall_s" in q:
            p["wall_s"] = q["wall_s"]
    with open(path, "w") as f:
        json.dump(fresh, f, indent=2, sort_keys=True)


def campaigns():
    """(name, meta) of every results/NAME/meta.json, and the excluded ones."""
    found, excluded = [], []
    for path in sorted(glob.glob(os.path.join(RESULTS, "**", "meta.json"), recursive=True)):
        rel = os.path.relpath(os.path.dirname(path), RESULTS)
        top = rel.split(os.sep)[0]
        if top in EXCLUDED:
            excluded.append(rel)
        elif rel == ".":
            raise Failure("results/meta.json: a campaign must be a folder under results/")
        else:  # results/NAME or a group of runs, results/NAME/RUN (guarantee/point-seed101)
            found.append((rel, json.loads(read(path))))
    return found, excluded


def run(cmd, what):
    start = time.monotonic()
    p = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        raise Failure(f"{what}: {shlex.join(cmd)} exited {p.returncode}:\n{p.stderr[-2000:]}")
    return time.monotonic() - start


def compare_campaign(name, meta, fresh):
    errors = []
    committed = os.path.join(RESULTS, name)
    for f in ("summary.csv", "trials.csv"):
        if os.path.exists(os.path.join(committed, f)) or os.path.exists(os.path.join(fresh, f)):
            a, b = os.path.join(committed, f), os.path.join(fresh, f)
            if not (os.path.exists(a) and os.path.exists(b) and read(a, "rb") == read(b, "rb")):
                errors.append(f"results/{name}/{f} is not what the code computes now")
    a, b = os.path.join(committed, "trajectories.csv"), os.path.join(fresh, "trajectories.csv")
    if os.path.exists(a) and without_columns(read(a), WALL_COLUMNS) != without_columns(read(b), WALL_COLUMNS):
        errors.append(f"results/{name}/trajectories.csv (solve_us aside) is not what the code computes now")
    if deterministic_meta(meta) != deterministic_meta(json.loads(read(os.path.join(fresh, "meta.json")))):
        errors.append(f"results/{name}/meta.json (timing, threads and build aside) differs from a new run's")
    return errors


def script_commands():
    """The "$PY" results/*.py commands of scripts/run.sh, as argument lists."""
    out = []
    for line in read(os.path.join(ROOT, "scripts", "run.sh")).splitlines():
        words = shlex.split(line, comments=True)
        if len(words) >= 2 and words[0] == "$PY" and re.fullmatch(r"results/\w+\.py", words[1]):
            out.append(words[1:])
    if not out:
        raise Failure("scripts/run.sh runs no results/*.py script")
    return out


def relocated(args, tmp_results):
    """The script's results/... arguments moved to the temporary results/."""
    out = [os.path.join(ROOT, args[0])]
    for a in args[1:]:
        if a == "results" or a.startswith("results/"):
            a = os.path.join(tmp_results, a[len("results/"):] if a != "results" else "")
        out.append(a)
    return out


def written_outputs(tree):
    """Tables and figures under a results/ tree (relative paths)."""
    files = set()
    for pattern in ("tables.md", "tables/*", "figures/*"):
        files |= {os.path.relpath(p, tree) for p in glob.glob(os.path.join(tree, pattern))}
    return files


def compare_outputs(tmp_results):
    errors = []
    fresh, committed = written_outputs(tmp_results), written_outputs(RESULTS)
    for rel in sorted(fresh):
        a = os.path.join(RESULTS, rel)
        if not os.path.exists(a):
            errors.append(f"results/{rel} is written by the scripts but not committed")
        elif read(a, "rb") != read(os.path.join(tmp_results, rel), "rb"):
            errors.append(f"results/{rel} is not what its script writes from the recomputed data")
    for rel in sorted(committed - fresh):
        if rel.startswith(EXCLUDED_OUTPUTS):
            continue
        errors.append(f"results/{rel} is committed but no script of scripts/run.sh writes it")
    return errors


# --- README numbers ---------------------------------------------------------
# The README quotes numbers as the Markdown tables print them (results/tables.md,
# results/tables/planners.md); each is checked there.

def markdown_tables(path):
    """{heading: [row dict by header]} of every table of a Markdown file."""
    tables, heading, header = {}, None, None
    for line in read(path).splitlines():
        if line.startswith("#"):
            heading, header = line.lstrip("#").strip(), None
        elif line.startswith("|") and heading is not None:
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if header is None:
                header = cells
                tables[heading] = []
            elif not all(set(c) <= set("-:") for c in cells):
                tables[heading].append(dict(zip(header, cells)))
    return tables


def printed(tables, heading, key, column):
    """The cell of `column` in the row whose first cells are `key` (a tuple),
    in the table whose heading starts with `heading`."""
    found = [t for h, t in tables.items() if h.startswith(heading)]
    if len(found) != 1:
        raise Failure(f"{len(found)} tables headed {heading!r}")
    rows = [r for r in found[0] if tuple(list(r.values())[:len(key)]) == key]
    if len(rows) != 1 or column not in rows[0]:
        raise Failure(f"table {heading!r}: no single row {key} with a column {column!r}")
    return rows[0][column]


def readme_claims():
    """(text README.md must contain, what it is) for every number it quotes from a table."""
    md = markdown_tables(os.path.join(RESULTS, "tables.md"))
    md.update(markdown_tables(os.path.join(RESULTS, "tables", "planners.md")))
    claims = []
    g25 = "Per scheme, γc = 25 dB"
    cols = ["RMSE pos [m]", "√PCRB [m]", "mean CRB(u) [m²]", "outage", "ANEES"]
    for s in ("static", "semi_dynamic_f1", "semi_dynamic_f2", "maneuverable", "non_robust"):
        row = " | ".join([s] + [printed(md, g25, (s,), c) for c in cols])
        claims.append((f"| {row} ", f"the 25 dB table's {s} row (results/tables.md)"))
    claims.append((f"| {printed(md, g25, ('static',), 'ANEES')} "
                   f"({printed(md, g25, ('static',), 'diverged trials')} trials diverge)",
                   "the static scheme's diverged trials at 25 dB (results/tables.md)"))
    ep = "One episode per scheme, seed 1"
    crb = "mean CRB(u) [m²]"
    claims.append(("maneuverable {} m² < semi_dynamic_f1 {} m² < semi_dynamic_f2 {} m² < static {} m²".format(
        *(printed(md, ep, (s,), crb) for s in ("maneuverable", "semi_dynamic_f1", "semi_dynamic_f2",
                                               "static"))), "the seed-1 episodes' mean CRB(u)"))
    it = ", ".join(f"{s} {printed(md, ep, (s,), 'SCA iterations per slot (mean)')} "
                   f"(max {printed(md, ep, (s,), 'SCA iterations per slot (max)')})"
                   for s in ("maneuverable", "semi_dynamic_f1", "semi_dynamic_f2"))
    claims.append((it, "the seed-1 episodes' SCA iterations per slot"))
    pl = "Planners"
    dm = "dMSE pcrb-crb [m²]"
    f2_25 = ("semi_dynamic_f2", "25", "pcrb")
    claims.append((f"semi_dynamic_f2 at 25 dB (+{printed(md, pl, f2_25, dm)} m², "
                   f"{printed(md, pl, f2_25, 'infeasible slots')} of 29000 slots infeasible against "
                   f"{printed(md, pl, ('semi_dynamic_f2', '25', 'crb'), 'infeasible slots')}",
                   "the pcrb penalty of semi_dynamic_f2 at 25 dB (results/tables/planners.md)"))
    claims.append((f"(f2: {printed(md, pl, ('semi_dynamic_f2', '38', 'pcrb'), dm)} m²)".replace("-", "−", 1),
                   "the pcrb gain of semi_dynamic_f2 at 38 dB (results/tables/planners.md)"))
    claims.append((f"the prior is ~2 % of its information: "
                   f"{printed(md, pl, ('maneuverable', '38', 'pcrb'), dm)} m² at 38 dB",
                   "the maneuverable pcrb - crb difference at 38 dB (results/tables/planners.md)"))
    psi = dict(re.findall(r"snr_threshold_db = (\S+): (\S+) \(coverage",
                          read(os.path.join(RESULTS, "tables.md"))))
    if psi.get("20") == psi.get("25") == psi.get("30"):
        claims.append((f"ψ = {psi['30']} up to 30 dB (2 iterations from 3e-7), {psi['35']} at 35 dB, "
                       f"{psi['38']} at 38 dB, {psi['40']} at 40 dB",
                       "the calibrated ψ per operating point (results/tables.md)"))
    else:
        claims.append(("ψ is not one value up to 30 dB", "the calibrated ψ (results/tables.md)"))
    return claims


def check_readme():
    text = " ".join(read(os.path.join(ROOT, "README.md")).split())  # line breaks as spaces
    return [f"README.md does not quote {what} as its table holds it: want {want!r}"
            for want, what in readme_claims() if " ".join(want.split()) not in text]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bisac", required=True)
    ap.add_argument("--python", default=sys.executable, help="for the figure and table scripts")
    ap.add_argument("--work", default=None, help="temporary results/ tree (default: a new temp dir)")
    ap.add_argument("--keep", action="store_true", help="keep the temporary tree")
    ap.add_argument("--readme-only", action="store_true", help="only the README numbers")
    ap.add_argument("--campaign", action="append", default=[],
                    help="only this campaign (a folder under results/, e.g. scale/million; "
                         "excluded ones too), no table or figure")
    a = ap.parse_args()
    errors = check_readme()
    if a.readme_only:
        return report(errors)
    work = a.work or tempfile.mkdtemp(prefix="bisac-results-fresh-")
    tmp_results = os.path.join(work, "results")
    shutil.rmtree(tmp_results, ignore_errors=True)
    os.makedirs(tmp_results)
    os.symlink(os.path.join(RESULTS, "bench"), os.path.join(tmp_results, "bench"))  # not recomputed
    found, excluded = campaigns()
    if a.campaign:
        found = [(n, json.loads(read(os.path.join(RESULTS, n, "meta.json")))) for n in a.campaign]
    print(f"campaigns: {', '.join(n for n, _ in found)}; excluded: {', '.join(excluded) or 'none'}")
    for name, meta in found:
        c = meta["campaign"]
        out = os.path.join(tmp_results, name)
        cmd = [a.bisac, "run", c["source"], "--trials", str(meta["trials"]), "--seed",
               str(meta["seed"]), "--out", out, "--quiet", "--checkpoint-every", "0", "--threads", "2"]
        print(f"  {name}: {shlex.join(cmd[1:])}: {run(cmd, name):.1f} s", flush=True)
        errors += compare_campaign(name, meta, out)
        with_committed_provenance(meta, os.path.join(out, "meta.json"))
    if a.campaign:
        return report(errors)
    for rel, args in EXTRA_COMMANDS:
        out = os.path.join(tmp_results, rel)
        os.makedirs(os.path.dirname(out), exist_ok=True)
        run([a.bisac] + [out if x == "OUT" else x for x in args], rel)
        if without_columns(read(os.path.join(RESULTS, rel)), WALL_COLUMNS) != \
                without_columns(read(out), WALL_COLUMNS):
            errors.append(f"results/{rel} is not what `bisac {shlex.join(args)}` computes now")
    # The scripts are single-threaded and independent (each writes its own files): two at a time.
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        jobs = [(args[0], pool.submit(run, [a.python] + relocated(args, tmp_results), args[0]))
                for args in script_commands()]
        for script, job in jobs:
            print(f"  {script}: {job.result():.1f} s", flush=True)
    errors += compare_outputs(tmp_results)
    if not a.keep and a.work is None:
        shutil.rmtree(work, ignore_errors=True)
    return report(errors)


def report(errors):
    for e in errors:
        print("FAIL: " + e)
    if errors:
        print("results/ is stale: regenerate it with `bash scripts/run.sh` (results/README.md)")
        return 1
    print("results/ is what the code computes")
    return 0


if __name__ == "__main__":
    sys.exit(main())
