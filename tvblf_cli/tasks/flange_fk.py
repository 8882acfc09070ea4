"""The flange's pose by forward kinematics on MuJoCo, for many joint configurations at once (compiled).

Used after a run for the log's ``task/`` group (tvblf_cli.sim.task_log) and before it, to check a Cartesian path's
joint reference at every control instant (tvblf_cli.tasks.ik): in the task's room so that both can reach it without
an import running upward. MuJoCo's mj_kinematics is reached through :mod:`tvblf_cli.engine.mjc` (~1 us a pose).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import carray, njit

from tvblf_cli.engine import mjc

FLANGE_SITE = "flange"
"""The site every model tvblf builds carries at the flange (tvblf_cli.robots.arm)."""


@njit(cache=True)
def _mat_to_quat(m, out):  # type: ignore[no-untyped-def]
    """Row-major 3x3 rotation (9,) -> unit quaternion [w, x, y, z], w >= 0 (Shepperd's method: stable for any
    rotation)."""
    tr = m[0] + m[4] + m[8]
    if tr > 0.0:
        s = np.sqrt(tr + 1.0) * 2.0
        w, x, y, z = 0.25 * s, (m[7] - m[5]) / s, (m[2] - m[6]) / s, (m[3] - m[1]) / s
    elif m[0] > m[4] and m[0] > m[8]:
        s = np.sqrt(1.0 + m[0] - m[4] - m[8]) * 2.0
        w, x, y, z = (m[7] - m[5]) / s, 0.25 * s, (m[1] + m[3]) / s, (m[2] + m[6]) / s
    elif m[4] > m[8]:
        s = np.sqrt(1.0 + m[4] - m[0] - m[8]) * 2.0
        w, x, y, z = (m[2] - m[6]) / s, (m[1] + m[3]) / s, 0.25 * s, (m[5] + m[7]) / s
    else:
        s = np.sqrt(1.0 + m[8] - m[0] - m[4]) * 2.0
        w, x, y, z = (m[3] - m[1]) / s, (m[2] + m[6]) / s, (m[5] + m[7]) / s, 0.25 * s
    sign = 1.0 if w >= 0.0 else -1.0
    norm = np.sqrt(w * w + x * x + y * y + z * z)
    out[0] = sign * w / norm
    out[1] = sign * x / norm
    out[2] = sign * y / norm
    out[3] = sign * z / norm


@njit(cache=True, nogil=True)  # nogil: the log's task/ group runs the actual and desired rows on two threads
def flange_rows(fn, mp, dp, qpos_addr, xpos_addr, xmat_addr, Q, pos, quat):  # type: ignore[no-untyped-def]
    """pos[k] (3,), quat[k] (4,) = the flange's pose at joint positions Q[k] (the model's first n qpos)."""
    n = Q.shape[1]
    qpos = carray(mjc.float_ptr(qpos_addr), n)
    xpos = carray(mjc.float_ptr(xpos_addr), 3)
    xmat = carray(mjc.float_ptr(xmat_addr), 9)
    for k in range(Q.shape[0]):
        for i in range(n):
            qpos[i] = Q[k, i]
        mjc.call_md(fn[mjc.MJ_KINEMATICS], mp, dp)
        for i in range(3):
            pos[k, i] = xpos[i]
        _mat_to_quat(xmat, quat[k])


@njit(cache=True)
def _rows_to_quats(R, out):  # type: ignore[no-untyped-def]
    flat = np.empty(9)
    for k in range(R.shape[0]):
        for i in range(3):
            for j in range(3):
                flat[3 * i + j] = R[k, i, j]
        _mat_to_quat(flat, out[k])


def rotations_to_quats(R: np.ndarray) -> np.ndarray:
    """(K, 3, 3) rotation matrices -> (K, 4) unit quaternions [w, x, y, z], w >= 0 (as the task/ datasets)."""
    out = np.zeros((R.shape[0], 4))
    _rows_to_quats(np.ascontiguousarray(R, dtype=np.float64), out)
    return out


def quat_angle(qa: np.ndarray, qb: np.ndarray) -> np.ndarray:
    """Rotation angle (rad, in [0, pi]) between unit quaternions, row by row (either sign of either).

    From the chord, |qa - s qb| = 2 sin(angle / 4) with s the sign of their dot product: exact to rounding for
    small angles, where 2 arccos(|qa . qb|) loses half the digits (a floor of ~3e-8 rad)."""
    s = np.where(np.sum(qa * qb, axis=-1) < 0.0, -1.0, 1.0)[..., None]
    chord = np.linalg.norm(qa - s * qb, axis=-1)
    return 4.0 * np.arcsin(np.clip(0.5 * chord, 0.0, 1.0))


class FlangeKinematics:
    """Batch forward kinematics of the flange on a private MjData of a MuJoCo model."""

    def __init__(self, model: Any, n: int) -> None:
        import mujoco

        self.model = model
        self.data = mujoco.MjData(model)
        self.n = n
        sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, FLANGE_SITE)
        if sid < 0:
            raise ValueError(f"the model has no site {FLANGE_SITE!r}")
        self._addrs = (mjc.array_address(self.data.qpos), mjc.array_address(self.data.site_xpos) + 24 * sid,
                       mjc.array_address(self.data.site_xmat) + 72 * sid)

    def __call__(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        Q = np.ascontiguousarray(Q, dtype=np.float64)
        pos, quat = np.zeros((Q.shape[0], 3)), np.zeros((Q.shape[0], 4))
        flange_rows(mjc.function_table(), int(self.model._address), int(self.data._address), *self._addrs, Q, pos,
                    quat)
        return pos, quat
