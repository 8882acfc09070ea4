"""``tvblf bench``: what a simulated step of the closed loop costs on this machine, next to MuJoCo's own step.

Everything is measured side by side in one process, interleaved repeat by repeat, and the minimum over repeats is
reported (the minimum is the cost of the code; everything above it is other processes taking the CPU):

* ``bare``: a plain Python ``for`` loop calling ``mujoco.mj_step(m, d)`` on the plant compiled for the scenario,
  from the same initial state. This is the floor the issue measures against.
* per law: every registered kind (:func:`tvblf_cli.laws.registry.kinds`, new laws are included automatically)
  and every example law file run by a ``scenarios/examples/plugin_*.yaml`` scenario (labelled by that file): the full
  ``tvblf run`` loop of the scenario with that law, i.e. :func:`tvblf_cli.sim.driver.simulate` (reference, envelope,
  law, torque limits, disturbances, MuJoCo step, divergence checks, logging of every dataset) with every log row
  streamed to its HDF5 file. The per-step cost is what scales with the steps; creating and closing the file are
  per-run costs, reported apart (``log_create_ms``, ``log_close_ms``) and included in the scenario's simulated
  time. ``nolog`` is the same with ``simulation.log_every`` set to the run length (one row): the loop without its
  logging.
* the whole ``tvblf run`` process of the scenario with warm caches, and its start-up broken into phases;
* the peak resident memory of a long run (``duration`` 3600 s, ``log_every`` 10) in a child process, next to a short
  run of the same kind, to show memory does not grow with duration.

Timing is wall time (``time.perf_counter``); CPU time of the same intervals is reported alongside (``*_cpu_us``) so
that a loaded machine shows up as wall > CPU. The measurement never changes what is simulated.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from tvblf_cli.errors import ScenarioError


def default_scenario() -> Path:
    """scenarios/paper/fig1_tracking.yaml of the project (see tvblf_cli.paths)."""
    from tvblf_cli.paths import paper_dir

    return paper_dir("give a scenario with --scenario") / "fig1_tracking.yaml"

# The targets (issue 7). Ratios are per simulated step, against the bare Python mj_step loop.
TARGET_RATIO_LOG = 1.5
TARGET_RATIO_NOLOG = 1.3
TARGET_RATIO_ANY_KIND = 2.0
TARGET_SIM_S = 0.25
TARGET_PROCESS_S = 3.0
TARGET_PEAK_RSS_MB = 400.0
# Issue 18: the whole tvblf run process per extra simulated step (summary and logging included), and the summary.
TARGET_PROCESS_RATIO = {1: 1.5, 10: 1.3}
TARGET_SUMMARY_SHARE = 0.05
TARGET_PLUGIN_VS_BUILTIN = 1.15
"""A compiled law file with the arithmetic of a built-in law, against that law (issue 13): plugin_nn vs nn."""
TARGET_PYTHON_LAW = 5.0
"""A plain-Python law file, against a bare mj_step (issue 13's goal for the plain form): plugin_pd_gravity."""
PLUGIN_PAIRS = {"plugin_nn": "nn"}
PYTHON_LAWS = ("plugin_pd_gravity",)

TARGET_REFERENCE_RATIO = 1.03
"""A generated or file reference against the sinusoid, per logged step of the same scenario and law (issue 25)."""

LONG_DURATION_S = 3600.0
LONG_LOG_EVERY = 10


@dataclass
class BenchOptions:
    scenario: Path = field(default_factory=default_scenario)
    repeats: int = 5
    steps: int | None = None
    """Physics steps per timed run; default: the scenario's own duration."""
    process_repeats: int = 3
    long_duration: float = LONG_DURATION_S
    long_log_every: int = LONG_LOG_EVERY
    memory: bool = True
    quick: bool = False
    marginal_durations: tuple[float, float] = (20.0, 200.0)
    """Short and long run of the whole-process marginal cost per step (issue 18: 200 s against 20 s of fig1)."""
    marginal_log_every: tuple[int, ...] = (1, 10)
    marginal_repeats: int = 5

    @classmethod
    def quick_options(cls, scenario: Path | None = None) -> "BenchOptions":
        """About ten seconds: short runs, one repeat, a 12 s "long" run. Numbers are indicative only."""
        return cls(scenario=scenario or default_scenario(), repeats=1, steps=1000, process_repeats=1, long_duration=12.0,
                   quick=True, marginal_durations=(1.0, 3.0), marginal_repeats=1)


def _load(path: Path, overrides: list[str]) -> Any:
    from tvblf_cli.scenario import load_scenario

    return load_scenario(path, overrides)


def _timed(fn: Callable[[], Any]) -> tuple[float, float, Any]:
    """(wall s, CPU s of this process, result) of one call."""
    c0 = time.process_time()
    t0 = time.perf_counter()
    out = fn()
    t1 = time.perf_counter()
    c1 = time.process_time()
    return t1 - t0, c1 - c0, out


def bare_step(loaded: Any, n_steps: int) -> tuple[float, float]:
    """Seconds per step (wall, CPU) of a plain Python loop of ``mujoco.mj_step`` on the scenario's plant."""
    import mujoco

    from tvblf_cli.sim.driver import build_plant

    plant = build_plant(loaded.scenario, loaded.arm)
    m, d = plant.model, plant.data
    step = mujoco.mj_step

    def go() -> None:
        for _ in range(n_steps):
            step(m, d)

    wall, cpu, _ = _timed(go)
    return wall / n_steps, cpu / n_steps


def closed_loop_step(loaded: Any, out_dir: Path) -> dict[str, Any]:
    """One timed run of the full loop: simulate() and its HDF5 log. Seconds (wall and CPU) of three parts:

    * ``step``: everything that scales with the number of steps: the compiled loop (reference, envelope, law,
      limits, disturbances, MuJoCo step, checks, log rows) and every log row on disk, i.e. simulate()'s chunk by
      chunk streaming plus the last, partial chunk. Divided by the steps, this is the per-step cost.
    * ``create`` and ``close``: the per-run cost of the log file (creating its datasets; flushing, closing and
      renaming it), paid once per run whatever its length.

    The plant is built untimed (per run, like the file, and measured by the start-up phases instead).
    """
    from tvblf_cli.analysis.streaming import StreamingSummary
    from tvblf_cli.logs import LogWriter
    from tvblf_cli.sim.driver import build_plant, log_columns, simulate

    plant = build_plant(loaded.scenario, loaded.arm)
    path = out_dir / f"{loaded.scenario.name}.h5"
    summary = StreamingSummary(plant.n, plant.disturbances.attrs["windows"])
    summary_s = [0.0]

    def timed_summary(views: Any, r0: int, r1: int) -> None:  # the summary tvblf run prints, timed apart
        t0 = time.perf_counter()
        summary(views, r0, r1)
        summary_s[0] += time.perf_counter() - t0

    create = _timed(lambda: LogWriter(path, log_columns(plant), sinks=[timed_summary]))
    writer = create[2]
    try:
        def rows() -> Any:
            out = simulate(plant, writer)  # (status, reason, steps, ...)
            writer._flush_rows()  # the last rows, short of a chunk, on disk too
            return out

        step = _timed(rows)
        close = _timed(writer.finish)
    except BaseException:
        writer.abort()
        raise
    path.unlink(missing_ok=True)
    status, steps = step[2][0], max(int(step[2][2]), 1)
    return {"wall": step[0] / steps, "cpu": step[1] / steps, "status": status, "steps": steps,
            "summary_wall": summary_s[0] / steps,
            "create_wall": create[0], "close_wall": close[0], "total_wall": create[0] + step[0] + close[0]}


def _kind_overrides(loaded: Any, kind: str) -> list[str]:
    """Overrides giving the scenario the law ``kind``: itself for its own kind, else that kind's defaults.

    The per-joint defaults written as lists are tuned for the iiwa14 (scenario.arm_fit). On another arm each
    becomes the list's median scaled per joint by the arm's inertia against the iiwa's (diag M at q = 0, armature
    included, over its median on the iiwa14): W_bar and the PD gains of the iiwa are of that form (inertia times a
    rate), and a law run with gains out of scale for the arm diverges in a few steps and is timed on nothing."""
    if loaded.scenario.controller.kind == kind:
        return []
    fields = ""
    if loaded.arm is not None and loaded.arm.builtin != "iiwa14":
        from tvblf_cli.laws import registry
        from tvblf_cli.scenario.arm_fit import joint_vectors

        scale = _inertia(loaded.scenario.robot, loaded.arm) / float(np.median(_inertia(None, None)))
        lists = [(loc, v) for loc, v, _ in joint_vectors(registry.config_model(kind)()) if isinstance(v, list)]
        fields = "".join(f", {'.'.join(map(str, loc))}: {json.dumps((float(np.median(v)) * scale).tolist())}"
                         for loc, v in lists if len(loc) == 1)
    return [f"controller={{kind: {kind}{fields}}}"]


def _inertia(robot: Any, arm: Any) -> np.ndarray:
    """diag M(q = 0) of the plant, the drives' armature included (the iiwa14 with its defaults when not given)."""
    import mujoco

    from tvblf_cli.robots.model import DEFAULT_ARM, build_mujoco

    model, data = build_mujoco(robot if robot is not None else DEFAULT_ARM, arm=arm)
    mujoco.mj_forward(model, data)
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    return np.diag(full).copy()


def law_entries(base: Any) -> dict[str, list[str]]:
    """Every law to measure, by label: the registered kinds, then the example law files
    (scenarios/examples/plugin_*.yaml, each run with its own controller section)."""
    import json

    from tvblf_cli.laws import registry
    from tvblf_cli.paths import project_root

    entries = {kind: _kind_overrides(base, kind) for kind in registry.kinds()}
    root = project_root()
    for path in sorted((root / "scenarios" / "examples").glob("plugin_*.yaml")) if root is not None else []:
        loaded = _load(path, [])
        controller = loaded.scenario.controller.model_dump()
        if base.arm is not None and loaded.arm is not None and base.arm.n != loaded.arm.n:
            # the example's per-joint parameters are its arm's (the iiwa14's): one number each, their median
            params = controller.get("params") or {}
            controller["params"] = {k: float(np.median(v)) if isinstance(v, list) and len(v) == loaded.arm.n
                                    and all(isinstance(x, (int, float)) for x in v) else v
                                    for k, v in params.items()}
        entries[path.stem] = [f"controller={json.dumps(controller)}"]
    return entries


def controller_costs(opts: BenchOptions, n_steps: int, log: Callable[[str], None]) -> dict[str, Any]:
    """Bare step and every law (law_entries), with and without logging, interleaved repeat by repeat."""
    base = _load(opts.scenario, [])
    dt = base.scenario.simulation.timestep
    duration = [f"duration={n_steps * dt!r}"]
    entries = law_entries(base)
    kinds = list(entries)
    scen: dict[tuple[str, bool], Any] = {}
    for kind in kinds:
        over = entries[kind] + duration
        scen[(kind, True)] = _load(opts.scenario, over)
        scen[(kind, False)] = _load(opts.scenario, over + [f"simulation.log_every={n_steps}"])
    bare_loaded = _load(opts.scenario, duration)
    samples: dict[str, list[tuple[float, float]]] = {"bare": []}
    status: dict[tuple[str, bool], tuple[str, int]] = {}
    with tempfile.TemporaryDirectory(prefix="tvblf-bench-") as tmp:
        out = Path(tmp)
        # Warm-up (JIT cache load, first-touch of buffers, file system): untimed.
        bare_step(bare_loaded, min(n_steps, 1000))
        for key in scen:
            closed_loop_step(scen[key], out)
        for r in range(opts.repeats):
            log(f"repeat {r + 1}/{opts.repeats}")
            samples["bare"].append(bare_step(bare_loaded, n_steps))
            for (kind, with_log), loaded in scen.items():
                r = closed_loop_step(loaded, out)
                samples.setdefault(f"{kind}/{'log' if with_log else 'nolog'}", []).append((r["wall"], r["cpu"]))
                samples.setdefault(f"{kind}/{'log' if with_log else 'nolog'}/fixed", []).append(
                    (r["create_wall"], r["close_wall"]))
                samples.setdefault(f"{kind}/{'log' if with_log else 'nolog'}/total", []).append(
                    (r["total_wall"], 0.0))
                samples.setdefault(f"{kind}/{'log' if with_log else 'nolog'}/summary", []).append(
                    (r["summary_wall"], r["wall"]))
                status[(kind, with_log)] = (r["status"], r["steps"])
    bare_wall = min(w for w, _ in samples["bare"])
    bare_cpu = min(c for _, c in samples["bare"])
    result: dict[str, Any] = {
        "n_steps": n_steps,
        "repeats": opts.repeats,
        "bare_step_us": bare_wall * 1e6,
        "bare_step_cpu_us": bare_cpu * 1e6,
        "bare_steps_per_s": 1.0 / bare_wall,
        "controllers": {},
    }
    for kind in kinds:
        row: dict[str, Any] = {}
        for with_log, tag in ((True, "log"), (False, "nolog")):
            s = samples[f"{kind}/{tag}"]
            wall = min(w for w, _ in s)
            cpu = min(c for _, c in s)
            st, steps = status[(kind, with_log)]
            fixed = samples[f"{kind}/{tag}/fixed"]
            row.update({
                f"{tag}_step_us": wall * 1e6,
                f"{tag}_step_cpu_us": cpu * 1e6,
                f"{tag}_ratio": wall / bare_wall,
                f"{tag}_cpu_ratio": cpu / bare_cpu,
                f"{tag}_steps_per_s": 1.0 / wall,
                f"{tag}_status": st,
                f"{tag}_steps": steps,
                f"{tag}_log_create_ms": min(c for c, _ in fixed) * 1e3,
                f"{tag}_log_close_ms": min(c for _, c in fixed) * 1e3,
                f"{tag}_run_total_s": min(t for t, _ in samples[f"{kind}/{tag}/total"]),
                # the streamed run summary (analysis.streaming), part of the per-step cost: its share of a step
                f"{tag}_summary_us": min(x for x, _ in samples[f"{kind}/{tag}/summary"]) * 1e6,
                f"{tag}_summary_share": min(x / w for x, w in samples[f"{kind}/{tag}/summary"]),
            })
        result["controllers"][kind] = row
    return result


CARTESIAN_POSTURE = {7: [0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0]}
"""Posture the bench's Cartesian row starts from and resolves redundancy towards, by joint count (an elbow-bent,
non-singular pose of the iiwa14; the article's q = 0 is the stretched, singular one). Other arms: their ranges'
middles."""


def cartesian_trajectory(base: Any, duration: float) -> dict[str, Any]:
    """A Cartesian row for the bench: the flange draws a 0.1 m circle in the plane x = const through its pose at
    the posture, one turn per 2 pi s (the sinusoid's period on fig1) after a 1 s ramp, orientation held. It cannot
    draw the sinusoid's own flange path (sin t on every joint passes the singular q = 0), so its motion differs
    from the other rows' (the arm's and the law's cost barely depend on it; the target is judged on the evaluator's
    cost, which does not depend on the motion at all). The knots are the conversion's default."""
    from tvblf_cli.tasks.ik import _Flange

    arm = base.arm
    lo, hi = arm.ranges[:, 0], arm.ranges[:, 1]
    posture = np.asarray(CARTESIAN_POSTURE.get(arm.n, np.where(np.isfinite(lo) & np.isfinite(hi),
                                                                0.5 * (lo + hi), 0.0)), dtype=np.float64)
    pos, _ = _Flange(base.scenario.robot, arm).pose(posture)
    radius = 0.1
    center = (pos - radius * np.array([0.0, 1.0, 0.0])).tolist()  # phase 0 is the plane's y axis: start at pos
    return {"kind": "cartesian", "posture": posture.tolist(),
            "path": {"kind": "circle", "center": center, "radius": radius, "normal": [1.0, 0.0, 0.0],
                     "period": 2.0 * np.pi, "ramp": 1.0}}


def reference_trajectories(trajectory: Any, n: int, duration: float,
                           folder: Path, base: Any = None) -> dict[str, dict[str, Any] | None]:
    """The new reference kinds as overrides of the bench scenario (its own law), each drawing the scenario's own
    sinusoid (the article's sin t on fig1) so that the arm, the law and MuJoCo do the same work and only the
    evaluator differs (a different motion changes the physics' cost by more than the 3 % measured: contacts, the
    law's activity): a five-harmonic Fourier series whose first harmonic is that sinusoid (A sin(w t + phi) + c is
    a = A w cos(phi), b = -A w sin(phi) at w_f = w; exact when every moving joint shares w), the replay of it
    sampled at 100 Hz from a CSV, and waypoints through it every 0.1 s, passed through (the velocity rule); with
    ``base`` (the loaded bench scenario) also a Cartesian circle (:func:`cartesian_trajectory`)."""
    from tvblf_cli.scenario.types import joint_array
    from tvblf_cli.tasks import reference

    csv = folder / "bench_motion.csv"
    t = np.arange(0.0, duration + 0.01, 0.01)
    np.savetxt(csv, np.column_stack([t, reference.sample(trajectory, t, n)[0]]), delimiter=",",
               header="time," + ",".join(f"q{i}" for i in range(n)))
    tw = np.round(np.arange(0.0, duration + 0.1, 0.1), 12)
    A, w = joint_array(trajectory.amplitude, n), joint_array(trajectory.frequency, n)
    phi, c = joint_array(trajectory.phase, n), joint_array(trajectory.offset, n)
    moving = (A != 0) & (w != 0)
    wf = float(np.abs(w[moving][0])) if moving.any() else 1.0
    a = np.where(moving, A * w * np.cos(phi), 0.0)
    b = np.where(moving, -A * w * np.sin(phi), 0.0)
    zeros = [0.0] * 4
    return {
        "sinusoid": None,  # the scenario's own
        "waypoints": {"kind": "waypoints", "points": reference.sample(trajectory, tw, n)[0].tolist(),
                      "times": tw.tolist(), "rest": False},
        "fourier": {"kind": "fourier", "base_frequency": wf, "a": [[float(x)] + zeros for x in a],
                    "b": [[float(x)] + zeros for x in b], "offset": c.tolist()},
        "file": {"kind": "file", "path": str(csv)},
        **({"cartesian": cartesian_trajectory(base, duration)} if base is not None and base.arm.n >= 6 else {}),
    }


def _reference_eval_ns(kind: int, P: np.ndarray, n: int, dt: float, calls: int = 200_000,
                       span: int = 0) -> float:
    """Nanoseconds per compiled reference.evaluate call at monotone times dt apart (the loop's pattern), the
    minimum of 5 runs: the evaluator's own cost, free of the physics' noise. ``span`` > 0: the times wrap after
    that many steps (the timed run's length), so that every call falls inside the table a run of that length
    reads, not in the cheap hold after its last knot (one backward jump per wrap: a bisection)."""
    from numba import njit

    from tvblf_cli.tasks import reference

    @njit(cache=False)
    def go(kind, P, dt, calls, span, q, dq, ddq, dddq):  # type: ignore[no-untyped-def]
        acc = 0.0
        for k in range(calls):
            reference.evaluate(kind, P, (k % span) * dt, q, dq, ddq, dddq)
            acc += q[0]
        return acc

    out = [np.zeros(n) for _ in range(4)]
    span = span if span > 0 else calls
    go(kind, P.copy(), dt, 10, span, *out)
    best = np.inf
    for _ in range(5):
        Pc = P.copy()
        t0 = time.perf_counter()
        go(kind, Pc, dt, calls, span, *out)
        best = min(best, time.perf_counter() - t0)
    return best / calls * 1e9


def reference_costs(opts: BenchOptions, n_steps: int, log: Callable[[str], None]) -> dict[str, Any]:
    """Each reference kind against the sinusoid: the scenario's own law, logged, interleaved repeat by repeat."""
    base = _load(opts.scenario, [])
    dt = base.scenario.simulation.timestep
    out: dict[str, Any] = {}
    with tempfile.TemporaryDirectory(prefix="tvblf-bench-ref-") as tmp:
        folder = Path(tmp)
        kinds = reference_trajectories(base.scenario.trajectory, base.arm.n, n_steps * dt, folder, base)
        scen = {kind: _load(opts.scenario, [f"duration={n_steps * dt!r}"]
                            + ([f"trajectory={json.dumps(traj)}"] if traj is not None else []))
                for kind, traj in kinds.items()}
        samples: dict[str, list[float]] = {kind: [] for kind in scen}
        statuses: dict[str, str] = {}
        for loaded in scen.values():
            closed_loop_step(loaded, folder)  # warm-up
        for r in range(opts.repeats):
            log(f"references: repeat {r + 1}/{opts.repeats}")
            for kind, loaded in scen.items():
                timed = closed_loop_step(loaded, folder)
                samples[kind].append(timed["wall"])
                statuses[kind] = timed["status"] if timed["steps"] >= n_steps else f"{timed['status']} after {timed['steps']} steps"
        from tvblf_cli.tasks import reference

        evals, sizes = {}, {}
        for kind, loaded in scen.items():
            code, P = reference.pack(loaded.scenario.trajectory, base.arm.n)
            evals[kind] = _reference_eval_ns(code, P, base.arm.n, dt, span=n_steps)
            sizes[kind] = int(P.nbytes)
    sin = min(samples["sinusoid"])
    for kind, s in samples.items():
        # the evaluator's extra cost per step (one evaluation per control update and logged row, here every
        # step) over the sinusoid's, relative to the logged step: the ratio the physics' noise cannot blur
        extra = (evals[kind] - evals["sinusoid"]) * 1e-9 / sin
        out[kind] = {"log_step_us": min(s) * 1e6, "ratio_to_sinusoid": min(s) / sin,
                     "median_ratio_to_sinusoid": float(np.median(s) / np.median(samples["sinusoid"])),
                     "eval_ns": evals[kind], "eval_ratio_to_sinusoid": 1.0 + extra, "table_bytes": sizes[kind],
                     "status": statuses.get(kind, "")}
    return out


def _child_rusage(cmd: list[str], env: dict[str, str] | None = None) -> tuple[int, float, float, str]:
    """Run ``cmd``; return (exit code, wall s, peak RSS MB of that child alone, stderr)."""
    code, wall, _, rss, err = _child_usage(cmd, env)
    return code, wall, rss, err


_PEAK_WRAPPER = r"""
import atexit, runpy, sys
out = sys.argv.pop(1)
def _peak():
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmHWM:"):
                with open(out, "w") as f:
                    f.write(line.split()[1])
atexit.register(_peak)
sys.argv[0] = "tvblf"
runpy.run_module("tvblf_cli", run_name="__main__", alter_sys=True)
"""


def tvblf_peak_rss(args: list[str], cwd: str | Path | None = None) -> tuple[int, float, float, str]:
    """``tvblf ARGS`` in a child process: (exit code, wall s, that process's own peak RSS in MB, stderr).

    Not ``ru_maxrss`` from ``wait4``: on Linux a child's maximum RSS includes what its parent had resident when it
    forked (the child runs in the parent's memory until it execs), so a large parent, such as this benchmark after
    its in-process runs or a test runner, hid the child's own peak. The child reports ``VmHWM`` from
    ``/proc/self/status`` at exit instead (the peak of its own address space after exec)."""
    if not Path("/proc/self/status").exists():  # pragma: no cover - not Linux: the rusage figure, flagged by name
        code, wall, rss, err = _child_rusage([sys.executable, "-m", "tvblf_cli", *args])
        return code, wall, rss, err
    with tempfile.TemporaryDirectory(prefix="tvblf-peak-") as tmp:
        out = Path(tmp) / "vmhwm"
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "-c", _PEAK_WRAPPER, str(out), *args], capture_output=True, text=True,
                              cwd=cwd)
        wall = time.perf_counter() - t0
        kb = float(out.read_text()) if out.exists() else float("nan")
    return proc.returncode, wall, kb / 1024.0, proc.stderr


