"""The reference-kind rows of `tvblf bench` alone (issue 25), and the peak memory of sinusoid and Cartesian runs
at two durations.

    nice python benchmarks/bench_references.py [--repeats 5] [--steps 20000] [--memory]

Rows: :func:`tvblf_cli.experiments.bench.reference_costs` on the bench scenario (fig1: iiwa14, tvblf_nn, logged),
each kind timed interleaved with the sinusoid repeat by repeat (min over repeats; the median ratio beside), and the
compiled evaluator alone (the ratio the target is judged on: the evaluator's extra cost over the sinusoid's, added
to the sinusoid's logged step). ``--memory``: the child's own peak RSS (VmHWM) of `tvblf run` of fig1 and of the
Panda circle at 60 s and 3600 s (log_every 10). The load average is printed before and after.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--memory", action="store_true")
    args = ap.parse_args()
    from tvblf_cli.experiments.bench import BenchOptions, default_scenario, reference_costs, tvblf_peak_rss

    print("load average before:", [round(x, 2) for x in os.getloadavg()])
    t0 = time.time()
    res = reference_costs(BenchOptions(scenario=default_scenario(), repeats=args.repeats), args.steps, lambda s: None)
    for kind, r in res.items():
        print(f"{kind:10s} {r['log_step_us']:8.3f} us/step  x{r['ratio_to_sinusoid']:.4f} (median "
              f"x{r['median_ratio_to_sinusoid']:.4f})  evaluate {r['eval_ns']:7.1f} ns  step + evaluator "
              f"x{r['eval_ratio_to_sinusoid']:.4f}  table {r['table_bytes'] / 1e3:.1f} kB  {r['status']}")
    out: dict = {"references": res}
    if args.memory:
        runs = {"sinusoid": ROOT / "scenarios/paper/fig1_tracking.yaml",
                "cartesian": ROOT / "scenarios/examples/tasks/panda_circle_computed_torque.yaml"}
        with tempfile.TemporaryDirectory() as tmp:
            for name, path in runs.items():
                for duration in (60.0, 3600.0):
                    code, wall, rss, err = tvblf_peak_rss(["run", str(path), f"duration={duration!r}",
                                                           "simulation.log_every=10", "--out", tmp, "-q"])
                    print(f"memory {name} {duration:g} s: peak RSS {rss:.1f} MB, {wall:.1f} s, exit {code}")
                    out[f"memory_{name}_{duration:g}"] = rss
    print("load average after:", [round(x, 2) for x in os.getloadavg()], f"({time.time() - t0:.0f} s)")
    print(json.dumps(out))


if __name__ == "__main__":
    main()
