"""The controller-side robot model shared by the model-based laws (pd's gravity, computed torque, smc).

A model-based law cannot call Pinocchio from inside the compiled loop, so it owns a second MuJoCo model of the arm,
built once in ``pack`` from the scenario's ``robot`` section with the law's ``model_error`` applied through
``mujoco.MjSpec`` edits before compiling. The law calls MuJoCo's inverse dynamics on that model through the
function table (:mod:`tvblf_cli.engine.mjc`): it writes q, dq and the wanted acceleration into its own mjData (viewed in
place with ``numba.carray`` from addresses packed into the law's integer parameters) and runs the recursive
Newton-Euler algorithm (the stages of ``mj_inverse`` this model needs: mj_kinematics, mj_comPos, mj_comVel, mj_rne,
plus the drives' armature * ddq, which rne leaves out):

    tau_model = M_hat(q) ddq + C_hat(q, dq) dq + G_hat(q)

``mj_inverse`` itself would also build and factorise the mass matrix and run the (disabled) constraint and passive
stages: 1.9 us per call against 0.8 us for these stages on this arm, i.e. it alone cost a third of a physics step
per control update (docs/performance.md).

The controller's model knows the arm file's passive joint forces as the plant has them (``model_error.passive:
plant``, the default): viscous damping (``robot.damping``, the file's unless the scenario sets it, and MuJoCo's
damping polynomial), joint springs (stiffness about springref, and the stiffness polynomial) and bodies' gravity
compensation, i.e. what ``mj_passive`` computes from the joint state. When the model has any, ``mj_passive`` runs
after rne and its force is subtracted (the law must supply what the passive forces take away):

    tau_model = M_hat ddq + C_hat dq + G_hat + D dq + K (q - q_spring)

An arm without passive forces (the built-in arms) skips the call, so its torques are the same bits as before. What
the model leaves out, by construction: dry joint friction (``frictionloss``, a constraint in MuJoCo), joint limits
and contacts (constraints), tendon springs and damping, and fluid forces; :func:`model_facts` records in the log
which of these the plant actually has (``model_leaves_out``), and ``model_perfect`` is true only when none.

Pinocchio is the reference this is checked against (tests/laws/test_model_based.py compares it with
``pinocchio.rnea``/``crba`` on the same, equally mis-scaled, model to ~1e-10 relative), so "computed torque with
Pinocchio" holds to rounding error while the loop stays compiled, allocation-free and cacheable.

The controller model never collides and has its constraint solver disabled: it is a rigid-body model, and a joint
limit or contact the plant hits is part of what the model does not know.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from numba import carray, njit
from pydantic import Field

from tvblf_cli.engine import mjc
from tvblf_cli.scenario.types import PosJointVector, StrictModel, joint_array

LINK_NAMES = tuple(f"link{i}" for i in range(1, 8))
"""The iiwa14's moving bodies, in joint order (any arm: ``Arm.links``; ``mass_scale`` has one factor per link)."""

# Slots of the model addresses at the start of a model-based law's integer parameters. I_PASSIVE holds the address
# of qfrc_passive when the model has passive forces, else 0 (then mj_passive is not called).
I_QPOS, I_QVEL, I_QACC, I_QFRC_INVERSE, I_ARMATURE, I_PASSIVE = range(6)
N_MODEL_IPARAMS = 6


class ModelErrorSpec(StrictModel):
    """How the controller's model differs from the plant (all defaults: a perfect model)."""

    mass_scale: PosJointVector = Field(
        default=1.0,
        description="Factor on each link's mass and rotational inertia, one per joint (the body the joint moves "
        "and the fixed bodies on it, e.g. link1..link7 on the iiwa14; centre of mass kept), i.e. a uniform density "
        "error. 1 = as the plant",
    )
    armature: Literal["plant", "none"] = Field(
        default="plant",
        description="Drive inertia the model knows: 'plant' = the plant's robot.armature, 'none' = ignore the "
        "drives (the article's URDF-only model)",
    )
    passive: Literal["plant", "none"] = Field(
        default="plant",
        description="Passive joint forces the model knows: 'plant' = the plant's joint damping, springs and gravity "
        "compensation (robot.damping and the arm file's), 'none' = a rigid-body model without them",
    )

    @property
    def is_perfect(self) -> bool:
        return (self.armature == "plant" and self.passive == "plant"
                and bool(np.all(np.asarray(self.mass_scale) == 1.0)))


