"""The compiled closed loop: reference, envelope, measurement, control law, torque limits, physics step, logging.

:func:`run_chunk` advances the simulation from physics step ``k0`` to ``k1`` without returning to Python, writing
one log row every ``log_every`` steps straight into the log writer's per-dataset chunk buffer
(:meth:`tvblf_cli.logs.LogWriter.staging`), where HDF5 takes it from: no row-major copy in between, which cost a
read and a write of every row (docs/performance.md). The Python driver (:mod:`tvblf_cli.sim.driver`) calls it chunk
by chunk, each ending where the writer's chunk is full at the latest, so progress, signals and streaming to disk
happen between chunks while the loop itself allocates nothing and looks up nothing by name.

Timing convention of a log row k (time t_k = k dt): the state (q, dq) at t_k, the reference and envelope at t_k,
the torque applied during [t_k, t_k + dt), and the acceleration ddq MuJoCo computed from that state and torque.
Hence n_true = tau - W_bar ddq is the article's N (eq. 2) exactly, for the plant as simulated.

Disturbances (:mod:`tvblf_cli.sim.disturbances`) hook in at three places of a step. With the Euler and implicitfast
integrators the step is split into mj_step1 (kinematics and velocities of the state at t_k) and mj_step2 (forces,
acceleration, integration); mj_step1 + mj_step2 is bit-identical to mj_step. Between the two, the force
disturbances are evaluated from the state at t_k and written to qfrc_applied, then the controller runs on the
measurement pipeline's output (noise, acceleration source, delay). After mj_step2 the payloads' reaction is added
(it needs the acceleration of the step), and so is the drag rope's (its constraint force is the step's; the
rope is tied and released by the driver between chunks). Row k's disturbance/tau_ext is the sum: the joint-space force the
disturbances exert on the arm during [t_k, t_k + dt). With RK4 the plain mj_step is kept (its intermediate stages
overwrite the kinematics); kinematics-dependent forces then call mj_fwdPosition and mj_fwdVelocity first.
The control updates happen at the steps ``dist LS[L_NEXT]`` names: every ctrl_every steps, or a random hold under
timing_jitter; the law's dt is the time since its previous update.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from tvblf_cli.laws import abi

from tvblf_cli.sim import disturbances as dist_
from tvblf_cli.engine import mjc
from tvblf_cli.tasks import envelope, reference

# Status codes returned by run_chunk.
OK = 0
NONFINITE_STATE = 1
OUT_OF_RANGE = 2
MUJOCO_WARNING = 3
NONFINITE_TORQUE = 4
LAW_RAISED = 5
LAW_BAD_RETURN = 6
LAW_WROTE_INPUT = 7
INTERRUPTED = 8
STATUS_TEXT = {
    NONFINITE_STATE: "non-finite joint position or velocity",
    OUT_OF_RANGE: "a joint left its mechanical range by more than simulation.joint_range_margin",
    MUJOCO_WARNING: "MuJoCo reported an unstable simulation (bad position, velocity, acceleration or control)",
    NONFINITE_TORQUE: "the controller commanded a non-finite torque",
    LAW_RAISED: "the control law raised an exception",
    LAW_BAD_RETURN: "the control law returned the wrong number of torques",
    LAW_WROTE_INPUT: "the control law wrote into one of its inputs",
    INTERRUPTED: "stopped by a signal",
}
LAW_FAILURES = (LAW_RAISED, LAW_BAD_RETURN, LAW_WROTE_INPUT)

# Rows of the per-joint work buffer.
W_QD, W_DQD, W_DDQD, W_DDDQD, W_LOWER, W_UPPER, W_TAU_CMD, W_TAU, W_NHAT, W_QM, W_DQM, W_DDQM, W_TAU_EXT = range(13)
W_QVEL0 = 13  # joint velocity before the step (simulation.feedback: implicit)
W_FLAGS = 14
"""Row of flags the loop reads every step: ``work[W_FLAGS, 0] != 0`` stops the run before the next step (set by the
driver's signal watcher, sim/driver.py, from another thread while the loop runs)."""
W_LAW = 15
"""First of the rows the law reads: its own copy of its inputs, refreshed at every control update (law_inputs)."""
LAW_INPUTS = ("q", "dq", "ddq", "qd", "dqd", "ddqd", "lower", "upper", "k_a", "dk_a", "ddk_a", "k_b", "dk_b", "ddk_b")
"""The law's input rows from W_LAW on, in this order (the last six are its ``env``, one (6, n) block)."""
W_LAW_SOURCES = (W_QM, W_DQM, W_DDQM, W_QD, W_DQD, W_DDQD, W_LOWER, W_UPPER)
"""The loop's own rows the first eight law rows copy (the env rows copy the loop's ``env``)."""
W_LAW_ENV = W_LAW + len(W_LAW_SOURCES)
N_WORK_ROWS = W_LAW + len(LAW_INPUTS)

# Log layout, one dataset each: time, then blocks of n columns in this order, then the controller's aux signals
# (then the measured blocks and the drag object's sensors, when the scenario has them): log_columns() in the driver.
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
MEAS_BLOCKS = (
    ("measured/q", "rad"),
    ("measured/dq", "rad/s"),
    ("measured/ddq", "rad/s^2"),
)
"""What the controller received at its last update (held between updates), logged after the controller's aux
signals when the scenario has measurement disturbances (sensor_noise, acceleration, delay)."""
N_MEAS_BLOCKS = len(MEAS_BLOCKS)


# Inlined (numba IR level): as a call, passing two arrays costs ~15 ns, 18 times per logged row.
@njit(cache=True, inline="always")
def _put(flat, offsets, block, row, n, values):  # type: ignore[no-untyped-def]
    base = offsets[1 + block] + row * n  # dataset 0 is time; block b is dataset 1 + b
    for i in range(n):
        flat[base + i] = values[i]


# Why copies: a plain-Python law that writes into an input (qd[:] = 0) would otherwise change what the loop logs as
# the reference, envelope and measurement, and what the next update receives (issue 28). Copying 14 n doubles per
# control update and comparing them after the call costs ~0.15 us (measured, docs/performance.md): nothing next to a
# Python call (~10 us), 3-5 % of a compiled step, which is why compiled laws get read-only views instead. Scalar
# indexing of the 2-D buffers: a row view (work[r]) made per update costs a reference count raised and lowered.
@njit(cache=True, inline="always")
def _law_inputs(work, env, n):  # type: ignore[no-untyped-def]
    """Copy this update's inputs into the law's rows."""
    for r in range(8):
        src = W_LAW_SOURCES[r]
        for i in range(n):
            work[W_LAW + r, i] = work[src, i]
    for r in range(6):
        for i in range(n):
            work[W_LAW_ENV + r, i] = env[r, i]


@njit(cache=True, inline="always")
def _same(a, b):  # type: ignore[no-untyped-def]
    return a == b or (a != a and b != b)  # NaN in, NaN kept: not a write


@njit(cache=True, inline="always")
def _law_wrote(work, env, n):  # type: ignore[no-untyped-def]
    """Whether the law changed any of its input rows (compared with the loop's own, which it cannot reach)."""
    for r in range(8):
        src = W_LAW_SOURCES[r]
        for i in range(n):
            if not _same(work[W_LAW + r, i], work[src, i]):
                return True
    for r in range(6):
        for i in range(n):
            if not _same(work[W_LAW_ENV + r, i], env[r, i]):
                return True
    return False


# nogil: while the loop runs, the log writer's thread writes the previous chunk (tvblf_cli/logs/background.py).
@njit(cache=True, nogil=True)
def run_chunk(fn, mp, dp, qpos, qvel, qacc, ctrl, warnings, warn_idx, warn0,
              k0, k1, dt, ctrl_every, log_every,
              ref_kind, ref_P, env_kind, env_P,
              law_fn, law_ctx, copy_inputs, scal,
              tau_limit, w_bar, q_low, q_high,
              work, env, aux, flat, offsets, spans, row0, dist, fb_row, fb_bias):  # type: ignore[no-untyped-def]
    """Advance physics steps k0..k1-1. Returns (status, next step, log rows written in this chunk).

    Log row r of dataset d goes to ``flat[offsets[d] + r * spans[d] : ... + spans[d]]``, rows from ``row0`` on; the
    datasets are the driver's ``log_columns`` in order and the caller makes room for every row k0..k1-1 logs.

    On a non-zero status the step that failed is the last one logged (its row holds the state before the step).
    ``dist`` is the tuple built by ``simulate.disturbance_args`` (packed disturbances and mjData views).

    ``copy_inputs`` (a plain-Python law): the law reads its own copies of its inputs (rows from W_LAW on), refreshed
    before and compared after every call. A compiled law reads the loop's rows directly, typed read-only
    (laws/abi.py ``readonly``: a write cannot compile), so it costs no copy.

    Implicit feedback (``fb_row`` >= 0, simulation.feedback: implicit): the law's aux row ``fb_row`` holds
    g = d(tau)/d(dq) per joint. The loop sends ctrl = tau - g dq (dq the true velocity at the update) and writes g
    into ``fb_bias[:, 2]`` (the model's actuator_biasprm), so the actuator force ctrl + g qvel equals tau at the
    update and implicitfast integrates its velocity part implicitly. A clipped joint gets g = 0 (a saturated drive
    holds its limit). After the step the realised acceleration (qvel - qvel_before)/dt replaces d.qacc (which
    holds the explicit one) and the logged tau is ctrl + g qvel, the force the integrator applied, so that
    n_true = tau - W_bar ddq is still the article's N exactly.
    """
    n = qpos.shape[0]
    DI, DP, DR, MB, LS, site_xmat, cdof, cdof_dot, cvel, cinert, qfrc_applied, sensordata, ten_J, ten_rownnz, \
        ten_rowadr, ten_colind = dist
    split = LS[dist_.L_SPLIT] != 0
    has_force = LS[dist_.L_FORCE] != 0
    needs_fwd = (not split) and LS[dist_.L_KIN] != 0
    has_meas = LS[dist_.L_MEAS] != 0
    has_payload = LS[dist_.L_PAYLOAD] != 0
    has_jitter = LS[dist_.L_JITTER] >= 0
    has_rope = LS[dist_.L_ROPE] >= 0
    acc_last = MB[dist_.M_ACC_LAST]
    qvel_k = MB[dist_.M_QVEL]
    n_aux = aux.shape[0]
    meas_block = N_BLOCKS + n_aux
    log_meas = has_meas  # the driver adds the measured blocks exactly when there are measurement disturbances
    obj_adr = LS[dist_.L_OBJ_ADR]  # the drag object's sensors: the datasets after everything else
    obj_ds = 1 + meas_block + (N_MEAS_BLOCKS if log_meas else 0)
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
    qvel0 = work[W_QVEL0]
    flags = work[W_FLAGS]
    implicit = fb_row >= 0
    dt_ctrl = dt * ctrl_every
    row = row0
    for k in range(k0, k1):
        if flags[0] != 0.0:  # a signal (the driver's watcher thread): stop before this step, rows 0..k-1 kept
            return INTERRUPTED, k, row - row0
        t = k * dt
        control_now = k >= LS[dist_.L_NEXT]
        log_now = k % log_every == 0
        if split:
            mjc.call_md(fn[mjc.MJ_STEP1], mp, dp)
        if has_force:
            if needs_fwd:
                mjc.call_md(fn[mjc.MJ_FWDPOSITION], mp, dp)
                mjc.call_md(fn[mjc.MJ_FWDVELOCITY], mp, dp)
            dist_.apply_forces(DI, DP, MB, k, t, qvel, fn, mp, dp, site_xmat, tau_ext)
            for i in range(n):
                qfrc_applied[i] = tau_ext[i]
        elif has_payload or has_rope:
            for i in range(n):
                tau_ext[i] = 0.0
        if control_now or log_now:
            reference.evaluate(ref_kind, ref_P, t, qd, dqd, ddqd, dddqd)
            envelope.evaluate(env_kind, env_P, t, qd, dqd, ddqd, lower, upper, env)
        if control_now:
            last = LS[dist_.L_LAST]
            dt_law = dt_ctrl if last < 0 else (k - last) * dt
            if has_meas:
                dist_.measure(DI, DP, DR, MB, LS, k, t, dt_law, qpos, qvel, qm, dqm, ddqm)
            else:
                for i in range(n):
                    qm[i] = qpos[i]
                    dqm[i] = qvel[i]
                    ddqm[i] = acc_last[i]
            scal[0] = t
            scal[1] = dt_law
            if copy_inputs:
                _law_inputs(work, env, n)
            law_status = abi.call_law(law_fn, law_ctx)  # reads its inputs, writes tau_cmd, nhat, aux (laws/abi.py)
            if law_status != abi.OK:
                if law_status == abi.STOPPED:  # a Python law interrupted by a signal inside control
                    return INTERRUPTED, k, row - row0
                return (LAW_RAISED if law_status == abi.RAISED else LAW_BAD_RETURN), k, row - row0
            if copy_inputs and _law_wrote(work, env, n):
                return LAW_WROTE_INPUT, k, row - row0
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
                if implicit:
                    g = aux[fb_row, i]
                    if not np.isfinite(g):
                        return NONFINITE_TORQUE, k, row - row0
                    if v != tau_cmd[i]:
                        g = 0.0
                    fb_bias[i, 2] = g
                    ctrl[i] = v - g * qvel[i]
                else:
                    ctrl[i] = v
            LS[dist_.L_LAST] = k
            LS[dist_.L_NEXT] = k + (dist_.control_hold(DI, DR, LS, k, ctrl_every) if has_jitter else ctrl_every)
        if log_now:
            flat[offsets[0] + row] = t
            _put(flat, offsets, B_Q, row, n, qpos)
            _put(flat, offsets, B_DQ, row, n, qvel)
            _put(flat, offsets, B_QD, row, n, qd)
            _put(flat, offsets, B_DQD, row, n, dqd)
            _put(flat, offsets, B_DDQD, row, n, ddqd)
            _put(flat, offsets, B_LOWER, row, n, lower)
            _put(flat, offsets, B_UPPER, row, n, upper)
            if not implicit:
                _put(flat, offsets, B_TAU, row, n, tau)
            _put(flat, offsets, B_TAU_CMD, row, n, tau_cmd)
            _put(flat, offsets, B_NHAT, row, n, nhat)
            for a in range(n_aux):
                _put(flat, offsets, N_BLOCKS + a, row, n, aux[a])
            if log_meas:  # the measured state is logged when it can differ from the true one
                _put(flat, offsets, meas_block, row, n, qm)
                _put(flat, offsets, meas_block + 1, row, n, dqm)
                _put(flat, offsets, meas_block + 2, row, n, ddqm)
        if has_payload:
            for i in range(n):
                qvel_k[i] = qvel[i]  # the integration below overwrites qvel; the payload needs the step's own
        if implicit:
            for i in range(n):
                qvel0[i] = qvel[i]
        if split:
            mjc.call_md(fn[mjc.MJ_STEP2], mp, dp)
        else:
            mjc.call_md(fn[mjc.MJ_STEP], mp, dp)
        if implicit:
            for i in range(n):
                qacc[i] = (qvel[i] - qvel0[i]) / dt
                tau[i] = ctrl[i] + fb_bias[i, 2] * qvel[i]
        # The acceleration of this step is the "exact" measured ddq at the next control step.
        for i in range(n):
            acc_last[i] = qacc[i]
        if has_payload:
            dist_.add_payload_torque(DI, DP, MB, k, qvel_k, qacc, cdof, cdof_dot, cvel, cinert,
                                     tau_ext)
        if has_rope:
            dist_.add_rope_torque(DI, LS, sensordata, ten_J, ten_rownnz, ten_rowadr, ten_colind, tau_ext)
        if log_now:
            base_ddq = offsets[1 + B_DDQ] + row * n
            base_nt = offsets[1 + B_NTRUE] + row * n
            for i in range(n):
                flat[base_ddq + i] = qacc[i]
                flat[base_nt + i] = tau[i] - w_bar[i] * qacc[i]
            if implicit:
                _put(flat, offsets, B_TAU, row, n, tau)
            _put(flat, offsets, B_TAU_EXT, row, n, tau_ext)
            src = obj_adr  # the drag object's consecutive sensors, dataset after dataset
            for ds in range(obj_ds, offsets.shape[0]):
                w = spans[ds]
                base = offsets[ds] + row * w
                for j in range(w):
                    flat[base + j] = sensordata[src]
                    src += 1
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
