"""Run one scenario: build the plant and the law once, drive the compiled loop chunk by chunk, stream the log.

Between chunks (a few milliseconds of wall time each) the driver writes the rows just produced to disk, reports
progress and honours SIGINT/SIGTERM, so memory stays bounded for any duration and an interrupted run keeps
everything it simulated.
"""

from __future__ import annotations

import json
import signal
from functools import partial
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Protocol, Sequence

import numpy as np

from tvblf_cli.engine import mjc
from tvblf_cli.engine.messages import MujocoWarnings
from tvblf_cli.sim import disturbances, loop, task_log
from tvblf_cli.sim.reference_check import check_ranges
from tvblf_cli.tasks import envelope, reference, task_envelope
from tvblf_cli.sim.stop import GRACE_S, RunStop
from tvblf_cli.laws import abi
from tvblf_cli.laws.door import Arm as LawArm, PreparedLaw, prepare_controller
from tvblf_cli.laws.entry import LawBuffers
from tvblf_cli.errors import Interrupted, LawFailed, OutputError, ScenarioError, SimulationDiverged
from tvblf_cli.laws.source import REAL_OS_EXIT, exits_refused
from tvblf_cli.logs import LogWriter, check_disk_space, check_output_target, check_writable
from tvblf_cli.logs.targets import remove_stale_temporaries
from tvblf_cli.logs.format import float32_datasets
from tvblf_cli.logs.writer import RowSink
from tvblf_cli.logs.provenance import provenance
from tvblf_cli.robots import Arm, build_mujoco, torque_limit_values
from tvblf_cli.scenario import LoadedScenario, Scenario

CHUNK_STEPS = 4096
"""Physics steps per call into compiled code (times log_every). Signals no longer wait for a chunk's end: the loop
reads the stop flag before every step (sim/stop.py)."""
_CHECKED_WARNINGS = ("mjWARN_BADQPOS", "mjWARN_BADQVEL", "mjWARN_BADQACC", "mjWARN_BADCTRL")
"""MuJoCo warnings that end a run as diverged. MuJoCo resets the state (BADQ*) or zeroes the controls (BADCTRL) and
carries on, so a run that ignored them would continue from a state the controller never produced."""


@dataclass
class RunResult:
    path: Path
    status: str
    reason: str
    steps: int
    wall_time_s: float
    diverged_at: float | None = None
    rows: int = 0
    """Rows in the log."""
    attrs: dict[str, Any] = field(default_factory=dict)
    """The log's root attributes as written (provenance, status, torque limits, ...)."""


class RunWatch(Protocol):
    """Follows a run from inside :func:`run` (the run summary, a sweep's metrics): no read-back of the log."""

    def begin(self, plant: "Plant") -> Sequence[RowSink]:
        """Called once the plant is built, before the first row: the sinks that see every row (logs.writer)."""

    def end(self, result: RunResult) -> None:
        """Called once the log is on disk under its final name, whatever the status (before a diverged or
        interrupted run raises)."""


@dataclass
class Plant:
    """Everything built once per run (numpy arrays and compiled-model handles; no pydantic below this point)."""

    model: Any
    data: Any
    n: int
    dt: float
    ctrl_every: int
    log_every: int
    n_steps: int
    ref_kind: int
    ref_P: np.ndarray
    env_kind: int
    env_P: np.ndarray
    controller: PreparedLaw
    tau_limit: np.ndarray
    w_bar: np.ndarray
    q_low: np.ndarray
    q_high: np.ndarray
    keep_alive: list[Any] = field(default_factory=list)
    feedback: str = "explicit"
    """simulation.feedback: 'implicit' routes the law's dq_gain through the actuators' velocity bias (loop.py)."""
    disturbances: Any = None
    """The packed disturbances (:class:`tvblf_cli.sim.disturbances.PackedDisturbances`)."""
    scratch_data: Any = None
    """An MjData of the plant model used only as mj_setConst's workspace when payloads are switched."""
    arm: Arm | None = None
    """The arm file the plant was built from (robots.arm.Arm)."""


