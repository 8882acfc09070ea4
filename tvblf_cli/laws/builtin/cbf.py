"""A control barrier function safety filter (Ames et al. 2017/2019) on the envelope, over a nominal law.

The constraint of every joint i is the scenario's envelope, lower(t) < q_i < upper(t) (lower = qd - k_a,
upper = qd + k_b). Each edge gives a barrier of relative degree two in the torque, h_up = upper - q and
h_lo = q - lower; the exponential / high-order CBF (Nguyen & Sreenath 2016; Xiao & Belta 2019) with linear class-K
functions alpha_1(h) = a1 h, alpha_2(psi) = a2 psi keeps psi_1 = dh + a1 h >= 0 and h >= 0 when

    ddh + (a1 + a2) dh + a1 a2 h >= 0,

i.e. a bound on the joint's acceleration:

    a_hi = ddupper + (a1 + a2)(dupper - dq) + a1 a2 (upper - q)       (q'' <= a_hi)
    a_lo = ddlower + (a1 + a2)(dlower - dq) + a1 a2 (lower - q)       (q'' >= a_lo)

The constraints are per joint in the acceleration q'', so the filter works there: the nominal law's torque tau_nom
is turned into the acceleration the controller's model predicts, a_nom = M_hat^-1 (tau_nom - h_hat), and the filter
solves min |a - a_nom|^2 subject to a_lo <= a <= a_hi. With the Euclidean norm in acceleration the problem
decouples and its solution is the clip of a_nom to [a_lo, a_hi], joint by joint (a closed form: no QP solver, no
iteration; a torque-space norm |tau - tau_nom| or M-weighted norm would couple the joints through M and need a
QP). Then tau = tau_nom + M_hat (a - a_nom). For the default nominal, computed torque, a_nom is its wanted
acceleration v and tau = M_hat a + h_hat: the filter clips the desired acceleration. The two bounds conflict,
a_lo > a_hi, whatever the state when the band closes faster than the gains allow: a_hi - a_lo = (ddk_a + ddk_b) +
(a1 + a2)(dk_a + dk_b) + a1 a2 (k_a + k_b) < 0; the filter then takes the midpoint and logs ``active = 2``.

The filter sees the arm through the controller's model (``model_error`` applies to it and to a model-based nominal,
which shares it): with a wrong model the plant's acceleration is not a, and the barrier can be crossed. The
nominal law is any built-in law but slotine_li and cbf, named by ``nominal`` with its keys in ``nominal_params``.

Defaults a1 = a2 = 20 1/s: the barrier's dynamics have the poles of the computed-torque nominal's error dynamics
(kp = 400, kd = 40, critical at 20 rad/s). Logged: ``dtau`` = tau - tau_nom (N m, the filter's activity), ``a_nom``,
``a_lo``, ``a_hi`` (rad/s^2) and ``active`` (0 free, 1 the upper edge binds, -1 the lower, 2 conflict).
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from numba import njit
from pydantic import Field, model_validator

from tvblf_cli.laws import kit
from tvblf_cli.laws import model_based as mb
from tvblf_cli.laws.builtin import (
    computed_torque,
    funnel,
    nn,
    pd,
    ppc,
    smc,
    tdc,
    tvblf_nn,
)
from tvblf_cli.scenario.types import PosJointVector, StrictModel, joint_array

NOMINALS = ("computed_torque", "pd", "smc", "ppc", "funnel", "nn", "tvblf_nn", "tdc")
"""The laws the filter can wrap, in the order of their codes in the compiled dispatch."""
_A1, _A2 = range(2)


class CbfConfig(StrictModel):
    """A CBF safety filter on the envelope (exponential CBF, relative degree two) over a nominal law."""

    kind: Literal["cbf"] = "cbf"
    nominal: Literal["computed_torque", "pd", "smc", "ppc", "funnel", "nn", "tvblf_nn", "tdc"] = Field(
        default="computed_torque", description="The nominal law the filter wraps")
    nominal_params: dict[str, Any] = Field(default_factory=dict,
                                           description="The nominal law's keys (as under controller: for that "
                                           "kind); its model is the filter's (set model_error here, not there)")
    alpha1: PosJointVector = Field(default=20.0, description="a1 of the class-K function alpha_1(h) = a1 h (1/s)")
    alpha2: PosJointVector = Field(default=20.0, description="a2 of alpha_2(psi) = a2 psi (1/s)")
    model_error: mb.ModelErrorSpec = Field(default_factory=mb.ModelErrorSpec,
                                           description="The controller's model, the filter's and the nominal's")

    @model_validator(mode="after")
    def _nominal_is_valid(self) -> "CbfConfig":
        self.nominal_config()
        return self

    def nominal_config(self) -> Any:
        from tvblf_cli.laws import registry

        if "model_error" in self.nominal_params:
            raise ValueError("nominal_params.model_error: set model_error on the cbf law: the filter and the "
                             "nominal share one model")
        return registry.config_model(self.nominal).model_validate({**self.nominal_params, "kind": self.nominal})


PARAMS = CbfConfig
SIGNALS = {"dtau": "N m", "a_nom": "rad/s^2", "a_lo": "rad/s^2", "a_hi": "rad/s^2", "active": "1"}


def prepare(params: CbfConfig, n: int, arm: Any, model: Any) -> dict[str, object]:
    from tvblf_cli.laws import registry
    from tvblf_cli.laws.door import call_hook

    law = registry.load(params.nominal)
    cfg = params.nominal_config()
    raw = call_hook(law.module.prepare, law.label, "prepare", params=cfg, n=n, arm=arm, model=model)
    out: dict[str, object] = {
        "P": np.vstack([joint_array(params.alpha1, n), joint_array(params.alpha2, n)]),
        "code": np.array([NOMINALS.index(params.nominal)], dtype=np.int64),
        "NP": np.asarray(raw["P"], dtype=np.float64),
        "NX": np.asarray(raw.get("X", np.zeros((1, 1))), dtype=np.float64),
        "NI": np.asarray(raw.get("I", np.zeros(1)), dtype=np.int64),
        "NB": np.array([1.0 if raw.get("gravity_compensation", False) else 0.0]),
    }
    if "w_bar" in raw:
        out["w_bar"] = np.asarray(raw["w_bar"], dtype=np.float64)  # the nominal's N split: n_true as for it
    return out


def init(params: CbfConfig, n: int, arm: Any, model: Any) -> dict[str, np.ndarray]:
    """NS: the nominal's state (network weights, tdc's last torque; a dummy otherwise); NA: its signals; the
    nominal torque, bias and the model's mass matrix and its Cholesky factor for a_nom."""
    from tvblf_cli.laws import registry
    from tvblf_cli.laws.door import call_hook

    law = registry.load(params.nominal)
    hook = getattr(law.module, "init", None)
    ns = np.zeros((1, 1))
    if hook is not None:
        raw = call_hook(hook, law.label, "init", params=params.nominal_config(), n=n, arm=arm, model=model)
        ns = np.asarray(next(iter(raw.values())), dtype=np.float64)
    rows = max(1, len(getattr(law.module, "SIGNALS", {}) or {}))
    return {"NS": ns, "NA": np.zeros((rows, n)), "v": np.zeros((3, n)), "M": np.zeros((n, n)),
            "L": np.zeros((n, n))}


