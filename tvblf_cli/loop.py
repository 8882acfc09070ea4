"""The compiled closed loop: reference, envelope, measurement, control law, torque limits, physics step, logging.

:func:`run_chunk` advances the simulation from physics step ``k0`` to ``k1`` without returning to Python, writing
one log row every ``log_every`` steps into a caller-owned buffer. The Python driver (:mod:`tvblf_cli.simulate`)
calls it chunk by chunk, so progress, signals and streaming to disk happen between chunks while the loop itself
allocates nothing and looks up nothing by name.

Timing convention of a log row k (time t_k = k dt): the state (q, dq) at t_k, the reference and envelope at t_k,
the torque applied during [t_k, t_k + dt), and the acceleration ddq MuJoCo computed from that state and torque.
Hence n_true = tau - W_bar ddq is the article's N (eq. 2) exactly, for the plant as simulated.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from tvblf_cli import envelope, mjc, reference
from tvblf_cli.controllers import dispatch

# Status codes returned by run_chunk.
OK = 0
NONFINITE_STATE = 1
OUT_OF_RANGE = 2
MUJOCO_WARNING = 3
NONFINITE_TORQUE = 4
STATUS_TEXT = {
    NONFINITE_STATE: "non-finite joint position or velocity",
    OUT_OF_RANGE: "a joint left its mechanical range by more than simulation.joint_range_margin",
    MUJOCO_WARNING: "MuJoCo reported an unstable simulation (bad position, velocity, acceleration or control)",
    NONFINITE_TORQUE: "the controller commanded a non-finite torque",
}

# Rows of the per-joint work buffer.
W_QD, W_DQD, W_DDQD, W_DDDQD, W_LOWER, W_UPPER, W_TAU_CMD, W_TAU, W_NHAT, W_QM, W_DQM, W_DDQM, W_TAU_EXT = range(13)
N_WORK_ROWS = 13

# Log row layout: time, then blocks of n columns in this order, then the controller's aux signals.
LOG_BLOCKS = (
    ("state/q", "rad"),
    ("state/dq", "rad/s"),
    ("state/ddq", "rad/s^2"),
    ("reference/q", "rad"),
    ("reference/dq", "rad/s"),
    ("reference/ddq", "rad/s^2"),
    ("envelope/lower", "rad"),
    ("envelope/upper", "rad"),
    ("control/tau", "N m"),
    ("control/tau_cmd", "N m"),
    ("estimate/n_hat", "N m"),
    ("estimate/n_true", "N m"),
    ("disturbance/tau_ext", "N m"),
)
(B_Q, B_DQ, B_DDQ, B_QD, B_DQD, B_DDQD, B_LOWER, B_UPPER, B_TAU, B_TAU_CMD, B_NHAT, B_NTRUE, B_TAU_EXT) = range(13)
N_BLOCKS = len(LOG_BLOCKS)


def log_width(n: int, n_aux: int) -> int:
    return 1 + (N_BLOCKS + n_aux) * n


# Inlined (numba IR level): as a call, passing two arrays costs ~15 ns, 18 times per logged row.
@njit(cache=True, inline="always")
def _put(log, row, block, n, values):  # type: ignore[no-untyped-def]
    base = 1 + block * n
    for i in range(n):
        log[row, base + i] = values[i]


@njit(cache=True)
def run_chunk(fn, mp, dp, qpos, qvel, qacc, ctrl, warnings, warn_idx, warn0,
              k0, k1, dt, ctrl_every, log_every,
              ref_kind, ref_P, env_kind, env_P,
              ctrl_kind, CP, CX, CI, CS, cmp, cdp,
              tau_limit, w_bar, q_low, q_high,
              work, env, aux, log, row0):  # type: ignore[no-untyped-def]
    """Advance physics steps k0..k1-1. Returns (status, next step, log rows written in this chunk).

    On a non-zero status the step that failed is the last one logged (its row holds the state before the step).
    """
    n = qpos.shape[0]
    n_aux = aux.shape[0]
    qd = work[W_QD]
    dqd = work[W_DQD]
    ddqd = work[W_DDQD]
    dddqd = work[W_DDDQD]
    lower = work[W_LOWER]
    upper = work[W_UPPER]
    tau_cmd = work[W_TAU_CMD]
    tau = work[W_TAU]
    nhat = work[W_NHAT]
    qm = work[W_QM]
    dqm = work[W_DQM]
    ddqm = work[W_DDQM]
    tau_ext = work[W_TAU_EXT]
    dt_ctrl = dt * ctrl_every
    row = row0
    for k in range(k0, k1):
        t = k * dt
        control_now = k % ctrl_every == 0
        log_now = k % log_every == 0
        if control_now or log_now:
            reference.evaluate(ref_kind, ref_P, t, qd, dqd, ddqd, dddqd)
            envelope.evaluate(env_kind, env_P, t, qd, dqd, ddqd, lower, upper, env)
        if control_now:
            for i in range(n):
                qm[i] = qpos[i]
                dqm[i] = qvel[i]
            dispatch.compute(ctrl_kind, CP, CX, CI, CS, t, dt_ctrl, qm, dqm, ddqm, qd, dqd, ddqd, env,
                             cmp, cdp, fn, tau_cmd, nhat, aux)
            for i in range(n):
                v = tau_cmd[i]
                if not np.isfinite(v):
                    return NONFINITE_TORQUE, k, row - row0
                lim = tau_limit[i]
                if v > lim:
                    v = lim
                elif v < -lim:
                    v = -lim
                tau[i] = v
                ctrl[i] = v
        if log_now:
            log[row, 0] = t
            _put(log, row, B_Q, n, qpos)
            _put(log, row, B_DQ, n, qvel)
            _put(log, row, B_QD, n, qd)
            _put(log, row, B_DQD, n, dqd)
            _put(log, row, B_DDQD, n, ddqd)
            _put(log, row, B_LOWER, n, lower)
            _put(log, row, B_UPPER, n, upper)
            _put(log, row, B_TAU, n, tau)
            _put(log, row, B_TAU_CMD, n, tau_cmd)
            _put(log, row, B_NHAT, n, nhat)
            _put(log, row, B_TAU_EXT, n, tau_ext)
            for a in range(n_aux):
                _put(log, row, N_BLOCKS + a, n, aux[a])
        mjc.call_md(fn[mjc.MJ_STEP], mp, dp)
        # The acceleration of this step is the network's "measured" ddq at the next control step.
        for i in range(n):
            ddqm[i] = qacc[i]
        if log_now:
            base_ddq = 1 + B_DDQ * n
            base_nt = 1 + B_NTRUE * n
            for i in range(n):
                log[row, base_ddq + i] = qacc[i]
                log[row, base_nt + i] = tau[i] - w_bar[i] * qacc[i]
            row += 1
        for j in range(warn_idx.shape[0]):
            if warnings[warn_idx[j]] != warn0[j]:
                return MUJOCO_WARNING, k + 1, row - row0
        for i in range(n):
            if not (np.isfinite(qpos[i]) and np.isfinite(qvel[i])):
                return NONFINITE_STATE, k + 1, row - row0
            if qpos[i] < q_low[i] or qpos[i] > q_high[i]:
                return OUT_OF_RANGE, k + 1, row - row0
    return OK, k1, row - row0
