"""What each log storage choice costs per simulated step and saves on disk (docs/log-format.md, Storage).

    python benchmarks/bench_storage.py [--duration 20] [--repeats 5]

Every choice runs ``tvblf_cli.sim.driver.run`` on scenarios/paper/fig1_tracking.yaml in this process, with the
streamed run summary as ``tvblf run`` has it, at ``--duration`` and at a tenth of it; the difference over the extra
steps is the marginal cost per step (the per-run costs, plant and file creation, cancel). Choices are interleaved
repeat by repeat and the minimum is kept (CPU time and wall time; the load average is printed).
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CHOICES = {
    "float64 (default)": [],
    "float32 all": ["simulation.log_float32=all"],
    "deflate": ["simulation.log_compression=deflate"],
    "float32 + deflate": ["simulation.log_float32=all", "simulation.log_compression=deflate"],
    "no log (log_every = the run)": ["simulation.log_every=1000000000"],
}


def _run(overrides: list[str], duration: float, name: str, out: Path) -> tuple[float, float, int, int]:
    from tvblf_cli.analysis.streaming import SummaryWatch
    from tvblf_cli.scenario import load_scenario
    from tvblf_cli.sim.driver import run

    loaded = load_scenario(ROOT / "scenarios/paper/fig1_tracking.yaml", [f"duration={duration}", f"name={name}",
                                                                          *overrides])
    c0, t0 = time.process_time(), time.perf_counter()
    result = run(loaded, out, watch=SummaryWatch())
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    size = result.path.stat().st_size
    result.path.unlink()
    return wall, cpu, size, loaded.scenario.n_steps


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=20.0)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    print(f"load average before: {os.getloadavg()}")
    samples: dict[str, list[tuple[float, float]]] = {k: [] for k in CHOICES}
    sizes: dict[str, int] = {}
    with tempfile.TemporaryDirectory(prefix="tvblf-bench-storage-") as tmp:
        out = Path(tmp)
        for over in CHOICES.values():  # warm: compiled code of every variant
            _run(over, args.duration / 10, "warm", out)
        for r in range(args.repeats):
            for name, over in CHOICES.items():
                w1, c1, _, n1 = _run(over, args.duration / 10, f"r{r}a", out)
                w2, c2, size, n2 = _run(over, args.duration, f"r{r}b", out)
                samples[name].append(((w2 - w1) / (n2 - n1), (c2 - c1) / (n2 - n1)))
                sizes[name] = size
    base_cpu = min(c for _, c in samples["float64 (default)"])
    base_size = sizes["float64 (default)"]
    print(f"{'choice':30s} {'file':>9s} {'size':>7s} {'CPU us/step':>12s} {'vs default':>10s} {'wall us/step':>13s}")
    for name, vals in samples.items():
        cpu = min(c for _, c in vals)
        wall = min(w for w, _ in vals)
        print(f"{name:30s} {sizes[name] / 1e6:7.2f} MB {100 * sizes[name] / base_size:6.1f} % {cpu * 1e6:12.2f} "
              f"{cpu / base_cpu:10.2f} {wall * 1e6:13.2f}  (CPU median {statistics.median(c for _, c in vals) * 1e6:.2f})")
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
