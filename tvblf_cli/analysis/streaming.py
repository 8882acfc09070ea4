"""The summary ``tvblf run`` prints, accumulated while the rows stream to the log, instead of read back from it.

:class:`StreamingSummary` is a sink of :class:`tvblf_cli.logs.LogWriter` (it sees every row in float64, as staged).
It yields exactly what :func:`tvblf_cli.analysis.metrics.run_summary` and
:func:`tvblf_cli.sim.disturbances.window_summaries` compute from the finished log, bit for bit: the same sums in the
same order (row after row), the same NaN propagation (tests/analysis/test_streaming.py checks it on real runs). It
costs ~0.03 µs per row and a few hundred bytes whatever the run's length; reading the log back cost 1-4 µs per row
and the whole log in memory (docs/performance.md).

Which rows count depends on how the run ends: ``tvblf run`` skips the first second (``settle``) only when the run
got past it. Both variants are accumulated until a row past ``settle`` arrives; then only the first.
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np
from numba import njit

from tvblf_cli.sim.disturbances.windows import _WINDOWED_KINDS, RECOVERY_HEADROOM, WindowSummary

_PRE, _DURING, _POST = 0, 1, 2
_EPS = 1e-12
"""metrics.window keeps rows with t >= after - 1e-12."""


@njit(cache=True, inline="always")
def _max(a, b):  # type: ignore[no-untyped-def]
    """np.maximum: NaN if either is NaN."""
    if a != a or b != b:
        return math.nan
    return a if a >= b else b


@njit(cache=True, inline="always")
def _min(a, b):  # type: ignore[no-untyped-def]
    """np.minimum: NaN if either is NaN."""
    if a != a or b != b:
        return math.nan
    return a if a <= b else b


@njit(cache=True)
def _accumulate(t, q, qd, lower, upper, tau, r0, r1, settle, head, sums, count, peak, margin, torque,  # type: ignore[no-untyped-def]
                w_start, w_end, w_max, w_rows, w_out, w_pending, w_back):  # type: ignore[no-untyped-def]
    """Rows r0..r1-1 into the running summary.

    sums/count/peak: e1^2 summed, rows counted and max |e1|, over t >= settle - 1e-12; margin: min of the distance
    to the nearer envelope edge and torque: max |tau|, over every row. Window w (w_start, w_end; inf when open):
    w_max[w, k, j] max |e1| over the rows before it (t in [settle, start)), during it, after it, w_rows[w, k] their
    counts; w_out[w, j]: an after-row above head x before was seen; w_pending[w, j]: the newest after-row is one;
    w_back[w, j]: the time of the after-row that followed the latest such row.
    """
    n = q.shape[1]
    nw = w_start.shape[0]
    for r in range(r0, r1):
        tr = t[r]
        counted = tr >= settle - 1e-12
        if counted:
            count[0] += 1
        for w in range(nw):
            if tr < w_start[w]:
                if tr >= settle:
                    w_rows[w, 0] += 1
            elif tr < w_end[w]:
                w_rows[w, 1] += 1
            else:
                w_rows[w, 2] += 1
        for j in range(n):
            e = q[r, j] - qd[r, j]
            a = abs(e)
            if counted:
                sums[j] += e * e
                peak[j] = _max(peak[j], a)
            margin[j] = _min(margin[j], _min(q[r, j] - lower[r, j], upper[r, j] - q[r, j]))
            torque[j] = _max(torque[j], abs(tau[r, j]))
            for w in range(nw):
                if tr < w_start[w]:
                    if tr >= settle:
                        w_max[w, 0, j] = _max(w_max[w, 0, j], a)
                elif tr < w_end[w]:
                    w_max[w, 1, j] = _max(w_max[w, 1, j], a)
                else:
                    w_max[w, 2, j] = _max(w_max[w, 2, j], a)
                    if a > head * w_max[w, 0, j]:  # every row before the window precedes every row after it
                        w_out[w, j] = True
                        w_pending[w, j] = True
                    elif w_pending[w, j]:
                        w_back[w, j] = tr
                        w_pending[w, j] = False


class _Accumulator:
    """The summary over the rows with t >= ``settle`` (and the windows that open after it)."""

    def __init__(self, n: int, settle: float, windows: Sequence[dict[str, Any]]) -> None:
        self.settle = settle
        self.windows = [w for w in windows if w["kind"] in _WINDOWED_KINDS and w.get("active_in_run", True)
                        and float(w["start"]) > settle]
        k = len(self.windows)
        self.sums = np.zeros(n)
        self.count = np.zeros(1, np.int64)
        self.peak = np.full(n, -np.inf)
        self.margin = np.full(n, np.inf)
        self.torque = np.full(n, -np.inf)
        self.w_start = np.array([float(w["start"]) for w in self.windows])
        self.w_end = np.array([math.inf if w["end"] is None else float(w["end"]) for w in self.windows])
        self.w_max = np.full((k, 3, n), -np.inf)
        self.w_rows = np.zeros((k, 3), np.int64)
        self.w_out = np.zeros((k, n), np.bool_)
        self.w_pending = np.zeros((k, n), np.bool_)
        self.w_back = np.full((k, n), np.nan)

    def add(self, views: dict[str, np.ndarray], r0: int, r1: int) -> None:
        _accumulate(views["time"], views["state/q"], views["reference/q"], views["envelope/lower"],
                    views["envelope/upper"], views["control/tau"], r0, r1, self.settle, RECOVERY_HEADROOM,
                    self.sums, self.count, self.peak, self.margin, self.torque, self.w_start, self.w_end, self.w_max,
                    self.w_rows, self.w_out, self.w_pending, self.w_back)

    def result(self, n: int, rows: int) -> tuple[dict[str, np.ndarray], list[WindowSummary]]:
        nan = np.full(n, np.nan)
        c = int(self.count[0])
        summary = {
            "rms_e1": np.sqrt(self.sums / c) if c else nan.copy(),
            "max_e1": self.peak.copy() if c else nan.copy(),
            "min_margin": self.margin.copy() if rows else nan.copy(),
            "max_tau": self.torque.copy() if rows else nan.copy(),
        }
        windows = []
        for i, w in enumerate(self.windows):
            if not self.w_rows[i, _PRE]:
                continue
            end = None if w["end"] is None else float(w["end"])
            after = self.w_rows[i, _POST] > 0
            recovery = np.full(n, np.nan)
            if after:
                for j in range(n):
                    if not self.w_out[i, j]:
                        recovery[j] = 0.0
                    elif not self.w_pending[i, j]:
                        recovery[j] = self.w_back[i, j] - end  # type: ignore[operator]
            windows.append(WindowSummary(
                int(w["index"]), w["kind"], float(w["start"]), end, self.w_max[i, _PRE].copy(),
                self.w_max[i, _DURING].copy() if self.w_rows[i, _DURING] else nan.copy(),
                self.w_max[i, _POST].copy() if after else nan.copy(), recovery, self.settle))
        return summary, windows


class StreamingSummary:
    """A LogWriter sink: the run summary and the disturbance windows' summaries, without reading the log back.

    ``windows``: the log's ``disturbance_windows`` (the packed disturbances' ``attrs["windows"]``).
    """

    def __init__(self, n: int, windows: Sequence[dict[str, Any]] = (), settle: float = 1.0) -> None:
        self.n = n
        self.settle = settle
        self._late = _Accumulator(n, settle, windows)
        self._early: _Accumulator | None = _Accumulator(n, 0.0, windows)  # while the run may still end by `settle`
        self.rows = 0
        self.t_first = math.nan
        self.t_last = math.nan

    def __call__(self, views: dict[str, np.ndarray], r0: int, r1: int) -> None:
        if r1 <= r0:
            return
        self._late.add(views, r0, r1)
        if self._early is not None:
            self._early.add(views, r0, r1)
        if not self.rows:
            self.t_first = float(views["time"][r0])
        self.rows += r1 - r0
        self.t_last = float(views["time"][r1 - 1])
        if self._early is not None and self.t_last > self.settle:
            self._early = None

    @property
    def after(self) -> float:
        """The start of the summary's window: ``settle`` if the run got past it, else 0 (as ``tvblf run``)."""
        return self.settle if self.t_last > self.settle else 0.0

    def result(self) -> tuple[float, dict[str, np.ndarray], list[WindowSummary]]:
        """(after, run_summary(log, after), window_summaries(log, settle=after)) of the rows seen so far."""
        after = self.after
        acc = self._late if after == self.settle else self._early
        assert acc is not None
        summary, windows = acc.result(self.n, self.rows)
        return after, summary, windows


class SummaryWatch:
    """A :class:`tvblf_cli.sim.driver.RunWatch` that keeps the run's summary and result for ``tvblf run``."""

    def __init__(self, settle: float = 1.0) -> None:
        self.settle = settle
        self.summary: StreamingSummary | None = None
        self.result: Any = None

    def begin(self, plant: Any) -> list[StreamingSummary]:
        self.summary = StreamingSummary(plant.n, plant.disturbances.attrs["windows"], self.settle)
        return [self.summary]

    def end(self, result: Any) -> None:
        self.result = result
