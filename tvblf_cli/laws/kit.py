"""The arm's dynamics for model-based laws: functions of the ``model`` argument, in plain Python and compiled.

A law that names ``model`` gets the controller's own MuJoCo model of the arm (built once per run from the same arm
file, with the law's ``model_error`` applied when its parameters have one). Each function writes into an ``out``
array the caller owns, so a compiled law allocates nothing::

    from tvblf_cli.laws import kit

    def control(q, dq, qd, dqd, params, model, tau):
        kit.gravity(model, q, tau)                       # tau = G(q)
        for i in range(q.shape[0]):
            tau[i] += params.kp[i] * (qd[i] - q[i]) + params.kd[i] * (dqd[i] - dq[i])

The flange's forward kinematics, its 6 x n Jacobian, Jdot and Jdot dq (:mod:`tvblf_cli.laws.kinematics`) are
here too: ``kit.flange_pose(model, q, pos, rot)``, ``kit.flange_jacobian(model, q, J)``,
``kit.flange_jacobian_dot(model, q, dq, Jdot)``, ``kit.flange_jdot_qdot(model, q, dq, out6)``.

Every function has two implementations with one meaning: in a plain-Python law it calls MuJoCo's Python bindings
on the model (a few microseconds); inside a compiled law numba substitutes the ``overload`` below, which calls the
same MuJoCo functions through their C addresses (:mod:`tvblf_cli.engine.mjc`). Tests check the two against each other
and against Pinocchio.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import carray, njit
from numba.core import types as nbt
from numba.extending import overload

from tvblf_cli.laws import model_based as mb
from tvblf_cli.laws import regressor as reg
from tvblf_cli.engine import mjc
from tvblf_cli.laws import kinematics
from tvblf_cli.laws.kinematics import flange_jacobian, flange_jacobian_dot, flange_jdot_qdot, flange_pose

__all__ = ["PyModel", "gravity", "inverse_dynamics", "bias", "mass_matrix",
           "flange_pose", "flange_jacobian", "flange_jacobian_dot", "flange_jdot_qdot", "regressor", "regressor_products",
           "parameters"]

# Extra slots of the compiled model handle's address table, after model_based's I_* slots; the flange's
# kinematics (laws/kinematics.py) has its block after these.
A_VEC, A_RES = mb.N_MODEL_IPARAMS, mb.N_MODEL_IPARAMS + 1
assert kinematics.BASE == A_RES + 1
# The regressor's arrays (laws/regressor.py handle_arrays, in this order) follow the flange's block.
_REG = kinematics.BASE + kinematics.N_SLOTS
A_REG_S, A_REG_WORK, A_REG_THETA, A_XPOS, A_XMAT, A_SUBTREE_COM, A_CDOF, A_CDOF_DOT, A_CVEL = range(_REG, _REG + 9)
assert len(reg.DATA_FIELDS) == 6
N_ADDRS = _REG + 9


class PyModel:
    """What a plain-Python law receives as ``model``: the controller's MjModel/MjData (``.model``, ``.data``)."""

    def __init__(self, model: Any, data: Any) -> None:
        self.model = model
        self.data = data
        self.n = model.nv
        self._zero = np.zeros(model.nv)
        self._vec = np.zeros(model.nv)
        self._passive = mb.has_passive(model)


def _rne(m: PyModel, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray | None, out: np.ndarray) -> None:
    import mujoco

    d = m.data
    d.qpos[:] = q
    d.qvel[:] = dq
    if ddq is not None:
        d.qacc[:] = ddq
    mujoco.mj_kinematics(m.model, d)
    mujoco.mj_comPos(m.model, d)
    mujoco.mj_comVel(m.model, d)
    mujoco.mj_rne(m.model, d, 1 if ddq is not None else 0, out)
    if ddq is not None:
        out += m.model.dof_armature * ddq  # rne leaves the drives' inertia out (laws/model_based.py)
    if m._passive:
        mujoco.mj_passive(m.model, d)  # damping, springs, gravcomp: the law supplies what they take away
        out -= d.qfrc_passive