def _child_usage(cmd: list[str], env: dict[str, str] | None = None) -> tuple[int, float, float, float, str]:
    """Run ``cmd``; return (exit code, wall s, CPU s (user + system), peak RSS MB of that child alone, stderr)."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env)
    assert proc.stderr is not None
    # wait4 reports the resource use of exactly this child (RUSAGE_CHILDREN would be the max over all children).
    err = proc.stderr.read()
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    proc.returncode = os.waitstatus_to_exitcode(status)
    rss_kb = usage.ru_maxrss  # kilobytes on Linux
    if sys.platform == "darwin":  # pragma: no cover - bytes on macOS
        rss_kb /= 1024
    return proc.returncode, wall, usage.ru_utime + usage.ru_stime, rss_kb / 1024.0, err


def _tvblf_cmd(*args: str) -> list[str]:
    return [sys.executable, "-m", "tvblf_cli", *args]


def whole_process(opts: BenchOptions) -> dict[str, Any]:
    """Wall time of ``tvblf run SCENARIO`` as a process, warm caches (one unmeasured run first)."""
    with tempfile.TemporaryDirectory(prefix="tvblf-bench-") as tmp:
        args = ["run", str(opts.scenario), "--out", tmp, "--quiet"]
        walls = []
        rss = 0.0
        # The JIT cache on disk is warm already (this process loaded it); the first full-mode run also warms the
        # operating system's file caches and is not counted.
        for r in range(opts.process_repeats + (0 if opts.quick else 1)):
            code, wall, peak, err = tvblf_peak_rss(args)
            if code != 0:
                raise ScenarioError(f"{opts.scenario}: tvblf run failed (exit {code}): {err.strip()[-300:]}")
            if r > 0 or opts.quick:
                walls.append(wall)
                rss = max(rss, peak)
        log_path = next(Path(tmp).glob("*.h5"))
        from tvblf_cli.logs import read_log

        attrs = read_log(log_path, datasets=["time"]).attrs
    return {"process_s": min(walls), "process_s_all": walls, "process_peak_rss_mb": rss,
            "in_log_wall_time_s": float(attrs.get("wall_time_s", float("nan")))}


def process_marginal(opts: BenchOptions, log: Callable[[str], None] = lambda s: None) -> dict[str, Any]:
    """What one more simulated step costs the whole ``tvblf run`` process, summary and full logging included: the
    difference between a long and a short run (``marginal_durations``) as child processes, per extra step, next to
    the bare ``mj_step`` loop timed in this process in the same repeat (issue 18). Per ``log_every`` of
    ``marginal_log_every``: per repeat, (long run - short run) per extra step against the mean of the bare step
    timed just before and just after; the median over the repeats (wall time, and CPU time of the children), the
    bare step's median drift within a repeat, and the ratio of the minima."""
    import statistics

    short, long_ = opts.marginal_durations
    base = _load(opts.scenario, [])
    dt = base.scenario.simulation.timestep
    extra_steps = round((long_ - short) / dt)
    bare_loaded = _load(opts.scenario, [f"duration={min(short, 20.0)!r}"])
    bare_n = min(bare_loaded.scenario.n_steps, 100_000)
    out: dict[str, Any] = {"durations_s": [short, long_], "extra_steps": extra_steps, "by_log_every": {}}
    with tempfile.TemporaryDirectory(prefix="tvblf-bench-") as tmp:
        def once(duration: float, every: int) -> tuple[float, float]:
            cmd = _tvblf_cmd("run", str(opts.scenario), f"duration={duration!r}", f"simulation.log_every={every}",
                             "--out", tmp)  # not --quiet: the summary is part of what a user pays for
            code, wall, cpu, _, err = _child_usage(cmd)
            if code != 0:
                raise ScenarioError(f"{opts.scenario}: tvblf run failed (exit {code}): {err.strip()[-300:]}")
            return wall, cpu

        for every in opts.marginal_log_every:
            once(short, every)  # warm: the file system and the JIT cache of this variant
            rows = []
            for r in range(opts.marginal_repeats):
                log(f"whole process, log_every {every}: repeat {r + 1}/{opts.marginal_repeats}")
                before = bare_step(bare_loaded, bare_n)
                (w1, c1), (w2, c2) = once(short, every), once(long_, every)
                after = bare_step(bare_loaded, bare_n)
                bare_wall, bare_cpu = (before[0] + after[0]) / 2, (before[1] + after[1]) / 2
                rows.append({"bare_us": bare_wall * 1e6, "bare_cpu_us": bare_cpu * 1e6,
                             "bare_drift": abs(before[0] - after[0]) / min(before[0], after[0]),
                             "marginal_us": (w2 - w1) / extra_steps * 1e6,
                             "marginal_cpu_us": (c2 - c1) / extra_steps * 1e6,
                             "ratio": (w2 - w1) / extra_steps / bare_wall,
                             "cpu_ratio": (c2 - c1) / extra_steps / bare_cpu, "short_s": w1, "long_s": w2,
                             "short_cpu_s": c1, "long_cpu_s": c2})
            # Each repeat pairs the two runs with the mean of a bare loop timed just before and just after them, so
            # a change of the machine's speed between repeats (load, the VM's CPU share: even CPU time varies by
            # half here, and on the AMD machine the same bare loop moves between 3.0 and 4.3 us a step every ~60 ms)
            # hits both sides; the median over repeats is the figure, and the bare loop's drift within a repeat
            # (before against after) says how far to trust it. The difference of the minima over repeats is given beside it
            # (the cost of the code when nothing else ran, but a 20 s run's fixed ~1.3 s varies by +-0.2 s, which
            # is +-1 us over 180 000 steps).
            short_wall, long_wall = min(x["short_s"] for x in rows), min(x["long_s"] for x in rows)
            short_cpu, long_cpu = min(x["short_cpu_s"] for x in rows), min(x["long_cpu_s"] for x in rows)
            bare_wall, bare_cpu = min(x["bare_us"] for x in rows), min(x["bare_cpu_us"] for x in rows)
            out["by_log_every"][str(every)] = {
                "repeats": rows,
                "ratio": statistics.median(x["ratio"] for x in rows),
                "cpu_ratio": statistics.median(x["cpu_ratio"] for x in rows),
                "marginal_us": statistics.median(x["marginal_us"] for x in rows),
                "marginal_cpu_us": statistics.median(x["marginal_cpu_us"] for x in rows),
                "bare_drift": statistics.median(x["bare_drift"] for x in rows),
                "short_s_min": short_wall, "long_s_min": long_wall, "bare_us_min": bare_wall,
                "bare_cpu_us_min": bare_cpu,
                "ratio_of_minima": (long_wall - short_wall) / extra_steps * 1e6 / bare_wall,
                "cpu_ratio_of_minima": (long_cpu - short_cpu) / extra_steps * 1e6 / bare_cpu,
            }
    return out


