"""Figures of a sweep from its summary alone: each metric against each axis (docs/sweeps.md, "Plots").

- one grid axis: a line per joint and a thick line for the worst joint, against the axis values;
- two grid axes: a heat map of the worst joint's value over the two axes;
- more grid axes: one panel per axis, every run's worst-joint value against that axis, with the median per value;
- random (Monte Carlo) axes: a histogram of the worst-joint value over the samples (one per grid point when there
  are a few), and that value against each sampled parameter.

With Monte Carlo samples at each grid point, lines and heat maps show the median over the samples (the line plot
also the 25-75 % band). "Worst joint" is :func:`tvblf_cli.experiments.sweep.summary_stat`: the smallest margin, the largest of
every other metric. Runs that did not complete (diverged, failed, not run) are left out of the values and marked:
red crosses on line plots and at heat-map cells, a note with their count elsewhere.

Functions take a :class:`SweepData` and return matplotlib Figures built with the object-oriented API (no pyplot);
:func:`write_sweep_figures` is the file layer used by ``tvblf plot DIR``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from tvblf_cli.errors import LogFormatError

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

JOINT_COLORS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#7F7F7F")
FAIL_COLOR = "#B2182B"
WIDTH_IN = 7.16
"""Two columns of a journal page, as the run figures (tvblf_cli.figures.SIZES['double'])."""
MAX_OVERLAID_HISTOGRAMS = 6
MAX_ANNOTATED_CELLS = 144


@dataclass
class SweepData:
    """A sweep's summary.json: axes, metric names, joints and one dict per run."""

    folder: Path
    axes: list[dict[str, Any]]
    metrics: list[str]
    joints: list[str]
    runs: list[dict[str, Any]]
    samples: int | None = None

    @property
    def grid_axes(self) -> list[dict[str, Any]]:
        return [a for a in self.axes if a["kind"] == "grid"]

    @property
    def random_axes(self) -> list[dict[str, Any]]:
        return [a for a in self.axes if a["kind"] == "random"]


def is_sweep_dir(path: Path) -> bool:
    return path.is_dir() and (path / "summary.csv").is_file()


def load_sweep(folder: str | Path) -> SweepData:
    """Read DIR/summary.json.

    Raises:
        LogFormatError: no summary.json, unreadable, or not a tvblf sweep summary.
    """
    from tvblf_cli.experiments.sweep import SUMMARY_FORMAT

    folder = Path(folder)
    path = folder / "summary.json"
    if not path.is_file():
        raise LogFormatError(f"{folder}: no summary.json (a sweep folder written by 'tvblf sweep' has one)")
    try:
        doc = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise LogFormatError(f"{path}: unreadable sweep summary ({exc})") from None
    if not isinstance(doc, dict) or doc.get("format") != SUMMARY_FORMAT:
        raise LogFormatError(f"{path}: not a tvblf sweep summary of format {SUMMARY_FORMAT!r}")
    _check_summary(path, doc)
    return SweepData(folder, list(doc["axes"]), list(doc["metrics"]), list(doc["joints"]), list(doc["runs"]),
                     doc.get("samples"))


