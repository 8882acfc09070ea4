"""trajectory.kind: waypoints -- joint positions to visit, at given times or as fast as per-joint limits allow.

Segments are quintic polynomials between knots that carry position, velocity and acceleration (tasks/ppoly.py), so
the reference is C2 everywhere. Why quintics and not a jerk-limited generator (ruckig): a closed form needs no
dependency, its derivatives are exact to every order, it is the minimum-jerk motion for its duration, and it feeds
the evaluator the loop already has. The price: for the same limits it is slower than a time-optimal
jerk-limited profile (a rest-to-rest quintic reaches its peak velocity only at mid-segment: T = 15/8 D/v_max when
velocity binds, against about D/v_max for a long trapezoidal profile).

Rules (docs/tasks.md):
- ``times[k]`` is when the arm arrives at ``points[k]`` (first 0). A dwell at point k holds it there for
  ``dwell[k]`` s after arriving; with times given it comes out of the next segment (which must be longer).
- Rest at every point (``rest: true``, the default): each segment is the rest-to-rest minimum-jerk quintic
  p0 + (p1 - p0) (10 s^3 - 15 s^4 + 6 s^5). With limits instead of times, the segment's duration is the least that
  keeps every joint within them, in closed form: max over joints of 15/8 D/v, sqrt(10/sqrt(3) D/a), cbrt(60 D/j).
- Passing through (``rest: false``, or a list per point; the first and last points, and any with a dwell, are
  always at rest): the velocity at a via point is the mean of the two neighbouring segments' average velocities
  when they have the same sign, else 0 (no overshoot where the path turns back); its acceleration is 0. With
  limits, the rest-to-rest durations are then scaled by one common factor so that the largest sampled peak
  velocity, acceleration or jerk of any joint, relative to its limit, is exactly 1 (a uniform time scale keeps
  the shape: the rule's velocities scale with it).
- ``repeat: N`` plays the sequence N times, ``loop: true`` for ever; both need a closed path (the last point is
  the first), and the period is the last arrival time plus the last point's dwell.
"""

from __future__ import annotations

import math
from typing import Literal, Union

import numpy as np
from pydantic import Field, model_validator

from tvblf_cli.errors import ScenarioError
from tvblf_cli.scenario.types import PosJointVector, StrictModel, joint_array
from tvblf_cli.tasks import ppoly

PEAK_VEL = 15.0 / 8.0
PEAK_ACC = 10.0 / math.sqrt(3.0)
PEAK_JERK = 60.0
"""Peaks of the rest-to-rest minimum-jerk quintic over a move D in time T: c D/T, c D/T^2, c D/T^3."""