def gravity(model: Any, q: np.ndarray, out: np.ndarray) -> None:
    """out = G(q) (N m): the torque that holds the arm still at q (the file's joint springs included, if any)."""
    _rne(model, q, model._zero, None, out)


def inverse_dynamics(model: Any, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray, out: np.ndarray) -> None:
    """out = M(q) ddq + C(q, dq) dq + G(q) + passive(q, dq) (N m), the drives' armature and the file's joint damping
    and springs included (laws/model_based.py says what the model leaves out)."""
    _rne(model, q, dq, ddq, out)


def bias(model: Any, q: np.ndarray, dq: np.ndarray, out: np.ndarray) -> None:
    """out = C(q, dq) dq + G(q) + passive(q, dq) (N m): the torque that holds the arm at zero acceleration."""
    _rne(model, q, dq, None, out)


def passive(model: Any, q: np.ndarray, dq: np.ndarray, out: np.ndarray) -> None:
    """out = passive(q, dq) = D dq + K (q - q_spring) - gravcomp (N m): the part of inverse_dynamics that the arm's
    passive joint forces take away (zero on an arm without them), e.g. to add to a rigid-body regressor's Y theta."""
    import mujoco

    out[:] = 0.0
    if model._passive:
        d = model.data
        d.qpos[:] = q
        d.qvel[:] = dq
        mujoco.mj_kinematics(model.model, d)
        mujoco.mj_comPos(model.model, d)
        mujoco.mj_passive(model.model, d)
        out -= d.qfrc_passive


def mass_matrix(model: Any, q: np.ndarray, out: np.ndarray) -> None:
    """out (n, n) = M(q) (kg m^2), the drives' armature included."""
    import mujoco

    d = model.data
    d.qpos[:] = q
    mujoco.mj_fwdPosition(model.model, d)
    try:
        mujoco.mj_fullM(model.model, d, out)  # MuJoCo >= 3.3: (m, d, dst)
    except TypeError:  # pragma: no cover - older MuJoCo: (m, dst, qM)
        mujoco.mj_fullM(model.model, out, d.qM)


def _regressor_kinematics(model: Any, q: np.ndarray, dq: np.ndarray) -> tuple[Any, tuple[np.ndarray, ...]]:
    """The shared state both regressor forms read (mj_kinematics, mj_comPos, mj_comVel at (q, dq), as mj_rne's
    callers run them), and the model's cached (structure, scratch): (cache, reg.DATA_FIELDS as flat arrays)."""
    import mujoco

    cache = getattr(model, "_regressor", None)
    if cache is None:
        cache = model._regressor = (reg.structure(model.model), np.zeros(reg.work_size(model.n)))
    d = model.data
    d.qpos[:] = q
    d.qvel[:] = dq
    mujoco.mj_kinematics(model.model, d)
    mujoco.mj_comPos(model.model, d)
    mujoco.mj_comVel(model.model, d)
    return cache, tuple(getattr(d, f).reshape(-1) for f in reg.DATA_FIELDS)


def regressor(model: Any, q: np.ndarray, dq: np.ndarray, dqr: np.ndarray, ddqr: np.ndarray,
              out: np.ndarray) -> None:
    """out (n, P) = Y(q, dq, dqr, ddqr), linear in the physical parameters: Y @ parameters(model) = M(q) ddqr +
    C(q, dq) dqr + G(q) (+ armature ddqr + damping dqr), with dM/dt - 2C skew-symmetric (laws/regressor.py)."""
    cache, (xpos, xmat, scom, cdof, cdof_dot, cvel) = _regressor_kinematics(model, q, dq)
    reg.compute(cache[0], xpos, xmat, scom, cdof, cdof_dot, cvel, cache[1], dqr, ddqr, out)


