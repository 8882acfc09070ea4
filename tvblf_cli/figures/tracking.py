"""Tracking errors: Fig. 1a / Fig. 3 (``position_error``, with the envelope) and Fig. 1b (``velocity_error``)."""

from __future__ import annotations

from typing import TYPE_CHECKING
import math
from typing import Sequence

import numpy as np

from tvblf_cli.figures.data import RunData, _pretty_joint
from tvblf_cli.figures.panels import (
    _check_joints, _finish, _fmt_angle, _grid_height, _joint_grid, _joint_title, _line, _note, _per_joint, _rms_note,
    _robust_limits, _scale_for, _whole_rms, minmax_decimate, rms_window_text, steady,
)
from tvblf_cli.figures.style import LIMIT_COLOR, REF_COLOR, REF_DASH, RUN_COLORS, Style, _Canvas, _run_kw, _with_style

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure


FIT_RATIO = 4.0
"""An envelope edge is drawn in an error panel when it lies within FIT_RATIO times the largest error shown;
beyond that it would squash the error to a flat line, and the panel states the smallest margin instead."""


ENVELOPE_LABEL = "envelope edges"


OUTSIDE_LABEL = "outside the envelope"


INSIDE_LABEL = "inside the envelope"


INSIDE_COLOR = "#2CA25F"


ENVELOPE_COLOR = "#555555"
ENVELOPE_LS = "-"
ENVELOPE_LW = 0.8
"""The edges of the envelope the runs share: neutral grey and solid, unlike any run's colour or dash (style.RUN_COLORS,
RUN_DASHES), and drawn once however many runs share it. Drawn per run, four identical pairs of edges in four run
colours and dashes looked like four more error curves."""

OWN_EDGE_LW = 0.6
OWN_EDGE_LS = (0, (1.0, 1.0))
"""The edges of an envelope only some runs have: thin and dotted, in the colour of the first of them."""


def envelope_groups(runs: Sequence[RunData], j: int) -> list[list[int]]:
    """Indices of the runs grouped by identical envelopes of joint j (to 1e-12 rad on their common time span), the
    largest group first (the first run's on a tie), each group in run order."""
    groups: list[list[int]] = []
    for i, run in enumerate(runs):
        for members in groups:
            ref = runs[members[0]]
            m = min(len(ref.time), len(run.time))
            if m and np.array_equal(ref.time[:m], run.time[:m]) and all(
                np.allclose(ref[key][:m, j], run[key][:m, j], rtol=0.0, atol=1e-12, equal_nan=True)
                for key in ("envelope/lower", "envelope/upper")
            ):
                members.append(i)
                break
        else:
            groups.append([i])
    return sorted(groups, key=lambda g: (-len(g), g[0]))


def _own_edges(ax: "Axes", t: np.ndarray, lower: np.ndarray, upper: np.ndarray, members: Sequence[int],
               runs: Sequence[RunData], style: Style) -> None:
    """The edges of an envelope not shared by the first group, labelled with the runs that have it."""
    label = "envelope of " + ", ".join(runs[k].label for k in members)
    color = RUN_COLORS[members[0] % len(RUN_COLORS)]
    for y, lab in ((lower, label), (upper, "_")):
        tt, yy = minmax_decimate(t, y, style.max_points)
        ax.plot(tt, yy, color=color, lw=OWN_EDGE_LW, ls=OWN_EDGE_LS, zorder=2, label=lab)


def _shade_outside(ax: "Axes", t: np.ndarray, lower: np.ndarray, upper: np.ndarray, big: float, color: str,
                   first: bool, style: Style) -> None:
    """Red tint beyond the envelope's edges and the edges as dashed lines."""
    tl, lo = minmax_decimate(t, lower, style.max_points)
    tu, hi = minmax_decimate(t, upper, style.max_points)
    ax.fill_between(tl, lo, -big, color=LIMIT_COLOR, alpha=0.10, lw=0, zorder=1,
                    label=OUTSIDE_LABEL if first else "_")
    ax.fill_between(tu, hi, big, color=LIMIT_COLOR, alpha=0.10, lw=0, zorder=1)
    ax.plot(tl, lo, color=color, lw=ENVELOPE_LW, ls=ENVELOPE_LS, zorder=2, label=ENVELOPE_LABEL if first else "_")
    ax.plot(tu, hi, color=color, lw=ENVELOPE_LW, ls=ENVELOPE_LS, zorder=2)