class WaypointsSpec(StrictModel):
    """Joint-space points with arrival times (or per-joint limits the times follow from), optional dwell and
    repetition."""

    kind: Literal["waypoints"] = "waypoints"
    points: list[list[float]] = Field(min_length=2, description="Joint positions to visit (rad), one list of n "
                                      "values per point, in order")
    times: list[float] | None = Field(default=None, description="Arrival time at each point (s from the start; "
                                      "first 0, strictly increasing). Omit to time the motion from the limits")
    velocity_limit: PosJointVector | None = Field(default=None, description="Per-joint |dq| limit (rad/s) the "
                                                  "timing respects (without times)")
    acceleration_limit: PosJointVector | None = Field(default=None, description="Per-joint |ddq| limit (rad/s^2)")
    jerk_limit: PosJointVector | None = Field(default=None, description="Per-joint |dddq| limit (rad/s^3)")
    rest: Union[bool, list[bool]] = Field(default=True, description="Stop at every point (true), pass through the "
                                          "via points (false), or one flag per point; ends always stop")
    dwell: Union[float, list[float]] = Field(default=0.0, description="Hold time at each point after arriving (s): "
                                             "one number for every point, or one per point")
    repeat: int = Field(default=1, ge=1, le=10**9, description="Play the sequence this many times (closed path: "
                        "the last point equal to the first)")
    loop: bool = Field(default=False, description="Repeat for ever (closed path)")

    @model_validator(mode="after")
    def _consistent(self) -> "WaypointsSpec":
        K = len(self.points)
        n = len(self.points[0])
        if n < 1:
            raise ValueError("points[0] is empty; each point needs one position per joint")
        for k, p in enumerate(self.points):
            if len(p) != n:
                raise ValueError(f"points[{k}] has {len(p)} values; points[0] has {n} (one per joint)")
        limits = [x for x in (self.velocity_limit, self.acceleration_limit, self.jerk_limit) if x is not None]
        if self.times is None and not limits:
            raise ValueError("give times (one per point) or at least one of velocity_limit, acceleration_limit, "
                             "jerk_limit to time the motion from")
        if self.times is not None:
            if limits:
                raise ValueError("give times or limits (velocity_limit, acceleration_limit, jerk_limit), not both")
            check_arrival_times(self.times, K)
        for name in ("rest", "dwell"):
            value = getattr(self, name)
            if isinstance(value, list) and len(value) != K:
                raise ValueError(f"{name} has {len(value)} values for {K} points (one per point, or one for all)")
        dwell = self._dwell()
        if np.any(dwell < 0):
            k = int(np.argmax(dwell < 0))
            raise ValueError(f"dwell[{k}] is {dwell[k]:g}; a dwell is >= 0 s")
        if self.times is not None:
            for k in range(K - 1):
                if dwell[k] >= self.times[k + 1] - self.times[k]:
                    raise ValueError(f"dwell[{k}] = {dwell[k]:g} s leaves no time to reach points[{k + 1}] by "
                                     f"times[{k + 1}] = {self.times[k + 1]:g} s")
        if (self.repeat > 1 or self.loop) and self.points[-1] != self.points[0]:
            raise ValueError("repeat/loop needs a closed path: the last point must equal the first (add "
                             f"{self.points[0]} at the end)")
        if self.times is None:
            P = np.asarray(self.points, dtype=np.float64)
            for k in range(K - 1):
                if np.all(P[k + 1] == P[k]):
                    raise ValueError(f"points[{k}] and points[{k + 1}] are the same: nothing to time the move by "
                                     "(use dwell to hold a point)")
        return self

    @property
    def n_joints(self) -> int:
        return len(self.points[0])

    def misfit(self, n: int) -> tuple[str, str] | None:
        """(key, message) when the points do not fit an arm of n joints."""
        if self.n_joints != n:
            return "points", f"each point has {self.n_joints} values; the arm has {n} joints"
        return None

    def _dwell(self) -> np.ndarray:
        K = len(self.points)
        return np.asarray(self.dwell if isinstance(self.dwell, list) else [self.dwell] * K, dtype=np.float64)

    def _rest(self) -> np.ndarray:
        K = len(self.points)
        rest = np.asarray(self.rest if isinstance(self.rest, list) else [self.rest] * K, dtype=bool)
        rest[0] = rest[-1] = True
        return rest | (self._dwell() > 0)

    def _points(self, n: int) -> np.ndarray:
        fit = self.misfit(n)
        if fit is not None:
            raise ScenarioError(f"trajectory.{fit[0]}: {fit[1]}")
        return np.asarray(self.points, dtype=np.float64)

    def segments(self, n: int) -> ppoly.Segments:
        """The knots of the motion (arrival, and departure after a dwell) with their velocities and accelerations."""
        P = self._points(n)
        dwell = self._dwell()
        rest = self._rest()
        if self.times is not None:
            arrive = np.asarray(self.times, dtype=np.float64)
            return _knots(P, arrive, dwell, rest)
        moves = self._rest_to_rest_durations(P, n)
        seg = _knots(P, _arrivals(moves, dwell), dwell, rest)
        if rest.all():
            return seg
        stretch = self._needed_stretch(seg, n)  # over every segment's peaks: < 1 speeds up, still within limits
        return _knots(P, _arrivals(moves * stretch, dwell), dwell, rest)

    def _limits(self, n: int) -> list[np.ndarray | None]:
        return [None if x is None else joint_array(x, n)
                for x in (self.velocity_limit, self.acceleration_limit, self.jerk_limit)]

    def _rest_to_rest_durations(self, P: np.ndarray, n: int) -> np.ndarray:
        return rest_to_rest_durations(np.abs(np.diff(P, axis=0)), *self._limits(n))

    def _needed_stretch(self, seg: ppoly.Segments, n: int) -> float:
        """The common time stretch that brings the sampled peaks within the limits (velocity ~ 1/f, acceleration
        ~ 1/f^2, jerk ~ 1/f^3 under a uniform stretch)."""
        _, dq, ddq, dddq = _dense(seg)
        need = 0.0
        for limit, block, power in zip(self._limits(n), (dq, ddq, dddq), (1.0, 2.0, 3.0)):
            if limit is not None:
                need = max(need, float((np.abs(block).max(axis=0) / limit).max()) ** (1.0 / power))
        return need

    def packed(self, n: int) -> tuple[int, np.ndarray]:
        seg = self.segments(n)
        if self.loop or self.repeat > 1:
            return ppoly.KIND, ppoly.pack(seg, period=seg.duration, plays=math.inf if self.loop else self.repeat)
        return ppoly.KIND, ppoly.pack(seg)

    def period(self, n: int) -> float | None:
        return self.segments(n).duration if (self.loop or self.repeat > 1) else None


