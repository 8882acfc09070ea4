"""Build the plant (MuJoCo) and the second source (Pinocchio) from an arm file.

The arm is read once by :func:`tvblf_cli.robots.arm.read_arm` (an :class:`~tvblf_cli.robots.arm.Arm`); the builders
here take it with the arm options (the scenario's ``robot`` section, or any object with the fields of
:class:`ArmOptions`) and give MuJoCo and Pinocchio the same armature and damping, the file's unless the options set
them, so that their dynamics agree (:mod:`tvblf_cli.robots.check` measures it). The plant is the file with what
tvblf needs changed and nothing more:

* the file's actuators, sensors and keyframes removed; one torque motor per driven joint added, in joint order
  (gear 1, no control or force limit: tvblf clips to the torque limits itself and logs both torques);
* joints the scenario does not drive deleted, i.e. locked at q = 0, with the tendons and equality constraints that
  named them;
* MuJoCo-side joint force limits (actuatorfrcrange, a URDF's effort) cleared, for the same reason;
* the options' armature, damping and collisions, and the scenario's time step and integrator;
* a site named ``flange`` at the tool body's origin when the file has none.

For the iiwa14 this compiles to exactly the model tvblf built before arms were files (every array equal), so the
article's logs are unchanged bit for bit (tests/test_golden_logs.py).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable, Protocol

import numpy as np

from tvblf_cli.engine.messages import c_stderr, fold
from tvblf_cli.robots.arm import FLANGE_SITE, Arm, compile_spec, load_spec, one_line, read_arm

if TYPE_CHECKING:  # pragma: no cover
    import mujoco


class ArmOptions(Protocol):
    """What the builders read of the arm options (the scenario's ``robot`` section is one; this module does not
    import the scenario, so the scenario may import what uses it)."""

    model: str
    armature: str | float | list[float]
    damping: str | float | list[float]
    torque_limits: str | float | list[float]
    collisions: bool


class Numerics(Protocol):
    """What the builders read of the numerics (the scenario's ``simulation`` section is one)."""

    timestep: float
    integrator: str


@dataclass(frozen=True)
class RobotOptions:
    """Plain arm options. Their defaults are those of the scenario's ``robot`` section, which takes them from here
    (one source); the laws use :data:`DEFAULT_ARM` when packed without a scenario."""

    model: str = "iiwa14"
    joints: tuple[str, ...] | None = None
    armature: str | float | tuple[float, ...] = "file"
    damping: str | float | tuple[float, ...] = "file"
    torque_limits: str | float | tuple[float, ...] = "spec"
    collisions: bool = False


DEFAULT_ARM = RobotOptions()

_INTEGRATORS = {"euler": "mjINT_EULER", "implicitfast": "mjINT_IMPLICITFAST", "rk4": "mjINT_RK4"}
FILE_KEYWORDS = ("file", "reflected")
"""Option values meaning 'the file's own': 'reflected' is the iiwa14's older name for its file's armature (the
drives' reflected inertia), kept so that the article's preset and older logs' resolved scenarios read as before."""


def arm_of(robot: Any, arm: Arm | None = None) -> Arm:
    """The arm the options name (built-in name or path, relative to the working folder), unless given."""
    if arm is not None:
        return arm
    joints = getattr(robot, "joints", None)
    return read_arm(getattr(robot, "model", "iiwa14"), joints)


def _per_joint(value: Any, arm: Arm, file_values: np.ndarray) -> np.ndarray:
    if isinstance(value, str):
        return np.zeros(arm.n) if value == "none" else file_values.copy()
    arr = np.asarray(value, dtype=np.float64)
    return np.full(arm.n, float(arr)) if arr.ndim == 0 else arr.copy()


def armature_values(robot: Any, arm: Arm | None = None) -> np.ndarray:
    """Per-joint armature (kg m^2, or kg for a slide): the file's ('file'), none, or the options' values."""
    arm = arm_of(robot, arm)
    return _per_joint(robot.armature, arm, arm.armature)


def damping_values(robot: Any, arm: Arm | None = None) -> np.ndarray:
    """Per-joint viscous damping (N m s/rad, or N s/m): the file's ('file'), none, or the options' values."""
    arm = arm_of(robot, arm)
    return _per_joint(getattr(robot, "damping", "file"), arm, arm.damping)


def torque_limit_values(robot: Any, arm: Arm | None = None) -> np.ndarray:
    """Per-joint torque limits (N m, or N): the file's own ('spec'; +inf where it has none), none, or values."""
    arm = arm_of(robot, arm)
    value = robot.torque_limits
    if value == "none":
        return np.full(arm.n, np.inf)
    if value == "spec":
        return arm.torque_limits.copy()
    return _per_joint(value, arm, arm.torque_limits)


def _strip(spec: Any, arm: Arm) -> None:
    """Remove what tvblf replaces or cannot keep: actuators, sensors, keys, locked joints and what names them."""
    import mujoco

    for element in [*spec.actuators, *spec.sensors, *spec.keys]:
        spec.delete(element)
    if arm.locked:
        locked = set(arm.locked)
        for e in list(spec.equalities):
            spec.delete(e)  # read_arm refused any that touches a driven joint
        for t in list(spec.tendons):
            if any(w.type == mujoco.mjtWrap.mjWRAP_JOINT and getattr(w.target, "name", None) in locked
                   for w in t.path):
                spec.delete(t)
        for name in arm.locked:
            spec.delete(spec.joint(name))


def _set_damping(joint: Any, value: float) -> None:
    """The joint's linear damping coefficient (MuJoCo 4 keeps it first in a short array of coefficients)."""
    if np.ndim(joint.damping):
        coefficients = np.array(joint.damping, dtype=np.float64)
        coefficients[0] = value
        joint.damping = coefficients
    else:
        joint.damping = value


def build_spec(robot: "ArmOptions", simulation: "Numerics | None" = None,
               arm: Arm | None = None) -> "mujoco.MjSpec":
    """The editable MuJoCo spec of the plant with the options' armature, damping, collisions and numerics."""
    import mujoco

    arm = arm_of(robot, arm)
    spec = load_spec(arm.path, arm.fmt)
    _strip(spec, arm)
    for name, a, b in zip(arm.joints, armature_values(robot, arm), damping_values(robot, arm)):
        joint = spec.joint(name)
        joint.armature = float(a)
        _set_damping(joint, float(b))
        joint.actfrclimited = mujoco.mjtLimited.mjLIMITED_FALSE
        joint.actfrcrange = [0.0, 0.0]
    for name in arm.joints:
        spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
    contact = 1 if robot.collisions else 0
    for geom in spec.geoms:
        geom.contype = contact
        geom.conaffinity = contact
    if not arm.flange_is_file_site:
        spec.body(arm.flange_body).add_site(name=FLANGE_SITE, pos=[0.0, 0.0, 0.0], size=[0.01, 0.01, 0.01])
    if simulation is not None:
        spec.option.timestep = simulation.timestep
        spec.option.integrator = getattr(mujoco.mjtIntegrator, _INTEGRATORS[simulation.integrator])
        if getattr(simulation, "feedback", "explicit") == "implicit":
            # force = ctrl + biasprm[2] * joint velocity: the loop writes the law's velocity coefficient into
            # model.actuator_biasprm[:, 2] each control period, and implicitfast integrates that term implicitly.
            # With biasprm = 0 the actuator is the plain motor (force = ctrl).
            for actuator in spec.actuators:
                actuator.biastype = mujoco.mjtBias.mjBIAS_AFFINE
                actuator.biasprm = np.zeros(10)
    return spec


def build_mujoco(robot: "ArmOptions", simulation: "Numerics | None" = None,
                 edit: Callable[["mujoco.MjSpec"], None] | None = None,
                 arm: Arm | None = None) -> tuple["mujoco.MjModel", "mujoco.MjData"]:
    """Compile the plant. ``edit`` may change the spec first (e.g. a disturbance adding a payload body)."""
    import mujoco

    arm = arm_of(robot, arm)
    spec = build_spec(robot, simulation, arm)
    if edit is not None:
        edit(spec)
    model = compile_spec(spec, arm.path)
    return model, mujoco.MjData(model)


def build_pinocchio(robot: "ArmOptions", arm: Arm | None = None,
                    gravity: np.ndarray | None = None) -> tuple[Any, Any]:
    """Pinocchio's own reading of the same file, reduced to the driven joints (the others locked at 0), with the
    plant's armature and damping (and ``gravity``, e.g. the plant's, when given).

    Pinocchio's joint order may differ from MuJoCo's for a branched URDF: :func:`pinocchio_indices` maps them."""
    import pinocchio as pin

    arm = arm_of(robot, arm)
    # Pinocchio's parsers (urdfdom for URDF) print their reason to fd 2, several lines with C++ source locations,
    # and raise a generic "does not contain a valid URDF model": the reason goes into the exception's one line.
    with c_stderr() as printed:
        try:
            if arm.fmt == "urdf":
                model = pin.buildModelFromUrdf(str(arm.path))
            else:
                model = pin.buildModelFromMJCF(str(arm.path))
            failure = None
        except Exception as exc:  # noqa: BLE001 (re-raised below with the parser's own words)
            failure = exc
    if failure is not None:
        said = fold(printed)
        raise ValueError(f"{one_line(failure)}" + (f" (urdfdom: {said})" if said else "")) from None
    if arm.locked:
        model = pin.buildReducedModel(model, [model.getJointId(name) for name in arm.locked], pin.neutral(model))
    v_index = pinocchio_indices(model, arm)
    model.armature[v_index] = armature_values(robot, arm)
    model.damping[v_index] = damping_values(robot, arm)
    if gravity is not None:
        model.gravity.linear = np.asarray(gravity, dtype=np.float64)
    return model, model.createData()


def pinocchio_indices(model: Any, arm: Arm) -> np.ndarray:
    """Velocity index in Pinocchio's ``model`` of each driven joint, in tvblf's joint order."""
    out = np.empty(arm.n, dtype=np.int64)
    for i, name in enumerate(arm.joints):
        jid = model.getJointId(name)
        if jid >= model.njoints:
            raise ValueError(f"Pinocchio's model has no joint {name!r}")
        out[i] = model.joints[jid].idx_v
    return out


def pinocchio_configuration(model: Any, arm: Arm, q: np.ndarray) -> np.ndarray:
    """Pinocchio's configuration vector for driven joint positions ``q`` (an unbounded revolute joint, e.g. a URDF
    'continuous' one, is stored as (cos q, sin q))."""
    import pinocchio as pin

    x = pin.neutral(model)
    for i, name in enumerate(arm.joints):
        joint = model.joints[model.getJointId(name)]
        if joint.nq == 2:
            x[joint.idx_q:joint.idx_q + 2] = (np.cos(q[i]), np.sin(q[i]))
        else:
            x[joint.idx_q] = q[i]
    return x
