"""Cartesian references: a path of the flange in the world frame, turned into a joint reference before the run.

``trajectory: {kind: cartesian, path: {...}}`` describes where the flange (the arm's ``flange`` site) should be at
each time; :mod:`tvblf_cli.tasks.ik` converts it once, before the run, into a piecewise-polynomial joint reference
(:mod:`tvblf_cli.tasks.ppoly`) that the loop evaluates like any other. This module holds the schema and the path's
analytic samples: position x(t), velocity and acceleration, orientation R(t), angular velocity w(t) and its
derivative, all in the world frame.

Paths:

* ``line``: from ``start`` to ``end`` in ``duration`` seconds, rest to rest (quintic time scaling
  s = 10 u^3 - 15 u^4 + 6 u^5 of u = t / duration: velocity and acceleration zero at both ends), then held.
* ``circle``: centre, radius, plane normal, period; at constant speed from ``phase`` (the angle from the plane's
  first axis, see :func:`plane_axes`), or reaching that speed over ``ramp`` seconds from rest.
* ``waypoints``: positions with ``times`` (first 0) or timed from the flange's limits, rest-to-rest straight
  segments with the quintic time scaling (``motion: rest``, the default), or the minimum-jerk spline through them
  (``motion: through``: the complete quintic spline, velocity and acceleration zero where the flange stops -- the
  first and last point and every point with a dwell --, tasks/through.py); optional ``orientations`` per
  point (quaternion w, x, y, z or roll-pitch-yaw), interpolated along each rest-to-rest segment on the geodesic
  (slerp) with the same time scaling, or (``motion: through``) by the same spline in the rotation's exponential
  coordinates about the piece's first orientation.

``orientation``: ``fixed`` (the default on arms with six joints or more: the flange keeps the orientation it has at
the IK posture), ``free`` (position only; the default on arms with fewer joints, which cannot hold an orientation
while they move), or a fixed ``{quat: [w, x, y, z]}`` / ``{rpy: [r, p, y]}``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated, Any, Literal, Optional, Union

import numpy as np
from pydantic import Field, PrivateAttr, model_validator

from tvblf_cli.scenario.types import JointVector, StrictModel
from tvblf_cli.tasks import ppoly
from tvblf_cli.tasks.through import RotationSpline, spline_peaks, through_spline, through_stretch

Vec3 = Annotated[list[float], Field(min_length=3, max_length=3)]
PPOLY = ppoly.KIND
"""tasks.reference.PPOLY (reference imports this module for its union, so the code is repeated here; reference
asserts they agree)."""


class LinePath(StrictModel):
    """A straight line, rest to rest."""

    kind: Literal["line"] = "line"
    start: Vec3 = Field(description="Start point (m, world frame)")
    end: Vec3 = Field(description="End point (m, world frame)")
    duration: float = Field(gt=0, description="Time from start to end (s); the flange rests at the end after it")


class CirclePath(StrictModel):
    """A circle at constant speed (after an optional ramp from rest)."""

    kind: Literal["circle"] = "circle"
    center: Vec3 = Field(description="Centre (m, world frame)")
    radius: float = Field(gt=0, description="Radius (m)")
    normal: Vec3 = Field(default=[0.0, 0.0, 1.0], description="Normal of the circle's plane (any length > 0); the "
                         "flange turns counter-clockwise about it")
    period: float = Field(gt=0, description="Time of one turn at full speed (s)")
    phase: float = Field(default=0.0, description="Start angle (rad) from the plane's first axis (the world x axis "
                         "projected onto the plane; the world y axis when the normal is along x)")
    ramp: float = Field(default=0.0, ge=0, description="Time (s) over which the speed rises smoothly from rest to "
                        "full speed (0: full speed from t = 0, and the arm starts moving)")

    @model_validator(mode="after")
    def _normal_not_zero(self) -> "CirclePath":
        if float(np.linalg.norm(self.normal)) < 1e-9:
            raise ValueError("normal must be a non-zero vector")
        return self


Orientation4 = Annotated[list[float], Field(min_length=3, max_length=4)]


PosFloat = Annotated[float, Field(gt=0)]


class WaypointsPath(StrictModel):
    """Positions (and optionally orientations) at given times, or timed from the flange's limits (the joint
    waypoints' rules, tasks/waypoints.py); optional dwell and repetition."""

    kind: Literal["waypoints"] = "waypoints"
    points: list[Vec3] = Field(min_length=2, description="Flange positions (m, world frame)")
    times: Optional[list[float]] = Field(default=None, description="Arrival time at each point (s), from 0, "
                                         "strictly increasing. Omit to time the motion from the limits")
    motion: Literal["rest", "through"] = Field(
        default="rest", description="rest: straight segments, at rest at every point; through: the minimum-jerk "
        "spline through the points (the complete quintic spline), at rest only at the first and last point and at "
        "each point with a dwell")
    orientations: Optional[list[Orientation4]] = Field(
        default=None, description="Flange orientation at each point: a quaternion [w, x, y, z] or roll-pitch-yaw "
        "[r, p, y] (rad, world frame); slerped along each segment (motion: rest), or a minimum-jerk rotation "
        "spline through them (motion: through)")
    velocity_limit: Optional[PosFloat] = Field(default=None, description="Flange speed limit (m/s) the timing "
                                               "respects along the path (without times): each straight segment's "
                                               "peak (motion: rest), the spline's peak (motion: through)")
    acceleration_limit: Optional[PosFloat] = Field(default=None, description="Flange acceleration limit (m/s^2)")
    jerk_limit: Optional[PosFloat] = Field(default=None, description="Flange jerk limit (m/s^3)")
    angular_velocity_limit: Optional[PosFloat] = Field(default=None, description="Flange angular speed limit "
                                                       "(rad/s) of the rotation between orientations (slerp or spline)")
    angular_acceleration_limit: Optional[PosFloat] = Field(default=None, description="(rad/s^2)")
    angular_jerk_limit: Optional[PosFloat] = Field(default=None, description="(rad/s^3)")
    dwell: Union[float, list[float]] = Field(default=0.0, description="Hold time at each point after arriving (s): "
                                             "one number for every point, or one per point (motion: through stops at a point with a dwell)")
    repeat: int = Field(default=1, ge=1, le=10**9, description="Play the path this many times (closed: the last "
                        "point, and orientation, equal to the first)")
    loop: bool = Field(default=False, description="Repeat for ever (closed path)")

    def _limits(self) -> list[float | None]:
        return [self.velocity_limit, self.acceleration_limit, self.jerk_limit, self.angular_velocity_limit,
                self.angular_acceleration_limit, self.angular_jerk_limit]

    def _dwell(self) -> np.ndarray:
        K = len(self.points)
        return np.asarray(self.dwell if isinstance(self.dwell, list) else [self.dwell] * K, dtype=np.float64)

    @model_validator(mode="after")
    def _shapes(self) -> "WaypointsPath":
        K = len(self.points)
        limits = [x for x in self._limits() if x is not None]
        if self.times is None and not limits:
            raise ValueError("give times (one per point) or at least one of velocity_limit, acceleration_limit, "
                             "jerk_limit (or their angular_ forms) to time the motion from")
        if self.times is not None and limits:
            raise ValueError("give times or limits (velocity_limit, acceleration_limit, jerk_limit, angular_...), "
                             "not both")
        if any(x is not None for x in self._limits()[3:]) and self.orientations is None:
            raise ValueError("angular limits need orientations (the flange's rotation between points)")
        if self.times is not None:
            from tvblf_cli.tasks.waypoints import check_arrival_times

            check_arrival_times(self.times, K)
        if self.orientations is not None:
            if len(self.orientations) != K:
                raise ValueError(f"orientations has {len(self.orientations)} entries for {K} "
                                 "points; give one per point")
            for i, o in enumerate(self.orientations):
                if len(o) == 4 and float(np.linalg.norm(o)) < 1e-9:
                    raise ValueError(f"orientations[{i}] is a zero quaternion")
        if isinstance(self.dwell, list) and len(self.dwell) != K:
            raise ValueError(f"dwell has {len(self.dwell)} values for {K} points (one per point, or one for all)")
        dwell = self._dwell()
        if np.any(dwell < 0):
            k = int(np.argmax(dwell < 0))
            raise ValueError(f"dwell[{k}] is {dwell[k]:g}; a dwell is >= 0 s")
        if self.times is not None:
            for k in range(K - 1):
                if dwell[k] >= self.times[k + 1] - self.times[k]:
                    raise ValueError(f"dwell[{k}] = {dwell[k]:g} s leaves no time to reach points[{k + 1}] by "
                                     f"times[{k + 1}] = {self.times[k + 1]:g} s")
        else:
            P = np.asarray(self.points, dtype=np.float64)
            for k in range(K - 1):
                same_o = self.orientations is None or self.orientations[k] == self.orientations[k + 1]
                if np.all(P[k + 1] == P[k]) and same_o:
                    raise ValueError(f"points[{k}] and points[{k + 1}] are the same: nothing to time the move by "
                                     "(use dwell to hold a point)")
        if self.repeat > 1 or self.loop:
            closed = self.points[-1] == self.points[0] and (
                self.orientations is None or self.orientations[-1] == self.orientations[0])
            if not closed:
                raise ValueError("repeat/loop needs a closed path: the last point (and orientation) must equal the "
                                 f"first (add {self.points[0]} at the end)")
        return self

    def _stops(self) -> list[int]:
        """The points where the flange comes to rest: every point (motion: rest); the first, the last and every
        point with a dwell (motion: through)."""
        K = len(self.points)
        if self.motion == "rest":
            return list(range(K))
        dwell = self._dwell()
        return [0] + [k for k in range(1, K - 1) if dwell[k] > 0] + [K - 1]

    def _rest_to_rest_moves(self, P: np.ndarray, Rs: list[np.ndarray] | None) -> np.ndarray:
        """Each segment's least rest-to-rest duration under the limits (tasks.waypoints' closed form on its length
        and its rotation angle)."""
        from tvblf_cli.tasks.waypoints import rest_to_rest_durations

        D = np.linalg.norm(np.diff(P, axis=0), axis=1)[:, None]
        ang = np.zeros_like(D)
        if Rs is not None:
            ang[:, 0] = [float(np.linalg.norm(_log3(Rs[k].T @ Rs[k + 1]))) for k in range(len(Rs) - 1)]
        inf = float("inf")
        lim = self._limits()
        per = [None if lim[i] is None and lim[i + 3] is None else
               np.array([lim[i] or inf, lim[i + 3] or inf]) for i in range(3)]
        return rest_to_rest_durations(np.hstack([D, ang]), *per)

    def timing_lines(self) -> list[str]:
        """What validate prints of the timing: the arrival times and, per piece between stops, the peak speed,
        acceleration and jerk along the path beside the limits (and, timed from limits under motion: through, the
        piece's stretch of its rest-to-rest durations)."""
        sch = self.schedule()
        given = "given times" if self.times is not None else "timed from " + ", ".join(
            k for k in ("velocity_limit", "acceleration_limit", "jerk_limit", "angular_velocity_limit",
                        "angular_acceleration_limit", "angular_jerk_limit") if getattr(self, k) is not None)
        lines = [f"cartesian waypoints (motion: {self.motion}, {given}): arrivals "
                 + ", ".join(f"{x:.4g}" for x in sch.arrive) + f" s; one play {sch.period:.4g} s"]
        if self.motion != "through":
            return lines
        P = np.asarray(self.points, dtype=np.float64)
        Rs = [rotation(o) for o in self.orientations] if self.orientations is not None else None
        initial = self._rest_to_rest_moves(P, Rs) if self.times is None else None
        stops = self._stops()
        limits = self._limits()
        names = ["peak speed", "acceleration", "jerk", "angular speed", "angular acceleration", "angular jerk"]
        units = ["m/s", "m/s^2", "m/s^3", "rad/s", "rad/s^2", "rad/s^3"]
        for (a, b), (ka, kb) in zip(sch.pieces, zip(stops[:-1], stops[1:])):
            peaks = list(spline_peaks(through_spline(sch.times[a:b + 1], sch.points[a:b + 1])))
            if sch.rotations is not None:
                peaks += list(RotationSpline(sch.times[a:b + 1], sch.rotations[a:b + 1]).peaks())
            text = []
            for name, value, unit, lim in zip(names, peaks, units, limits):
                text.append(f"{name} {value:.4g} {unit}" + ("" if lim is None else f" (limit {lim:g}"
                                                            + (", binding)" if value >= lim * (1 - 1e-6) else ")")))
            stretch = "" if initial is None else (
                f"; {(sch.times[b] - sch.times[a]) / initial[ka:kb].sum():.4g} x its rest-to-rest durations")
            lines.append(f"  points {ka}-{kb}: " + ", ".join(text) + stretch)
        return lines

    _schedule: Any = PrivateAttr(default=None)
    """(this path's JSON, its Schedule): the timing of a spline through points costs its peak search (~10 ms; with
    orientations and angular limits ~0.1 s), and the IK's check asks for the path block by block. Keyed on the
    fields, not the object, because model_copy(update=...) copies private attributes."""

    def schedule(self) -> "Schedule":
        """The timing (:meth:`_timing`), computed once per set of field values."""
        key = self.model_dump_json()
        if self._schedule is None or self._schedule[0] != key:
            self._schedule = (key, self._timing())
        return self._schedule[1]

    def _timing(self) -> "Schedule":
        """Arrival times (given, or from the limits: the joint waypoints' closed form,
        tasks.waypoints.rest_to_rest_durations, on the segment's length against the linear limits and its rotation
        angle against the angular ones; under motion: through each piece between stops then stretched by
        :func:`through_stretch`), and the knots with a hold after each dwell."""
        from tvblf_cli.tasks.waypoints import arrivals

        P = np.asarray(self.points, dtype=np.float64)
        Rs = [rotation(o) for o in self.orientations] if self.orientations is not None else None
        dwell = self._dwell()
        if self.times is not None:
            arrive = np.asarray(self.times, dtype=np.float64)
        else:
            moves = self._rest_to_rest_moves(P, Rs)
            if self.motion == "through":
                stops = self._stops()
                for a, b in zip(stops[:-1], stops[1:]):
                    moves[a:b] *= through_stretch(P[a:b + 1], moves[a:b], self._limits(),
                                                  None if Rs is None else Rs[a:b + 1])
            arrive = arrivals(moves, dwell)
        times, pts, rots = [], [], []
        for k in range(len(P)):
            times.append(arrive[k])
            pts.append(P[k])
            rots.append(Rs[k] if Rs is not None else None)
            if dwell[k] > 0:
                times.append(arrive[k] + dwell[k])
                pts.append(P[k])
                rots.append(Rs[k] if Rs is not None else None)
        period = float(arrive[-1] + dwell[-1])
        plays = float("inf") if self.loop else float(self.repeat)
        pieces: tuple[tuple[int, int], ...] = ()
        if self.motion == "through":
            # knot index of each point's arrival (a dwell adds its departure knot after it)
            at = np.cumsum([0] + [1 + int(dwell[k] > 0) for k in range(len(P) - 1)])
            stops = self._stops()
            pieces = tuple((int(at[a]) + int(dwell[a] > 0), int(at[b])) for a, b in zip(stops[:-1], stops[1:]))
        return Schedule(arrive, np.asarray(times), np.asarray(pts), rots if Rs is not None else None, period, plays,
                        pieces)


