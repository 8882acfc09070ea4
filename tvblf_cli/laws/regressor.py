"""The arm's inverse dynamics as a regressor, linear in the physical parameters: Y(q, dq, dqr, ddqr) theta.

An adaptive law of the Slotine-Li family needs the torque of its model as a product Y theta, with theta the arm's
physical parameters and Y known from the state, in the form

    Y(q, dq, dqr, ddqr) theta = M(q) ddqr + C(q, dq) dqr + G(q) + D dqr

with a C for which dM/dt - 2C is skew-symmetric (the property the law's Lyapunov proof uses). This module computes Y
for any arm tvblf reads (hinge and slide joints in a kinematic tree), from the controller's MuJoCo model, by the
recursive Newton-Euler algorithm in Plucker coordinates (Featherstone's spatial vectors, world frame, world origin)
in the two-velocity form of Niemeyer & Slotine (1991):

    v_k  = v_p  + S_k dq_k               vr_k = vr_p + S_k dqr_k         (p: the dof's parent in MuJoCo's dof tree)
    ar_k = ar_p + S_k ddqr_k + v_k x (S_k dqr_k)                          ar_base = (0, -g): gravity as acceleration
    f_b  = I_b ar_b + v_b x* (I_b vr_b)                                   (the wrench body b needs)
    tau_k = S_k . sum of f_b over the bodies b that dof k moves

f_b is linear in body b's 10 inertial parameters, so each column of Y is the torque that one parameter's unit
wrench makes. With C = sum_b J_b^T (I_b dJ_b + v_b x* I_b J_b): dM/dt - 2C = sum_b (dJ_b^T I_b J_b - J_b^T I_b dJ_b)
- J_b^T ((v_b x*) I_b + I_b (v_b x)) J_b, and both terms are skew since v x* = -(v x)^T (checked numerically in
tests/laws/test_regressor.py). With dqr = dq it is the ordinary RNEA: Y(q, dq, dq, ddq) theta = inverse dynamics.

Parameters (the column order of Y, what :func:`parameters` returns):

- 10 per link, links in MuJoCo's body order (a link is a body with a joint; the bodies welded to it, e.g. a flange,
  are lumped into it): m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz, with c the centre of mass and I
  the rotational inertia about the body frame's origin, both in the body frame (MuJoCo's body frame: the body's
  pos/quat, not its inertial frame). The order of each block is Pinocchio's ``dynamicParameters``.
- then 1 per dof: the drive's armature (column: ddqr_k);
- then 1 per dof: the viscous joint damping (column: dqr_k) when the controller's model includes joint damping
  (kit.inverse_dynamics subtracting MuJoCo's passive force), else the column is there and its parameter is 0.

Cost: one mj_kinematics (for the frames and axes) and about 2 kflop of arithmetic on a 7-joint arm; measured against
the RNE stages kit.inverse_dynamics runs in benchmarks/bench_regressor.py (docs/canon.md).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit

N_LINK = 10
"""Inertial parameters per link."""
PARAMETER_NAMES = ("m", "mcx", "mcy", "mcz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz")
HEADER = 7
"""Structure array: n, number of links, gravity (3), nbody, njnt, then DOF_FIELDS per dof."""
DOF_FIELDS = 5
_PARENT, _JNT, _SLIDE, _LINK, _BODY = range(DOF_FIELDS)
WORK_PER_DOF = 24
"""Scratch per dof: S, v, vr, ar (6 each)."""
WORK_EXTRA = 6 * N_LINK
"""Scratch for one link's 10 unit wrenches."""

_HINGE, _SLIDE_TYPE = 3, 2  # mjtJoint values


def links(model: Any) -> list[int]:
    """The bodies that carry parameters: every body with a dof, in body order."""
    return [b for b in range(model.nbody) if model.body_dofnum[b] > 0]


def n_parameters(model: Any) -> int:
    return N_LINK * len(links(model)) + 2 * model.nv


def column_names(model: Any) -> list[str]:
    """'link1.m', ..., 'joint1.armature', ..., 'joint1.damping' (MuJoCo's body and joint names)."""
    import mujoco

    def name(kind: Any, i: int, fallback: str) -> str:
        return mujoco.mj_id2name(model, kind, i) or fallback

    out = [f"{name(mujoco.mjtObj.mjOBJ_BODY, b, f'body{b}')}.{p}" for b in links(model) for p in PARAMETER_NAMES]
    joints = [name(mujoco.mjtObj.mjOBJ_JOINT, int(model.dof_jntid[k]), f"dof{k}") for k in range(model.nv)]
    return out + [f"{j}.armature" for j in joints] + [f"{j}.damping" for j in joints]


