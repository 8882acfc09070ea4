"""The arm's inverse dynamics as a regressor, linear in the physical parameters: Y(q, dq, dqr, ddqr) theta.

An adaptive law of the Slotine-Li family needs the torque of its model as a product Y theta, with theta the arm's
physical parameters and Y known from the state, in the form

    Y(q, dq, dqr, ddqr) theta = M(q) ddqr + C(q, dq) dqr + G(q) + D dqr

with a C for which dM/dt - 2C is skew-symmetric (the property the law's Lyapunov proof uses). This module computes Y
for any arm tvblf reads (hinge and slide joints in a kinematic tree), from the controller's MuJoCo model, by the
recursive Newton-Euler algorithm in Plucker coordinates (Featherstone's spatial vectors) in the two-velocity form of
Niemeyer & Slotine (1991), in MuJoCo's own com frame (world orientation, origin at the subtree centre of mass of the
body's root), so that the dof axes S_k = cdof, the body velocities v = cvel and v x S_k = cdof_dot are MuJoCo's
(mj_comPos, mj_comVel: the same kinematics mj_rne reads):

    vr_k = vr_p + S_k dqr_k                                               (p: the dof's parent in MuJoCo's dof tree)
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

How it is made cheap (measured against mj_rne's own work in benchmarks/bench_regressor.py; docs/canon.md): each
link's 10 unit wrenches are built once, at the body origin in world orientation, where a body-frame parameter enters
only through the body's three axes (xmat's columns): no per-column change of frame; the moment is then moved to the
com point, and row i of the link's block is one 6-term dot S_i . wrench (3 terms for the inertia columns, which
have no force), only for the dofs i that move the link; every other entry is written zero once, nothing is
allocated.

An adaptive law that needs only the products Y theta and Y^T s (Slotine-Li) need not form Y: :func:`products`
computes both in O(n) (kit.regressor_products), at about a third of the cost of the dense Y and its products.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit

N_LINK = 10
"""Inertial parameters per link."""
PARAMETER_NAMES = ("m", "mcx", "mcy", "mcz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz")
HEADER = 6
"""Structure array: n, number of links, gravity (3), nbody, then DOF_FIELDS per dof, then the n x n ancestor table."""
DOF_FIELDS = 4
_PARENT, _BODY, _LINK, _ROOT = range(DOF_FIELDS)
WORK_PER_DOF = 12
"""Scratch per dof: vr, ar (6 each, MuJoCo's com frame)."""
WORK_EXTRA = 6 * N_LINK
"""Scratch for one link: its 10 unit wrenches (6 per column: moment about the com point, force)."""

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
    """The model's tree as the float array the compiled regressor reads (built once per model): per dof its parent
    dof, body, link index (on a body's last dof, else -1) and the body's root (whose subtree centre of mass is the
    origin of MuJoCo's com frame), then anc[i, k] = 1 when dof i is dof k or one of its ancestors."""
    link_of = {b: i for i, b in enumerate(links(model))}
    n = model.nv
    s = np.zeros(HEADER + DOF_FIELDS * n + n * n)
    s[0], s[1] = n, len(link_of)
    s[2:5] = model.opt.gravity
    s[5] = model.nbody
    anc = s[HEADER + DOF_FIELDS * n:].reshape(n, n)
    for k in range(n):
        b, j = int(model.dof_bodyid[k]), int(model.dof_jntid[k])
        if model.jnt_type[j] not in (_HINGE, _SLIDE_TYPE):
            raise ValueError(f"the regressor handles hinge and slide joints only; joint {j} has type "
                             f"{int(model.jnt_type[j])}")
        last = k == model.body_dofadr[b] + model.body_dofnum[b] - 1
        o = HEADER + DOF_FIELDS * k
        s[o + _PARENT] = model.dof_parentid[k]
        s[o + _BODY] = b
        s[o + _LINK] = link_of[b] if last else -1.0
        s[o + _ROOT] = model.body_rootid[b]
        i = k
        while i >= 0:
            anc[i, k] = 1.0
            i = int(model.dof_parentid[i])
    return s


@njit(cache=True)
def structure_size(n: int) -> int:
    return HEADER + DOF_FIELDS * n + n * n


LANES = 8
"""Dofs per block of :func:`products`' scratch. A block holds BLOCK_FIELDS fields of LANES dofs, field by field
(structure of arrays: dof k's field t at _lane(k) + t LANES), so the per-link work vectorises across links."""
_THETA, _GRAD, _WRENCH = 36, 46, 56
"""Fields of a lane: vr, ar, sigma at the com frame's origin (0-17, 6 each), the body's v (18-23), the offset d of
the body origin from the com frame's origin (24-26), the body's axes (27-35), theta's 10 entries (36-45); out: the
link's 10 entries of Y^T s (46-55) and its wrench (56-61, then the subtree's)."""
BLOCK_FIELDS = 62
BLOCK_SIZE = BLOCK_FIELDS * LANES


@njit(cache=True)
def work_size(n: int) -> int:
    """Scratch of :func:`compute` and of the products (one array serves both: they never run at once)."""
    return max(WORK_PER_DOF * n + WORK_EXTRA, (n + LANES - 1) // LANES * BLOCK_SIZE)


def handle_arrays(model: Any, data: Any) -> list[np.ndarray]:
    """The arrays compiled code reads the regressor from, in kit's A_REG_* slot order: the structure, the scratch,
    the parameter vector (NaN when :func:`parameters` refuses the model; the Python form then says why) and
    mjData's frames and com-frame quantities (DATA_FIELDS)."""
    try:
        theta = parameters(model)
    except ValueError:
        theta = np.full(n_parameters(model), np.nan)
    return [structure(model), np.zeros(work_size(model.nv)), theta, *(getattr(data, f) for f in DATA_FIELDS)]


DATA_FIELDS = ("xpos", "xmat", "subtree_com", "cdof", "cdof_dot", "cvel")
"""mjData's arrays :func:`compute` reads, valid after mj_kinematics, mj_comPos and mj_comVel at (q, dq)."""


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
def compute(s, xpos, xmat, scom, cdof, cdofdot, cvel, work, dqr, ddqr, out):  # type: ignore[no-untyped-def]
    """out (n, P) = Y(q, dq, dqr, ddqr) from mjData's arrays after mj_kinematics, mj_comPos and mj_comVel at
    (q, dq) (DATA_FIELDS, flat: xpos (nbody, 3), xmat (nbody, 9), subtree_com (nbody, 3), cdof and cdof_dot (nv, 6),
    cvel (nbody, 6)). ``work`` has work_size(n) entries. No allocation; every entry of ``out`` is written once.

    Coordinates are MuJoCo's com frame (world orientation, origin at the subtree centre of mass of the body's root;
    motion vectors rotation first), so S_k = cdof_k, v = cvel and v x S_k = cdof_dot_k come from MuJoCo:
        vr_k = vr_p + S_k dqr_k,  ar_k = ar_p + S_k ddqr_k + (v x S_k) dqr_k,  ar_base = (0, -g).
    Each link's 10 unit wrenches are built at its body origin p in world orientation, where a body-frame parameter
    enters only through the body's axes r_x (the columns of xmat), then moved to the com point; the link's block of
    row i is S_i . wrench, for i the link's dofs and their ancestors (the other rows of the block are zero)."""
    n = int(s[0])
    L = int(s[1])
    A = HEADER + DOF_FIELDS * n
    for k in range(n):  # forward pass: vr, ar per dof
        par = int(s[HEADER + DOF_FIELDS * k + _PARENT])
        w = WORK_PER_DOF * k
        c = 6 * k
        r = dqr[k]
        a = ddqr[k]
        if par >= 0:
            wp = WORK_PER_DOF * par
            for t in range(6):
                work[w + t] = work[wp + t] + cdof[c + t] * r
                work[w + 6 + t] = work[wp + 6 + t] + cdof[c + t] * a + cdofdot[c + t] * r
        else:
            for t in range(6):
                work[w + t] = cdof[c + t] * r
                work[w + 6 + t] = cdof[c + t] * a + cdofdot[c + t] * r
            work[w + 9] -= s[2]
            work[w + 10] -= s[3]
            work[w + 11] -= s[4]
    F = WORK_PER_DOF * n  # the link's wrenches: row t (moment 0-2, force 3-5) of column c at F + 10 t + c
    for t in range(3, 6):
        for c in range(4, N_LINK):
            work[F + N_LINK * t + c] = 0.0  # the inertia columns have no force
    for k in range(n):
        o = HEADER + DOF_FIELDS * k
        lk = int(s[o + _LINK])
        if lk < 0:
            continue
        b = int(s[o + _BODY])
        rt = int(s[o + _ROOT])
        w = WORK_PER_DOF * k
        d0, d1, d2 = xpos[3 * b] - scom[3 * rt], xpos[3 * b + 1] - scom[3 * rt + 1], xpos[3 * b + 2] - scom[3 * rt + 2]
        # v, vr, ar at the body origin: the linear part moves by omega x d
        W0, W1, W2 = cvel[6 * b], cvel[6 * b + 1], cvel[6 * b + 2]
        R0, R1, R2 = work[w], work[w + 1], work[w + 2]
        B0, B1, B2 = work[w + 6], work[w + 7], work[w + 8]
        t0, t1, t2 = _cross(W0, W1, W2, d0, d1, d2)
        U0, U1, U2 = cvel[6 * b + 3] + t0, cvel[6 * b + 4] + t1, cvel[6 * b + 5] + t2
        t0, t1, t2 = _cross(R0, R1, R2, d0, d1, d2)
        V0, V1, V2 = work[w + 3] + t0, work[w + 4] + t1, work[w + 5] + t2
        t0, t1, t2 = _cross(B0, B1, B2, d0, d1, d2)
        C0, C1, C2 = work[w + 9] + t0, work[w + 10] + t1, work[w + 11] + t2
        # (W, U) = v, (R, V) = vr, (B, C) = ar. Mass: n = U x V, f = C + W x V
        n0, n1, n2 = _cross(U0, U1, U2, V0, V1, V2)
        t0, t1, t2 = _cross(W0, W1, W2, V0, V1, V2)
        _moment_at_com(work, F, d0, d1, d2, n0, n1, n2, C0 + t0, C1 + t1, C2 + t2)
        # first moment, h = r_e (body axis e): at the origin n = r x C - V (W.r) + R (U.r) + k1 r and
        # f = B x r - k2 r + R (W.r); about the com point n + d x f = r x (C + k2 d) + (k1 - d.B) r + B (d.r)
        # + R (U.r) + (d x R - V) (W.r)
        k2 = W0 * R0 + W1 * R1 + W2 * R2
        k1 = W0 * V0 + W1 * V1 + W2 * V2 - (U0 * R0 + U1 * R1 + U2 * R2) - (d0 * B0 + d1 * B1 + d2 * B2)
        G0, G1, G2 = C0 + k2 * d0, C1 + k2 * d1, C2 + k2 * d2
        t0, t1, t2 = _cross(d0, d1, d2, R0, R1, R2)
        E0, E1, E2 = t0 - V0, t1 - V1, t2 - V2
        m = 9 * b
        a00, a01, a02 = xmat[m], xmat[m + 3], xmat[m + 6]  # body axis x in world
        a10, a11, a12 = xmat[m + 1], xmat[m + 4], xmat[m + 7]
        a20, a21, a22 = xmat[m + 2], xmat[m + 5], xmat[m + 8]
        _h_column(work, F + 1, a00, a01, a02, W0, W1, W2, U0, U1, U2, R0, R1, R2, B0, B1, B2, G0, G1, G2,
                  E0, E1, E2, k1, k2, d0, d1, d2)
        _h_column(work, F + 2, a10, a11, a12, W0, W1, W2, U0, U1, U2, R0, R1, R2, B0, B1, B2, G0, G1, G2,
                  E0, E1, E2, k1, k2, d0, d1, d2)
        _h_column(work, F + 3, a20, a21, a22, W0, W1, W2, U0, U1, U2, R0, R1, R2, B0, B1, B2, G0, G1, G2,
                  E0, E1, E2, k1, k2, d0, d1, d2)
        # rotational inertia, unit entry (a, c) (world: r_a r_c' + r_c r_a'): n = I B + W x (I R), f = 0;
        # I B = r_a (r_c . B) + r_c (r_a . B), W x (I R) = g_a (r_c . R) + g_c (r_a . R), g_x = W x r_x
        p0, p1, p2 = a00 * B0 + a01 * B1 + a02 * B2, a10 * B0 + a11 * B1 + a12 * B2, a20 * B0 + a21 * B1 + a22 * B2
        q0, q1, q2 = a00 * R0 + a01 * R1 + a02 * R2, a10 * R0 + a11 * R1 + a12 * R2, a20 * R0 + a21 * R1 + a22 * R2
        g00, g01, g02 = _cross(W0, W1, W2, a00, a01, a02)
        g10, g11, g12 = _cross(W0, W1, W2, a10, a11, a12)
        g20, g21, g22 = _cross(W0, W1, W2, a20, a21, a22)
        f = F + 4  # moments only (the force rows of these columns stay zero: set at the start)
        work[f], work[f + N_LINK], work[f + 2 * N_LINK] = a00 * p0 + g00 * q0, a01 * p0 + g01 * q0, a02 * p0 + g02 * q0
        f += 1
        work[f] = a00 * p1 + g00 * q1 + a10 * p0 + g10 * q0
        work[f + N_LINK] = a01 * p1 + g01 * q1 + a11 * p0 + g11 * q0
        work[f + 2 * N_LINK] = a02 * p1 + g02 * q1 + a12 * p0 + g12 * q0
        f += 1
        work[f], work[f + N_LINK], work[f + 2 * N_LINK] = a10 * p1 + g10 * q1, a11 * p1 + g11 * q1, a12 * p1 + g12 * q1
        f += 1
        work[f] = a00 * p2 + g00 * q2 + a20 * p0 + g20 * q0
        work[f + N_LINK] = a01 * p2 + g01 * q2 + a21 * p0 + g21 * q0
        work[f + 2 * N_LINK] = a02 * p2 + g02 * q2 + a22 * p0 + g22 * q0
        f += 1
        work[f] = a10 * p2 + g10 * q2 + a20 * p1 + g20 * q1
        work[f + N_LINK] = a11 * p2 + g11 * q2 + a21 * p1 + g21 * q1
        work[f + 2 * N_LINK] = a12 * p2 + g12 * q2 + a22 * p1 + g22 * q1
        f += 1
        work[f], work[f + N_LINK], work[f + 2 * N_LINK] = a20 * p2 + g20 * q2, a21 * p2 + g21 * q2, a22 * p2 + g22 * q2
        # the block of link lk: row i = S_i . wrench for the dofs i that move it, zero elsewhere
        col = N_LINK * lk
        for i in range(n):
            if s[A + n * i + k] > 0.5:
                s0, s1, s2 = cdof[6 * i], cdof[6 * i + 1], cdof[6 * i + 2]
                s3, s4, s5 = cdof[6 * i + 3], cdof[6 * i + 4], cdof[6 * i + 5]
                o0 = _dot6(work, F + 0, s0, s1, s2, s3, s4, s5)
                o1 = _dot6(work, F + 1, s0, s1, s2, s3, s4, s5)
                o2 = _dot6(work, F + 2, s0, s1, s2, s3, s4, s5)
                o3 = _dot6(work, F + 3, s0, s1, s2, s3, s4, s5)
                o4 = s0 * work[F + 4] + s1 * work[F + 14] + s2 * work[F + 24]
                o5 = s0 * work[F + 5] + s1 * work[F + 15] + s2 * work[F + 25]
                o6 = s0 * work[F + 6] + s1 * work[F + 16] + s2 * work[F + 26]
                o7 = s0 * work[F + 7] + s1 * work[F + 17] + s2 * work[F + 27]
                o8 = s0 * work[F + 8] + s1 * work[F + 18] + s2 * work[F + 28]
                o9 = s0 * work[F + 9] + s1 * work[F + 19] + s2 * work[F + 29]
                out[i, col], out[i, col + 1], out[i, col + 2], out[i, col + 3], out[i, col + 4] = o0, o1, o2, o3, o4
                out[i, col + 5], out[i, col + 6], out[i, col + 7], out[i, col + 8], out[i, col + 9] = o5, o6, o7, o8, o9
            else:
                for j in range(N_LINK):
                    out[i, col + j] = 0.0
    base = N_LINK * L
    for i in range(n):  # armature (ddqr_i) and damping (dqr_i) columns
        for j in range(2 * n):
            out[i, base + j] = 0.0
        out[i, base + i] = ddqr[i]
        out[i, base + n + i] = dqr[i]


@njit(cache=True, inline="always")
def _moment_at_com(work, at, d0, d1, d2, n0, n1, n2, f0, f1, f2):  # type: ignore[no-untyped-def]
    """Store a wrench given at the body origin as the same wrench about the com point (origin + d -> com: n + d x f)."""
    c0, c1, c2 = _cross(d0, d1, d2, f0, f1, f2)
    work[at], work[at + N_LINK], work[at + 2 * N_LINK] = n0 + c0, n1 + c1, n2 + c2
    work[at + 3 * N_LINK], work[at + 4 * N_LINK], work[at + 5 * N_LINK] = f0, f1, f2


@njit(cache=True, inline="always")
def _h_column(work, at, x0, x1, x2, W0, W1, W2, U0, U1, U2, R0, R1, R2, B0, B1, B2,  # type: ignore[no-untyped-def]
              G0, G1, G2, E0, E1, E2, k1, k2, d0, d1, d2):
    """The unit wrench of the first moment along the body axis x (world components), about the com point."""
    we = W0 * x0 + W1 * x1 + W2 * x2
    ue = U0 * x0 + U1 * x1 + U2 * x2
    de = d0 * x0 + d1 * x1 + d2 * x2
    n0, n1, n2 = _cross(x0, x1, x2, G0, G1, G2)
    f0, f1, f2 = _cross(B0, B1, B2, x0, x1, x2)
    work[at] = n0 + k1 * x0 + B0 * de + R0 * ue + E0 * we
    work[at + N_LINK] = n1 + k1 * x1 + B1 * de + R1 * ue + E1 * we
    work[at + 2 * N_LINK] = n2 + k1 * x2 + B2 * de + R2 * ue + E2 * we
    work[at + 3 * N_LINK] = f0 - k2 * x0 + R0 * we
    work[at + 4 * N_LINK] = f1 - k2 * x1 + R1 * we
    work[at + 5 * N_LINK] = f2 - k2 * x2 + R2 * we


@njit(cache=True, inline="always")
def _dot6(work, at, s0, s1, s2, s3, s4, s5):  # type: ignore[no-untyped-def]
    """S . (column at ``at`` of the link's wrenches, rows N_LINK apart)."""
    return (s0 * work[at] + s1 * work[at + N_LINK] + s2 * work[at + 2 * N_LINK] + s3 * work[at + 3 * N_LINK]
            + s4 * work[at + 4 * N_LINK] + s5 * work[at + 5 * N_LINK])


# ---------------------------------------------------------------------------------------------------------------
# The products an adaptive law needs, without Y: Y theta and Y^T s in O(n) (Niemeyer & Slotine 1991)
#
# Y theta is the two-velocity Newton-Euler pass with the inertias that theta's 10 entries per link make;
# (Y^T s) for link b's 10 columns is sigma_b . (unit wrench of each column), with sigma_b = sum over the dofs i that
# move b of S_i s_i (the body's "s-velocity", one more forward cumulative sum), so each entry of Y^T s is a bilinear
# form of the column's unit inertia: sigma^T I_c ar + sigma^T (v x* I_c vr) = sigma^T I_c ar - (v x sigma)^T I_c vr,
# and x^T I y = m x_v.y_v + h.(y_v x x_w + x_v x y_w) + x_w^T Ibar y_w for a spatial inertia (m, h, Ibar) at a
# point. Both are written once per link, not per (dof, link) pair. docs/canon.md section 1 has the cost.
#
# Work layout: blocks of LANES dofs, structure of arrays (LANES, BLOCK_FIELDS above): the per-link work of all
# links of a block runs as one loop that LLVM vectorises across links (4 per AVX2 instruction), in the scalar code's
# exact arithmetic.


@njit(cache=True, inline="always")
def _link_gradient(grad, col, ax, mv, step):  # type: ignore[no-untyped-def]
    """grad[col + step i] (i < 10) = the link's 10 entries of Y^T s, from its motion vectors ``mv`` (:func:`_links`):
    v = (W, U), vr = (R, V), ar = (B, C), sigma = (Z, X) at the body origin (world orientation), and the body's
    axes ``ax`` (world components of x, y, z). With u = v x sigma: the mass column is X.C - u_v.V, the first moments' a_x . g
    with g = C x Z + X x B - (V x u_w + u_v x R), the rotational inertia's the body-frame bilinear forms of (Z, B)
    minus (u_w, R). Returns vr's and ar's angular parts in the body frame (the link's wrench needs them too)."""
    a00, a01, a02, a10, a11, a12, a20, a21, a22 = ax
    (W0, W1, W2, U0, U1, U2, R0, R1, R2, V0, V1, V2, B0, B1, B2, C0, C1, C2, _d0, _d1, _d2,
     Z0, Z1, Z2, X0, X1, X2) = mv
    u0, u1, u2 = _cross(W0, W1, W2, Z0, Z1, Z2)
    t0, t1, t2 = _cross(W0, W1, W2, X0, X1, X2)
    e0, e1, e2 = _cross(U0, U1, U2, Z0, Z1, Z2)
    v0, v1, v2 = t0 + e0, t1 + e1, t2 + e2
    grad[col] = X0 * C0 + X1 * C1 + X2 * C2 - (v0 * V0 + v1 * V1 + v2 * V2)
    g0, g1, g2 = _cross(C0, C1, C2, Z0, Z1, Z2)
    t0, t1, t2 = _cross(X0, X1, X2, B0, B1, B2)
    g0, g1, g2 = g0 + t0, g1 + t1, g2 + t2
    t0, t1, t2 = _cross(V0, V1, V2, u0, u1, u2)
    g0, g1, g2 = g0 - t0, g1 - t1, g2 - t2
    t0, t1, t2 = _cross(v0, v1, v2, R0, R1, R2)
    g0, g1, g2 = g0 - t0, g1 - t1, g2 - t2
    grad[col + 1 * step] = a00 * g0 + a01 * g1 + a02 * g2
    grad[col + 2 * step] = a10 * g0 + a11 * g1 + a12 * g2
    grad[col + 3 * step] = a20 * g0 + a21 * g1 + a22 * g2
    # body-frame angular parts: sigma (x), ar (y), u (p), vr (r)
    x0, x1, x2 = a00 * Z0 + a01 * Z1 + a02 * Z2, a10 * Z0 + a11 * Z1 + a12 * Z2, a20 * Z0 + a21 * Z1 + a22 * Z2
    y0, y1, y2 = a00 * B0 + a01 * B1 + a02 * B2, a10 * B0 + a11 * B1 + a12 * B2, a20 * B0 + a21 * B1 + a22 * B2
    p0, p1, p2 = a00 * u0 + a01 * u1 + a02 * u2, a10 * u0 + a11 * u1 + a12 * u2, a20 * u0 + a21 * u1 + a22 * u2
    r0, r1, r2 = a00 * R0 + a01 * R1 + a02 * R2, a10 * R0 + a11 * R1 + a12 * R2, a20 * R0 + a21 * R1 + a22 * R2
    grad[col + 4 * step] = x0 * y0 - p0 * r0
    grad[col + 5 * step] = x0 * y1 + x1 * y0 - (p0 * r1 + p1 * r0)
    grad[col + 6 * step] = x1 * y1 - p1 * r1
    grad[col + 7 * step] = x0 * y2 + x2 * y0 - (p0 * r2 + p2 * r0)
    grad[col + 8 * step] = x1 * y2 + x2 * y1 - (p1 * r2 + p2 * r1)
    grad[col + 9 * step] = x2 * y2 - p2 * r2
    return r0, r1, r2, y0, y1, y2


@njit(cache=True, inline="always")
def _link_wrench(work, f, step, theta, col, ax, mv, ry):  # type: ignore[no-untyped-def]
    """work[f + step i] (i < 6) = f_b = I_b ar + v x* (I_b vr) about the com frame's origin (n + d x f), from the link's motion
    vectors ``mv`` (:func:`_links`) and ``ry`` = (R^T vr_w, R^T ar_w) (:func:`_link_gradient`), I_b the
    spatial inertia that theta[col + step i] (i < 10) makes at the body origin in world orientation: m, h = R h_b and
    Ibar = R Ibar_b R^T, applied as R (Ibar_b (R^T x))."""
    a00, a01, a02, a10, a11, a12, a20, a21, a22 = ax
    (W0, W1, W2, U0, U1, U2, R0, R1, R2, V0, V1, V2, B0, B1, B2, C0, C1, C2, d0, d1, d2,
     _Z0, _Z1, _Z2, _X0, _X1, _X2) = mv
    r0, r1, r2, y0, y1, y2 = ry
    mass = theta[col]
    hx, hy, hz = theta[col + step], theta[col + 2 * step], theta[col + 3 * step]
    ixx, ixy, iyy, ixz, iyz, izz = (theta[col + 4 * step], theta[col + 5 * step], theta[col + 6 * step],
                                    theta[col + 7 * step], theta[col + 8 * step], theta[col + 9 * step])
    h0, h1, h2 = hx * a00 + hy * a10 + hz * a20, hx * a01 + hy * a11 + hz * a21, hx * a02 + hy * a12 + hz * a22
    i0, i1, i2 = ixx * r0 + ixy * r1 + ixz * r2, ixy * r0 + iyy * r1 + iyz * r2, ixz * r0 + iyz * r1 + izz * r2
    j0, j1, j2 = ixx * y0 + ixy * y1 + ixz * y2, ixy * y0 + iyy * y1 + iyz * y2, ixz * y0 + iyz * y1 + izz * y2
    # I vr = (Ibar R + h x V, m V - h x R), I ar = (Ibar B + h x C, m C - h x B)
    t0, t1, t2 = _cross(h0, h1, h2, V0, V1, V2)
    mn0 = i0 * a00 + i1 * a10 + i2 * a20 + t0
    mn1 = i0 * a01 + i1 * a11 + i2 * a21 + t1
    mn2 = i0 * a02 + i1 * a12 + i2 * a22 + t2
    t0, t1, t2 = _cross(h0, h1, h2, R0, R1, R2)
    mf0, mf1, mf2 = mass * V0 - t0, mass * V1 - t1, mass * V2 - t2
    t0, t1, t2 = _cross(h0, h1, h2, C0, C1, C2)
    n0 = j0 * a00 + j1 * a10 + j2 * a20 + t0
    n1 = j0 * a01 + j1 * a11 + j2 * a21 + t1
    n2 = j0 * a02 + j1 * a12 + j2 * a22 + t2
    t0, t1, t2 = _cross(h0, h1, h2, B0, B1, B2)
    f0, f1, f2 = mass * C0 - t0, mass * C1 - t1, mass * C2 - t2
    # + v x* (I vr) = (W x mn + U x mf, W x mf)
    t0, t1, t2 = _cross(W0, W1, W2, mf0, mf1, mf2)
    f0, f1, f2 = f0 + t0, f1 + t1, f2 + t2
    t0, t1, t2 = _cross(W0, W1, W2, mn0, mn1, mn2)
    n0, n1, n2 = n0 + t0, n1 + t1, n2 + t2
    t0, t1, t2 = _cross(U0, U1, U2, mf0, mf1, mf2)
    n0, n1, n2 = n0 + t0, n1 + t1, n2 + t2
    t0, t1, t2 = _cross(d0, d1, d2, f0, f1, f2)  # about the com frame's origin
    work[f], work[f + step], work[f + 2 * step] = n0 + t0, n1 + t1, n2 + t2
    work[f + 3 * step], work[f + 4 * step], work[f + 5 * step] = f0, f1, f2


@njit(cache=True, inline="always")
def _joint_gradient(st, dqr, ddqr, sv, grad):  # type: ignore[no-untyped-def]
    """The armature (column ddqr_i) and damping (column dqr_i) entries of Y^T s."""
    n = int(st[0])
    base = N_LINK * int(st[1])
    for i in range(n):
        grad[base + i] = ddqr[i] * sv[i]
        grad[base + n + i] = dqr[i] * sv[i]


@njit(cache=True, inline="always")
def _links(blk, cnt):  # type: ignore[no-untyped-def]
    """Lanes 0..cnt-1 of one block: each lane's motion vectors moved from the com frame's origin to the body origin
    (the linear parts change by omega x d), then :func:`_link_gradient` and :func:`_link_wrench` (fields 46-61).
    Why a block: the links are independent, and with every index a constant offset from the lane (one array, no
    index that could be negative) LLVM's loop vectoriser runs 4 lanes per AVX2 instruction; the arithmetic is the
    scalar code's operation for operation (no contraction), so the results are the same bits."""
    L = LANES
    for j in range(cnt):
        d0, d1, d2 = blk[24 * L + j], blk[25 * L + j], blk[26 * L + j]
        W0, W1, W2 = blk[18 * L + j], blk[19 * L + j], blk[20 * L + j]
        R0, R1, R2 = blk[j], blk[L + j], blk[2 * L + j]
        B0, B1, B2 = blk[6 * L + j], blk[7 * L + j], blk[8 * L + j]
        Z0, Z1, Z2 = blk[12 * L + j], blk[13 * L + j], blk[14 * L + j]
        t0, t1, t2 = _cross(W0, W1, W2, d0, d1, d2)
        U0, U1, U2 = blk[21 * L + j] + t0, blk[22 * L + j] + t1, blk[23 * L + j] + t2
        t0, t1, t2 = _cross(R0, R1, R2, d0, d1, d2)
        V0, V1, V2 = blk[3 * L + j] + t0, blk[4 * L + j] + t1, blk[5 * L + j] + t2
        t0, t1, t2 = _cross(B0, B1, B2, d0, d1, d2)
        C0, C1, C2 = blk[9 * L + j] + t0, blk[10 * L + j] + t1, blk[11 * L + j] + t2
        t0, t1, t2 = _cross(Z0, Z1, Z2, d0, d1, d2)
        X0, X1, X2 = blk[15 * L + j] + t0, blk[16 * L + j] + t1, blk[17 * L + j] + t2
        mv = (W0, W1, W2, U0, U1, U2, R0, R1, R2, V0, V1, V2, B0, B1, B2, C0, C1, C2, d0, d1, d2,
              Z0, Z1, Z2, X0, X1, X2)
        ax = (blk[27 * L + j], blk[28 * L + j], blk[29 * L + j], blk[30 * L + j], blk[31 * L + j],
              blk[32 * L + j], blk[33 * L + j], blk[34 * L + j], blk[35 * L + j])
        ry = _link_gradient(blk, _GRAD * L + j, ax, mv, L)
        _link_wrench(blk, _WRENCH * L + j, L, blk, _THETA * L + j, ax, mv, ry)


@njit(cache=True, inline="always")
def _theta_in(st, work, theta):  # type: ignore[no-untyped-def]
    """theta's 10 entries per link into its dof's lane (the other lanes keep 0: their wrench is exactly zero)."""
    n = int(st[0])
    for k in range(n):
        lk = int(st[HEADER + DOF_FIELDS * k + _LINK])
        if lk >= 0:
            at = _lane(k) + _THETA * LANES
            for t in range(N_LINK):
                work[at + t * LANES] = theta[N_LINK * lk + t]


@njit(cache=True, inline="always")
def _lane(k):  # type: ignore[no-untyped-def]
    """Where dof k's lane starts in ``work`` (its fields are LANES apart)."""
    return (k // LANES) * BLOCK_SIZE + k % LANES


@njit(cache=True, inline="always")
def _all_links(st, work):  # type: ignore[no-untyped-def]
    """:func:`_links` on every block, the padding lanes of the last (up to whole vectors of 4) zeroed."""
    n = int(st[0])
    for b in range((n + LANES - 1) // LANES):
        lanes = min(LANES, n - b * LANES)
        cnt = (lanes + 3) // 4 * 4
        blk = work[b * BLOCK_SIZE: (b + 1) * BLOCK_SIZE]
        for j in range(lanes, cnt):
            for t in range(_THETA + N_LINK):
                blk[t * LANES + j] = 0.0
        _links(blk, cnt)


@njit(cache=True, inline="always")
def _backward(st, cdof, work, theta, dqr, ddqr, tau):  # type: ignore[no-untyped-def]
    """tau_k = S_k . (the wrench of dof k's subtree) + armature_k ddqr_k + damping_k dqr_k; children have larger
    indices than their parent (MuJoCo's dof order), so one reverse sweep sums the subtrees (into the lanes'
    wrench fields)."""
    n = int(st[0])
    base = N_LINK * int(st[1])
    L = LANES
    for k in range(n - 1, -1, -1):
        f = _lane(k) + _WRENCH * L
        c = 6 * k
        tau[k] = (cdof[c] * work[f] + cdof[c + 1] * work[f + L] + cdof[c + 2] * work[f + 2 * L]
                  + cdof[c + 3] * work[f + 3 * L] + cdof[c + 4] * work[f + 4 * L] + cdof[c + 5] * work[f + 5 * L]
                  + theta[base + k] * ddqr[k] + theta[base + n + k] * dqr[k])
        par = int(st[HEADER + DOF_FIELDS * k + _PARENT])
        if par >= 0:
            fp = _lane(par) + _WRENCH * L
            for t in range(6):
                work[fp + t * L] += work[f + t * L]


@njit(cache=True, inline="always")
def products(st, xpos, xmat, scom, cdof, cdofdot, cvel, work, dqr, ddqr, theta, sv, tau,  # type: ignore[no-untyped-def]
             grad, keep):
    """tau (n,) = Y(q, dq, dqr, ddqr) theta and grad (P,) = Y^T sv in one pass, without Y, from mjData's arrays
    after mj_kinematics, mj_comPos and mj_comVel at (q, dq) (DATA_FIELDS, flat, as :func:`compute`). ``work`` has
    work_size(n) entries and keeps the lanes' motion vectors for :func:`products_torque` (more parameter vectors at
    the same state; ``keep`` is accepted for that caller's sake and changes nothing). No allocation. Equal to the
    dense products to rounding, not bit for bit.

    Forward pass per dof (p its parent): vr_k = vr_p + S_k dqr_k, ar_k = ar_p + S_k ddqr_k + (v x S_k) dqr_k
    (ar_base = (0, -g)), sigma_k = sigma_p + S_k sv_k, written straight into dof k's lane, with the body's v, d,
    axes and theta's entries when dof k is its body's last; then :func:`_all_links`, Y^T s out of the lanes, and
    the backward pass."""
    n = int(st[0])
    L = LANES
    for k in range(n):
        o = HEADER + DOF_FIELDS * k
        par = int(st[o + _PARENT])
        j = _lane(k)
        c = 6 * k
        r = dqr[k]
        a = ddqr[k]
        z = sv[k]
        if par >= 0:
            p = _lane(par)
            for t in range(6):
                S = cdof[c + t]
                work[j + t * L] = work[p + t * L] + S * r
                work[j + (6 + t) * L] = work[p + (6 + t) * L] + S * a + cdofdot[c + t] * r
                work[j + (12 + t) * L] = work[p + (12 + t) * L] + S * z
        else:
            for t in range(6):
                S = cdof[c + t]
                work[j + t * L] = S * r
                work[j + (6 + t) * L] = S * a + cdofdot[c + t] * r
                work[j + (12 + t) * L] = S * z
            work[j + 9 * L] -= st[2]
            work[j + 10 * L] -= st[3]
            work[j + 11 * L] -= st[4]
        lk = int(st[o + _LINK])
        if lk >= 0:
            b = int(st[o + _BODY])
            rt = int(st[o + _ROOT])
            for t in range(6):
                work[j + (18 + t) * L] = cvel[6 * b + t]
            for t in range(3):
                work[j + (24 + t) * L] = xpos[3 * b + t] - scom[3 * rt + t]
            m = 9 * b
            for e in range(3):
                for cc in range(3):
                    work[j + (27 + 3 * e + cc) * L] = xmat[m + e + 3 * cc]  # body axis e, world component cc
            for t in range(N_LINK):
                work[j + (_THETA + t) * L] = theta[N_LINK * lk + t]
        else:  # a body's earlier dofs carry no link: zero inputs make its wrench exactly zero
            for t in range(18, _THETA + N_LINK):
                work[j + t * L] = 0.0
    _all_links(st, work)
    for k in range(n):
        lk = int(st[HEADER + DOF_FIELDS * k + _LINK])
        if lk >= 0:
            g = _lane(k) + _GRAD * L
            for t in range(N_LINK):
                grad[N_LINK * lk + t] = work[g + t * L]
    _backward(st, cdof, work, theta, dqr, ddqr, tau)
    _joint_gradient(st, dqr, ddqr, sv, grad)


@njit(cache=True)
def products_torque(st, xmat, cdof, work, dqr, ddqr, theta, tau):  # type: ignore[no-untyped-def]
    """tau (n,) = Y(q, dq, dqr, ddqr) theta after :func:`products` at the same state (its lanes in ``work``): the
    same per-lane arithmetic with this theta, so bit for bit :func:`products`' tau for the same theta (xmat is
    unused: the lanes hold the axes)."""
    _theta_in(st, work, theta)
    _all_links(st, work)
    _backward(st, cdof, work, theta, dqr, ddqr, tau)


IDENTIFIABLE_RTOL = 1e-9
"""Singular values below this fraction of the largest count as zero in :func:`identifiable` (the regressor's entries
are exact to ~1e-15 of their scale; the smallest identifiable direction of the iiwa14 along sin t is far above)."""


def identifiable(stacked: np.ndarray, rtol: float = IDENTIFIABLE_RTOL) -> tuple[int, np.ndarray, np.ndarray]:
    """The parameter combinations a motion determines, from the regressor stacked over its samples (K n, P): its
    rank, an orthonormal basis of its row space (rank, P: the identifiable combinations, the only directions an
    adaptive law's estimate a_hat can move or converge in) and of its null space (P - rank, P: combinations no
    torque along the motion depends on). SVD, singular values under ``rtol`` x the largest taken as zero."""
    _, sv, vt = np.linalg.svd(stacked, full_matrices=True)
    rank = int(np.sum(sv > rtol * sv[0])) if sv.size else 0
    return rank, vt[:rank], vt[rank:]