@dataclass(frozen=True, eq=False)  # arrays inside: compared by identity (a path's cached timing)
class Schedule:
    """A waypoint path's timing: ``arrive`` (K,) per point; the knots ``times``, ``points``, ``rotations`` (a hold
    after each dwell repeats its point); one play lasts ``period`` s, played ``plays`` times (inf: forever).
    ``pieces`` (motion: through): the first and last knot index of each spline between two stops."""

    arrive: np.ndarray
    times: np.ndarray
    points: np.ndarray
    rotations: list[np.ndarray] | None
    period: float
    plays: float
    pieces: tuple[tuple[int, int], ...] = ()

    def local(self, t: np.ndarray) -> np.ndarray:
        """Time within the play at run time t (after the last play: its end, held)."""
        if self.plays <= 1.0 or self.period <= 0.0:
            return t
        end = self.plays * self.period
        return np.where(t >= end, self.period, np.mod(t, self.period))


PathSpec = Annotated[Union[LinePath, CirclePath, WaypointsPath], Field(discriminator="kind")]


class QuatOrientation(StrictModel):
    quat: Annotated[list[float], Field(min_length=4, max_length=4)] = Field(
        description="Flange orientation as a unit quaternion [w, x, y, z] (world frame; normalised)")

    @model_validator(mode="after")
    def _not_zero(self) -> "QuatOrientation":
        if float(np.linalg.norm(self.quat)) < 1e-9:
            raise ValueError("quat must be a non-zero quaternion")
        return self


