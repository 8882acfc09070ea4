"""The scenario schema: pydantic models of every section (frozen, unknown keys are errors). The controller
section is the union of the law configs that :func:`tvblf_cli.laws.registry.config_models` gives (the registry knows nothing of
this schema); reference, envelope and disturbance sections come from their modules under :mod:`tvblf_cli.sim`."""

from __future__ import annotations

from typing import Annotated, Any, Literal, Union

import yaml
from pydantic import BaseModel, Field, ValidationInfo, field_validator, model_validator

from tvblf_cli.laws import registry
from tvblf_cli.robots.model import DEFAULT_ARM
from tvblf_cli.sim.disturbances import DisturbanceList, check_against_simulation
from tvblf_cli.tasks.envelope import AffineEnvelope, EnvelopeSpec
from tvblf_cli.tasks.reference import SinusoidSpec, TrajectorySpec
from tvblf_cli.scenario.types import JointVector, NonNegJointVector, PosJointVector, StrictModel


MAX_STEPS = 10**12
"""Physics steps per run (about 30 years of simulated time at 1 kHz): keeps every step index a 64-bit integer."""


class InitialSpec(StrictModel):
    q: JointVector | None = Field(default=None, description="Initial joint position (rad); default q_d(0)")
    dq: JointVector | None = Field(default=None, description="Initial joint velocity (rad/s); default dq_d(0)")
    outside_envelope: Literal["error", "allow"] = Field(
        default="error",
        description="A start outside the envelope is a mistake ('error', the default) or the experiment ('allow': "
        "what a constrained law does when its promise is broken from the start, scenarios/constrained/)",
    )


class RobotSpec(StrictModel):
    model: str = Field(
        default=DEFAULT_ARM.model, min_length=1, max_length=4096,
        description="The arm: a built-in name (iiwa14, planar2, panda; tvblf_cli/robots/arms/) or the path of an MJCF "
        "(.xml) or URDF (.urdf) file, relative to the file that names it (the resolved scenario holds the absolute "
        "path; docs/arms.md)",
    )
    joints: list[Annotated[str, Field(min_length=1)]] | None = Field(
        default=None,
        description="The joints tvblf drives, in the file's order; default every 1-DoF joint (hinge/revolute, "
        "slide/prismatic) of the file. Joints left out are locked at q = 0",
    )
    armature: Union[Literal["file", "reflected", "none"], NonNegJointVector] = Field(
        default=DEFAULT_ARM.armature,
        description="Drive-side inertia added to each joint (kg m^2): 'file' = the arm file's own (the iiwa14's is "
        "its drives' reflected rotor inertia x gear ratio^2; 'reflected' is that value's older name), 'none', or "
        "values per joint",
    )
    damping: Union[Literal["file", "none"], NonNegJointVector] = Field(
        default=DEFAULT_ARM.damping,
        description="Viscous joint damping (N m s/rad): 'file' = the arm file's own, 'none', or values per joint",
    )
    initial: InitialSpec = Field(default_factory=InitialSpec)
    torque_limits: Union[Literal["spec", "none"], PosJointVector] = Field(
        default=DEFAULT_ARM.torque_limits,
        description="Applied torque is clipped to +-limit (N m): 'spec' = the arm file's own (joint actuatorfrcrange, "
        "URDF effort, a motor's forcerange or ctrlrange x gear; the iiwa14's are KUKA's 320/320/176/176/110/40/40; "
        "none where the file has none), 'none', or values per joint",
    )
    collisions: bool = Field(default=DEFAULT_ARM.collisions,
                             description="Let the links collide with each other and the floor")


LOG_GROUPS = ("state", "reference", "envelope", "control", "estimate", "disturbance", "measured", "controller")
"""The log's dataset groups (docs/log-format.md); ``time`` is the only dataset outside them."""
LogDatasetName = Annotated[str, Field(
    pattern=rf"^({'|'.join(LOG_GROUPS)})(/[A-Za-z0-9_]+)?$",
    description="A log dataset (e.g. state/ddq) or a whole group (e.g. controller)")]


