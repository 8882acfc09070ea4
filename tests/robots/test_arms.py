"""Reading arm files: the built-ins and generated arms of 1, 2, 3 and 7 joints from MJCF and URDF, what tvblf reads
from them, what it refuses, and MuJoCo's dynamics against Pinocchio's own reading of the same file."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
import pytest

from tests.conftest import ROOT
from tests.robots.arm_files import GRIPPER_ARM, chain_mjcf, chain_urdf, write
from tvblf_cli.errors import ScenarioError
from tvblf_cli.robots.arm import builtin_arms, read_arm
from tvblf_cli.robots.model import build_mujoco, torque_limit_values
from tvblf_cli.robots.check import TOLERANCE, compare_dynamics

PLANAR2_URDF = ROOT / "scenarios" / "examples" / "arms" / "planar2.urdf"


@dataclass(frozen=True)
class Options:
    """robot options as the scenario's robot section gives them (defaults: the file's values)."""

    armature: object = "file"
    damping: object = "file"
    torque_limits: object = "spec"
    collisions: bool = False


FILE = Options()


def test_builtins_are_the_files_in_robots_arms():
    assert {"iiwa14", "planar2", "panda"} <= set(builtin_arms())


@pytest.mark.parametrize("name", sorted(builtin_arms()))
def test_every_shipped_arm_agrees_with_pinocchio(name):
    """The issue's criterion: MuJoCo's mass matrix and bias equal Pinocchio's (parsing the file itself) to 1e-9."""
    arm = read_arm(name)
    check = compare_dynamics(arm, FILE, count=10, seed=3)
    assert check.problem == ""
    assert check.mass_error < TOLERANCE and check.bias_error < TOLERANCE


def test_shipped_urdf_example_agrees_with_pinocchio():
    check = compare_dynamics(read_arm(str(PLANAR2_URDF)), FILE, count=10)
    assert check.agrees, check


@pytest.mark.parametrize("options", [Options(armature=[0.3, 0.1], damping=0.5), Options(armature="none")])
def test_scenario_armature_and_damping_reach_both_models(options):
    check = compare_dynamics(read_arm("planar2"), options, count=5)
    assert check.agrees
    m, _ = build_mujoco(options, arm=read_arm("planar2"))
    expected = np.zeros(2) if options.armature == "none" else np.asarray(options.armature)
    np.testing.assert_array_equal(m.dof_armature, expected)


def _closed_form_planar2(q, dq):
    """Spong's planar elbow arm with the numbers of planar2.xml's header (m = 1, l = 1, lc = 0.5, I = 0.0834896)."""
    m1 = m2 = 1.0
    l1, lc1, lc2, inertia, g = 1.0, 0.5, 0.5, 0.0834896, 9.81
    c2, s2 = np.cos(q[1]), np.sin(q[1])
    M = np.array([[m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + 2 * inertia,
                   m2 * (lc2**2 + l1 * lc2 * c2) + inertia],
                  [m2 * (lc2**2 + l1 * lc2 * c2) + inertia, m2 * lc2**2 + inertia]])
    h = m2 * l1 * lc2 * s2
    coriolis = np.array([-h * (2 * dq[0] * dq[1] + dq[1] ** 2), h * dq[0] ** 2])
    gravity = np.array([(m1 * lc1 + m2 * l1) * g * np.cos(q[0]) + m2 * lc2 * g * np.cos(q[0] + q[1]),
                        m2 * lc2 * g * np.cos(q[0] + q[1])])
    return M, coriolis + gravity


@pytest.mark.parametrize("ref", ["planar2", str(PLANAR2_URDF)])
def test_planar2_matches_the_textbook_closed_form(ref):
    """Both forms of planar2 (MJCF built-in, URDF example) against Spong et al.'s closed-form M, C and G."""
    m, d = build_mujoco(FILE, arm=read_arm(ref))
    rng = np.random.default_rng(7)
    M = np.zeros((2, 2))
    for _ in range(10):
        q, dq = rng.uniform(-np.pi, np.pi, 2), rng.uniform(-3, 3, 2)
        d.qpos[:], d.qvel[:] = q, dq
        mujoco.mj_forward(m, d)
        mujoco.mj_fullM(m, d, M)
        M_ref, b_ref = _closed_form_planar2(q, dq)
        np.testing.assert_allclose(M, M_ref, rtol=0, atol=1e-12)
        np.testing.assert_allclose(d.qfrc_bias, b_ref, rtol=0, atol=1e-11)