@njit(cache=True, inline="always")
def _nominal(code, NP, NX, NI, NB, NS, NA, t, dt, q, dq, ddq, qd, dqd, ddqd, env, k_a, k_b, model, tau,
             nhat):  # type: ignore[no-untyped-def]
    if code == 0:
        computed_torque.compute(NP, q, dq, qd, dqd, ddqd, model, tau, nhat, NA)
    elif code == 1:
        pd.compute(NP, NB[0] > 0.5, q, dq, qd, dqd, model, tau, nhat, NA)
    elif code == 2:
        smc.compute(NP, q, dq, qd, dqd, ddqd, model, tau, nhat, NA)
    elif code == 3:
        ppc.compute(NP, t, q, dq, qd, dqd, k_a, k_b, tau, nhat, NA)
    elif code == 4:
        funnel.compute(NP, t, q, dq, qd, dqd, k_a, k_b, tau, nhat, NA)
    elif code == 5:
        nn.compute(NP, NX, NI, NS, t, dt, q, dq, ddq, qd, dqd, ddqd, tau, nhat, NA)
    elif code == 6:
        tvblf_nn.compute(NP, NX, NI, NS, t, dt, q, dq, ddq, qd, dqd, ddqd, env, tau, nhat, NA)
    else:
        tdc.compute(NP, NS, q, dq, ddq, qd, dqd, ddqd, tau, nhat, NA)


