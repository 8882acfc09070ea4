"""The closed loop's per-step cost of several source trees side by side IN ONE PROCESS, interleaved run by run.

    nice python benchmarks/bench_loop_ab.py prepare DIR TAG=REV [TAG=REV ...]   # REV: a commit, or a folder
    nice python benchmarks/bench_loop_ab.py run DIR TAG [TAG ...] [--rounds 15] [--steps 20000] [--kinds tvblf_nn,pd]

Why in one process: on a shared machine two child processes, even back to back, see different loads, and the
ratio to the bare step moves by +-10 % from child to child (issue 28's A/B of 215fe48 and f399082). Here every tree
is a copy of the package renamed ``tvblf_<TAG>`` (``prepare`` writes ``DIR/<TAG>/tvblf_<TAG>`` from ``git archive
REV``, or from a folder holding ``tvblf_cli``, with every ``tvblf_cli`` in it replaced), so all of them import side
by side, each with its own numba cache. ``run`` loads each tree's bench helpers, warms every tree (the first time
compiles each tree's loop: minutes), then, round after round in a rotating order, times the bare ``mj_step`` loop of
each tree and its closed loop per kind, logged and unlogged (``simulation.log_every`` = the run's length). It
prints the minimum over rounds of each (wall and CPU time of the process, microseconds per step) and the median
over rounds of each tree's per-round ratio to the first tree's same measurement (the same round's runs are a few
hundred milliseconds apart, so they pair up load).
"""

from __future__ import annotations

import argparse
import importlib
import re
import shutil
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def prepare(folder: Path, specs: list[str]) -> None:
    for spec in specs:
        tag, rev = spec.split("=", 1)
        if not re.fullmatch(r"[a-z0-9]+", tag):
            raise SystemExit(f"{tag!r}: a tag is lower-case letters and digits")
        target = folder / tag
        shutil.rmtree(target, ignore_errors=True)
        target.mkdir(parents=True)
        src = Path(rev)
        if src.is_dir():
            shutil.copytree(src / "tvblf_cli", target / f"tvblf_{tag}", ignore=shutil.ignore_patterns("__pycache__"))
            shutil.copytree(src / "scenarios", target / "scenarios")
            if (src / "configs").is_dir():
                shutil.copytree(src / "configs", target / "configs")
        else:
            with tempfile.TemporaryDirectory() as tmp:
                archive = Path(tmp) / "a.tar"
                subprocess.run(["git", "archive", "-o", str(archive), rev, "tvblf_cli", "scenarios", "configs"],
                               cwd=ROOT, check=True)
                with tarfile.open(archive) as tar:
                    tar.extractall(target, filter="data")
            (target / "tvblf_cli").rename(target / f"tvblf_{tag}")
        for path in target.rglob("*"):
            if path.is_file() and path.suffix in (".py", ".yaml", ".yml"):
                text = path.read_text()
                if "tvblf_cli" in text:
                    path.write_text(text.replace("tvblf_cli", f"tvblf_{tag}"))
        print(f"{target}: {rev}")


def run(folder: Path, tags: list[str], rounds: int, steps: int, kinds: list[str]) -> None:
    benches, scen = {}, {}
    for tag in tags:
        sys.path.insert(0, str(folder / tag))
        bench = importlib.import_module(f"tvblf_{tag}.experiments.bench")
        path = folder / tag / "scenarios" / "paper" / "fig1_tracking.yaml"
        base = bench._load(path, [])
        dt = base.scenario.simulation.timestep
        dur = [f"duration={steps * dt!r}"]
        benches[tag] = bench
        for kind in kinds:
            over = bench._kind_overrides(base, kind) + dur
            scen[(tag, kind, "log")] = bench._load(path, over)
            scen[(tag, kind, "nolog")] = bench._load(path, over + [f"simulation.log_every={steps}"])
        scen[(tag, "bare", "")] = scen[(tag, kinds[0], "log")]
    got: dict[tuple[str, str, str], list[tuple[float, float]]] = {key: [] for key in scen}
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        t0 = time.perf_counter()
        for (tag, kind, _mode), loaded in scen.items():  # warm-up: compile or load each tree's cache
            if kind != "bare":
                benches[tag].closed_loop_step(loaded, out)
        print(f"warm-up {time.perf_counter() - t0:.0f} s", flush=True)
        for r in range(rounds):
            order = tags[r % len(tags):] + tags[:r % len(tags)]
            for tag in order:
                for key in [k for k in scen if k[0] == tag]:
                    if key[1] == "bare":
                        got[key].append(benches[tag].bare_step(scen[key], steps))
                    else:
                        res = benches[tag].closed_loop_step(scen[key], out)
                        got[key].append((res["wall"], res["cpu"]))
            print(f"round {r + 1}/{rounds}", flush=True)
    cols = [("bare", "")] + [(k, m) for k in kinds for m in ("log", "nolog")]
    print(f"{'tree':8s} " + " ".join(f"{(k + '/' + m).rstrip('/'):>16s}" for k, m in cols) + "   (min us/step, wall | cpu)")
    for tag in tags:
        print(f"{tag:8s} " + " ".join(
            f"{min(w for w, _ in got[(tag, k, m)]) * 1e6:7.3f}|{min(c for _, c in got[(tag, k, m)]) * 1e6:7.3f}"
            for k, m in cols))
    print("ratio to the bare step of the same tree, min over rounds (wall | cpu):")
    for tag in tags:
        bw = min(w for w, _ in got[(tag, "bare", "")])
        bc = min(c for _, c in got[(tag, "bare", "")])
        print(f"{tag:8s} " + " ".join(
            f"{min(w for w, _ in got[(tag, k, m)]) / bw:7.3f}|{min(c for _, c in got[(tag, k, m)]) / bc:7.3f}"
            for k, m in cols))
    first = tags[0]
    for tag in tags[1:]:
        print(f"{tag}/{first}, median of per-round ratios (wall | cpu): " + " ".join(
            f"{(k + '/' + m).rstrip('/')} "
            f"{statistics.median(b[0] / a[0] for a, b in zip(got[(first, k, m)], got[(tag, k, m)])):.3f}|"
            f"{statistics.median(b[1] / a[1] for a, b in zip(got[(first, k, m)], got[(tag, k, m)])):.3f}"
            for k, m in cols))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="what", required=True)
    p = sub.add_parser("prepare")
    p.add_argument("folder", type=Path)
    p.add_argument("specs", nargs="+")
    r = sub.add_parser("run")
    r.add_argument("folder", type=Path)
    r.add_argument("tags", nargs="+")
    r.add_argument("--rounds", type=int, default=15)
    r.add_argument("--steps", type=int, default=20000)
    r.add_argument("--kinds", default="tvblf_nn,pd")
    a = ap.parse_args()
    if a.what == "prepare":
        prepare(a.folder, a.specs)
    else:
        run(a.folder, a.tags, a.rounds, a.steps, a.kinds.split(","))


if __name__ == "__main__":
    main()