def structure(model: Any) -> np.ndarray:
    """The model's tree as the float array the compiled regressor reads (built once per model)."""
    link_of = {b: i for i, b in enumerate(links(model))}
    n = model.nv
    s = np.zeros(HEADER + DOF_FIELDS * n)
    s[0], s[1] = n, len(link_of)
    s[2:5] = model.opt.gravity
    s[5], s[6] = model.nbody, model.njnt
    for k in range(n):
        b, j = int(model.dof_bodyid[k]), int(model.dof_jntid[k])
        if model.jnt_type[j] not in (_HINGE, _SLIDE_TYPE):
            raise ValueError(f"the regressor handles hinge and slide joints only; joint {j} has type "
                             f"{int(model.jnt_type[j])}")
        last = k == model.body_dofadr[b] + model.body_dofnum[b] - 1
        o = HEADER + DOF_FIELDS * k
        s[o + _PARENT] = model.dof_parentid[k]
        s[o + _JNT] = j
        s[o + _SLIDE] = 1.0 if model.jnt_type[j] == _SLIDE_TYPE else 0.0
        s[o + _LINK] = link_of[b] if last else -1.0
        s[o + _BODY] = b
    return s


def work_size(n: int) -> int:
    return WORK_PER_DOF * n + WORK_EXTRA


def handle_arrays(model: Any, data: Any) -> list[np.ndarray]:
    """The arrays compiled code reads the regressor from, in kit's A_REG_* slot order: the structure, the scratch,
    the parameter vector (NaN when :func:`parameters` refuses the model; the Python form then says why) and
    mjData's frames."""
    try:
        theta = parameters(model)
    except ValueError:
        theta = np.full(n_parameters(model), np.nan)
    return [structure(model), np.zeros(work_size(model.nv)), theta, data.xpos, data.xmat, data.xanchor, data.xaxis]


def includes_damping() -> bool:
    """Whether kit.inverse_dynamics includes the model's joint damping (the model-based laws subtract MuJoCo's
    passive force once the controller's model knows it: issue 29); the damping parameters follow it."""
    from tvblf_cli.laws import model_based as mb

    return hasattr(mb, "has_passive")


def parameters(model: Any) -> np.ndarray:
    """The model's own parameter vector, in the regressor's column order: Y(q, dq, dq, ddq) @ parameters(model)
    equals kit.inverse_dynamics(model, q, dq, ddq)."""
    import mujoco

    for name in ("jnt_stiffness", "dof_dampingpoly", "jnt_stiffnesspoly", "body_gravcomp"):
        if includes_damping() and hasattr(model, name) and np.any(getattr(model, name) != 0.0):
            raise ValueError(f"the model has {name}: its passive force is not linear in the regressor's parameters")
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    link_list = links(model)
    index = {b: i for i, b in enumerate(link_list)}
    theta = np.zeros(n_parameters(model))
    for c in range(1, model.nbody):
        b = int(model.body_weldid[c])
        if b not in index:
            continue  # welded to the world: no joint moves it
        R = data.xmat[b].reshape(3, 3)
        com = R.T @ (data.xipos[c] - data.xpos[b])
        Ri = R.T @ data.ximat[c].reshape(3, 3)
        m = float(model.body_mass[c])
        inertia = Ri @ np.diag(model.body_inertia[c]) @ Ri.T + m * (com @ com * np.eye(3) - np.outer(com, com))
        blk = theta[N_LINK * index[b]: N_LINK * (index[b] + 1)]
        blk[0] += m
        blk[1:4] += m * com
        blk[4:] += (inertia[0, 0], inertia[0, 1], inertia[1, 1], inertia[0, 2], inertia[1, 2], inertia[2, 2])
    L = N_LINK * len(link_list)
    theta[L: L + model.nv] = model.dof_armature
    if includes_damping():
        theta[L + model.nv:] = model.dof_damping
    return theta


