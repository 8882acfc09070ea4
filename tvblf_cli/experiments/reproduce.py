"""`tvblf reproduce`: run every experiment of the article, check each claim, draw the figures, write a report.

The claims and the runs they need are data (scenarios/paper/claims.yaml, see :mod:`tvblf_cli.analysis.claims`). This
module only orchestrates: run the scenarios, evaluate the claims on the logs, plot, render, and write
``report.md`` and ``claims.json``.
"""

from __future__ import annotations

import contextlib
import json
import os
import platform
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from tvblf_cli.analysis.claims import (
    ClaimResult, ClaimsFile, SummarySpec, Window, dump_claims_json, evaluate, expand, load_claims,
)
from tvblf_cli.errors import Interrupted, SimulationDiverged, TvblfError
from tvblf_cli.logs import RunLog, read_log


@dataclass
class RunOutcome:
    name: str
    scenario: str
    path: Path | None
    status: str
    reason: str = ""
    duration: float | None = None
    quick: bool = False
    wall_s: float = 0.0
    expected_status: str = "completed"
    ended_at: float | None = None
    """Simulated time where the run stopped (s)."""
    overrides: list[str] = field(default_factory=list)
    """The claims file's overrides of the scenario (and --quick's), after its name."""

    @property
    def as_declared(self) -> bool:
        return self.status == self.expected_status


@dataclass
class SummaryTable:
    """Per run, each metric of its worst joint (:func:`tvblf_cli.analysis.metrics.worst_joint`)."""

    spec: SummarySpec
    rows: dict[str, dict[str, float]]


@dataclass
class Reproduction:
    out: Path
    runs: dict[str, RunOutcome]
    results: list[ClaimResult]
    figures: dict[str, list[Path]] = field(default_factory=dict)
    figure_errors: list[str] = field(default_factory=list)
    wall_s: float = 0.0
    quick: bool = False
    claims_path: Path | None = None
    summary: SummaryTable | None = None

    @property
    def all_completed(self) -> bool:
        """Every run ended as its claims file declares (completed, unless declared to diverge)."""
        return all(r.as_declared for r in self.runs.values())

    @property
    def changed(self) -> list[ClaimResult]:
        return [r for r in self.results if not r.as_expected]

    @property
    def ok(self) -> bool:
        return self.all_completed and not self.changed and not self.figure_errors


def slice_log(log: RunLog, start: float, end: float | None) -> RunLog:
    """The rows of ``log`` with start <= t <= end (a view for metrics over a window)."""
    t = log.time
    mask = t >= start - 1e-12
    if end is not None:
        mask &= t <= end + 1e-12
    data = {k: v[mask] for k, v in log.data.items()}
    return RunLog(log.path, log.attrs, data, log.dataset_attrs)


def _metric_lookup(logs: dict[str, RunLog],
                   durations: dict[str, float] | None = None) -> Callable[[str, str, Window], np.ndarray]:
    from tvblf_cli.analysis import metrics

    cache: dict[tuple[str, float, float | None], dict[str, np.ndarray]] = {}

    def metric_of(run: str, metric: str, window: Window) -> np.ndarray:
        start, end = window.bounds((durations or {}).get(run))
        key = (run, start, end)
        if key not in cache:
            log = logs.get(run)
            if log is None:
                raise TvblfError(f"claims: run {run!r} has no log (it failed to start)")
            part = slice_log(log, start, end)
            if len(part.time) == 0:
                raise TvblfError(f"claims: run {run!r} has no rows in t in [{start}, {end}]")
            # the flange's metrics (one value per run) as length-1 arrays: a claim reads them as one "joint"
            task = {k: np.array([v]) for k, v in metrics.task_metrics(part, after=start).items()}
            cache[key] = {**metrics.all_metrics(part, after=start), **task}
        values = cache[key]
        if metric not in values:
            raise TvblfError(f"claims: unknown metric {metric!r} (known: {', '.join(sorted(values))})")
        return np.asarray(values[metric], dtype=float)

    return metric_of