class RpyOrientation(StrictModel):
    rpy: Vec3 = Field(description="Flange orientation as roll, pitch, yaw (rad) about the world x, y, z axes")


class CartesianSpec(StrictModel):
    """A flange path in the world frame, converted to a joint reference by inverse kinematics before the run."""

    kind: Literal["cartesian"] = "cartesian"
    path: PathSpec
    orientation: Union[Literal["fixed", "free"], QuatOrientation, RpyOrientation, None] = Field(
        default=None, description="fixed: the flange keeps its orientation at the posture; free: position only; or "
        "a given {quat} / {rpy}. Default: fixed on arms with 6 joints or more, free on smaller ones. Ignored "
        "(the waypoints' own) when the path has orientations")
    posture: Optional[JointVector] = Field(
        default=None, description="Joint positions (rad) the inverse kinematics starts from and whose neighbourhood "
        "the arm's redundancy is resolved towards; default robot.initial.q, else the middle of each joint's range "
        "(0 where a joint has none)")
    posture_gain: float = Field(
        default=1.0, ge=0, description="Rate (1/s) at which the null-space motion pulls the joints towards the "
        "posture (redundant arms; 0: least joint velocity only)")
    range_gain: float = Field(
        default=5.0, ge=0, description="Rate (1/s) of the null-space push away from a joint's range edge, within "
        "range_margin of it (redundant arms; 0: off). A reference that still leaves a range is refused")
    range_margin: float = Field(
        default=0.1, gt=0, lt=0.5, description="Width of the band at each end of a joint's range, as a fraction of "
        "the range, where range_gain pushes the joint back (joints without a range: none)")
    knot_every: Optional[Annotated[int, Field(ge=1, le=1000)]] = Field(
        default=None, description="Solve the IK (and put a knot of the joint reference) at every n-th control "
        "instant: the quintic Hermite between knots, with exact q, dq and ddq at them, is within O(h^6) of the "
        "motion, and memory and IK time shrink n-fold. null (the default): the widest spacing from 40 ms down, "
        "halved until forward kinematics of the reference is within 1e-7 m / rad of the path at every control "
        "instant; an explicit n is refused if it leaves the path by more than 1e-6 (docs/tasks.md); 1: a knot at "
        "every control instant")
    singular_tolerance: float = Field(
        default=1e-3, gt=0, description="Smallest singular value of the flange Jacobian (m or rad per rad) "
        "accepted along the path; below it the pose is called singular and the path refused")

    _joint: Any = PrivateAttr(default=None)
    """The packed joint reference (tasks/ppoly.py) inverse kinematics made of this path for one arm and one
    timing (tasks/ik.py: resolve, called when the scenario is fitted to its arm)."""
    _ik: Any = PrivateAttr(default=None)
    """That conversion's :class:`tvblf_cli.tasks.ik.IKResult` and cache key."""

    def packed(self, n: int) -> tuple[int, np.ndarray]:
        """The joint reference as the loop's (kind code, P): the one packed array, shared by every caller, not a
        copy. The evaluator writes only its segment hint (P[1, 0]) there, and no answer depends on the hint
        (tasks/ppoly.py: _segment), so the plant, the checks before the run and the cached conversion can share
        it: a copy per call was the table's size again (35 MB for an hour at 40 ms knots) at each of the dozens
        of calls before a run (the range and load checks pack once per 20 000 control instants)."""
        if self._joint is None:
            raise ValueError("trajectory: a Cartesian path becomes a joint reference when the scenario is fitted "
                             "to its arm (tvblf_cli.scenario.fit_arm); this one was not, so it cannot be sampled "
                             "yet (e.g. by an orbit layout of network centres, which needs a joint reference)")
        if self._joint.shape[1] != n:
            raise ValueError(f"trajectory: the Cartesian path was converted for {self._joint.shape[1]} joints, not {n}")
        return PPOLY, self._joint

    def period(self, n: int) -> float | None:
        """None: the joint motion of a repeated path need not repeat (the null-space motion drifts)."""
        return None


