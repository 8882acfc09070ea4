"""Is the network learning? (``learning``): learning curves per reference period, N̂ against N, the weights.

Panels: (a) RMS tracking error and (b) the fit ratio RMS(N̂ − N)/RMS(N), each over consecutive reference periods
(every window sees the same task, so a falling curve is learning, not the task changing); (c) the weight norm
‖Ŵ_i‖ and (d) the largest activation of each joint's network at every control step (when the law logs them:
``controller/w_norm``, ``controller/h_max``); (e) N̂ against N over the last whole period, each joint scaled by its
RMS(N): on the diagonal the network carries N, on the horizontal axis it carries nothing.

One run: a line per joint. Several runs: a colour per run, the line the median over the joints and the band their
range.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from tvblf_cli.analysis.metrics import learning_curve
from tvblf_cli.figures.data import RunData
from tvblf_cli.figures.panels import _check_joints, _line, _mark_failures, _pretty_joint, _shade_windows, _time_span
from tvblf_cli.figures.style import NOTE_SIZE, RUN_COLORS, STATUS_COLOR, STYLE_RC, Style, _Canvas, _with_style

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

JOINT_COLORS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#7F7F7F")

FALLBACK_SPAN = 1.0
"""Window of the learning curve (s) for a reference without a period."""


def _span(run: RunData) -> float:
    return run.period if run.period is not None else FALLBACK_SPAN


def _curves(run: RunData) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    if run.full is not None and run.full.learning is not None:  # a long log's rows thinned: its curves over every row
        return run.full.learning
    e1 = run["state/q"] - run["reference/q"]
    return learning_curve(run.time, e1, run["estimate/n_hat"], run["estimate/n_true"], _span(run))


def _draw_per_joint_or_band(ax: "Axes", runs: Sequence[RunData], style: Style, series: Sequence[tuple[np.ndarray, np.ndarray]],
                            markers: bool) -> None:
    """series[i] = (x (K,), y (K, n)) of run i: one line per joint for one run, median and range for several."""
    kw: dict[str, Any] = {"marker": ".", "ms": 3.5} if markers else {}
    if len(runs) == 1:
        x, y = series[0]
        for j in range(y.shape[1]):
            name = _pretty_joint(runs[0].joint_names[j])
            if markers:
                ax.plot(x, y[:, j], color=JOINT_COLORS[j % len(JOINT_COLORS)], lw=0.9, label=name, **kw)
            else:
                _line(ax, style, x, y[:, j], color=JOINT_COLORS[j % len(JOINT_COLORS)], lw=0.8, label=name)
        return
    for i, (run, (x, y)) in enumerate(zip(runs, series)):
        color = RUN_COLORS[i % len(RUN_COLORS)]
        if len(x) == 0:
            ax.plot([], [], color=color, label=run.label)
            continue
        with np.errstate(all="ignore"):
            lo, mid, hi = np.nanmin(y, axis=1), np.nanmedian(y, axis=1), np.nanmax(y, axis=1)
        if markers:
            ax.fill_between(x, lo, hi, color=color, alpha=0.18, lw=0)
            ax.plot(x, mid, color=color, lw=1.0, label=run.label, **kw)
        else:
            _line(ax, style, x, hi, color=color, lw=0.5, alpha=0.6)
            _line(ax, style, x, lo, color=color, lw=0.5, alpha=0.6)
            _line(ax, style, x, mid, color=color, lw=1.0, label=run.label)


def _missing(ax: "Axes", text: str) -> None:
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", fontsize=7, color="#444444")
    ax.set_yticks([])


def _panel_title(ax: "Axes", letter: str, text: str) -> None:
    ax.set_title(f"({letter}) {text}", loc="left", fontsize=STYLE_RC["axes.titlesize"])


@_with_style
def plot_learning(runs: list[RunData], style: Style) -> "Figure":
    """Learning curves (tracking error and fit ratio per reference period), the weights, and N̂ against N."""
    n = _check_joints(runs)
    double = style.size == "double"
    canvas = _Canvas(style, 6.2 if double else 8.0)  # single: a 9.5 in column with its caption
    fig = canvas.fig
    rows, cols = (3, 2) if double else (5, 1)
    axes = fig.subplots(rows, cols, squeeze=False).reshape(-1)
    ax_err, ax_fit, ax_w, ax_h, ax_nn = axes[:5]
    spare = axes[5] if len(axes) > 5 else None
    span_note = "period" if all(r.period is not None for r in runs) else f"{FALLBACK_SPAN:g} s window"

    curves = [_curves(r) for r in runs]
    # (a) tracking error per period
    _draw_per_joint_or_band(ax_err, runs, style, [(c[0], c[1]) for c in curves], markers=True)
    _panel_title(ax_err, "a", f"RMS |θ − θ_d| per reference {span_note}")
    ax_err.set_ylabel("[rad]")
    if any(len(c[0]) and np.nanmax(c[1]) > 0 for c in curves):
        ax_err.set_yscale("log")
    # (b) fit ratio per period
    has_estimate = any(np.isfinite(r["estimate/n_hat"]).any() for r in runs)
    if has_estimate:
        _draw_per_joint_or_band(ax_fit, runs, style, [(c[0], c[2]) for c in curves], markers=True)
        ax_fit.axhline(1.0, color="#444444", lw=0.7, ls=":", zorder=1)
        ax_fit.text(0.99, 1.0, "nothing learned", transform=ax_fit.get_yaxis_transform(), ha="right", va="bottom",
                    fontsize=NOTE_SIZE, color="#444444")
        positive = np.concatenate([c[2][np.isfinite(c[2]) & (c[2] > 0)] for c in curves] + [np.ones(1)])
        if positive.min() < 0.1:  # a fit of a few per cent and "nothing learned" on one readable scale
            ax_fit.set_yscale("log")
            ax_fit.set_ylim(positive.min() / 1.6, max(1.6, min(positive.max() * 1.3, 10.0)))
        else:
            ax_fit.set_ylim(0.0, max(1.1, min(positive.max() * 1.05, 3.0)))
    else:
        _missing(ax_fit, "no estimate N̂ in the log(s)")
    _panel_title(ax_fit, "b", f"fit RMS(N̂ − N)/RMS(N) per {span_note}")
    # (c), (d) the network's own signals
    for ax, key, letter, what, unit in ((ax_w, "controller/w_norm", "c", "weight norm ‖Ŵ‖", "[rad/s²]"),
                                        (ax_h, "controller/h_max", "d", "largest activation max_j h_j", "[1]")):
        have = [r for r in runs if key in r.signals]
        if have:
            _draw_per_joint_or_band(ax, have, style, [(r.time, r[key]) for r in have], markers=False)
            ax.set_ylabel(unit)
            if key == "controller/h_max":
                ax.set_ylim(0.0, 1.05)
        else:
            _missing(ax, f"{key} not in the log(s):\nlogged by tvblf_nn and nn")
        _panel_title(ax, letter, what)
    for ax in (ax_err, ax_fit, ax_w, ax_h):
        _shade_windows(ax, runs)
        _mark_failures(ax, runs)
        ax.set_xlim(*_time_span(runs))
        ax.set_xlabel("time t [s]")
    # (e) N_hat against N over the last whole period, per joint in units of its RMS(N)
    _n_against(ax_nn, runs, n, span_note)
    if spare is not None:
        spare.set_axis_off()
        handles, labels = [], []
        for ax in (ax_err, ax_w):
            h, lab = ax.get_legend_handles_labels()
            for hh, ll in zip(h, lab):
                if ll not in labels and not ll.startswith("_"):
                    handles.append(hh)
                    labels.append(ll)
        if handles:
            spare.legend(handles, labels, loc="center", ncols=2 if len(labels) > 4 else 1)
        spare.text(0.5, 0.02, _summary(runs, curves), transform=spare.transAxes, ha="center", va="bottom",
                   fontsize=NOTE_SIZE, color="#444444")
    else:
        ax_err.legend(loc="best", ncols=2)
    if style.title:
        name = runs[0].name if len(runs) == 1 else f"{len(runs)} runs"
        failed = any(r.failed for r in runs)
        fig.suptitle(f"Learning: {name}" + ("  [a run did not complete]" if failed else ""),
                     color=STATUS_COLOR if failed else "black")
    return fig


def _n_against(ax: "Axes", runs: Sequence[RunData], n: int, span_note: str) -> None:
    drew = False
    for i, run in enumerate(runs):
        span = _span(run)
        t = run.time
        if len(t) == 0:
            continue
        whole = np.floor((t[-1] - t[0]) / span + 1e-9)
        if whole < 1:
            continue
        start = t[0] + (whole - 1) * span
        rows = (t >= start - 1e-12) & (t < start + span - 1e-12)
        for j in range(n):
            true, est = run["estimate/n_true"][rows, j], run["estimate/n_hat"][rows, j]
            ok = np.isfinite(true) & np.isfinite(est)
            scale = float(np.sqrt(np.mean(true[ok] ** 2))) if ok.any() else 0.0
            if not scale > 0:
                continue
            color = JOINT_COLORS[j % len(JOINT_COLORS)] if len(runs) == 1 else RUN_COLORS[i % len(RUN_COLORS)]
            step = max(1, int(ok.sum() // 400))
            ax.plot(true[ok][::step] / scale, est[ok][::step] / scale, ".", ms=1.2, color=color, alpha=0.7,
                    label="_")
            drew = True
    if drew:
        lim = ax.get_xlim()
        big = max(abs(lim[0]), abs(lim[1]), 1.0)
        ax.plot([-big, big], [-big, big], color="#222222", lw=0.7, ls=(0, (3.0, 2.5)), zorder=1)
        ax.axhline(0.0, color="#444444", lw=0.5, zorder=1)
        ax.set_xlim(-big, big)
        ax.set_ylim(-big, big)
        ax.set_xlabel("N / RMS(N)")
        ax.set_ylabel("N̂ / RMS(N)")
    else:
        _missing(ax, "no whole reference period with N and N̂")
    _panel_title(ax, "e", f"N̂ against N, last whole {span_note} (diagonal: fitted)")


def _summary(runs: Sequence[RunData], curves: Sequence[tuple[np.ndarray, np.ndarray, np.ndarray]]) -> str:
    lines = []
    for run, (ends, err, fit) in zip(runs, curves):
        if len(ends) == 0:
            lines.append(f"{run.name}: shorter than one window")
            continue
        last_fit = fit[-1][np.isfinite(fit[-1])]
        fit_text = f"fit {last_fit.min():.3g}–{last_fit.max():.3g}" if last_fit.size else "no fit"
        lines.append(f"{run.name}, last window: RMS |e1| {np.nanmin(err[-1]):.3g}–{np.nanmax(err[-1]):.3g} rad, "
                     f"{fit_text}")
    return "\n".join(lines)
