"""`tvblf run`, `tvblf validate`, `tvblf schema`: simulate one scenario, check it, or print the schema."""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Callable, Optional

import typer

if TYPE_CHECKING:  # pragma: no cover
    from tvblf_cli.analysis.streaming import SummaryWatch

ScenarioArg = Annotated[Path, typer.Argument(help="Scenario YAML file", show_default=False)]
OverridesArg = Annotated[
    Optional[list[str]],
    typer.Argument(help="Overrides key.path=value (values parsed as YAML), e.g. duration=2 controller.k2=20",
                   show_default=False),
]


def _progress_callback(label: str) -> tuple[Callable[[int, int], None], Callable[[], None]]:
    """A progress bar that appears only once a run has taken more than a second of wall time (and on a terminal)."""
    started = time.perf_counter()
    state: dict[str, object] = {}

    def update(done: int, total: int) -> None:
        if "bar" not in state:
            if time.perf_counter() - started < 1.0 or not sys.stderr.isatty():
                return
            from rich.progress import BarColumn, Progress, TimeRemainingColumn, TextColumn

            bar = Progress(TextColumn(label), BarColumn(), TextColumn("{task.percentage:>3.0f}%"),
                           TimeRemainingColumn(), transient=True)
            bar.start()
            state["bar"] = bar
            state["task"] = bar.add_task(label, total=total)
        state["bar"].update(state["task"], completed=done)  # type: ignore[attr-defined]

    def close() -> None:
        if "bar" in state:
            state["bar"].stop()  # type: ignore[attr-defined]

    return update, close


def run(
    scenario: ScenarioArg,
    overrides: OverridesArg = None,
    out: Annotated[Path, typer.Option("--out", "-o", help="Output folder for <name>.h5")] = Path("outputs"),
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="Print only the log's path")] = False,
) -> None:
    """Simulate SCENARIO and write OUT/<name>.h5, then print a per-joint summary."""
    import signal

    from tvblf_cli.analysis.streaming import SummaryWatch
    from tvblf_cli.errors import Interrupted, TvblfError
    from tvblf_cli.scenario import load_scenario
    from tvblf_cli.sim.driver import run as run_scenario

    try:
        loaded = load_scenario(scenario, overrides or [])
    except KeyboardInterrupt:  # Ctrl-C while the scenario (and its arm file) is read
        raise Interrupted(f"{scenario}: interrupted while the scenario was loaded; nothing was written",
                          signal.SIGINT) from None
    for line in reference_warnings(loaded):
        typer.echo(f"warning: {line}", err=True)
    update, close = _progress_callback(loaded.scenario.name)
    watch = None if quiet else SummaryWatch()
    failure: TvblfError | None = None
    try:
        result_path = run_scenario(loaded, out, progress=update, watch=watch).path
    except KeyboardInterrupt:  # Ctrl-C while the model and the loop are compiled, before the log exists
        raise Interrupted("interrupted before the simulation started; nothing was written", signal.SIGINT) from None
    except TvblfError as exc:
        failure = exc
        written = getattr(exc, "path", None)
        if written is None:
            raise
        result_path = Path(written)
    finally:
        close()
    if watch is not None and watch.result is not None:
        _print_summary(watch)
    else:
        typer.echo(str(result_path))
    if failure is not None:
        raise failure


def _significant(value: float) -> str:
    """Four significant digits: a margin of a mrad funnel reads 0.0004213, not 0.000 (nor -0.000)."""
    return f"{value:.4g}"


