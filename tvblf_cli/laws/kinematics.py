"""The flange's kinematics for task-space laws: forward kinematics, the 6 x n Jacobian, J-dot and J-dot q-dot.

Functions of the ``model`` argument a law receives (re-exported by :mod:`tvblf_cli.laws.kit`), in plain Python and
compiled, each writing into arrays the caller owns::

    from tvblf_cli.laws import kit

    def control(q, dq, qd, dqd, params, model, tau):
        kit.flange_pose(model, q, params.x, params.R)          # x (3,) m, R (3, 3): world frame
        kit.flange_jacobian(model, q, params.J)                # J (6, n): [linear; angular] velocity of the flange
        ...

The flange is the arm's ``flange`` site (the file's, else the one tvblf adds at the origin of the last link: see
:mod:`tvblf_cli.robots.arm`). Velocities are those of the flange point expressed in the world frame (Pinocchio's
``LOCAL_WORLD_ALIGNED``): ``[v; w] = J(q) dq`` and the flange's classical acceleration is
``[a; dw] = J(q) ddq + Jdot(q, dq) dq``. The compiled form calls the MuJoCo functions the Python form calls
(mj_kinematics, mj_comPos, mj_comVel, mj_jacSite, mj_jacDot) through their C addresses
(:mod:`tvblf_cli.engine.mjc`), on scratch memory whose addresses :func:`addresses` packs into the model handle, so
nothing is allocated per call. tests/laws/test_kinematics.py checks both against Pinocchio.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import carray, njit
from numba.core import types as nbt
from numba.extending import overload

from tvblf_cli.engine import mjc
from tvblf_cli.laws import model_based as mb

FLANGE_SITE = "flange"
"""The site the plant and the controller's model carry at the tool point (tvblf_cli.robots.arm.FLANGE_SITE)."""

# Slots of the model handle's address table (laws/door.build_model): model_based's I_* slots, kit's two scratch
# vectors (kit.A_VEC, kit.A_RES), then this module's block. kit asserts the layout.
BASE = mb.N_MODEL_IPARAMS + 2
K_SITE, K_BODY, K_XPOS, K_XMAT, K_JAC, K_JDOT = range(BASE, BASE + 6)
N_SLOTS = 6


def site_id(model: Any) -> int:
    """The flange site's id in a MuJoCo model (every model tvblf builds has one)."""
    import mujoco

    sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, FLANGE_SITE)
    if sid < 0:
        raise ValueError(f"the model has no site {FLANGE_SITE!r}")
    return int(sid)


def addresses(model: Any, data: Any) -> tuple[list[int], list[np.ndarray]]:
    """This module's block of the handle's address table (K_* order) and the scratch arrays it points into (the
    caller keeps them alive with the handle)."""
    sid = site_id(model)
    n = model.nv
    jac = np.zeros((6, n))
    jdot = np.zeros((6, n))
    xpos = mjc.array_address(data.site_xpos) + 3 * 8 * sid
    xmat = mjc.array_address(data.site_xmat) + 9 * 8 * sid
    return [sid, int(model.site_bodyid[sid]), xpos, xmat, int(jac.ctypes.data), int(jdot.ctypes.data)], [jac, jdot]


# ----------------------------------------------------------------------------------------------------------------
# Plain Python (MuJoCo's Python bindings on the PyModel's MjModel/MjData)


def _site(m: Any) -> int:
    sid = getattr(m, "_flange_site", None)
    if sid is None:
        sid = site_id(m.model)
        m._flange_site = sid
    return int(sid)


def _positions(m: Any, q: np.ndarray) -> None:
    import mujoco

    m.data.qpos[:] = q
    mujoco.mj_kinematics(m.model, m.data)
    mujoco.mj_comPos(m.model, m.data)


def flange_pose(model: Any, q: np.ndarray, pos: np.ndarray, rot: np.ndarray) -> None:
    """pos (3,) = the flange's position (m) and rot (3, 3) = its orientation (flange axes as columns), world
    frame, at q."""
    sid = _site(model)
    _positions(model, q)
    pos[:] = model.data.site_xpos[sid]
    rot[:] = model.data.site_xmat[sid].reshape(3, 3)


def flange_jacobian(model: Any, q: np.ndarray, out: np.ndarray) -> None:
    """out (6, n) = J(q): rows 0-2 the flange point's linear velocity, rows 3-5 its angular velocity, per unit
    joint velocity (world frame)."""
    import mujoco

    sid = _site(model)
    _positions(model, q)
    jac = np.zeros((6, model.n))  # the bindings need C-contiguous (3, nv) blocks; a caller's out may be a view
    mujoco.mj_jacSite(model.model, model.data, jac[:3], jac[3:], sid)
    out[:] = jac


def flange_jacobian_dot(model: Any, q: np.ndarray, dq: np.ndarray, out: np.ndarray) -> None:
    """out (6, n) = dJ/dt at (q, dq)."""
    import mujoco

    sid = _site(model)
    model.data.qvel[:] = dq
    _positions(model, q)
    mujoco.mj_comVel(model.model, model.data)  # mj_jacDot reads the bodies' velocities (cvel, cdof_dot)
    jdot = np.zeros((6, model.n))
    mujoco.mj_jacDot(model.model, model.data, jdot[:3], jdot[3:], model.data.site_xpos[sid],
                     int(model.model.site_bodyid[sid]))
    out[:] = jdot