def run_all(spec: ClaimsFile, claims_path: Path, out: Path, quick: bool,
            progress: Callable[[str], None] | None = None,
            jobs: int | None = None) -> tuple[dict[str, RunOutcome], dict[str, RunLog]]:
    """Every run of the claims file, in ``jobs`` worker processes (default: one per core; the runs are independent).
    Every scenario is loaded (and so checked) before the first run starts; the outcomes and logs are in the claims
    file's order, whichever run ended first."""
    from tvblf_cli.scenario import load_scenario

    runs_dir = out / "runs"
    planned: list[tuple[str, Any, str, list[str], bool]] = []
    for name, rs in spec.runs.items():
        scenario_path = (claims_path.parent / rs.scenario).resolve()
        overrides = [f"name={name}", *rs.overrides]
        use_quick = quick and (rs.quick_duration is not None or bool(rs.quick_overrides))
        if quick and rs.quick_duration is not None:
            overrides.append(f"duration={rs.quick_duration}")
        if quick:
            overrides += rs.quick_overrides
        planned.append((name, load_scenario(scenario_path, overrides), str(scenario_path), overrides, use_quick))
    # every claim against these runs' arms and durations, before anything runs or is written over
    from tvblf_cli.analysis.claims import precheck

    precheck(spec, claims_path, {name: (len(loaded.arm.joints) if loaded.arm is not None else 7,
                                        float(loaded.scenario.duration)) for name, loaded, *_ in planned})
    ended = run_parallel([p[1] for p in planned], runs_dir, jobs, progress)
    outcomes: dict[str, RunOutcome] = {}
    logs: dict[str, RunLog] = {}
    for (name, loaded, scenario_path, overrides, use_quick), (status, reason, path, wall) in zip(planned, ended):
        logs[name] = read_log(path)
        t = logs[name].time
        outcomes[name] = RunOutcome(name, scenario_path, path, status, reason, loaded.scenario.duration, use_quick,
                                    wall, spec.runs[name].status, float(t[-1]) if len(t) else 0.0, overrides[1:])
    return outcomes, logs


_PLANNED: list[Any] = []
"""The loaded scenarios of the current :func:`run_parallel`, inherited by its forked workers."""


def _cost(loaded: Any) -> float:
    """Physics steps: what a run's wall time goes with (the dearest are started first)."""
    return float(loaded.scenario.duration) / float(loaded.scenario.simulation.timestep)


def _run_one(index: int, runs_dir: Path) -> tuple[str, str, str, float, str, int]:
    """One run in a worker: (status, reason, log path, wall s, error class, signal). A user error or an
    interruption comes back as values (their exceptions do not all survive pickling), a bug as itself."""
    from tvblf_cli.sim.driver import run

    loaded = _PLANNED[index]
    started = time.perf_counter()
    path = runs_dir / f"{loaded.scenario.name}.h5"
    try:
        result = run(loaded, runs_dir)
        return result.status, result.reason, str(result.path), time.perf_counter() - started, "", 0
    except Interrupted as exc:
        return "interrupted", str(exc), str(exc.path or path), time.perf_counter() - started, "Interrupted", \
            exc.exit_code - 128
    except SimulationDiverged as exc:
        return "diverged", str(exc), str(exc.path or path), time.perf_counter() - started, "", 0
    except TvblfError as exc:
        return "failed", str(exc), str(path), time.perf_counter() - started, "TvblfError", exc.exit_code


