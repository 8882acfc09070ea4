"""The compiled pieces the closed loop (:mod:`tvblf_cli.sim.loop`) calls: forces, payload torque, measurement,
control hold. One function per hook point, each switching on the entry's kind code."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from tvblf_cli.engine import mjc
from tvblf_cli.sim.disturbances.layout import (
    DRAG_BODY, I_BODY, I_FRAME, I_HMAX, I_HMIN, I_KEND, I_KIND, I_KSTART, I_MODE, I_PERIODS, I_SENSOR, I_SITE, I_TENDON,
    K_DRAG, K_FRICTION, K_NOISE, L_ROPE,
    K_PAYLOAD, K_WRENCH, L_ACCEL, L_COUNT, L_DELAY, L_HEAD, L_JITTER, L_RINGLEN, M_ACC_LAST, M_DQPREV, M_FILT, M_FORCE,
    M_JACP, M_JACR, M_RING, M_SDDQ, M_SDQ, M_SQ, PROFILE_RAMP, PROFILE_SINE, PROFILE_STEP, P_CUTOFF, P_END, P_FREQ, P_G,
    P_JOINT, P_MASS, P_MU, P_PERIOD, P_PHASE, P_RAMP, P_RISE, P_START, P_V0, P_V1, P_VEPS, P_WIDTH, SOURCE_EXACT,
    SOURCE_FD, SOURCE_FILTERED,
)
from tvblf_cli.sim.disturbances.rng import rng_normal, rng_uniform


@njit(cache=True)
def _active(DI, j, k):  # type: ignore[no-untyped-def]
    return DI[j, I_KSTART] <= k < DI[j, I_KEND]


@njit(cache=True)
def _edge_weight(DP, j, t):  # type: ignore[no-untyped-def]
    """1 inside the window, rising and falling linearly over DP[P_RAMP] seconds at its edges."""
    ramp = DP[j, P_RAMP]
    if ramp <= 0.0:
        return 1.0
    w = (t - DP[j, P_START]) / ramp
    end = DP[j, P_END]
    if np.isfinite(end):
        w2 = (end - t) / ramp
        if w2 < w:
            w = w2
    if w > 1.0:
        return 1.0
    if w < 0.0:
        return 0.0
    return w


@njit(cache=True)
def wrench_profile(mode, t, start, rise, freq, phase, period, width):  # type: ignore[no-untyped-def]
    """Amplitude s(t) of a wrench inside its window."""
    tau = t - start
    if mode == PROFILE_STEP:
        return 1.0
    if mode == PROFILE_RAMP:
        s = tau / rise
        return 1.0 if s > 1.0 else s
    if mode == PROFILE_SINE:
        return math.sin(2.0 * math.pi * freq * tau + phase)
    # pulse train: on during the first `width` seconds of every period
    return 1.0 if tau - period * math.floor(tau / period) < width else 0.0


@njit(cache=True)
def _jac_site(fn, mp, dp, MB, site):  # type: ignore[no-untyped-def]
    mjc.call_md_p_p_i(fn[mjc.MJ_JACSITE], mp, dp, MB[M_JACP:M_JACP + 3].ctypes.data,
                      MB[M_JACR:M_JACR + 3].ctypes.data, site)


@njit(cache=True)
def apply_forces(DI, DP, MB, k, t, qvel, fn, mp, dp, site_xmat, out):  # type: ignore[no-untyped-def]
    """Joint-space force of the active force disturbances at step k (time t) into ``out`` (overwritten).

    Needs the kinematics of the current state (mj_step1, or mj_fwdPosition + mj_fwdVelocity, already called).
    """
    n = out.shape[0]
    for i in range(n):
        out[i] = 0.0
    jp = MB[M_JACP:M_JACP + 3]
    jr = MB[M_JACR:M_JACR + 3]
    for j in range(DI.shape[0]):
        kind = DI[j, I_KIND]
        if kind != K_DRAG and kind != K_WRENCH and kind != K_FRICTION:
            continue
        if kind == K_DRAG and DI[j, I_MODE] == DRAG_BODY:  # a rope: MuJoCo's constraint, see add_rope_torque
            continue
        if not _active(DI, j, k):
            continue
        if kind == K_FRICTION:
            for i in range(n):
                v = qvel[i]
                b = DP[j, P_JOINT + i]
                fc = DP[j, P_JOINT + n + i]
                w = DP[j, P_JOINT + 2 * n + i]
                out[i] -= b * v + fc * v / math.sqrt(v * v + w * w)
        elif kind == K_DRAG:
            _jac_site(fn, mp, dp, MB, DI[j, I_SITE])
            vx = 0.0
            vy = 0.0
            for i in range(n):
                vx += jp[0, i] * qvel[i]
                vy += jp[1, i] * qvel[i]
            eps = DP[j, P_VEPS]
            scale = -DP[j, P_MU] * DP[j, P_MASS] * DP[j, P_G] * _edge_weight(DP, j, t) / math.sqrt(
                vx * vx + vy * vy + eps * eps)
            fx = scale * vx
            fy = scale * vy
            for i in range(n):
                out[i] += jp[0, i] * fx + jp[1, i] * fy
        else:  # wrench
            s = wrench_profile(DI[j, I_MODE], t, DP[j, P_START], DP[j, P_RISE], DP[j, P_FREQ], DP[j, P_PHASE],
                               DP[j, P_PERIOD], DP[j, P_WIDTH])
            if s == 0.0:
                continue
            site = DI[j, I_SITE]
            _jac_site(fn, mp, dp, MB, site)
            f = MB[M_FORCE]  # scratch: force at 0..2, torque at 3..5 (n >= 6)
            for a in range(3):
                f[a] = DP[j, P_V0 + a]
                f[3 + a] = DP[j, P_V1 + a]
            if DI[j, I_FRAME] == 1:  # body frame: world = R body, R row-major in site_xmat
                for a in range(3):
                    fa = 0.0
                    ta = 0.0
                    for b in range(3):
                        r = site_xmat[site, 3 * a + b]
                        fa += r * DP[j, P_V0 + b]
                        ta += r * DP[j, P_V1 + b]
                    f[a] = fa
                    f[3 + a] = ta
            for i in range(n):
                acc = 0.0
                for a in range(3):
                    acc += jp[a, i] * f[a] + jr[a, i] * f[3 + a]
                out[i] += s * acc


@njit(cache=True)
def _mul_inert_vec(ci, v, out):  # type: ignore[no-untyped-def]
    """MuJoCo's mju_mulInertVec: spatial inertia (10 numbers, com frame) times a motion vector [w; v]."""
    out[0] = ci[0] * v[0] + ci[3] * v[1] + ci[4] * v[2] - ci[8] * v[4] + ci[7] * v[5]
    out[1] = ci[3] * v[0] + ci[1] * v[1] + ci[5] * v[2] + ci[8] * v[3] - ci[6] * v[5]
    out[2] = ci[4] * v[0] + ci[5] * v[1] + ci[2] * v[2] - ci[7] * v[3] + ci[6] * v[4]
    out[3] = ci[8] * v[1] - ci[7] * v[2] + ci[9] * v[3]
    out[4] = ci[6] * v[2] - ci[8] * v[0] + ci[9] * v[4]
    out[5] = ci[7] * v[0] - ci[6] * v[1] + ci[9] * v[5]


