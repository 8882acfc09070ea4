"""The reference against the arm, before the run: every joint inside its range over the whole run (else refused,
naming the joint, the time and the value), and the peak velocity, acceleration and inverse-dynamics torque along
the reference per joint beside the arm's torque limits (a warning where the torque alone exceeds them).

Without this a reference that leaves a joint's range surfaced mid-run as "a joint left its mechanical range",
naming neither the joint nor the cause."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from tvblf_cli.errors import ScenarioError
from tvblf_cli.tasks import reference

MAX_RANGE_SAMPLES = 200_001
"""Times the range check visits: every control instant up to this many, else an even grid this fine (plus 0 and
the end)."""
CHUNK = 20_000
"""Instants sampled at a time: the checks' memory stays ~4 MB whatever the run's duration (a 3600 s run at 1 kHz
sampled at once held 45 MB per pass)."""
MAX_TORQUE_SAMPLES = 4001
"""Inverse-dynamics evaluations along the reference (a few microseconds each in MuJoCo)."""


def control_times(scenario: Any, cap: int) -> np.ndarray:
    sim = scenario.simulation
    dt = sim.timestep * sim.control_every
    count = int(np.floor(scenario.duration / dt + 1e-9)) + 1
    if count <= cap:
        return np.arange(count) * dt
    return np.linspace(0.0, scenario.duration, cap)


def _chunks(times: np.ndarray) -> Any:
    for a in range(0, len(times), CHUNK):
        yield times[a:a + CHUNK]


def check_ranges(scenario: Any, ranges: np.ndarray, joint_names: tuple[str, ...]) -> None:
    """Refuse a reference that takes a joint outside the arm's range at any control instant."""
    n = ranges.shape[0]
    for times in _chunks(control_times(scenario, MAX_RANGE_SAMPLES)):
        qd = reference.sample(scenario.trajectory, times, n)[0]
        bad = np.argwhere((qd < ranges[:, 0]) | (qd > ranges[:, 1]))
        if not bad.size:
            continue
        k = int(bad[0, 0])
        j = int(bad[0, 1])
        raise ScenarioError(
            f"trajectory: the reference takes {joint_names[j]} to {qd[k, j]:.6g} at t = {times[k]:.6g} s, outside "
            f"its range [{ranges[j, 0]:.6g}, {ranges[j, 1]:.6g}] (rad or m, from the arm file); move the points or "
            "the offset inside it")


@dataclass
class ReferenceLoad:
    """Peaks along the reference, per joint."""

    joints: tuple[str, ...]
    q_min: np.ndarray
    q_max: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    tau: np.ndarray
    """Peak |inverse-dynamics torque| along the reference (N m, or N): what the drives need to follow it exactly."""
    tau_limit: np.ndarray
    warnings: list[str] = field(default_factory=list)

    def lines(self) -> list[str]:
        out = ["reference along the run, per joint: min/max q, peak |dq|, peak |ddq|, peak |tau| by inverse "
               "dynamics (MuJoCo, the plant model) vs the torque limit"]
        for j, name in enumerate(self.joints):
            lim = "none" if not np.isfinite(self.tau_limit[j]) else f"{self.tau_limit[j]:.4g}"
            flag = "  EXCEEDS" if self.tau[j] > self.tau_limit[j] else ""
            out.append(f"  {name}: q [{self.q_min[j]:.4g}, {self.q_max[j]:.4g}], |dq| {self.dq[j]:.4g}, "
                       f"|ddq| {self.ddq[j]:.4g}, |tau| {self.tau[j]:.4g} / {lim}{flag}")
        return out


def reference_load(scenario: Any, model: Any, tau_limit: np.ndarray, joint_names: tuple[str, ...]) -> ReferenceLoad:
    """Peaks of the reference and of the torque that realises it on ``model`` (mj_inverse on a private MjData:
    M(q) ddq + c(q, dq) minus the passive forces, i.e. including the file's damping and armature)."""
    import mujoco

    n = len(joint_names)
    all_times = control_times(scenario, MAX_RANGE_SAMPLES)
    even = all_times[np.linspace(0, len(all_times) - 1, min(len(all_times), MAX_TORQUE_SAMPLES)).astype(int)]
    q_min, q_max = np.full(n, np.inf), np.full(n, -np.inf)
    peak_dq, peak_ddq = np.zeros(n), np.zeros(n)
    t_dq, t_ddq = np.zeros(n), np.zeros(n)
    for times in _chunks(all_times):  # the peaks by chunk, each joint's time of peak velocity and acceleration kept
        qd, dqd, ddqd, _ = reference.sample(scenario.trajectory, times, n)
        q_min, q_max = np.minimum(q_min, qd.min(axis=0)), np.maximum(q_max, qd.max(axis=0))
        for peak, when, block in ((peak_dq, t_dq, np.abs(dqd)), (peak_ddq, t_ddq, np.abs(ddqd))):
            k = block.argmax(axis=0)
            better = block[k, np.arange(n)] > peak
            peak[better] = block[k, np.arange(n)][better]
            when[better] = times[k][better]
    pick = np.unique(np.r_[even, t_dq, t_ddq])
    qd, dqd, ddqd, _ = reference.sample(scenario.trajectory, pick, n)
    data = mujoco.MjData(model)
    tau = np.zeros(n)
    for k in range(len(pick)):
        data.qpos[:n] = qd[k]
        data.qvel[:n] = dqd[k]
        data.qacc[:n] = ddqd[k]
        mujoco.mj_inverse(model, data)
        tau = np.maximum(tau, np.abs(data.qfrc_inverse[:n]))
    load = ReferenceLoad(joint_names, q_min, q_max, peak_dq, peak_ddq, tau, np.asarray(tau_limit, dtype=np.float64))
    for j in np.flatnonzero(tau > load.tau_limit):
        load.warnings.append(f"trajectory: following the reference exactly needs up to {tau[j]:.4g} on "
                             f"{joint_names[j]}, beyond its torque limit {load.tau_limit[j]:.4g}: the drive will "
                             "saturate")
    end = _end_not_at_rest(scenario, n)
    if end is not None:
        load.warnings.append(end)
    return load


def _end_not_at_rest(scenario: Any, n: int) -> str | None:
    """A piecewise reference holds its last point after its end: a jump in velocity when it ends moving."""
    from tvblf_cli.tasks import ppoly

    kind, P = reference.pack(scenario.trajectory, n)
    if kind != reference.PPOLY:
        return None
    end = ppoly.end_time(P)
    if not end < scenario.duration:
        return None
    q, dq, ddq, _ = ppoly.sample(P, np.array([end]))
    if np.abs(dq).max() > 1e-4 or np.abs(ddq).max() > 1e-3:  # rad/s, rad/s^2: a recording's end is never 0
        return (f"trajectory: the reference ends at t = {end:.6g} s moving (|dq| up to {np.abs(dq).max():.3g}) and "
                f"then holds its last point until duration = {scenario.duration:g} s: a step in velocity")
    return None