def run_parallel(loaded: list[Any], runs_dir: Path, jobs: int | None = None,
                 progress: Callable[[str], None] | None = None) -> list[tuple[str, str, Path, float]]:
    """Simulate each loaded scenario into ``runs_dir``: (status, reason, log path, wall s) per scenario, in order.

    Raises:
        Interrupted: SIGINT/SIGTERM (each run stopped keeps its log, status 'interrupted').
        TvblfError: a run refused to start (its message, as a serial run would say it).
    """
    import multiprocessing
    import signal
    from concurrent.futures import FIRST_EXCEPTION, ProcessPoolExecutor, wait

    from tvblf_cli.figures.pool import default_workers

    workers = max(1, min(default_workers() if jobs is None else jobs, len(loaded)))
    results: list[tuple[str, str, str, float, str, int] | None] = [None] * len(loaded)
    order = sorted(range(len(loaded)), key=lambda i: -_cost(loaded[i]))
    _PLANNED[:] = loaded
    if progress:
        progress(f"{len(loaded)} runs in {workers} worker process{'es' if workers > 1 else ''}")
    try:
        if workers == 1 or "fork" not in multiprocessing.get_all_start_methods():
            for i in order:
                results[i] = _run_one(i, runs_dir)
                _raise_for(results[i])  # type: ignore[arg-type]
        else:
            # Workers are forked with SIGINT ignored until a run installs its own handler (sim/driver.py): Ctrl-C,
            # sent to the whole process group, stops each run at its next chunk and keeps its log.
            old = signal.signal(signal.SIGINT, signal.SIG_IGN)
            try:
                pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork"))
                futures = {pool.submit(_run_one, i, runs_dir): i for i in order}
            finally:
                signal.signal(signal.SIGINT, old)
            try:
                pending = set(futures)
                while pending:
                    finished, pending = wait(pending, return_when=FIRST_EXCEPTION)
                    for fut in finished:
                        i = futures[fut]
                        results[i] = fut.result()
                        if progress:
                            progress(f"run {loaded[i].scenario.name} {results[i][0]} "  # type: ignore[index]
                                     f"({results[i][3]:.1f} s)")  # type: ignore[index]
                        _raise_for(results[i])  # type: ignore[arg-type]
            except BaseException as exc:
                if isinstance(exc, KeyboardInterrupt):
                    for proc in list(getattr(pool, "_processes", {}).values()):
                        with contextlib.suppress(OSError):  # a worker not reached by the group's Ctrl-C
                            os.kill(proc.pid, signal.SIGINT)
                pool.shutdown(wait=True, cancel_futures=True)
                if isinstance(exc, KeyboardInterrupt):
                    raise Interrupted("reproduction interrupted by SIGINT; the runs stopped keep their logs in "
                                      f"{runs_dir}", signal.SIGINT) from None
                raise
            pool.shutdown(wait=True)
    finally:
        _PLANNED.clear()
    return [(r[0], r[1], Path(r[2]), r[3]) for r in results]  # type: ignore[index]


def _raise_for(result: tuple[str, str, str, float, str, int]) -> None:
    """A run that was interrupted or refused: the error the serial reproduction raised."""
    status, reason, path, _wall, error, code = result
    if error == "Interrupted":
        raise Interrupted(reason, code, Path(path))
    if error == "TvblfError":
        err = TvblfError(reason)
        err.exit_code = code
        raise err


def reproduce(out: str | Path = "outputs/reproduction", quick: bool = False, claims_file: Path | None = None,
              figures: bool = True, progress: Callable[[str], None] | None = None,
              jobs: int | None = None) -> Reproduction:
    """Run the article's experiments, evaluate its claims and write the report. Never raises for a claim that
    changed: the returned :class:`Reproduction` says so (``ok``). The runs, and then the figures, are drawn in
    ``jobs`` worker processes (default: one per core)."""
    from tvblf_cli.logs import check_writable

    started = time.perf_counter()
    out = Path(out)
    if claims_file is not None:
        claims_path = Path(claims_file)
    else:
        from tvblf_cli.paths import paper_dir

        claims_path = paper_dir("pass --claims FILE") / "claims.yaml"
    spec = load_claims(claims_path)
    check_writable(out)
    outcomes, logs = run_all(spec, claims_path, out, quick, progress, jobs)
    durations = {k: float(o.duration) for k, o in outcomes.items() if o.duration is not None}
    metric_of = _metric_lookup(logs, durations)

    def status_of(run: str) -> tuple[str, float]:
        return outcomes[run].status, outcomes[run].ended_at or 0.0

    results = [evaluate(claim, metric_of, status_of, durations.get) for claim in expand(spec)]  # type: ignore[arg-type]
    rep = Reproduction(out, outcomes, results, quick=quick, claims_path=claims_path)
    if spec.summary is not None:
        rep.summary = summarise(spec.summary, logs, durations)
    if figures:
        _make_figures(rep, logs, progress, figure_sets(spec), drag_frames=spec.figures is None, jobs=jobs)
    rep.wall_s = time.perf_counter() - started
    write_report(rep)
    return rep