def _check_summary(path: Path, doc: dict[str, Any]) -> None:
    """What the figures read of a summary, checked up front: a summary edited by hand or cut short is one line
    naming the key, not a KeyError inside matplotlib code."""

    def bad(what: str) -> LogFormatError:
        return LogFormatError(f"{path}: {what}; a sweep summary written by 'tvblf sweep' has axes, metrics, joints "
                              "and runs (docs/sweeps.md)")

    for key in ("axes", "metrics", "joints", "runs"):
        if not isinstance(doc.get(key), list):
            raise bad(f"key {key!r} is missing or not a list" if key not in doc else f"{key!r} is not a list")
    for key in ("metrics", "joints"):
        if not all(isinstance(x, str) for x in doc[key]):
            raise bad(f"{key!r} holds something other than names")
    axes = doc["axes"]
    for i, axis in enumerate(axes):
        if not isinstance(axis, dict) or not isinstance(axis.get("key"), str) \
                or axis.get("kind") not in ("grid", "random"):
            raise bad(f"axes[{i}] needs a 'key' and a 'kind' (grid or random)")
        if axis["kind"] == "grid" and (not isinstance(axis.get("values"), list) or not axis["values"]):
            raise bad(f"axes[{i}] ({axis['key']}): a grid axis needs its 'values'")
    for j, run in enumerate(doc["runs"]):
        if not isinstance(run, dict) or not isinstance(run.get("values"), dict):
            raise bad(f"runs[{j}] has no 'values' (the run's axis values)")
        for axis in axes:
            if axis["key"] not in run["values"]:
                raise bad(f"runs[{j}].values has no {axis['key']!r}")
            if axis["kind"] == "grid":
                canon = json.dumps(run["values"][axis["key"]], sort_keys=True)
                if all(json.dumps(v, sort_keys=True) != canon for v in axis["values"]):
                    raise bad(f"runs[{j}].values.{axis['key']} = {run['values'][axis['key']]!r} is not one of the "
                              "axis's values")
        metrics = run.get("metrics", {})
        if not isinstance(metrics, dict):
            raise bad(f"runs[{j}].metrics is not a mapping of metric to per-joint values")
        for name, values in metrics.items():
            if values is not None and (not isinstance(values, list) or not all(
                    v is None or (isinstance(v, (int, float)) and not isinstance(v, bool)) for v in values)):
                raise bad(f"runs[{j}].metrics.{name} is not a list of numbers (one per joint)")


# ----------------------------------------------------------------------------------------------------------------
# Values


def _unit(metric: str) -> str:
    try:
        from tvblf_cli.analysis.metrics import METRICS  # type: ignore[attr-defined]

        info = METRICS.get(metric)
        return str(info.unit) if info is not None else ""
    except ImportError:  # pragma: no cover - metrics.METRICS is optional
        return ""


def metric_label(metric: str, worst: bool = True, unit: str | None = None) -> str:
    """'rms_e1, max over joints [rad]'; ``unit`` replaces the metric's own (a scaled axis: 'mrad')."""
    from tvblf_cli.experiments.sweep import summary_stat

    unit = _unit(metric) if unit is None else unit
    which = f", {summary_stat(metric)} over joints" if worst else ""
    return f"{metric}{which}" + (f" [{unit}]" if unit else "")  # [1]: dimensionless, said as such


def _milli(metric: str, values: np.ndarray) -> tuple[float, str]:
    """(factor, unit): an angle metric whose every value is below 1 is drawn in milli-units, as the run figures do
    (no '1e-3' multiplier over the axis)."""
    unit = _unit(metric)
    finite = np.abs(values[np.isfinite(values)])
    if unit.startswith("rad") and finite.size and 0.0 < finite.max() < 1.0:
        return 1e3, "m" + unit
    return 1.0, unit


def _ok(run: dict[str, Any]) -> bool:
    return run.get("status") == "completed"


def worst_value(run: dict[str, Any], metric: str) -> float:
    """The run's value of ``metric`` for its worst joint (NaN when missing or not completed)."""
    from tvblf_cli.experiments.sweep import aggregate, summary_stat

    values = run.get("metrics", {}).get(metric)
    if not _ok(run) or not values:
        return math.nan
    return aggregate([math.nan if v is None else float(v) for v in values], summary_stat(metric))


def joint_values(run: dict[str, Any], metric: str, n: int) -> np.ndarray:
    values = run.get("metrics", {}).get(metric)
    if not _ok(run) or not values or len(values) != n:
        return np.full(n, np.nan)
    return np.array([np.nan if v is None else float(v) for v in values])


def _numeric(values: Sequence[Any]) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


def _label(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, (list, dict)):
        return json.dumps(v)
    return str(v)


def _positions(axis: dict[str, Any]) -> tuple[np.ndarray, list[str] | None]:
    """x positions for an axis's values: the numbers themselves, or 0..n-1 with labels for other values."""
    values = axis["values"]
    if _numeric(values):
        return np.array(values, dtype=float), None
    return np.arange(len(values), dtype=float), [_label(v) for v in values]


