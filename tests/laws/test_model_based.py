"""The controller-owned model's inverse dynamics against Pinocchio, the reference it must reproduce.

Pinocchio builds its model from the same MJCF (tvblf_cli.robots.build_pinocchio); here it gets the same model errors
applied by hand, so any mistake in the MjSpec edits, the address packing or the compiled call shows up as a
mismatch. The tolerance is rounding error: both compute the same rigid-body quantities, in double precision, with
torques of O(100) N m.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from tvblf_cli.engine import mjc
from tvblf_cli.laws import model_based as mb
from tvblf_cli.robots import build_mujoco, build_pinocchio
from tvblf_cli.scenario import RobotSpec

RTOL = 1e-10


def _pinocchio(robot: RobotSpec, err: mb.ModelErrorSpec):
    pm, pd = build_pinocchio(robot)
    if err.armature == "none":
        pm.armature[:] = 0.0
    scale = np.broadcast_to(np.asarray(err.mass_scale, dtype=float), (7,))
    for j, s in enumerate(scale):
        inertia = pm.inertias[j + 1]  # 0 is the universe; joints 1..7 carry link1..link7
        pm.inertias[j + 1] = pin.Inertia(inertia.mass * s, inertia.lever, inertia.inertia * s)
    return pm, pd


def _controller_model(robot: RobotSpec, err: mb.ModelErrorSpec):
    m, d = mb.build_controller_model(robot, err)
    return m, d, np.array(mb.model_iparams(d), dtype=np.int64), mjc.function_table()


ERRORS = [
    mb.ModelErrorSpec(),
    mb.ModelErrorSpec(mass_scale=[1.2, 0.8, 1.0, 1.5, 0.7, 1.1, 2.0], armature="none"),
    mb.ModelErrorSpec(mass_scale=0.8),
]


@pytest.mark.parametrize("err", ERRORS, ids=["perfect", "per-link-no-armature", "lighter"])
@pytest.mark.parametrize("armature", ["reflected", "none"])
def test_inverse_dynamics_equals_pinocchio_rnea(err, armature):
    robot = RobotSpec(armature=armature)
    m, d, I, fn = _controller_model(robot, err)
    pm, pd = _pinocchio(robot, err)
    rng = np.random.default_rng(7)
    out = np.zeros(7)
    for _ in range(20):
        q, dq, ddq = rng.uniform(-2, 2, 7), rng.uniform(-2, 2, 7), rng.uniform(-5, 5, 7)
        mb.inverse_dynamics(I, m._address, d._address, fn, q, dq, ddq, out)
        ref = pin.rnea(pm, pd, q, dq, ddq)
        np.testing.assert_allclose(out, ref, rtol=0, atol=RTOL * np.abs(ref).max())
        mb.gravity(I, m._address, d._address, fn, q, out)
        g = pin.computeGeneralizedGravity(pm, pd, q)
        np.testing.assert_allclose(out, g, rtol=0, atol=RTOL * np.abs(g).max())


@pytest.mark.parametrize("err", ERRORS, ids=["perfect", "per-link-no-armature", "lighter"])
def test_mass_matrix_from_inverse_dynamics_equals_crba(err):
    """Column j of M_hat is ID(q, 0, e_j) - G_hat(q); Pinocchio's crba is the reference."""
    robot = RobotSpec()
    m, d, I, fn = _controller_model(robot, err)
    pm, pd = _pinocchio(robot, err)
    rng = np.random.default_rng(11)
    zero, g, col = np.zeros(7), np.zeros(7), np.zeros(7)
    for _ in range(5):
        q = rng.uniform(-2, 2, 7)
        mb.gravity(I, m._address, d._address, fn, q, g)
        M = np.zeros((7, 7))
        for j in range(7):
            e = np.zeros(7)
            e[j] = 1.0
            mb.inverse_dynamics(I, m._address, d._address, fn, q, zero, e, col)
            M[:, j] = col - g
        Mp = pin.crba(pm, pd, q)
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        np.testing.assert_allclose(M, Mp, rtol=0, atol=RTOL * np.abs(Mp).max())


def test_model_ignores_joint_limits_and_contacts():
    """Beyond the mechanical range the plant's limit constraint would act; the controller's rigid-body model must
    not add it (its constraint solver is disabled), so it still equals rnea there."""
    robot = RobotSpec(collisions=True)
    err = mb.ModelErrorSpec()
    m, d, I, fn = _controller_model(robot, err)
    pm, pd = _pinocchio(robot, err)
    q = np.array([3.1, 2.3, -3.1, -2.3, 3.1, 2.3, 3.2])  # every joint past its range
    dq, ddq, out = np.full(7, 0.5), np.full(7, -1.0), np.zeros(7)
    mb.inverse_dynamics(I, m._address, d._address, fn, q, dq, ddq, out)
    ref = pin.rnea(pm, pd, q, dq, ddq)
    np.testing.assert_allclose(out, ref, rtol=0, atol=RTOL * np.abs(ref).max())
    assert np.all(m.geom_contype == 0) and np.all(m.geom_conaffinity == 0)


def test_perfect_model_equals_the_plant():
    """With no model error the controller's model has the plant's masses, inertias and armature exactly."""
    robot = RobotSpec(armature=[0.5, 1, 1.5, 2, 0.1, 0.2, 0.3])
    plant, _ = build_mujoco(robot)
    m, _, _, _ = _controller_model(robot, mb.ModelErrorSpec())
    np.testing.assert_array_equal(m.body_mass, plant.body_mass)
    np.testing.assert_array_equal(m.body_inertia, plant.body_inertia)
    np.testing.assert_array_equal(m.dof_armature, plant.dof_armature)
    m2, _, _, _ = _controller_model(robot, mb.ModelErrorSpec(mass_scale=[2, 1, 1, 1, 1, 1, 0.5], armature="none"))
    np.testing.assert_allclose(m2.body_mass[2:], plant.body_mass[2:] * [2, 1, 1, 1, 1, 1, 0.5], rtol=1e-15)
    np.testing.assert_array_equal(m2.body_mass[:2], plant.body_mass[:2])  # world and the fixed base untouched
    assert np.all(m2.dof_armature == 0)


def test_model_error_is_validated():
    from pydantic import ValidationError

    with pytest.raises(ValidationError):
        mb.ModelErrorSpec(mass_scale=0.0)
    assert mb.ModelErrorSpec(mass_scale=[1.0] * 6).mass_scale == [1.0] * 6  # sized by the arm at load time
    with pytest.raises(ValidationError):
        mb.ModelErrorSpec(armature="half")