# ---------------------------------------------------------------------------------------------------------------
# Figures (the article's, from our logs)

FIGURE_SETS: tuple[tuple[Any, ...], ...] = (
    ("fig1", ("fig1_tracking",), "Fig. 1: the proposed law tracking sin t"),
    ("fig2", ("fig1_tracking", "fig2_unconstrained"), "Fig. 2: proposed vs unconstrained NN control"),
    ("fig3", ("fig1_tracking", "fig3_no_sat"), "Fig. 3: with and without the saturation term"),
    ("fig5", ("fig5_drag",), "Figs. 4-5: reference and tracking during the 10 kg drag"),
    ("tight", ("tight_envelope_tvblf", "tight_envelope_nn"), "A binding envelope: proposed vs unconstrained"),
    ("fig5_models", ("fig5_drag", "fig5_drag_body"), "Fig. 5: the drag as a force and as a body",
     ("position_error", "velocity_error", "torque")),
    ("fig5_gazebo", ("fig5_gazebo", "fig5_gazebo_body"), "Fig. 5 under Gazebo's conditions, both drag models",
     ("velocity_error", "torque")),
)
"""(folder, runs, title[, figure names]): all of tvblf plot's figures unless names are given."""


FigureSets = tuple[tuple[str, tuple[str, ...], str, "tuple[str, ...] | None"], ...]


def figure_sets(spec: ClaimsFile) -> FigureSets:
    """(key, runs, title, figure names or None for all): the claims file's own sets, or the article's."""
    if spec.figures is None:
        from tvblf_cli.figures.files import ARTICLE_FIGURES

        return tuple((key, runs, title, names[0] if names else ARTICLE_FIGURES)
                     for key, runs, title, *names in FIGURE_SETS)
    return tuple((key, tuple(fs.runs), fs.title, None if fs.figures is None else tuple(fs.figures))
                 for key, fs in spec.figures.items())


def summarise(spec: SummarySpec, logs: dict[str, RunLog],
              durations: dict[str, float] | None = None) -> SummaryTable:
    """The summary table: constraint metrics over [0, window end], the others over the window (a window in fractions
    of the run is resolved per run)."""
    from tvblf_cli.analysis import metrics

    rows: dict[str, dict[str, float]] = {}
    for name, log in logs.items():
        start, end = spec.window.bounds((durations or {}).get(name, float(log.time[-1]) if len(log.time) else 0.0))
        part = slice_log(log, 0.0, end)
        values = {**metrics.all_metrics(part, after=start),
                  **{k: np.array([v]) for k, v in metrics.task_metrics(part, after=start).items()}}
        rows[name] = {m: float(np.nanmin(values[m]) if metrics.worst_joint(m) == "min" else np.nanmax(values[m]))
                      if np.isfinite(values[m]).any() else float("nan") for m in spec.metrics}
    return SummaryTable(spec, rows)


