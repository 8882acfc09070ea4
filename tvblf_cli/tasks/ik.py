"""Inverse kinematics of a Cartesian path, once before the run: knots of a joint reference (times, q, dq, ddq).

The path (:mod:`tvblf_cli.tasks.cartesian`) is solved at every control instant t_k on Pinocchio's model of the arm
(the same file as the plant; the flange frame from :mod:`tvblf_cli.robots.flange`):

* **position**: warm-started Newton steps dq = J^+ e on the task error e = [x_d - x; log(R_d R^T)] (position rows
  only when the orientation is free) until |e| < :data:`TOL` (1e-11 m / rad), from a second-order prediction out
  of the previous instant (the first instant: damped Newton from the posture);
* **redundancy** (the stated rule): least joint velocity plus a posture task in the Jacobian's null space,
  dq_d = J^+ xdot_d + N k (q_posture - q), N = I - J^+ J, k = ``posture_gain`` (1/s): the joints move as little as
  the path allows and drift back towards the posture where the path leaves them free;
* **acceleration**: the exact time derivative of that rule at each knot (the pseudo-inverse's derivative at
  constant rank, :func:`_acceleration`, with Pinocchio's dJ/dt): its row-space part is J^+ (xddot_d - Jdot dq_d)
  (the only one with J ddq = xddot - Jdot dq); its null-space part is exact too, so knots far apart still carry
  the motion's own acceleration.

The Newton corrections lie in J's row space, so the null-space component of q follows the prediction, i.e. the
integral of dq_d: q, dq and ddq at the knots are those of one smooth motion, and the quintic-Hermite reference
built from them (tasks/ppoly.py) is C2, equals the knots at every control instant and has FK within TOL of the path
there. A point the arm cannot reach (Newton does not close the error), a singular pose (a singular value of the
task Jacobian below ``singular_tolerance``) or a joint leaving its range is refused with one line naming the time
(and the waypoint) and the distance left.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass
from typing import Any

import numpy as np

from numba import njit

from tvblf_cli.errors import ScenarioError
from tvblf_cli.tasks.cartesian import CartesianSpec, CirclePath, LinePath, WaypointsPath, holds_orientation, sample_path

TOL = 1e-11
"""Task error (m, rad) at which Newton stops at each instant (the requirement is 1e-6)."""
FIRST_ITERATIONS = 200
"""Damped Newton steps allowed to reach the path's first point from the posture."""
ITERATIONS = 30
"""Newton steps allowed per later instant (one or two are the rule)."""
STRUCTURAL = 1e-9
"""Singular values below this fraction of the largest at every pose are directions the arm can never move the
flange in (a planar arm's plane normal): not a singular pose, but the path must have no motion along them."""


@dataclass(frozen=True)
class IKResult:
    times: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    """The knots (K, n); emptied (0, n) in the result :func:`resolve` caches, once packed into the reference."""
    seconds: float
    """Wall time of the conversion."""
    max_position_error: float
    max_orientation_error: float
    min_singular_value: float
    R_posture: np.ndarray | None = None
    """The flange's orientation at the posture (what ``orientation: fixed`` holds)."""
    control_position_error: float = float("nan")
    """Largest |FK(q_d(t)) - x_d(t)| (m) over every control instant, FK on MuJoCo's model of the plant (a second
    source: the IK ran on Pinocchio's), after the knots were interpolated (:func:`check_at_instants`)."""
    control_orientation_error: float = float("nan")
    """The same for the orientation (rad; 0 when it is free)."""
    tries: int = 1
    """Knot spacings tried (``knot_every: null`` halves the spacing until the check holds)."""

    @property
    def spacing(self) -> float:
        """The widest gap between knots (s): the uniform spacing, short gaps next to the path's breakpoints aside."""
        return float(np.diff(self.times).max()) if len(self.times) > 1 else 0.0


