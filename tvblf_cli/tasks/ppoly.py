"""Piecewise quintic-Hermite references: the shared joint trajectory of waypoints, files and inverse kinematics.

A reference through knots ``t_0 < ... < t_S`` is one quintic per segment and joint, the unique one that takes the
knots' position, velocity and acceleration at both ends. Neighbouring segments share those values, so the
reference is C2 (position, velocity, acceleration continuous; jerk jumps at knots) and at a knot it *is* the
sample (a segment's constant term is its start knot, evaluated without rounding).

Builder (for other rooms, e.g. tasks/ik.py)::

    seg = build(times, q, dq=None, ddq=None, where="trajectory")   # times (K,), q/dq/ddq (K, n); K >= 2
    P = pack(seg, period=0.0, plays=1)                             # the loop's packed array (reference.PPOLY)

``dq``/``ddq`` omitted: taken from an interpolating spline through the samples (quintic when K >= 6, i.e. C4, so
the Hermite segments reproduce that spline exactly; cubic for 4-5 knots; linear for 2-3), not-a-knot ends.
``dq`` given and ``ddq`` omitted: ``ddq`` from the same kind of spline through the given velocities.

Packing (``P``, float64, (rows, n), writable; column 0 of the header rows):
``P[0,0]`` segments S, ``P[1,0]`` the segment hint (the evaluator writes it: monotone time costs O(1)),
``P[2,0]`` the period (0: play once), ``P[3,0]`` the time the repetitions end (inf: forever), rows 4..4+S the knot
times, then 3 rows with the last knot's q, dq, ddq, then 6 rows per segment: the power-basis coefficients
c_0..c_5 of q(t_j + u) = sum_m c_m u^m, per joint. Before t_0 the reference holds the first knot at rest, after
t_S (and after the last repetition) the last knot at rest; a repeated reference (period > 0) maps t to
``t_0 + (t - t_0) mod period`` and must be closed (its last knot's state the first's) for C2 across the wrap.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from tvblf_cli.errors import ScenarioError

KIND = 1
"""The reference dispatch's code (tasks/reference.py PPOLY)."""
HEADER = 4
"""Rows before the knot times."""


@dataclass(frozen=True)
class Segments:
    """Knot times (K,) and the state at each knot (K, n): what :func:`pack` turns into quintic coefficients."""

    times: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray

    @property
    def n(self) -> int:
        return int(self.q.shape[1])

    @property
    def duration(self) -> float:
        return float(self.times[-1] - self.times[0])


def _finite(name: str, a: np.ndarray, where: str) -> None:
    bad = np.argwhere(~np.isfinite(a))
    if bad.size:
        idx = ", ".join(str(int(i)) for i in bad[0])
        raise ScenarioError(f"{where}: {name}[{idx}] is {a[tuple(bad[0])]}; every value must be finite")


def _spline_derivatives(times: np.ndarray, y: np.ndarray, orders: tuple[int, ...]) -> list[np.ndarray]:
    """Derivatives at the knots of the interpolating spline through (times, y): quintic for >= 6 knots (C4),
    cubic for 4-5, linear for 2-3 (a straight line has no second derivative: zero)."""
    from scipy.interpolate import make_interp_spline

    K = times.shape[0]
    k = 5 if K >= 6 else (3 if K >= 4 else 1)
    spl = make_interp_spline(times, y, k=k, axis=0)
    return [np.asarray(spl(times, nu=o)) if o <= k else np.zeros_like(y) for o in orders]