def test_planar2_flange_is_the_tip_in_both_forms():
    for ref in ("planar2", str(PLANAR2_URDF)):
        m, d = build_mujoco(FILE, arm=read_arm(ref))
        d.qpos[:] = [0.0, np.pi / 2]
        mujoco.mj_forward(m, d)
        site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "flange")
        np.testing.assert_allclose(d.site_xpos[site], [1.0, 0.0, 3.1], atol=1e-12)  # shoulder 2.1 m up, elbow up


def test_iiwa14_file_carries_the_reference_figures():
    """The article preset's armature and KUKA's torque limits are the iiwa file's own values now (shared/reference)."""
    arm = read_arm("iiwa14")
    assert arm.joints == tuple(f"joint{i}" for i in range(1, 8))
    np.testing.assert_array_equal(arm.armature, [3.382, 3.382, 3.382, 3.382, 1.321, 1.162, 1.162])
    np.testing.assert_array_equal(arm.torque_limits, [320, 320, 176, 176, 110, 40, 40])
    assert arm.moving_mass == pytest.approx(25.61, abs=1e-9)
    m, _ = build_mujoco(FILE, arm=arm)
    assert not m.jnt_actfrclimited.any()  # tvblf clips itself; the plant has no MuJoCo-side limit
    assert m.nu == 7 and np.all(m.actuator_gear[:, 0] == 1.0)


def test_panda_figures():
    """Franka's ranges and torque limits, and the total of Gaz et al.'s identified link masses."""
    arm = read_arm("panda")
    np.testing.assert_array_equal(arm.torque_limits, [87, 87, 87, 87, 12, 12, 12])
    np.testing.assert_array_equal(arm.ranges[3], [-3.0718, -0.0698])
    masses = [4.970684, 0.646926, 3.228604, 3.587895, 1.225946, 1.666555, 0.735522]
    assert arm.moving_mass == pytest.approx(sum(masses), abs=1e-12)


def test_panda_flange_height_when_upright():
    """q = 0 with joint 4 and 6 at 0: the flange is d1 + d3 + d5 - d_flange... = 0.333 + 0.316 + 0.384 - 0.107 m
    high and a7 = 0.088 m forward (Franka's DH table: the last link points down at q = 0)."""
    m, d = build_mujoco(FILE, arm=read_arm("panda"))
    mujoco.mj_forward(m, d)
    site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "flange")
    np.testing.assert_allclose(d.site_xpos[site], [0.088, 0.0, 0.333 + 0.316 + 0.384 - 0.107], atol=1e-12)


# ---------------------------------------------------------------------------------------------------------------
# Generated arms: 1, 3 and 7 joints, MJCF and URDF


@pytest.mark.parametrize("n", [1, 3, 7])
@pytest.mark.parametrize("fmt", ["xml", "urdf"])
def test_generated_chains_are_read_and_agree(tmp_path, n, fmt):
    text = chain_mjcf(n, slide_last=n == 3) if fmt == "xml" else chain_urdf(n, continuous_first=n == 3)
    arm = read_arm(str(write(tmp_path, f"chain.{fmt}", text)))
    assert arm.joints == tuple(f"j{i + 1}" for i in range(n))
    assert arm.n == n and len(arm.bodies) == n
    if fmt == "xml" and n == 3:
        assert arm.joint_types == ("hinge", "hinge", "slide")
    if fmt == "urdf":
        assert arm.flange_body == "tool0"  # the fixed link hanging from the last moving one
        expected = [np.inf] + [40.0] * (n - 1) if n == 3 else [40.0] * n  # continuous j1 has no effort here
        np.testing.assert_array_equal(arm.torque_limits, expected)
    else:
        assert np.all(np.isinf(arm.torque_limits))
        assert any("no torque limits in the file" in note for note in arm.notes)
    check = compare_dynamics(arm, FILE, count=5)
    assert check.agrees, check