def regressor_products(model: Any, q: np.ndarray, dq: np.ndarray, dqr: np.ndarray, ddqr: np.ndarray,
                       theta: np.ndarray, s: np.ndarray, tau_out: np.ndarray, grad_out: np.ndarray) -> None:
    """tau_out = Y(q, dq, dqr, ddqr) @ theta and grad_out (P,) = Y^T @ s, without forming Y: what an adaptive law
    of the Slotine-Li family needs (its torque Y a_hat and its adaptation Y^T s), in O(n) (Niemeyer & Slotine 1991;
    laws/regressor.py products, products_torque). theta (P,) gives tau_out (n,); theta (k, P) gives tau_out
    (k, n), k parameter vectors at one kinematics (e.g. a_hat and a_hat - theta_true). Equal to the dense
    kit.regressor's products to rounding (~1e-15 of the scale), not bit for bit."""
    cache, (xpos, xmat, scom, cdof, cdof_dot, cvel) = _regressor_kinematics(model, q, dq)
    if theta.ndim == 1:
        reg.products(cache[0], xpos, xmat, scom, cdof, cdof_dot, cvel, cache[1], dqr, ddqr, theta, s, tau_out,
                     grad_out, False)
    else:
        reg.products(cache[0], xpos, xmat, scom, cdof, cdof_dot, cvel, cache[1], dqr, ddqr, theta[0], s, tau_out[0],
                     grad_out, True)
        for j in range(1, theta.shape[0]):
            reg.products_torque(cache[0], xmat, cdof, cache[1], dqr, ddqr, theta[j], tau_out[j])


def parameters(model: Any) -> np.ndarray:
    """The model's own physical parameters in the regressor's column order (P,): 10 per link (m, m c, inertia
    about the body origin, body frame), then armature and damping per joint (laws/regressor.py). A compiled law
    gets a read-only view of the vector computed when the model was built."""
    return reg.parameters(model.model)


def _is_handle(model: Any) -> bool:
    return isinstance(model, nbt.BaseNamedTuple)


@overload(gravity, jit_options={"cache": True})
def _gravity(model, q, out):  # type: ignore[no-untyped-def]
    if _is_handle(model):
        def impl(model, q, out):  # type: ignore[no-untyped-def]
            mb.gravity(model.addrs, model.mp, model.dp, model.fn, q, out)
        return impl
    return None


@overload(inverse_dynamics, jit_options={"cache": True})
def _inverse_dynamics(model, q, dq, ddq, out):  # type: ignore[no-untyped-def]
    if _is_handle(model):
        def impl(model, q, dq, ddq, out):  # type: ignore[no-untyped-def]
            mb.inverse_dynamics(model.addrs, model.mp, model.dp, model.fn, q, dq, ddq, out)
        return impl
    return None


@overload(bias, jit_options={"cache": True})
def _bias(model, q, dq, out):  # type: ignore[no-untyped-def]
    if _is_handle(model):
        def impl(model, q, dq, out):  # type: ignore[no-untyped-def]
            n = q.shape[0]
            zero = carray(mjc.float_ptr(model.addrs[A_VEC]), n)
            for i in range(n):
                zero[i] = 0.0
            mb.inverse_dynamics(model.addrs, model.mp, model.dp, model.fn, q, dq, zero, out)
        return impl
    return None


@overload(passive, jit_options={"cache": True})
def _passive(model, q, dq, out):  # type: ignore[no-untyped-def]
    if _is_handle(model):
        def impl(model, q, dq, out):  # type: ignore[no-untyped-def]
            n = q.shape[0]
            for i in range(n):
                out[i] = 0.0
            if model.addrs[mb.I_PASSIVE] != 0:
                qpos = carray(mjc.float_ptr(model.addrs[mb.I_QPOS]), n)
                qvel = carray(mjc.float_ptr(model.addrs[mb.I_QVEL]), n)
                for i in range(n):
                    qpos[i] = q[i]
                    qvel[i] = dq[i]
                mjc.call_md(model.fn[mjc.MJ_KINEMATICS], model.mp, model.dp)
                mjc.call_md(model.fn[mjc.MJ_COMPOS], model.mp, model.dp)
                mb._subtract_passive(model.addrs, model.mp, model.dp, model.fn, n, out)
        return impl
    return None