@_with_style
def plot_position_error(runs: list[RunData], style: Style) -> "Figure":
    """Fig. 1a: e1 = θ − θd per joint, the envelope's edges (−k_a, +k_b) where they fit the scale, and a panel
    with θ inside the envelope for the joint whose margin is smallest."""
    n = _check_joints(runs)
    canvas = _Canvas(style, _grid_height(style, n + 1))
    fig = canvas.fig
    grid = _joint_grid(fig, n, style.layout, extra=1)
    errors = [r["state/q"] - r["reference/q"] for r in runs]
    scale, unit = _scale_for(errors, "rad")
    for j, ax in enumerate(grid.joints):
        shown = [e[:, j] * scale for e in errors]
        lims = _robust_limits(shown)
        peak = max((float(np.nanmax(np.abs(s))) for s in shown if np.isfinite(s).any()), default=0.0)
        half_width = math.inf  # the narrowest the band ever gets around the reference (shown units)
        margins = []  # per run, the closest θ ever gets to an edge (rad)
        for i, (run, e) in enumerate(zip(runs, errors)):
            _line(ax, style, run.time, e[:, j] * scale, label=run.label if len(runs) > 1 else r"$\theta-\theta_d$",
                  **_run_kw(i, runs))
            below = (run["envelope/lower"][:, j] - run["reference/q"][:, j]) * scale
            above = (run["envelope/upper"][:, j] - run["reference/q"][:, j]) * scale
            with np.errstate(invalid="ignore"):
                if np.isfinite(below).any() and np.isfinite(above).any():
                    half_width = min(half_width, float(np.nanmin(np.minimum(-below, above))))
            margins.append(float(run_margins(run)[j]))
        margin = min(margins)
        fits = math.isfinite(half_width) and half_width <= FIT_RATIO * max(peak, 1e-300)
        rms = _rms_note([e[steady(r), j] * scale for r, e in zip(runs, errors)], unit, _whole_rms(runs, "e1", j, scale))
        m_all = _fmt_angles(margins)
        if fits and lims is not None:
            big = 1e6 * max(peak, 1.0)
            lo_edge, hi_edge = math.inf, -math.inf
            for g, members in enumerate(envelope_groups(runs, j)):
                run = runs[members[0]]
                below = (run["envelope/lower"][:, j] - run["reference/q"][:, j]) * scale
                above = (run["envelope/upper"][:, j] - run["reference/q"][:, j]) * scale
                if g == 0:  # the envelope most runs share: once, neutral, its outside tinted
                    _shade_outside(ax, run.time, below, above, big, ENVELOPE_COLOR, True, style)
                else:
                    _own_edges(ax, run.time, below, above, members, runs, style)
                lo_edge = min(lo_edge, float(np.nanmin(below)))
                hi_edge = max(hi_edge, float(np.nanmax(above)))
            lo, hi = lims
            # show the edges where they come within reach of the error, never so far that the error flattens
            reach = FIT_RATIO * max(abs(lo), abs(hi))
            lo = min(lo, max(lo_edge, -reach) * 1.08)
            hi = max(hi, min(hi_edge, reach) * 1.08)
            ax.set_ylim(lo, hi)
            note = [f"{rms} · min margin {m_all}", f"{rms} · margin {m_all}", rms]
        else:
            if lims is not None:
                ax.set_ylim(*lims)
            note = [f"{rms} · envelope off scale, margin ≥ {m_all}", f"{rms} · margin ≥ {m_all}", rms]
            if not math.isfinite(margin):
                note = [rms]
        _joint_title(ax, runs[0].joint_names[j], note)
    _envelope_panel(grid.extra[0], runs, style)
    _finish(fig, grid, runs, style, "Position error", rf"$\theta-\theta_d$ [{unit}]", window=rms_window_text(runs))
    return fig


def run_margins(run: RunData) -> np.ndarray:
    """Per joint, the smallest distance of θ to the nearer edge over the rows shown (rad; < 0: outside; +inf for a
    joint without a finite edge): analysis.metrics' ``min_margin``."""
    q = run["state/q"]
    with np.errstate(invalid="ignore"):
        margin = np.minimum(q - run["envelope/lower"], run["envelope/upper"] - q)
        return np.nanmin(np.where(np.isfinite(margin), margin, np.inf), axis=0) if len(q) else np.full(run.n, np.inf)