_PHASES_SCRIPT = r"""
import json, sys, time
t = {"start": time.perf_counter()}
import tvblf_cli.cli
t["import_cli"] = time.perf_counter()
from tvblf_cli.scenario import load_scenario
t["import_scenario"] = time.perf_counter()
import tvblf_cli.sim.driver as S
t["import_simulate"] = time.perf_counter()
loaded = load_scenario(sys.argv[1])
t["load_scenario"] = time.perf_counter()
plant = S.build_plant(loaded.scenario)
t["build_plant"] = time.perf_counter()
from tvblf_cli.logs import LogWriter
import pathlib
out = pathlib.Path(sys.argv[2]) / "phases.h5"
one = S.build_plant(load_scenario(sys.argv[1], ["duration=0.001"]).scenario)
w = LogWriter(out, S.log_columns(one)); S.simulate(one, w); w.abort()
t["jit_cache_load"] = time.perf_counter()
w = LogWriter(out, S.log_columns(plant)); S.simulate(plant, w)
t["simulate"] = time.perf_counter()
w.set_attrs(S.provenance(loaded)); w.finish()
t["provenance_and_close"] = time.perf_counter()
keys = list(t)
print(json.dumps({k: t[k] - t[p] for p, k in zip(keys, keys[1:])}))
"""


