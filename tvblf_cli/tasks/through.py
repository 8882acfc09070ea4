"""Cartesian waypoints with ``motion: through``: the minimum-jerk spline through the points (and orientations), its
peaks along the path, and the time stretch that makes the binding limit exact (tasks/cartesian.py uses these;
docs/tasks.md states the rule).

* Position: the complete quintic spline through the points at their arrival times, at rest (velocity and
  acceleration zero) at both ends of a piece between stops.
* Orientation: R(t) = R_a Exp(phi(t)), with phi the same kind of spline through phi_k = Log(R_a^T R_k) (R_a the
  piece's first orientation; each phi_k the representative of its rotation nearest the previous one, so a turn of
  more than pi across several points is not wrapped back). World angular velocity w = R_a J_l(phi) phi', its
  derivative dw = R_a (J_l' phi' + J_l phi''), J_l SO(3)'s left Jacobian, both exact.
* A uniform stretch of time by f leaves phi(t / f) the spline through the same values at the stretched times, so
  speed, angular speed scale by 1/f, accelerations by 1/f^2, jerks by 1/f^3: one factor brings the binding limit
  exactly to its value.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

SMALL = 1e-2
"""Below this rotation angle (rad) the left Jacobian's coefficients come from their Taylor series (the closed
forms lose digits to cancellation: (1 - cos t) / t^2 has ~eps / t^2 error), to O(t^6): < 1e-12 at SMALL."""
REFINE_GRID = 64
"""Samples per knot interval where a rotation's peak is searched before it is refined (the angular speed along
the spline is not a polynomial)."""


def through_spline(times: np.ndarray, points: np.ndarray) -> Any:
    """The minimum-jerk motion through ``points`` at ``times`` that starts and ends at rest: the complete quintic
    spline (knots at the points, C4 across them, velocity and acceleration zero at both ends), which among all
    motions through the points at those times minimises the integral of the squared jerk (Flash and Hogan's
    via-point rule). For two points it is the rest-to-rest quintic 10 s^3 - 15 s^4 + 6 s^5 of motion: rest."""
    from scipy.interpolate import make_interp_spline

    zero = np.zeros(points.shape[1])
    ends = [(1, zero), (2, zero)]
    return make_interp_spline(times, points, k=5, bc_type=(ends, ends))


def spline_peaks(spl: Any) -> np.ndarray:
    """[max |dx|, max |ddx|, max |dddx|] of a vector spline over its span, exactly (to rounding): on each knot
    interval the squared norm of a derivative is a polynomial, whose maxima lie at the interval's ends or at real
    roots of its derivative."""
    from scipy.interpolate import BSpline, PPoly

    parts = [PPoly.from_spline(BSpline(spl.t, spl.c[:, i], spl.k)) for i in range(spl.c.shape[1])]
    x = parts[0].x
    out = np.zeros(3)
    for order in (1, 2, 3):
        coeffs = [pp.derivative(order).c for pp in parts]
        for i in np.flatnonzero(np.diff(x) > 0):
            h = x[i + 1] - x[i]
            sq = np.zeros(1)
            for c in coeffs:
                sq = np.polyadd(sq, np.polymul(c[:, i], c[:, i]))
            crit = np.roots(np.polyder(sq)) if len(sq) > 1 else np.zeros(0)
            # every root's real part, not only those np.roots returns real: two close real roots can come back as
            # a complex pair; an extra point inside the interval is a value the motion takes, so never too high
            u = np.concatenate([[0.0, h], np.clip(crit.real, 0.0, h)])
            out[order - 1] = max(out[order - 1], float(np.sqrt(max(float(np.polyval(sq, u).max()), 0.0))))
    return out


def _hat(v: np.ndarray) -> np.ndarray:
    """(K, 3) -> (K, 3, 3) cross-product matrices."""
    S = np.zeros(v.shape[:-1] + (3, 3))
    S[..., 0, 1], S[..., 0, 2], S[..., 1, 2] = -v[..., 2], v[..., 1], -v[..., 0]
    S[..., 1, 0], S[..., 2, 0], S[..., 2, 1] = v[..., 2], -v[..., 1], v[..., 0]
    return S


def _coefficients(th: np.ndarray) -> tuple[np.ndarray, ...]:
    """sin t / t, A = (1 - cos t) / t^2, B = (t - sin t) / t^3 and A' / t, B' / t, series below SMALL."""
    small = th < SMALL
    t = np.where(small, 1.0, th)  # the closed forms' values where they are used; no division by 0 elsewhere
    t2 = th * th
    c, s = np.cos(t), np.sin(t)
    sinc = np.where(small, 1.0 - t2 / 6.0 + t2 * t2 / 120.0, s / t)
    A = np.where(small, 0.5 - t2 / 24.0 + t2 * t2 / 720.0, (1.0 - c) / t ** 2)
    B = np.where(small, 1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0, (t - s) / t ** 3)
    a1 = np.where(small, -1.0 / 12.0 + t2 / 180.0 - t2 * t2 / 6720.0, (t * s - 2.0 * (1.0 - c)) / t ** 4)
    b1 = np.where(small, -1.0 / 60.0 + t2 / 1260.0 - t2 * t2 / 60480.0, (1.0 - c) / t ** 4 - 3.0 * (t - s) / t ** 5)
    return sinc, A, B, a1, b1


class RotationSpline:
    """R(t) = R_a Exp(phi(t)) through ``rotations`` at ``times`` (a piece between stops: at rest at both ends)."""

    def __init__(self, times: np.ndarray, rotations: list[np.ndarray]) -> None:
        import pinocchio as pin

        self.Ra = np.asarray(rotations[0])
        phis = [np.zeros(3)]
        for R in rotations[1:]:
            v = np.asarray(pin.log3(self.Ra.T @ R))
            th = float(np.linalg.norm(v))
            if th > 1e-12:  # the same rotation as (th + 2 pi n) u: the one nearest the previous point's
                u = v / th
                v = min(((th + 2.0 * math.pi * n) * u for n in (-2, -1, 0, 1, 2)),
                        key=lambda cand: float(np.linalg.norm(cand - phis[-1])))
            phis.append(v)
        self.phis = np.asarray(phis)
        self.spline = through_spline(np.asarray(times, dtype=np.float64), self.phis)

    def __call__(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """R (K, 3, 3), w and dw (K, 3), world frame."""
        phi, dphi, ddphi = self.spline(t), self.spline(t, 1), self.spline(t, 2)
        th = np.linalg.norm(phi, axis=1)
        sinc, A, B, a1, b1 = _coefficients(th)
        S, dS = _hat(phi), _hat(dphi)
        S2 = S @ S
        eye = np.eye(3)
        R = self.Ra @ (eye + sinc[:, None, None] * S + A[:, None, None] * S2)
        Jl = eye + A[:, None, None] * S + B[:, None, None] * S2
        dot = np.einsum("ki,ki->k", phi, dphi)  # theta theta'
        dJl = ((a1 * dot)[:, None, None] * S + A[:, None, None] * dS + (b1 * dot)[:, None, None] * S2
               + B[:, None, None] * (dS @ S + S @ dS))
        w = np.einsum("ij,kj->ki", self.Ra, np.einsum("kij,kj->ki", Jl, dphi))
        dw = np.einsum("ij,kj->ki", self.Ra, np.einsum("kij,kj->ki", dJl, dphi) + np.einsum("kij,kj->ki", Jl, ddphi))
        return R, w, dw

    def peaks(self) -> np.ndarray:
        """[max |w|, max |dw|, max |d(dw)/dt|] over the span: sampled on :data:`REFINE_GRID` points per knot
        interval, then each interval's best sample refined by a bounded scalar search (to ~1e-12 s); the angular
        jerk as a central difference of the exact dw (h = 1e-6 of the span: ~1e-9 relative)."""
        from scipy.optimize import minimize_scalar

        lo, hi = float(self.spline.t[0]), float(self.spline.t[-1])
        h = 1e-6 * (hi - lo)

        def norms(t: np.ndarray) -> np.ndarray:
            tc = np.clip(t, lo, hi)
            _, w, dw = self(tc)
            _, _, dwp = self(np.clip(tc + h, lo, hi))
            _, _, dwm = self(np.clip(tc - h, lo, hi))
            span = np.clip(tc + h, lo, hi) - np.clip(tc - h, lo, hi)
            jerk = (dwp - dwm) / span[:, None]
            return np.stack([np.linalg.norm(w, axis=1), np.linalg.norm(dw, axis=1), np.linalg.norm(jerk, axis=1)])

        knots = np.unique(self.spline.t)
        u = np.linspace(0.0, 1.0, REFINE_GRID + 1)
        grid = (knots[:-1, None] + np.diff(knots)[:, None] * u[None, :]).ravel()  # interval by interval
        values = norms(grid)
        out = values.max(axis=1)
        for order in range(3):
            for j in range(len(knots) - 1):  # each interval's best sample, where it could be the peak
                block = values[order, j * (REFINE_GRID + 1):(j + 1) * (REFINE_GRID + 1)]
                i = int(np.argmax(block))
                if block[i] < (1.0 - 1e-3) * out[order]:
                    continue
                a = knots[j] + (knots[j + 1] - knots[j]) * u[max(i - 1, 0)]
                b = knots[j] + (knots[j + 1] - knots[j]) * u[min(i + 1, REFINE_GRID)]
                res = minimize_scalar(lambda s, k=order: -norms(np.array([s]))[k, 0], bounds=(a, b), method="bounded",
                                      options={"xatol": 1e-12 * max(1.0, hi - lo)})
                out[order] = max(out[order], -float(res.fun))
        return out


def through_stretch(points: np.ndarray, moves: np.ndarray, limits: list[float | None],
                    rotations: list[np.ndarray] | None = None) -> float:
    """The common factor f by which one piece's move durations (the initial allocation: each move's rest-to-rest
    duration) are stretched so that the spline's peak speed, acceleration and jerk along the path (and, with
    rotations, its angular ones) meet the limits (v, a, j, angular v, a, j; None where not given), the binding one
    exactly. A uniform stretch of time by f divides the speeds by f, the accelerations by f^2 and the jerks by f^3
    (the spline through the same points at the stretched times is the stretched spline), so f = max over the given
    limits of (peak / limit)^(1 / order)."""
    if len(moves) == 1:
        return 1.0  # the rest-to-rest quintic: its closed-form duration already meets the binding limit exactly
    times = np.concatenate([[0.0], np.cumsum(moves)])
    peaks = list(spline_peaks(through_spline(times, points)))
    if rotations is not None and any(lim is not None for lim in limits[3:]):
        peaks += list(RotationSpline(times, rotations).peaks())
    return max((peaks[i] / lim) ** (1.0 / (i % 3 + 1)) for i, lim in enumerate(limits[:len(peaks)])
               if lim is not None)