@dataclass(frozen=True)
class PathSamples:
    """The path at times t (K,): position, velocity, acceleration (K, 3); orientation (K, 3, 3) or None (free);
    angular velocity and acceleration (K, 3) (world frame)."""

    t: np.ndarray
    x: np.ndarray
    dx: np.ndarray
    ddx: np.ndarray
    R: np.ndarray | None
    w: np.ndarray | None
    dw: np.ndarray | None


def _scaling(u: np.ndarray, T: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Quintic rest-to-rest time scaling s(u), ds/dt, d2s/dt2 for u = t / T clipped to [0, 1]."""
    inside = (u > 0.0) & (u < 1.0)
    uc = np.clip(u, 0.0, 1.0)
    s = uc ** 3 * (10.0 - 15.0 * uc + 6.0 * uc ** 2)
    ds = np.where(inside, 30.0 * uc ** 2 * (1.0 - uc) ** 2 / T, 0.0)
    dds = np.where(inside, 60.0 * uc * (1.0 - uc) * (1.0 - 2.0 * uc) / T ** 2, 0.0)
    return s, ds, dds


def plane_axes(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Orthonormal (a, b, n) of a circle's plane: a = the world x axis projected onto the plane (y when the
    normal is along x), b = n x a."""
    n = np.asarray(normal, dtype=np.float64)
    n = n / np.linalg.norm(n)
    ref = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    a = ref - n * (n @ ref)
    a /= np.linalg.norm(a)
    return a, np.cross(n, a), n


def _circle(p: CirclePath, t: np.ndarray) -> tuple[np.ndarray, ...]:
    a, b, _ = plane_axes(np.array(p.normal))
    w = 2.0 * np.pi / p.period
    if p.ramp > 0.0:
        # angular speed rises as w * s(t / ramp): the angle is w times the integral of s
        u = np.clip(t / p.ramp, 0.0, 1.0)
        s, ds, _ = _scaling(t / p.ramp, p.ramp)
        integral = p.ramp * (2.5 * u ** 4 - 3.0 * u ** 5 + u ** 6)
        theta = p.phase + w * np.where(t < p.ramp, integral, p.ramp * 0.5 + (t - p.ramp))
        dtheta = w * s
        ddtheta = w * ds
    else:
        theta = p.phase + w * t
        dtheta = np.full_like(t, w)
        ddtheta = np.zeros_like(t)
    c, sn = np.cos(theta)[:, None], np.sin(theta)[:, None]
    r = p.radius
    x = np.asarray(p.center) + r * (c * a + sn * b)
    tangent = r * (-sn * a + c * b)
    normal_dir = -r * (c * a + sn * b)
    dx = tangent * dtheta[:, None]
    ddx = normal_dir * (dtheta ** 2)[:, None] + tangent * ddtheta[:, None]
    return x, dx, ddx


def _line(p: LinePath, t: np.ndarray) -> tuple[np.ndarray, ...]:
    s, ds, dds = _scaling(t / p.duration, p.duration)
    a, d = np.asarray(p.start, dtype=np.float64), np.asarray(p.end, dtype=np.float64) - np.asarray(p.start)
    return a + s[:, None] * d, ds[:, None] * d, dds[:, None] * d


def _segments(times: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per sample: its segment j, and the time scaling s, ds, dds within it (rest at either end)."""
    j = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
    T = times[j + 1] - times[j]
    s, ds, dds = _scaling((t - times[j]) / T, 1.0)
    return j, s, ds / T, dds / T ** 2


def _waypoints(p: WaypointsPath, t: np.ndarray) -> tuple[np.ndarray, ...]:
    sch = p.schedule()
    t = sch.local(t)
    P = sch.points
    times = sch.times
    if p.motion == "through":
        # at rest at the latest knot at or before t (a stop, a dwell: exactly the point), unless strictly inside
        # a piece's spline
        j = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 1)
        x, dx, ddx = P[j].copy(), np.zeros((len(t), 3)), np.zeros((len(t), 3))
        for a, b in sch.pieces:
            inside = (t > times[a]) & (t < times[b])
            if inside.any():
                spl = through_spline(times[a:b + 1], P[a:b + 1])
                x[inside], dx[inside], ddx[inside] = spl(t[inside]), spl(t[inside], 1), spl(t[inside], 2)
        return x, dx, ddx
    j, s, ds, dds = _segments(times, t)
    d = P[j + 1] - P[j]
    return P[j] + s[:, None] * d, ds[:, None] * d, dds[:, None] * d


def rotation(o: list[float]) -> np.ndarray:
    """A quaternion [w, x, y, z] (normalised) or roll-pitch-yaw [r, p, y] as a rotation matrix."""
    v = np.asarray(o, dtype=np.float64)
    if v.shape == (4,):
        w, x, y, z = v / np.linalg.norm(v)
        return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                         [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                         [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    r, p, y = v
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def _log3(R: np.ndarray) -> np.ndarray:
    import pinocchio as pin

    return np.asarray(pin.log3(R))


def _exp3(v: np.ndarray) -> np.ndarray:
    import pinocchio as pin

    return np.asarray(pin.exp3(v))


def _through_rotations(sch: Schedule, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """motion: through: the rotation spline of each piece (tasks/through.py) strictly inside it, else at rest at
    the latest knot's orientation (exactly it)."""
    Rs = sch.rotations or []
    times = sch.times
    j = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 1)
    R = np.stack([Rs[k] for k in j]) if len(t) else np.zeros((0, 3, 3))
    w, dw = np.zeros((len(t), 3)), np.zeros((len(t), 3))
    for a, b in sch.pieces:
        inside = (t > times[a]) & (t < times[b])
        if inside.any():
            R[inside], w[inside], dw[inside] = RotationSpline(times[a:b + 1], Rs[a:b + 1])(t[inside])
    return R, w, dw


def _slerped(p: WaypointsPath, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """R(t) = R_j Exp(s phi_j), phi_j = Log(R_j^T R_{j+1}); w = R_j phi_j ds/dt, dw = R_j phi_j d2s/dt2 (motion:
    rest); the rotation spline of tasks/through.py (motion: through)."""
    sch = p.schedule()
    if p.motion == "through":
        return _through_rotations(sch, sch.local(t))
    Rs = sch.rotations or []
    phis = [_log3(Rs[j].T @ Rs[j + 1]) for j in range(len(Rs) - 1)]
    j, s, ds, dds = _segments(sch.times, sch.local(t))
    R = np.empty((len(t), 3, 3))
    w = np.empty((len(t), 3))
    dw = np.empty((len(t), 3))
    for k in range(len(t)):
        Rj, phi = Rs[j[k]], phis[j[k]]
        R[k] = Rj @ _exp3(s[k] * phi)
        axis = Rj @ phi
        w[k] = axis * ds[k]
        dw[k] = axis * dds[k]
    return R, w, dw


def holds_orientation(spec: CartesianSpec, n_joints: int) -> bool:
    """True when the IK must hold an orientation (not ``free``)."""
    if isinstance(spec.path, WaypointsPath) and spec.path.orientations is not None:
        return True
    if spec.orientation is None:
        return n_joints >= 6
    return spec.orientation != "free"


def sample_path(spec: CartesianSpec, t: np.ndarray, R_posture: np.ndarray | None, n_joints: int) -> PathSamples:
    """The path at times ``t``. ``R_posture``: the flange orientation at the posture (for ``orientation: fixed``)."""
    t = np.asarray(t, dtype=np.float64)
    p = spec.path
    if isinstance(p, LinePath):
        x, dx, ddx = _line(p, t)
    elif isinstance(p, CirclePath):
        x, dx, ddx = _circle(p, t)
    else:
        x, dx, ddx = _waypoints(p, t)
    if not holds_orientation(spec, n_joints):
        return PathSamples(t, x, dx, ddx, None, None, None)
    if isinstance(p, WaypointsPath) and p.orientations is not None:
        R, w, dw = _slerped(p, t)
        return PathSamples(t, x, dx, ddx, R, w, dw)
    o = spec.orientation
    if isinstance(o, QuatOrientation):
        R0 = rotation(o.quat)
    elif isinstance(o, RpyOrientation):
        R0 = rotation(o.rpy)
    else:
        if R_posture is None:
            raise ValueError("orientation: fixed needs the posture's orientation")
        R0 = R_posture
    R = np.broadcast_to(R0, (len(t), 3, 3)).copy()
    zero = np.zeros((len(t), 3))
    return PathSamples(t, x, dx, ddx, R, zero, zero.copy())
