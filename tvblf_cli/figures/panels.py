"""Drawing helpers shared by the figure families: joint grids, decimation, scales and spike-free limits, titles,
notes, legends, disturbance windows and failure marks."""

from __future__ import annotations

from typing import TYPE_CHECKING
import math
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable, Sequence

import numpy as np

from tvblf_cli.errors import TvblfError
from tvblf_cli.figures.data import RunData, _pretty_joint
from tvblf_cli.figures.style import (
    NOTE_SIZE, REF_COLOR, REF_DASH, RUN_COLORS, STATUS_COLOR, STYLE_RC, Style, WINDOW_COLOR, _Canvas, _run_kw,
)

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure


def minmax_decimate(t: np.ndarray, y: np.ndarray, max_points: int) -> tuple[np.ndarray, np.ndarray]:
    """Reduce (t, y) to at most ~max_points points keeping each bucket's minimum and maximum in time order.

    Unlike taking every k-th sample, this keeps the visual envelope of an oscillating (chattering) signal.
    """
    count = len(t)
    buckets = max(1, max_points // 2)
    if count <= max_points or count < 4:
        return t, y
    size = count // buckets
    used = size * buckets
    block = y[:used].reshape(buckets, size)
    with np.errstate(invalid="ignore"):
        finite = np.where(np.isfinite(block), block, np.nan)
        all_nan = np.all(np.isnan(finite), axis=1)
        safe = np.where(all_nan[:, None], 0.0, finite)
        lo = np.nanargmin(np.where(np.isnan(safe), np.inf, safe), axis=1)
        hi = np.nanargmax(np.where(np.isnan(safe), -np.inf, safe), axis=1)
    base = np.arange(buckets) * size
    idx = np.sort(np.stack([base + lo, base + hi], axis=1), axis=1).reshape(-1)
    idx = np.concatenate([[0], idx, np.arange(used, count), [count - 1]])
    idx = np.unique(idx)
    yy = y[idx].copy()
    # a bucket that was entirely NaN (a gap) stays a gap
    gaps = np.repeat(all_nan, 2)
    if gaps.any():
        gap_idx = np.sort(np.stack([base, base], axis=1), axis=1).reshape(-1)[gaps]
        yy[np.isin(idx, gap_idx)] = np.nan
    return t[idx], yy


def _scale_for(values: Iterable[np.ndarray], unit: str, small: float = 1.0) -> tuple[float, str]:
    """A factor and unit label so that tick labels stay short and never need a '1e-3' multiplier: rad -> mrad
    when every value is below ``small`` (ticks then stay below 1000)."""
    peak = 0.0
    for v in values:
        finite = np.abs(v[np.isfinite(v)])
        if finite.size:
            peak = max(peak, float(finite.max()))
    if unit.startswith("rad") and 0.0 < peak < small:
        return 1e3, "m" + unit
    return 1.0, unit


def _robust_limits(arrays: Iterable[np.ndarray], pad: float = 0.08) -> tuple[float, float] | None:
    lo, hi = math.inf, -math.inf
    for a in arrays:
        f = a[np.isfinite(a)]
        if f.size:
            lo = min(lo, float(f.min()))
            hi = max(hi, float(f.max()))
    if not math.isfinite(lo):
        return None
    span = hi - lo
    if span <= 0:
        span = max(abs(hi), 1.0) * 0.1
    return lo - pad * span, hi + pad * span


SPIKE_QUANTILE = 0.0025
"""Spike clipping: the axis covers the values between these quantiles (0.25 % of the samples on each side, 50
samples or 50 ms of a 20 s log at 1 ms) when the full range is more than SPIKE_RATIO times wider."""


SPIKE_RATIO = 3.0


def _spike_limits(arrays: Sequence[np.ndarray], pad: float = 0.08,
                  tails: Sequence[Any] | None = None) -> tuple[tuple[float, float] | None, bool]:
    """Axis limits that leave out isolated spikes (the one-step impulse a force step puts into θ̈), and whether
    anything was left out. Without spikes: the full range.

    ``tails``: per array, the whole record's quantile tails when the array holds only a long log's extremes
    (figures.reduce.Tails; None for an array that is the whole record)."""
    full = _robust_limits(arrays, pad)
    if tails is not None and any(t is not None for t in tails):
        from tvblf_cli.figures.quantiles import Tails, quantiles

        kept = [t if t is not None else Tails.of(a) for a, t in zip(arrays, tails)]
        if full is None or sum(t.count for t in kept) < 100:
            return full, False
        lo, hi = quantiles(kept, [SPIKE_QUANTILE, 1 - SPIKE_QUANTILE])
        extent = max(float(t.highs[-1]) for t in kept if t.count) - min(float(t.lows[0]) for t in kept if t.count)
    else:
        finite = np.concatenate([a[np.isfinite(a)] for a in arrays]) if arrays else np.zeros(0)
        if full is None or finite.size < 100:
            return full, False
        lo, hi = (float(x) for x in np.quantile(finite, [SPIKE_QUANTILE, 1 - SPIKE_QUANTILE]))
        extent = float(finite.max() - finite.min())
    span = hi - lo
    if span <= 0 or extent <= SPIKE_RATIO * span:
        return full, False
    return (lo - 0.12 * span, hi + 0.12 * span), True


def _mark_spikes(ax: "Axes", runs: Sequence[RunData], values: Sequence[np.ndarray], lims: tuple[float, float],
                 style: Style, colors: Sequence[str] | None = None) -> None:
    """A small triangle on the axis edge, in the curve's colour, at every time a value runs off the scale."""
    lo, hi = lims
    span_t = max(float(r.time[-1] - r.time[0]) for r in runs if len(r.time) > 1) if runs else 1.0
    for i, (run, v) in enumerate(zip(runs, values)):
        for edge, mask, marker in ((hi, v > hi, "^"), (lo, v < lo, "v")):
            if not mask.any():
                continue
            times = run.time[mask]
            keep = np.concatenate([[True], np.diff(times) > 0.005 * span_t])  # one mark per burst
            color = colors[i] if colors is not None else RUN_COLORS[i % len(RUN_COLORS)]
            ax.plot(times[keep], np.full(int(keep.sum()), edge), ls="none", marker=marker, ms=3.5,
                    color=color, clip_on=False, zorder=6, label="peak beyond the axis")


@dataclass
class _Grid:
    joints: list["Axes"]
    extra: list["Axes"]
    free: "Axes | None"
    time_axes: list["Axes"] = field(default_factory=list)


def _joint_grid(fig: "Figure", n: int, layout: str, extra: int = 0) -> _Grid:
    """Axes for n joints (+ extra panels) sharing the time axis: 2 columns ('grid') or one ('column')."""
    total = n + extra
    ncols = 2 if layout == "grid" else 1
    nrows = math.ceil(total / ncols)
    axes = fig.subplots(nrows, ncols, sharex=True, squeeze=False)
    flat = [axes[r, c] for r in range(nrows) for c in range(ncols)]
    used = flat[:total]
    free = flat[total] if len(flat) > total else None
    for leftover in flat[total + 1:]:
        leftover.set_axis_off()
    if free is not None:
        free.set_axis_off()
    # tick labels only on the lowest used axis of each column
    for c in range(ncols):
        column = [axes[r, c] for r in range(nrows) if axes[r, c] in used]
        for ax in column[:-1]:
            ax.tick_params(labelbottom=False)
        if column:
            column[-1].tick_params(labelbottom=True)
    return _Grid(joints=used[:n], extra=used[n:], free=free, time_axes=list(used))


def _finish(fig: "Figure", grid: _Grid, runs: Sequence[RunData], style: Style, what: str, ylabel: str | None,
            legend_cols: int | None = None, window: str = "") -> None:
    """Shared axis labels, windows, failure marks, the title and the legend; ``window``: the steady-state window
    the panel notes cover ('t ≥ 1 s'), said in the title."""
    from matplotlib.ticker import MaxNLocator

    for ax in grid.time_axes:
        _shade_windows(ax, runs)
        _mark_failures(ax, runs)
        ax.set_xlim(*_time_span(runs))
        ax.xaxis.set_major_locator(MaxNLocator(nbins=6, steps=[1, 2, 2.5, 5, 10]))
    fig.supxlabel("time t [s]")
    if ylabel:
        fig.supylabel(ylabel)
    title = _title(what, runs, style.width, window) if style.title else None
    color = STATUS_COLOR if any(r.failed for r in runs) else "black"
    handles, labels = _collect_legend(fig)
    if grid.free is not None or not handles:
        if title:
            fig.suptitle(title, color=color)
        if handles and grid.free is not None:
            grid.free.legend(handles, labels, loc="center", ncols=1, borderaxespad=0.0)
    else:
        # Constrained layout stacks an 'outside' figure legend over a suptitle: the title goes into the legend.
        ncols = legend_cols or min(len(labels), 3 if style.size == "double" else 2)
        legend = fig.legend(handles, labels, loc="outside upper center", ncols=ncols, title=title,
                            title_fontsize=STYLE_RC["figure.titlesize"])
        if title:
            legend.get_title().set_color(color)
    _fit_notes(fig)


def _time_span(runs: Sequence[RunData]) -> tuple[float, float]:
    """From the first logged time to the end of the longest run (last row plus one logging interval)."""
    starts, ends = [], []
    for r in runs:
        if len(r.time):
            if r.full is not None:  # rows thinned to a long log's extremes: the log's own spacing
                step = r.full.interval if math.isfinite(r.full.interval) else 0.0
            else:
                step = float(np.median(np.diff(r.time))) if len(r.time) > 1 else 0.0
            starts.append(float(r.time[0]))
            ends.append(float(r.time[-1]) + (step if not r.failed else 0.0))
    if not starts:
        return 0.0, 1.0
    lo, hi = min(starts), max(ends)
    return lo, hi if hi > lo else lo + 1.0


def _title(what: str, runs: Sequence[RunData], width_in: float, window: str = "") -> str:
    """The figure title; failed runs are named with their status (and reason, for a single run), wrapped to fit;
    ``window``: the notes' steady-state window."""
    import textwrap

    if len(runs) == 1:
        run = runs[0]
        shown = run.display or (f"{run.name} ({run.law or run.controller})" if run.law or run.controller else run.name)
        lines = [f"{what}: {shown}"]
        if run.failed:
            lines.append(f"{run.status.upper()}" + (f": {run.status_reason}" if run.status_reason else ""))
    else:
        lines = [what]
        failed = [r for r in runs if r.failed]
        if failed:
            lines.append("; ".join(f"{r.display or r.name}: {r.status.upper()}" for r in failed))
    if window:
        lines[0] += f"; notes over {window}"
    # DejaVu Sans averages about 0.55 em per character
    chars = max(20, int(width_in * 72 / (float(STYLE_RC["figure.titlesize"]) * 0.56)))
    return "\n".join(textwrap.fill(line, chars) for line in lines)


def _collect_legend(fig: "Figure") -> tuple[list[Any], list[str]]:
    handles: list[Any] = []
    labels: list[str] = []
    for ax in fig.axes:
        h, l = ax.get_legend_handles_labels()
        for hh, ll in zip(h, l):
            if ll and not ll.startswith("_") and ll not in labels:
                handles.append(hh)
                labels.append(ll)
    return handles, labels


def _shade_windows(ax: "Axes", runs: Sequence[RunData]) -> None:
    """Shade each disturbance window once; a window spanning the whole run (noise, friction) marks nothing."""
    drawn: list[tuple[float, float]] = []
    for run in runs:
        t0 = float(run.time[0]) if len(run.time) else 0.0
        t1 = float(run.time[-1]) if len(run.time) else 0.0
        for w in run.windows:
            if (w.start, w.end) in drawn or (w.start <= t0 and w.end >= t1) or w.start >= t1:
                continue
            drawn.append((w.start, w.end))
            end = w.end if math.isfinite(w.end) else float(run.time[-1]) if len(run.time) else w.start
            label = f"{w.label} active"
            ax.axvspan(w.start, end, color=WINDOW_COLOR, alpha=0.22, lw=0, zorder=0, label=label)


def _mark_failures(ax: "Axes", runs: Sequence[RunData]) -> None:
    """A dotted line where a failed run stopped, when other runs go on past it (else the title says it)."""
    _, end = _time_span(runs)
    for run in runs:
        if run.failed and len(run.time) and float(run.time[-1]) < end - 1e-9 * max(1.0, abs(end)):
            ax.axvline(float(run.time[-1]), color=STATUS_COLOR, lw=0.8, ls=":", zorder=5,
                       label=f"run stopped ({run.status})")


def _line(ax: "Axes", style: Style, t: np.ndarray, y: np.ndarray, **kw: Any) -> None:
    tt, yy = minmax_decimate(t, y, style.max_points)
    ax.plot(tt, yy, **kw)


def _joint_title(ax: "Axes", name: str, note: str | Sequence[str] = "") -> None:
    """Joint name on the left; on the right a note, given as variants from the longest to the shortest: the
    longest that does not run into the name is kept once the layout is known (:func:`_fit_notes`)."""
    ax.set_title(_pretty_joint(name), loc="left", fontweight="bold")
    _note(ax, note)


def _note(ax: "Axes", note: str | Sequence[str]) -> None:
    variants = [note] if isinstance(note, str) else [v for v in note if v]
    variants = [v for v in variants if v]
    if variants:
        ax.set_title(variants[0], loc="right", fontsize=NOTE_SIZE, color="#444444")
        ax._tvblf_notes = variants  # type: ignore[attr-defined]


NOTE_MEASURE_DPI = 100.0
"""Notes are measured at this resolution whatever the output's, so that --dpi 150 and --dpi 600 keep the same note
(text hinted at a low resolution is a little wider)."""


def _fit_notes(fig: "Figure") -> None:
    """Lay the figure out once, then swap each right-hand note for a shorter variant (then a smaller font) until it
    clears the left title by 4 pt; the layout is then frozen, so that saving lays out nothing again.

    A note sits on the title row beside the bolder, taller joint name, so swapping it changes no margin: one layout
    holds. Widths are measured as text, without drawing the figure. (Four layouts and draws per figure, then a fifth
    at saving, were ~40 % of tvblf plot's time.)"""
    axes = [ax for ax in fig.axes if getattr(ax, "_tvblf_notes", None)]
    if not axes:
        return
    from matplotlib.backends.backend_agg import RendererAgg

    layout_once(fig)
    measure = RendererAgg(1, 1, NOTE_MEASURE_DPI)

    def width(title: Any, text: str, size: float | None = None) -> float:
        """The width of ``text`` in ``title``'s font (inches)."""
        if not text:
            return 0.0
        prop = title.get_fontproperties().copy()
        if size is not None:
            prop.set_size(size)
        s, ismath = title._preprocess_math(text)
        return float(measure.get_text_width_height_descent(s, prop, ismath)[0]) / NOTE_MEASURE_DPI

    gap = 4.0 / 72.0
    for ax in axes:
        variants = ax._tvblf_notes  # type: ignore[attr-defined]
        left, right = ax._left_title, ax._right_title  # type: ignore[attr-defined]
        room = ax.get_position().width * fig.get_figwidth()
        taken = width(left, left.get_text()) + gap if left.get_text() else 0.0
        k = 0
        while width(right, variants[k]) > room - taken and k + 1 < len(variants):
            k += 1
        right.set_text(variants[k])
        if width(right, variants[k]) > room - taken:
            right.set_fontsize(5.5)


def layout_once(fig: "Figure") -> None:
    """Run the figure's constrained layout now and freeze its result: later draws (saving, in every format) place
    nothing again. Without this, matplotlib lays the figure out anew at every draw, and savefig draws a figure that
    has any layout engine twice (once, not rendered, to lay it out): no engine at all is left."""
    from matplotlib.layout_engine import ConstrainedLayoutEngine

    engine = fig.get_layout_engine()
    if isinstance(engine, ConstrainedLayoutEngine):
        engine.execute(fig)
        fig.set_layout_engine(None)
        if fig.get_layout_engine() is not None:  # an rc asking for a layout: no placeholder either
            fig._layout_engine = None  # type: ignore[attr-defined]


def _check_joints(runs: Sequence[RunData]) -> int:
    n = runs[0].n
    for r in runs[1:]:
        if r.n != n:
            raise TvblfError(f"cannot overlay runs with {n} and {r.n} joints ({runs[0].name}, {r.name})")
    return n


COLUMN_PANEL_IN = 0.6
"""Height of a stacked panel in the single-column layout: 7 joints and the envelope panel in 5.9 in, which leaves a
9.5 in journal column (IEEE's text height is 9.6 in) room for the caption. (At 0.95 in a panel, 8.5 in.)"""


def _grid_height(style: Style, n_panels: int) -> float:
    if style.layout == "grid":
        rows = math.ceil(n_panels / 2)
        return 1.45 * rows + 0.9
    return COLUMN_PANEL_IN * n_panels + 1.1


def _fmt_angle(value: float, unit: str = "rad") -> str:
    """2.34 rad, 4.19 mrad: a short angle (or angular rate) with a unit that keeps it readable."""
    if not math.isfinite(value):
        return "n/a"
    if abs(value) < 0.1:
        return f"{value * 1e3:.3g} m{unit}"
    return f"{value:.3g} {unit}"


def steady(run: RunData) -> np.ndarray:
    """The rows of the steady-state window t >= run.after (as analysis.metrics.window takes them)."""
    return run.time >= run.after - 1e-12


def rms_window_text(runs: Sequence[RunData]) -> str:
    """'t ≥ 1 s': the window the RMS notes cover, '' when it is every row shown."""
    starts = {r.after for r in runs}
    first = min((float(r.time[0]) for r in runs if len(r.time)), default=0.0)
    after = max(starts)
    return f"t ≥ {after:g} s" if len(starts) == 1 and after > first + 1e-12 else ""


def _rms_note(values: Sequence[np.ndarray], unit: str, whole: Sequence[float | None] | None = None) -> str:
    """'RMS 4.66 mrad' (one run) or 'RMS 4.66 | 4.70 mrad' (runs in legend order); ``values``: each run's series
    over its steady-state rows (:func:`steady`; the figure's title names that window, ``rms_window_text``).

    ``whole``: per value, its RMS over every such row when the array holds only a long log's extremes (None: the
    array is the whole record)."""
    parts = []
    for i, v in enumerate(values):
        known = whole[i] if whole is not None else None
        if known is not None:
            parts.append(f"{known:.3g}" if math.isfinite(known) else "n/a")
            continue
        f = v[np.isfinite(v)]
        parts.append(f"{math.sqrt(float(np.mean(f ** 2))):.3g}" if f.size else "n/a")
    return f"RMS {' | '.join(parts)} {unit}"


def _whole_rms(runs: Sequence[RunData], key: str, j: int, scale: float) -> list[float | None]:
    """Per run, the whole record's RMS of series ``key`` (figures.reduce.RMS_SERIES) for joint j, scaled; None for a
    run that holds its whole record."""
    return [float(r.full.rms[key][j]) * scale if r.full is not None else None for r in runs]


def _whole_tails(runs: Sequence[RunData], key: str, j: int, scale: float) -> list[Any]:
    """Per run, the whole record's quantile tails of series ``key`` (figures.reduce.TAIL_SERIES), scaled."""
    return [r.full.tails[key][j].scaled(scale) if r.full is not None else None for r in runs]


def _unit_tex(unit: str) -> str:
    return unit.replace("^2", "²")


def _limits(arrays: Sequence[np.ndarray], clip_spikes: bool,
            tails: Sequence[Any] | None = None) -> tuple[tuple[float, float] | None, bool]:
    """Limits over the data, leaving isolated spikes out when asked (never for a failed run: its blow-up is the
    point)."""
    if clip_spikes:
        return _spike_limits(arrays, tails=tails)
    return _robust_limits(arrays), False


def _per_joint(runs: list[RunData], style: Style, what: str, signal: Callable[[RunData], np.ndarray], unit: str,
               symbol: str, single_label: str, reference: Callable[[RunData], np.ndarray] | None = None,
               reference_label: str = "", rms: bool = False, clip_spikes: bool = False,
               key: str | None = None) -> "Figure":
    """One panel per joint of ``signal``; ``key`` names that signal among figures.reduce's series (its whole-record
    RMS and quantile tails, for runs reduced from long logs)."""
    n = _check_joints(runs)
    canvas = _Canvas(style, _grid_height(style, n))
    fig = canvas.fig
    grid = _joint_grid(fig, n, style.layout)
    values = [signal(r) for r in runs]
    scale, shown_unit = _scale_for(values, unit)
    for j, ax in enumerate(grid.joints):
        if reference is not None:
            _line(ax, style, runs[0].time, reference(runs[0])[:, j] * scale, color=REF_COLOR, lw=0.8,
                  ls=REF_DASH, label=reference_label, zorder=4)
        for i, (run, v) in enumerate(zip(runs, values)):
            _line(ax, style, run.time, v[:, j] * scale, label=run.label if len(runs) > 1 else single_label,
                  **_run_kw(i, runs))
        shown = [v[:, j] * scale for v in values]
        reduced = key is not None and any(r.full is not None for r in runs)
        tails = _whole_tails(runs, key, j, scale) if reduced and clip_spikes else None  # type: ignore[arg-type]
        lims, clipped = _limits(shown, clip_spikes and not any(r.failed for r in runs), tails)
        if lims is not None:
            ax.set_ylim(*lims)
            if clipped:
                _mark_spikes(ax, runs, shown, lims, style)
        whole = _whole_rms(runs, key, j, scale) if reduced and rms else None  # type: ignore[arg-type]
        note = _rms_note([v[steady(r), j] * scale for r, v in zip(runs, values)], _unit_tex(shown_unit),
                         whole) if rms else ""
        _joint_title(ax, runs[0].joint_names[j], note)
    _finish(fig, grid, runs, style, what, f"{symbol} [{_unit_tex(shown_unit)}]", window=rms_window_text(runs) if rms
            else "")
    return fig
