"""`tvblf plot` of one 20 s log (9 figures) against matplotlib's own floor, measured in the same run, interleaved.

The floor is the plain serial script the project keeps beside the repository (``shared/bench/plot_floor.py N_FIGURES
N_POINTS OUT_DIR``: N figures of 8 panels of 2 lines of N points, at tvblf's size and dpi; it prints its seconds,
imports left out). Each round runs, one after another: ``tvblf plot`` of every code tree given (the whole command's
wall time: interpreter start, imports, reading the log, drawing and writing), then the floor. The machine is shared,
so the rounds are interleaved and the medians and the ratio of medians are reported with the load average.

    python benchmarks/bench_plot.py [--rounds 5] [--code /path/to/other/tree ...] [--log RUN.h5]

``--code`` adds a tree to time (e.g. the main branch, for "before"); this tree is always timed. Without ``--log``
the 20 s Fig. 1 run is simulated once into outputs/bench/ (about 15 s).
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FLOOR = next((p for p in (ROOT.parent / "shared/bench/plot_floor.py", ROOT.parents[1] / "shared/bench/plot_floor.py")
              if p.is_file()), ROOT.parent / "shared/bench/plot_floor.py")
"""Beside the repository (a clone) or two levels up (a worktree in wt/)."""
N_FIGURES = 9
N_POINTS = 20_000


def _env(code: Path) -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(code), "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}


def make_log(out: Path) -> Path:
    log = out / "fig1_tracking.h5"
    if not log.is_file():
        subprocess.run([sys.executable, "-m", "tvblf_cli", "run", str(ROOT / "scenarios/paper/fig1_tracking.yaml"),
                        "--out", str(out), "--quiet"], env=_env(ROOT), check=True)
    return log


def _cpu() -> float:
    """CPU seconds (user + system) of the waited-for children so far: a worker process's count once joined."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def time_plot(code: Path, log: Path, extra: list[str]) -> tuple[float, float]:
    """(wall s, CPU s of the command and its workers)."""
    with tempfile.TemporaryDirectory() as tmp:
        cpu = _cpu()
        started = time.perf_counter()
        subprocess.run([sys.executable, "-m", "tvblf_cli", "plot", str(log), "--out", tmp, *extra], env=_env(code),
                       check=True, stdout=subprocess.DEVNULL)
        return time.perf_counter() - started, _cpu() - cpu


def time_floor(floor: Path) -> tuple[float, float, float]:
    """(the seconds the floor prints, its whole wall time with the interpreter and imports, its CPU s)."""
    with tempfile.TemporaryDirectory() as tmp:
        cpu = _cpu()
        started = time.perf_counter()
        out = subprocess.run([sys.executable, str(floor), str(N_FIGURES), str(N_POINTS), tmp], check=True,
                             capture_output=True, text=True).stdout
        return float(out.split()[-1]), time.perf_counter() - started, _cpu() - cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--code", type=Path, action="append", default=[], help="another tree to time (repeatable)")
    parser.add_argument("--log", type=Path, default=None)
    parser.add_argument("--floor", type=Path, default=FLOOR)
    parser.add_argument("--plot-args", default="", help="extra arguments of tvblf plot, e.g. '--jobs 1'")
    args = parser.parse_args()
    if not args.floor.is_file():
        sys.exit(f"{args.floor}: the floor script is not there (give --floor)")
    log = args.log or make_log(ROOT / "outputs" / "bench")
    trees = [ROOT, *args.code]
    plot: dict[Path, list[float]] = {t: [] for t in trees}
    plot_cpu: dict[Path, list[float]] = {t: [] for t in trees}
    floor_printed: list[float] = []
    floor_wall: list[float] = []
    floor_cpu: list[float] = []
    load_before = os.getloadavg()
    for r in range(args.rounds):
        for tree in trees:
            wall, cpu = time_plot(tree, log, args.plot_args.split())
            plot[tree].append(wall)
            plot_cpu[tree].append(cpu)
        printed, wall, cpu = time_floor(args.floor)
        floor_printed.append(printed)
        floor_wall.append(wall)
        floor_cpu.append(cpu)
        print(f"round {r + 1}: " + "  ".join(f"{t.name}: {plot[t][-1]:.2f} s ({plot_cpu[t][-1]:.2f} s CPU)"
                                             for t in trees)
              + f"  floor: {printed:.2f} s printed, {wall:.2f} s wall ({cpu:.2f} s CPU)  "
                f"(load {os.getloadavg()[0]:.2f})", flush=True)
    load_after = os.getloadavg()
    med_floor = statistics.median(floor_printed)
    print(f"\nmedians over {args.rounds} interleaved rounds, {os.cpu_count()} cores, load average "
          f"{load_before[0]:.2f} before, {load_after[0]:.2f} after:")
    print(f"  floor (plot_floor.py {N_FIGURES} {N_POINTS}): {med_floor:.2f} s printed, "
          f"{statistics.median(floor_wall):.2f} s wall, {statistics.median(floor_cpu):.2f} s CPU")
    for tree in trees:
        med = statistics.median(plot[tree])
        ratios = [p / f for p, f in zip(plot[tree], floor_printed)]
        print(f"  tvblf plot ({tree}): {med:.2f} s wall = {med / med_floor:.2f} x the floor's printed time "
              f"(per round: {', '.join(f'{x:.2f}' for x in ratios)}; median {statistics.median(ratios):.2f}); "
              f"{statistics.median(plot_cpu[tree]):.2f} s CPU")


if __name__ == "__main__":
    if shutil.which("nice") and os.environ.get("TVBLF_BENCH_NICED") != "1":  # a shared machine: be polite
        os.environ["TVBLF_BENCH_NICED"] = "1"
        os.execvp("nice", ["nice", sys.executable, *sys.argv])
    main()