@njit(cache=True)
def add_payload_torque(DI, DP, MB, k, qvel, qacc, cdof, cdof_dot, cvel, cinert, out):  # type: ignore[no-untyped-def]
    """Add the generalised force active payloads exert on the arm at step k to ``out``.

    Newton-Euler for one rigid leaf body in MuJoCo's com-based spatial frame (as mj_rne does it): its spatial
    acceleration a = [0; -g] + sum_j (cdof_j ddq_j + cdof_dot_j dq_j) over the dofs that carry it, its force
    f = I a + v x* (I v), and the joint torque it demands cdof_j . f; the arm feels the opposite. Call after
    mj_step2: qacc is then the acceleration of the step and the kinematics still those of its state.
    """
    n = out.shape[0]
    acc = MB[M_JACP]  # scratch rows (the Jacobians are not needed after the forces were applied)
    fvec = MB[M_JACR]
    iv = MB[M_JACR + 1]
    for j in range(DI.shape[0]):
        if DI[j, I_KIND] != K_PAYLOAD or not _active(DI, j, k):
            continue
        b = DI[j, I_BODY]
        for a in range(3):
            acc[a] = 0.0
            acc[3 + a] = DP[j, P_V0 + a]  # -gravity
        for i in range(n):
            if DP[j, P_JOINT + i] != 0.0:
                for a in range(6):
                    acc[a] += cdof_dot[i, a] * qvel[i] + cdof[i, a] * qacc[i]
        ci = cinert[b]
        v = cvel[b]
        _mul_inert_vec(ci, acc, fvec)
        _mul_inert_vec(ci, v, iv)
        # fvec += v x* iv  (mju_crossForce)
        fvec[0] += -v[2] * iv[1] + v[1] * iv[2] - v[5] * iv[4] + v[4] * iv[5]
        fvec[1] += v[2] * iv[0] - v[0] * iv[2] + v[5] * iv[3] - v[3] * iv[5]
        fvec[2] += -v[1] * iv[0] + v[0] * iv[1] - v[4] * iv[3] + v[3] * iv[4]
        fvec[3] += -v[2] * iv[4] + v[1] * iv[5]
        fvec[4] += v[2] * iv[3] - v[0] * iv[5]
        fvec[5] += -v[1] * iv[3] + v[0] * iv[4]
        for i in range(n):
            if DP[j, P_JOINT + i] != 0.0:
                s = 0.0
                for a in range(6):
                    s += cdof[i, a] * fvec[a]
                out[i] -= s


