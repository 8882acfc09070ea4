"""The flange's path (``cartesian``): desired and actual in the three planes of the world frame, and the errors.

From the log's task/ group (sim/task_log.py): the desired flange position p_d (the reference's forward
kinematics, the path itself for a Cartesian reference) dashed in black, each run's actual p in its colour, in the
x-y, x-z and y-z planes at equal scale; below, the position error |p - p_d| and the orientation error over time.
A log without the task/ group (written before tvblf logged the flange) gets a panel saying so.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from tvblf_cli.figures.data import RunData
from tvblf_cli.figures.panels import _grid_height, _note, _title, minmax_decimate
from tvblf_cli.figures.style import REF_COLOR, RUN_COLORS, Style, _Canvas, _run_kw, _with_style

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

TASK_SIGNALS = ("task/flange_pos", "task/flange_pos_d", "task/position_error", "task/orientation_error")
"""What the figure reads (figures.data.OPTIONAL lists them)."""
PLANES = ((0, 1, "x", "y"), (0, 2, "x", "z"), (1, 2, "y", "z"))


def _has_task(run: RunData) -> bool:
    return all(k in run.signals for k in TASK_SIGNALS)


def _path(points: np.ndarray, max_points: int) -> np.ndarray:
    """At most ``max_points`` of a path, evenly spaced in time (a path is smooth where it matters)."""
    step = max(1, int(np.ceil(len(points) / max_points)))
    return points[::step]


@_with_style
def plot_cartesian(runs: list[RunData], style: Style) -> "Figure":
    """Desired and actual flange path in three planes; position and orientation error against time."""
    with_task = [r for r in runs if _has_task(r)]
    canvas = _Canvas(style, _grid_height(style, 5))
    fig = canvas.fig
    if not with_task:
        ax = fig.add_subplot(1, 1, 1)
        ax.set_axis_off()
        _note(ax, "no task/ datasets for " + ", ".join(r.name for r in runs) + " (a log written before tvblf "
              "logged the flange's pose)")
        return fig
    gs = fig.add_gridspec(3, 3, height_ratios=[1.5, 1.0, 1.0])
    plane_axes = [fig.add_subplot(gs[0, c]) for c in range(3)]
    ref = with_task[0]["task/flange_pos_d"]
    for ax, (a, b, la, lb) in zip(plane_axes, PLANES):
        pd = _path(ref, style.max_points)
        ax.plot(pd[:, a], pd[:, b], color=REF_COLOR, lw=0.9, ls="--", zorder=4, label="desired $p_d$")
        for i, run in enumerate(runs):
            if not _has_task(run):
                continue
            p = _path(run["task/flange_pos"], style.max_points)
            ax.plot(p[:, a], p[:, b], color=RUN_COLORS[i % len(RUN_COLORS)], lw=0.8, zorder=3,
                    label=run.label if len(runs) > 1 else "actual $p$")
            ax.plot(p[:1, a], p[:1, b], "o", ms=2.5, color=RUN_COLORS[i % len(RUN_COLORS)], zorder=5, label="_")
        ax.set_xlabel(f"{la} [m]")
        ax.set_ylabel(f"{lb} [m]")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_title(f"{la}-{lb} plane")
    errors = [fig.add_subplot(gs[1, :]), None]
    errors[1] = fig.add_subplot(gs[2, :], sharex=errors[0])
    for ax, key, unit, what in ((errors[0], "task/position_error", "m", "position error |p - p_d|"),
                                (errors[1], "task/orientation_error", "rad", "orientation error")):
        peaks = []
        for i, run in enumerate(runs):
            if not _has_task(run):
                continue
            e = run[key]
            peaks.append(f"{np.nanmax(e):.3g}" if np.isfinite(e).any() else "n/a")
            t, y = minmax_decimate(run.time, e, style.max_points)
            ax.plot(t, y, label="_", **_run_kw(i, runs), lw=0.7)
        ax.set_ylabel(f"[{unit}]")
        ax.set_title(what, loc="left")
        _note(ax, f"max {' | '.join(peaks)} {unit}")
    errors[0].tick_params(labelbottom=False)
    errors[1].set_xlabel("time t [s]")
    missing = [r.name for r in runs if not _has_task(r)]
    if missing:
        _note(plane_axes[0], "no task/ datasets: " + ", ".join(missing))
    handles, labels = plane_axes[0].get_legend_handles_labels()
    title = _title("Flange path (world frame)", runs, style.width) if style.title else None
    fig.legend(handles, labels, loc="outside upper center", ncols=min(len(labels), 3), title=title)
    return fig
