"""Time-varying output constraints k_lower(t) <= q(t) <= k_upper(t) and their analytic time derivatives.

The controller works with the distances from the reference to the two edges (article eq. 6):
k_a = q_d - k_lower and k_b = k_upper - q_d, which must stay positive. The compiled :func:`evaluate` writes
lower, upper and the (6, n) block [k_a, dk_a, ddk_a, k_b, dk_b, ddk_b].
"""

from __future__ import annotations

from typing import Annotated, Literal, Optional, Union

import numpy as np
from numba import njit
from pydantic import Field

from tvblf_cli.scenario.types import JointVector, NonNegJointVector, PosJointVector, StrictModel, joint_array
from tvblf_cli.tasks.task_envelope import TaskEnvelope

TASK_FIELD_TEXT = ("A region around the desired flange path (tube of radius r(t), or box), checked from the log and "
                   "reported as task/margin whatever the law constrains (tasks/task_envelope.py); none by default")

AFFINE = 0
FUNNEL = 1


class AffineEdge(StrictModel):
    scale: JointVector = Field(description="Multiplier of (q_d + lambda_d)")
    offset: JointVector = Field(description="Constant term (rad)")


class AffineEnvelope(StrictModel):
    """The article's envelope: edge = scale * (q_d + lambda_d) + offset (section 3.3)."""

    kind: Literal["affine"] = "affine"
    lower: AffineEdge = Field(default=AffineEdge(scale=0.2, offset=-3.14))
    upper: AffineEdge = Field(default=AffineEdge(scale=1.5, offset=3.14))
    lambda_d: JointVector = Field(
        default=0.0, description="The article's undefined lambda_d, taken as a constant (rad); see docs/paper.md"
    )
    task: Optional[TaskEnvelope] = Field(default=None, description=TASK_FIELD_TEXT)


class FunnelEdge(StrictModel):
    initial: PosJointVector = Field(description="Band at t = 0 (rad)")
    final: PosJointVector = Field(description="Band as t -> infinity (rad)")
    rate: NonNegJointVector = Field(description="Exponential rate (1/s): k(t) = (initial - final) exp(-rate t) + final")


class FunnelEnvelope(StrictModel):
    """A band around the reference: q_d - k_a(t) <= q <= q_d + k_b(t), each band shrinking exponentially."""

    kind: Literal["funnel"] = "funnel"
    below: FunnelEdge
    above: FunnelEdge
    task: Optional[TaskEnvelope] = Field(default=None, description=TASK_FIELD_TEXT)


EnvelopeSpec = Annotated[Union[AffineEnvelope, FunnelEnvelope], Field(discriminator="kind")]


def pack(spec: AffineEnvelope | FunnelEnvelope, n: int = 7) -> tuple[int, np.ndarray]:
    """Return (kind code, parameter rows) for the compiled evaluator."""
    if isinstance(spec, AffineEnvelope):
        rows = [spec.lower.scale, spec.lower.offset, spec.upper.scale, spec.upper.offset, spec.lambda_d]
        return AFFINE, np.vstack([joint_array(r, n) for r in rows])
    rows = [spec.below.initial, spec.below.final, spec.below.rate,
            spec.above.initial, spec.above.final, spec.above.rate]
    return FUNNEL, np.vstack([joint_array(r, n) for r in rows])


@njit(cache=True)
def evaluate(kind, P, t, qd, dqd, ddqd, lower, upper, env):  # type: ignore[no-untyped-def]
    """Write the edges and the (6, n) distance block at time t, given the reference and its derivatives."""
    n = qd.shape[0]
    for i in range(n):
        if kind == AFFINE:
            al = P[0, i]
            au = P[2, i]
            lam = P[4, i]
            lower[i] = al * (qd[i] + lam) + P[1, i]
            upper[i] = au * (qd[i] + lam) + P[3, i]
            env[0, i] = qd[i] - lower[i]
            env[1, i] = (1.0 - al) * dqd[i]
            env[2, i] = (1.0 - al) * ddqd[i]
            env[3, i] = upper[i] - qd[i]
            env[4, i] = (au - 1.0) * dqd[i]
            env[5, i] = (au - 1.0) * ddqd[i]
        else:
            ga = (P[0, i] - P[1, i]) * np.exp(-P[2, i] * t)
            gb = (P[3, i] - P[4, i]) * np.exp(-P[5, i] * t)
            env[0, i] = ga + P[1, i]
            env[1, i] = -P[2, i] * ga
            env[2, i] = P[2, i] * P[2, i] * ga
            env[3, i] = gb + P[4, i]
            env[4, i] = -P[5, i] * gb
            env[5, i] = P[5, i] * P[5, i] * gb
            lower[i] = qd[i] - env[0, i]
            upper[i] = qd[i] + env[3, i]


def sample(spec: AffineEnvelope | FunnelEnvelope, qd: np.ndarray, dqd: np.ndarray, ddqd: np.ndarray,
           times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Evaluate along a sampled reference: lower (T, n), upper (T, n), env (T, 6, n)."""
    n = qd.shape[1]
    kind, P = pack(spec, n)
    lower = np.zeros_like(qd)
    upper = np.zeros_like(qd)
    env = np.zeros((len(times), 6, n))
    t = np.ascontiguousarray(times, dtype=np.float64).reshape(-1)
    _sample_into(kind, P, t, np.ascontiguousarray(qd, dtype=np.float64), np.ascontiguousarray(dqd, dtype=np.float64),
                 np.ascontiguousarray(ddqd, dtype=np.float64), lower, upper, env)
    return lower, upper, env


@njit(cache=True)
def _sample_into(kind, P, times, qd, dqd, ddqd, lower, upper, env):  # type: ignore[no-untyped-def]
    """One compiled loop over the times (a Python loop of compiled calls costs ~5 us per call in dispatch alone)."""
    for k in range(times.shape[0]):
        evaluate(kind, P, times[k], qd[k], dqd[k], ddqd[k], lower[k], upper[k], env[k])
