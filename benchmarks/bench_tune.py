"""The cost of a tune's trial and a tune's throughput (issue 26; docs/tuning.md, Speed).

    python benchmarks/bench_tune.py [--duration 10] [--trials 24] [--repeat 2] [--lags 1,2] [--json FILE]

On scenarios/constrained/runs/bind_ppc.yaml (PPC in the binding funnel; ``--duration`` s), a space of PPC's two
gains, TPE, batch 8:

- trial against run, in one warm plain process, interleaved: a whole trial as the tune does it (Optuna's ask on an
  in-memory study, ``plan_trial``: the scenario loaded with the trial's values and validated, the sweep task
  ``run_task``: simulate and the metrics, ``judge``, Optuna's tell) against ``tvblf_cli.sim.driver.run`` of the same
  scenario into a new log; ratio of the medians and of the minima (issue 26: a trial within 1.3x of the run alone);
- throughput with --jobs 2: ``run_tune`` on a LocalCluster of 2 workers, trials per second between the end of the
  first batch (workers warm) and the last; against the ceiling: the same sweep task run by 2 plain, pre-warmed
  processes started together, without Dask or Optuna (benchmarks/bench_sweep.py's ceiling), on trials' tasks.
  ``--lags 1,2`` measures both schedules of run.py, interleaved: 1 the batch barrier of studies made before
  2026-12-24, 2 the pipeline (two batches in flight) of new studies.

The machine is shared with other jobs: the measurements alternate (ceiling, tune, in-process; the order reversed in
every other repeat), each with the load average before it; report the medians and the spread.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
from bench_sweep import _spawn_with_worker_env  # noqa: E402

SCENARIO = ROOT / "scenarios/constrained/runs/bind_ppc.yaml"


def _tune_file(tmp: Path, duration: float, trials: int) -> Path:
    import yaml

    path = tmp / "bench.yaml"
    path.write_text(yaml.safe_dump({
        "scenario": str(SCENARIO), "overrides": {"duration": duration},
        "space": {"controller.k1": "loguniform(0.025, 2.5)",
                  "controller.k2": "loguniform(0.5, 2) * [868.5, 2171.25, 694.8, 86.85, 43.425, 43.425, 43.425]"},
        "objective": {"minimize": "rms_e1", "after": 1.0}, "constraints": ["min_margin > 0"], "trials": trials,
        "batch": 8, "sampler": {"kind": "tpe", "seed": 0}, "early_stop": False}))
    return path


def _given_tune_file(tmp: Path, given: Path, trials: int) -> Path:
    """A copy of a tune file (e.g. the tuned study's, scenarios/constrained/tuned/) with ``trials`` and its
    scenario paths made absolute, so that it can live in the temporary folder."""
    import yaml

    body = yaml.safe_load(given.read_text())
    scen = body["scenario"]
    body["scenario"] = ([str((given.parent / s).resolve()) for s in scen] if isinstance(scen, list)
                        else str((given.parent / scen).resolve()))
    body["trials"] = trials
    path = tmp / "bench.yaml"
    path.write_text(yaml.safe_dump(body))
    return path


def _draw(dim, rng):  # type: ignore[no-untyped-def]
    import numpy as np

    if dim.dist == "loguniform":
        return float(np.exp(rng.uniform(np.log(dim.low), np.log(dim.high))))
    if dim.dist == "uniform":
        return float(rng.uniform(dim.low, dim.high))
    if dim.dist == "int":
        return int(rng.integers(int(dim.low), int(dim.high) + 1))
    return dim.choices[int(rng.integers(len(dim.choices)))]


def _tasks(spec, n: int, out: Path) -> list:  # type: ignore[no-untyped-def]
    """n trials' tasks (random values in the space; every condition's run), as the tune would run them."""
    import numpy as np

    from tvblf_cli.experiments.tune.trials import plan_trial

    rng = np.random.default_rng(0)
    tasks = []
    for k in range(n):
        if [d.key for d in spec.space] == ["controller.k1", "controller.k2"] and len(spec.conditions) == 1:
            # the draws of the measurements before --tune-file existed (the same ceiling tasks)
            params = {"controller.k1": float(np.exp(rng.uniform(np.log(0.025), np.log(2.5)))),
                      "controller.k2": float(rng.uniform(0.5, 2.0))}
        else:
            params = {d.key: _draw(d, rng) for d in spec.space}
        tasks += plan_trial(spec, k, params, out).tasks
    return tasks


def _inprocess_worker(tune_file: str, reps: int, out: str, queue) -> None:  # type: ignore[no-untyped-def]
    import optuna

    from tvblf_cli.experiments.sweep.task import run_task
    from tvblf_cli.experiments.tune import load_tune_file
    from tvblf_cli.experiments.tune.study import distribution, make_sampler, quiet_optuna
    from tvblf_cli.experiments.tune.trials import judge, plan_trial
    from tvblf_cli.scenario import load_scenario
    from tvblf_cli.sim.driver import run

    spec = load_tune_file(Path(tune_file))
    runs = Path(out) / "runs"
    runs.mkdir(parents=True, exist_ok=True)
    dists = {d.key: distribution(d) for d in spec.space}
    pairs = []
    feasible: dict = {}  # as run_tune: the envelope check once per condition, not per trial
    with quiet_optuna():
        study = optuna.create_study(directions=["minimize"])
        for k in range(reps + 1):
            t0 = time.perf_counter()
            study.sampler = make_sampler(spec, k)
            trial = study.ask(fixed_distributions=dists)
            plan = plan_trial(spec, k, trial.params, runs, feasible)
            row = run_task(plan.tasks[0])
            outcome = judge(spec, [row])
            if outcome.values:
                study.tell(trial, values=outcome.values)
            else:
                study.tell(trial, state=optuna.trial.TrialState.FAIL)
            t1 = time.perf_counter()
            task = plan.tasks[0]
            loaded = load_scenario(task.scenario_path, [o for o in task.overrides if not o.startswith("name=")]
                                   + [f"name=alone{k}"])
            t2 = time.perf_counter()
            run(loaded, Path(out) / "alone")
            t3 = time.perf_counter()
            if k:  # the first pair warms the process (imports, the compiled loop from numba's cache)
                pairs.append((t1 - t0, t3 - t2))
    queue.put(pairs)


def inprocess_once(tune_file: Path, reps: int, out: Path) -> dict:
    ctx = mp.get_context("spawn")
    queue = ctx.Queue()
    load = os.getloadavg()[0]
    proc = _spawn_with_worker_env(ctx, _inprocess_worker, (str(tune_file), reps, str(out), queue))
    pairs = queue.get()
    proc.join()
    trial, alone = (list(x) for x in zip(*pairs))
    return {"what": "inprocess", "trial_s_median": statistics.median(trial), "run_s_median": statistics.median(alone),
            "trial_vs_run_median": statistics.median(trial) / statistics.median(alone),
            "trial_vs_run_min": min(trial) / min(alone), "load": load}


def tune_once(tune_file: Path, out: Path, lag: int = 2, worker_profile: bool = False) -> dict:
    """``lag`` 2: the pipelined schedule of new studies; 1: the batch barrier of tunes before it (run.py).

    On a LocalCluster of 2 workers made as ``--jobs 2`` makes it (``dask_client``), each warmed by one run first
    (as the ceiling's processes are), the tune given its address: ``warm_trials_per_s`` is the trials over
    ``run_tune``'s whole wall time (opening the study, asking, planning, the runs, telling, the tables; the tail of
    the last runs included, as the ceiling includes its slower process's). ``steady_trials_per_s`` is the earlier
    figure, trials told per second after the first batch's end (it favours lag 2, whose second batch is partly done
    by then). ``worker_profile``: with Dask's statistical profiler on in the workers (Dask's default)."""
    from tvblf_cli.experiments.sweep import execute

    load = os.getloadavg()[0]
    saved = dict(execute.QUIET_HOUSEKEEPING)
    if worker_profile:  # Dask's default, switched off by tvblf's LocalCluster since 2026-12-24b (--ab-profile)
        execute.QUIET_HOUSEKEEPING["distributed.worker.profile.enabled"] = True
    try:
        return _tune_on_cluster(tune_file, out, lag, load, "-profiled" if worker_profile else "")
    finally:
        execute.QUIET_HOUSEKEEPING.clear()
        execute.QUIET_HOUSEKEEPING.update(saved)


def _tune_on_cluster(tune_file: Path, out: Path, lag: int, load: float, suffix: str) -> dict:
    from distributed import get_task_stream, wait

    from tvblf_cli.experiments.sweep.execute import dask_client
    from tvblf_cli.experiments.sweep.task import run_task
    from tvblf_cli.experiments.tune import TuneProgress, load_tune_file, run_tune
    from tvblf_cli.experiments.tune import study as study_module

    study_module.LAG = lag  # read when the study is created (open_study)
    spec = load_tune_file(tune_file)
    stamps: list[float] = []

    class Clock(TuneProgress):
        def update(self, summary, best) -> None:  # type: ignore[no-untyped-def]
            stamps.append(time.perf_counter())

    with dask_client(2) as client:
        workers = list(client.scheduler_info()["workers"])
        warm = _tasks(spec, len(workers), out / "warm")
        wait([client.submit(run_task, t, workers=[w], pure=False) for t, w in zip(warm, workers)])
        cpu0 = _cpu_s()
        workers_cpu0 = client.run(_cpu_s)
        with get_task_stream(client) as stream:
            t0 = time.perf_counter()
            res = run_tune(spec, out, scheduler=client.scheduler.address, progress=Clock(), figures=False)
            t1 = time.perf_counter()
        client_cpu = _cpu_s() - cpu0
        workers_cpu = sum(c - workers_cpu0[w] for w, c in client.run(_cpu_s).items())
        idle, task_s = _idle_share(stream.data, workers)
    first = spec.batch - 1
    steady = (len(stamps) - 1 - first) / (stamps[-1] - stamps[first])
    n = len(res.summaries)
    runs = len(spec.conditions)  # per trial
    return {"what": f"tune-lag{lag}{suffix}", "trials": n, "runs_per_trial": runs, "end_to_end_s": t1 - t0,
            "warm_runs_per_s": n * runs / (t1 - t0), "cpu_s_per_run": (client_cpu + workers_cpu) / (n * runs),
            "warm_trials_per_s": n / (t1 - t0), "steady_trials_per_s": steady, "idle_share": idle,
            "task_compute_s_mean": task_s,
            "client_cpu_s_per_trial": client_cpu / n, "workers_cpu_s_per_trial": workers_cpu / n,
            "cpu_s_per_trial": (client_cpu + workers_cpu) / n, "load": load}


def _cpu_s() -> float:
    """CPU seconds of this process, all its threads (here: the tune's client, the LocalCluster's scheduler and
    nannies; on a worker, by ``client.run``: the worker's runs, its event loop and comms)."""
    import resource

    ru = resource.getrusage(resource.RUSAGE_SELF)
    return ru.ru_utime + ru.ru_stime


def _idle_share(records: list, workers: list) -> tuple[float, float]:
    """The share of the span from the first task's start to the last one's end during which a worker had no task
    computing (Dask's task stream: where each task's compute began and ended on which worker). The barrier shows
    here whatever the machine's load does to the runs themselves. Also the mean compute time of a task: what the
    load did to the runs."""
    spans: dict[str, list[tuple[float, float]]] = {w: [] for w in workers}
    for rec in records:
        for ss in rec.get("startstops", ()):
            if ss["action"] == "compute":
                spans.setdefault(rec["worker"], []).append((ss["start"], ss["stop"]))
    every = [x for v in spans.values() for x in v]
    if not every:
        return float("nan"), float("nan")
    lo, hi = min(a for a, _ in every), max(b for _, b in every)
    busy = 0.0
    for v in spans.values():
        end = lo
        for a, b in sorted(v):
            a, b = max(a, end), max(b, end)
            busy += b - a
            end = b
    return 1.0 - busy / (len(spans) * (hi - lo)), sum(b - a for a, b in every) / len(every)


def _ceiling_worker(tasks: list, barrier, queue) -> None:  # type: ignore[no-untyped-def]
    """bench_sweep's ceiling process, with its CPU time: the tasks in a loop in one plain warm process."""
    from tvblf_cli.experiments.sweep import run_task

    run_task(tasks[0])  # warm: imports, the compiled loop from numba's cache
    barrier.wait()
    t0, c0 = time.perf_counter(), _cpu_s()
    for task in tasks[1:]:
        run_task(task)
    queue.put((time.perf_counter() - t0, _cpu_s() - c0, len(tasks) - 1))


def ceiling_once(tune_file: Path, runs: int, out: Path) -> dict:
    from tvblf_cli.experiments.tune import load_tune_file

    spec = load_tune_file(tune_file)
    tasks = _tasks(spec, runs + 2, out / "runs")
    ctx = mp.get_context("spawn")
    barrier, queue = ctx.Barrier(2), ctx.Queue()
    load = os.getloadavg()[0]
    procs = [_spawn_with_worker_env(ctx, _ceiling_worker, (tasks[i::2], barrier, queue)) for i in range(2)]
    results = [queue.get() for _ in procs]
    for p in procs:
        p.join()
    done = sum(n for _, _, n in results)
    return {"what": "ceiling", "steady_runs_per_s": done / max(t for t, _, _ in results),
            "cpu_s_per_run": sum(c for _, c, _ in results) / done, "load": load}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--trials", type=int, default=24)
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--lags", default="2", help="schedules measured, e.g. 1,2: the barrier against the pipeline")
    ap.add_argument("--ab-profile", action="store_true",
                    help="also the tune with Dask's worker profiler on (Dask's default; tvblf's cluster turns it off)")
    ap.add_argument("--tune-file", type=Path, help="measure this tune file (its conditions, space, durations) instead "
                    "of the default PPC one; --duration is then ignored; throughput in runs (trials x conditions)")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    lags = [int(x) for x in args.lags.split(",")]
    results = []
    with tempfile.TemporaryDirectory(prefix="tvblf-bench-tune-") as tmp:
        tmp_path = Path(tmp)
        tune_file = (_given_tune_file(tmp_path, args.tune_file.resolve(), args.trials) if args.tune_file
                     else _tune_file(tmp_path, args.duration, args.trials))
        from tvblf_cli.experiments.tune import load_tune_file

        conditions = len(load_tune_file(tune_file).conditions)
        for rep in range(args.repeat):
            profiled = [f"tune-lag{lags[-1]}-profiled"] if args.ab_profile else []
            # a trial against one run alone needs one condition
            order = ["ceiling", *[f"tune-lag{lag}" for lag in lags], *profiled, *(["inprocess"] * (conditions == 1))]
            for what in (order if rep % 2 == 0 else order[::-1]):
                out = tmp_path / f"{what}-r{rep}"
                if what == "ceiling":
                    r = ceiling_once(tune_file, args.trials, out)
                    print(f"repeat {rep} ceiling (2 plain processes): {r['steady_runs_per_s']:.3f} runs/s, "
                          f"{r['cpu_s_per_run']:.3f} CPU s per run, load {r['load']:.1f}", flush=True)
                elif what.startswith("tune"):
                    r = tune_once(tune_file, out, int(what.removeprefix("tune-lag")[0]), what.endswith("-profiled"))
                    print(f"repeat {rep} {what} --jobs 2: {r['warm_trials_per_s']:.3f} trials/s on warm workers "
                          f"({r['trials']} in {r['end_to_end_s']:.1f} s; {r['steady_trials_per_s']:.3f} after the "
                          f"first batch); workers idle {100 * r['idle_share']:.1f} % of the span, a run "
                          f"{r['task_compute_s_mean']:.3f} s on them; client "
                          f"{r['client_cpu_s_per_trial']:.3f} CPU s per trial, workers "
                          f"{r['workers_cpu_s_per_trial']:.3f}; load {r['load']:.1f}", flush=True)
                else:
                    r = inprocess_once(tune_file, 8, out)
                    print(f"repeat {rep} in one process: trial median {r['trial_s_median']:.3f} s, run alone "
                          f"{r['run_s_median']:.3f} s: trial / run {r['trial_vs_run_median']:.3f} (minima "
                          f"{r['trial_vs_run_min']:.3f}), load {r['load']:.1f}", flush=True)
                r["repeat"] = rep
                results.append(r)
    ceil = statistics.median(r["steady_runs_per_s"] for r in results if r["what"] == "ceiling")
    if conditions == 1:
        ratio = statistics.median(r["trial_vs_run_median"] for r in results if r["what"] == "inprocess")
        print(f"medians: trial / run alone {ratio:.3f} (limit 1.3)")
    ceilings = {r["repeat"]: r for r in results if r["what"] == "ceiling"}
    for lag in [str(x) for x in lags] + ([f"{lags[-1]}-profiled"] if args.ab_profile else []):
        mine = [r for r in results if r["what"] == f"tune-lag{lag}"]
        tune = statistics.median(r["warm_runs_per_s"] for r in mine)
        idle = statistics.median(r["idle_share"] for r in mine)
        cpu = statistics.median(r["client_cpu_s_per_trial"] for r in mine)
        print(f"  tune --jobs 2, lag {lag}: {tune:.3f} runs/s = {100 * tune / ceil:.1f} % of the 2-process "
              f"ceiling {ceil:.3f} runs/s (ratio of the medians); workers idle {100 * idle:.1f} %; client "
              f"{cpu:.3f} CPU s per trial")
        # the figure to judge (issue 26: >= 90 %): each repeat against the ceiling measured next to it, same load
        paired = [r["warm_runs_per_s"] / ceilings[r["repeat"]]["steady_runs_per_s"] for r in mine]
        print(f"  tune --jobs 2, lag {lag}, paired with each repeat's ceiling: median "
              f"{100 * statistics.median(paired):.1f} % (limit 90 %); per repeat "
              + ", ".join(f"{100 * x:.1f} % (load {r['load']:.1f}/{ceilings[r['repeat']]['load']:.1f})"
                          for x, r in zip(paired, mine)))
        # what the CPU the tune spends per trial allows once two cores are all the tune's (a quiet machine):
        # robust to the load, which stretches wall times far more than CPU times
        bound = [ceilings[r["repeat"]]["cpu_s_per_run"] / r["cpu_s_per_run"] * (1 - r["idle_share"]) for r in mine]
        print(f"  tune --jobs 2, lag {lag}, CPU-bound forecast (ceiling's CPU per run / the tune's, all its processes, "
              f"per trial, x (1 - idle)): median {100 * statistics.median(bound):.1f} %; per repeat "
              + ", ".join(f"{100 * x:.1f} % ({r['cpu_s_per_run']:.3f} vs {ceilings[r['repeat']]['cpu_s_per_run']:.3f} s)"
                          for x, r in zip(bound, mine)))
    if args.json:
        args.json.write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