def _print_summary(watch: "SummaryWatch") -> None:
    """The per-joint summary, from the rows as they streamed (analysis.streaming): the log is not read back."""
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    result, summary = watch.result, watch.summary
    assert result is not None and summary is not None
    attrs, path = result.attrs, result.path
    title = f"{attrs.get('scenario_name', path.stem)}  [{attrs.get('controller', '')}]  status: {result.status}"
    if summary.rows == 0:  # e.g. a non-finite torque at t = 0: nothing to summarise, the reason says why
        typer.echo(f"{title}\nlog: {path}  (0 rows)")
        if result.reason:
            typer.echo(f"reason: {result.reason}")
        return
    after, values, windows = summary.result()
    names = attrs.get("joint_names")
    joints = list(json.loads(names) if isinstance(names, str) else names or [f"joint{i + 1}" for i in range(summary.n)])
    table = Table(title=escape(title), title_justify="left")
    table.add_column("joint")
    # Units in brackets would be read as rich markup tags and vanish; escape them.
    table.add_column(escape(f"RMS |e1| (t>={after:g} s) [rad]"), justify="right")
    table.add_column(escape(f"max |e1| (t>={after:g} s) [rad]"), justify="right")
    table.add_column(escape("min margin [rad]"), justify="right")
    table.add_column(escape("max |tau| [N m]"), justify="right")
    for j, name in enumerate(joints):
        table.add_row(name, f"{values['rms_e1'][j]:.3e}", f"{values['max_e1'][j]:.3e}",
                      _significant(values['min_margin'][j]), f"{values['max_tau'][j]:.1f}")
    console = Console(width=110)
    console.print(table)
    _print_disturbance_windows(console, windows, joints, after)
    # One line each, as written: a long path is not wrapped at the console's width (it stays one piece to copy), and
    # brackets in a path or in a law's error message are text, not rich markup.
    plain = {"soft_wrap": True, "markup": False, "highlight": False}
    console.print(f"log: {path}  ({summary.rows} rows, t = 0..{summary.t_last:g} s, wall {result.wall_time_s:.2f} s)",
                  **plain)
    if "ik_seconds" in attrs:  # a Cartesian path, converted before the run (docs/tasks.md)
        console.print(f"inverse kinematics: {attrs['ik_knots']} knots ({attrs['ik_knot_spacing']:g} s apart) in "
                      f"{attrs['ik_seconds']:.2f} s; "
                      f"flange within {attrs['ik_max_position_error']:.1e} m and "
                      f"{attrs['ik_max_orientation_error']:.1e} rad of the path", **plain)
    if result.reason:
        console.print(f"reason: {result.reason}", **plain)


def _print_disturbance_windows(console: object, windows: list[Any], joints: list[str], settle: float) -> None:
    """For each force or payload window inside the run: the error before, during and after it, and how long after
    its end the error takes to return to its pre-window level (tvblf_cli.sim.disturbances.window_summaries)."""
    from rich.markup import escape
    from rich.table import Table

    from tvblf_cli.sim.disturbances import RECOVERY_HEADROOM

    for w in windows:
        end = "end of run" if w.end is None else f"{w.end:g} s"
        table = Table(title=escape(f"disturbance {w.index}: {w.kind} in [{w.start:g} s, {end})"),
                      caption=escape(f"max |e1| [rad]; recovery [s]: time after the window's end until |e1| stays "
                                     f"<= {RECOVERY_HEADROOM:g} x before"),
                      title_justify="left", caption_justify="left")
        for col in ("joint", f"before (t>={settle:g} s)", "during", "after", "recovery"):
            table.add_column(escape(col), justify="left" if col == "joint" else "right")
        for j, name in enumerate(joints):
            rec = "not yet" if w.recovery[j] != w.recovery[j] else f"{w.recovery[j]:.3f}"
            table.add_row(name, f"{w.before[j]:.3e}", f"{w.during[j]:.3e}", f"{w.after[j]:.3e}",
                          rec if w.end is not None else "-")
        console.print(table)  # type: ignore[attr-defined]


