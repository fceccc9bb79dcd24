#!/usr/bin/env python3
"""The cost of a Python planner: a planner that returns ctx.q1_prev,
ctx.q2_prev (the `static` scheme's positions, so the episodes are the same)
against `static` itself, in one process, on the same campaign and draws.

Each repetition runs the campaign once with each scheme (alternating, so load
drifts hit both) and times bisac.run; the per-slot cost is the wall time over
trials x (num_slots - 1) planned slots. Prints the medians of the wall time
and of the process's CPU time (which a loaded machine inflates less) and
their differences: the overhead per slot of calling Python (GIL,
SlotContext, the call, the check of the returned value and the scoring).

    PYTHONPATH=build/python /usr/bin/python3 bench/python_planner_overhead.py [--reps 9] [--trials 400] [--threads 1]
"""

import argparse
import os
import statistics
import sys
import tempfile
import time

import bisac

CAMPAIGN = """
trials = {trials}
seed = 1
psi = 3e-7
schemes = ["static"]
[scenario]
num_slots = {slots}
snr_threshold_db = 25.0
"""


def held(ctx):
    return ctx.q1_prev, ctx.q2_prev


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reps", type=int, default=9)
    parser.add_argument("--trials", type=int, default=400)
    parser.add_argument("--slots", type=int, default=50)
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()
    bisac.register_planner("held_py", held, description="q[n] = q[n-1], in Python")
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "overhead.toml")
        with open(path, "w") as f:
            f.write(CAMPAIGN.format(trials=args.trials, slots=args.slots))
        planned = args.trials * (args.slots - 1)
        times = {"static": [], "held_py": []}  # wall time per slot [us]
        cpu = {"static": [], "held_py": []}    # this process's CPU time per slot [us]
        for _ in range(args.reps):
            for scheme in times:
                start, start_cpu = time.perf_counter(), time.process_time()
                bisac.run(path, threads=args.threads, schemes=[scheme])
                times[scheme].append((time.perf_counter() - start) / planned * 1e6)
                cpu[scheme].append((time.process_time() - start_cpu) / planned * 1e6)
    med = {k: statistics.median(v) for k, v in times.items()}
    med_cpu = {k: statistics.median(v) for k, v in cpu.items()}
    print(f"{args.trials} trials x {args.slots - 1} planned slots, {args.threads} thread(s), "
          f"{args.reps} repetitions, load {open('/proc/loadavg').read().split()[0]}")
    for k, v in times.items():
        print(f"  {k:8s} median {med[k]:7.2f} us/slot wall (min {min(v):.2f}, max {max(v):.2f}), "
              f"{med_cpu[k]:7.2f} us/slot CPU")
    print(f"  Python planner overhead: {med['held_py'] - med['static']:.2f} us/slot wall, "
          f"{med_cpu['held_py'] - med_cpu['static']:.2f} us/slot CPU (budget 10 us)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