def _make_figures(rep: Reproduction, logs: dict[str, RunLog], progress: Callable[[str], None] | None,
                  sets: FigureSets, drag_frames: bool = True, jobs: int | None = None) -> None:
    """Every figure of every set, drawn in parallel (figures.pool); a set whose figure fails is reported in the
    verdict, not hidden, and the others are still drawn."""
    import dataclasses

    from tvblf_cli import figures
    from tvblf_cli.figures.pool import FigureJob, draw_all
    from tvblf_cli.logs import check_writable

    run_sets: list[list[Any]] = []
    figure_jobs: list[FigureJob] = []
    keys: list[str] = []
    style = dataclasses.replace(figures.Style(), dpi=200)
    for key, runs, _title, names in sets:
        if not all(r in logs for r in runs):
            continue
        try:
            data = [figures.run_data(logs[r]) for r in runs]
            figures.label_runs(data)
            folder = rep.out / "figures" / key
            check_writable(folder)
        except Exception as exc:
            rep.figure_errors.append(f"{key}: {type(exc).__name__}: {exc}")
            continue
        for name in names or figures.FIGURES:
            figure_jobs.append(FigureJob(len(run_sets), name, folder, ("png",), style, 200))
            keys.append(key)
        run_sets.append(data)
    if progress:
        progress(f"figures: {len(figure_jobs)} in {len(run_sets)} sets")
    drawn = draw_all(run_sets, figure_jobs, jobs, keep_going=True)
    failed: set[str] = set()
    for key, paths in zip(keys, drawn):
        if isinstance(paths, Exception):
            if key not in failed:  # one line per set, as before: its first failing figure
                rep.figure_errors.append(f"{key}: {type(paths).__name__}: {paths}")
                failed.add(key)
            continue
        if key not in failed:
            rep.figures.setdefault(key, []).extend(paths)
    for key in failed:
        rep.figures.pop(key, None)
    if not drag_frames:
        return
    for key, run, times, stem, title in DRAG_FRAMES:
        log = logs.get(run)
        if log is None:
            continue
        if progress:
            progress(f"render {key}")
        try:
            from tvblf_cli.figures import render

            render.ensure_gl_backend()
            frames = render.render_frames(log, times)
            folder = rep.out / "frames"
            folder.mkdir(parents=True, exist_ok=True)
            paths = [render.save_png(f.image, folder / f"{stem}_t{f.time:07.3f}.png") for f in frames]
            strip = render.strip_figure(frames, title)
            paths.append(figures.save_figure(strip, rep.out / "figures" / f"fig6_{stem}_frames.png", "png", 200))
            rep.figures[key] = paths
        except Exception as exc:
            rep.figure_errors.append(f"render {key}: {type(exc).__name__}: {exc}")


DRAG_FRAME_TIMES = (2.0, 4.5, 9.0, 14.0)
"""Before the drag, its start, middle and end (the article's window is about [4.5, 14] s)."""
DRAG_BODY_FRAME_TIMES = (4.5, 5.5, 6.5, 14.0)
"""The same with the drag as a body: the box lies where it lay since t = 0 until the rope goes taut (~4.9 s), slides
about 1 m until ~6.9 s, and then lies still (the flange does not reach farther later in the window)."""
DRAG_FRAMES = (
    ("drag_frames", "fig5_drag", DRAG_FRAME_TIMES, "drag", "Drag experiment (cf. the article's Figs. 3 and 6)"),
    ("drag_body_frames", "fig5_drag_body", DRAG_BODY_FRAME_TIMES, "drag_body",
     "Drag experiment, the object as a body on a rope (cf. the article's Figs. 3 and 6)"),
)
"""(figures key, run, times, file stem, title) of the rendered frames."""


# ---------------------------------------------------------------------------------------------------------------
# Report


def _environment() -> dict[str, Any]:
    import h5py
    import mujoco
    import numba

    from tvblf_cli import __version__

    try:
        import pinocchio

        pin = pinocchio.__version__
    except ImportError:  # pragma: no cover
        pin = ""
    return {
        "tvblf": __version__,
        "mujoco": mujoco.__version__,
        "pinocchio": pin,
        "numpy": np.__version__,
        "numba": numba.__version__,
        "h5py": h5py.__version__,
        "python": platform.python_version(),
        "platform": platform.platform(),
        "cpus": os.cpu_count(),
    }


def _fmt(values: list[float]) -> str:
    return ", ".join(f"{v:.3g}" for v in values)


