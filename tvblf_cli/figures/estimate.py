"""The network's estimate: Fig. 1e / 2c (``estimate``), the lumped term N against the law's N_hat."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from tvblf_cli.figures.data import RunData
from tvblf_cli.figures.panels import (
    _check_joints, _finish, _grid_height, _joint_grid, _joint_title, _limits, _line, _mark_spikes, rms_window_text,
    steady,
)
from tvblf_cli.figures.style import REF_COLOR, RUN_COLORS, Style, _Canvas, _with_style

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure


@_with_style
def plot_estimate(runs: list[RunData], style: Style) -> "Figure":
    """Fig. 1e / 2c: the lumped term N = τ − W̄θ̈ (solid) against the law's estimate N̂ = W̄ f̂ (dashed)."""
    n = _check_joints(runs)
    canvas = _Canvas(style, _grid_height(style, n))
    fig = canvas.fig
    grid = _joint_grid(fig, n, style.layout)
    multi = len(runs) > 1
    true_label, est_label = r"$N=\tau-\bar W\ddot\theta$", r"estimate $\hat N$"
    dash = (0, (3, 1.5))
    if multi:  # colour names the run, the line style names the quantity
        grid.joints[0].plot([], [], color=REF_COLOR, lw=0.9, label=true_label + " (solid)")
        grid.joints[0].plot([], [], color=REF_COLOR, lw=0.9, ls=dash, label=est_label + " (dashed)")
    for j, ax in enumerate(grid.joints):
        arrays = []
        tails = []  # per array: the whole record's quantile tails of a run reduced from a long log (else None)
        fits = []
        for i, run in enumerate(runs):
            true = run["estimate/n_true"][:, j]
            est = run["estimate/n_hat"][:, j]
            kw = {"color": RUN_COLORS[i % len(RUN_COLORS)], "zorder": 3 + i * 0.01}  # style says N or N̂
            has_true, has_est = bool(np.isfinite(true).any()), bool(np.isfinite(est).any())
            if has_true or multi:  # in an overlay the run keeps its legend entry even without N
                _line(ax, style, run.time, true, lw=0.9, label=run.label if multi else true_label,
                      **(kw if multi else {"color": REF_COLOR, "zorder": 3}))
            arrays.append(true)
            tails.append(run.full.tails["estimate/n_true"][j] if run.full is not None else None)
            if not has_true:  # a law without W̄ (pd, ...): N = τ − W̄θ̈ is undefined and logged as NaN
                fits.append("no N" if has_est else "no N, no N̂")
                if has_est:
                    _line(ax, style, run.time, est, lw=0.9, ls=dash, label="_" if multi else est_label,
                          color=kw["color"], zorder=kw["zorder"] + 1)
                    arrays.append(est)
                    tails.append(run.full.tails["estimate/n_hat"][j] if run.full is not None else None)
                continue
            if has_est:
                _line(ax, style, run.time, est, lw=0.9, ls=dash, label="_" if multi else est_label,
                      color=kw["color"], zorder=kw["zorder"] + 1)
                arrays.append(est)
                tails.append(run.full.tails["estimate/n_hat"][j] if run.full is not None else None)
                if run.full is not None:  # sums over every row of the long log this run was reduced from
                    sum_true, sum_err, rows = (x[j] for x in run.full.fit)
                    ref = float(np.sqrt(sum_true / rows)) if rows else 0.0
                    err = float(np.sqrt(sum_err / rows)) if rows else 0.0
                else:
                    ok = np.isfinite(est) & np.isfinite(true) & steady(run)  # compare's fit_ratio window
                    ref = float(np.sqrt(np.mean(true[ok] ** 2))) if ok.any() else 0.0
                    err = float(np.sqrt(np.mean((est[ok] - true[ok]) ** 2))) if ok.any() else 0.0
                fits.append(f"{err / ref:.2f}" if ref > 0 else "n/a")
            else:
                fits.append("no N̂")
        lims, clipped = _limits(arrays, not any(r.failed for r in runs), tails)
        if lims is None:
            controllers = ", ".join(dict.fromkeys(r.controller for r in runs))
            ax.text(0.5, 0.5, f"not defined for {controllers}:\nno W̄ and no estimate N̂ in the log",
                    transform=ax.transAxes, ha="center", va="center", fontsize=7, color="#444444")
            ax.set_yticks([])
        else:
            ax.set_ylim(*lims)
            if clipped:
                for key in ("estimate/n_true", "estimate/n_hat"):
                    colors = [REF_COLOR if key == "estimate/n_true" and not multi else RUN_COLORS[i % len(RUN_COLORS)]
                              for i in range(len(runs))]
                    _mark_spikes(ax, runs, [np.nan_to_num(r[key][:, j]) for r in runs], lims, style, colors)
        fit = " | ".join(fits)
        _joint_title(ax, runs[0].joint_names[j], [f"RMS(N̂−N)/RMS(N) = {fit}", f"rel. RMS error {fit}", fit])
    _finish(fig, grid, runs, style, "Unknown term and its estimate", r"$N,\ \hat N$ [N m]",
            window=rms_window_text(runs))
    return fig
