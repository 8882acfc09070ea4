"""A/B of the closed loop's per-step cost between checkouts (issue 28: the law's input copies and stop flag).

    nice python benchmarks/bench_law_inputs.py ROOT_A ROOT_B [ROOT_C ...] [--rounds 5] [--steps 20000]
        [--kinds tvblf_nn,pd] [--repeats 3]

Each ROOT is a source tree (a ``git worktree`` or ``git archive`` of a commit; its numba cache is its own). Each
round runs one child process per tree, in an order that rotates from round to round (interleaved, so drifting
machine load hits all alike); a child times the bare mj_step loop and the logged / unlogged closed loop of each kind
on fig1_tracking (``--steps`` steps, the minimum of ``--repeats`` in-process repeats, interleaved bare / kinds), and
prints ratios to the bare step, by wall time and (``cpu_*``) by this process's CPU time (the logged runs' CPU time
includes the log writer's thread). The script prints each round and, at the end, each tree's median ratio and the
median of the per-round ratios B/A, C/A, ... (the same round's children ran back to back, so these pair up load).
A first, unmeasured child per tree loads (or compiles) its numba cache.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys

CHILD = r"""
import json, sys, tempfile
from pathlib import Path
from tvblf_cli.experiments import bench
root, kinds, steps, repeats = Path(sys.argv[1]), sys.argv[2].split(","), int(sys.argv[3]), int(sys.argv[4])
scn = root / "scenarios" / "paper" / "fig1_tracking.yaml"
res = {}
with tempfile.TemporaryDirectory() as tmp:
    tmp = Path(tmp)
    base = bench._load(scn, [])
    dt = base.scenario.simulation.timestep
    dur = [f"duration={steps * dt!r}"]
    cases = {k: bench._kind_overrides(base, k) + dur for k in kinds}
    loaded = {k: bench._load(scn, v) for k, v in cases.items()}
    nolog = {k: bench._load(scn, v + [f"simulation.log_every={steps}"]) for k, v in cases.items()}
    for k in cases:  # warm-up (JIT cache)
        bench.closed_loop_step(loaded[k], tmp)
        bench.closed_loop_step(nolog[k], tmp)
    best, cpu = {}, {}
    def keep(key, wall, c):
        best[key] = min(best.get(key, 1e9), wall)
        cpu[key] = min(cpu.get(key, 1e9), c)
    for _ in range(repeats):
        keep("bare", *bench.bare_step(loaded[kinds[0]], steps))
        for k in cases:
            r = bench.closed_loop_step(loaded[k], tmp)
            keep(k, r["wall"], r["cpu"])
            r = bench.closed_loop_step(nolog[k], tmp)
            keep(k + "_nolog", r["wall"], r["cpu"])
    out = {k: (v / best["bare"] if k != "bare" else v * 1e6) for k, v in best.items()}
    out.update({"cpu_" + k: (v / cpu["bare"] if k != "bare" else v * 1e6) for k, v in cpu.items()})
    print(json.dumps(out))
"""


def child(root: str, kinds: str, steps: int, repeats: int) -> dict[str, float]:
    env = {**os.environ, "PYTHONPATH": root, "MUJOCO_GL": "egl"}
    out = subprocess.run([sys.executable, "-c", CHILD, root, kinds, str(steps), str(repeats)], env=env,
                         capture_output=True, text=True, check=True, cwd=root)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("roots", nargs="+")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--kinds", default="tvblf_nn,pd")
    a = ap.parse_args()
    roots = a.roots
    for root in roots:  # load or compile each tree's cache, unmeasured
        child(root, a.kinds, 1000, 1)
    got: dict[str, list[dict[str, float]]] = {r: [] for r in roots}
    for r in range(a.rounds):
        order = roots[r % len(roots):] + roots[:r % len(roots)]
        for root in order:
            res = child(root, a.kinds, a.steps, a.repeats)
            got[root].append(res)
            print(f"round {r} {root}: " + ", ".join(f"{k} {v:.3f}" for k, v in res.items()), flush=True)
    keys = list(got[roots[0]][0].keys())
    for root in roots:
        print(f"median {root}: " + ", ".join(f"{k} {statistics.median(x[k] for x in got[root]):.3f}" for k in keys))
    for root in roots[1:]:
        rel = {k: statistics.median(b[k] / a_[k] for a_, b in zip(got[roots[0]], got[root])) for k in keys}
        print(f"per-round median {root} / {roots[0]}: " + ", ".join(f"{k} {v:.3f}" for k, v in rel.items()))


if __name__ == "__main__":
    main()