def write_report(rep: Reproduction) -> None:
    env = _environment()
    lines = ["# Reproduction report", ""]
    if rep.claims_path is not None:
        lines += [f"Claims: `{rep.claims_path}`", ""]
    n_ok = sum(r.verdict == "reproduced" for r in rep.results)
    declared = any(o.expected_status != "completed" for o in rep.runs.values())
    ran = ("all ended as declared" if declared else "all completed") if rep.all_completed else \
        ("NOT all ended as declared" if declared else "NOT all completed")
    lines.append(f"{n_ok} of {len(rep.results)} claims reproduced; "
                 f"{len(rep.changed)} verdict(s) differ from the recorded finding; runs {ran}.")
    if rep.quick:
        lines.append("")
        lines.append("**Quick mode**: shortened durations (see the run table); verdicts may differ from a full run.")
    lines += ["", "## Claims", ""]
    for r in rep.results:
        mark = "reproduced" if r.verdict == "reproduced" else "NOT reproduced"
        changed = "" if r.as_expected else f" — **changed** (recorded: {r.claim.expected})"
        lines.append(f"### {r.claim.id}: {mark}{changed}")
        lines.append("")
        lines.append(f"> {r.claim.words.strip()}")
        lines.append("")
        for c in r.results:
            lines.append(f"- {'PASS' if c.passed else 'FAIL'} `{c.text}`"
                         + (f" — value {c.value:.4g}" if c.value is not None else ""))
            for run, vals in c.measured.items():
                lines.append(f"  - {run}: {_fmt(vals)}")
        if r.claim.figure:
            lines.append(f"- figure: `{r.claim.figure}`")
        if r.claim.note:
            lines.append("")
            lines.append(r.claim.note.strip())
        lines.append("")
    if rep.summary is not None:
        lines += _summary_lines(rep.summary)
    lines += ["## Runs", "", "| run | scenario | duration (s) | status | wall (s) |", "|---|---|---|---|---|"]
    for o in rep.runs.values():
        dur = f"{o.duration:g}" + (" (quick)" if o.quick else "")
        status = o.status + (f": {o.reason}" if o.reason else "")
        if o.expected_status != "completed":
            status += f" (declared: {o.expected_status})"
        given = "".join(f" `{x}`" for x in o.overrides if not x.startswith("duration="))
        lines.append(f"| {o.name} | `{Path(o.scenario).name}`{given} | {dur} | {status} | {o.wall_s:.2f} |")
    lines += ["", "## Figures", ""]
    for key, paths in rep.figures.items():
        lines.append(f"- {key}: " + ", ".join(f"`{p.relative_to(rep.out)}`" for p in paths))
    for err in rep.figure_errors:
        lines.append(f"- error: {err}")
    lines += ["", "## Environment", ""]
    lines += [f"- {k}: {v}" for k, v in env.items()]
    lines.append(f"- wall time: {rep.wall_s:.1f} s")
    (rep.out / "report.md").write_text("\n".join(lines) + "\n")
    payload = {
        "quick": rep.quick,
        "all_runs_completed": rep.all_completed,
        "changed": [r.claim.id for r in rep.changed],
        "claims": dump_claims_json(rep.results),
        "runs": {k: {"scenario": v.scenario, "status": v.status, "reason": v.reason, "duration": v.duration,
                     "quick": v.quick, "log": str(v.path) if v.path else None} for k, v in rep.runs.items()},
        "figures": {k: [str(p) for p in v] for k, v in rep.figures.items()},
        "figure_errors": rep.figure_errors,
        "summary": None if rep.summary is None else {
            "window": rep.summary.spec.window.model_dump(),
            "rows": {run: {m: (v if np.isfinite(v) else None) for m, v in row.items()}
                     for run, row in rep.summary.rows.items()}},
        "environment": env,
        "wall_time_s": rep.wall_s,
    }
    (rep.out / "claims.json").write_text(json.dumps(payload, indent=2) + "\n")


def _summary_lines(table: SummaryTable) -> list[str]:
    from tvblf_cli.analysis.metrics import METRICS, TASK_METRICS

    spec = table.spec
    lines = ["## Summary", "",
             f"Worst joint per run (smallest margin, largest of every other metric); constraint metrics over the whole "
             f"run, the others over {spec.window.text()}.", ""]
    head = [f"{m} ({(METRICS.get(m) or TASK_METRICS[m]).unit})" for m in spec.metrics]
    lines += ["| run | " + " | ".join(head) + " |", "|---|" + "---|" * len(head)]
    for name, row in table.rows.items():
        lines.append(f"| {name} | " + " | ".join(f"{row[m]:.4g}" for m in spec.metrics) + " |")
    lines.append("")
    return lines
