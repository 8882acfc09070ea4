"""Long logs for the figures: read in slabs, reduced to the rows that carry some drawn series' per-bucket minimum or
maximum, with the whole-record statistics the figures print or clip by (docs/figures.md, Long logs).

A figure's lines are drawn min/max-decimated to ~max_points points anyway (``panels.minmax_decimate``); reading a
one-hour log at 1 kHz whole to draw 2500 points per line would take 2.6 GB and most of the plot's time. Here each
series a figure draws (every dataset it reads, and every pointwise combination it draws or takes an extreme of:
e1, de1, dde1, the envelope relative to the reference, the distance to the nearer edge, |tau_cmd - tau|, the band
use) is split
into ``buckets`` equal runs of rows; for each bucket the rows of its minimum and maximum are kept, with the first
and last row. Any value the figures compute as an extreme (limits, peaks, margins, spike marks) is therefore the
same as on the whole log, and a one-sample spike stays a sample of the line. What needs every row (RMS notes, the
spike-clipping quantiles, N_hat's relative error) is accumulated here over every row (:class:`FullRecord`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit

from tvblf_cli.figures.data import NEEDED, OPTIONAL, RMS_AFTER, RunData, run_data
from tvblf_cli.figures.quantiles import Tails

REDUCE_ABOVE_ROWS = 250_000
"""Logs longer than this (250 s at 1 kHz; their drawn datasets take ~180 MB) are reduced; shorter ones are read
whole, as before."""
BUCKETS = 2500
"""Buckets per series: twice as many as the lines' own decimation (Style.max_points / 2), so that every bucket of
the drawing holds at least one of these."""
SLAB_ROWS = 65536
RMS_SERIES = ("e1", "de1", "dde1")
TAIL_SERIES = ("state/ddq", "dde1", "estimate/n_true", "estimate/n_hat")
TASK_REDUCED = ("task/flange_pos", "task/flange_pos_d", "task/position_error", "task/orientation_error")
"""figures.cartesian's datasets (its TASK_SIGNALS), kept at the reduced rows and at their own per-bucket extremes."""


@dataclass
class FullRecord:
    """Statistics over every row of a reduced log, per joint."""

    rms: dict[str, np.ndarray]
    """RMS over the finite values of e1, de1, dde1."""
    tails: dict[str, list[Tails]]
    """Per series of TAIL_SERIES, one Tails per joint."""
    fit: tuple[np.ndarray, np.ndarray, np.ndarray]
    """(sum of n_true^2, sum of (n_hat - n_true)^2, rows) over the rows where both are finite."""
    rows: int = 0
    interval: float = math.nan
    """The log's row spacing (s): the figures' time span ends one row spacing after the last row."""
    kept: int = 0
    learning: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
    """analysis.metrics.learning_curve over every row (window ends, RMS e1, fit ratio), for figures.learning."""


N_SERIES = len(NEEDED) + 8
"""The drawn datasets (NEEDED, in order) then e1, de1, dde1, lower - q_d, upper - q_d, the distance to the nearer
edge, |tau_cmd - tau| and the signed band use (figures.band): every series whose per-bucket extremes are kept."""