def test_torque_limit_sources_and_the_tightest_wins(tmp_path):
    """A motor's ctrlrange x gear and a servo's forcerange are torque limits; the plant's actuators are replaced."""
    arm = read_arm(str(write(tmp_path, "grip.xml", GRIPPER_ARM)), joints=["j1", "j2"])
    np.testing.assert_array_equal(arm.torque_limits, [20.0, 15.0])  # 10 x gear 2; the servo's forcerange 15
    assert arm.locked == ("fa", "fb")
    notes = " | ".join(arm.notes)
    assert "'servo2' (a servo: replaced by a torque motor" in notes and "'grip' (not on a driven joint" in notes
    assert "equality constraint 'fingers' between locked joints dropped" in notes
    m, _ = build_mujoco(FILE, arm=arm)
    assert (m.nu, m.nv, m.neq, m.ntendon, m.nsensor, m.nkey) == (2, 2, 0, 0, 0, 0)
    assert m.actuator_gaintype.tolist() == [0, 0] and m.actuator_biastype.tolist() == [0, 0]
    assert compare_dynamics(arm, FILE).agrees  # Pinocchio reduced to the same two joints, fingers locked at 0


def test_limits_spec_none_and_values():
    arm = read_arm("iiwa14")
    np.testing.assert_array_equal(torque_limit_values(Options(torque_limits="none"), arm), np.full(7, np.inf))
    np.testing.assert_array_equal(torque_limit_values(Options(torque_limits=50.0), arm), np.full(7, 50.0))


@pytest.mark.parametrize("text, joints, message", [
    (chain_mjcf(2).replace('type="hinge" axis="0 0 1" range="-2 2"', 'type="ball"'), None, "is a ball joint"),
    (chain_mjcf(2).replace("<worldbody>", '<worldbody><body name="box" pos="1 0 0"><freejoint name="f"/>'
                           '<inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/></body>'), None, "is a free joint"),
    ('<mujoco><worldbody><body name="b"><inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/></body></worldbody>'
     '</mujoco>', None, "no movable joint"),
    (chain_mjcf(2), ["j1", "j9"], "has no movable joint 'j9' (it has j1, j2)"),
    (chain_mjcf(3), ["j3", "j1"], "list the joints in the file's order (j1, j3)"),
    (chain_mjcf(2), [], "an empty list"),
    (GRIPPER_ARM, None, "equality constraint 'fingers' acts on driven joints"),
    (chain_mjcf(2).replace('name="j2" type="hinge"', 'name="j2" ref="0.3" type="hinge"'), None, "ref = 0.3"),
    ('<mujoco><worldbody><body name="b"><geom type="mesh" mesh="m"/></body></worldbody>'
     '<asset><mesh name="m" file="missing_part.stl"/></asset></mujoco>', None, "missing_part.stl"),
    ("<mujoco><worldbody><body", None, "MuJoCo cannot read it"),
])
def test_refused_files_say_why_in_one_line(tmp_path, text, joints, message):
    path = write(tmp_path, "arm.xml", text)
    with pytest.raises(ScenarioError) as err:
        read_arm(str(path), joints=joints)
    assert message in str(err.value)
    assert "\n" not in str(err.value)


def test_missing_file_and_unknown_name(tmp_path):
    with pytest.raises(ScenarioError, match="no such file"):
        read_arm("arms/nothing.xml", base_dir=tmp_path)
    with pytest.raises(ScenarioError, match=r"neither a built-in arm .* \(did you mean 'panda'"):
        read_arm("pandaa")


def test_relative_paths_are_relative_to_the_given_folder(tmp_path):
    (tmp_path / "arms").mkdir()
    write(tmp_path / "arms", "c.urdf", chain_urdf(2))
    assert read_arm("arms/c.urdf", base_dir=tmp_path).n == 2


def test_mass_scale_scales_each_joints_rigid_bodies(tmp_path):
    """model_error.mass_scale has one factor per joint, on the body it moves and the bodies fixed to that body (the
    gripper's hand and its locked fingers go with joint 2)."""
    from tvblf_cli.laws.model_based import ModelErrorSpec, build_controller_model

    arm = read_arm(str(write(tmp_path, "grip.xml", GRIPPER_ARM)), joints=["j1", "j2"])
    assert arm.links == (("l1",), ("l2", "hand", "finger_a", "finger_b"))
    model, _ = build_controller_model(FILE, ModelErrorSpec(mass_scale=[2.0, 0.5]), arm)
    plant, _ = build_mujoco(FILE, arm=arm)
    for name, factor in (("l1", 2.0), ("l2", 0.5), ("hand", 0.5), ("finger_a", 0.5)):
        assert model.body(name).mass[0] == pytest.approx(factor * plant.body(name).mass[0], rel=1e-15)
        np.testing.assert_allclose(model.body(name).inertia, factor * plant.body(name).inertia, rtol=1e-15)