def flange_jdot_qdot(model: Any, q: np.ndarray, dq: np.ndarray, out: np.ndarray) -> None:
    """out (6,) = Jdot(q, dq) dq: the flange's classical acceleration [a; dw] at zero joint acceleration."""
    jdot = np.zeros((6, model.n))
    flange_jacobian_dot(model, q, dq, jdot)
    out[:] = jdot @ np.asarray(dq, dtype=np.float64)


# ----------------------------------------------------------------------------------------------------------------
# Compiled (numba substitutes these inside a compiled law; ``model`` is then the handle named tuple)


def _is_handle(model: Any) -> bool:
    return isinstance(model, nbt.BaseNamedTuple)


@overload(flange_pose, jit_options={"cache": True})
def _flange_pose(model, q, pos, rot):  # type: ignore[no-untyped-def]
    if _is_handle(model):
        def impl(model, q, pos, rot):  # type: ignore[no-untyped-def]
            n = q.shape[0]
            a = model.addrs
            qpos = carray(mjc.float_ptr(a[mb.I_QPOS]), n)
            for i in range(n):
                qpos[i] = q[i]
            mjc.call_md(model.fn[mjc.MJ_KINEMATICS], model.mp, model.dp)
            xpos = carray(mjc.float_ptr(a[K_XPOS]), 3)
            xmat = carray(mjc.float_ptr(a[K_XMAT]), 9)
            for i in range(3):
                pos[i] = xpos[i]
                for j in range(3):
                    rot[i, j] = xmat[3 * i + j]
        return impl
    return None


@njit(cache=True, inline="always")
def _copy_6xn(addr, n, out):  # type: ignore[no-untyped-def]
    """out (6, n) = the row-major 6 x n float64 block at ``addr`` (the handle's Jacobian or J-dot scratch). Inlined
    at numba's IR level: the compiled kinematics are the same loops as when each overload wrote them out."""
    src = carray(mjc.float_ptr(addr), (6, n))
    for i in range(6):
        for j in range(n):
            out[i, j] = src[i, j]


@overload(flange_jacobian, jit_options={"cache": True})
def _flange_jacobian(model, q, out):  # type: ignore[no-untyped-def]
    if _is_handle(model):
        def impl(model, q, out):  # type: ignore[no-untyped-def]
            n = q.shape[0]
            a = model.addrs
            qpos = carray(mjc.float_ptr(a[mb.I_QPOS]), n)
            for i in range(n):
                qpos[i] = q[i]
            mjc.call_md(model.fn[mjc.MJ_KINEMATICS], model.mp, model.dp)
            mjc.call_md(model.fn[mjc.MJ_COMPOS], model.mp, model.dp)  # mj_jac reads subtree_com, cdof
            jac = a[K_JAC]
            mjc.call_md_p_p_i(model.fn[mjc.MJ_JACSITE], model.mp, model.dp, jac, jac + 3 * n * 8,
                              a[K_SITE])
            _copy_6xn(jac, n, out)
        return impl
    return None


@overload(flange_jacobian_dot, jit_options={"cache": True})
def _flange_jacobian_dot(model, q, dq, out):  # type: ignore[no-untyped-def]
    if _is_handle(model):
        def impl(model, q, dq, out):  # type: ignore[no-untyped-def]
            n = q.shape[0]
            _jdot_into_scratch(model, q, dq)
            _copy_6xn(model.addrs[K_JDOT], n, out)
        return impl
    return None


@overload(flange_jdot_qdot, jit_options={"cache": True})
def _flange_jdot_qdot(model, q, dq, out):  # type: ignore[no-untyped-def]
    if _is_handle(model):
        def impl(model, q, dq, out):  # type: ignore[no-untyped-def]
            n = q.shape[0]
            _jdot_into_scratch(model, q, dq)
            src = carray(mjc.float_ptr(model.addrs[K_JDOT]), (6, n))
            for i in range(6):
                acc = 0.0
                for j in range(n):
                    acc += src[i, j] * dq[j]
                out[i] = acc
        return impl
    return None


def _jdot_into_scratch(model, q, dq):  # type: ignore[no-untyped-def]
    raise NotImplementedError  # pragma: no cover (compiled use only: the overload below)


@overload(_jdot_into_scratch, jit_options={"cache": True})
def _jdot_into_scratch_impl(model, q, dq):  # type: ignore[no-untyped-def]
    def impl(model, q, dq):  # type: ignore[no-untyped-def]
        n = q.shape[0]
        a = model.addrs
        qpos = carray(mjc.float_ptr(a[mb.I_QPOS]), n)
        qvel = carray(mjc.float_ptr(a[mb.I_QVEL]), n)
        for i in range(n):
            qpos[i] = q[i]
            qvel[i] = dq[i]
        mjc.call_md(model.fn[mjc.MJ_KINEMATICS], model.mp, model.dp)
        mjc.call_md(model.fn[mjc.MJ_COMPOS], model.mp, model.dp)
        mjc.call_md(model.fn[mjc.MJ_COMVEL], model.mp, model.dp)  # mj_jacDot reads cvel and cdof_dot
        jdot = a[K_JDOT]
        mjc.call_md_p_p_p_i(model.fn[mjc.MJ_JACDOT], model.mp, model.dp, jdot, jdot + 3 * n * 8, a[K_XPOS],
                            a[K_BODY])
    return impl
