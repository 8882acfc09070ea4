"""Slotine-Li adaptive computed torque (Slotine & Li 1987): the arm's physical parameters learnt through a regressor.

    e    = q - qd,   s = de + lam e,   dqr = dqd - lam e,   ddqr = ddqd - lam de
    tau  = Y(q, dq, dqr, ddqr) a_hat - kd s
    da_hat/dt = -Gamma (Y^T s + sigma (a_hat - a_0))                     (sigma = 0 unless robust: sigma)

Y is the regressor of the controller's model (laws/regressor.py: 10 inertial parameters per link, armature and
viscous damping per joint, Y a = M ddqr + C dqr + G + D dqr with dM/dt - 2C skew). The law needs only the products
Y a_hat and Y^T s, never Y itself: kit.regressor_products computes them inside the compiled loop at every update in
O(n) (Niemeyer & Slotine 1991), equal to the dense kit.regressor's products to rounding (~1e-15 of the scale). With V = 1/2 s^T M s + 1/2 a~^T Gamma^-1 a~ the skew property gives
dV/dt = -s^T (kd + D) s <= 0 (without sigma): s -> 0 and so e -> 0 whatever the parameters, while a_hat converges
only in the directions the trajectory excites (the identifiable combinations: docs/canon.md).

The initial estimate a_0 is the controller's model's own parameter vector (kit.parameters), so ``model_error``
(e.g. ``mass_scale: 0.8``) is the wrong initial guess the law starts from. Gamma is diagonal with one gain per kind
of parameter (mass, first moment, rotational inertia, armature, damping), because their units differ. The update is
explicit Euler over the control period dt. Robustness options (``robust``):
- ``none``: the law of the 1987 paper;
- ``sigma``: sigma-modification (Ioannou), a leak towards a_0 that bounds a_hat under noise and disturbances at the
  price of a bias;
- ``projection``: each parameter is held in the box a_0 +- box * (|a_0| + floor), floor the largest |a_0| of its
  kind times 1e-2 (a parameter that starts at 0, e.g. an off-axis moment, still gets room).

Logged: ``s``; ``m_hat``, the estimated mass of link i (kg); ``param_err``, |a_hat_i - theta_i| / |theta_i| over
link i's 10 parameters against the plant's arm file (theta: the parameters of the model without model_error;
a payload or a drag is not in theta); ``y_err`` = Y(q, dq, dqr, ddqr) (a_hat - theta), the torque the estimate gets
wrong at the current state (N m), which converges where a_hat itself cannot.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from numba import njit
from pydantic import Field

from tvblf_cli.laws import kit
from tvblf_cli.laws import model_based as mb
from tvblf_cli.laws import regressor as reg
from tvblf_cli.laws.builtin.ppc import ARTICLE_VELOCITY_GAIN
from tvblf_cli.scenario.types import (
    NonNegJointVector,
    PosJointVector,
    StrictModel,
    joint_array,
)

_LAM, _KD = range(2)
_LINKS, _SIGMA, _ROBUST = range(3)
ROBUST = {"none": 0, "sigma": 1, "projection": 2}


class AdaptationGains(StrictModel):
    """The diagonal of Gamma, one gain per kind of parameter (SI units of the parameter squared per J). The defaults
    were measured on the iiwa14 with the default kd and a 20 % mass error (docs/canon.md): 100 times smaller gains
    leave the torque-prediction error at ~8 N m after 20 s, these bring it to ~0.05 N m; 10 times larger ones
    still run but learn no faster (the tracking error is then the control period's, not the model's)."""

    mass: float = Field(default=200.0, ge=0.0, description="Gain on each link's mass m")
    first_moment: float = Field(default=20.0, ge=0.0, description="Gain on m c (each component)")
    inertia: float = Field(default=2.0, ge=0.0, description="Gain on the rotational inertia entries")
    armature: float = Field(default=2.0, ge=0.0, description="Gain on each drive's armature")
    damping: float = Field(default=0.0, ge=0.0, description="Gain on each joint's viscous damping (0: not learnt)")


class SlotineLiConfig(StrictModel):
    """Slotine-Li adaptive computed torque: tau = Y a_hat - kd s, da_hat/dt = -Gamma Y^T s."""

    kind: Literal["slotine_li"] = "slotine_li"
    lam: PosJointVector = Field(default=4.0, description="Lambda in s = de + lam e (1/s); 4 = the article's k1")
    kd: NonNegJointVector = Field(default=list(ARTICLE_VELOCITY_GAIN),
                                  description="K_D on s (N m s/rad); default: the article law's velocity gain")
    gamma: AdaptationGains = Field(default_factory=AdaptationGains, description="Gamma, per kind of parameter")
    robust: Literal["none", "sigma", "projection"] = Field(
        default="none", description="'none' (the 1987 law), 'sigma' (leak towards the initial estimate) or "
        "'projection' (each parameter held in a box around it)")
    sigma: float = Field(default=0.1, ge=0.0, description="sigma of robust: sigma (1/s... per Gamma: the leak "
                         "rate is Gamma sigma)")
    box: float = Field(default=1.0, gt=0.0, description="Half-width of the projection box, relative to |a_0| "
                       "(+ floor)")
    model_error: mb.ModelErrorSpec = Field(default_factory=mb.ModelErrorSpec,
                                           description="The controller's model: its parameters are a_0")


PARAMS = SlotineLiConfig
_UNITS = {"m": "kg", "mcx": "kg m", "mcy": "kg m", "mcz": "kg m", "Ixx": "kg m^2", "Ixy": "kg m^2",
          "Iyy": "kg m^2", "Ixz": "kg m^2", "Iyz": "kg m^2", "Izz": "kg m^2"}
SIGNALS = {"s": "rad/s", "m_hat": "kg", "param_err": "1", "y_err": "N m",
           **{f"a_{k}": _UNITS[k] for k in reg.PARAMETER_NAMES},
           "a_armature": "kg m^2", "a_damping": "N m s/rad", "a_norm": "kg, kg m, kg m^2 (mixed)"}
"""The full estimate a_hat is logged as 12 per-joint signals: ``a_<kind>`` column i = link i's parameter of that
kind (the link of joint i; NaN beyond the number of links), ``a_armature`` and ``a_damping`` column i = joint i's;
:func:`theta_hat` reassembles the (T, P) matrix in the regressor's column order, and the log's ``controller``
attributes ``theta_true`` (the plant's parameters, when known), ``theta_initial`` (a_0) and ``theta_names`` name and
value the columns. ``a_norm`` column i = the Euclidean norm of link i's 10 estimated parameters (the issue's "norm
per link"; its entries have mixed units, so it shows where the estimate moves, while ``param_err`` is the unitless
error against the truth)."""
_A_ROW = 4  # aux row of a_m; the 9 other link kinds, then armature and damping, follow


def _gains(params: SlotineLiConfig, n_links: int, n: int) -> np.ndarray:
    g = params.gamma
    link = [g.mass, g.first_moment, g.first_moment, g.first_moment, *([g.inertia] * 6)]
    return np.array(link * n_links + [g.armature] * n + [g.damping] * n)


def _box(a0: np.ndarray, n_links: int, n: int, box: float) -> tuple[np.ndarray, np.ndarray]:
    kinds = np.array(([0, 1, 1, 1] + [2] * 6) * n_links + [3] * n + [4] * n)
    floor = np.zeros_like(a0)
    for k in range(5):
        sel = kinds == k
        floor[sel] = 1e-2 * (np.abs(a0[sel]).max() if sel.any() else 0.0)
    half = box * (np.abs(a0) + floor)
    return a0 - half, a0 + half


def true_parameters(arm: Any) -> np.ndarray:
    """The plant's parameters: the arm file's (no model_error), with the plant's joint damping."""
    from tvblf_cli.robots.model import arm_of, damping_values

    model, _ = mb.build_controller_model(arm.robot, mb.ModelErrorSpec(), arm.file)
    theta = reg.parameters(model)
    theta[theta.size - model.nv:] = damping_values(arm.robot, arm_of(arm.robot, arm.file))
    return theta