@njit(cache=True, inline="always")
def _cross(a0, a1, a2, b0, b1, b2):  # type: ignore[no-untyped-def]
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True)
def compute(s, xpos, xmat, xanchor, xaxis, work, dq, dqr, ddqr, out):  # type: ignore[no-untyped-def]
    """out (n, P) = Y at the frames of the latest mj_kinematics (xpos, xmat, xanchor, xaxis: mjData's, flat views
    of (nbody, 3), (nbody, 9), (njnt, 3), (njnt, 3)). ``work`` has work_size(n) entries. No allocation."""
    n = int(s[0])
    L = int(s[1])
    P = N_LINK * L + 2 * n
    for i in range(n):
        for c in range(P):
            out[i, c] = 0.0
    # forward pass: S, v, vr, ar per dof, world Plucker coordinates at the world origin (omega first)
    for k in range(n):
        o = HEADER + DOF_FIELDS * k
        par = int(s[o + _PARENT])
        j = int(s[o + _JNT])
        w = WORK_PER_DOF * k
        a0, a1, a2 = xaxis[3 * j], xaxis[3 * j + 1], xaxis[3 * j + 2]
        if s[o + _SLIDE] > 0.5:
            work[w], work[w + 1], work[w + 2] = 0.0, 0.0, 0.0
            work[w + 3], work[w + 4], work[w + 5] = a0, a1, a2
        else:
            p0, p1, p2 = xanchor[3 * j], xanchor[3 * j + 1], xanchor[3 * j + 2]
            c0, c1, c2 = _cross(p0, p1, p2, a0, a1, a2)  # velocity of the point at the origin: p x a
            work[w], work[w + 1], work[w + 2] = a0, a1, a2
            work[w + 3], work[w + 4], work[w + 5] = c0, c1, c2
        for r in range(6):
            sk = work[w + r]
            if par >= 0:
                wp = WORK_PER_DOF * par
                work[w + 6 + r] = work[wp + 6 + r] + sk * dq[k]
                work[w + 12 + r] = work[wp + 12 + r] + sk * dqr[k]
                work[w + 18 + r] = work[wp + 18 + r] + sk * ddqr[k]
            else:
                work[w + 6 + r] = sk * dq[k]
                work[w + 12 + r] = sk * dqr[k]
                base = -s[2 + r - 3] if r >= 3 else 0.0  # ar_base = (0, -g)
                work[w + 18 + r] = base + sk * ddqr[k]
        # + v_k x (S_k dqr_k): motion cross product (w x m_w, w x m_v + v x m_w)
        vw0, vw1, vw2 = work[w + 6], work[w + 7], work[w + 8]
        vv0, vv1, vv2 = work[w + 9], work[w + 10], work[w + 11]
        m0, m1, m2 = work[w] * dqr[k], work[w + 1] * dqr[k], work[w + 2] * dqr[k]
        n0, n1, n2 = work[w + 3] * dqr[k], work[w + 4] * dqr[k], work[w + 5] * dqr[k]
        x0, x1, x2 = _cross(vw0, vw1, vw2, m0, m1, m2)
        y0, y1, y2 = _cross(vw0, vw1, vw2, n0, n1, n2)
        z0, z1, z2 = _cross(vv0, vv1, vv2, m0, m1, m2)
        work[w + 18] += x0
        work[w + 19] += x1
        work[w + 20] += x2
        work[w + 21] += y0 + z0
        work[w + 22] += y1 + z1
        work[w + 23] += y2 + z2
    F = WORK_PER_DOF * n  # the link's 10 unit wrenches, world frame at the origin: F + 6 c + (n0..2, f0..2)
    for k in range(n):
        o = HEADER + DOF_FIELDS * k
        lk = int(s[o + _LINK])
        if lk < 0:
            continue
        b = int(s[o + _BODY])
        w = WORK_PER_DOF * k
        p0, p1, p2 = xpos[3 * b], xpos[3 * b + 1], xpos[3 * b + 2]
        R = xmat[9 * b: 9 * b + 9]  # body -> world, row major
        # v, vr, ar in the body frame at the body origin: omega_b = R^T omega, lin_b = R^T (lin + omega x p)
        ow0, ow1, ow2, ol0, ol1, ol2 = _to_body(R, p0, p1, p2, work, w + 6)
        rw0, rw1, rw2, rl0, rl1, rl2 = _to_body(R, p0, p1, p2, work, w + 12)
        aw0, aw1, aw2, al0, al1, al2 = _to_body(R, p0, p1, p2, work, w + 18)
        # mass: n = vl x vrl, f = al + w x vrl
        t0, t1, t2 = _cross(ol0, ol1, ol2, rl0, rl1, rl2)
        u0, u1, u2 = _cross(ow0, ow1, ow2, rl0, rl1, rl2)
        _store(R, p0, p1, p2, work, F, t0, t1, t2, al0 + u0, al1 + u1, al2 + u2)
        # first moment h = e_c: n = h x al + w x (h x vrl) + vl x (wr x h), f = alpha x h + w x (wr x h)
        for c in range(3):
            h0 = 1.0 if c == 0 else 0.0
            h1 = 1.0 if c == 1 else 0.0
            h2 = 1.0 if c == 2 else 0.0
            q0, q1, q2 = _cross(h0, h1, h2, al0, al1, al2)
            r0, r1, r2 = _cross(h0, h1, h2, rl0, rl1, rl2)
            r0, r1, r2 = _cross(ow0, ow1, ow2, r0, r1, r2)
            g0, g1, g2 = _cross(rw0, rw1, rw2, h0, h1, h2)
            e0, e1, e2 = _cross(ol0, ol1, ol2, g0, g1, g2)
            f0, f1, f2 = _cross(aw0, aw1, aw2, h0, h1, h2)
            d0, d1, d2 = _cross(ow0, ow1, ow2, g0, g1, g2)
            _store(R, p0, p1, p2, work, F + 6 * (1 + c), q0 + r0 + e0, q1 + r1 + e1, q2 + r2 + e2,
                   f0 + d0, f1 + d1, f2 + d2)
        # rotational inertia about the origin, entry E (symmetric unit): n = E alpha + w x (E wr), f = 0
        for c in range(6):
            # (row, col) of the entry in the order xx, xy, yy, xz, yz, zz
            i0 = 0 if c < 2 else (1 if c == 2 else (0 if c == 3 else (1 if c == 4 else 2)))
            i1 = 0 if c == 0 else (1 if c < 3 else 2)
            ea0, ea1, ea2, er0, er1, er2 = _unit_inertia(i0, i1, aw0, aw1, aw2, rw0, rw1, rw2)
            c0, c1, c2 = _cross(ow0, ow1, ow2, er0, er1, er2)
            _store(R, p0, p1, p2, work, F + 6 * (4 + c), ea0 + c0, ea1 + c1, ea2 + c2, 0.0, 0.0, 0.0)
        # tau_i for dof k and its ancestors: S_i . wrench
        col = N_LINK * lk
        i = k
        while i >= 0:
            wi = WORK_PER_DOF * i
            for c in range(N_LINK):
                fc = F + 6 * c
                acc = 0.0
                for r in range(6):
                    acc += work[wi + r] * work[fc + r]
                out[i, col + c] = acc
            i = int(s[HEADER + DOF_FIELDS * i + _PARENT])
    for k in range(n):
        out[k, N_LINK * L + k] = ddqr[k]
        out[k, N_LINK * L + n + k] = dqr[k]


