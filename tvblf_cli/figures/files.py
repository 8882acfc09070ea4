"""The file layer of ``tvblf plot``: reading logs, the output folder, writing every figure (figures.pool); the table
of figures and the atomic write are in figures.catalog."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from tvblf_cli.errors import LogFormatError
from tvblf_cli.figures.catalog import ARTICLE_FIGURES, FIGURES, save_figure
from tvblf_cli.figures.data import NEEDED, OPTIONAL, RMS_AFTER, RunData, label_runs, run_data
from tvblf_cli.figures.style import Style

__all__ = ["ARTICLE_FIGURES", "FIGURES", "default_out_dir", "load_runs", "save_figure", "write_figures"]


def load_runs(paths: Sequence[str | Path], labels: Sequence[str] | None = None, joints: str | None = None,
              start: float | None = None, end: float | None = None, after: float = RMS_AFTER) -> list[RunData]:
    """Read and check every log before any figure is drawn (one bad file or option: one-line error, nothing
    written), then keep what the figures are to show (figures.select): ``labels`` (one per log, or NAME:LABEL
    pairs), ``joints`` ("1,2,4"), the rows in [``start``, ``end``]; ``after`` starts the notes' RMS window.

    A log longer than figures.reduce.REDUCE_ABOVE_ROWS is read in slabs and reduced to the rows of its drawn
    series' per-bucket extremes, with its whole-record statistics (docs/figures.md, Long logs)."""
    from tvblf_cli.figures.reduce import REDUCE_ABOVE_ROWS, reduced_run
    from tvblf_cli.figures.select import check_window, parse_joints, parse_labels, select_joints, window_run
    from tvblf_cli.logs import read_log

    check_window(start, end)
    lengths = [_rows(p) for p in paths]
    runs = []
    for p, rows in zip(paths, lengths):
        if rows > REDUCE_ABOVE_ROWS:
            run = reduced_run(p, tail_rows=sum(lengths), window=(start, end), after=after)
            if len(run.time) < 2:
                window_run(run, start, end, p)  # says which window and what the log holds
        else:
            log = read_log(p, datasets=("time",) + NEEDED, optional=OPTIONAL)
            if log["state/q"].ndim != 2 or log["state/q"].shape[0] == 0:
                raise LogFormatError(f"{p}: the log has no rows to plot")
            run = window_run(run_data(log), start, end, p)
            run.after = after
        _check_drawable(run, p)
        runs.append(run)
    picked = parse_joints(joints, runs)
    if picked is not None:
        from tvblf_cli.figures.panels import _check_joints

        _check_joints(runs)
        runs = [select_joints(r, picked) for r in runs]
    label_runs(runs, parse_labels(labels, runs, paths))
    return runs


def _check_drawable(run: RunData, path: str | Path) -> None:
    """A log whose times or positions are all non-finite (NaN written over it) has nothing to draw: one line, not
    matplotlib's "Axis limits cannot be NaN or Inf" from deep inside a figure."""
    time = np.asarray(run.time)
    if time.size and not np.isfinite(time).all():
        k = int(np.flatnonzero(~np.isfinite(time))[0])
        raise LogFormatError(f"{path}: dataset 'time' is {time[k]} at row {k}; a run log's times are finite")
    q = run.signals.get("state/q")
    if q is not None and np.asarray(q).size and not np.isfinite(q).any():
        raise LogFormatError(f"{path}: every value of state/q in the window drawn is NaN or infinite; nothing to "
                             "plot")


def _rows(path: str | Path) -> int:
    """The rows of a log (0 when it cannot be told: the reader then says what is wrong with the file)."""
    import h5py

    try:
        with h5py.File(path, "r") as fh:
            return int(fh["time"].shape[0])
    except Exception:  # not HDF5, no time dataset, unreadable: read_log reports it properly
        return 0


def default_out_dir(paths: Sequence[str | Path], runs: Sequence[RunData]) -> Path:
    """``<folder of the first log>/<name>/figures`` for one run, ``<...>/<name1>_vs_<name2>/figures`` for several."""
    first = Path(paths[0])
    names = [r.name for r in runs]
    stem = names[0] if len(names) == 1 else "_vs_".join(dict.fromkeys(names)) or first.stem
    if len(runs) > 1 and len(set(names)) == 1:
        stem = f"{names[0]}_x{len(runs)}"
    return first.parent / stem / "figures"


def write_figures(runs: Sequence[RunData], out_dir: Path, names: Sequence[str] | None = None,
                  formats: Sequence[str] = ("png",), style: Style | None = None, dpi: int = 300,
                  workers: int | None = None) -> list[Path]:
    """Build the named figures and write each in every format; returns the files written, in the order of
    ``names`` then ``formats``. The figures are drawn in ``workers`` processes (default: one per core;
    figures.pool)."""
    import dataclasses

    from tvblf_cli.figures.pool import FigureJob, draw_all
    from tvblf_cli.logs import check_writable

    names = list(names or FIGURES)
    check_writable(out_dir)
    style = dataclasses.replace(style or Style(), dpi=dpi)
    jobs = [FigureJob(0, name, Path(out_dir), tuple(formats), style, dpi) for name in names]
    return [path for paths in draw_all([list(runs)], jobs, workers) for path in paths]