@njit(cache=True)
def _slab_pass(m, row0, size, q, dq, ddq, qd, dqd, ddqd, lo, up, tau, cmd, nhat, ntrue,
               imin, imax, vmin, vmax, sums, counts, fit_true, fit_err, fit_rows, sum_from):  # type: ignore[no-untyped-def]
    """Rows row0..row0+m-1 (arrays (m, n), row-major as read): per bucket (row // size) and series, the minimum and
    maximum and their rows (NaN never wins a comparison); from row ``sum_from`` on (the steady state, RunData.after),
    the sums of squares of e1, de1, dde1 over their finite values and N and N_hat's sums over the rows where both
    are finite."""
    n = q.shape[1]
    ns = imin.shape[1]
    val = np.empty((ns, n))
    lo_v = np.empty((ns, n))
    hi_v = np.empty((ns, n))
    lo_i = np.empty((ns, n), np.int64)
    hi_i = np.empty((ns, n), np.int64)
    r = 0
    while r < m:
        b = (row0 + r) // size
        stop = min(m, (b + 1) * size - row0)
        for s in range(ns):
            for j in range(n):
                lo_v[s, j] = vmin[b, s, j]
                hi_v[s, j] = vmax[b, s, j]
                lo_i[s, j] = imin[b, s, j]
                hi_i[s, j] = imax[b, s, j]
        for k in range(r, stop):
            row = row0 + k
            for j in range(n):
                val[0, j] = q[k, j]
                val[1, j] = dq[k, j]
                val[2, j] = ddq[k, j]
                val[3, j] = qd[k, j]
                val[4, j] = dqd[k, j]
                val[5, j] = ddqd[k, j]
                val[6, j] = lo[k, j]
                val[7, j] = up[k, j]
                val[8, j] = tau[k, j]
                val[9, j] = cmd[k, j]
                val[10, j] = nhat[k, j]
                val[11, j] = ntrue[k, j]
                e1 = q[k, j] - qd[k, j]
                de1 = dq[k, j] - dqd[k, j]
                dde1 = ddq[k, j] - ddqd[k, j]
                val[12, j] = e1
                val[13, j] = de1
                val[14, j] = dde1
                val[15, j] = lo[k, j] - qd[k, j]
                val[16, j] = up[k, j] - qd[k, j]
                g1 = q[k, j] - lo[k, j]
                g2 = up[k, j] - q[k, j]
                val[17, j] = g1 if g1 <= g2 else g2
                val[18, j] = abs(cmd[k, j] - tau[k, j])
                # band.signed_band_use: e1 / k_b above the reference, e1 / k_a below (inf, NaN as numpy gives them)
                k_ab = (up[k, j] - qd[k, j]) if e1 >= 0.0 else (qd[k, j] - lo[k, j])
                if k_ab != 0.0:
                    val[19, j] = e1 / k_ab
                elif e1 != 0.0 and e1 == e1:
                    val[19, j] = math.copysign(math.inf, e1) * math.copysign(1.0, k_ab)
                else:
                    val[19, j] = math.nan
                if row < sum_from:
                    continue
                if math.isfinite(e1):
                    sums[0, j] += e1 * e1
                    counts[0, j] += 1
                if math.isfinite(de1):
                    sums[1, j] += de1 * de1
                    counts[1, j] += 1
                if math.isfinite(dde1):
                    sums[2, j] += dde1 * dde1
                    counts[2, j] += 1
                t = ntrue[k, j]
                e = nhat[k, j]
                if math.isfinite(t) and math.isfinite(e):
                    fit_true[j] += t * t
                    fit_err[j] += (e - t) * (e - t)
                    fit_rows[j] += 1
            for s in range(ns):
                for j in range(n):
                    v = val[s, j]
                    if v < lo_v[s, j]:
                        lo_v[s, j] = v
                        lo_i[s, j] = row
                    if v > hi_v[s, j]:
                        hi_v[s, j] = v
                        hi_i[s, j] = row
        for s in range(ns):
            for j in range(n):
                vmin[b, s, j] = lo_v[s, j]
                vmax[b, s, j] = hi_v[s, j]
                imin[b, s, j] = lo_i[s, j]
                imax[b, s, j] = hi_i[s, j]
        r = stop


@njit(cache=True)
def _extremes_of(x, m, row0, size, s, imin, imax, vmin, vmax):  # type: ignore[no-untyped-def]
    """One more series (rows row0.. of x (m, n)) into the per-bucket extremes at series index s."""
    n = x.shape[1]
    for k in range(m):
        row = row0 + k
        b = row // size
        for j in range(n):
            v = x[k, j]
            if v < vmin[b, s, j]:
                vmin[b, s, j] = v
                imin[b, s, j] = row
            if v > vmax[b, s, j]:
                vmax[b, s, j] = v
                imax[b, s, j] = row


@njit(cache=True)
def _window_sums(t, q, qd, nhat, ntrue, m, t0, span, e1_sq, err_sq, true_sq, rows):  # type: ignore[no-untyped-def]
    """analysis.metrics.learning_curve's sums, row after row as numpy's axis-0 mean adds them: per window
    floor((t - t0)/span + 1e-9), the sums of e1^2, (n_hat - n_true)^2 and n_true^2 and the rows."""
    n = q.shape[1]
    nw = rows.shape[0]
    for k in range(m):
        w = int(math.floor((t[k] - t0) / span + 1e-9))
        if w < 0 or w >= nw:
            continue
        rows[w] += 1
        for j in range(n):
            e = q[k, j] - qd[k, j]
            d = nhat[k, j] - ntrue[k, j]
            e1_sq[w, j] += e * e
            err_sq[w, j] += d * d
            true_sq[w, j] += ntrue[k, j] * ntrue[k, j]


@njit(cache=True)
def _beyond(x, j, m, lo_thr, hi_thr, out_lo, out_hi):  # type: ignore[no-untyped-def]
    """Column j of x[:m]: its finite values below lo_thr into out_lo and above hi_thr into out_hi.
    Returns (finite values, stored low, stored high)."""
    count = 0
    a = 0
    b = 0
    for k in range(m):
        v = x[k, j]
        if math.isfinite(v):
            count += 1
            if v < lo_thr:
                out_lo[a] = v
                a += 1
            if v > hi_thr:
                out_hi[b] = v
                b += 1
    return count, a, b