def prepare(params: SlotineLiConfig, n: int, arm: Any, model: Any) -> dict[str, object]:
    try:
        a0 = kit.parameters(model)
    except ValueError as exc:
        raise ValueError(f"slotine_li needs the arm's dynamics linear in its parameters: {exc}") from None
    n_links = len(reg.links(model.model))
    lo, hi = _box(a0, n_links, n, params.box)
    return {"P": np.vstack([joint_array(params.lam, n), joint_array(params.kd, n)]),
            "G": _gains(params, n_links, n), "a0": a0, "theta": true_parameters(arm), "lo": lo, "hi": hi,
            "C": np.array([n_links, params.sigma, ROBUST[params.robust]], dtype=np.float64)}


def describe(arm: Any, model: Any) -> dict[str, object]:
    """The estimate's columns: their names, the initial estimate a_0 and the plant's parameters (theta_true)."""
    # the names as one comma-separated string: the door accepts an array of strings, but h5py cannot store numpy's
    # unicode arrays (noticed, left to the door's owner)
    return {"theta_names": ", ".join(reg.column_names(model.model)), "theta_initial": kit.parameters(model),
            "theta_true": true_parameters(arm)}


def theta_hat(log: Any) -> np.ndarray:
    """The full estimate a_hat (T, P) from a slotine_li log's ``controller/a_*`` signals, in the regressor's column
    order (the log's ``controller`` group attribute ``theta_names``). The links are the columns of ``a_m`` that
    are not NaN (link i in column i)."""
    links = [np.asarray(log[f"controller/a_{k}"]) for k in reg.PARAMETER_NAMES]
    T = links[0].shape[0]
    L = int(np.sum(~np.isnan(links[0][0]))) if T else links[0].shape[1]
    per_link = np.stack(links, axis=2)[:, :L, :].reshape(T, L * reg.N_LINK)
    return np.hstack([per_link, np.asarray(log["controller/a_armature"]), np.asarray(log["controller/a_damping"])])


