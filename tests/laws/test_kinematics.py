"""kit's flange kinematics (tvblf_cli.laws.kinematics), Python and compiled, against Pinocchio (the second source):
pose, 6 x n Jacobian, Jdot and Jdot dq of the flange, on the three built-in arms and a URDF arm. Both compute the
same rigid-body quantities in double precision, so they agree to rounding (1e-9 of the quantity's scale); Jdot is
also checked against a central difference of J along dq (a definition-free check of which derivative it is)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from numba import njit

from tvblf_cli.laws import kit
from tvblf_cli.laws.door import Arm, build_model
from tvblf_cli.robots import build_mujoco, build_pinocchio, read_arm
from tvblf_cli.robots.flange import add_flange_frame
from tvblf_cli.robots.model import RobotOptions, pinocchio_configuration, pinocchio_indices
from tests.robots.arm_files import chain_urdf, write

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@pytest.fixture(scope="module", params=["iiwa14", "panda", "planar2", "urdf"])
def arm_case(request, tmp_path_factory):
    ref = request.param
    if ref == "urdf":
        ref = str(write(tmp_path_factory.mktemp("kin"), "chain4.urdf", chain_urdf(4, continuous_first=True)))
    robot = RobotOptions(model=ref)
    arm = read_arm(ref)
    cm = build_model(Arm(arm.n, arm.joints, arm.label, robot, arm), None)
    pm, _ = build_pinocchio(robot, arm)
    plant, _ = build_mujoco(robot, arm=arm)
    fid = add_flange_frame(pm, plant)
    return arm, cm, pm, pm.createData(), fid


@njit
def _compiled(model, q, dq, pos, rot, J, Jd, jdq):
    kit.flange_pose(model, q, pos, rot)
    kit.flange_jacobian(model, q, J)
    kit.flange_jacobian_dot(model, q, dq, Jd)
    kit.flange_jdot_qdot(model, q, dq, jdq)


def _kit(form, cm, q, dq):
    n = q.shape[0]
    pos, rot, J, Jd, jdq = np.zeros(3), np.zeros((3, 3)), np.zeros((6, n)), np.zeros((6, n)), np.zeros(6)
    if form == "python":
        kit.flange_pose(cm.python, q, pos, rot)
        kit.flange_jacobian(cm.python, q, J)
        kit.flange_jacobian_dot(cm.python, q, dq, Jd)
        kit.flange_jdot_qdot(cm.python, q, dq, jdq)
    else:
        _compiled(cm.handle, q, dq, pos, rot, J, Jd, jdq)
    return pos, rot, J, Jd, jdq


def _pinocchio(arm, pm, pd, fid, q, dq):
    x = pinocchio_configuration(pm, arm, q)
    cols = pinocchio_indices(pm, arm)
    v = np.zeros(pm.nv)
    v[cols] = dq
    pin.forwardKinematics(pm, pd, x, v, np.zeros(pm.nv))
    pin.updateFramePlacements(pm, pd)
    M = pd.oMf[fid]
    acc = pin.getFrameClassicalAcceleration(pm, pd, fid, LWA).vector
    J = pin.computeFrameJacobian(pm, pd, x, fid, LWA)[:, cols]
    pin.computeJointJacobiansTimeVariation(pm, pd, x, v)
    Jd = pin.getFrameJacobianTimeVariation(pm, pd, fid, LWA)[:, cols]
    return M.translation.copy(), M.rotation.copy(), J, Jd, acc


def _close(got, ref, what):
    scale = max(float(np.abs(ref).max()), 1e-300)
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-9 * scale, err_msg=what)


@pytest.mark.parametrize("form", ["python", "compiled"])
def test_flange_kinematics_match_pinocchio(arm_case, form):
    arm, cm, pm, pd, fid = arm_case
    rng = np.random.default_rng(1)
    for _ in range(4):
        q = rng.uniform(-1.2, 1.2, arm.n)
        dq = rng.uniform(-2.0, 2.0, arm.n)
        got = _kit(form, cm, q, dq)
        ref = _pinocchio(arm, pm, pd, fid, q, dq)
        for g, r, what in zip(got, ref, ("position", "rotation", "J", "Jdot", "Jdot dq")):
            _close(g, r, f"{arm.label} {form}: {what}")


def test_jdot_is_the_time_derivative_of_j(arm_case):
    """d/dt J(q + t dq) at t = 0 by a central difference (h = 1e-6: truncation ~h^2, rounding ~1e-16/h)."""
    arm, cm, *_ = arm_case
    rng = np.random.default_rng(2)
    q, dq = rng.uniform(-1.0, 1.0, arm.n), rng.uniform(-1.5, 1.5, arm.n)
    h = 1e-6
    Jp, Jm = np.zeros((6, arm.n)), np.zeros((6, arm.n))
    kit.flange_jacobian(cm.python, q + h * dq, Jp)
    kit.flange_jacobian(cm.python, q - h * dq, Jm)
    _, _, _, Jd, jdq = _kit("compiled", cm, q, dq)
    fd = (Jp - Jm) / (2 * h)
    np.testing.assert_allclose(Jd, fd, rtol=0, atol=1e-7 * np.abs(fd).max())
    np.testing.assert_allclose(jdq, Jd @ dq, rtol=0, atol=1e-12 * np.abs(jdq).max())


def test_pinocchio_flange_is_the_file_site(arm_case):
    """Where the file has a 'flange' site, Pinocchio's own frame of it is where tvblf's frame is."""
    arm, _, pm, pd, fid = arm_case
    if not (arm.flange_is_file_site and pm.existFrame("flange")):
        pytest.skip("no flange site in the file")
    q = np.linspace(-0.5, 0.5, arm.n)
    pin.framesForwardKinematics(pm, pd, pinocchio_configuration(pm, arm, q))
    np.testing.assert_allclose(pd.oMf[fid].translation, pd.oMf[pm.getFrameId("flange")].translation, atol=1e-12)
