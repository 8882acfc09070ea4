"""Sweep throughput with 1 and 2 local worker processes (docs/performance.md, section "Sweeps").

    python benchmarks/bench_sweep.py [--runs 24] [--duration 20] [--repeat 3] [--jobs 1 2]

Runs a grid of ``--runs`` values of controller.k2 over scenarios/paper/fig1_tracking.yaml (the article's 20 s
run by default) into a fresh temporary folder for each job count, alternating job counts within each repeat so
that a change in the machine's load hits both alike. Reports, per job count:

- end-to-end: wall time of the whole sweep (cluster start, worker imports, every run, summary, shutdown);
- steady state: runs per second between the first row each worker returned and the last row, i.e. what the
  sweep sustains once workers are warm -- the number that shows whether runs pay start-up, imports or JIT
  compilation each time (they should not: workers stay warm).

The load average (``os.getloadavg``) is printed before and after each measurement: other processes on the
machine take cores from the workers, and a ratio measured under load is a floor, not the capability.
A warm-up sweep first fills numba's cache so no measured run compiles.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def one(runs: int, duration: float, jobs: int, out: Path) -> dict:
    from tvblf_cli import sweep as sw

    times: list[float] = []

    class Clock(sw.Progress):
        def update(self, row: dict) -> None:
            times.append(time.perf_counter())

    load0 = os.getloadavg()[0]
    t0 = time.perf_counter()
    values = ",".join(str(10 + i) for i in range(runs))
    plan = sw.plan(sw.make_spec(ROOT / "scenarios/paper/fig1_tracking.yaml", [f"duration={duration}",
                                                                               f"controller.k2={values}"]), out,
                   after=min(1.0, duration / 2))
    result = sw.run_sweep(plan, jobs=jobs, progress=Clock())
    t_end = time.perf_counter()
    assert result.counts.get("completed") == runs, result.counts
    k = min(jobs, runs - 1)
    steady = (runs - k) / (times[-1] - times[k - 1])
    return {"jobs": jobs, "runs": runs, "duration": duration, "end_to_end_s": t_end - t0,
            "steady_runs_per_s": steady, "mean_task_s": statistics.mean(r["task_time_s"] for r in result.rows),
            "load_before": load0, "load_after": os.getloadavg()[0]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=24)
    ap.add_argument("--duration", type=float, default=20.0)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--jobs", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--json", type=Path, help="also write the measurements here")
    args = ap.parse_args()
    results = []
    with tempfile.TemporaryDirectory(prefix="tvblf-bench-sweep-") as tmp:
        one(2, 0.2, 1, Path(tmp) / "warmup")  # fill numba's cache for this source tree
        for rep in range(args.repeat):
            order = args.jobs if rep % 2 == 0 else list(reversed(args.jobs))
            for jobs in order:
                r = one(args.runs, args.duration, jobs, Path(tmp) / f"r{rep}-j{jobs}")
                r["repeat"] = rep
                results.append(r)
                print(f"repeat {rep} jobs {jobs}: end-to-end {r['end_to_end_s']:.2f} s, steady "
                      f"{r['steady_runs_per_s']:.2f} runs/s, mean task {r['mean_task_s']:.3f} s, "
                      f"load {r['load_before']:.2f} -> {r['load_after']:.2f}", flush=True)
    if len(args.jobs) == 2:
        j1, j2 = args.jobs
        for rep in range(args.repeat):
            a = next(r for r in results if r["repeat"] == rep and r["jobs"] == j1)
            b = next(r for r in results if r["repeat"] == rep and r["jobs"] == j2)
            print(f"repeat {rep}: speed-up {j2} vs {j1} jobs: end-to-end {a['end_to_end_s'] / b['end_to_end_s']:.2f}x, "
                  f"steady {b['steady_runs_per_s'] / a['steady_runs_per_s']:.2f}x")
    if args.json:
        args.json.write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
