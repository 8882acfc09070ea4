"""`tvblf reproduce` (the article's claims: runs, verdicts, figures, frames) timed for this tree and others, rounds
interleaved; wall time, the CPU time of the command and its children, and the load average. The claims' verdicts of
every tree are compared (they must be the same: running the runs in parallel changes no result).

    python benchmarks/bench_reproduce.py [--rounds 1] [--quick] [--code /path/to/other/tree ...]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def time_reproduce(code: Path, quick: bool, out: Path) -> tuple[float, float, dict[str, str]]:
    """(wall s, CPU s of the command and its children, claim id -> verdict)."""
    env = {**os.environ, "PYTHONPATH": str(code), "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    started = time.perf_counter()
    res = subprocess.run([sys.executable, "-m", "tvblf_cli", "reproduce", "--out", str(out), *(["--quick"] if quick
                          else [])], env=env, capture_output=True, text=True)
    wall = time.perf_counter() - started
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if res.returncode not in (0, 1):
        sys.exit(f"{code}: tvblf reproduce exited {res.returncode}:\n{res.stderr}")
    claims = json.loads((out / "claims.json").read_text())["claims"]
    return wall, cpu, {c["id"]: c["verdict"] for c in claims}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=1)
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--code", type=Path, action="append", default=[])
    args = parser.parse_args()
    trees = [ROOT, *args.code]
    walls: dict[Path, list[float]] = {t: [] for t in trees}
    verdicts: dict[Path, dict[str, str]] = {}
    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.rounds):
            for k, tree in enumerate(trees):
                wall, cpu, verdicts[tree] = time_reproduce(tree, args.quick, Path(tmp) / f"{r}_{k}")
                walls[tree].append(wall)
                print(f"round {r + 1} {tree}: {wall:.1f} s wall, {cpu:.1f} s CPU (load {os.getloadavg()[0]:.2f})",
                      flush=True)
    print(f"\nmedians, {os.cpu_count()} cores, load average {load_before[0]:.2f} before, {os.getloadavg()[0]:.2f} "
          "after:")
    for tree in trees:
        print(f"  reproduce{' --quick' if args.quick else ''} ({tree}): {statistics.median(walls[tree]):.1f} s wall")
    first = verdicts[ROOT]
    for tree in trees[1:]:
        differ = sorted(k for k in set(first) | set(verdicts[tree]) if first.get(k) != verdicts[tree].get(k))
        print(f"  verdicts {'identical' if not differ else 'DIFFER: ' + ', '.join(differ)} ({tree} vs this tree)")


if __name__ == "__main__":
    if os.environ.get("TVBLF_BENCH_NICED") != "1":  # a shared machine: be polite
        os.environ["TVBLF_BENCH_NICED"] = "1"
        os.execvp("nice", ["nice", sys.executable, *sys.argv])
    main()
