"""A/B of the closed loop's per-step cost between two checkouts (issue 28: the law's input copies and stop flag).

    nice python benchmarks/bench_law_inputs.py A_ROOT B_ROOT [ROUNDS]

Each round runs one child process per checkout, alternating A, B, A, B, ... (interleaved, so drifting machine load
hits both alike); a child times the bare mj_step loop and the logged / unlogged closed loop of tvblf_nn and pd on fig1_tracking (20 000 steps, minimum of 3
repeats in-process), and prints ratios to the bare step. The script prints each round and the median ratio of each
checkout at the end.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys

CHILD = r"""
import json, sys, tempfile
from pathlib import Path
from tvblf_cli.experiments import bench
root = Path(sys.argv[1])
scn = root / "scenarios" / "paper" / "fig1_tracking.yaml"
res = {}
with tempfile.TemporaryDirectory() as tmp:
    tmp = Path(tmp)
    base = bench._load(scn, [])
    cases = {"tvblf_nn": [], "pd": bench._kind_overrides(base, "pd")}
    loaded = {k: bench._load(scn, v) for k, v in cases.items()}
    nolog = {k: bench._load(scn, v + ["simulation.log_every=20000"]) for k, v in cases.items()}
    for k in cases:  # warm-up (JIT cache)
        bench.closed_loop_step(loaded[k], tmp)
    best = {}
    for _ in range(3):
        b = bench.bare_step(loaded["tvblf_nn"], 20000)[0]
        best["bare"] = min(best.get("bare", 1e9), b)
        for k in cases:
            best[k] = min(best.get(k, 1e9), bench.closed_loop_step(loaded[k], tmp)["wall"])
            best[k + "_nolog"] = min(best.get(k + "_nolog", 1e9), bench.closed_loop_step(nolog[k], tmp)["wall"])
    print(json.dumps({k: (v / best["bare"] if k != "bare" else v * 1e6) for k, v in best.items()}))
"""


def child(root: str) -> dict[str, float]:
    env = {**os.environ, "PYTHONPATH": root, "MUJOCO_GL": "egl"}
    out = subprocess.run([sys.executable, "-c", CHILD, root], env=env, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    a, b = sys.argv[1], sys.argv[2]
    rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 5
    got: dict[str, list[dict[str, float]]] = {a: [], b: []}
    for r in range(rounds):
        for root in (a, b) if r % 2 == 0 else (b, a):
            res = child(root)
            got[root].append(res)
            print(f"round {r} {root}: " + ", ".join(f"{k} {v:.3f}" for k, v in res.items()), flush=True)
    for root in (a, b):
        keys = got[root][0].keys()
        print(f"median {root}: " + ", ".join(f"{k} {statistics.median(x[k] for x in got[root]):.3f}" for k in keys))


if __name__ == "__main__":
    main()
