"""Whole-process marginal cost per simulated step of `tvblf run`, for one or more source trees side by side.

    python benchmarks/bench_process.py [--repeats 3] NAME=TREE[:override,override...] ...
    e.g. python benchmarks/bench_process.py before=/work/main after=. le10=.:simulation.log_every=10

Per repeat and variant (the variants' order alternates between repeats): a bare ``mj_step`` loop (fig1's plant,
``--bare-steps`` from the same start each time, in one child process kept for the whole benchmark), then
``tvblf run scenarios/paper/fig1_tracking.yaml duration=20`` and ``duration=LONG`` (default 200) as child processes
of that tree (``PYTHONPATH=TREE``, run from /tmp so that the working folder does not shadow it), with the summary
printed (not ``--quiet``), then the bare loop again. The marginal cost is (long run - 20 s run) per extra step (fig1's
1 ms step), wall and CPU time (``os.wait4``), against the mean of the two bare loops; their difference (the drift)
says whether the machine's speed held during the repeat (on the AMD machine it changes every ~60 ms,
docs/performance.md). Printed per variant: the median over repeats with a distribution-free 95 % confidence interval,
the same from the medians of the long runs, the short runs and the bare loops (less exposed to one slow start-up),
the median over the repeats whose drift is within ``STEADY``, and the ratio of the minima over repeats; the peak RSS
of the long run. ``--fresh`` deletes the previous log before each run (by default each run writes over the last, as
a user's re-run does). ``tvblf bench`` measures the same for its own tree.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios/paper/fig1_tracking.yaml"
BARE = r"""
import sys, time, mujoco
from tvblf_cli.scenario import load_scenario
from tvblf_cli.sim.driver import build_plant
p = build_plant(load_scenario(sys.argv[1]).scenario)
m, d = p.model, p.data
q0, v0 = d.qpos.copy(), d.qvel.copy()
for line in sys.stdin:  # a step count per line: that many steps from the scenario's start, timed
    n = int(line)
    mujoco.mj_resetData(m, d)
    d.qpos[:], d.qvel[:] = q0, v0
    c0, t0 = time.process_time(), time.perf_counter()
    for _ in range(n):
        mujoco.mj_step(m, d)
    print((time.perf_counter() - t0) / n, (time.process_time() - c0) / n, flush=True)