@overload(mass_matrix, jit_options={"cache": True})
def _mass_matrix(model, q, out):  # type: ignore[no-untyped-def]
    if _is_handle(model):
        def impl(model, q, out):  # type: ignore[no-untyped-def]
            n = q.shape[0]
            qpos = carray(mjc.float_ptr(model.addrs[mb.I_QPOS]), n)
            vec = carray(mjc.float_ptr(model.addrs[A_VEC]), n)
            res = carray(mjc.float_ptr(model.addrs[A_RES]), n)
            for i in range(n):
                qpos[i] = q[i]
            mjc.call_md(model.fn[mjc.MJ_FWDPOSITION], model.mp, model.dp)
            for j in range(n):
                for i in range(n):
                    vec[i] = 0.0
                vec[j] = 1.0
                mjc.call_md_p_p(model.fn[mjc.MJ_MULM], model.mp, model.dp, model.addrs[A_RES], model.addrs[A_VEC])
                for i in range(n):
                    out[i, j] = res[i]
        return impl
    return None


@overload(regressor, jit_options={"cache": True})
def _regressor(model, q, dq, dqr, ddqr, out):  # type: ignore[no-untyped-def]
    if _is_handle(model):
        def impl(model, q, dq, dqr, ddqr, out):  # type: ignore[no-untyped-def]
            n = q.shape[0]
            qpos = carray(mjc.float_ptr(model.addrs[mb.I_QPOS]), n)
            qvel = carray(mjc.float_ptr(model.addrs[mb.I_QVEL]), n)
            for i in range(n):
                qpos[i] = q[i]
                qvel[i] = dq[i]
            mjc.call_md(model.fn[mjc.MJ_KINEMATICS], model.mp, model.dp)
            mjc.call_md(model.fn[mjc.MJ_COMPOS], model.mp, model.dp)
            mjc.call_md(model.fn[mjc.MJ_COMVEL], model.mp, model.dp)
            regressor_at_kinematics(model, dqr, ddqr, out)
        return impl
    return None


@njit(cache=True)
def regressor_at_kinematics(model, dqr, ddqr, out):  # type: ignore[no-untyped-def]
    """The regressor's own work, on the controller's mjData after mj_kinematics, mj_comPos and mj_comVel at (q, dq)
    (what kit.regressor runs after those; benchmarks/bench_regressor.py times it beside mj_rne's own work)."""
    n = out.shape[0]
    s = carray(mjc.float_ptr(model.addrs[A_REG_S]), reg.structure_size(n))
    nbody = int(s[5])
    reg.compute(s, carray(mjc.float_ptr(model.addrs[A_XPOS]), 3 * nbody),
                carray(mjc.float_ptr(model.addrs[A_XMAT]), 9 * nbody),
                carray(mjc.float_ptr(model.addrs[A_SUBTREE_COM]), 3 * nbody),
                carray(mjc.float_ptr(model.addrs[A_CDOF]), 6 * n),
                carray(mjc.float_ptr(model.addrs[A_CDOF_DOT]), 6 * n),
                carray(mjc.float_ptr(model.addrs[A_CVEL]), 6 * nbody),
                carray(mjc.float_ptr(model.addrs[A_REG_WORK]), reg.work_size(n)), dqr, ddqr, out)


@overload(regressor_products, jit_options={"cache": True})
def _regressor_products(model, q, dq, dqr, ddqr, theta, s, tau_out, grad_out):  # type: ignore[no-untyped-def]
    if not _is_handle(model):
        return None
    if theta.ndim == 1:
        def impl(model, q, dq, dqr, ddqr, theta, s, tau_out, grad_out):  # type: ignore[no-untyped-def]
            _com_kinematics(model, q, dq)
            regressor_products_at_kinematics(model, dqr, ddqr, theta, s, tau_out, grad_out)
        return impl

    def impl2(model, q, dq, dqr, ddqr, theta, s, tau_out, grad_out):  # type: ignore[no-untyped-def]
        _com_kinematics(model, q, dq)
        _products(model, dqr, ddqr, theta[0], s, tau_out[0], grad_out, True)
        for j in range(1, theta.shape[0]):
            _products_torque(model, dqr, ddqr, theta[j], tau_out[j])
    return impl2