class _Flange:
    """Pinocchio's model of the arm with the flange frame, evaluated in tvblf's joint coordinates."""

    def __init__(self, robot: Any, arm: Any) -> None:
        import pinocchio as pin

        from tvblf_cli.robots.flange import add_flange_frame
        from tvblf_cli.robots.model import build_mujoco, build_pinocchio, pinocchio_indices

        self.pin = pin
        self.arm = arm
        pm, _ = build_pinocchio(robot, arm)
        plant, _ = build_mujoco(robot, arm=arm)
        self.fid = add_flange_frame(pm, plant)
        self.model, self.data = pm, pm.createData()
        self.cols = pinocchio_indices(pm, arm)
        self.n = arm.n
        self.LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        self.x0 = pin.neutral(pm)
        self.qidx = np.array([pm.joints[pm.getJointId(nm)].idx_q for nm in arm.joints])
        self.nq2 = np.array([pm.joints[pm.getJointId(nm)].nq == 2 for nm in arm.joints])
        self.v = np.zeros(pm.nv)

    def config(self, q: np.ndarray) -> np.ndarray:
        x = self.x0.copy()
        if not self.nq2.any():
            x[self.qidx] = q
            return x
        for i in range(self.n):
            if self.nq2[i]:
                x[self.qidx[i]:self.qidx[i] + 2] = (np.cos(q[i]), np.sin(q[i]))
            else:
                x[self.qidx[i]] = q[i]
        return x

    def pose_jacobian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(position (3,), rotation (3, 3), J (6, n)) of the flange at q (world-aligned, as kit's)."""
        x = self.config(q)
        J = self.pin.computeFrameJacobian(self.model, self.data, x, self.fid, self.LWA)[:, self.cols]
        self.pin.updateFramePlacement(self.model, self.data, self.fid)
        M = self.data.oMf[self.fid]
        return M.translation.copy(), M.rotation.copy(), J

    def pose(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        self.pin.forwardKinematics(self.model, self.data, self.config(q))
        M = self.pin.updateFramePlacement(self.model, self.data, self.fid)
        return M.translation.copy(), M.rotation.copy()

    def jacobian_dot(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """dJ/dt (6, n) of the world-aligned flange Jacobian along dq (Pinocchio's LOCAL_WORLD_ALIGNED time
        variation: the derivative of that Jacobian, 2e-10 from a central difference on the Panda)."""
        v = self.v
        v[self.cols] = dq
        self.pin.computeJointJacobiansTimeVariation(self.model, self.data, self.config(q), v)
        self.pin.updateFramePlacement(self.model, self.data, self.fid)
        return np.asarray(self.pin.getFrameJacobianTimeVariation(self.model, self.data, self.fid, self.LWA))[:, self.cols]

    def jdot_qdot(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        v = self.v
        v[self.cols] = dq
        self.pin.forwardKinematics(self.model, self.data, self.config(q), v, np.zeros_like(v))
        return np.asarray(self.pin.getFrameClassicalAcceleration(self.model, self.data, self.fid, self.LWA).vector)


def _error(pos: np.ndarray, R: np.ndarray, x_d: np.ndarray, R_d: np.ndarray | None, pin: Any) -> np.ndarray:
    if R_d is None:
        return x_d - pos
    return np.concatenate([x_d - pos, np.asarray(pin.log3(R_d @ R.T))])


@njit(cache=True)
def _pinv(J, rank):  # type: ignore[no-untyped-def]
    """(J^+ over the first ``rank`` singular directions, singular values). Compiled: numpy's Python-level SVD
    costs ten times LAPACK's on a 6 x 7 matrix, and IK calls this at every instant."""
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    r = 0
    while r < rank and r < s.shape[0] and s[r] > 0.0:
        r += 1
    out = np.zeros((J.shape[1], J.shape[0]))
    for i in range(J.shape[1]):
        for j in range(J.shape[0]):
            acc = 0.0
            for a in range(r):
                acc += Vt[a, i] * U[j, a] / s[a]
            out[i, j] = acc
    return out, s


@njit(cache=True)
def _rates(J, pinv, xdot, posture_pull):  # type: ignore[no-untyped-def]
    """(dq, N) at an instant: dq = J^+ xdot + N pull, N = I - J^+ J."""
    n = J.shape[1]
    N = np.eye(n) - pinv @ J
    return pinv @ xdot + N @ posture_pull, N


@njit(cache=True)
def _acceleration(J, Jd, pinv, xdot, xddot, pull, dpull):  # type: ignore[no-untyped-def]
    """d(dq_d)/dt of dq_d = J^+ xdot + N pull (N = I - J^+ J, pull(q) the null-space task, dpull its time
    derivative along dq), exactly: the derivative of the pseudo-inverse at constant rank (Golub and Pereyra 1973),
    dJ^+ = -J^+ Jd J^+ + J^+ J^+T Jd^T (I - J J^+) + N Jd^T J^+T J^+, dN = -(dJ^+ J + J^+ Jd). Its row-space
    part is J^+ (xddot - Jd dq), the only one with J ddq = xddot - Jd dq; the null-space part is exact too, so
    knots tens of milliseconds apart carry the acceleration of the motion (a difference of neighbouring knots'
    velocities did not: O(h^2), and across a stop it left the joints creeping after it)."""
    m, n = J.shape
    N = np.eye(n) - pinv @ J
    P = np.eye(m) - J @ pinv
    dpinv = -pinv @ Jd @ pinv + pinv @ pinv.T @ Jd.T @ P + N @ Jd.T @ pinv.T @ pinv
    dN = -(dpinv @ J + pinv @ Jd)
    return dpinv @ xdot + pinv @ xddot + dN @ pull + N @ dpull


def range_push(q: np.ndarray, lo: np.ndarray, hi: np.ndarray, width: np.ndarray,
               gain: float) -> tuple[np.ndarray, np.ndarray]:
    """The null-space push away from the range edges and its slope d/dq (diagonal): within ``width`` of an edge,
    -gain width s^3 (upper) or +gain width s^3 (lower), s the depth into the band over its width (C2 at the band's
    inner edge, so the reference's acceleration stays continuous); 0 elsewhere and for joints without a range."""
    has = np.isfinite(width)
    w = np.where(has, width, 0.0)
    safe_w = np.where(has, width, 1.0)  # (inf - inf is NaN: joints without a range get finite stand-ins, masked)
    s_hi = np.where(has, (q - (np.where(has, hi, 0.0) - w)) / safe_w, 0.0)
    s_lo = np.where(has, ((np.where(has, lo, 0.0) + w) - q) / safe_w, 0.0)
    s_hi, s_lo = np.maximum(s_hi, 0.0), np.maximum(s_lo, 0.0)
    push = gain * w * (s_lo ** 3 - s_hi ** 3)
    slope = -3.0 * gain * (s_lo ** 2 + s_hi ** 2)
    return push, slope


def structural_rank(flange: _Flange, rows: slice, posture: np.ndarray) -> int:
    """The largest rank of the task Jacobian at a few poses around the posture (see :data:`STRUCTURAL`)."""
    rng = np.random.default_rng(0)
    best = 0
    for k in range(6):
        q = posture + (rng.uniform(-0.5, 0.5, flange.n) if k else 0.0)
        s = np.linalg.svd(flange.pose_jacobian(q)[2][rows], compute_uv=False)
        best = max(best, int(np.sum(s > STRUCTURAL * s[0])))
    return best


def _where(spec: CartesianSpec, t: float) -> str:
    """How a message names time t: 'at t = 1.2 s', with the waypoint (or the segment between two) if any."""
    p = spec.path
    here = f"t = {t:.6g} s"
    if isinstance(p, WaypointsPath):
        sch = p.schedule()
        times = sch.arrive
        t_run, t = t, float(sch.local(np.array([t]))[0])
        here = f"t = {t_run:.6g} s"
        hit = np.flatnonzero(np.isclose(times, t, rtol=0, atol=1e-9))
        if hit.size:
            return f"waypoint {int(hit[0])} ({here})"
        j = int(np.clip(np.searchsorted(times, t) - 1, 0, len(times) - 2))
        if t > times[-1]:
            return f"the last waypoint ({here})"
        return f"between waypoints {j} and {j + 1} ({here})"
    return here


def _newton(flange: _Flange, q: np.ndarray, x_d: np.ndarray, R_d: np.ndarray | None, rows: slice, rank: int,
            iterations: int, damped: bool) -> tuple[np.ndarray, ...]:
    """Newton (or damped, Levenberg-Marquardt-like, from far away) steps to the pose; returns (q, error, J, pinv,
    singular values, converged) with J, pinv and the singular values at the final q."""
    pin = flange.pin
    lam = 1e-2
    guarded = damped
    pos, R, J = flange.pose_jacobian(q)
    e = _error(pos, R, x_d, R_d, pin)
    norm = float(np.linalg.norm(e))
    for _ in range(iterations):
        if norm < TOL:
            break
        Jt = J[rows]
        if damped:
            step = Jt.T @ np.linalg.solve(Jt @ Jt.T + lam * lam * np.eye(Jt.shape[0]), e)
            big = float(np.abs(step).max())
            if big > 0.3:  # far from the path: keep each step inside the region where the linearisation holds
                step *= 0.3 / big
        else:
            step = _pinv(np.ascontiguousarray(Jt), rank)[0] @ e
        q_new = q + step
        pos, R, J_new = flange.pose_jacobian(q_new)
        e_new = _error(pos, R, x_d, R_d, pin)
        norm_new = float(np.linalg.norm(e_new))
        if guarded and norm_new > norm:  # a step that makes things worse is refused: damp more and retry
            damped = True
            lam *= 4.0
            if lam > 1e6:
                break
            continue
        if damped:
            lam = max(lam / 4.0, 1e-8)
            if norm_new < 1e-4:
                damped = False  # close: plain Newton converges quadratically from here
        q, e, J, norm = q_new, e_new, J_new, norm_new
    pinv, sv = _pinv(np.ascontiguousarray(J[rows]), rank)
    return q, e, J, pinv, sv, norm < TOL


def _closest_to_posture(flange: _Flange, q: np.ndarray, posture: np.ndarray, x_d: np.ndarray,
                        R_d: np.ndarray | None, rows: slice, rank: int) -> tuple[np.ndarray, ...]:
    """Slide along the self-motion manifold of the first point to where the posture error has no null-space part
    (the pose on it nearest the posture, locally): there the posture task asks for no motion, so a path that starts
    at rest starts the joints at rest too."""
    out = _newton(flange, q, x_d, R_d, rows, rank, ITERATIONS, damped=False)
    for _ in range(200):
        q, e, J, pinv, s, ok = out
        pull = posture - q
        null = pull - pinv @ (J[rows] @ pull)
        if not ok or float(np.abs(null).max()) < TOL:
            break
        out = _newton(flange, q + null, x_d, R_d, rows, rank, ITERATIONS, damped=False)
    return out


def _chord(flange: _Flange, q: np.ndarray, x_d: np.ndarray, R_d: np.ndarray | None, rows: slice, rank: int,
           pinv_prev: np.ndarray) -> tuple[np.ndarray, ...]:
    """The usual instant: one Newton step with the previous instant's J^+ (the prediction is ~1e-9 off, and J moved
    by O(dt), so one step lands far inside TOL), then J and J^+ at the result. Not converged: Newton takes over."""
    pos, R = flange.pose(q)
    e = _error(pos, R, x_d, R_d, flange.pin)
    if float(np.linalg.norm(e)) >= TOL:
        q = q + pinv_prev @ e
    pos, R, J = flange.pose_jacobian(q)
    e = _error(pos, R, x_d, R_d, flange.pin)
    pinv, sv = _pinv(np.ascontiguousarray(J[rows]), rank)
    return q, e, J, pinv, sv, float(np.linalg.norm(e)) < TOL


PATH_BLOCK = 8192
"""Knots whose path samples (position, velocity, acceleration, orientation, angular rates: 30 floats a knot)
:func:`solve` holds at a time: for an hour's 90 000 knots the whole path was 22 MB alive through the conversion."""


def solve(spec: CartesianSpec, arm: Any, robot: Any, times: np.ndarray, posture: np.ndarray,
          where: str = "trajectory") -> IKResult:
    """Knots of the joint reference at ``times`` (the control instants, from 0). Raises ScenarioError (one line,
    naming ``where``, the time or waypoint and the distance left) on an unreachable point, a singular pose or a
    joint range left."""
    started = _time.perf_counter()
    flange = _Flange(robot, arm)
    n = arm.n
    posture = np.asarray(posture, dtype=np.float64)
    _, R_posture = flange.pose(posture)
    orient = holds_orientation(spec, n)
    rows = slice(0, 6) if orient else slice(0, 3)
    rank = structural_rank(flange, rows, posture)
    if orient and rank < 6:
        raise ScenarioError(f"{where}.orientation: {arm.label} can turn its flange in only {rank} independent "
                            "directions, too few to hold an orientation along a path; use orientation: free "
                            "(position only)")
    K = len(times)
    Q, DQ, DDQ = np.empty((K, n)), np.empty((K, n)), np.empty((K, n))
    k_post = spec.posture_gain
    lo, hi = arm.ranges[:, 0], arm.ranges[:, 1]
    band = np.where(np.isfinite(lo) & np.isfinite(hi), spec.range_margin * (hi - lo), np.inf)
    max_pos = max_rot = 0.0
    min_sv = np.inf
    q = posture.copy()
    for k in range(K):
        b = k % PATH_BLOCK
        if b == 0:  # the path's samples a block of knots at a time (each sample is its own time's: any blocks)
            path = sample_path(spec, times[k:k + PATH_BLOCK], R_posture, n)
            XDOT = np.ascontiguousarray(np.hstack([path.dx, path.w]) if orient else path.dx)
            XDDOT = np.ascontiguousarray(np.hstack([path.ddx, path.dw]) if orient else path.ddx)
        x_d = path.x[b]
        R_d = path.R[b] if path.R is not None else None
        if k == 0:
            q, e, J, pinv, s, ok = _newton(flange, q, x_d, R_d, rows, rank, FIRST_ITERATIONS, damped=True)
            if ok and k_post > 0.0:
                q, e, J, pinv, s, ok = _closest_to_posture(flange, q, posture, x_d, R_d, rows, rank)
        else:
            # second order prediction (so that the null-space part of q, which Newton leaves alone, is the
            # integral of dq_d)
            h = float(times[k] - times[k - 1])  # knots need not be evenly spaced (the path's breakpoints)
            q_pred = Q[k - 1] + h * DQ[k - 1] + 0.5 * h * h * DDQ[k - 1]
            q, e, J, pinv, s, ok = _chord(flange, q_pred, x_d, R_d, rows, rank, pinv)
            if not ok:
                q, e, J, pinv, s, ok = _newton(flange, q, x_d, R_d, rows, rank, ITERATIONS, damped=False)
            if not ok:  # a sharp turn of the path: retry damped from the previous instant
                q, e, J, pinv, s, ok = _newton(flange, Q[k - 1].copy(), x_d, R_d, rows, rank, FIRST_ITERATIONS,
                                               damped=True)
        if not ok:
            dist = float(np.linalg.norm(e[:3]))
            ang = float(np.linalg.norm(e[3:])) if orient else 0.0
            what = f"{dist:.3g} m" + (f" and {ang:.3g} rad" if orient else "")
            closest = "the closest pose found"
            if float(s[rank - 1]) < spec.singular_tolerance:
                closest += f", a singular one (smallest singular value {float(s[rank - 1]):.2g})"
            raise ScenarioError(f"{where}.path: {arm.label}'s flange cannot reach the path at {_where(spec, times[k])}: "
                                f"{what} left at {closest} (point {np.round(x_d, 4).tolist()}); move the "
                                "path nearer the arm or change the posture")
        sv = float(s[rank - 1])
        if sv < spec.singular_tolerance:
            raise ScenarioError(f"{where}.path: singular pose at {_where(spec, times[k])}: the flange Jacobian's "
                                f"smallest singular value is {sv:.3g} (< singular_tolerance {spec.singular_tolerance:g})"
                                "; the path passes through (or too near) a pose where the flange cannot move in every "
                                "direction: move the path away from the workspace boundary or change the posture")
        min_sv = min(min_sv, sv)
        Jt = np.ascontiguousarray(J[rows])
        push, slope = range_push(q, lo, hi, band, spec.range_gain)
        pull = k_post * (posture - q) + push
        dq, _ = _rates(Jt, pinv, XDOT[b], pull)
        Jd = np.ascontiguousarray(flange.jacobian_dot(q, dq)[rows])
        Q[k], DQ[k] = q, dq
        DDQ[k] = _acceleration(Jt, Jd, pinv, XDOT[b], XDDOT[b], pull, (slope - k_post) * dq)
        max_pos = max(max_pos, float(np.linalg.norm(e[:3])))
        if orient:
            max_rot = max(max_rot, float(np.linalg.norm(e[3:])))
    _check_ranges(spec, arm, times, Q, where)
    return IKResult(np.asarray(times, dtype=np.float64).copy(), Q, DQ, DDQ, _time.perf_counter() - started,
                    max_pos, max_rot, min_sv, R_posture if orient else None)


def _check_ranges(spec: CartesianSpec, arm: Any, times: np.ndarray, Q: np.ndarray, where: str) -> None:
    lo, hi = arm.ranges[:, 0], arm.ranges[:, 1]
    below, above = Q < lo, Q > hi
    bad = np.argwhere(below | above)
    if bad.size:
        k, j = (int(v) for v in bad[0])
        side, edge = ("below", lo[j]) if below[k, j] else ("above", hi[j])
        raise ScenarioError(f"{where}.path: joint {arm.joints[j]} would leave its range [{lo[j]:.4g}, {hi[j]:.4g}] at "
                            f"{_where(spec, times[k])}: q = {Q[k, j]:.4g}, {abs(Q[k, j] - edge):.3g} {side} the "
                            "edge; move the path or change the posture")


_CACHE: dict[str, tuple[IKResult, np.ndarray]] = {}
_CACHE_SIZE = 8
"""Conversions kept per process (a sweep refits the scenario for every variant; the path, arm and timing rarely
change between variants)."""


def default_posture(scenario: Any, arm: Any) -> np.ndarray:
    """trajectory.posture, else robot.initial.q, else the middle of each joint's range (0 where it has none)."""
    from tvblf_cli.scenario.types import joint_array

    spec = scenario.trajectory
    if spec.posture is not None:
        return joint_array(spec.posture, arm.n)
    if scenario.robot.initial.q is not None:
        return joint_array(scenario.robot.initial.q, arm.n)
    lo, hi = arm.ranges[:, 0], arm.ranges[:, 1]
    return np.where(np.isfinite(lo) & np.isfinite(hi), 0.5 * (lo + hi), 0.0)


def instant_count(scenario: Any) -> tuple[int, float]:
    """(K, control period): t_k = k * period, k = 0 .. K - 1, the last at or after the run's end. Without the
    array: an hour at 1 kHz is 29 MB a copy, and the conversion needs only its length and spacing."""
    sim = scenario.simulation
    period = sim.timestep * sim.control_every
    K = int(np.ceil(scenario.duration / period - 1e-9)) + 1
    return max(K, 2), float(period)


def control_instants(scenario: Any) -> np.ndarray:
    """t_k = k * control period, k = 0 .. until the last one is at or after the run's end."""
    K, period = instant_count(scenario)
    return np.arange(K) * period


KNOT_SPACING = 0.04
"""Widest spacing (s) of the joint reference's knots ``knot_every: null`` (the default) tries first: the quintic
Hermite between knots with exact q, dq, ddq is within O(h^6) of the motion, so a smooth path holds the flange far
inside :data:`CONSISTENCY` at every control instant with knots tens of milliseconds apart (docs/tasks.md: the
memory and IK time shrink by the same factor); where it does not (a jerk jump between knots: where a path stops), the
spacing is halved until it does, down to every control instant."""
CONSISTENCY = 1e-7
"""Largest FK error (m, rad) of the interpolated joint reference at any control instant that the automatic knot
spacing accepts: a tenth of the issue's 1e-6, as margin for the second source's own rounding."""
REQUIRED = 1e-6
"""The issue's bound: an explicit ``knot_every`` whose reference is farther than this from the path at a control
instant is refused."""
CHECK_BLOCK = 8192
"""Control instants checked at a time (memory flat in the run's length)."""


def auto_knot_every(scenario: Any) -> list[int]:
    """The knot_every values tried, coarsest first: the one nearest :data:`KNOT_SPACING`, halved down to 1 (an
    explicit ``knot_every``: that one only)."""
    every = getattr(scenario.trajectory, "knot_every", 1)
    if every is not None:
        return [int(every)]
    _, period = instant_count(scenario)
    e = max(1, int(round(KNOT_SPACING / period)))
    out = [e]
    while e > 1:
        e = max(1, e // 2)
        out.append(e)
    return out


def breakpoints(spec: CartesianSpec, until: float = float("inf")) -> list[float]:
    """Times (s, up to ``until``) where the path's motion is not smooth (its jerk jumps): a waypoint (an arrival
    or the end of a dwell, in every play), a line's end, a circle's ramp end. A knot there keeps the quintic
    Hermite exact across them (with 40 ms knots a spline through waypoints at 0.3 s steps left the flange ~1e-7 m
    off between knots; with knots on the waypoints 4e-10)."""
    p = spec.path
    if isinstance(p, WaypointsPath):
        sch = p.schedule()
        out: list[float] = []
        play = 0
        while play < sch.plays and (play == 0 or (np.isfinite(until) and play * sch.period <= until)):
            out += [play * sch.period + float(x) for x in sch.times if play * sch.period + x <= until]
            play += 1
        return out
    if isinstance(p, LinePath):
        return [0.0, float(p.duration)]
    if isinstance(p, CirclePath) and p.ramp > 0.0:
        return [0.0, float(p.ramp)]
    return [0.0]


def knot_times(scenario: Any, every: int | None = None) -> np.ndarray:
    """Where the IK is solved and the joint reference has its knots: every control instant, or every ``every``-th
    one (default: the first of :func:`auto_knot_every`) plus the control instants nearest the path's
    :func:`breakpoints`; the last knot at or after the run's end."""
    count, dt = instant_count(scenario)
    every = auto_knot_every(scenario)[0] if every is None else int(every)
    if every <= 1:
        return control_instants(scenario)
    K = int(np.ceil((count - 1) / every)) + 1
    idx = np.arange(max(K, 2)) * every
    extra = [int(round(b / dt)) for b in breakpoints(scenario.trajectory, idx[-1] * dt) if 0.0 <= b / dt <= idx[-1]]
    return np.unique(np.concatenate([idx, np.asarray(extra, dtype=np.int64)])) * dt


def check_at_instants(spec: CartesianSpec, scenario: Any, arm: Any, P: np.ndarray,
                      R_posture: np.ndarray | None) -> tuple[float, float]:
    """(max position error m, max orientation error rad) of the packed joint reference P against the path, at every
    control instant of the run, with FK on MuJoCo's model of the plant (tvblf_cli.tasks.flange_fk's compiled batch:
    ~1 us an instant), in blocks of :data:`CHECK_BLOCK` instants."""
    from tvblf_cli.robots.model import build_mujoco
    from tvblf_cli.tasks.flange_fk import FlangeKinematics, quat_angle, rotations_to_quats
    from tvblf_cli.tasks import ppoly

    model, _ = build_mujoco(scenario.robot, arm=arm)
    fk = FlangeKinematics(model, arm.n)
    count, period = instant_count(scenario)
    worst_pos = worst_rot = 0.0
    for a in range(0, count, CHECK_BLOCK):
        t = np.arange(a, min(count, a + CHECK_BLOCK)) * period
        q = ppoly.sample(P, t)[0]
        pos, quat = fk(q)
        path = sample_path(spec, t, R_posture, arm.n)
        worst_pos = max(worst_pos, float(np.linalg.norm(pos - path.x, axis=1).max()))
        if path.R is not None:
            worst_rot = max(worst_rot, float(quat_angle(quat, rotations_to_quats(path.R)).max()))
    return worst_pos, worst_rot


def resolve(scenario: Any, arm: Any, where: str = "trajectory") -> IKResult | None:
    """Convert a Cartesian trajectory of ``scenario`` into its joint reference for ``arm`` (once: cached on the
    spec and per process). Returns the conversion's result, or None for a joint-space trajectory."""
    import hashlib
    import json

    spec = scenario.trajectory
    if not isinstance(spec, CartesianSpec):
        return None
    count, period = instant_count(scenario)
    posture = default_posture(scenario, arm)
    key = hashlib.sha256(json.dumps([spec.model_dump(mode="json"), arm.sha256, list(arm.joints), arm.ref,
                                     period, count, posture.tolist(),
                                     scenario.robot.model_dump(mode="json")]).encode()).hexdigest()
    if spec._ik is not None and spec._ik[1] == key:
        return spec._ik[0]  # type: ignore[no-any-return]
    if key not in _CACHE:
        result, P = _converted(spec, scenario, arm, posture, where)
        if len(_CACHE) >= _CACHE_SIZE:
            _CACHE.pop(next(iter(_CACHE)))
        _CACHE[key] = (result, P)
    result, P = _CACHE[key]
    spec._joint = P
    spec._ik = (result, key)
    return result


def _converted(spec: CartesianSpec, scenario: Any, arm: Any, posture: np.ndarray,
               where: str) -> tuple[IKResult, np.ndarray]:
    """IK at the knots, the quintic Hermite through them, and the check at every control instant: with
    ``knot_every: null`` the spacings of :func:`auto_knot_every` in turn until the check is within
    :data:`CONSISTENCY`; an explicit ``knot_every`` is refused beyond :data:`REQUIRED`."""
    import dataclasses

    from tvblf_cli.tasks import ppoly

    ladder = auto_knot_every(scenario)
    started = _time.perf_counter()
    tries = 0
    for every in ladder:
        tries += 1
        result = solve(spec, arm, scenario.robot, knot_times(scenario, every), posture, where)
        P = ppoly.pack(ppoly.build(result.times, result.q, result.dq, result.ddq, where=where))
        pos, rot = check_at_instants(spec, scenario, arm, P, result.R_posture)
        limit = CONSISTENCY if spec.knot_every is None else REQUIRED
        if max(pos, rot) <= limit or every == 1:
            break
    # the knots' q, dq, ddq live on in P (the cached result keeps their times only: an hour at 40 ms knots is
    # 15 MB of arrays the run never reads again)
    gone = np.zeros((0, arm.n))
    result = dataclasses.replace(result, seconds=_time.perf_counter() - started, control_position_error=pos,
                                 control_orientation_error=rot, tries=tries, q=gone, dq=gone, ddq=gone)
    if max(pos, rot) > REQUIRED:
        raise ScenarioError(f"{where}.knot_every: with knots every {every} control instants the joint reference "
                            f"leaves the path by {pos:.2g} m / {rot:.2g} rad at a control instant (> {REQUIRED:g}); "
                            "use a smaller knot_every, or null (the spacing is then chosen by this check)")
    return result, P


def describe(result: IKResult) -> str:
    """One line for validate and run: how long the conversion took and how exactly it holds the path."""
    spacing = result.spacing
    return (f"inverse kinematics: {len(result.times)} knots ({spacing:g} s apart) in {result.seconds:.2f} s; flange within "
            f"{result.max_position_error:.1e} m and {result.max_orientation_error:.1e} rad of the path at the knots, "
            f"{result.control_position_error:.1e} m and {result.control_orientation_error:.1e} rad at every control "
            f"instant; smallest singular value {result.min_singular_value:.3g}")
