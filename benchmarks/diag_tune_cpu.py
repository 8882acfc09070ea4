"""Where a tune's CPU goes, process by process and thread by thread, against a plain Dask sweep of the same runs
(issue 26; docs/tuning.md, Speed).

    python benchmarks/diag_tune_cpu.py [--duration 30] [--trials 48] [--repeat 2]

On one LocalCluster of 2 workers made as ``--jobs 2`` makes it, warm: (a) the tune of bench_tune.py, (b) the same
kind of runs submitted straight to the cluster (the sweep's executor: ``run_task`` per run, no Optuna). For each:
wall time, runs per second, and the CPU seconds (from /proc) of every thread of this process (the client, the
scheduler and the nannies live here) and of each worker process, named by their Python thread names; and Dask's
task stream (compute time per run on the workers).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
from bench_tune import _given_tune_file, _tasks, _tune_file  # noqa: E402

TICK = os.sysconf("SC_CLK_TCK")


def _threads_cpu(pid: int) -> dict[int, tuple[float, float, float]]:
    """(CPU s, s runnable but waiting for a core, s of block-I/O delay) of each thread (schedstat, stat)."""
    out = {}
    for tid in os.listdir(f"/proc/{pid}/task"):
        try:
            with open(f"/proc/{pid}/task/{tid}/schedstat") as fh:
                run_ns, wait_ns, _ = (int(x) for x in fh.read().split())
            with open(f"/proc/{pid}/task/{tid}/stat") as fh:
                f = fh.read().rsplit(")", 1)[1].split()
            out[int(tid)] = (run_ns / 1e9, wait_ns / 1e9, int(f[39]) / TICK)
        except OSError:
            pass
    return out


def _names() -> dict[int, str]:
    return {t.native_id: t.name for t in threading.enumerate() if t.native_id is not None}


def _worker_names() -> dict[int, str]:  # run on a worker by client.run
    import threading as th

    return {t.native_id: t.name for t in th.enumerate() if t.native_id is not None}


def _worker_ctx() -> dict:  # run on a worker by client.run
    import os as o
    import threading as th

    import numba

    return {"pid": o.getpid(), "threads": th.active_count(), "numba_threads": numba.config.NUMBA_NUM_THREADS,
            "env": {k: o.environ.get(k) for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                                                  "MALLOC_TRIM_THRESHOLD_", "NUMBA_NUM_THREADS")},
            "nice": o.nice(0), "switchinterval": __import__("sys").getswitchinterval()}


class Sampler:
    """CPU per thread of this process and of the workers, at start and end (threads that ended in between are
    lost: sampled every 0.5 s to keep their last value)."""

    def __init__(self, pids: dict[str, int]) -> None:
        self.pids = pids
        self.start = {k: _threads_cpu(p) for k, p in pids.items()}
        self.last = dict(self.start)
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._loop, name="diag-sampler", daemon=True)
        self.thread.start()

    def _loop(self) -> None:
        while not self.stop.wait(0.5):
            self.last = {k: {**self.last[k], **_threads_cpu(p)} for k, p in self.pids.items()}

    def finish(self) -> dict[str, dict[int, float]]:
        self.stop.set()
        self.thread.join()
        end = {k: {**self.last[k], **_threads_cpu(p)} for k, p in self.pids.items()}
        zero = (0.0, 0.0, 0.0)
        return {k: {tid: tuple(a - b for a, b in zip(v, self.start[k].get(tid, zero))) for tid, v in end[k].items()}
                for k in end}


def _report(label: str, wall: float, n: int, cpu: dict, names: dict, stream: list) -> None:
    comp = [ss["stop"] - ss["start"] for rec in stream for ss in rec.get("startstops", ()) if ss["action"] == "compute"]
    print(f"== {label}: {n} runs in {wall:.2f} s = {n / wall:.3f} runs/s; compute on workers mean "
          f"{statistics.mean(comp):.3f} s, sum {sum(comp):.2f} s", flush=True)
    for proc, threads in cpu.items():
        total = [sum(v[i] for v in threads.values()) for i in range(3)]
        print(f"   {proc}: {total[0]:.2f} CPU s ({total[0] / n * 1000:.1f} ms per run), waiting for a core "
              f"{total[1]:.2f} s, block I/O {total[2]:.2f} s; {len(threads)} threads")
        for tid, v in sorted(threads.items(), key=lambda kv: -kv[1][0])[:4]:
            if v[0] > 0.005:
                print(f"      {names.get(proc, {}).get(tid, '?')} ({tid}): CPU {v[0]:.2f}, wait {v[1]:.2f}, "
                      f"I/O {v[2]:.2f}")


def _ceiling_cpu_worker(tasks: list, barrier, queue) -> None:  # type: ignore[no-untyped-def]
    from tvblf_cli.experiments.sweep import run_task

    run_task(tasks[0])
    barrier.wait()
    t0, c0 = time.perf_counter(), time.process_time()
    for task in tasks[1:]:
        run_task(task)
    queue.put((time.perf_counter() - t0, time.process_time() - c0, len(tasks) - 1))


def ceiling_cpu(spec, runs: int, out: Path) -> None:  # type: ignore[no-untyped-def]
    """bench_tune's ceiling (2 plain warm processes, the same tasks), with each process's CPU time."""
    import multiprocessing as mp

    from bench_sweep import _spawn_with_worker_env

    tasks = _tasks(spec, runs + 2, out / "runs")
    ctx = mp.get_context("spawn")
    barrier, queue = ctx.Barrier(2), ctx.Queue()
    load = os.getloadavg()[0]
    procs = [_spawn_with_worker_env(ctx, _ceiling_cpu_worker, (tasks[i::2], barrier, queue)) for i in range(2)]
    results = [queue.get() for _ in procs]
    for p in procs:
        p.join()
    done = sum(n for _, _, n in results)
    print(f"== ceiling (load {load:.1f}): {done / max(t for t, _, _ in results):.3f} runs/s; CPU per run "
          + ", ".join(f"{c / n:.3f} s (wall {t / n:.3f})" for t, c, n in results), flush=True)


VARIANTS = {
    "default": {},
    "noprofile": {"distributed.worker.profile.enabled": False},
}


def measure(what: str, variant: str, spec, tmp_path: Path, trials: int, rep: int) -> None:  # type: ignore[no-untyped-def]
    import dask
    from distributed import get_task_stream, wait

    from tvblf_cli.experiments.sweep.execute import dask_client
    from tvblf_cli.experiments.sweep.task import run_task
    from tvblf_cli.experiments.tune import run_tune

    with dask.config.set(VARIANTS[variant]), dask_client(2) as client:
        info = client.run(_worker_ctx)
        workers = list(client.scheduler_info()["workers"])
        pids = {"client+scheduler+nannies": os.getpid(), **{f"worker {w[-5:]}": v["pid"] for w, v in info.items()}}
        warm = _tasks(spec, len(workers), tmp_path / f"warm-{what}-{variant}-{rep}")
        wait([client.submit(run_task, t, workers=[w], pure=False) for t, w in zip(warm, workers)])
        out = tmp_path / f"{what}-{variant}-{rep}"
        wnames = {f"worker {w[-5:]}": v for w, v in client.run(_worker_names).items()}
        sampler = Sampler(pids)
        with get_task_stream(client) as stream:
            t0 = time.perf_counter()
            if what == "tune":
                res = run_tune(spec, out, scheduler=client.scheduler.address, figures=False)
                n = len(res.summaries)
            else:
                tasks = _tasks(spec, trials, out / "runs")
                futs = [client.submit(run_task, t, pure=False, priority=-i) for i, t in enumerate(tasks)]
                wait(futs)
                n = len(futs)
            wall = time.perf_counter() - t0
        cpu = sampler.finish()
        names = {"client+scheduler+nannies": _names(), **wnames}
        _report(f"repeat {rep} {what} {variant} (load {os.getloadavg()[0]:.1f})", wall, n, cpu, names, stream.data)


def main() -> None:
    from tvblf_cli.experiments.tune import load_tune_file

    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=30.0)
    ap.add_argument("--trials", type=int, default=48)
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--what", default="tune")
    ap.add_argument("--variants", default="default,noprofile")
    ap.add_argument("--ceiling", action="store_true")
    ap.add_argument("--tune-file", type=Path, help="this tune file instead of bench_tune's (--duration ignored)")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="tvblf-diag-tune-") as tmp:
        tmp_path = Path(tmp)
        tune_file = (_given_tune_file(tmp_path, args.tune_file.resolve(), args.trials) if args.tune_file
                     else _tune_file(tmp_path, args.duration, args.trials))
        spec = load_tune_file(tune_file)
        order = [(w, v) for w in args.what.split(",") for v in args.variants.split(",")]
        for rep in range(args.repeat):
            for what, variant in (order if rep % 2 == 0 else order[::-1]):
                measure(what, variant, spec, tmp_path, args.trials, rep)
            if args.ceiling:
                ceiling_cpu(spec, args.trials, tmp_path / f"ceiling-{rep}")


if __name__ == "__main__":
    main()
