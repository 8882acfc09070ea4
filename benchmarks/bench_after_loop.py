"""Where a `tvblf run`'s wall time goes around its loop, for one or more source trees side by side.

    nice python benchmarks/bench_after_loop.py [--repeats 6] [--duration 200] [--log-every 1] NAME=TREE ...
    e.g. nice python benchmarks/bench_after_loop.py before=/tmp/tree-a3bd874 after=/work/main

Per repeat and variant (the variants' order alternates between repeats), one child process of that tree
(``PYTHONPATH=TREE``, run from /tmp) runs fig1 once for 0.5 s (compilation, caches) and then for ``--duration`` s
through ``driver.run``, and reports the time before the loop (building the plant), the loop (``simulate``), after
the loop (attributes, the last chunks, the task/ group when it was computed there, the rename) and the process's
CPU time over the run. Printed per variant: the medians and ranges. Issue 25's task/ group used to be computed
after the loop (0.2-0.3 s of a 200 s run at one row per step on a quiet machine, the whole of issue 18's margin);
it is now computed on the log writer's thread during the loop, so "after" shows what is left, and "loop" whether
the loop paid for it instead (it does when no second core is free: on a loaded machine, compare the CPU time).
bench_process.py measures the whole process's marginal step (issue 18's figure).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CHILD = r"""
import sys, time
from pathlib import Path
from tvblf_cli.scenario import load_scenario
from tvblf_cli.sim import driver
scenario, duration, log_every, out = sys.argv[1:5]
marks = {}
simulate = driver.simulate
def timed(*a, **k):
    marks["s0"] = time.perf_counter()
    try:
        return simulate(*a, **k)
    finally:
        marks["s1"] = time.perf_counter()
driver.simulate = timed
driver.run(load_scenario(scenario, ["duration=0.5"]), Path(out))
loaded = load_scenario(scenario, [f"duration={duration}", f"simulation.log_every={log_every}"])
c0, t0 = time.process_time(), time.perf_counter()
driver.run(loaded, Path(out))
t1 = time.perf_counter()
print(marks["s0"] - t0, marks["s1"] - marks["s0"], t1 - marks["s1"], time.process_time() - c0)
"""


def child(tree: str, args: argparse.Namespace, out: str) -> list[float]:
    env = {**os.environ, "PYTHONPATH": tree, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    res = subprocess.run([sys.executable, "-c", CHILD, str(ROOT / "scenarios/paper/fig1_tracking.yaml"),
                          str(args.duration), str(args.log_every), out], capture_output=True, text=True, env=env,
                         cwd="/tmp")
    if res.returncode != 0:
        raise SystemExit(f"{tree}: {res.stderr[-500:]}")
    return [float(x) for x in res.stdout.split()[-4:]]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=6)
    ap.add_argument("--duration", type=float, default=200.0)
    ap.add_argument("--log-every", type=int, default=1)
    ap.add_argument("variants", nargs="+", help="NAME=TREE")
    args = ap.parse_args()
    variants = dict(v.split("=", 1) for v in args.variants)
    print("load average before:", [round(x, 2) for x in os.getloadavg()])
    res: dict[str, list[list[float]]] = {name: [] for name in variants}
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.repeats):
            order = list(variants) if i % 2 == 0 else list(reversed(variants))
            for name in order:
                r = child(variants[name], args, f"{tmp}/{name}")
                res[name].append(r)
                print(f"repeat {i} {name}: before {r[0]:.3f} s, loop {r[1]:.3f} s, after {r[2]:.3f} s, CPU {r[3]:.3f} s",
                      flush=True)
    for name, rows in res.items():
        cols = list(zip(*rows))
        text = ", ".join(f"{label} {statistics.median(c):.3f} s ({min(c):.3f}-{max(c):.3f})"
                         for label, c in zip(("before", "loop", "after", "CPU"), cols))
        print(f"{name}: medians over {len(rows)} repeats: {text}")
    print("load average after:", [round(x, 2) for x in os.getloadavg()])


if __name__ == "__main__":
    main()
