"""Executing a sweep on Dask: the client (a LocalCluster of worker processes, or a scheduler address), the folder
lock, signals, and collecting rows as runs finish."""

from __future__ import annotations

import contextlib
import os
import secrets
import signal
import time
from pathlib import Path
from typing import Any, Iterator

from tvblf_cli.errors import Interrupted, TvblfError
from tvblf_cli.experiments.sweep.plan import RunSpec, SweepError, SweepPlan
from tvblf_cli.experiments.sweep.summary import SweepResult, write_summary
from tvblf_cli.experiments.sweep.task import run_task


class RunsFailed(TvblfError):
    """The sweep finished (summary written) but some runs could not produce a log: exit 1."""

    exit_code = 1


def default_jobs() -> int:
    """The cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


@contextlib.contextmanager
def _sigint_ignored() -> Iterator[None]:
    """Start worker processes with SIGINT ignored (an ignored signal stays ignored across exec, and Python keeps
    it so), so that Ctrl-C, which the terminal sends to the whole process group, reaches only the sweep's main
    process; that process then shuts the workers down in order instead of each dying with a traceback."""
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


QUIET_HOUSEKEEPING = {
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.worker.profile.enabled": False,
}
"""Dask's periodic housekeeping, slowed for a LocalCluster. The scheduler, the client and every worker's nanny live
in tvblf's own process; their event-loop ticks (20 ms: they only detect a blocked loop), system monitors (0.5 s:
the dashboard's plots, which tvblf does not start) and nannies' memory checks (0.1 s) took 0.11 of a core during a
2-job sweep on 2 cores, a core the workers lacked; with these intervals 0.05-0.06 (docs/performance.md, Sweeps).
Each worker's statistical profiler (for the dashboard's profile page) walks the running task's stack every 10 ms
on the worker's event loop, taking the GIL from the run each time: 25-60 ms of a worker's CPU per 0.33 s run of a
tune, ~9 ms without it (per-thread CPU from /proc; docs/tuning.md, Speed). A scheduler given by address keeps its
own configuration, and its workers theirs."""


@contextlib.contextmanager
def dask_client(jobs: int | None = None, scheduler: str | None = None, timeout: float = 20.0) -> Iterator[Any]:
    """A ``distributed.Client``: connected to ``scheduler``, or to a new LocalCluster of ``jobs`` single-threaded
    worker processes that lives as long as the context."""
    import logging

    from distributed import Client, LocalCluster

    if scheduler:
        try:
            client = Client(scheduler, timeout=timeout)
        except (OSError, TimeoutError, ValueError) as exc:
            raise SweepError(f"--scheduler {scheduler}: cannot connect to a Dask scheduler there ({exc})") from None
        try:
            yield client
        finally:
            client.close()
        return
    import dask

    # Dask's nanny starts workers with MALLOC_TRIM_THRESHOLD_=65536 (to hand freed memory back to the OS). Setting
    # it also switches off glibc's adaptive mmap threshold, so every large array of a run (log rows, the log read
    # back for the metrics) is a fresh mmap with its page faults: 8-10 % of a run's time measured (docs/
    # performance.md, "Sweeps"). A run's arrays are freed when it ends, so a worker's memory stays near one run's.
    no_trim = {"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None}
    with _sigint_ignored(), dask.config.set({**no_trim, **QUIET_HOUSEKEEPING}):
        # No dashboard (it needs bokeh); the scheduler's small HTTP server on a free port, not 8787, so that
        # another Dask cluster on this machine neither blocks nor warns.
        cluster = LocalCluster(n_workers=jobs or default_jobs(), threads_per_worker=1, processes=True,
                               dashboard_address=None, scheduler_kwargs={"dashboard_address": ":0"},
                               silence_logs=logging.CRITICAL)  # e.g. a heartbeat cut by the shutdown: noise;
        # what matters to the user about a run (its error, a lost worker) is in its summary row
        client = Client(cluster)
    try:
        yield client
    finally:
        with contextlib.suppress(Exception):
            client.close(timeout=timeout)
        with contextlib.suppress(Exception):
            cluster.close(timeout=timeout)


class _StopFlag:
    """Set by SIGINT/SIGTERM; the collecting loop polls it (raising from a signal handler could surface anywhere
    in the main thread, e.g. inside Dask's own callbacks, and leave it half-done)."""

    def __init__(self) -> None:
        self.signum: int | None = None


@contextlib.contextmanager
def _stop_on_signals() -> Iterator[_StopFlag]:
    import threading

    flag = _StopFlag()
    if threading.current_thread() is not threading.main_thread():
        yield flag
        return

    def handler(signum: int, frame: Any) -> None:
        flag.signum = flag.signum or signum

    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield flag
    finally:
        for s, h in old.items():
            signal.signal(s, h)


@contextlib.contextmanager
def _folder_lock(out_dir: Path) -> Iterator[None]:
    """One sweep at a time writes to a folder (an advisory lock on DIR/.sweep.lock)."""
    import fcntl

    handle = open(out_dir / ".sweep.lock", "a+")
    try:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise SweepError(f"{out_dir}: another sweep is writing to this folder; wait for it or use --out") from None
        yield
    finally:
        handle.close()


def _remove_stale_temporaries(runs_dir: Path) -> int:
    """Remove hidden temporary logs left by runs that were killed (safe: we hold the folder's lock)."""
    count = 0
    for tmp in runs_dir.glob(".*.h5.tmp-*"):
        with contextlib.suppress(OSError):
            tmp.unlink()
            count += 1
    return count


class Progress:
    """Receives rows as runs finish; the CLI's progress bar implements it. The default does nothing."""

    def start(self, total: int) -> None:
        pass

    def update(self, row: dict[str, Any]) -> None:
        pass

    def close(self) -> None:
        pass


def run_sweep(sweep: SweepPlan, jobs: int | None = None, scheduler: str | None = None,
              progress: Progress | None = None, summary_every_s: float = 10.0) -> SweepResult:
    """Run every run of the plan (reusing complete logs), write DIR/summary.csv and .json, return the rows.

    Raises:
        SweepError: the folder is locked or the scheduler unreachable (before any run).
        Interrupted: SIGINT/SIGTERM; the summary of the runs finished so far is written first.
    """
    from tvblf_cli.logs import check_writable

    out_dir = sweep.out_dir
    runs_dir = out_dir / "runs"
    check_writable(runs_dir)
    progress = progress or Progress()
    rows: list[dict[str, Any] | None] = [None] * len(sweep.runs)
    started = time.perf_counter()
    with _folder_lock(out_dir):
        _remove_stale_temporaries(runs_dir)
        with _stop_on_signals() as flag:
            try:
                if flag.signum is None:
                    with dask_client(jobs, scheduler) as client:
                        if flag.signum is None:
                            _execute(client, sweep, rows, progress, summary_every_s, started, flag)
            finally:
                progress.close()
            result = write_summary(sweep, rows, time.perf_counter() - started)
    if flag.signum is not None:
        name = signal.Signals(flag.signum).name
        done = sum(1 for r in rows if r is not None)
        raise Interrupted(f"{out_dir}: sweep interrupted by {name} after {done} of {len(rows)} runs; "
                          f"{result.summary_csv} has them; run the same command again to resume", flag.signum)
    return result


def _execute(client: Any, sweep: SweepPlan, rows: list[dict[str, Any] | None], progress: Progress,
             summary_every_s: float, started: float, flag: _StopFlag) -> None:
    from distributed import as_completed

    tag = secrets.token_hex(4)
    futures = {}
    for spec in sweep.runs:
        fut = client.submit(run_task, spec.task, key=f"tvblf-run-{tag}-{spec.index}", pure=False,
                            priority=-spec.index)
        futures[fut] = spec
    progress.start(len(sweep.runs))
    last_write = time.perf_counter()
    interval = summary_every_s
    pending = as_completed(futures)
    try:
        while not pending.is_empty():
            if flag.signum is not None:
                break
            batch = pending.next_batch(block=False)
            if not batch:
                time.sleep(0.05)
                continue
            for fut in batch:
                _collect(fut, futures[fut], rows, progress)
            if time.perf_counter() - last_write > interval:
                t0 = time.perf_counter()
                write_summary(sweep, rows, t0 - started)
                last_write = time.perf_counter()
                # a summary of many thousand rows takes a while to write: keep that under 5 % of the time
                interval = max(summary_every_s, 20 * (last_write - t0))
    finally:
        if flag.signum is not None or not pending.is_empty():
            with contextlib.suppress(Exception):
                client.cancel(list(futures))


def _collect(fut: Any, spec: RunSpec, rows: list[dict[str, Any] | None], progress: Progress) -> None:
    try:
        row = fut.result()
    except Exception as exc:  # the worker died (KilledWorker) or the task could not be sent
        row = {"run": spec.name, "status": "failed", "reused": False,
               "reason": f"worker lost: {type(exc).__name__}: {exc}"}
    rows[spec.index] = row
    progress.update(row)