@njit(cache=True, inline="always")
def _com_kinematics(model, q, dq):  # type: ignore[no-untyped-def]
    """The controller's mjData at (q, dq): mj_kinematics, mj_comPos, mj_comVel (what the regressor reads)."""
    n = q.shape[0]
    qpos = carray(mjc.float_ptr(model.addrs[mb.I_QPOS]), n)
    qvel = carray(mjc.float_ptr(model.addrs[mb.I_QVEL]), n)
    for i in range(n):
        qpos[i] = q[i]
        qvel[i] = dq[i]
    mjc.call_md(model.fn[mjc.MJ_KINEMATICS], model.mp, model.dp)
    mjc.call_md(model.fn[mjc.MJ_COMPOS], model.mp, model.dp)
    mjc.call_md(model.fn[mjc.MJ_COMVEL], model.mp, model.dp)


@njit(cache=True, inline="always")
def _products(model, dqr, ddqr, theta, s, tau, grad, keep):  # type: ignore[no-untyped-def]
    n = dqr.shape[0]
    st = carray(mjc.float_ptr(model.addrs[A_REG_S]), reg.structure_size(n))
    nbody = int(st[5])
    reg.products(st, carray(mjc.float_ptr(model.addrs[A_XPOS]), 3 * nbody),
                 carray(mjc.float_ptr(model.addrs[A_XMAT]), 9 * nbody),
                 carray(mjc.float_ptr(model.addrs[A_SUBTREE_COM]), 3 * nbody),
                 carray(mjc.float_ptr(model.addrs[A_CDOF]), 6 * n),
                 carray(mjc.float_ptr(model.addrs[A_CDOF_DOT]), 6 * n),
                 carray(mjc.float_ptr(model.addrs[A_CVEL]), 6 * nbody),
                 carray(mjc.float_ptr(model.addrs[A_REG_WORK]), reg.work_size(n)), dqr, ddqr, theta, s, tau, grad,
                 keep)


@njit(cache=True, inline="always")
def _products_torque(model, dqr, ddqr, theta, tau):  # type: ignore[no-untyped-def]
    n = dqr.shape[0]
    st = carray(mjc.float_ptr(model.addrs[A_REG_S]), reg.structure_size(n))
    nbody = int(st[5])
    reg.products_torque(st, carray(mjc.float_ptr(model.addrs[A_XMAT]), 9 * nbody),
                        carray(mjc.float_ptr(model.addrs[A_CDOF]), 6 * n),
                        carray(mjc.float_ptr(model.addrs[A_REG_WORK]), reg.work_size(n)), dqr, ddqr, theta, tau)


@njit(cache=True)
def regressor_products_at_kinematics(model, dqr, ddqr, theta, s, tau, grad):  # type: ignore[no-untyped-def]
    """kit.regressor_products' own work (theta (P,)), on the controller's mjData after mj_kinematics, mj_comPos and
    mj_comVel at (q, dq) (benchmarks/bench_regressor.py times it beside mj_rne's own work)."""
    _products(model, dqr, ddqr, theta, s, tau, grad, False)


@overload(parameters, jit_options={"cache": True})
def _parameters(model):  # type: ignore[no-untyped-def]
    if _is_handle(model):
        def impl(model):  # type: ignore[no-untyped-def]
            s = carray(mjc.float_ptr(model.addrs[A_REG_S]), reg.HEADER)
            return carray(mjc.float_ptr(model.addrs[A_REG_THETA]), reg.N_LINK * int(s[1]) + 2 * int(s[0]))
        return impl
    return None