class _TailKeeper:
    """The k smallest and k largest finite values of one column, updated slab by slab (sorted at the end)."""

    def __init__(self, k: int, slab: int) -> None:
        self.k = k
        self.count = 0
        self.lows = np.zeros(0)
        self.highs = np.zeros(0)
        self._lo_buf = np.empty(slab)
        self._hi_buf = np.empty(slab)

    def add(self, x: np.ndarray, j: int, m: int) -> None:
        k = self.k
        full = len(self.lows) == k  # then only values beyond the current k-th can enter
        lo_thr = float(self.lows.max()) if full else math.inf
        hi_thr = float(self.highs.min()) if full else -math.inf
        count, a, b = _beyond(x, j, m, lo_thr, hi_thr, self._lo_buf, self._hi_buf)
        self.count += count
        if a:
            merged = np.concatenate([self.lows, self._lo_buf[:a]])
            self.lows = np.partition(merged, k - 1)[:k] if merged.size > k else merged
        if b:
            merged = np.concatenate([self.highs, self._hi_buf[:b]])
            self.highs = np.partition(merged, merged.size - k)[-k:] if merged.size > k else merged

    def tails(self) -> Tails:
        return Tails(self.count, np.sort(self.lows), np.sort(self.highs))


def reduced_run(path: str | Path, tail_rows: int | None = None, buckets: int = BUCKETS,
                slab_rows: int = SLAB_ROWS, window: tuple[float | None, float | None] = (None, None),
                after: float = RMS_AFTER) -> RunData:
    """A long log as the figures' RunData, read in slabs: the rows of every drawn series' per-bucket extremes
    (``signals``, ``time``) and the whole-record statistics (``full``).

    ``window``: only the rows in [start, end] are read (``tvblf plot --from/--to``); ``after``: the RMS notes and
    N_hat's fit cover the rows from there on (RunData.after).

    ``tail_rows``: the rows of all the logs drawn together (the spike quantiles are taken over all of them, and the
    estimate figure's over N and N_hat together): the tails keep SPIKE_QUANTILE x 2 tail_rows + 2 values per joint.
    """
    import h5py

    from tvblf_cli.figures.panels import SPIKE_QUANTILE
    from tvblf_cli.logs import RunLog, read_log

    from tvblf_cli.figures.select import TIME_TOL, window_rows

    log = read_log(path, datasets=("time",))  # the checks and the attributes; time is 8 bytes a row
    row0, row_end = window_rows(log.time, *window)
    time_all = log.time[row0:row_end]
    total = len(time_all)
    sum_from = int(np.searchsorted(time_all, after - TIME_TOL, side="left"))
    k = int(math.ceil(SPIKE_QUANTILE * 2 * max(tail_rows or total, total))) + 2
    size = max(1, -(-total // buckets))
    nb = -(-total // size)
    slab = max(size, (slab_rows // size) * size)  # whole buckets per slab: a slab's buckets are final after it
    span, windows, last_window = _learning_windows(log.attrs, time_all)
    with h5py.File(path, "r") as fh:
        n = fh["state/q"].shape[1]
        optional = [name for name in OPTIONAL if name in fh and fh[name].shape == fh["state/q"].shape]
        raw = {name: np.empty((slab, n)) for name in NEEDED + tuple(optional)}
        dde1 = np.empty((slab, n))
        n_series = N_SERIES + len(optional)
        imin = np.full((nb, n_series, n), -1, np.int64)
        imax = imin.copy()
        vmin = np.full((nb, n_series, n), np.inf)
        vmax = np.full((nb, n_series, n), -np.inf)
        sums = np.zeros((len(RMS_SERIES), n))
        counts = np.zeros((len(RMS_SERIES), n), np.int64)
        fit = (np.zeros(n), np.zeros(n), np.zeros(n, np.int64))
        learn = (np.zeros((windows, n)), np.zeros((windows, n)), np.zeros((windows, n)), np.zeros(windows, np.int64))
        keepers = {name: [_TailKeeper(k, slab) for _ in range(n)] for name in TAIL_SERIES}
        kept_rows: list[np.ndarray] = []
        kept: dict[str, list[np.ndarray]] = {name: [] for name in raw}
        # the flange's task/ group (figures.cartesian): its rows are read in the same slabs; the rows of each
        # bucket's extremes of its errors and of the path's coordinates join the kept rows
        task = {name: np.empty((slab, *fh[name].shape[1:])) for name in TASK_REDUCED
                if name in fh and fh[name].shape[0] == fh["state/q"].shape[0]}
        kept_task: dict[str, list[np.ndarray]] = {name: [] for name in task}
        time_buf = np.empty(slab)
        for a in range(0, total, slab):
            b = min(total, a + slab)
            m = b - a
            for name in raw:
                fh[name].read_direct(raw[name], np.s_[row0 + a:row0 + b], np.s_[0:m])
            _slab_pass(m, a, size, *(raw[name] for name in NEEDED), imin, imax, vmin, vmax, sums, counts, *fit,
                       sum_from)
            for i, name in enumerate(optional):
                _extremes_of(raw[name], m, a, size, N_SERIES + i, imin, imax, vmin, vmax)
            time_buf[:m] = time_all[a:b]
            if windows:
                _window_sums(time_buf, raw["state/q"], raw["reference/q"], raw["estimate/n_hat"],
                             raw["estimate/n_true"], m, float(time_all[0]), span, *learn)
            np.subtract(raw["state/ddq"][:m], raw["reference/ddq"][:m], out=dde1[:m])
            columns = {"dde1": dde1, **raw}
            for name in TAIL_SERIES:
                for j in range(n):
                    keepers[name][j].add(columns[name], j, m)
            first, last = a // size, (b - 1) // size
            rows = np.concatenate([imin[first:last + 1].ravel(), imax[first:last + 1].ravel(),
                                   np.arange(first, last + 1) * size,
                                   np.minimum(np.arange(first + 1, last + 2) * size, total) - 1])
            if last_window is not None:  # the learning figure's N_hat-against-N panel: every row of that window
                t = time_buf[:m]
                rows = np.concatenate([rows, a + np.flatnonzero((t >= last_window[0]) & (t < last_window[1]))])
            if task:
                for name in task:
                    fh[name].read_direct(task[name], np.s_[row0 + a:row0 + b], np.s_[0:m])
                rows = np.concatenate([rows, a + _bucket_extremes(task, m, a, size)])
            rows = np.unique(rows[rows >= 0]) - a
            kept_rows.append(rows + a)
            for name in raw:
                kept[name].append(raw[name][rows])
            for name in task:
                kept_task[name].append(task[name][rows])
    idx = np.concatenate(kept_rows)
    reduced = RunLog(log.path, log.attrs, {"time": time_all[idx], **{k: np.concatenate(v) for k, v in kept.items()},
                                           **{k: np.concatenate(v) for k, v in kept_task.items()}},
                     log.dataset_attrs)
    data = run_data(reduced)
    data.after = after
    with np.errstate(invalid="ignore", divide="ignore"):
        rms = {name: np.sqrt(sums[i] / counts[i]) for i, name in enumerate(RMS_SERIES)}
        e1_sq, err_sq, true_sq, wrows = learn
        per_row = wrows[:, None].astype(np.float64)
        curve = (float(time_all[0]) + span * np.arange(1, windows + 1), np.sqrt(e1_sq / per_row),
                 np.sqrt(err_sq / per_row) / np.sqrt(true_sq / per_row))
    interval = float(np.median(np.diff(time_all[: min(total, 1001)]))) if total > 1 else math.nan
    data.full = FullRecord(rms=rms, tails={name: [kp.tails() for kp in keepers[name]] for name in TAIL_SERIES},
                           fit=fit, rows=total, interval=interval, kept=len(idx), learning=curve)
    return data


def _bucket_extremes(task: dict[str, np.ndarray], m: int, a: int, size: int) -> np.ndarray:
    """Rows (within the slab starting at row a) of each bucket's minimum and maximum of every task/ column
    (NaN left out): the errors' peaks the cartesian figure prints, and the path's extent in each plane."""
    out = []
    for buf in task.values():
        x = buf[:m].reshape(m, -1)
        for b0 in range(0, m, size):  # a slab holds whole buckets
            seg = x[b0:b0 + size]
            finite = np.isfinite(seg)
            if not finite.any():
                continue
            lo = np.where(finite, seg, np.inf).argmin(axis=0)
            hi = np.where(finite, seg, -np.inf).argmax(axis=0)
            out.append(b0 + lo)
            out.append(b0 + hi)
    return np.concatenate(out) if out else np.zeros(0, np.int64)


def _learning_windows(attrs: dict, time: np.ndarray) -> tuple[float, int, tuple[float, float] | None]:
    """(span, whole windows, the last whole window [start, end)) as figures.learning and
    analysis.metrics.learning_curve define them: the reference's period, else FALLBACK_SPAN."""
    from tvblf_cli.figures.data import reference_period
    from tvblf_cli.figures.learning import FALLBACK_SPAN

    period = reference_period(attrs)
    span = period if period is not None else FALLBACK_SPAN
    if len(time) == 0 or not span > 0:
        return span, 0, None
    step = float(np.median(np.diff(time))) if len(time) > 1 else 0.0
    windows = int(np.floor((time[-1] - time[0] + step) / span + 1e-9))
    whole = np.floor((time[-1] - time[0]) / span + 1e-9)  # figures.learning._n_against
    start = float(time[0] + (whole - 1) * span)
    return span, max(windows, 0), ((start - 1e-12, start + span - 1e-12) if whole >= 1 else None)