def build(times: np.ndarray, q: np.ndarray, dq: np.ndarray | None = None, ddq: np.ndarray | None = None,
          where: str = "trajectory") -> Segments:
    """Check the knots and fill in missing derivatives (see the module docstring). Raises ScenarioError naming
    ``where`` and the item on a wrong shape, a non-finite value or times that do not strictly increase."""
    t = np.asarray(times, dtype=np.float64)
    Q = np.asarray(q, dtype=np.float64)
    if t.ndim != 1 or t.shape[0] < 2:
        raise ScenarioError(f"{where}: times must be a list of at least 2 values (got shape {t.shape})")
    K = t.shape[0]
    if Q.ndim != 2 or Q.shape[0] != K or Q.shape[1] < 1:
        raise ScenarioError(f"{where}: positions must have shape ({K}, n) for {K} times (got {Q.shape})")
    _finite("times", t, where)
    _finite("q", Q, where)
    steps = np.diff(t)
    if np.any(steps <= 0):
        i = int(np.argmax(steps <= 0)) + 1
        raise ScenarioError(f"{where}: times must strictly increase; times[{i}] = {t[i]:.9g} s is not after "
                            f"times[{i - 1}] = {t[i - 1]:.9g} s")
    derived = []
    for name, a in (("dq", dq), ("ddq", ddq)):
        if a is not None:
            A = np.asarray(a, dtype=np.float64)
            if A.shape != Q.shape:
                raise ScenarioError(f"{where}: {name} must have the shape of q, {Q.shape} (got {A.shape})")
            _finite(name, A, where)
            derived.append(A)
        else:
            derived.append(None)
    DQ, DDQ = derived
    if DQ is None:
        d1, d2 = _spline_derivatives(t, Q, (1, 2))
        DQ = d1
        DDQ = d2 if DDQ is None else DDQ
    elif DDQ is None:
        (DDQ,) = _spline_derivatives(t, DQ, (1,))
    return Segments(t.copy(), Q.copy(), np.ascontiguousarray(DQ, dtype=np.float64),
                    np.ascontiguousarray(DDQ, dtype=np.float64))


PACK_BLOCK = 4096
"""Segments whose coefficients :func:`pack` computes at a time: the temporaries stay a few MB, not several copies
of the table (an hour of a Cartesian path at 40 ms knots: 90 000 segments, a 35 MB table)."""


def coefficients(seg: Segments, start: int = 0, stop: int | None = None, out: np.ndarray | None = None) -> np.ndarray:
    """(S, 6, n) power-basis coefficients of the quintic Hermite segments in the local time u = t - t_j; segments
    ``start .. stop - 1`` only (into ``out`` when given: each segment's values are its own, whatever the block)."""
    stop = seg.times.shape[0] - 1 if stop is None else stop
    h = np.diff(seg.times[start:stop + 1])[:, None]
    p0, p1 = seg.q[start:stop], seg.q[start + 1:stop + 1]
    v0, v1 = seg.dq[start:stop], seg.dq[start + 1:stop + 1]
    a0, a1 = seg.ddq[start:stop], seg.ddq[start + 1:stop + 1]
    d = p1 - p0
    c = np.empty((h.shape[0], 6, seg.n)) if out is None else out
    c[:, 0] = p0
    c[:, 1] = v0
    c[:, 2] = 0.5 * a0
    c[:, 3] = (20.0 * d - (8.0 * v1 + 12.0 * v0) * h - (3.0 * a0 - a1) * h ** 2) / (2.0 * h ** 3)
    c[:, 4] = (-30.0 * d + (14.0 * v1 + 16.0 * v0) * h + (3.0 * a0 - 2.0 * a1) * h ** 2) / (2.0 * h ** 4)
    c[:, 5] = (12.0 * d - 6.0 * (v1 + v0) * h - (a0 - a1) * h ** 2) / (2.0 * h ** 5)
    return c


def pack(seg: Segments, period: float = 0.0, plays: float = 1.0) -> np.ndarray:
    """The packed array :func:`evaluate` reads. ``period`` > 0 repeats the reference every ``period`` seconds
    (the knots must span exactly one period: a closed path) ``plays`` times (``inf``: forever)."""
    S = seg.times.shape[0] - 1
    n = seg.n
    P = np.zeros((HEADER + S + 1 + 3 + 6 * S, n))
    P[0, 0] = S
    P[1, 0] = 0.0
    P[2, 0] = period
    P[3, 0] = seg.times[0] + period * plays if period > 0 else np.inf
    P[HEADER:HEADER + S + 1, :] = seg.times[:, None]
    end = HEADER + S + 1
    P[end] = seg.q[-1]
    P[end + 1] = seg.dq[-1]
    P[end + 2] = seg.ddq[-1]
    body = P[end + 3:].reshape(S, 6, n)  # a view: the coefficients are written in place, a block at a time
    for j in range(0, S, PACK_BLOCK):
        coefficients(seg, j, min(S, j + PACK_BLOCK), out=body[j:j + PACK_BLOCK])
    return P


