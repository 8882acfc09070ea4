"""A validated scenario against its arm: the arm read, every per-joint value sized by it, every name known.

The schema cannot know how many joints an arm has (the arm is a file the scenario names), so it accepts a per-joint
value of any length and :func:`fit_arm` checks it once the arm is read: a number broadcasts to every joint, a list
must have one value per joint ("controller.w_bar has 7 values; arms/my_arm.xml has 3 joints (yaw, shoulder,
elbow)"). A per-joint default written as a list (the article's W_bar, the PD gains tuned for the iiwa) is the
iiwa14's: another arm must set that key itself, so nothing tuned for the iiwa reaches another arm silently.
A disturbance's ``body`` must name a body of the arm.
"""

from __future__ import annotations

import difflib
import functools
from pathlib import Path
from typing import Any, Iterator, get_args

from pydantic import BaseModel

from tvblf_cli.errors import ScenarioError
from tvblf_cli.robots.arm import Arm, read_arm
from tvblf_cli.scenario.types import JOINT_VECTOR
from tvblf_cli.scenario.wording import _compose, _defines

DEFAULTS_ARM = "iiwa14"
"""The arm whose values the schema's per-joint list defaults are (the article's arm)."""


def _is_joint_vector(annotation: Any, metadata: list[Any]) -> bool:
    if any(m is JOINT_VECTOR for m in metadata):
        return True
    if any(m is JOINT_VECTOR for m in getattr(annotation, "__metadata__", ())):
        return True
    return any(_is_joint_vector(a, []) for a in get_args(annotation))


@functools.lru_cache(maxsize=1024)
def _field_kinds(cls: type[BaseModel]) -> tuple[tuple[str, bool], ...]:
    """(name, is a per-joint field) of a model class's fields: a property of the class, so worked out once per class
    (a tune plans every trial's scenario: walking the annotations each time was ~15 % of planning a run)."""
    return tuple((name, _is_joint_vector(info.annotation, list(info.metadata)))
                 for name, info in cls.model_fields.items())


def joint_vectors(model: BaseModel, loc: tuple[Any, ...] = ()) -> Iterator[tuple[tuple[Any, ...], Any, bool]]:
    """(location, value, set in the scenario) of every per-joint field of ``model``, in nested models and lists."""
    fields_set = model.model_fields_set
    for name, per_joint in _field_kinds(type(model)):
        value = getattr(model, name)
        here = (*loc, name)
        if per_joint:
            if value is not None:
                yield here, value, name in fields_set
        elif isinstance(value, BaseModel):
            yield from joint_vectors(value, here)
        elif isinstance(value, (list, tuple)):
            for i, item in enumerate(value):
                if isinstance(item, BaseModel):
                    yield from joint_vectors(item, (*here, i))


def misfits(scenario: BaseModel, arm: Arm) -> Iterator[tuple[tuple[Any, ...], str]]:
    """(location, message) of every per-joint value or body name that does not fit ``arm``."""
    for loc, value, user_set in joint_vectors(scenario):
        if not isinstance(value, (list, tuple)):
            continue
        if not user_set and arm.builtin != DEFAULTS_ARM:
            yield loc, (f"its default ({len(value)} values) is tuned for the {DEFAULTS_ARM}; {arm.joints_phrase()}: "
                        "set it for this arm (one number for every joint, or one per joint)")
        elif len(value) != arm.n:
            word = "value" if len(value) == 1 else "values"
            yield loc, f"has {len(value)} {word}; {arm.joints_phrase()}"
    trajectory_fit = getattr(getattr(scenario, "trajectory", None), "misfit", None)
    if callable(trajectory_fit):  # a reference's own data (waypoints, a file's columns) must fit the arm too
        found = trajectory_fit(arm.n)
        if found is not None:
            yield ("trajectory", found[0]), found[1]
    for i, entry in enumerate(getattr(scenario, "disturbances", ())):
        body = getattr(entry, "body", None)
        if body is not None and body not in arm.body_names:
            close = difflib.get_close_matches(body, arm.body_names, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            yield ("disturbances", i, "body"), (f"no body {body!r} in {arm.label}{hint} (bodies: "
                                                f"{', '.join(arm.body_names)})")


def fit_arm(scenario: Any, where: str, base_dir: Path | None = None, overrides: tuple[str, ...] = (),
            layers: list[tuple[Path, Any]] | None = None) -> Arm:
    """Read the scenario's arm (``robot.model``, relative to ``base_dir``) and check the scenario against it.

    Raises ScenarioError naming ``where`` (the scenario file, or the preset that set the field) and the field."""
    robot = scenario.robot
    try:
        arm = read_arm(robot.model, robot.joints, base_dir=base_dir)
    except ScenarioError as exc:
        raise ScenarioError(f"{where}: {exc}") from None
    for loc, msg in misfits(scenario, arm):
        message = _compose(where, loc, msg, overrides)
        if layers and len(layers) > 1 and "(set by override" not in message and not _defines(layers[0][1], loc):
            origin = next((f for f, m in layers[1:] if _defines(m, loc)), None)
            if origin is not None:
                message = f"{origin}{message[len(where):]} (in a preset {where} extends)"
        raise ScenarioError(message)
    from tvblf_cli.tasks import ik

    try:
        ik.resolve(scenario, arm)  # a Cartesian path becomes a joint reference for this arm, once, here
    except ScenarioError as exc:
        raise ScenarioError(f"{where}: {exc}") from None
    return arm