@njit(cache=True, inline="always")
def _to_body(R, p0, p1, p2, work, at):  # type: ignore[no-untyped-def]
    w0, w1, w2 = work[at], work[at + 1], work[at + 2]
    c0, c1, c2 = _cross(w0, w1, w2, p0, p1, p2)
    l0, l1, l2 = work[at + 3] + c0, work[at + 4] + c1, work[at + 5] + c2
    return (R[0] * w0 + R[3] * w1 + R[6] * w2, R[1] * w0 + R[4] * w1 + R[7] * w2, R[2] * w0 + R[5] * w1 + R[8] * w2,
            R[0] * l0 + R[3] * l1 + R[6] * l2, R[1] * l0 + R[4] * l1 + R[7] * l2, R[2] * l0 + R[5] * l1 + R[8] * l2)


@njit(cache=True, inline="always")
def _store(R, p0, p1, p2, work, at, n0, n1, n2, f0, f1, f2):  # type: ignore[no-untyped-def]
    """A body-frame wrench (moment about the body origin, force) into world coordinates at the world origin."""
    fw0 = R[0] * f0 + R[1] * f1 + R[2] * f2
    fw1 = R[3] * f0 + R[4] * f1 + R[5] * f2
    fw2 = R[6] * f0 + R[7] * f1 + R[8] * f2
    c0, c1, c2 = _cross(p0, p1, p2, fw0, fw1, fw2)
    work[at] = R[0] * n0 + R[1] * n1 + R[2] * n2 + c0
    work[at + 1] = R[3] * n0 + R[4] * n1 + R[5] * n2 + c1
    work[at + 2] = R[6] * n0 + R[7] * n1 + R[8] * n2 + c2
    work[at + 3] = fw0
    work[at + 4] = fw1
    work[at + 5] = fw2


@njit(cache=True, inline="always")
def _unit_inertia(i0, i1, a0, a1, a2, r0, r1, r2):  # type: ignore[no-untyped-def]
    """E a and E r for the symmetric unit matrix E with ones at (i0, i1) and (i1, i0)."""
    ea0 = ea1 = ea2 = er0 = er1 = er2 = 0.0
    av = (a0, a1, a2)
    rv = (r0, r1, r2)
    # row i0 gets column i1's entry and row i1 gets column i0's (once on the diagonal)
    if i0 == 0:
        ea0 += av[i1]
        er0 += rv[i1]
    elif i0 == 1:
        ea1 += av[i1]
        er1 += rv[i1]
    else:
        ea2 += av[i1]
        er2 += rv[i1]
    if i1 != i0:
        if i1 == 0:
            ea0 += av[i0]
            er0 += rv[i0]
        elif i1 == 1:
            ea1 += av[i0]
            er1 += rv[i0]
        else:
            ea2 += av[i0]
            er2 += rv[i0]
    return ea0, ea1, ea2, er0, er1, er2