class SimulationSpec(StrictModel):
    timestep: float = Field(default=0.001, gt=0, le=0.1, description="Physics step (s)")
    control_period: float | None = Field(
        default=None, gt=0, description="Controller period (s), a whole multiple of timestep; default = timestep"
    )
    log_every: int = Field(default=1, ge=1, le=1_000_000_000, description="Log every n-th physics step")
    log_float32: Union[Literal["all"], list[LogDatasetName]] = Field(
        default_factory=list,
        description="Datasets stored as float32 instead of float64 (rounded to nearest, ~7 significant digits): "
        "'all' (every dataset but time, which stays float64: the log halves), or a list of dataset names and "
        "groups, e.g. [controller, state/ddq] (docs/log-format.md, Storage)",
    )
    log_compression: Literal["none", "deflate"] = Field(
        default="none",
        description="'deflate': every dataset through HDF5's standard shuffle + deflate filters (lossless, about "
        "2x smaller, several times the cost of a step; docs/log-format.md, Storage)",
    )
    integrator: Literal["euler", "implicitfast", "rk4"] = Field(
        default="euler", description="MuJoCo integrator (euler is MuJoCo's semi-implicit Euler)"
    )
    feedback: Literal["explicit", "implicit"] = Field(
        default="explicit",
        description="How the law's torque reaches the plant. 'explicit': held over the control period. 'implicit': "
        "the part linear in the joint velocity (the law's dq_gain, if it has one) becomes the actuators' velocity "
        "feedback, which the implicitfast integrator treats implicitly (stable at far larger steps for high-gain "
        "laws); needs integrator: implicitfast. See docs/performance.md",
    )
    stop_outside_envelope: bool = Field(
        default=False,
        description="End the run early, status 'stopped' (log kept, exit 0), once a joint that has been inside the "
        "envelope is outside it; checked between chunks of the loop, so the run ends up to 4096 steps later. "
        "tvblf tune sets it for its trials when a constraint already fails then (docs/tuning.md)",
    )
    joint_range_margin: float = Field(
        default=0.5, ge=0,
        description="The run is declared diverged when a joint leaves its mechanical range by more than this (rad)",
    )

    @model_validator(mode="after")
    def _whole_multiple(self) -> "SimulationSpec":
        if self.control_period is not None:
            ratio = self.control_period / self.timestep
            if ratio < 1 - 1e-9 or abs(ratio - round(ratio)) > 1e-6 * ratio:
                raise ValueError(
                    f"control_period ({self.control_period:g} s) must be a whole multiple of timestep "
                    f"({self.timestep:g} s)"
                )
        return self

    @model_validator(mode="after")
    def _implicit_needs_implicitfast(self) -> "SimulationSpec":
        if self.feedback == "implicit" and self.integrator != "implicitfast":
            raise ValueError(
                f"feedback: implicit needs integrator: implicitfast (got {self.integrator!r}); only that integrator "
                "treats the actuators' velocity feedback implicitly"
            )
        return self

    @property
    def control_every(self) -> int:
        """Physics steps per control period."""
        if self.control_period is None:
            return 1
        return int(round(self.control_period / self.timestep))


def _controller_union() -> Any:
    configs = registry.config_models()
    return Annotated[Union[configs], Field(discriminator="kind")]  # type: ignore[valid-type]


ControllerSpec: Any = _controller_union()  # the registered laws' configs, known at run time only


class Scenario(StrictModel):
    """One experiment: the arm, the reference, the constraint, the law, the disturbances and the numerics."""

    name: str = Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]*$", max_length=120,
                      description="Run name; the log is <out>/<name>.h5")
    description: str = ""
    duration: float = Field(gt=0, description="Simulated time (s)")
    seed: int = Field(default=0, ge=0, lt=2**63, description="Seed of every random process in the run")
    robot: RobotSpec = Field(default_factory=RobotSpec)
    simulation: SimulationSpec = Field(default_factory=SimulationSpec)
    trajectory: TrajectorySpec = Field(default_factory=SinusoidSpec)
    envelope: EnvelopeSpec = Field(default_factory=AffineEnvelope)
    controller: ControllerSpec  # type: ignore[valid-type]
    disturbances: DisturbanceList = Field(  # type: ignore[valid-type]
        default_factory=list, description="Disturbances and imperfections, each with its window (docs/scenarios.md)")

    @field_validator("disturbances")
    @classmethod
    def _disturbances_fit_numerics(cls, value: Any, info: ValidationInfo) -> Any:
        if "simulation" in info.data:  # absent when simulation itself is invalid (that error is reported)
            check_against_simulation(value, info.data["simulation"])
        return value

    @field_validator("controller")
    @classmethod
    def _place_networks(cls, value: Any, info: ValidationInfo) -> Any:
        """Place the nodes of orbit layouts (rbf.centers: {kind: orbit}) on this scenario's reference."""
        if "trajectory" in info.data and "duration" in info.data:  # else their own errors are reported
            from tvblf_cli.laws.rbf_layouts import resolve_networks

            resolve_networks(value, info.data["trajectory"], info.data["duration"])
        return value

    @model_validator(mode="after")
    def _duration_vs_step(self) -> "Scenario":
        if self.duration < self.simulation.timestep:
            raise ValueError(f"duration ({self.duration:g} s) must be at least one simulation.timestep "
                             f"({self.simulation.timestep:g} s)")
        if self.n_steps > MAX_STEPS:
            raise ValueError(f"duration / simulation.timestep = {self.n_steps:.3g} physics steps; at most "
                             f"{MAX_STEPS:.0e} are allowed")
        return self

    @property
    def n_steps(self) -> int:
        return int(round(self.duration / self.simulation.timestep))


_Dumper: Any = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
"""libyaml's emitter where PyYAML was built with it: the same text as the pure-Python SafeDumper (all shipped
scenarios compared) at a quarter of the cost, which a tune or sweep pays once per run it plans."""


def dump_yaml(scenario: BaseModel) -> str:
    return yaml.dump(scenario.model_dump(mode="json"), Dumper=_Dumper, sort_keys=False, allow_unicode=True)


def json_schema() -> dict[str, Any]:
    """The JSON Schema of scenario files (for editors' YAML completion)."""
    schema = Scenario.model_json_schema()
    schema.setdefault("properties", {})["extends"] = {
        "anyOf": [{"type": "string"}, {"type": "array", "items": {"type": "string"}}],
        "description": "Preset file(s) merged underneath this one, relative to this file",
    }
    schema["title"] = "tvblf scenario"
    return schema