def startup_phases(opts: BenchOptions) -> dict[str, float]:
    """Where a fresh process spends its time before, during and after the loop (seconds per phase)."""
    with tempfile.TemporaryDirectory(prefix="tvblf-bench-") as tmp:
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", "pass"], check=True)
        interpreter = time.perf_counter() - t0
        out = subprocess.run([sys.executable, "-c", _PHASES_SCRIPT, str(opts.scenario), tmp], capture_output=True,
                             text=True, check=False)
        if out.returncode != 0:
            raise ScenarioError(f"{opts.scenario}: start-up measurement failed: {out.stderr.strip()[-300:]}")
    phases = json.loads(out.stdout.strip().splitlines()[-1])
    return {"python_interpreter": interpreter, **phases}


def long_run_memory(opts: BenchOptions) -> dict[str, Any]:
    """Peak RSS of ``tvblf run`` at ``long_duration`` (log_every ``long_log_every``), and of a 1/60 as long run."""
    res: dict[str, Any] = {"duration_s": opts.long_duration, "log_every": opts.long_log_every}
    with tempfile.TemporaryDirectory(prefix="tvblf-bench-") as tmp:
        for label, duration in (("short", opts.long_duration / 60.0), ("long", opts.long_duration)):
            out = Path(tmp) / label
            code, wall, peak, err = tvblf_peak_rss(["run", str(opts.scenario), f"duration={duration!r}",
                                                    f"simulation.log_every={opts.long_log_every}", "--out", str(out)])
            # (with its summary: not --quiet)
            if code not in (0, 3):
                raise ScenarioError(f"{opts.scenario}: long run failed (exit {code}): {err.strip()[-300:]}")
            files = list(out.glob("*.h5"))
            res[f"{label}_duration_s"] = duration
            res[f"{label}_peak_rss_mb"] = peak
            res[f"{label}_wall_s"] = wall
            res[f"{label}_exit_code"] = code
            res[f"{label}_log_mb"] = files[0].stat().st_size / 1e6 if files else 0.0
    res["peak_rss_mb"] = res["long_peak_rss_mb"]
    res["growth_mb"] = res["long_peak_rss_mb"] - res["short_peak_rss_mb"]
    return res


