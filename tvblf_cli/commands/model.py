"""`tvblf model`: what tvblf reads from an arm file, and MuJoCo's dynamics checked against Pinocchio's."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer


def model(
    arm: Annotated[str, typer.Argument(
        help="A built-in arm (iiwa14, planar2, panda), an MJCF (.xml) or URDF (.urdf) file, or a scenario (.yaml) "
        "whose arm and robot options to check", show_default=False)],
    joints: Annotated[Optional[str], typer.Option(
        "--joints", help="Comma-separated joints to drive, in the file's order (robot.joints); default all")] = None,
    states: Annotated[int, typer.Option("--states", min=1, max=1000,
                                        help="Random states at which M and the bias are compared")] = 5,
    seed: Annotated[int, typer.Option("--seed", min=0, help="Seed of the random states")] = 0,
    along: Annotated[Optional[Path], typer.Option(
        "--along", help="A scenario: also print M(q)'s diagonal (min, mean, max) per joint along its reference, a "
        "suggested W̄ and search ranges for the built-in laws (docs/tuning.md)", show_default=False)] = None,
) -> None:
    """Print the joints, ranges, torque limits, armature, damping, masses and flange tvblf reads from ARM, every
    change it makes to drive the arm by torque, and MuJoCo's mass matrix and bias against Pinocchio's own reading
    of the file at a few random states. Exit 0 when they agree to 1e-9, 1 when they do not (or Pinocchio cannot
    read the file), 2 for a file tvblf cannot use."""
    from tvblf_cli.errors import ScenarioError
    from tvblf_cli.robots.check import compare_dynamics, report
    from tvblf_cli.robots.model import RobotOptions

    if arm.lower().endswith((".yaml", ".yml")):
        from tvblf_cli.scenario import load_scenario

        if joints is not None:
            raise ScenarioError("--joints: not with a scenario file (its robot.joints is used)")
        loaded = load_scenario(Path(arm))
        options, read = loaded.scenario.robot, loaded.arm
    else:
        from tvblf_cli.robots.arm import read_arm

        chosen = None if joints is None else [j.strip() for j in joints.split(",") if j.strip()]
        read = read_arm(arm, chosen, base_dir=Path.cwd(), field_path="", joints_field="--joints")
        options = RobotOptions(model=arm)
    check = compare_dynamics(read, options, count=states, seed=seed)
    typer.echo(report(read, options, check))
    if along is not None:
        typer.echo(_along(arm, along))
    if not check.agrees:
        raise typer.Exit(1)


def _along(arm: str, scenario: Path) -> str:
    """The inertia along the scenario's reference, for ARM: the scenario itself when ARM is it (or its arm),
    else the scenario with robot.model=ARM."""
    from tvblf_cli.experiments.tune.inertia import inertia_along, report as inertia_report
    from tvblf_cli.scenario import load_scenario

    if arm.lower().endswith((".yaml", ".yml")):
        loaded = load_scenario(Path(arm))
        if Path(arm).resolve() != scenario.resolve():
            from tvblf_cli.errors import ScenarioError

            raise ScenarioError(f"--along {scenario}: ARM is a scenario ({arm}); give the arm's name or file to use "
                                "another scenario's reference")
    else:
        base = load_scenario(scenario)
        same = base.scenario.robot.model in (arm, str(Path(arm).resolve()))
        loaded = base if same else load_scenario(scenario, [f"robot.model={arm}"])
    return inertia_report(inertia_along(loaded), str(scenario))
