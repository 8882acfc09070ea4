"""Scenario files: the schema, loading with ``extends``, command-line overrides, and error messages.

A scenario is the whole truth of a run. It is read with a safe YAML loader, merged over the presets it
``extends``, patched by ``key.path=value`` overrides, then validated against :class:`Scenario` (unknown keys are
errors, values are frozen). Every failure becomes a one-line :class:`~tvblf_cli.errors.ScenarioError` naming the
file, the field path and what is allowed.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal, Union

import yaml
from pydantic import BaseModel, Field, ValidationError, model_validator

from tvblf_cli.controllers import REGISTRY
from tvblf_cli.disturbances import DisturbanceSpec
from tvblf_cli.envelope import AffineEnvelope, EnvelopeSpec
from tvblf_cli.errors import ScenarioError
from tvblf_cli.reference import SinusoidSpec, TrajectorySpec
from tvblf_cli.schema_types import JointVector, NonNegJointVector, PosJointVector, StrictModel

MAX_FILE_BYTES = 1_000_000
"""Scenario files are small; anything larger is refused before parsing."""
MAX_EXTENDS_DEPTH = 16


class InitialSpec(StrictModel):
    q: JointVector | None = Field(default=None, description="Initial joint position (rad); default q_d(0)")
    dq: JointVector | None = Field(default=None, description="Initial joint velocity (rad/s); default dq_d(0)")


class RobotSpec(StrictModel):
    model: Literal["iiwa14"] = Field(default="iiwa14", description="The arm (tvblf_cli/robot/iiwa14.xml)")
    armature: Union[Literal["reflected", "none"], NonNegJointVector] = Field(
        default="reflected",
        description="Drive-side inertia added to each joint (kg m^2): 'reflected' = rotor inertia x gear ratio^2 "
        "from the reference figures, 'none', or values per joint",
    )
    initial: InitialSpec = Field(default_factory=InitialSpec)
    torque_limits: Union[Literal["spec", "none"], PosJointVector] = Field(
        default="spec",
        description="Applied torque is clipped to +-limit (N m): 'spec' = KUKA's 320/320/176/176/110/40/40, 'none', "
        "or values per joint",
    )
    collisions: bool = Field(default=False, description="Let the links collide with each other and the floor")


class SimulationSpec(StrictModel):
    timestep: float = Field(default=0.001, gt=0, le=0.1, description="Physics step (s)")
    control_period: float | None = Field(
        default=None, gt=0, description="Controller period (s), a whole multiple of timestep; default = timestep"
    )
    log_every: int = Field(default=1, ge=1, description="Log every n-th physics step")
    integrator: Literal["euler", "implicitfast", "rk4"] = Field(
        default="euler", description="MuJoCo integrator (euler is MuJoCo's semi-implicit Euler)"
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

    @property
    def control_every(self) -> int:
        """Physics steps per control period."""
        if self.control_period is None:
            return 1
        return int(round(self.control_period / self.timestep))


def _controller_union() -> Any:
    configs = tuple(entry.config for entry in REGISTRY.values())
    return Annotated[Union[configs], Field(discriminator="kind")]  # type: ignore[valid-type]


ControllerSpec = _controller_union()


class Scenario(StrictModel):
    """One experiment: the arm, the reference, the constraint, the law, the disturbances and the numerics."""

    name: str = Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]*$", max_length=120,
                      description="Run name; the log is <out>/<name>.h5")
    description: str = ""
    duration: float = Field(gt=0, description="Simulated time (s)")
    seed: int = Field(default=0, ge=0, description="Seed of every random process in the run")
    robot: RobotSpec = Field(default_factory=RobotSpec)
    simulation: SimulationSpec = Field(default_factory=SimulationSpec)
    trajectory: TrajectorySpec = Field(default_factory=SinusoidSpec)
    envelope: EnvelopeSpec = Field(default_factory=AffineEnvelope)
    controller: ControllerSpec  # type: ignore[valid-type]
    disturbances: list[DisturbanceSpec] = Field(default_factory=list)  # type: ignore[valid-type]

    @model_validator(mode="after")
    def _duration_vs_step(self) -> "Scenario":
        if self.duration < self.simulation.timestep:
            raise ValueError("duration must be at least one timestep")
        if not math.isfinite(self.duration):
            raise ValueError("duration must be finite")
        return self

    @property
    def n_steps(self) -> int:
        return int(round(self.duration / self.simulation.timestep))


@dataclass(frozen=True)
class LoadedScenario:
    """A validated scenario with where it came from."""

    scenario: Scenario
    path: Path
    source_text: str
    overrides: tuple[str, ...]
    extends_chain: tuple[str, ...]

    def resolved_yaml(self) -> str:
        """The scenario with every default made explicit: running this text again reproduces the run."""
        return dump_yaml(self.scenario)


def dump_yaml(scenario: BaseModel) -> str:
    return yaml.safe_dump(scenario.model_dump(mode="json"), sort_keys=False, allow_unicode=True)


# ----------------------------------------------------------------------------------------------------------------
# Reading files


def _read_text(path: Path) -> str:
    if not path.exists():
        raise ScenarioError(f"{path}: no such file")
    if path.is_dir():
        raise ScenarioError(f"{path}: is a directory, expected a scenario YAML file")
    size = path.stat().st_size
    if size > MAX_FILE_BYTES:
        raise ScenarioError(f"{path}: file is {size} bytes; scenario files are limited to {MAX_FILE_BYTES} bytes")
    raw = path.read_bytes()
    if b"\x00" in raw:
        raise ScenarioError(f"{path}: binary file (contains NUL bytes), expected a YAML text file")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"{path}: not UTF-8 text (byte {exc.start}): expected a YAML file") from None


def _parse_yaml(text: str, where: str) -> Any:
    try:
        return yaml.safe_load(text)
    except yaml.constructor.ConstructorError as exc:
        mark = exc.problem_mark
        pos = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
        raise ScenarioError(f"{where}: {pos}tag not allowed ({exc.problem}); plain YAML values only") from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark
        pos = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
        raise ScenarioError(f"{where}: {pos}YAML syntax error: {exc.problem}") from None
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{where}: YAML error: {exc}") from None


def _load_mapping(path: Path) -> tuple[dict[str, Any], str]:
    text = _read_text(path)
    data = _parse_yaml(text, str(path))
    if data is None:
        raise ScenarioError(f"{path}: empty file, expected a YAML mapping with at least name, duration, controller")
    if not isinstance(data, dict):
        raise ScenarioError(f"{path}: top level is a {type(data).__name__}, expected a mapping of scenario keys")
    return data, text


def deep_merge(base: dict[str, Any], top: dict[str, Any]) -> dict[str, Any]:
    """Mappings merge key by key, recursively; any other value in ``top`` replaces the one in ``base``.

    A mapping whose ``kind`` differs from the base's replaces it whole: the fields of another kind (an affine
    envelope's ``lower`` under a funnel, say) would only be errors.
    """
    out = dict(base)
    for key, value in top.items():
        old = out.get(key)
        if isinstance(value, dict) and isinstance(old, dict) and value.get("kind", old.get("kind")) == old.get("kind"):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = value
    return out


def _resolve_extends(data: dict[str, Any], path: Path, stack: tuple[Path, ...]) -> tuple[dict[str, Any], list[str]]:
    ext = data.pop("extends", None)
    if ext is None:
        return data, []
    targets = [ext] if isinstance(ext, str) else ext
    if not isinstance(targets, list) or not all(isinstance(t, str) for t in targets):
        raise ScenarioError(f"{path}: extends: expected a path or a list of paths (relative to this file)")
    merged: dict[str, Any] = {}
    chain: list[str] = []
    for target in targets:
        tpath = (path.parent / target).resolve()
        if tpath in stack:
            cycle = " -> ".join(str(p) for p in (*stack, tpath))
            raise ScenarioError(f"{path}: extends: cycle {cycle}")
        if len(stack) >= MAX_EXTENDS_DEPTH:
            raise ScenarioError(f"{path}: extends: more than {MAX_EXTENDS_DEPTH} levels")
        if not tpath.exists():
            raise ScenarioError(f"{path}: extends: {target!r} not found (looked for {tpath})")
        base, _ = _load_mapping(tpath)
        base, sub = _resolve_extends(base, tpath, (*stack, tpath))
        merged = deep_merge(merged, base)
        chain.extend(sub + [str(tpath)])
    return deep_merge(merged, data), chain


# ----------------------------------------------------------------------------------------------------------------
# Overrides


def apply_overrides(data: dict[str, Any], overrides: list[str] | tuple[str, ...]) -> dict[str, Any]:
    """Apply ``key.path=value`` overrides (values parsed as YAML; list items addressed by index)."""
    for item in overrides:
        if "=" not in item:
            raise ScenarioError(f"override {item!r}: expected key.path=value")
        key, _, text = item.partition("=")
        parts = key.strip().split(".")
        if not key.strip() or any(p == "" for p in parts):
            raise ScenarioError(f"override {item!r}: empty key path")
        try:
            value = yaml.safe_load(text) if text.strip() else None
        except yaml.YAMLError:
            raise ScenarioError(f"override {item!r}: value {text!r} is not valid YAML") from None
        node: Any = data
        for depth, part in enumerate(parts):
            last = depth == len(parts) - 1
            where = ".".join(parts[: depth + 1])
            if isinstance(node, list):
                if not part.lstrip("-").isdigit() or not -len(node) <= int(part) < len(node):
                    raise ScenarioError(
                        f"override {item!r}: {where}: list index must be an integer in 0..{len(node) - 1}"
                    )
                idx = int(part)
                if last:
                    node[idx] = value
                else:
                    node = node[idx]
            elif isinstance(node, dict):
                if last:
                    node[part] = value
                else:
                    if not isinstance(node.get(part), (dict, list)):
                        node[part] = {}
                    node = node[part]
            else:
                raise ScenarioError(f"override {item!r}: {'.'.join(parts[:depth])} is a value, not a mapping")
    return data


# ----------------------------------------------------------------------------------------------------------------
# Validation errors as one line


def _loc_text(loc: tuple[Any, ...]) -> str:
    return ".".join(str(p) for p in loc) if loc else "(top level)"


def _strip_union_tags(loc: tuple[Any, ...]) -> tuple[Any, ...]:
    """pydantic puts the chosen union member (a tag or a type name) in the location; users never wrote those."""
    names = set(REGISTRY) | {"sinusoid", "affine", "funnel", "reflected", "none", "spec"}
    out = []
    for part in loc:
        if isinstance(part, str) and (part in names or part.startswith(("function-", "list[", "literal[")) or
                                      part in ("float", "int", "str", "bool")):
            continue
        out.append(part)
    return tuple(out)


def _allowed_keys(model: type[BaseModel], loc: tuple[Any, ...], data: Any) -> list[str] | None:
    """Field names allowed at the parent of ``loc`` (for 'did you mean'), when it can be walked."""
    current: Any = model
    node = data
    for part in loc[:-1]:
        if isinstance(node, dict):
            node = node.get(part)
        elif isinstance(node, list) and isinstance(part, int) and part < len(node):
            node = node[part]
        else:
            node = None
        if isinstance(current, type) and issubclass(current, BaseModel):
            field = current.model_fields.get(str(part))
            if field is None:
                return None
            current = _model_of(field.annotation, node)
        elif isinstance(part, int):
            continue
        else:
            return None
    if isinstance(current, type) and issubclass(current, BaseModel):
        return list(current.model_fields)
    return None


def _model_of(annotation: Any, node: Any) -> Any:
    from typing import get_args

    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    candidates = []
    stack = [annotation]
    while stack:
        a = stack.pop()
        if isinstance(a, type) and issubclass(a, BaseModel):
            candidates.append(a)
        else:
            stack.extend(get_args(a))
    if isinstance(node, dict) and "kind" in node:
        for c in candidates:
            kind = c.model_fields.get("kind")
            if kind is not None and kind.default == node["kind"]:
                return c
    return candidates[0] if len(candidates) == 1 else None


def format_validation_error(exc: ValidationError, where: str, data: Any) -> str:
    err = exc.errors(include_url=False)[0]
    loc = _strip_union_tags(tuple(err["loc"]))
    msg = err["msg"]
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, "):]
    if err["type"] == "extra_forbidden":
        allowed = _allowed_keys(Scenario, loc, data)
        msg = "unknown key"
        if allowed:
            close = difflib.get_close_matches(str(loc[-1]), allowed, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            msg += f"{hint} (allowed: {', '.join(allowed)})"
    elif err["type"] == "missing":
        msg = "required field is missing"
    elif "input" in err and err["type"] not in ("union_tag_invalid", "union_tag_not_found"):
        shown = repr(err["input"])
        if len(shown) <= 60 and not isinstance(err["input"], dict):
            msg += f" (got {shown})"
    more = len(exc.errors()) - 1
    suffix = f" [and {more} more error{'s' if more > 1 else ''}]" if more else ""
    return f"{where}: {_loc_text(loc)}: {msg}{suffix}"


# ----------------------------------------------------------------------------------------------------------------
# Entry points


def scenario_from_mapping(data: dict[str, Any], where: str) -> Scenario:
    try:
        return Scenario.model_validate(data)
    except ValidationError as exc:
        raise ScenarioError(format_validation_error(exc, where, data)) from None


def load_scenario(path: str | Path, overrides: list[str] | tuple[str, ...] = ()) -> LoadedScenario:
    """Load, merge, override and validate one scenario file."""
    path = Path(path)
    data, text = _load_mapping(path)
    data, chain = _resolve_extends(data, path, (path.resolve(),))
    data = apply_overrides(data, list(overrides))
    scenario = scenario_from_mapping(data, str(path))
    return LoadedScenario(scenario, path, text, tuple(overrides), tuple(chain))


def load_scenario_text(text: str, where: str = "<scenario>") -> Scenario:
    """Validate a scenario given as YAML text (e.g. the resolved scenario stored in a log)."""
    data = _parse_yaml(text, where)
    if not isinstance(data, dict):
        raise ScenarioError(f"{where}: expected a YAML mapping")
    return scenario_from_mapping(data, where)


def json_schema() -> dict[str, Any]:
    """The JSON Schema of scenario files (for editors' YAML completion)."""
    schema = Scenario.model_json_schema()
    schema.setdefault("properties", {})["extends"] = {
        "anyOf": [{"type": "string"}, {"type": "array", "items": {"type": "string"}}],
        "description": "Preset file(s) merged underneath this one, relative to this file",
    }
    schema["title"] = "tvblf scenario"
    return schema