def validate(scenario: ScenarioArg, overrides: OverridesArg = None) -> None:
    """Check SCENARIO (and overrides) without running it; print the resolved scenario, then as YAML comments what
    was read from the arm and M(q)'s diagonal along the reference with a suggested W̄ and search ranges (the table
    of `tvblf model ARM --along SCENARIO`, docs/tuning.md)."""
    from tvblf_cli.scenario import load_scenario
    from tvblf_cli.sim.driver import build_plant

    from tvblf_cli.errors import Interrupted, ScenarioError
    from tvblf_cli.laws.source import exits_refused

    from tvblf_cli.robots.check import summary

    import signal

    try:
        loaded = load_scenario(scenario, overrides or [])
    except KeyboardInterrupt:
        raise Interrupted(f"{scenario}: interrupted while the scenario was loaded; nothing was written",
                          signal.SIGINT) from None
    try:
        with exits_refused():  # the law's import and hooks run here: os._exit is one line, not a silent end
            plant = build_plant(loaded.scenario, loaded.arm)  # envelope, ranges and the initial state are checked here
    except ScenarioError as exc:
        raise ScenarioError(f"{loaded.path}: {exc}") from None
    except KeyboardInterrupt:
        raise Interrupted(f"{loaded.path}: interrupted while the scenario was checked; nothing was written",
                          signal.SIGINT) from None
    typer.echo(loaded.resolved_yaml(), nl=False)
    from tvblf_cli.sim.reference_check import reference_load

    load = reference_load(loaded.scenario, plant.model, plant.tau_limit, loaded.arm.joints)  # type: ignore[union-attr]
    for line in [*load.lines(), *_fit_lines(loaded.scenario.trajectory, plant.n)]:
        typer.echo(f"# {line}")
    for line in load.warnings:
        typer.echo(f"warning: {line}", err=True)
    # What was read from the arm file, as YAML comments (the output stays a valid scenario)
    assert loaded.arm is not None
    typer.echo("".join(f"# {line}\n" for line in summary(loaded.arm, loaded.scenario.robot).splitlines()), nl=False)
    from tvblf_cli.laws.rbf_layouts import validate_notes

    for line in validate_notes(loaded.scenario):  # generated network layouts, as YAML comments
        typer.echo(f"# {line}")
    ik_result = getattr(loaded.scenario.trajectory, "_ik", None)
    if ik_result is not None:  # a Cartesian path, converted when the scenario was fitted to its arm
        from tvblf_cli.tasks.ik import describe

        typer.echo(f"# {describe(ik_result[0])}")
        timing = getattr(loaded.scenario.trajectory.path, "timing_lines", None)
        for line in timing() if timing is not None else []:  # Cartesian waypoints: arrivals and peaks (docs/tasks.md)
            typer.echo(f"# {line}")
    # M(q) along this reference, a W̄ and search ranges: what `tvblf model ARM --along SCENARIO` prints
    from tvblf_cli.experiments.tune.inertia import inertia_along, report as inertia_report

    typer.echo("".join(f"# {line}\n" for line in inertia_report(inertia_along(loaded), str(scenario)).splitlines()),
               nl=False)


def reference_warnings(loaded: Any) -> list[str]:
    """What the reference asks beyond the arm's torque limits, or a velocity step at its end (run prints these
    before it starts; the range check itself refuses in build_plant)."""
    from tvblf_cli.errors import ScenarioError
    from tvblf_cli.robots import build_mujoco, torque_limit_values
    from tvblf_cli.sim.reference_check import check_ranges, reference_load

    s = loaded.scenario
    try:  # a refusal comes alone, not after warnings about a reference that will not run
        check_ranges(s, loaded.arm.ranges, loaded.arm.joints)
    except ScenarioError as exc:
        raise ScenarioError(f"{loaded.path}: {exc}") from None
    model, _ = build_mujoco(s.robot, s.simulation, arm=loaded.arm)
    return reference_load(s, model, torque_limit_values(s.robot, loaded.arm), loaded.arm.joints).warnings


def _fit_lines(trajectory: Any, n: int) -> list[str]:
    """A file reference's fit residual at its samples (0 when interpolated through them)."""
    own = getattr(trajectory, "provenance", None)
    if not callable(own):
        return []
    attrs = own(n)
    rms = ", ".join(f"{v:.3g}" for v in attrs["trajectory_fit_residual_rms"])
    top = ", ".join(f"{v:.3g}" for v in attrs["trajectory_fit_residual_max"])
    return [f"trajectory file {attrs['trajectory_file_path']}: {attrs['trajectory_file_samples']} samples, "
            f"sha256 {attrs['trajectory_file_sha256'][:16]}..., {attrs['trajectory_file_size']} bytes",
            f"fit residual at the samples per joint (rad): RMS [{rms}], max [{top}]"]


def schema() -> None:
    """Print the JSON Schema of scenario files (for editors' YAML completion)."""
    import json

    from tvblf_cli.scenario import json_schema

    typer.echo(json.dumps(json_schema(), indent=2))