def _value_index(axis: dict[str, Any], value: Any) -> int:
    canon = json.dumps(value, sort_keys=True)
    for i, v in enumerate(axis["values"]):
        if json.dumps(v, sort_keys=True) == canon:
            return i
    raise KeyError(value)  # pragma: no cover - summary rows hold the axis values


def _column_medians(x: np.ndarray, n: int) -> np.ndarray:
    """Median over rows of a (runs, n) array, ignoring NaN; NaN where a column has no number (no warning)."""
    out = np.full(n, np.nan)
    if x.size == 0:
        return out
    ok = ~np.all(np.isnan(x), axis=0)
    if np.any(ok):
        out[ok] = np.nanmedian(x[:, ok], axis=0)
    return out


def _median(values: list[float]) -> float:
    arr = np.asarray(values, dtype=float)
    arr = arr[~np.isnan(arr)]
    return float(np.median(arr)) if arr.size else math.nan


# ----------------------------------------------------------------------------------------------------------------
# Figures


def _figure(height: float) -> "Figure":
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(WIDTH_IN, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _rc() -> dict[str, Any]:
    try:
        from tvblf_cli.figures import STYLE_RC

        return dict(STYLE_RC)
    except ImportError:  # pragma: no cover - plotting is part of the package
        return {}


def _styled(builder: Any) -> Any:
    import functools

    @functools.wraps(builder)
    def wrapped(*args: Any, **kwargs: Any) -> "Figure":
        import matplotlib

        rc = _rc()
        with matplotlib.rc_context(rc):
            fig = builder(*args, **kwargs)
        fig._tvblf_rc = rc  # type: ignore[attr-defined]  # tvblf_cli.figures.save_figure re-applies it
        return fig

    return wrapped


def _title(fig: "Figure", data: SweepData, text: str) -> None:
    n_bad = sum(1 for r in data.runs if not _ok(r))
    note = f"  ({n_bad} of {len(data.runs)} runs not completed: left out)" if n_bad else ""
    fig.suptitle(f"{text}{note}", fontsize=9)


LOG_X_SPAN = 100.0
"""A numeric axis of positive values spanning at least this factor (a gain from 3 to 1000) is drawn on a log scale."""


def _set_x(ax: "Axes", axis: dict[str, Any]) -> None:
    x, labels = _positions(axis)
    if labels is not None:
        ax.set_xticks(x, labels, rotation=30 if max(len(s) for s in labels) > 6 else 0)
    elif len(x) > 1 and np.all(x > 0) and x.max() / x.min() >= LOG_X_SPAN:
        ax.set_xscale("log")
    ax.set_xlabel(axis["key"])


@_styled
def line_figure(data: SweepData, metric: str) -> "Figure":
    """One grid axis: per-joint lines and the worst joint (median over samples, with a 25-75 % band)."""
    axis = data.grid_axes[0]
    x, _ = _positions(axis)
    n = len(data.joints)
    groups: list[list[dict[str, Any]]] = [[] for _ in axis["values"]]
    for run in data.runs:
        groups[_value_index(axis, run["values"][axis["key"]])].append(run)
    fig = _figure(3.2)
    ax = fig.add_subplot()
    per_joint = np.array([_column_medians(np.array([joint_values(r, metric, n) for r in g]), n) for g in groups])
    worst = [[worst_value(r, metric) for r in g] for g in groups]
    if n > 1:
        for j in range(n):
            ax.plot(x, per_joint[:, j], color=JOINT_COLORS[j % len(JOINT_COLORS)], lw=0.8, marker=".", ms=3,
                    label=data.joints[j])
    ax.plot(x, [_median(w) for w in worst], color="black", lw=1.8, marker="o", ms=3.5, label="worst joint")
    if data.random_axes:
        lo = [np.nanpercentile(w, 25) if np.any(~np.isnan(w)) else np.nan for w in map(np.array, worst)]
        hi = [np.nanpercentile(w, 75) if np.any(~np.isnan(w)) else np.nan for w in map(np.array, worst)]
        ax.fill_between(x, lo, hi, color="black", alpha=0.15, lw=0, label="worst joint, 25-75 % of samples")
    bad = [x[i] for i, g in enumerate(groups) for r in g if not _ok(r)]
    if bad:
        ax.plot(bad, np.zeros(len(bad)), linestyle="none", marker="x", color=FAIL_COLOR, ms=6,
                transform=ax.get_xaxis_transform(), clip_on=False, label="run not completed")
    _set_x(ax, axis)
    ax.set_ylabel(metric_label(metric, worst=False))
    ax.legend(ncols=4, loc="best")
    _title(fig, data, f"{metric} against {axis['key']}" + (" (median over samples)" if data.random_axes else ""))
    return fig


MAX_LINE_GROUPS = 4
"""Two grid axes whose second has at most this many values are also drawn as lines: one per value."""


@_styled
def lines_figure(data: SweepData, metric: str) -> "Figure":
    """Two grid axes, the second with few values (learning on/off): the worst joint against the first axis, one line
    per value of the second (median over samples)."""
    ax_x, ax_g = data.grid_axes[0], data.grid_axes[1]
    x, _ = _positions(ax_x)
    fig = _figure(3.2)
    ax = fig.add_subplot()
    for g, value in enumerate(ax_g["values"]):
        per_x: list[list[float]] = [[] for _ in ax_x["values"]]
        for run in data.runs:
            if _value_index(ax_g, run["values"][ax_g["key"]]) == g:
                per_x[_value_index(ax_x, run["values"][ax_x["key"]])].append(worst_value(run, metric))
        ax.plot(x, [_median(v) for v in per_x], color=JOINT_COLORS[g % len(JOINT_COLORS)], lw=1.5, marker="o",
                ms=3.5, label=f"{ax_g['key']} = {_label(value)}")
    bad = [x[_value_index(ax_x, r["values"][ax_x["key"]])] for r in data.runs if not _ok(r)]
    if bad:
        ax.plot(bad, np.zeros(len(bad)), linestyle="none", marker="x", color=FAIL_COLOR, ms=6,
                transform=ax.get_xaxis_transform(), clip_on=False, label="run not completed")
    _set_x(ax, ax_x)
    ax.set_ylabel(metric_label(metric))
    ax.legend(loc="best")
    _title(fig, data, f"{metric} (worst joint) against {ax_x['key']}, one line per {ax_g['key']}"
           + (" (median over samples)" if data.random_axes else ""))
    return fig


@_styled
def heatmap_figure(data: SweepData, metric: str) -> "Figure":
    """Two grid axes: the worst joint's value (median over samples) in each cell."""
    ax_x, ax_y = data.grid_axes[0], data.grid_axes[1]
    nx, ny = len(ax_x["values"]), len(ax_y["values"])
    cells: list[list[list[float]]] = [[[] for _ in range(nx)] for _ in range(ny)]
    failed = np.zeros((ny, nx), dtype=int)
    for run in data.runs:
        i = _value_index(ax_x, run["values"][ax_x["key"]])
        k = _value_index(ax_y, run["values"][ax_y["key"]])
        cells[k][i].append(worst_value(run, metric))
        failed[k, i] += 0 if _ok(run) else 1
    grid = np.array([[_median(c) for c in row] for row in cells])
    fig = _figure(min(2.0 + 0.35 * ny, 6.5))
    ax = fig.add_subplot()
    finite = grid[np.isfinite(grid)]
    norm = None
    if finite.size and np.all(finite > 0) and finite.max() / finite.min() > 100:
        from matplotlib.colors import LogNorm

        norm = LogNorm(finite.min(), finite.max())
    from matplotlib import colormaps

    cmap = colormaps["viridis"].with_extremes(bad="#DDDDDD")  # grey: no completed run in the cell
    image = ax.imshow(np.ma.masked_invalid(grid), origin="lower", aspect="auto", cmap=cmap, norm=norm,
                      interpolation="nearest")
    fig.colorbar(image, ax=ax, label=metric_label(metric))
    _, xlabels = _positions(ax_x)
    _, ylabels = _positions(ax_y)
    ax.set_xticks(range(nx), xlabels or [_label(v) for v in ax_x["values"]])
    ax.set_yticks(range(ny), ylabels or [_label(v) for v in ax_y["values"]])
    ax.set_xlabel(ax_x["key"])
    ax.set_ylabel(ax_y["key"])
    ax.grid(False)
    if nx * ny <= MAX_ANNOTATED_CELLS:
        for k in range(ny):
            for i in range(nx):
                if np.isfinite(grid[k, i]):
                    dark = float(image.norm(grid[k, i])) < 0.6  # viridis is dark below ~60 %
                    ax.text(i, k, f"{grid[k, i]:.3g}", ha="center", va="center", fontsize=6,
                            color="white" if dark else "black")
    bad = np.argwhere(failed > 0)
    if bad.size:
        ax.plot(bad[:, 1], bad[:, 0], linestyle="none", marker="x", color=FAIL_COLOR, ms=9, mew=1.5,
                label="a run did not complete")
        ax.legend(loc="upper left", bbox_to_anchor=(0, -0.12 if ny < 4 else -0.08))
    _title(fig, data, f"{metric}: worst joint" + (" (median over samples)" if data.random_axes else ""))
    return fig


@_styled
def axes_figure(data: SweepData, metric: str) -> "Figure":
    """More than two grid axes: the worst joint's value of every run against each axis, with the median per value."""
    axes = data.grid_axes
    cols = min(3, len(axes))
    rows = math.ceil(len(axes) / cols)
    fig = _figure(2.3 * rows + 0.5)
    panels = fig.subplots(rows, cols, squeeze=False)
    rng = np.random.default_rng(0)  # horizontal jitter of the dots only (deterministic figure)
    for ax, axis in zip(panels.flat, axes):
        x, _ = _positions(axis)
        step = np.min(np.diff(np.sort(x))) if len(x) > 1 else 1.0
        xs, ys, medians = [], [], []
        for i, _v in enumerate(axis["values"]):
            vals = [worst_value(r, metric) for r in data.runs if _value_index(axis, r["values"][axis["key"]]) == i]
            xs += list(x[i] + rng.uniform(-0.08, 0.08, len(vals)) * step)
            ys += vals
            medians.append(_median(vals))
        ax.plot(xs, ys, linestyle="none", marker=".", ms=3, color="#0072B2", alpha=0.6)
        ax.plot(x, medians, color="black", lw=1.5, marker="o", ms=3, label="median")
        _set_x(ax, axis)
    for ax in list(panels.flat)[len(axes):]:
        ax.set_visible(False)
    panels.flat[0].set_ylabel(metric_label(metric))
    _title(fig, data, f"{metric} against each axis (dots: runs, line: median)")
    return fig


@_styled
def monte_carlo_figure(data: SweepData, metric: str) -> "Figure":
    """Random axes: a histogram over the samples, and the value against each sampled parameter."""
    rand = data.random_axes
    grid = data.grid_axes
    groups: dict[str, list[dict[str, Any]]] = {}
    for run in data.runs:
        label = ", ".join(f"{a['key']}={_label(run['values'][a['key']])}" for a in grid) or "all samples"
        groups.setdefault(label, []).append(run)
    if len(groups) > MAX_OVERLAID_HISTOGRAMS:
        groups = {"all runs": list(data.runs)}
    fig = _figure(2.8)
    panels = fig.subplots(1, 1 + len(rand), squeeze=False)[0]
    hist = panels[0]
    all_vals = np.array([worst_value(r, metric) for r in data.runs])
    scale, unit = _milli(metric, all_vals)
    all_vals = all_vals * scale
    finite = all_vals[np.isfinite(all_vals)]
    if finite.size:
        lo, hi = float(finite.min()), float(finite.max())
        bins = np.linspace(lo, hi if hi > lo else lo + 1e-12 + abs(lo) * 1e-9, min(30, max(5, finite.size // 3)) + 1)
        for g, (label, runs) in enumerate(groups.items()):
            vals = np.array([worst_value(r, metric) for r in runs]) * scale
            vals = vals[np.isfinite(vals)]
            hist.hist(vals, bins=bins, histtype="step" if len(groups) > 1 else "stepfilled", lw=1.2,
                      color=JOINT_COLORS[g % len(JOINT_COLORS)], alpha=1.0 if len(groups) > 1 else 0.7,
                      label=f"{label} (n={vals.size})")
        hist.legend(loc="best")
    hist.set_xlabel(metric_label(metric, unit=unit))
    hist.set_ylabel("runs [count]")
    from matplotlib.ticker import MaxNLocator

    hist.yaxis.set_major_locator(MaxNLocator(integer=True))  # a number of runs is whole
    for ax, axis in zip(panels[1:], rand):
        for g, runs in enumerate(groups.values()):
            ax.plot([r["values"][axis["key"]] for r in runs], [worst_value(r, metric) * scale for r in runs],
                    linestyle="none", marker=".", ms=4, color=JOINT_COLORS[g % len(JOINT_COLORS)])
        bad = [r["values"][axis["key"]] for r in data.runs if not _ok(r)]
        if bad:
            ax.plot(bad, np.zeros(len(bad)), linestyle="none", marker="x", color=FAIL_COLOR, ms=6,
                    transform=ax.get_xaxis_transform(), clip_on=False)
        ax.set_xlabel(f"{axis['key']} ~ {axis['spec'].split('(')[0]}")
        ax.set_ylabel(metric_label(metric, unit=unit))
    _title(fig, data, f"{metric} over {len(data.runs)} Monte Carlo runs")
    return fig


def sweep_figures(data: SweepData, metrics: Sequence[str] | None = None) -> list[tuple[str, "Figure"]]:
    """Every figure for the sweep, as (file stem, Figure): per metric, the axis plot and the Monte Carlo plot."""
    names = list(metrics or data.metrics)
    unknown = [m for m in names if m not in data.metrics]
    if unknown:
        raise LogFormatError(f"{data.folder}: metric {unknown[0]!r} is not in the summary "
                             f"(it has: {', '.join(data.metrics)})")
    out: list[tuple[str, Figure]] = []
    n_grid = len(data.grid_axes)
    for metric in names:
        if n_grid == 1:
            out.append((f"line_{metric}", line_figure(data, metric)))
        elif n_grid == 2:
            out.append((f"heatmap_{metric}", heatmap_figure(data, metric)))
            if len(data.grid_axes[1]["values"]) <= MAX_LINE_GROUPS:
                out.append((f"lines_{metric}", lines_figure(data, metric)))
        elif n_grid > 2:
            out.append((f"axes_{metric}", axes_figure(data, metric)))
        if data.random_axes:
            out.append((f"mc_{metric}", monte_carlo_figure(data, metric)))
    return out


def write_sweep_figures(folder: str | Path, out_dir: Path | None = None, formats: Sequence[str] = ("png",),
                        dpi: int = 200, metrics: Sequence[str] | None = None) -> list[Path]:
    """Draw every sweep figure of ``folder`` into ``out_dir`` (default ``folder/plots``); returns the files."""
    from tvblf_cli.logs import check_writable
    from tvblf_cli.figures import save_figure

    data = load_sweep(folder)
    if not data.grid_axes and not data.random_axes:
        raise LogFormatError(f"{folder}: the sweep has no axes with more than one value; nothing to plot against")
    target = Path(out_dir) if out_dir is not None else Path(folder) / "plots"
    figures = sweep_figures(data, metrics)
    check_writable(target)
    written = []
    for stem, fig in figures:
        for fmt in formats:
            written.append(save_figure(fig, target / f"{stem}.{fmt}", fmt, dpi))
    return written