def build_plant(scenario: Scenario, arm: Arm | None = None) -> Plant:
    """Compile the MuJoCo model, pack reference, envelope and law, and set the initial state.

    ``arm`` is the scenario's arm as :func:`tvblf_cli.scenario.fit_arm` read it (``LoadedScenario.arm``); without it
    ``robot.model`` is read relative to the working folder and checked against the scenario here."""
    import mujoco

    from tvblf_cli.scenario.arm_fit import fit_arm

    if arm is None:
        arm = fit_arm(scenario, "robot")
    else:
        from tvblf_cli.tasks import ik

        ik.resolve(scenario, arm)  # a Cartesian path not yet converted (a scenario rebuilt from a log): now, once
    sim = scenario.simulation

    def pose_at(t: float, n: int) -> tuple[np.ndarray, np.ndarray]:  # where the reference puts the arm at t
        qd, dqd, _, _ = reference.sample(scenario.trajectory, np.array([t]), n)
        return qd[0], dqd[0]

    edit = disturbances.spec_edit(scenario.disturbances, arm, pose_at=pose_at, duration=scenario.duration)
    model, data = build_mujoco(scenario.robot, sim, edit=edit, arm=arm)
    n = model.nu
    packed_dist = disturbances.pack(scenario.disturbances, model, sim.control_every, sim.integrator, scenario.seed,
                                    scenario.n_steps, sim.timestep, arm)
    scratch_data = mujoco.MjData(model) if packed_dist.events else None
    disturbances.set_payload(model, scratch_data, packed_dist, [e for e in packed_dist.events if e.step == 0])
    ref_kind, ref_P = reference.pack(scenario.trajectory, n)
    env_kind, env_P = envelope.pack(scenario.envelope, n)
    packed = prepare_controller(scenario.controller, LawArm(n, arm.joints, arm.label, scenario.robot, arm))
    if sim.feedback == "implicit" and packed.dq_gain_aux < 0:  # else it would run explicitly, the log saying not
        raise ScenarioError(f"simulation.feedback: implicit needs a law that logs a dq_gain signal (d tau/d dq); "
                            f"controller {scenario.controller.kind} ({packed.source.label}) has none: use "
                            "simulation.feedback: explicit (docs/performance.md section 6)")
    # Bind once to throw-away buffers: a compiled law's entry is generated and compiled (or loaded from cache)
    # here, so that a law that does not compile fails before any output exists.
    packed.bind(LawBuffers.standalone(n, len(packed.signal_names)))
    q0, dq0 = _initial_state(scenario, ref_kind, ref_P, n)
    _check_envelope(scenario, q0, n, arm.joints)
    check_ranges(scenario, arm.ranges, arm.joints)
    data.qpos[:n] = q0  # the arm's joints come first; a drag object's free joint keeps its initial pose
    data.qvel[:n] = dq0
    mujoco.mj_forward(model, data)
    ranges = arm.ranges  # +-inf where the file gives none: never 'outside'
    margin = sim.joint_range_margin
    w_bar = packed.w_bar if packed.w_bar is not None else np.full(n, np.nan)
    return Plant(
        model=model, data=data, n=n, dt=sim.timestep, ctrl_every=sim.control_every, log_every=sim.log_every,
        n_steps=scenario.n_steps, ref_kind=ref_kind, ref_P=ref_P, env_kind=env_kind, env_P=env_P,
        controller=packed, tau_limit=torque_limit_values(scenario.robot, arm), w_bar=w_bar,
        q_low=ranges[:, 0] - margin, q_high=ranges[:, 1] + margin, disturbances=packed_dist, feedback=sim.feedback,
        scratch_data=scratch_data, arm=arm,
    )