"""


def child(cmd: list[str], tree: str) -> tuple[float, float, float]:
    """(wall s, CPU s, peak RSS MB) of one child process of ``tree``."""
    env = {**os.environ, "PYTHONPATH": tree, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env, cwd="/tmp")
    err = proc.stderr.read() if proc.stderr else ""
    _, status, usage = os.wait4(proc.pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"{' '.join(cmd)} failed: {err[-500:]}")
    return time.perf_counter() - t0, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024


STEADY = 0.05
"""A repeat counts when the bare loop before and after it differ by at most this fraction: this machine's speed moves
between phases that last seconds (the same bare loop takes 3.0 or 4.3 us a step, docs/performance.md), and a repeat
that straddles a change compares a run at one speed with a bare step at another."""


def median_ci(values: list[float], level: float = 0.95) -> tuple[float, float]:
    """A distribution-free confidence interval of the median: the order statistics x_(j) and x_(n+1-j) with the
    largest j such that P(j <= B <= n - j) >= level for B ~ Binomial(n, 1/2). The whole range when n is too small."""
    x = sorted(values)
    n = len(x)
    best = 0
    for j in range(1, n // 2 + 1):
        inside = sum(math.comb(n, i) for i in range(j, n - j + 1)) / 2 ** n
        if inside >= level:
            best = j
    return (x[best - 1], x[n - best]) if best else (x[0], x[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--long", type=float, default=200.0, help="simulated seconds of the long run (the short: 20)")
    ap.add_argument("--bare-steps", type=int, default=250_000,
                    help="steps of each bare loop (about a second: the machine's speed changes every ~60 ms)")
    ap.add_argument("--fresh", action="store_true",
                    help="delete the previous log before each run (by default each run writes over the last one, "
                         "as a user's re-run does, and pays ext4's flush of the new log at the rename)")
    ap.add_argument("variants", nargs="+", help="NAME=TREE[:override,...]")
    args = ap.parse_args()
    variants = []
    for spec in args.variants:
        name, rest = spec.split("=", 1)
        tree, _, over = rest.partition(":")
        variants.append((name, str(Path(tree).resolve()), [o for o in over.split(",") if o]))
    extra = round((args.long - 20.0) * 1000)
    print(f"load average before: {os.getloadavg()}")
    results: dict[str, list[dict[str, float]]] = {name: [] for name, _, _ in variants}
    probe = subprocess.Popen([sys.executable, "-c", BARE, str(SCENARIO)], stdin=subprocess.PIPE,
                             stdout=subprocess.PIPE, text=True, env={**os.environ, "PYTHONPATH": variants[0][1]},
                             cwd="/tmp")

    def bare() -> tuple[float, float]:
        assert probe.stdin is not None and probe.stdout is not None
        probe.stdin.write(f"{args.bare_steps}\n")
        probe.stdin.flush()
        wall, cpu = map(float, probe.stdout.readline().split())
        return wall, cpu

    with tempfile.TemporaryDirectory(prefix="tvblf-bench-process-") as tmp:
        def run(tree: str, d: float, over: list[str]) -> tuple[float, float, float]:
            target = Path(tmp) / "fig1_tracking.h5"
            if args.fresh:  # untimed: a log written over another costs ext4's flush of the new one at the rename
                target.unlink(missing_ok=True)
            return child([sys.executable, "-m", "tvblf_cli", "run", str(SCENARIO), f"duration={d}", *over,
                          "--out", tmp], tree)

        for _name, tree, over in variants:
            run(tree, 1, over)  # warm: the tree's JIT cache and the file system
        bare()
        for r in range(args.repeats):
            order = variants if r % 2 == 0 else variants[::-1]  # neither variant always runs first
            for name, tree, over in order:
                b1 = bare()
                w1, c1, _ = run(tree, 20, over)
                w2, c2, rss = run(tree, args.long, over)
                b2 = bare()
                bw, bc = (b1[0] + b2[0]) / 2, (b1[1] + b2[1]) / 2
                drift = abs(b1[0] - b2[0]) / min(b1[0], b2[0])
                marginal, marginal_cpu = (w2 - w1) / extra, (c2 - c1) / extra
                results[name].append({"ratio": marginal / bw, "cpu_ratio": marginal_cpu / bc, "rss": rss,
                                      "short": w1, "long": w2, "bare": min(b1[0], b2[0]), "bare_mean": bw,
                                      "steady": drift <= STEADY})
                print(f"repeat {r} {name}: bare {b1[0] * 1e6:.2f} / {b2[0] * 1e6:.2f} us (drift {drift:.0%}); "
                      f"20 s {w1:.2f} s, {args.long:g} s {w2:.2f} s; marginal {marginal * 1e6:.2f} us = "
                      f"{marginal / bw:.2f}x (CPU {marginal_cpu * 1e6:.2f} us = {marginal_cpu / bc:.2f}x); peak RSS "
                      f"{rss:.0f} MB; load {os.getloadavg()[0]:.2f}", flush=True)
    probe.kill()
    for name, rows in results.items():
        steady = [x for x in rows if x["steady"]]
        use = steady or rows
        wall = [x["ratio"] for x in use]
        cpu = [x["cpu_ratio"] for x in use]
        minima = (min(x["long"] for x in rows) - min(x["short"] for x in rows)) / extra / min(x["bare"] for x in rows)
        lo, hi = median_ci([x["ratio"] for x in rows])
        # Less exposed to one slow start-up than the per-repeat differences: the long and short runs' own medians.
        of_medians = (statistics.median(x["long"] for x in rows) - statistics.median(x["short"] for x in rows)) \
            / extra / statistics.median(x["bare_mean"] for x in rows)
        print(f"{name}: over all {len(rows)} repeats, median {statistics.median(x['ratio'] for x in rows):.2f}x, 95 % "
              f"confidence interval of the median {lo:.2f}-{hi:.2f}x; from the medians of the long run, the short "
              f"run and the bare step {of_medians:.2f}x")
        print(f"{name}: marginal / bare over the {len(steady)} of {len(rows)} repeats with a steady bare step"
              f"{'' if steady else ' (none: over all)'}: median {statistics.median(wall):.2f}x (range "
              f"{min(wall):.2f}-{max(wall):.2f}), CPU median {statistics.median(cpu):.2f}x; over all repeats: median "
              f"{statistics.median(x['ratio'] for x in rows):.2f}x; ratio of the minima {minima:.2f}x; peak RSS "
              f"{max(x['rss'] for x in rows):.0f} MB")
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