@njit(cache=True, inline="always")
def bounds(a1, a2, q, dq, qd, dqd, ddqd, k_a, dk_a, ddk_a, k_b, dk_b, ddk_b):  # type: ignore[no-untyped-def]
    """(a_lo, a_hi): the acceleration bounds of the two edges' exponential CBFs."""
    c1 = a1 + a2
    c0 = a1 * a2
    a_hi = (ddqd + ddk_b) + c1 * (dqd + dk_b - dq) + c0 * (qd + k_b - q)
    a_lo = (ddqd - ddk_a) + c1 * (dqd - dk_a - dq) + c0 * (qd - k_a - q)
    return a_lo, a_hi


@njit(cache=True, inline="always")
def clip(a_nom, a_lo, a_hi):  # type: ignore[no-untyped-def]
    """(filtered acceleration, activity code)."""
    if a_lo > a_hi:
        return 0.5 * (a_lo + a_hi), 2.0
    if a_nom > a_hi:
        return a_hi, 1.0
    if a_nom < a_lo:
        return a_lo, -1.0
    return a_nom, 0.0


@njit(cache=True, inline="always")
def compute(P, code, NP, NX, NI, NB, NS, NA, v, M, L, t, dt, q, dq, ddq, qd, dqd, ddqd, env, model, tau, nhat,
            aux):  # type: ignore[no-untyped-def]
    """The compiled law (see the module docstring). v rows: tau_nom, bias h_hat, a_nom - a (scratch)."""
    n = q.shape[0]
    k_a = env[0]
    k_b = env[3]
    c = code[0]
    _nominal(c, NP, NX, NI, NB, NS, NA, t, dt, q, dq, ddq, qd, dqd, ddqd, env, k_a, k_b, model, v[0], nhat)
    if c == 0:
        for i in range(n):
            aux[1, i] = NA[0, i]  # computed torque's wanted acceleration: a_nom exactly
    else:
        kit.bias(model, q, dq, v[1])
        kit.mass_matrix(model, q, M)
        for i in range(n):
            aux[1, i] = v[0, i] - v[1, i]
        _cholesky_solve(M, L, aux[1])
    for i in range(n):
        a_lo, a_hi = bounds(P[_A1, i], P[_A2, i], q[i], dq[i], qd[i], dqd[i], ddqd[i], env[0, i], env[1, i],
                            env[2, i], env[3, i], env[4, i], env[5, i])
        a, active = clip(aux[1, i], a_lo, a_hi)
        aux[2, i] = a_lo
        aux[3, i] = a_hi
        aux[4, i] = active
        v[2, i] = a  # the filtered acceleration
    if c == 0:
        kit.inverse_dynamics(model, q, dq, v[2], tau)
    else:
        for i in range(n):
            acc = v[0, i]
            for j in range(n):
                acc += M[i, j] * (v[2, j] - aux[1, j])
            tau[i] = acc
    for i in range(n):
        aux[0, i] = tau[i] - v[0, i]


@njit(cache=True, inline="always")
def _cholesky_solve(M, L, x):  # type: ignore[no-untyped-def]
    """x <- M^-1 x for a symmetric positive definite M (L: scratch for its Cholesky factor). No allocation."""
    n = x.shape[0]
    for j in range(n):
        d = M[j, j]
        for k in range(j):
            d -= L[j, k] * L[j, k]
        L[j, j] = np.sqrt(d)
        for i in range(j + 1, n):
            s = M[i, j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            L[i, j] = s / L[j, j]
    for i in range(n):
        s = x[i]
        for k in range(i):
            s -= L[i, k] * x[k]
        x[i] = s / L[i, i]
    for i in range(n - 1, -1, -1):
        s = x[i]
        for k in range(i + 1, n):
            s -= L[k, i] * x[k]
        x[i] = s / L[i, i]


@njit(cache=True, inline="always")
def control(t, dt, q, dq, ddq, qd, dqd, ddqd, env, params, state, model, tau, n_hat,
            aux):  # type: ignore[no-untyped-def]
    compute(params.P, params.code, params.NP, params.NX, params.NI, params.NB, state.NS, state.NA, state.v,
            state.M, state.L, t, dt, q, dq, ddq, qd, dqd, ddqd, env, model, tau, n_hat, aux)