def build_controller_model(robot: Any, model_error: ModelErrorSpec, arm: Any = None) -> tuple[Any, Any]:
    """Compile the controller's own MuJoCo model of the arm (the same file as the plant: ``arm``, default the one
    ``robot.model`` names) from the scenario's ``robot`` section and the errors."""
    import mujoco

    from tvblf_cli.robots.model import arm_of, build_spec

    arm = arm_of(robot, arm)
    spec = build_spec(robot, arm=arm)
    scale = joint_array(model_error.mass_scale, arm.n)
    if any(spec.body(name).mass == 0.0 for group in arm.links for name in group):
        _explicit_inertials(spec, [name for group in arm.links for name in group])
    for group, s in zip(arm.links, scale):
        for name in group:
            body = spec.body(name)
            body.mass = float(body.mass * s)
            body.inertia = np.asarray(body.inertia, dtype=np.float64) * s
    if model_error.armature == "none":
        for joint in spec.joints:
            joint.armature = 0.0
    for geom in spec.geoms:
        geom.contype = 0
        geom.conaffinity = 0
    spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT) | int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    model = spec.compile()
    # What mj_passive would compute but the model leaves out (model_facts records it when the plant has it):
    # tendon passive forces need the tendon stages, fluid forces the full velocity stage.
    for name in ("tendon_stiffness", "tendon_damping", "tendon_stiffnesspoly", "tendon_dampingpoly"):
        if hasattr(model, name):
            getattr(model, name)[:] = 0.0
    model.opt.density = 0.0
    model.opt.viscosity = 0.0
    if model_error.passive == "none":
        for name in _PASSIVE_ARRAYS:
            if hasattr(model, name):
                getattr(model, name)[:] = 0.0
    return model, mujoco.MjData(model)


_PASSIVE_ARRAYS = ("dof_damping", "dof_dampingpoly", "jnt_stiffness", "jnt_stiffnesspoly", "body_gravcomp")
"""The MjModel arrays of the passive forces the controller's model includes (those present in this MuJoCo)."""


def has_passive(model: Any) -> bool:
    """Whether the model has any passive joint force (then the laws subtract mj_passive's)."""
    return any(hasattr(model, name) and bool(np.any(getattr(model, name) != 0.0)) for name in _PASSIVE_ARRAYS)


def _explicit_inertials(spec: Any, names: list[str]) -> None:
    """Write the compiled inertial of bodies whose mass comes from their geoms into the spec, so it can be scaled."""
    import mujoco

    model = spec.copy().compile()
    for name in names:
        body = spec.body(name)
        if body.mass == 0.0:
            b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
            body.explicitinertial = True
            body.mass = float(model.body_mass[b])
            body.ipos = model.body_ipos[b].tolist()
            body.iquat = model.body_iquat[b].tolist()
            body.inertia = model.body_inertia[b].tolist()


def model_iparams(data: Any) -> list[int]:
    """Addresses of the mjData arrays the compiled laws read and write, in the I_* slot order."""
    return [mjc.array_address(data.qpos), mjc.array_address(data.qvel), mjc.array_address(data.qacc),
            mjc.array_address(data.qfrc_inverse), mjc.array_address(data.model.dof_armature),
            mjc.array_address(data.qfrc_passive) if has_passive(data.model) else 0]


def model_facts(robot: Any, model_error: ModelErrorSpec, arm: Any = None) -> dict[str, object]:
    """Log attributes describing the controller's model: its mass scale, armature and damping, and what of the
    plant's arm it leaves out (``model_leaves_out``, empty when nothing; ``model_perfect`` only then)."""
    from tvblf_cli.robots.model import arm_of, armature_values, damping_values

    arm = arm_of(robot, arm)
    armature = armature_values(robot, arm) if model_error.armature == "plant" else np.zeros(arm.n)
    damping = damping_values(robot, arm) if model_error.passive == "plant" else np.zeros(arm.n)
    leaves_out = left_out(robot, arm)
    return {"model_mass_scale": joint_array(model_error.mass_scale, arm.n), "model_armature": armature,
            "model_damping": damping, "model_passive": model_error.passive,
            "model_leaves_out": "; ".join(leaves_out),
            "model_perfect": model_error.is_perfect and not leaves_out}