def _fmt_angles(values: Sequence[float]) -> str:
    """'2.35 rad', '4.19 | 3.1 mrad': one or several angles (legend order) in one unit."""
    finite = [abs(v) for v in values if math.isfinite(v)]
    if len(values) == 1 or not finite:
        return " | ".join(_fmt_angle(v) for v in values)
    milli = max(finite) < 0.1
    parts = [(f"{v * 1e3:.3g}" if milli else f"{v:.3g}") if math.isfinite(v) else "n/a" for v in values]
    return " | ".join(parts) + (" mrad" if milli else " rad")


def _envelope_panel(ax: "Axes", runs: Sequence[RunData], style: Style) -> None:
    """θ, θd and the envelope [k_lower, k_upper] of the joint where any run comes closest to an edge; the note gives
    every run's smallest margin (legend order), naming its joint where that is another one."""
    first = runs[0]
    per_run = [run_margins(r) for r in runs]
    closest = np.min(np.stack(per_run), axis=0)
    j = int(np.argmin(closest))
    values = [first["reference/q"][:, j]] + [r["state/q"][:, j] for r in runs]
    values += [first["envelope/lower"][:, j], first["envelope/upper"][:, j]]
    lims = _robust_limits(values, pad=0.05)
    for g, members in enumerate(envelope_groups(runs, j)):
        run = runs[members[0]]
        t, lo, hi = run.time, run["envelope/lower"][:, j], run["envelope/upper"][:, j]
        if g > 0:
            _own_edges(ax, t, lo, hi, members, runs, style)
            continue
        # the allowed band is tinted (not the outside: a band of a few mrad would paint the whole panel red)
        tt, lo_d = minmax_decimate(t, lo, style.max_points)
        _, hi_d = minmax_decimate(t, hi, style.max_points)
        if len(minmax_decimate(t, hi, style.max_points)[0]) == len(tt):
            ax.fill_between(tt, lo_d, hi_d, color=INSIDE_COLOR, alpha=0.12, lw=0, zorder=1, label=INSIDE_LABEL)
        ax.plot(tt, lo_d, color=ENVELOPE_COLOR, lw=ENVELOPE_LW, ls=ENVELOPE_LS, zorder=2, label=ENVELOPE_LABEL)
        _line(ax, style, t, hi, color=ENVELOPE_COLOR, lw=ENVELOPE_LW, ls=ENVELOPE_LS, zorder=2)
    _line(ax, style, first.time, first["reference/q"][:, j], color=REF_COLOR, lw=0.8, ls=REF_DASH,
          label=r"reference $\theta_d$", zorder=4)
    for i, run in enumerate(runs):
        _line(ax, style, run.time, run["state/q"][:, j], label=run.label if len(runs) > 1 else r"$\theta$",
              lw=0.9, **_run_kw(i, runs))
    if lims is not None:
        ax.set_ylim(*lims)
    ax.set_title(f"{_pretty_joint(first.joint_names[j])}: θ in the envelope", loc="left", fontweight="bold")
    smallest = [float(np.min(m)) for m in per_run]
    where = [int(np.argmin(m)) for m in per_run]
    text = _fmt_angles(smallest)
    variants = [f"smallest margin {text}", f"margin {text}", text]
    if any(k != j for k in where):  # a run closest to an edge on another joint: say which, while there is room
        named = " | ".join(_fmt_angle(v) + (f" ({_pretty_joint(first.joint_names[k])})" if k != j else "")
                           for v, k in zip(smallest, where))
        variants = [f"smallest margin {named}", f"margin {named}"] + variants
    _note(ax, variants)
    ax.set_ylabel("θ [rad]")


@_with_style
def plot_velocity_error(runs: list[RunData], style: Style) -> "Figure":
    """Fig. 1b: θ̇ − θ̇d per joint."""
    return _per_joint(runs, style, "Velocity error", lambda r: r["state/dq"] - r["reference/dq"], "rad/s",
                      r"$\dot\theta-\dot\theta_d$", r"$\dot\theta-\dot\theta_d$", rms=True, key="de1")
