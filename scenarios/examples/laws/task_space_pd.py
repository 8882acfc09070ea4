"""A task-space law in one file: resolved-acceleration (operational-space) PD of the flange, compiled with numba
(docs/tasks.md, "A task-space law"; Luh, Walker and Paul 1980).

The flange's desired pose comes from the joint reference itself, by kit's forward kinematics: for a Cartesian
trajectory the reference *is* the inverse kinematics of the path, so x_d = FK(q_d), v_d = J(q_d) dq_d and
a_d = J(q_d) ddq_d + Jdot(q_d, dq_d) dq_d are the path's pose, velocity and acceleration. The law then asks for the
flange acceleration

    a* = a_d + Kd (v_d - v) + Kp e,     e = [p_d - p;  1/2 sum_i r_i x r_d,i]   (position; orientation, Luh's
                                                                                  small-angle error of the axes)

and realises it through the arm's inverse dynamics on the controller's model:

    ddq* = J^# (a* - Jdot dq) + (I - J^# J) (ddq_d + kd_null (dq_d - dq) + kp_null (q_d - q))
    tau  = M(q) ddq* + C(q, dq) dq + G(q)                          (kit.inverse_dynamics)

with J^# = J^T (J J^T + damping^2 I)^-1, the damped pseudo-inverse (exact J^+ as damping -> 0). The redundancy
(7 joints, 6 task coordinates) follows the joint reference in the Jacobian's null space, so the elbow does what
the inverse kinematics planned. ``task_dims: 3`` controls the position only (arms with fewer than 6 joints, or a
free orientation). Everything is written into state arrays: the compiled law allocates nothing per step.
"""

import numpy as np
from numba import njit

from tvblf_cli.laws import kit

PARAMS = {
    "kp": 400.0,           # 1/s^2, task-space stiffness per unit mass ((20 rad/s)^2)
    "kd": 40.0,            # 1/s, critically damped
    "kp_null": 100.0,      # 1/s^2, joint-space PD in the null space
    "kd_null": 20.0,       # 1/s
    "damping": 1e-3,       # of the pseudo-inverse (m or rad): keeps J^# bounded near a singular pose
    "task_dims": 6,        # 6: position and orientation; 3: position only
    "model_error": {"mass_scale": 1.0, "armature": "plant"},
}


def init(n):
    z = np.zeros
    return {"x": z(3), "R": z(9), "xd": z(3), "Rd": z(9), "J": z(6 * n), "jdq": z(6),
            "jdq_d": z(6), "acc": z(6), "A": z(36), "y": z(6), "ddq": z(n), "tmp": z(n)}


@njit(cache=True)
def _cholesky(A, m):  # type: ignore[no-untyped-def]
    """A <- L, the lower Cholesky factor of a symmetric positive definite m x m A (row-major, in place)."""
    for j in range(m):
        s = A[j * 6 + j]
        for k in range(j):
            s -= A[j * 6 + k] * A[j * 6 + k]
        d = np.sqrt(s)
        A[j * 6 + j] = d
        for i in range(j + 1, m):
            s = A[i * 6 + j]
            for k in range(j):
                s -= A[i * 6 + k] * A[j * 6 + k]
            A[i * 6 + j] = s / d


@njit(cache=True)
def _cho_solve(L, b, m):  # type: ignore[no-untyped-def]
    """b <- (L L^T)^-1 b for the factor L of :func:`_cholesky`."""
    for i in range(m):  # L y = b
        s = b[i]
        for k in range(i):
            s -= L[i * 6 + k] * b[k]
        b[i] = s / L[i * 6 + i]
    for i in range(m - 1, -1, -1):  # L^T x = y
        s = b[i]
        for k in range(i + 1, m):
            s -= L[k * 6 + i] * b[k]
        b[i] = s / L[i * 6 + i]


@njit(cache=True)
def control(q, dq, qd, dqd, ddqd, params, state, model, tau):
    n = q.shape[0]
    m = int(params.task_dims)
    J = state.J.reshape((6, n))
    R = state.R.reshape((3, 3))
    Rd = state.Rd.reshape((3, 3))
    # the desired flange motion, from the joint reference (the IK of the path)
    kit.flange_pose(model, qd, state.xd, Rd)
    kit.flange_jacobian(model, qd, J)
    kit.flange_jdot_qdot(model, qd, dqd, state.jdq_d)
    acc = state.acc
    for i in range(6):
        v_d = 0.0
        a_d = state.jdq_d[i]
        for j in range(n):
            v_d += J[i, j] * dqd[j]
            a_d += J[i, j] * ddqd[j]
        acc[i] = a_d + params.kd * v_d  # + kd (v_d - v): v is subtracted below with J(q)
    # the actual flange motion
    kit.flange_pose(model, q, state.x, R)
    kit.flange_jacobian(model, q, J)
    kit.flange_jdot_qdot(model, q, dq, state.jdq)
    for i in range(3):
        acc[i] += params.kp * (state.xd[i] - state.x[i])
    for i in range(3):  # e_o = 1/2 sum_k r_k x r_d,k (columns of R and R_d)
        a, b = (i + 1) % 3, (i + 2) % 3
        e = 0.0
        for k in range(3):
            e += R[a, k] * Rd[b, k] - R[b, k] * Rd[a, k]
        acc[3 + i] += params.kp * 0.5 * e
    for i in range(6):
        v = 0.0
        for j in range(n):
            v += J[i, j] * dq[j]
        acc[i] -= params.kd * v + state.jdq[i]  # a* - Jdot dq
    # y = (J J^T + damping^2 I)^-1 (a* - Jdot dq), over the first m task rows
    A, y = state.A, state.y
    for i in range(m):
        for k in range(m):
            s = 0.0
            for j in range(n):
                s += J[i, j] * J[k, j]
            A[i * 6 + k] = s + (params.damping ** 2 if i == k else 0.0)
        y[i] = acc[i]
    _cholesky(A, m)  # factored once: the null-space step below solves with the same matrix
    _cho_solve(A, y, m)
    # the null-space acceleration: joint PD towards the reference, minus its task-space part
    z = state.tmp
    for j in range(n):
        z[j] = ddqd[j] + params.kd_null * (dqd[j] - dq[j]) + params.kp_null * (qd[j] - q[j])
    for i in range(m):
        s = 0.0
        for j in range(n):
            s += J[i, j] * z[j]
        acc[i] = s
    _cho_solve(A, acc, m)
    ddq = state.ddq
    for j in range(n):
        s = z[j]
        for i in range(m):
            s += J[i, j] * (y[i] - acc[i])
        ddq[j] = s
    kit.inverse_dynamics(model, q, dq, ddq, tau)