def end_time(P: np.ndarray) -> float:
    """When the reference comes to its final hold (inf when it repeats forever)."""
    S = int(P[0, 0])
    if P[2, 0] > 0:
        return float(P[3, 0])
    return float(P[HEADER + S, 0])


@njit(cache=True, inline="always")
def _segment(P, S, t):  # type: ignore[no-untyped-def]
    """Index j of the segment with t_j <= t < t_{j+1} (t inside [t_0, t_S)), starting from the hint in P[1, 0]:
    the hint or a neighbour for monotone time, bisection otherwise. The answer does not depend on the hint."""
    j = int(P[1, 0])
    if j < 0 or j >= S:
        j = 0
    if P[HEADER + j, 0] <= t:
        if t < P[HEADER + j + 1, 0]:
            return j
        if j + 2 <= S and t < P[HEADER + j + 2, 0]:
            P[1, 0] = j + 1
            return j + 1
    lo = 0
    hi = S  # invariant: t_lo <= t < t_hi
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if P[HEADER + mid, 0] <= t:
            lo = mid
        else:
            hi = mid
    P[1, 0] = lo
    return lo


@njit(cache=True)
def evaluate(P, t, q, dq, ddq, dddq):  # type: ignore[no-untyped-def]
    """Write q, dq, ddq and the third derivative at time t into the (n,) outputs. Allocates nothing."""
    n = q.shape[0]
    S = int(P[0, 0])
    t0 = P[HEADER, 0]
    tS = P[HEADER + S, 0]
    period = P[2, 0]
    if period > 0.0 and t >= t0:
        if t < P[3, 0]:
            t = t0 + np.fmod(t - t0, period)
            if t >= tS:  # rounding at a whole number of periods: the path is closed, so the start is the same
                t = t0
        else:
            t = np.inf
    if t < t0 or t >= tS:
        if t == tS:
            row = HEADER + S + 1
            for i in range(n):
                q[i] = P[row, i]
                dq[i] = P[row + 1, i]
                ddq[i] = P[row + 2, i]
                dddq[i] = 0.0
            return
        row = HEADER + S + 1 if t > tS else HEADER + S + 4  # the last knot, or segment 0's constant term
        for i in range(n):
            q[i] = P[row, i]
            dq[i] = 0.0
            ddq[i] = 0.0
            dddq[i] = 0.0
        return
    j = _segment(P, S, t)
    u = t - P[HEADER + j, 0]
    base = HEADER + S + 4 + 6 * j
    for i in range(n):
        c0 = P[base, i]
        c1 = P[base + 1, i]
        c2 = P[base + 2, i]
        c3 = P[base + 3, i]
        c4 = P[base + 4, i]
        c5 = P[base + 5, i]
        q[i] = c0 + u * (c1 + u * (c2 + u * (c3 + u * (c4 + u * c5))))
        dq[i] = c1 + u * (2.0 * c2 + u * (3.0 * c3 + u * (4.0 * c4 + u * 5.0 * c5)))
        ddq[i] = 2.0 * c2 + u * (6.0 * c3 + u * (12.0 * c4 + u * 20.0 * c5))
        dddq[i] = 6.0 * c3 + u * (24.0 * c4 + u * 60.0 * c5)


@njit(cache=True)
def _sample_into(P, times, q, dq, ddq, dddq):  # type: ignore[no-untyped-def]
    for k in range(times.shape[0]):
        evaluate(P, times[k], q[k], dq[k], ddq[k], dddq[k])


def sample(P: np.ndarray, times: np.ndarray) -> tuple[np.ndarray, ...]:
    """Evaluate a packed reference at each time: four (len(times), n) arrays."""
    t = np.ascontiguousarray(times, dtype=np.float64).reshape(-1)
    n = P.shape[1]
    out = tuple(np.zeros((len(t), n)) for _ in range(4))
    _sample_into(P, t, *out)
    return out
