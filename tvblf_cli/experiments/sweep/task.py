"""The task a worker runs, one per run: reuse the run's log when it is complete and of the same scenario (this is
what makes a re-run resume), else simulate; then the run's metrics. Picklable by reference, so Dask workers import
it from this module."""

from __future__ import annotations

import json
import math
import os
import socket
import time
import traceback
from pathlib import Path
from typing import Any, Callable

import numpy as np

from tvblf_cli.errors import TvblfError
from tvblf_cli.experiments.sweep.plan import Task


FINAL_STATUSES = ("completed", "diverged", "failed", "stopped")
"""A log with one of these statuses is complete: a re-run of the sweep reuses it (unless --force)."""
KEEP_BYTES = 256 * 2**20
"""A run whose metric datasets fit in this many bytes keeps them in memory while it streams (a 20 s run at 1 kHz:
12 MB) and its metrics are computed from there; a longer one reads them back from its log."""


class _MetricRows:
    """The RunWatch of a sweep run: keeps the datasets the metrics read (if they fit in KEEP_BYTES) and the result."""

    def __init__(self, loaded: Any) -> None:
        self.loaded = loaded
        self.keep: Any = None
        self.result: Any = None

    def begin(self, plant: Any) -> list[Any]:
        from tvblf_cli.analysis.metrics import METRIC_DATASETS
        from tvblf_cli.logs.format import float32_datasets
        from tvblf_cli.logs.memory import KeepRows
        from tvblf_cli.sim.driver import log_columns

        widths = {name: width for name, width, _ in log_columns(plant)}
        rows = -(-plant.n_steps // plant.log_every)
        if rows * sum(max(widths[name], 1) for name in METRIC_DATASETS) * 8 > KEEP_BYTES:
            return []
        float32 = float32_datasets(self.loaded.scenario.simulation.log_float32, list(widths))
        self.keep = KeepRows(METRIC_DATASETS, widths, rows, float32)
        return [self.keep]

    def end(self, result: Any) -> None:
        self.result = result

    def log(self) -> Any:
        """The run's metric datasets and attributes from memory, or None (not kept, or the run wrote no log)."""
        if self.keep is None or self.result is None:
            return None
        return self.keep.log(self.result.path, self.result.attrs)


def metric_function() -> tuple[str, Callable[..., dict[str, np.ndarray]]]:
    """The metrics of a run: ``metrics.all_metrics`` (the compare metrics) when present, else ``run_summary``."""
    from tvblf_cli.analysis import metrics

    if hasattr(metrics, "all_metrics"):
        return "all_metrics", metrics.all_metrics
    return "run_summary", metrics.run_summary


def compute_metrics(log: Any, after: float, cutoff_hz: float) -> dict[str, list[float]]:
    """Every metric of a log as a list per metric (one value per joint, or one value), JSON-ready floats."""
    kind, fn = metric_function()
    raw = fn(log, after=after, cutoff_hz=cutoff_hz) if kind == "all_metrics" else fn(log, after=after)
    out: dict[str, list[float]] = {}
    for name, value in raw.items():
        arr = np.asarray(value, dtype=np.float64).reshape(-1)
        out[str(name)] = [float(x) for x in arr]
    return out


def flange_metrics(path: Path, after: float) -> dict[str, list[float]]:
    """The flange metrics (metrics.TASK_METRICS, one value each) from the log's task/ group: written after the
    loop, so not among the rows a sweep run keeps while it streams; read back from the file (two or three (T,)
    datasets). NaN for a log without the group (written before it existed)."""
    import h5py

    from tvblf_cli.analysis.metrics import TASK_DATASETS, TASK_METRICS, task_metrics
    from tvblf_cli.logs.reader import RunLog

    # Only these datasets, straight from h5py: read_log's checks of the whole file (every attribute, dataset and
    # unit: ~30 ms on a 30 s log) are a tenth of a short run, and this log was written by this very process.
    # Stored float32 values are widened as read_log widens them.
    data: dict[str, np.ndarray] = {}
    try:
        with h5py.File(path, "r", locking=False) as fh:
            for name in ("time", *TASK_DATASETS, "task/margin"):
                if name in fh:
                    data[name] = np.asarray(fh[name][()], dtype=np.float64)
    except (OSError, KeyError, ValueError, TypeError):
        return {name: [math.nan] for name in TASK_METRICS}
    if "time" not in data:
        return {name: [math.nan] for name in TASK_METRICS}
    log = RunLog(path=Path(path), attrs={}, data=data)
    return {name: [float(v)] for name, v in task_metrics(log, after=after).items()}


def _read_status(path: Path) -> tuple[str, str, float]:
    """(status, scenario_yaml, wall_time_s) of a log from its attributes only, or ("", "", nan) if unreadable."""
    import h5py

    try:
        # No HDF5 file lock: a log under its final name is complete and never written again (writers use a
        # temporary name), and a lock inherited by a child another thread forked would refuse the open.
        with h5py.File(path, "r", locking=False) as fh:
            attrs = fh.attrs
            status = attrs.get("status", b"")
            yml = attrs.get("scenario_yaml", b"")
            wall = float(attrs.get("wall_time_s", math.nan))
    except (OSError, KeyError, ValueError, TypeError):
        return "", "", math.nan
    dec = lambda v: v.decode() if isinstance(v, bytes) else str(v)  # noqa: E731
    return dec(status), dec(yml), wall


def _read_log_retrying(path: Path, attempts: int = 8) -> Any:
    """``read_log``, retried for a moment when HDF5 cannot take the file's lock.

    In a worker that runs several runs in threads, a child process forked by one thread (``git rev-parse`` for
    the provenance) inherits, until it closes its descriptors, the file lock another thread's writer held; opening
    the just-renamed log then fails with errno 11 for a few milliseconds.
    """
    from tvblf_cli.analysis.metrics import METRIC_DATASETS
    from tvblf_cli.errors import LogFormatError
    from tvblf_cli.logs import read_log

    for attempt in range(attempts):
        try:
            # the summary records the status (no stderr line per run); only what the metrics read
            return read_log(path, datasets=METRIC_DATASETS, warn=False)
        except LogFormatError as exc:
            if "unable to lock file" not in str(exc) or attempt == attempts - 1:
                raise
            time.sleep(0.01 * 2 ** attempt)
    raise AssertionError("unreachable")  # pragma: no cover


def run_task(task: Task) -> dict[str, Any]:
    """Run one sweep run on a worker (or reuse its complete log) and return its summary row.

    Never raises for a run's own failure: a diverged run is a row with status ``diverged`` (its log kept), a run
    that could not produce a log is ``failed`` with the reason (internal errors also leave
    ``runs/<name>.error.txt`` with the traceback).
    """
    from tvblf_cli.scenario import LoadedScenario, fit_arm, load_scenario_text
    from tvblf_cli.sim.driver import run

    started = time.perf_counter()
    path = Path(task.log_path)
    row: dict[str, Any] = {"run": task.name, "status": "", "reason": "", "reused": False}
    status, yml, _ = _read_status(path) if path.exists() else ("", "", math.nan)
    watch: _MetricRows | None = None
    if not task.force and status in FINAL_STATUSES and yml == task.resolved_yaml:
        row["reused"] = True
    else:
        try:
            scenario = load_scenario_text(task.resolved_yaml, task.scenario_path)
            arm = fit_arm(scenario, task.scenario_path, Path(task.scenario_path).parent)
            loaded = LoadedScenario(scenario, Path(task.scenario_path), task.source_text, task.overrides,
                                    task.extends_chain, arm)
            watch = _MetricRows(loaded)
            run(loaded, path.parent, watch=watch)
        except TvblfError as exc:
            if not path.exists() or _read_status(path)[1] != task.resolved_yaml:
                row.update(status="failed", reason=str(exc))
        except Exception as exc:  # an internal bug in one run must not stop the sweep
            error_file = path.with_name(f"{task.name}.error.txt")
            text = traceback.format_exc()
            try:  # on a remote worker the runs folder may not exist yet (run_sweep made it on the client's disk)
                error_file.parent.mkdir(parents=True, exist_ok=True)
                error_file.write_text(text)
                see = f"see {error_file.name}"
            except OSError as write_error:
                see = f"traceback not saved: {write_error.strerror or write_error}"
            row.update(status="failed", reason=f"internal error {type(exc).__name__}: {exc} ({see})")
    if row["status"] != "failed":
        try:
            kept = watch.log() if watch is not None else None
            log = kept if kept is not None else _read_log_retrying(path)
            row["status"] = log.status
            row["reason"] = str(log.attrs.get("status_reason", ""))
            row["wall_time_s"] = float(log.attrs.get("wall_time_s", math.nan))
            joints = log.attrs.get("joint_names")
            row["joints"] = json.loads(joints) if isinstance(joints, str) else (list(joints) if joints else None)
            row["metrics"] = compute_metrics(log, task.after, task.cutoff_hz)
            row["metrics"].update(flange_metrics(path, task.after))
        except TvblfError as exc:
            row.update(status="failed", reason=str(exc))
        except Exception as exc:  # a metric that cannot cope with this log: record it, keep going
            row.update(status="failed", reason=f"metrics failed: {type(exc).__name__}: {exc}")
    row["task_time_s"] = time.perf_counter() - started
    row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return row
