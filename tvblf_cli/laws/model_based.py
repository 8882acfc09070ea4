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
per control update (docs/performance.md). The controller model has no passive forces (no joint damping or springs)
and no constraints, so the two are the same quantity.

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

# Slots of the model addresses at the start of a model-based law's integer parameters.
I_QPOS, I_QVEL, I_QACC, I_QFRC_INVERSE, I_ARMATURE = range(5)
N_MODEL_IPARAMS = 5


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

    @property
    def is_perfect(self) -> bool:
        return self.armature == "plant" and bool(np.all(np.asarray(self.mass_scale) == 1.0))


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
    return model, mujoco.MjData(model)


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
            mjc.array_address(data.qfrc_inverse), mjc.array_address(data.model.dof_armature)]


def model_facts(robot: Any, model_error: ModelErrorSpec, arm: Any = None) -> dict[str, object]:
    """Log attributes describing the controller's model."""
    from tvblf_cli.robots.model import arm_of, armature_values

    arm = arm_of(robot, arm)
    armature = armature_values(robot, arm) if model_error.armature == "plant" else np.zeros(arm.n)
    return {"model_mass_scale": joint_array(model_error.mass_scale, arm.n), "model_armature": armature,
            "model_perfect": model_error.is_perfect}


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


@njit(cache=True)
def gravity(I, mp, dp, fn, q, out):  # type: ignore[no-untyped-def]
    """out = G_hat(q): RNE of the controller's model at zero velocity and acceleration (no mass matrix needed)."""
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
