"""Desired joint trajectories: pure functions of time with analytic derivatives up to the third.

Each kind has a config model (``kind`` literal), a pack to a (rows, n) parameter array, and a branch of the
compiled :func:`evaluate`. :func:`sample` evaluates any kind on an array of times, outside the loop.

The sinusoid is packed here; every other kind's model has ``packed(n) -> (kind code, P)`` (and may have
``period(n)``, ``n_joints``). Codes: SINUSOID (this module), PPOLY (tasks/ppoly.py: piecewise quintic-Hermite, the
target of waypoints, files and inverse kinematics), FOURIER (tasks/fourier.py). A new kind that packs to PPOLY
needs no change to the loop.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal, Union

import numpy as np
from numba import njit
from pydantic import Field

from tvblf_cli.scenario.types import JointVector, StrictModel, joint_array
from tvblf_cli.tasks import cartesian, fourier, ppoly
from tvblf_cli.tasks.cartesian import CartesianSpec
from tvblf_cli.tasks.fourier import FourierSpec
from tvblf_cli.tasks.recorded import FileSpec
from tvblf_cli.tasks.waypoints import WaypointsSpec

SINUSOID = 0
PPOLY = ppoly.KIND
FOURIER = fourier.KIND
assert cartesian.PPOLY == PPOLY  # a Cartesian path packs to the joint reference inverse kinematics made of it


class SinusoidSpec(StrictModel):
    """q_d(t) = amplitude * sin(frequency * t + phase) + offset, per joint (the article: sin t on every joint)."""

    kind: Literal["sinusoid"] = "sinusoid"
    amplitude: JointVector = Field(default=1.0, description="Amplitude (rad)")
    frequency: JointVector = Field(default=1.0, description="Angular frequency (rad/s)")
    phase: JointVector = Field(default=0.0, description="Phase (rad)")
    offset: JointVector = Field(default=0.0, description="Offset (rad)")


TrajectorySpec = Annotated[Union[SinusoidSpec, WaypointsSpec, FourierSpec, FileSpec, CartesianSpec],
                           Field(discriminator="kind")]


def pack(spec: Any, n: int = 7) -> tuple[int, np.ndarray]:
    """Return (kind code, parameter rows) for the compiled evaluator."""
    if not isinstance(spec, SinusoidSpec):
        return spec.packed(n)  # type: ignore[no-any-return]
    P = np.vstack([joint_array(spec.amplitude, n), joint_array(spec.frequency, n),
                   joint_array(spec.phase, n), joint_array(spec.offset, n)])
    return SINUSOID, P


@njit(cache=True)
def evaluate(kind, P, t, q, dq, ddq, dddq):  # type: ignore[no-untyped-def]
    """Write q_d, dq_d, ddq_d and the third derivative at time t into the (n,) output arrays."""
    if kind == PPOLY:
        ppoly.evaluate(P, t, q, dq, ddq, dddq)
        return
    if kind == FOURIER:
        fourier.evaluate(P, t, q, dq, ddq, dddq)
        return
    n = q.shape[0]
    last = np.nan
    sn = cs = 0.0
    for i in range(n):
        amp = P[0, i]
        w = P[1, i]
        arg = w * t + P[2, i]
        if arg != last:  # joints sharing frequency and phase (the article: all seven) share sin and cos
            sn = np.sin(arg)
            cs = np.cos(arg)
            last = arg
        q[i] = amp * sn + P[3, i]
        dq[i] = amp * w * cs
        ddq[i] = -amp * w * w * sn
        dddq[i] = -amp * w * w * w * cs


@njit(cache=True)
def _sample_into(kind, P, times, q, dq, ddq, dddq):  # type: ignore[no-untyped-def]
    for k in range(times.shape[0]):
        evaluate(kind, P, times[k], q[k], dq[k], ddq[k], dddq[k])


def sample(spec: Any, times: np.ndarray, n: int = 7) -> tuple[np.ndarray, ...]:
    """Evaluate the reference at each time: four arrays of shape (len(times), n).

    One compiled loop over the times (a Python loop of compiled calls costs ~5 us per call in dispatch alone)."""
    kind, P = pack(spec, n)
    t = np.ascontiguousarray(times, dtype=np.float64).reshape(-1)
    out = tuple(np.zeros((len(t), n)) for _ in range(4))
    _sample_into(kind, P, t, *out)
    return out


def period(spec: Any, n: int = 7) -> float | None:
    """The reference's period (s) when every joint repeats with the same one, else None (e.g. joints at different
    frequencies, or a constant reference)."""
    if not isinstance(spec, SinusoidSpec):
        own = getattr(spec, "period", None)
        return own(n) if callable(own) else None
    w = np.abs(joint_array(spec.frequency, n))
    amp = joint_array(spec.amplitude, n)
    moving = amp != 0.0
    if not np.any(moving) or not np.all(w[moving] == w[moving][0]) or w[moving][0] == 0.0:
        return None
    return float(2.0 * np.pi / w[moving][0])