def _initial_state(scenario: Scenario, ref_kind: int, ref_P: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    from tvblf_cli.scenario.types import joint_array

    out = [np.zeros(n) for _ in range(4)]
    reference.evaluate(ref_kind, ref_P, 0.0, *out)
    init = scenario.robot.initial
    q0 = joint_array(init.q, n) if init.q is not None else out[0]
    dq0 = joint_array(init.dq, n) if init.dq is not None else out[1]
    return q0, dq0


def _check_envelope(scenario: Scenario, q0: np.ndarray, n: int, joint_names: tuple[str, ...]) -> None:
    """The constraint must be feasible: k_a, k_b > 0 along the reference, and the initial state strictly inside
    unless the scenario starts it outside on purpose (robot.initial.outside_envelope: allow)."""
    times = np.linspace(0.0, scenario.duration, min(20001, scenario.n_steps + 1))
    qd, dqd, ddqd, _ = reference.sample(scenario.trajectory, times, n)
    for label, block in (("position", qd), ("velocity", dqd), ("acceleration", ddqd)):
        bad = np.argwhere(~np.isfinite(block))
        if bad.size:
            k, j = bad[0]
            raise ScenarioError(f"trajectory: the reference {label} of {joint_names[j]} is {block[k, j]} at "
                                f"t = {times[k]:.4g} s; use amplitudes and frequencies whose products stay finite")
    lower, upper, env = envelope.sample(scenario.envelope, qd, dqd, ddqd, times)
    bad = np.argwhere(~np.isfinite(env).all(axis=1) | ~np.isfinite(lower) | ~np.isfinite(upper))
    if bad.size:
        k, j = bad[0]
        raise ScenarioError(f"envelope: non-finite edge or edge rate for {joint_names[j]} at t = {times[k]:.4g} s; "
                            "use parameters whose products stay finite")
    for label, block in (("k_a (reference minus lower edge)", env[:, 0, :]), ("k_b (upper edge minus reference)", env[:, 3, :])):
        bad = np.argwhere(block <= 0.0)
        if bad.size:
            k, j = bad[0]
            raise ScenarioError(
                f"envelope: {label} is {block[k, j]:.4g} <= 0 for {joint_names[j]} at t = {times[k]:.4g} s: "
                "the reference leaves the envelope; widen it"
            )
    outside = np.flatnonzero((q0 <= lower[0]) | (q0 >= upper[0]))
    if outside.size and scenario.robot.initial.outside_envelope == "error":
        j = outside[0]
        raise ScenarioError(
            f"robot.initial.q: {joint_names[j]} starts at {q0[j]:.4g} rad, outside the envelope "
            f"({lower[0, j]:.4g}, {upper[0, j]:.4g}) at t = 0 (robot.initial.outside_envelope: allow starts it "
            "there on purpose)"
        )


_LINEAR_UNITS = {"rad": "m", "rad/s": "m/s", "rad/s^2": "m/s^2", "N m": "N"}
"""A slide (prismatic) joint's unit for each rotational one: its position is in m, its force in N."""


def joint_units(columns: Sequence[tuple[str, int, str]], joint_types: Sequence[str]) -> dict[str, list[str]]:
    """Per-joint units of the per-joint datasets, for an arm with a slide (prismatic) joint: ``units`` names the
    hinge joints' unit (what the schema fixes, docs/log-format.md), ``joint_units`` each column's. Empty for an arm
    of hinges alone, whose logs are as they were."""
    if "slide" not in joint_types:
        return {}
    n = len(joint_types)
    return {name: [units if t != "slide" else _LINEAR_UNITS[units] for t in joint_types]
            for name, width, units in columns if width == n and units in _LINEAR_UNITS}


def log_columns(plant: Plant) -> list[tuple[str, int, str]]:
    n = plant.n
    cols = [("time", 0, "s")]
    cols += [(name, n, units) for name, units in loop.LOG_BLOCKS]
    cols += [(f"controller/{name}", n, units)
             for name, units in zip(plant.controller.aux_names, plant.controller.aux_units)]
    if plant.disturbances is not None and plant.disturbances.log_measured:
        cols += [(name, n, units) for name, units in loop.MEAS_BLOCKS]
    if plant.disturbances is not None and plant.disturbances.LS[disturbances.L_OBJ_N]:
        cols += list(disturbances.drag_body.LOG_COLUMNS)
    return cols


def _with_rope_length(packed: Any) -> dict[str, Any]:
    """The disturbance attributes, with the drag rope's length as tied at the window's start (null if never)."""
    attrs = dict(packed.attrs)
    if "drag_body" in attrs:
        tied = [e.length for e in packed.events if isinstance(e, disturbances.RopeEvent) and e.on]
        attrs["drag_body"] = {**attrs["drag_body"], "rope_length": tied[0] if tied and tied[0] == tied[0] else None}
    return attrs


def disturbance_args(plant: Plant, packed: Any) -> tuple[Any, ...]:
    """The loop's ``dist`` tuple: the packed arrays, then views of the mjData (and, for the drag rope's sparse
    tendon Jacobian, mjModel) arrays the disturbances read."""
    d, m = plant.data, plant.model
    return (packed.DI, packed.DP, packed.DR, packed.MB, packed.LS, d.site_xmat, d.cdof, d.cdof_dot, d.cvel,
            d.cinert, d.qfrc_applied, d.sensordata, d.ten_J, m.ten_J_rownnz, m.ten_J_rowadr, m.ten_J_colind)


_SignalFlag = RunStop  # the name earlier code used


def simulate(plant: Plant, writer: LogWriter, progress: Callable[[int, int], None] | None = None,
             stop: RunStop | None = None, halt: Callable[[], str | None] | None = None) -> tuple[str, str, int]:
    """Run the loop to the end, a divergence or a signal. Returns (status, reason, steps done, status time).

    ``halt`` is asked between chunks whether to end the run early (status ``stopped`` with its answer as the
    reason; :mod:`tvblf_cli.sim.early_stop`).

    The status time is where the run ended: for a divergence the start of the failing step (whose row, the state
    before it, is the last one logged; a non-finite torque is caught before its step is taken or logged), else the
    time reached."""
    import mujoco

    m, d, n = plant.model, plant.data, plant.n
    fn = mjc.function_table()
    warnings = d.warning.number
    warn_idx = np.array([getattr(mujoco.mjtWarning, w).value for w in _CHECKED_WARNINGS], dtype=np.int64)
    warn0 = warnings[warn_idx].copy()
    c = plant.controller
    work = np.zeros((loop.N_WORK_ROWS, n))
    # No acceleration has been measured before the first step: the network's ddq input starts at the reference's.
    scratch = [np.zeros(n) for _ in range(4)]
    reference.evaluate(plant.ref_kind, plant.ref_P, 0.0, *scratch)
    work[loop.W_DDQM] = scratch[2]
    # Disturbance state is per run: copies, so that a plant can be simulated again from the same start.
    packed = plant.disturbances
    packed = disturbances.PackedDisturbances(
        DI=packed.DI, DP=packed.DP, DR=packed.DR.copy(), MB=packed.MB.copy(), LS=packed.LS.copy(),
        log_measured=packed.log_measured, events=packed.events, payload_values=packed.payload_values)
    packed.MB[disturbances.M_ACC_LAST, :n] = scratch[2]
    disturbances.apply_events(m, d, plant.scratch_data, packed, 0)
    events = sorted({e.step for e in packed.events if e.step > 0})
    dist = disturbance_args(plant, packed)
    # simulation.feedback: implicit: the law's velocity coefficient goes into the actuators' velocity bias
    fb_row = c.dq_gain_aux if plant.feedback == "implicit" else -1
    fb_bias = m.actuator_biasprm if plant.feedback == "implicit" else np.zeros((n, 10))
    env = np.zeros((6, n))
    aux = np.zeros((len(c.aux_names), n))
    W = loop
    scal = np.zeros(2)  # t and dt of the law's update, written by the loop
    # Nothing a law does to its inputs reaches the log or the next update. A plain-Python law reads its own copies
    # (rows from W_LAW on, refreshed at every update and compared after it: loop._law_inputs); a compiled law reads
    # the loop's rows through read-only views (laws/abi.py readonly: a write does not compile), at no cost per step.
    copy_inputs = not c.compiled
    if copy_inputs:
        law = [work[W.W_LAW + i] for i in range(8)]
        law_env = work[W.W_LAW_ENV:W.W_LAW_ENV + 6]
    else:
        law = [work[r] for r in W.W_LAW_SOURCES]
        law_env = env
    bound = c.bind(LawBuffers(
        scal=scal, q=law[0], dq=law[1], ddq=law[2], qd=law[3], dqd=law[4], ddqd=law[5],
        env=law_env, lower=law[6], upper=law[7],
        tau=work[W.W_TAU_CMD], n_hat=work[W.W_NHAT], aux=aux if len(c.aux_names) else np.zeros((1, n))))
    if stop is not None:
        stop.watch(work[W.W_FLAGS])
    le = plant.log_every
    chunk = CHUNK_STEPS * le
    # The loop writes rows in place into the writer's chunks: their layout must be this plant's (a mismatch would
    # write out of bounds, not fail).
    if writer.columns != log_columns(plant):
        raise ValueError("simulate: the writer's columns are not this plant's log_columns()")
    k = 0
    first = True
    status, reason, failed = "completed", "", -1
    while k < plant.n_steps:
        if k in events:  # a payload is picked up or dropped, the rope tied or released: change the model here
            disturbances.apply_events(m, d, plant.scratch_data, packed, k)
        # Rows are logged at the steps that are multiples of log_every: at most writer.room of them in [k, k1).
        k1 = min(plant.n_steps, k + chunk, min((e for e in events if e > k), default=plant.n_steps),
                 (-(-k // le) + writer.room) * le)
        area = writer.staging  # two buffers take turns: a full one is written out while the loop fills the other
        args = (
            fn, m._address, d._address, d.qpos[:n], d.qvel[:n], d.qacc[:n], d.ctrl, warnings, warn_idx, warn0,
            k, k1, plant.dt, plant.ctrl_every, plant.log_every,
            plant.ref_kind, plant.ref_P, plant.env_kind, plant.env_P,
            bound.address, bound.ctx_address, copy_inputs, scal,
            plant.tau_limit, plant.w_bar, plant.q_low, plant.q_high,
            work, env, aux, area.flat, area.offsets, area.spans, writer.staged, dist, fb_row, fb_bias,
        )
        if stop is not None:
            if first:  # compile (or load from cache) before the emergency stop may take over: zero steps
                loop.run_chunk(*args[:10], k, k, *args[12:])
                first = False
            stop.entering(k, packed.LS, le)
        code, k_next, rows = loop.run_chunk(*args)
        if stop is not None:
            stop.returned()  # waits for ever when the emergency stop has taken the log (it ends the process)
        writer.commit(rows)
        k = k_next
        if progress is not None:
            progress(k, plant.n_steps)
        if code in loop.LAW_FAILURES:  # the law itself failed at step k, before its torque was applied or logged
            status, failed = "failed", k
            if code == loop.LAW_WROTE_INPUT:
                why = _written_input(work, env, c.names)
            else:
                why = bound.explain(abi.RAISED if code == loop.LAW_RAISED else abi.BAD_RETURN)
            reason = f"{c.source.label}: {why} at t = {failed * plant.dt:.6g} s (step {failed})"
            break
        if code == loop.INTERRUPTED and stop is not None and stop.signum is not None:
            status = "interrupted"
            reason = f"{signal.Signals(stop.signum).name} at t = {k * plant.dt:.6g} s"
            break
        if code != loop.OK:
            status = "diverged"
            failed = k if code == loop.NONFINITE_TORQUE else k - 1
            reason = f"{loop.STATUS_TEXT[code]} at t = {failed * plant.dt:.6g} s (step {failed})"
            break
        if stop is not None and stop.signum is not None:
            status = "interrupted"
            reason = f"{signal.Signals(stop.signum).name} at t = {k * plant.dt:.6g} s"
            break
        if halt is not None:
            why = halt()
            if why is not None:
                status, reason = "stopped", why
                break
    return status, reason, k, (failed if status in ("diverged", "failed") else k) * plant.dt


def _written_input(work: np.ndarray, env: np.ndarray, names: Sequence[str]) -> str:
    """Which input the law wrote into (its copies against the loop's originals), named as the law names it."""
    W = loop
    originals = [work[r] for r in W.W_LAW_SOURCES] + [env[i] for i in range(6)]
    for i, name in enumerate(W.LAW_INPUTS):
        copy, orig = work[W.W_LAW + i], originals[i]
        if not np.array_equal(copy, orig, equal_nan=True):
            j = int(np.flatnonzero(~((copy == orig) | (np.isnan(copy) & np.isnan(orig))))[0])
            shown = name if name in names or i < 8 or "env" not in names else f"env[{i - 8}] (its row {name})"
            return (f"control wrote into its input '{shown}' (element {j}: {orig[j]:.6g} became {copy[j]:.6g}; "
                    f"inputs are read-only: change a copy, x = {name}.copy())")
    return "control wrote into one of its inputs; inputs are read-only"  # pragma: no cover


_MujocoWarnings = MujocoWarnings  # the name earlier code used (now tvblf_cli/engine/messages.py)


def run(loaded: LoadedScenario, out_dir: str | Path = "outputs",
        progress: Callable[[int, int], None] | None = None, watch: RunWatch | None = None) -> RunResult:
    """Simulate a loaded scenario into ``out_dir/<name>.h5``.

    The log is written to a hidden temporary file beside the target and renamed over it at the end, so a previous
    log under that name survives until the new one is complete. SIGINT/SIGTERM stop the run within one physics step
    (a stuck law: within sim/stop.py's GRACE_S) and the log is kept.

    Raises:
        ScenarioError/OutputError: before anything is simulated or written.
        SimulationDiverged: after the log (status 'diverged') has been written.
        Interrupted: after the log (status 'interrupted') has been written (a signal that arrives while the loop
            is being compiled is honoured before its first step).
    """
    out = Path(out_dir)
    final = out / f"{loaded.scenario.name}.h5"
    check_output_target(final)
    check_writable(out)
    with exits_refused():  # a law calling os._exit: a failure with its message and log, not a silent end
        return _run(loaded, out, final, progress, watch)


def _run(loaded: LoadedScenario, out: Path, final: Path, progress: Callable[[int, int], None] | None,
         watch: RunWatch | None) -> RunResult:
    remove_stale_temporaries(final)
    with MujocoWarnings() as mj_warnings:
        try:
            plant = build_plant(loaded.scenario, loaded.arm)
        except ScenarioError as exc:
            raise ScenarioError(f"{loaded.path}: {exc}") from None
        columns = log_columns(plant)
        sim = loaded.scenario.simulation
        try:
            float32 = float32_datasets(sim.log_float32, [name for name, _, _ in columns])
        except ValueError as exc:
            raise ScenarioError(f"{loaded.path}: simulation.log_float32: {exc}") from None
        rows = -(-plant.n_steps // plant.log_every)
        check_disk_space(out, rows * sum(max(w, 1) * (4 if name in float32 else 8) for name, w, _ in columns))
        sinks = list(watch.begin(plant)) if watch is not None else []
        exit_watch = None
        if sim.stop_outside_envelope:
            from tvblf_cli.sim.early_stop import EnvelopeExit

            exit_watch = EnvelopeExit(plant.n)
            sinks.append(exit_watch)
        with RunStop() as flag:
            try:
                writer = LogWriter(final, columns, rows_hint=rows, float32=float32, compression=sim.log_compression,
                                   sinks=sinks)
            except OSError as exc:
                raise OutputError(f"{final}: cannot create the log ({exc.strerror or exc})") from None
            task_env = getattr(loaded.scenario.envelope, "task", None)
            try:  # the task/ group: computed chunk by chunk on the writer's thread during the loop (sim/task_log.py)
                task_log.attach(writer, plant.model, plant.n, float32=sim.log_float32 == "all",
                                margin=None if task_env is None else partial(task_envelope.margin, task_env))
            except BaseException:
                writer.abort()
                raise
            started = time.perf_counter()

            def write_attrs(status: str, reason: str, steps: int, status_time: float, wall: float) -> dict[str, Any]:
                if status == "diverged" and mj_warnings.messages:
                    reason += f"; MuJoCo: {mj_warnings.messages[-1].rstrip('.')}"
                attrs = provenance(loaded, plant.arm)
                attrs.update(status=status, status_reason=reason, status_time=status_time, steps=steps,
                             wall_time_s=wall, mujoco_warnings=mj_warnings.messages,
                             mujoco_warning_count=mj_warnings.count, torque_limits=plant.tau_limit,
                             w_bar=plant.w_bar, armature=plant.model.dof_armature[: plant.n].copy(),
                             disturbance_windows=plant.disturbances.attrs["windows"])
                ik_result = getattr(loaded.scenario.trajectory, "_ik", None)
                if ik_result is not None:  # a Cartesian path: how its conversion went (docs/tasks.md)
                    r = ik_result[0]
                    attrs.update(ik_seconds=r.seconds, ik_knots=len(r.times), ik_knot_spacing=r.spacing,
                                 ik_max_position_error=r.max_position_error,
                                 ik_max_orientation_error=r.max_orientation_error,
                                 ik_min_singular_value=r.min_singular_value,
                                 ik_control_position_error=r.control_position_error,
                                 ik_control_orientation_error=r.control_orientation_error)
                writer.set_attrs(attrs)
                for name, units in joint_units(columns, plant.arm.joint_types).items():
                    writer.file[name].attrs["joint_units"] = json.dumps(units)
                writer.file.require_group("controller")
                controller_attrs = {k: v for k, v in plant.controller.attrs.items() if k not in ("model", "data")}
                writer.set_attrs({"kind": loaded.scenario.controller.kind, **controller_attrs}, where="controller")
                writer.file.require_group("disturbance")
                writer.set_attrs(disturbances.describe(_with_rope_length(plant.disturbances)), where="disturbance")
                writer.end_rows()
                writer.set_attrs({"task_log_seconds": writer.derived_seconds})  # mostly on the writer's thread
                return attrs

            def emergency(signum: int, k_stuck: int, rows: int) -> None:
                """On the watcher thread, the main thread stuck inside control: keep the log to step k_stuck - 1,
                say so and end the process (nothing else can end a compiled law's endless loop)."""
                import sys

                try:
                    writer.commit(rows)
                    name = signal.Signals(signum).name
                    why = (f"{name} at t = {k_stuck * plant.dt:.6g} s; the control law did not return within "
                           f"{GRACE_S:g} s of the signal (stuck inside control at step {k_stuck})")
                    write_attrs("interrupted", why, k_stuck, k_stuck * plant.dt, time.perf_counter() - started)
                    path = writer.finish()
                    sys.stderr.write(f"tvblf: error: {path}: interrupted by {why}; the log up to that point was "
                                     "kept\n")
                except BaseException as exc:  # noqa: BLE001 (the process ends either way; say why)
                    writer.abort()
                    sys.stderr.write(f"tvblf: error: {final}: interrupted, and the log could not be written "
                                     f"({type(exc).__name__}: {exc}); nothing was written\n")
                sys.stderr.flush()
                REAL_OS_EXIT(128 + signum)

            flag.emergency_stop = emergency
            try:
                status, reason, steps, status_time = simulate(plant, writer, progress, flag,
                                                              exit_watch.reason if exit_watch else None)
                flag.finished()
                wall = time.perf_counter() - started
                attrs = write_attrs(status, reason, steps, status_time, wall)
                reason = attrs["status_reason"]
                logged = writer.rows
                path = writer.finish()
            except OSError as exc:
                writer.abort()
                raise OutputError(f"{final}: writing the log failed ({exc.strerror or exc}); no log was written, "
                                  "a previous file there is unchanged") from None
            except BaseException:
                writer.abort()
                raise
    result = RunResult(path, status, reason, steps, wall,
                       diverged_at=status_time if status in ("diverged", "failed") else None, rows=logged, attrs=attrs)
    if watch is not None:
        watch.end(result)
    if status == "diverged":
        raise SimulationDiverged(f"{path}: simulation diverged: {reason}; the log up to that point was kept", path)
    if status == "failed":
        raise LawFailed(f"{path}: the run failed: {reason}; the log up to that point was kept", path)
    if status == "interrupted":
        assert flag.signum is not None
        raise Interrupted(f"{path}: interrupted by {reason}; the log up to that point was kept", flag.signum, path)
    return result
