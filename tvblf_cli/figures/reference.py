"""The desired joint state: Fig. 4 (``reference``)."""

from __future__ import annotations

from typing import TYPE_CHECKING
from typing import Sequence

import numpy as np

from tvblf_cli.figures.data import RunData
from tvblf_cli.figures.panels import _Grid, _check_joints, _finish, _line
from tvblf_cli.figures.style import RUN_COLORS, Style, _Canvas, _with_style

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure


@_with_style
def plot_reference(runs: list[RunData], style: Style) -> "Figure":
    """Fig. 4: the desired joint state θd, θ̇d, θ̈d. Joints (and runs) with identical curves are drawn once."""
    _check_joints(runs)
    double = style.layout == "grid"
    canvas = _Canvas(style, 2.4 if double else 5.2)
    fig = canvas.fig
    axes = fig.subplots(1, 3, sharex=True) if double else fig.subplots(3, 1, sharex=True)
    panels = (("reference/q", r"(a) position $\theta_d$", "rad"), ("reference/dq", r"(b) velocity $\dot\theta_d$", "rad/s"),
              ("reference/ddq", r"(c) acceleration $\ddot\theta_d$", "rad/s²"))
    groups = _reference_groups(runs)
    for ax, (key, title, unit) in zip(axes, panels):
        for g, (label, members) in enumerate(groups):
            run, j = members[0]
            _line(ax, style, run.time, run[key][:, j], color=RUN_COLORS[g % len(RUN_COLORS)], label=label,
                  lw=1.0, zorder=3 + g * 0.01)
        ax.set_title(title, loc="left", fontweight="bold")
        ax.set_ylabel(f"[{unit}]")
        if not double and ax is not axes[-1]:
            ax.tick_params(labelbottom=False)
    grid = _Grid(joints=list(axes), extra=[], free=None, time_axes=list(axes))
    _finish(fig, grid, runs, style, "Desired joint state", None, legend_cols=min(len(groups), 3))
    return fig


def _reference_groups(runs: Sequence[RunData]) -> list[tuple[str, list[tuple[RunData, int]]]]:
    """Group (run, joint) pairs whose θd, θ̇d and θ̈d are identical, in first-seen order, with a label."""
    groups: list[list[tuple[RunData, int]]] = []
    for run in runs:
        for j in range(run.n):
            for members in groups:
                r0, j0 = members[0]
                if r0.time.shape == run.time.shape and np.allclose(r0.time, run.time) and all(
                    np.allclose(r0[k][:, j0], run[k][:, j], rtol=1e-9, atol=1e-12, equal_nan=True)
                    for k in ("reference/q", "reference/dq", "reference/ddq")
                ):
                    members.append((run, j))
                    break
            else:
                groups.append([(run, j)])
    labelled = []
    for members in groups:
        names = sorted({r.name for r, _ in members}, key=[r.name for r in runs].index)
        joints = sorted({j for _, j in members})
        joint_text = _joint_span(joints, runs[0].n, runs[0].numbers or None)
        run_text = "" if len(runs) == 1 or len(names) == len({r.name for r in runs}) else ", ".join(names) + ": "
        labelled.append((run_text + joint_text, members))
    return labelled


def _joint_span(joints: list[int], n: int, numbers: tuple[int, ...] | None = None) -> str:
    """'all joints (1–7)', 'joint 3', 'joints 2–4', 'joints 1, 2, 4': ``joints`` are indices into the runs' joints,
    ``numbers`` their numbers in the arm (a --joints subset; None: all joints, numbered from 1)."""
    if len(joints) == n and n > 1 and numbers is None:
        return f"all joints (1–{n})"
    nums = [numbers[j] if numbers else j + 1 for j in joints]
    if len(nums) == 1:
        return f"joint {nums[0]}"
    if nums == list(range(nums[0], nums[-1] + 1)):
        return f"joints {nums[0]}–{nums[-1]}"
    return "joints " + ", ".join(str(k) for k in nums)
