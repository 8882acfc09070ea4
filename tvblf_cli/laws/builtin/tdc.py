"""Time-delay control (Youcef-Toumi & Ito 1990; Hsia & Gao 1990; Jin et al. 2009): N estimated from the last step.

Write the arm as tau = W_bar ddq + N with a constant diagonal W_bar (the article's split, docs/paper.md) and N
everything else (the rest of M(q) ddq, Coriolis, gravity, friction, a payload or a drag). One control period L
earlier the law commanded tau(t - L) and the arm answered with ddq(t - L), so

    H_hat = tau(t - L) - W_bar ddq(t - L)                       (= N(t - L): the time-delay estimate)
    v     = ddqd - kd (dq - dqd) - kp (q - qd)                  (the wanted acceleration)
    tau   = W_bar v + H_hat

No model, no network, no learning: the estimate is as good as N is slow over one period and as the measured
acceleration is clean. ``ddq`` is the law's acceleration input (one control period old; the scenario's
``acceleration`` disturbance chooses its source: the simulator's, a finite difference, a filter), so L is one control
period. ``tau(t - L)`` is the torque the law commanded; a torque limit that clipped it is not seen.

Stability: substituting, M ddq(t) = W_bar v + (M - W_bar) ddq(t - L) + (N(t) - N(t - L)); the acceleration error
repeats with the factor (I - M^-1 W_bar) per period, so it needs the spectral radius of I - M(q)^-1 W_bar below 1
along the motion (the known TDC condition; for one joint 0 < W_bar < 2 M, the bound the learning study found for
a network fed the measured acceleration). The article's W_bar (100, 250, 80, ...) is 10-30 times the iiwa14's M
and fails it. The default ``w_bar: model`` takes each joint's effective inertia at q = 0 with the other joints
free, W_bar_i = 1 / (M_hat(0)^-1)_ii (controller's model, ``model_error`` applied), times ``w_bar_scale``. Measured
over 200 random poses in [-2, 2] rad: the largest radius is 0.65 on the iiwa14, 0.88 on planar2, 1.66 on the panda
(stable near q = 0 only); the diagonal of M(0) instead gives 0.82, 7.6 and 9.6 (tdc diverges on planar2 in 10 ms).

The estimate is logged as ``estimate/n_hat`` and ``w_bar`` defines ``estimate/n_true = tau - W_bar ddq``, so the
N-fit metrics of the network laws apply unchanged. Defaults kp = 121, kd = 34 give the article's error dynamics
(k1 = 4, K2 = 30: e'' + (k1 + K2) e' + (1 + k1 K2) e = 0, docs/paper.md).
"""

from __future__ import annotations

from typing import Literal, Union

import numpy as np
from numba import njit
from pydantic import Field

from tvblf_cli.laws import model_based as mb
from tvblf_cli.scenario.types import (
    NonNegJointVector,
    PosJointVector,
    StrictModel,
    joint_array,
)

_KP, _KD, _WBAR = range(3)


class TdcConfig(StrictModel):
    """Time-delay control: tau = W_bar (ddqd - kd de - kp e) + tau(t - L) - W_bar ddq(t - L)."""

    kind: Literal["tdc"] = "tdc"
    kp: NonNegJointVector = Field(default=121.0, description="Kp of the error dynamics (1/s^2); 121 = 1 + k1 K2 "
                                  "of the article's law (k1 = 4, K2 = 30)")
    kd: NonNegJointVector = Field(default=34.0, description="Kd of the error dynamics (1/s); 34 = k1 + K2")
    w_bar: Union[Literal["model"], PosJointVector] = Field(
        default="model", description="The constant diagonal W_bar (kg m^2): values per joint, or 'model' = "
        "1 / diag(M(0)^-1) of the controller's model (model_error applied) times w_bar_scale. Stable while "
        "the spectral radius of I - M(q)^-1 W_bar is below 1")
    w_bar_scale: float = Field(default=1.0, gt=0.0, description="Factor on W_bar when w_bar is 'model'")
    model_error: mb.ModelErrorSpec = Field(default_factory=mb.ModelErrorSpec,
                                           description="The controller's model W_bar: model is read from")


PARAMS = TdcConfig
SIGNALS = {"v": "rad/s^2", "dq_gain": "N m s/rad"}
DQ_GAIN_ROW = 1


def w_bar_of(params: TdcConfig, n: int, model) -> np.ndarray:  # type: ignore[no-untyped-def]
    """W_bar per joint: the given values, or 1 / diag(M_hat(0)^-1), each joint's inertia with the others free."""
    if params.w_bar != "model":
        return joint_array(params.w_bar, n)
    from tvblf_cli.laws import kit

    M = np.zeros((n, n))
    kit.mass_matrix(model, np.zeros(n), M)
    return 1.0 / np.diag(np.linalg.inv(M)) * params.w_bar_scale


def prepare(params: TdcConfig, n: int, model) -> dict[str, object]:  # type: ignore[no-untyped-def]
    w_bar = w_bar_of(params, n, model)
    return {"P": np.vstack([joint_array(params.kp, n), joint_array(params.kd, n), w_bar]), "w_bar": w_bar}


def init(n: int) -> dict[str, np.ndarray]:
    """The torque commanded at the previous update (zero before the first)."""
    return {"prev": np.zeros((1, n))}


@njit(cache=True, inline="always")
def compute(P, prev, q, dq, ddq, qd, dqd, ddqd, tau, nhat, aux):  # type: ignore[no-untyped-def]
    """The compiled law (see the module docstring); ``prev[0]`` holds tau(t - L) and is updated."""
    for i in range(q.shape[0]):
        w = P[_WBAR, i]
        h = prev[0, i] - w * ddq[i]
        v = ddqd[i] - P[_KD, i] * (dq[i] - dqd[i]) - P[_KP, i] * (q[i] - qd[i])
        tau[i] = w * v + h
        prev[0, i] = tau[i]
        nhat[i] = h
        aux[0, i] = v
        aux[DQ_GAIN_ROW, i] = -w * P[_KD, i]


@njit(cache=True, inline="always")
def control(q, dq, ddq, qd, dqd, ddqd, params, state, tau, n_hat, aux):  # type: ignore[no-untyped-def]
    compute(params.P, state.prev, q, dq, ddq, qd, dqd, ddqd, tau, n_hat, aux)
