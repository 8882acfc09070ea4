"""Finite Fourier series per joint (Swevers et al. 1997, the standard excitation trajectory for identification).

    q_i(t) = q0_i + sum_{l=1..H} a_il / (w_f l) sin(w_f l t) - b_il / (w_f l) cos(w_f l t)

with the common base frequency w_f (rad/s): a_il and b_il are the velocity amplitudes of harmonic l, so
dq_i = sum a_il cos(w_f l t) + b_il sin(w_f l t), and every derivative is exact. The series repeats every
2 pi / w_f. Note q_i(0) = q0_i - sum_l b_il / (w_f l), not q0_i (Swevers' form; set b = 0 to start at the offset).
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field, model_validator

from tvblf_cli.scenario.types import JointVector, StrictModel, joint_array

KIND = 2
"""The reference dispatch's code (tasks/reference.py)."""


class FourierSpec(StrictModel):
    """Swevers' finite Fourier series per joint: base frequency, velocity coefficients a and b, offset."""

    kind: Literal["fourier"] = "fourier"
    base_frequency: float = Field(gt=0, le=1e4, description="w_f (rad/s, as sinusoid.frequency): the series repeats "
                                  "every 2 pi / w_f s (e.g. 0.6283 rad/s for a 10 s period)")
    a: list[list[float]] = Field(min_length=1, description="a_il: one row per joint (or one row for every joint), "
                                 "one value per harmonic l = 1..H (rad/s): the sine terms' velocity amplitudes")
    b: list[list[float]] | None = Field(default=None, description="b_il, the shape of a (rad/s): the cosine terms' "
                                        "velocity amplitudes; default 0 (the reference starts at the offset)")
    offset: JointVector = Field(default=0.0, description="q0 (rad), per joint")

    @model_validator(mode="after")
    def _shapes(self) -> "FourierSpec":
        H = len(self.a[0])
        if H < 1 or any(len(row) != H for row in self.a):
            raise ValueError(f"a: every row must have the same number (>= 1) of harmonics (got row lengths "
                             f"{[len(r) for r in self.a]})")
        if self.b is not None and (len(self.b) != len(self.a) or any(len(row) != H for row in self.b)):
            raise ValueError(f"b: must have the shape of a ({len(self.a)} rows of {H}); got "
                             f"{len(self.b)} rows of lengths {[len(r) for r in self.b]}")
        for name, m in (("a", self.a), ("b", self.b or [])):
            for i, row in enumerate(m):
                for l, v in enumerate(row):
                    if not math.isfinite(v):
                        raise ValueError(f"{name}[{i}][{l}] is {v}; every coefficient must be finite")
        return self

    @property
    def n_joints(self) -> int | None:
        """Joints the spec itself describes (None: one row for all)."""
        return len(self.a) if len(self.a) > 1 else None

    def _rows(self, name: str, m: list[list[float]], n: int) -> np.ndarray:
        A = np.asarray(m, dtype=np.float64)
        if A.shape[0] == 1:
            return np.repeat(A, n, axis=0)
        if A.shape[0] != n:
            from tvblf_cli.errors import ScenarioError

            raise ScenarioError(f"trajectory.{name}: {A.shape[0]} rows for an arm of {n} joints (one row per joint, "
                                "or one row for all)")
        return A

    def packed(self, n: int) -> tuple[int, np.ndarray]:
        a = self._rows("a", self.a, n)
        b = self._rows("b", self.b, n) if self.b is not None else np.zeros_like(a)
        H = a.shape[1]
        P = np.zeros((2 + 3 * H, n))
        P[0] = joint_array(self.offset, n)
        P[1] = self.base_frequency
        P[2:2 + H] = a.T
        P[2 + H:2 + 2 * H] = b.T
        # 1 / (w_f l) per harmonic, computed once here as evaluate computed it per call (the same double)
        P[2 + 2 * H:] = (1.0 / (self.base_frequency * np.arange(1, H + 1, dtype=np.float64)))[:, None]
        return KIND, P

    def period(self, n: int) -> float | None:
        return 2.0 * math.pi / self.base_frequency


@njit(cache=True)
def evaluate(P, t, q, dq, ddq, dddq):  # type: ignore[no-untyped-def]
    """Write q, dq, ddq, dddq at t. Allocates nothing.

    One sine and cosine per call, shared by every joint and harmonic: sin/cos of (l+1) w t follow from those of
    l w t by the angle-addition rule (rounding grows about linearly with l: ~1e-15 for the handful of harmonics
    an excitation uses). Joint by joint, each joint's sums in registers and stored once (the outputs may alias
    as far as the compiler knows: summing harmonic by harmonic into them stored every term, 2x the cost), the
    recurrence repeated per joint (a few multiplications) and 1 / (w l) read from P, not divided per call
    (docs/tasks.md, bench)."""
    n = q.shape[0]
    H = (P.shape[0] - 2) // 3
    w = P[1, 0]
    s1 = np.sin(w * t)
    c1 = np.cos(w * t)
    for i in range(n):
        qa = P[0, i]
        dqa = 0.0
        ddqa = 0.0
        dddqa = 0.0
        sn = s1
        cs = c1
        for l in range(H):
            if l > 0:
                sn, cs = sn * c1 + cs * s1, cs * c1 - sn * s1
            wl = w * (l + 1)
            a = P[2 + l, i]
            b = P[2 + H + l, i]
            v = a * cs + b * sn  # this harmonic's velocity; the others are its integral and derivatives
            u = a * sn - b * cs
            qa += u * P[2 + 2 * H + l, 0]
            dqa += v
            ddqa -= wl * u
            dddqa -= wl * wl * v
        q[i] = qa
        dq[i] = dqa
        ddq[i] = ddqa
        dddq[i] = dddqa