@njit(cache=True)
def add_rope_torque(DI, LS, sensordata, ten_J, rownnz, rowadr, colind, out):  # type: ignore[no-untyped-def]
    """Add the joint-space force the drag object's rope exerts on the arm during the step to ``out``.

    The rope is a tendon with an upper length limit; its constraint row has the Jacobian -ten_J and the force
    ``tension`` >= 0 (the tendonlimitfrc sensor), so the arm feels -tension * ten_J over its columns (ten_J is
    stored sparse: row ``rowadr``, ``rownnz`` entries at columns ``colind``). Call after mj_step2: the sensor then
    holds the step's force and ten_J the kinematics of its state (mj_step2 does not recompute positions).
    """
    n = out.shape[0]
    j = LS[L_ROPE]
    tension = sensordata[DI[j, I_SENSOR]]
    if tension == 0.0:
        return
    t = DI[j, I_TENDON]
    adr = rowadr[t]
    for a in range(rownnz[t]):
        col = colind[adr + a]
        if col < n:
            out[col] -= tension * ten_J[adr + a]


@njit(cache=True)
def measure(DI, DP, DR, MB, LS, k, t, dt_meas, qpos, qvel, qm, dqm, ddqm):  # type: ignore[no-untyped-def]
    """The controller's measurement at a control update: sample, add noise, derive ddq, delay.

    sample  theta, dtheta (true, at t_k) + Gaussian noise of every active sensor_noise entry
    ddq     exact: the true acceleration of the previous physics step (MB[M_ACC_LAST]);
            finite_difference: (dq_m[k] - dq_m[k-1]) / dt_meas; filtered: y += (1 - exp(-2 pi fc dt_meas)) (fd - y).
            The difference and the filter run at every update (also outside the window), so that switching the
            source on does not start from a stale state; the first update uses MB[M_ACC_LAST] for both.
    delay   the triple is pushed into a ring of the last L samples; an active delay of d periods returns the one
            d updates old (the oldest one while fewer than d+1 exist).
    """
    n = qm.shape[0]
    sq = MB[M_SQ]
    sdq = MB[M_SDQ]
    sddq = MB[M_SDDQ]
    for i in range(n):
        sq[i] = qpos[i]
        sdq[i] = qvel[i]
    for j in range(DI.shape[0]):
        if DI[j, I_KIND] == K_NOISE and _active(DI, j, k):
            for i in range(n):
                sq[i] += DP[j, P_JOINT + i] * rng_normal(DR, j)
                sdq[i] += DP[j, P_JOINT + n + i] * rng_normal(DR, j)
    acc_last = MB[M_ACC_LAST]
    prev = MB[M_DQPREV]
    filt = MB[M_FILT]
    first = LS[L_COUNT] == 0
    ja = LS[L_ACCEL]
    source = SOURCE_EXACT
    if ja >= 0:
        if _active(DI, ja, k):
            source = DI[ja, I_MODE]
        a = 1.0 - math.exp(-2.0 * math.pi * DP[ja, P_CUTOFF] * dt_meas) if DI[ja, I_MODE] == SOURCE_FILTERED else 0.0
        for i in range(n):
            fd = acc_last[i] if first else (sdq[i] - prev[i]) / dt_meas
            if first:
                filt[i] = acc_last[i]
            else:
                filt[i] += a * (fd - filt[i])
            prev[i] = sdq[i]
            if source == SOURCE_FD:
                sddq[i] = fd
            elif source == SOURCE_FILTERED:
                sddq[i] = filt[i]
            else:
                sddq[i] = acc_last[i]
    else:
        for i in range(n):
            sddq[i] = acc_last[i]
    L = LS[L_RINGLEN]
    head = LS[L_HEAD]
    base = M_RING + 3 * head
    for i in range(n):
        MB[base, i] = sq[i]
        MB[base + 1, i] = sdq[i]
        MB[base + 2, i] = sddq[i]
    LS[L_COUNT] += 1
    LS[L_HEAD] = (head + 1) % L
    lag = 0
    jd = LS[L_DELAY]
    if jd >= 0 and _active(DI, jd, k):
        lag = DI[jd, I_PERIODS]
        if lag > LS[L_COUNT] - 1:
            lag = LS[L_COUNT] - 1
    src = M_RING + 3 * ((head - lag) % L)
    for i in range(n):
        qm[i] = MB[src, i]
        dqm[i] = MB[src + 1, i]
        ddqm[i] = MB[src + 2, i]


@njit(cache=True)
def control_hold(DI, DR, LS, k, ctrl_every):  # type: ignore[no-untyped-def]
    """Physics steps until the next control update: nominal, or drawn uniformly from the jitter's whole numbers."""
    j = LS[L_JITTER]
    if j < 0 or not _active(DI, j, k):
        return ctrl_every
    lo = DI[j, I_HMIN]
    count = DI[j, I_HMAX] - lo + 1
    h = lo + int(rng_uniform(DR, j) * count)
    if h > DI[j, I_HMAX]:
        h = DI[j, I_HMAX]
    return h