def check_arrival_times(times: list[float], K: int) -> None:
    """One arrival time per point, the first 0, strictly increasing (ValueError naming the item otherwise); shared
    by joint and Cartesian waypoints."""
    if len(times) != K:
        raise ValueError(f"times has {len(times)} values for {K} points; give one per point (its arrival time)")
    if times[0] != 0.0:
        raise ValueError(f"times[0] is {times[0]:g}; the first point is at t = 0")
    for k in range(1, K):
        if not times[k] > times[k - 1]:
            raise ValueError(f"times must strictly increase; times[{k}] = {times[k]:g} s is not after "
                             f"times[{k - 1}] = {times[k - 1]:g} s")


def rest_to_rest_durations(D: np.ndarray, v: np.ndarray | None, a: np.ndarray | None,
                           j: np.ndarray | None) -> np.ndarray:
    """The least duration of each rest-to-rest minimum-jerk move that keeps every coordinate within its limits:
    D (moves, coordinates) the distances moved, v, a, j (coordinates,) or None the limits; max over coordinates of
    15/8 D/v, sqrt(10/sqrt(3) D/a), cbrt(60 D/j). Shared by joint waypoints (a coordinate per joint) and Cartesian
    waypoints (the straight segment's length, and the rotation angle, tasks/cartesian.py)."""
    T = np.zeros(D.shape[0])
    if v is not None:
        T = np.maximum(T, (PEAK_VEL * D / v).max(axis=1))
    if a is not None:
        T = np.maximum(T, np.sqrt(PEAK_ACC * D / a).max(axis=1))
    if j is not None:
        T = np.maximum(T, np.cbrt(PEAK_JERK * D / j).max(axis=1))
    return T


def arrivals(moves: np.ndarray, dwell: np.ndarray) -> np.ndarray:
    """Arrival times from the move durations and the dwells before each move (public: Cartesian waypoints)."""
    return _arrivals(moves, dwell)


def _arrivals(moves: np.ndarray, dwell: np.ndarray) -> np.ndarray:
    """Arrival times from the move durations and the dwells before each move."""
    arrive = np.zeros(moves.shape[0] + 1)
    for k in range(moves.shape[0]):
        arrive[k + 1] = arrive[k] + dwell[k] + moves[k]
    return arrive


def _knots(P: np.ndarray, arrive: np.ndarray, dwell: np.ndarray, rest: np.ndarray) -> ppoly.Segments:
    K, n = P.shape
    depart = arrive + dwell
    v = np.zeros((K, n))
    for k in range(1, K - 1):
        if not rest[k]:
            s_in = (P[k] - P[k - 1]) / (arrive[k] - depart[k - 1])
            s_out = (P[k + 1] - P[k]) / (arrive[k + 1] - depart[k])
            v[k] = np.where(s_in * s_out > 0, 0.5 * (s_in + s_out), 0.0)
    times, q, dq = [], [], []
    for k in range(K):
        times.append(arrive[k])
        q.append(P[k])
        dq.append(v[k])
        if dwell[k] > 0:
            times.append(depart[k])
            q.append(P[k])
            dq.append(np.zeros(n))
    Q = np.asarray(q)
    return ppoly.build(np.asarray(times), Q, np.asarray(dq), np.zeros_like(Q), where="trajectory")


def _dense(seg: ppoly.Segments, per_segment: int = 1024) -> tuple[np.ndarray, ...]:
    """The reference on a grid of every segment (its ends included, the end approached from inside)."""
    t = seg.times
    u = np.linspace(0.0, 1.0, per_segment + 1)
    u[-1] = 1.0 - 1e-9
    grid = (t[:-1, None] + np.diff(t)[:, None] * u[None, :]).reshape(-1)
    return ppoly.sample(ppoly.pack(seg), grid)