def left_out(robot: Any, arm: Any) -> list[str]:
    """What of the plant's arm dynamics built from ``robot`` no controller model includes, one phrase each. Joint
    limits and contacts are never in the model (constraints the plant meets, not dynamics) and are not listed."""
    from tvblf_cli.robots.model import build_spec
    from tvblf_cli.robots.arm import compile_spec

    plant = compile_spec(build_spec(robot, arm=arm), arm.path)
    out = []
    friction = plant.dof_frictionloss[: arm.n]
    if np.any(friction != 0.0):
        out.append("dry joint friction (frictionloss " + ", ".join(f"{x:g}" for x in friction) + ")")
    tendon = [name for name in ("tendon_stiffness", "tendon_damping")
              if hasattr(plant, name) and np.any(getattr(plant, name) != 0.0)]
    if tendon:
        out.append("tendon springs and damping")
    if plant.opt.density != 0.0 or plant.opt.viscosity != 0.0:
        out.append("fluid forces")
    return out


@njit(cache=True)
def inverse_dynamics(I, mp, dp, fn, q, dq, ddq, out):  # type: ignore[no-untyped-def]
    """out = M_hat(q) ddq + C_hat(q, dq) dq + G_hat(q) on the controller's model (RNE stages, no allocation)."""
    n = q.shape[0]
    qpos = carray(mjc.float_ptr(I[I_QPOS]), n)
    qvel = carray(mjc.float_ptr(I[I_QVEL]), n)
    qacc = carray(mjc.float_ptr(I[I_QACC]), n)
    qfrc = carray(mjc.float_ptr(I[I_QFRC_INVERSE]), n)
    armature = carray(mjc.float_ptr(I[I_ARMATURE]), n)
    for i in range(n):
        qpos[i] = q[i]
        qvel[i] = dq[i]
        qacc[i] = ddq[i]
    mjc.call_md(fn[mjc.MJ_KINEMATICS], mp, dp)
    mjc.call_md(fn[mjc.MJ_COMPOS], mp, dp)
    mjc.call_md(fn[mjc.MJ_COMVEL], mp, dp)
    mjc.call_md_i_p(fn[mjc.MJ_RNE], mp, dp, 1, I[I_QFRC_INVERSE])  # rigid-body M ddq + C dq + G
    for i in range(n):
        out[i] = qfrc[i] + armature[i] * ddq[i]
    _subtract_passive(I, mp, dp, fn, n, out)


@njit(cache=True)
def _subtract_passive(I, mp, dp, fn, n, out):  # type: ignore[no-untyped-def]
    """out -= qfrc_passive at the qpos/qvel already written (damping, springs, gravcomp), if the model has any."""
    if I[I_PASSIVE] == 0:
        return
    mjc.call_md(fn[mjc.MJ_PASSIVE], mp, dp)
    passive = carray(mjc.float_ptr(I[I_PASSIVE]), n)
    for i in range(n):
        out[i] -= passive[i]


@njit(cache=True)
def gravity(I, mp, dp, fn, q, out):  # type: ignore[no-untyped-def]
    """out = G_hat(q): RNE of the controller's model at zero velocity and acceleration (no mass matrix needed),
    i.e. the torque that holds the arm still at q (the file's joint springs and gravity compensation included)."""
    n = q.shape[0]
    qpos = carray(mjc.float_ptr(I[I_QPOS]), n)
    qvel = carray(mjc.float_ptr(I[I_QVEL]), n)
    qfrc = carray(mjc.float_ptr(I[I_QFRC_INVERSE]), n)
    for i in range(n):
        qpos[i] = q[i]
        qvel[i] = 0.0
    mjc.call_md(fn[mjc.MJ_KINEMATICS], mp, dp)
    mjc.call_md(fn[mjc.MJ_COMPOS], mp, dp)
    mjc.call_md(fn[mjc.MJ_COMVEL], mp, dp)  # rne reads the body velocities: they must be those of qvel = 0
    mjc.call_md_i_p(fn[mjc.MJ_RNE], mp, dp, 0, I[I_QFRC_INVERSE])  # flg_acc = 0: bias forces only, here G
    for i in range(n):
        out[i] = qfrc[i]
    _subtract_passive(I, mp, dp, fn, n, out)
