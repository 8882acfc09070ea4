"""In-process A/B of the log writer's thread: the same fig1 run through ``driver.run``, its full chunks written on
the writer's thread (as shipped) or in line (``Background.submit`` running the job at once, as before the thread),
alternating, a bare ``mj_step`` loop timed just before and after each run.

    python benchmarks/bench_writer_thread.py [--pairs 12] [--duration 200]

Prints per mode the medians of the run's wall time per step, of ``simulate``'s, of the process's CPU time per
step and of run / bare, then the per-pair difference (in line minus thread). docs/performance.md, section 7,
"The chunks are written on a second thread".
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    import mujoco

    from tvblf_cli.logs import background
    from tvblf_cli.scenario import load_scenario
    from tvblf_cli.sim import driver

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", type=int, default=12)
    ap.add_argument("--duration", type=float, default=200.0)
    args = ap.parse_args()
    loaded = load_scenario(ROOT / "scenarios/paper/fig1_tracking.yaml", [f"duration={args.duration}"])
    steps = round(args.duration * 1000)
    plant = driver.build_plant(loaded.scenario, loaded.arm)
    m, d = plant.model, plant.data
    q0, v0 = d.qpos.copy(), d.qvel.copy()

    def bare(n: int = 100_000) -> float:
        mujoco.mj_resetData(m, d)
        d.qpos[:], d.qvel[:] = q0, v0
        t0 = time.perf_counter()
        for _ in range(n):
            mujoco.mj_step(m, d)
        return (time.perf_counter() - t0) / n * 1e6

    threaded = background.Background.submit

    def in_line(self: background.Background, job) -> None:  # type: ignore[no-untyped-def]
        job()

    res: dict[str, list[tuple[float, float, float, float]]] = {"thread": [], "in line": []}
    with tempfile.TemporaryDirectory(prefix="tvblf-bench-writer-") as out:
        driver.run(loaded, out)  # warm: JIT cache, and a previous log to write over, as a re-run does
        for i in range(args.pairs):
            for mode in ("thread", "in line") if i % 2 == 0 else ("in line", "thread"):
                background.Background.submit = threaded if mode == "thread" else in_line  # type: ignore[method-assign]
                b0 = bare()
                c0, t0 = time.process_time(), time.perf_counter()
                r = driver.run(loaded, out)
                wall, cpu = (time.perf_counter() - t0) / steps * 1e6, (time.process_time() - c0) / steps * 1e6
                res[mode].append((wall, r.wall_time_s / steps * 1e6, cpu, (b0 + bare()) / 2))
        background.Background.submit = threaded  # type: ignore[method-assign]
    for mode, rows in res.items():
        print(f"{mode}: run {statistics.median(r[0] for r in rows):.2f} us/step, simulate "
              f"{statistics.median(r[1] for r in rows):.2f}, CPU {statistics.median(r[2] for r in rows):.2f}, bare "
              f"{statistics.median(r[3] for r in rows):.2f}; run / bare median "
              f"{statistics.median(r[0] / r[3] for r in rows):.2f} (per pair: "
              f"{' '.join(f'{r[0] / r[3]:.2f}' for r in rows)})")
    diff = [a[0] - b[0] for a, b in zip(res["in line"], res["thread"])]
    print(f"in line - thread, run us/step: median {statistics.median(diff):.2f}, positive in "
          f"{sum(x > 0 for x in diff)} of {len(diff)} pairs")


if __name__ == "__main__":
    main()
