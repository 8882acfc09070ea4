"""Drawing figures in parallel: each figure is independent of the others, so ``tvblf plot`` and ``tvblf reproduce``
draw them in worker processes, one per core (docs/figures.md, Speed).

The workers are forked from the process that read the logs, once matplotlib and the figure modules are imported and
the fonts loaded: a worker starts in milliseconds, with the runs' arrays shared copy-on-write, and nothing is
pickled but the figure's name on the way in and the written paths on the way back. The figures are the same as
drawn one after another (each is a pure function of its runs and style, tests/figures/test_speed.py), and the paths
come back in the order asked for, whichever worker finished first.
"""

from __future__ import annotations

import os
import signal
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Sequence

if TYPE_CHECKING:  # pragma: no cover
    from tvblf_cli.figures.data import RunData
    from tvblf_cli.figures.style import Style


@dataclass(frozen=True)
class FigureJob:
    """One figure to draw from one set of runs, written in each format into ``out_dir``."""

    runs: int
    """Index of the runs in the list given to :func:`draw_all`."""
    name: str
    out_dir: Path
    formats: tuple[str, ...]
    style: "Style"
    dpi: int


COST = {"position_error": 2.0, "band": 1.3, "reference": 0.6}
"""Relative drawing time of a figure (the rest 1.0): the dearest are handed out first, so that the last one to
finish is a cheap one (measured on a 20 s log of 7 joints, docs/performance.md)."""

_SHARED: list[Sequence["RunData"]] = []
"""The run sets of the current :func:`draw_all`, inherited by the forked workers."""


def default_workers() -> int:
    """The cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def draw_one(job: FigureJob, run_sets: Sequence[Sequence["RunData"]] | None = None) -> list[Path]:
    """Draw one figure and write it in every format; returns the files."""
    from tvblf_cli.figures.catalog import FIGURES, save_figure

    runs = (run_sets if run_sets is not None else _SHARED)[job.runs]
    fig = FIGURES[job.name](runs, job.style)
    return [save_figure(fig, job.out_dir / f"{job.name}.{fmt}", fmt, job.dpi) for fmt in job.formats]


def draw_all(run_sets: Sequence[Sequence["RunData"]], jobs: Sequence[FigureJob], workers: int | None = None,
             keep_going: bool = False) -> list[Any]:
    """Draw every job, in ``workers`` processes (default: every core; 1: here, one after another). Returns the
    written files per job, in the jobs' order. The first error (a TvblfError for an unwritable file, or a bug)
    is raised once the figures already being drawn are written, and the ones not begun are not drawn; with
    ``keep_going`` a job's error is returned in its place instead and the others are drawn."""
    workers = default_workers() if workers is None else workers
    workers = max(1, min(workers, len(jobs)))
    if workers == 1 or not _can_fork():
        out: list[Any] = []
        for job in jobs:
            try:
                out.append(draw_one(job, run_sets))
            except Exception as exc:
                if not keep_going:
                    raise
                out.append(exc)
        return out
    return _draw_forked(run_sets, jobs, workers, keep_going)


def _can_fork() -> bool:
    import multiprocessing

    return "fork" in multiprocessing.get_all_start_methods()


def _ignore_sigint() -> None:
    """Workers leave Ctrl-C to the parent, which stops handing out figures and waits for the ones being drawn (each
    is written atomically), instead of every worker dying with its own traceback."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _warm_up() -> None:
    """Load in the parent what every worker would otherwise load again: the Agg canvas, the fonts (regular, bold)
    and the mathtext parser."""
    import matplotlib

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from tvblf_cli.figures.style import STYLE_RC

    with matplotlib.rc_context(STYLE_RC):
        fig = Figure(figsize=(1, 1), dpi=20)
        FigureCanvasAgg(fig)
        ax = fig.add_subplot()
        ax.set_title("joint 1", loc="left", fontweight="bold")
        ax.set_title(r"$\theta-\theta_d$ ·", loc="right")
        fig.canvas.draw()


def _draw_forked(run_sets: Sequence[Sequence["RunData"]], jobs: Sequence[FigureJob], workers: int,
                 keep_going: bool) -> list[Any]:
    import multiprocessing
    from concurrent.futures import FIRST_EXCEPTION, ProcessPoolExecutor, wait

    _warm_up()
    _SHARED[:] = list(run_sets)
    order = sorted(range(len(jobs)), key=lambda i: -COST.get(jobs[i].name, 1.0))
    results: list[Any] = [None] * len(jobs)
    pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork"), initializer=_ignore_sigint)
    try:
        futures = {pool.submit(draw_one, jobs[i]): i for i in order}
        pending = set(futures)
        while pending:
            finished, pending = wait(pending, return_when=FIRST_EXCEPTION)
            for fut in finished:
                i = futures[fut]
                if keep_going and fut.exception() is not None:
                    results[i] = fut.exception()
                else:
                    results[i] = fut.result()  # raises the worker's error here
    except BaseException:
        pool.shutdown(wait=True, cancel_futures=True)  # the figures being drawn finish (atomic writes)
        raise
    finally:
        pool.shutdown(wait=True)
        _SHARED.clear()
    return results