def machine_info() -> dict[str, Any]:
    import h5py
    import mujoco
    import numba
    import numpy

    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:  # pragma: no cover - not Linux
        pass
    return {
        "cpu": cpu,
        "cpus": os.cpu_count(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "mujoco": mujoco.__version__,
        "numba": numba.__version__,
        "numpy": numpy.__version__,
        "h5py": h5py.__version__,
    }


def _load_average() -> list[float]:
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:  # pragma: no cover
        return []


def check_targets(res: dict[str, Any]) -> list[dict[str, Any]]:
    """The issue's targets, each with the measured value, its limit and whether it is met."""
    out: list[dict[str, Any]] = []

    def add(name: str, value: float, limit: float) -> None:
        out.append({"target": name, "value": value, "limit": limit, "met": bool(value <= limit)})

    ctl = res["controllers"]
    main_kind = res["scenario_controller"]
    if main_kind in ctl:
        add(f"{main_kind} loop with logging / bare mj_step", ctl[main_kind]["log_ratio"], TARGET_RATIO_LOG)
        add(f"{main_kind} loop without logging / bare mj_step", ctl[main_kind]["nolog_ratio"], TARGET_RATIO_NOLOG)
    for kind, row in ctl.items():
        if kind not in PYTHON_LAWS:
            add(f"{kind} loop with logging / bare mj_step", row["log_ratio"], TARGET_RATIO_ANY_KIND)
    for plugin, builtin in PLUGIN_PAIRS.items():
        if plugin in ctl and builtin in ctl:
            add(f"{plugin} (compiled law file) / {builtin} (built-in), with logging",
                ctl[plugin]["log_step_us"] / ctl[builtin]["log_step_us"], TARGET_PLUGIN_VS_BUILTIN)
    for plugin in PYTHON_LAWS:
        if plugin in ctl:
            add(f"{plugin} (plain-Python law file) loop with logging / bare mj_step", ctl[plugin]["log_ratio"],
                TARGET_PYTHON_LAW)
    if main_kind in ctl:
        add("simulated part of the scenario (s)", res["scenario_simulated_s"], TARGET_SIM_S)
    if main_kind in ctl:
        add(f"{main_kind}: streamed run summary / logged step", ctl[main_kind]["log_summary_share"],
            TARGET_SUMMARY_SHARE)
    if "process" in res:
        add("tvblf run as a whole process, warm caches (s)", res["process"]["process_s"], TARGET_PROCESS_S)
    for kind, row in res.get("references", {}).items():
        if kind != "sinusoid":
            add(f"trajectory {kind} / sinusoid, logged step ({main_kind}): evaluator cost added to the step",
                row["eval_ratio_to_sinusoid"], TARGET_REFERENCE_RATIO)
    for every, row in res.get("marginal", {}).get("by_log_every", {}).items():
        limit = TARGET_PROCESS_RATIO.get(int(every))
        if limit is not None:
            add(f"tvblf run process, marginal step (log_every {every}) / bare mj_step", row["ratio"], limit)
    if "memory" in res:
        add(f"peak RSS of a {res['memory']['duration_s']:g} s run, log_every {res['memory']['log_every']} (MB)",
            res["memory"]["peak_rss_mb"], TARGET_PEAK_RSS_MB)
    return out


def run_bench(opts: BenchOptions, log: Callable[[str], None] = lambda s: None) -> dict[str, Any]:
    """Measure everything; return one JSON-serialisable dict (printed by the CLI, written by --json)."""
    if not opts.scenario.exists():
        raise ScenarioError(f"{opts.scenario}: no such file (give a scenario with --scenario)")
    base = _load(opts.scenario, [])
    n_steps = opts.steps or base.scenario.n_steps
    res: dict[str, Any] = {
        "tvblf_bench_version": 1,
        "quick": opts.quick,
        "machine": machine_info(),
        "load_average_before": _load_average(),
        "scenario": str(opts.scenario),
        "scenario_controller": base.scenario.controller.kind,
        "scenario_steps": base.scenario.n_steps,
        "timestep_s": base.scenario.simulation.timestep,
    }
    log("timing the bare step and every controller kind ...")
    res.update(controller_costs(opts, n_steps, log))
    log("timing each reference kind against the sinusoid ...")
    res["references"] = reference_costs(opts, n_steps, log)
    main = res["controllers"].get(res["scenario_controller"])
    if main is not None:
        # the whole simulated part of the scenario: its steps at the logged per-step cost, plus creating and closing
        # its log file (measured, not scaled, when the timed runs are shorter than the scenario)
        res["scenario_simulated_s"] = (main["log_step_us"] * 1e-6 * base.scenario.n_steps
                                       + (main["log_log_create_ms"] + main["log_log_close_ms"]) * 1e-3)
    log("timing tvblf run as a whole process ...")
    res["process"] = whole_process(opts)
    log("timing the whole process's marginal cost per step ...")
    res["marginal"] = process_marginal(opts, log)
    res["startup"] = startup_phases(opts)
    if opts.memory:
        log(f"peak memory of a {opts.long_duration:g} s run ...")
        res["memory"] = long_run_memory(opts)
    res["load_average_after"] = _load_average()
    res["targets"] = check_targets(res)
    return res
