"""What of the runs a figure shows (``tvblf plot --label/--joints/--from/--to``): the parsing of those options, with
one-line errors, and the views of a :class:`RunData` they select. The figures themselves know nothing of them: they
draw whatever joints and rows their runs hold."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Sequence

import numpy as np

from tvblf_cli.errors import TvblfError
from tvblf_cli.figures.data import RunData

TIME_TOL = 1e-12
"""Rows at t >= start - TIME_TOL are in a window, as analysis.metrics.window takes them."""


def parse_joints(text: str | None, runs: Sequence[RunData]) -> list[int] | None:
    """``--joints 1,2,4`` (1-based numbers or joint names, ranges ``2-5``) as 0-based indices in the given order."""
    if text is None:
        return None
    n = runs[0].n
    names = runs[0].joint_names
    allowed = f"joint numbers 1..{n} or names ({', '.join(names)}), e.g. --joints 1,2,4 or 2-5"
    picked: list[int] = []
    for item in (part.strip() for part in text.split(",")):
        if not item:
            raise TvblfError(f"--joints {text!r}: an empty entry; give {allowed}")
        if item in names:
            indices = [names.index(item)]
        elif "-" in item.strip("-") and all(p.strip().isdigit() for p in item.split("-", 1)):
            a, b = (int(p) for p in item.split("-", 1))
            if a > b:
                raise TvblfError(f"--joints {text!r}: the range {item} runs backwards; give {allowed}")
            indices = [k - 1 for k in range(a, b + 1)]
        elif item.isdigit():
            indices = [int(item) - 1]
        else:
            raise TvblfError(f"--joints {text!r}: {item!r} is not a joint; give {allowed}")
        for k in indices:
            if not 0 <= k < n:
                raise TvblfError(f"--joints {text!r}: joint {k + 1} is not in {runs[0].name}, which has {n}; "
                                 f"give {allowed}")
            if k in picked:
                raise TvblfError(f"--joints {text!r}: joint {k + 1} is given twice")
            picked.append(k)
    return picked


def select_joints(run: RunData, joints: Sequence[int]) -> RunData:
    """A view of ``run`` with only ``joints`` (0-based), in that order; every per-joint statistic follows."""
    idx = list(joints)
    # per joint: the joint datasets and a law's per-joint signals; the flange's (task/, 3 columns) are not
    signals = {k: v[:, idx] if v.ndim == 2 and v.shape[1] == run.n and not k.startswith("task/") else v
               for k, v in run.signals.items()}
    full = run.full
    if full is not None:
        learning = None if full.learning is None else (full.learning[0], full.learning[1][:, idx],
                                                       full.learning[2][:, idx])
        full = dataclasses.replace(full, rms={k: v[idx] for k, v in full.rms.items()},
                                   tails={k: [v[j] for j in idx] for k, v in full.tails.items()},
                                   fit=tuple(x[idx] for x in full.fit), learning=learning)
    numbers = run.joint_numbers
    return dataclasses.replace(
        run, signals=signals, joint_names=tuple(run.joint_names[j] for j in idx),
        torque_limits=None if run.torque_limits is None else run.torque_limits[idx], full=full,
        numbers=tuple(numbers[j] for j in idx))


def check_window(start: float | None, end: float | None) -> None:
    """``--from``/``--to`` on their own: finite, not negative, and in order."""
    for value, option in ((start, "--from"), (end, "--to")):
        if value is not None and (not math.isfinite(value) or value < 0):
            raise TvblfError(f"{option} {value:g}: give a time in seconds, 0 or more")
    if start is not None and end is not None and end <= start:
        raise TvblfError(f"--from {start:g} --to {end:g}: the window is empty; --to must be after --from")


def window_rows(time: np.ndarray, start: float | None, end: float | None) -> tuple[int, int]:
    """The rows [first, stop) of a time column (ascending) within [start, end]."""
    first = 0 if start is None else int(np.searchsorted(time, start - TIME_TOL, side="left"))
    stop = len(time) if end is None else int(np.searchsorted(time, end + TIME_TOL, side="right"))
    return first, max(first, stop)


def window_run(run: RunData, start: float | None, end: float | None, path: str | Path = "") -> RunData:
    """A view of ``run`` with the rows in [start, end] (a run reduced from a long log is windowed as it is read,
    figures.reduce). Raises TvblfError when no row is left."""
    if start is None and end is None:
        return run
    first, stop = window_rows(run.time, start, end)
    if stop - first < 2:
        span = f"t = {run.time[0]:g}..{run.time[-1]:g} s" if len(run.time) else "no rows"
        raise TvblfError(f"{path or run.name}: fewer than 2 rows in --from {start if start is not None else 0:g} "
                         f"--to {end if end is not None else math.inf:g} (the log has {span})")
    if first == 0 and stop == len(run.time):
        return run
    signals = {k: v[first:stop] for k, v in run.signals.items()}
    return dataclasses.replace(run, time=run.time[first:stop], signals=signals)


def parse_labels(values: Sequence[str] | None, runs: Sequence[RunData], paths: Sequence[str | Path]) \
        -> list[str | None] | None:
    """``--label`` values: one per log in order, or ``name:label`` pairs, where name is a run's scenario name or
    its log file's name (without .h5). Pairs may leave runs without a label (they keep the default)."""
    if not values:
        return None
    keys = [{run.name, Path(p).stem, Path(p).name} for run, p in zip(runs, paths)]

    def target(value: str) -> str | None:
        head = value.split(":", 1)[0]
        return head if ":" in value and any(head in k for k in keys) else None

    if all(target(v) is not None for v in values):
        labels: list[str | None] = [None] * len(runs)
        for value in values:
            head, label = value.split(":", 1)
            hits = [i for i, k in enumerate(keys) if head in k]
            if len(hits) > 1 and not any(Path(paths[i]).stem == head or Path(paths[i]).name == head for i in hits):
                raise TvblfError(f"--label {value!r}: {head!r} names {len(hits)} of the logs; give the log file's "
                                 "name, or one --label per log in order")
            hits = [i for i in hits if Path(paths[i]).stem == head or Path(paths[i]).name == head] or hits
            if len(hits) > 1:
                raise TvblfError(f"--label {value!r}: {head!r} names {len(hits)} of the logs; give one --label per "
                                 "log in order")
            if not label.strip():
                raise TvblfError(f"--label {value!r}: the label is empty")
            if labels[hits[0]] is not None:
                raise TvblfError(f"--label {value!r}: {head!r} is labelled twice")
            labels[hits[0]] = label
        return labels
    if len(values) != len(runs):
        names = ", ".join(sorted({n for k in keys for n in k if not n.endswith('.h5')}))
        raise TvblfError(f"--label: {len(values)} label(s) for {len(runs)} log(s); give one --label per log in "
                         f"order, or NAME:LABEL pairs where NAME is one of: {names}")
    for value in values:
        if not value.strip():
            raise TvblfError(f"--label {value!r}: the label is empty")
    return list(values)