def init(n: int, model: Any) -> dict[str, np.ndarray]:
    """a: the estimate (starts at the model's parameters); T, U, g, r: scratch for the products' parameter rows
    (a_hat, a_hat - theta), their torques, Y^T s and the rates."""
    a0 = kit.parameters(model)
    return {"a": a0.copy(), "T": np.zeros((2, a0.size)), "U": np.zeros((2, n)), "g": np.zeros(a0.size),
            "r": np.zeros((3, n))}


@njit(cache=True, inline="always")
def compute(P, G, a0, theta, lo, hi, C, a, T, U, g, r, dt, q, dq, qd, dqd, ddqd, model, tau, nhat,
            aux):  # type: ignore[no-untyped-def]
    """The compiled law (see the module docstring); updates ``a`` in place. r[0] = dqr, r[1] = ddqr, r[2] = s.
    Y itself is never formed: kit.regressor_products gives Y a_hat, Y (a_hat - theta) and Y^T s in O(n)."""
    n = q.shape[0]
    m = a.shape[0]
    for i in range(n):
        e = q[i] - qd[i]
        de = dq[i] - dqd[i]
        lam = P[_LAM, i]
        r[0, i] = dqd[i] - lam * e
        r[1, i] = ddqd[i] - lam * de
        r[2, i] = de + lam * e
    for c in range(m):
        T[0, c] = a[c]
        T[1, c] = a[c] - theta[c]
    kit.regressor_products(model, q, dq, r[0], r[1], T, r[2], U, g)
    for i in range(n):
        tau[i] = U[0, i] - P[_KD, i] * r[2, i]
        nhat[i] = np.nan
        aux[0, i] = r[2, i]
        aux[3, i] = U[1, i]
    sigma = C[_SIGMA] if C[_ROBUST] == 1.0 else 0.0
    for c in range(m):
        a[c] -= dt * G[c] * (g[c] + sigma * (a[c] - a0[c]))
        if C[_ROBUST] == 2.0:
            if a[c] < lo[c]:
                a[c] = lo[c]
            elif a[c] > hi[c]:
                a[c] = hi[c]
    links = int(C[_LINKS])
    for i in range(n):
        if i < links:
            b = reg.N_LINK * i
            num = 0.0
            den = 0.0
            for c in range(b, b + reg.N_LINK):
                num += (a[c] - theta[c]) ** 2
                den += theta[c] ** 2
            aux[1, i] = a[b]
            aux[2, i] = np.sqrt(num / den) if den > 0.0 else np.nan
            norm = 0.0
            for c in range(reg.N_LINK):
                aux[_A_ROW + c, i] = a[b + c]
                norm += a[b + c] ** 2
            aux[_A_ROW + reg.N_LINK + 2, i] = np.sqrt(norm)
        else:
            aux[1, i] = np.nan
            aux[2, i] = np.nan
            for c in range(reg.N_LINK):
                aux[_A_ROW + c, i] = np.nan
            aux[_A_ROW + reg.N_LINK + 2, i] = np.nan
        aux[_A_ROW + reg.N_LINK, i] = a[reg.N_LINK * links + i]
        aux[_A_ROW + reg.N_LINK + 1, i] = a[reg.N_LINK * links + n + i]


@njit(cache=True, inline="always")
def control(dt, q, dq, qd, dqd, ddqd, params, state, model, tau, n_hat, aux):  # type: ignore[no-untyped-def]
    compute(params.P, params.G, params.a0, params.theta, params.lo, params.hi, params.C, state.a, state.T,
            state.U, state.g, state.r, dt, q, dq, qd, dqd, ddqd, model, tau, n_hat, aux)
