"""The controller's model includes the arm's passive joint forces (damping, springs) as the plant has them.

Two second sources: the plant itself (MuJoCo's forward dynamics of the plant, driven by the controller model's
inverse dynamics, must give back the acceleration asked for) and Pinocchio's rnea plus the damping and spring torques
written out by hand. Then through the CLI: computed torque on a damped 3-link URDF arm tracks as well as on the same
arm without damping (before the model knew damping, its error was ~19x larger), and the log says what the model
leaves out.
"""

from __future__ import annotations

import json
import subprocess
import sys

import h5py
import mujoco
import numpy as np
import pinocchio as pin
import pytest
import yaml

from tests.robots.arm_files import chain_mjcf, chain_urdf
from tvblf_cli.engine import mjc
from tvblf_cli.laws import kit
from tvblf_cli.laws import model_based as mb
from tvblf_cli.robots import build_mujoco, build_pinocchio
from tvblf_cli.robots.model import RobotOptions

DAMPING = (0.1, 0.2, 0.3)
STIFFNESS = 'stiffness="2" springref="0.3"'


def _sprung_chain() -> str:
    """The 3-link test chain with a spring about 0.3 rad on every joint (damping comes from robot.damping)."""
    return chain_mjcf(3).replace('range="-2 2"/>', f'range="-2 2" {STIFFNESS}/>')


@pytest.fixture
def sprung(tmp_path):
    path = tmp_path / "sprung3.xml"
    path.write_text(_sprung_chain())
    return RobotOptions(model=str(path), armature=0.05, damping=DAMPING)


class _Numerics:
    timestep = 1e-3
    integrator = "implicitfast"


def _compiled(robot, err):
    m, d = mb.build_controller_model(robot, err)
    return m, d, np.array(mb.model_iparams(d), dtype=np.int64), mjc.function_table()


def test_inverse_dynamics_on_the_plant_gives_back_the_acceleration(sprung):
    """tau = ID(q, dq, ddq) applied to the plant (mj_forward) gives qacc = ddq, damping and springs included."""
    m, d, I, fn = _compiled(sprung, mb.ModelErrorSpec())
    assert mb.has_passive(m) and I[mb.I_PASSIVE] != 0
    plant, pdata = build_mujoco(sprung, _Numerics())
    rng = np.random.default_rng(3)
    tau = np.zeros(3)
    for _ in range(10):
        q, dq, ddq = rng.uniform(-1.5, 1.5, 3), rng.uniform(-2, 2, 3), rng.uniform(-5, 5, 3)
        mb.inverse_dynamics(I, m._address, d._address, fn, q, dq, ddq, tau)
        pdata.qpos[:], pdata.qvel[:], pdata.ctrl[:] = q, dq, tau
        mujoco.mj_forward(plant, pdata)
        np.testing.assert_allclose(pdata.qacc, ddq, rtol=0, atol=1e-9 * np.abs(ddq).max())


def test_without_passive_forces_the_plant_does_not_give_back_the_acceleration(sprung):
    """The same check fails for a rigid-body model (passive: none): the check above can fail."""
    m, d, I, fn = _compiled(sprung, mb.ModelErrorSpec(passive="none"))
    assert I[mb.I_PASSIVE] == 0
    plant, pdata = build_mujoco(sprung, _Numerics())
    q, dq, ddq, tau = np.full(3, 0.5), np.full(3, 1.0), np.zeros(3), np.zeros(3)
    mb.inverse_dynamics(I, m._address, d._address, fn, q, dq, ddq, tau)
    pdata.qpos[:], pdata.qvel[:], pdata.ctrl[:] = q, dq, tau
    mujoco.mj_forward(plant, pdata)
    assert np.abs(pdata.qacc).max() > 0.1


def test_passive_terms_equal_pinocchio_rnea_plus_damping_and_springs(sprung):
    """Compiled and plain-Python kit against Pinocchio's rnea + D dq + K (q - q_spring), written out by hand."""
    m, d, I, fn = _compiled(sprung, mb.ModelErrorSpec())
    pm, pd = build_pinocchio(sprung)
    py = kit.PyModel(*mb.build_controller_model(sprung, mb.ModelErrorSpec()))
    rng = np.random.default_rng(5)
    out, out_py, g, p = np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3)
    damping, stiffness = np.array(DAMPING), 2.0
    for _ in range(10):
        q, dq, ddq = rng.uniform(-1.5, 1.5, 3), rng.uniform(-2, 2, 3), rng.uniform(-5, 5, 3)
        want = pin.rnea(pm, pd, q, dq, ddq) + damping * dq + stiffness * (q - 0.3)
        mb.inverse_dynamics(I, m._address, d._address, fn, q, dq, ddq, out)
        kit.inverse_dynamics(py, q, dq, ddq, out_py)
        tol = 1e-9 * np.abs(want).max()
        np.testing.assert_allclose(out, want, rtol=0, atol=tol)
        np.testing.assert_allclose(out_py, want, rtol=0, atol=tol)
        kit.gravity(py, q, g)
        np.testing.assert_allclose(g, pin.computeGeneralizedGravity(pm, pd, q) + stiffness * (q - 0.3),
                                   rtol=0, atol=tol)
        kit.passive(py, q, dq, p)
        np.testing.assert_allclose(p, damping * dq + stiffness * (q - 0.3), rtol=0, atol=1e-12)


def test_an_arm_without_passive_forces_skips_them():
    """The built-in iiwa14 has none: no mj_passive call, so its model-based torques are unchanged bit for bit."""
    robot = RobotOptions()
    m, d = mb.build_controller_model(robot, mb.ModelErrorSpec())
    assert not mb.has_passive(m) and mb.model_iparams(d)[mb.I_PASSIVE] == 0
    facts = mb.model_facts(robot, mb.ModelErrorSpec())
    assert facts["model_perfect"] is True and facts["model_leaves_out"] == ""


def _run_cli(tmp_path, arm_ref, damping, extra=()):
    body = {"name": f"ct_{damping}", "duration": 1.5,
            "robot": {"model": arm_ref, "armature": 0.05, "damping": damping},
            "trajectory": {"kind": "sinusoid", "amplitude": 0.3, "frequency": 0.5},
            "controller": {"kind": "computed_torque", "kp": 400.0, "kd": 40.0}}
    path = tmp_path / f"ct_{damping}.yaml"
    path.write_text(yaml.safe_dump(body, sort_keys=False))
    res = subprocess.run([sys.executable, "-m", "tvblf_cli", "run", str(path), "--out", str(tmp_path / "out"),
                          "--quiet", *extra], capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert res.returncode == 0, res.stderr
    with h5py.File(tmp_path / "out" / f"ct_{damping}.h5", "r") as f:
        err = np.abs(f["state/q"][...] - f["reference/q"][...]).max()
        attrs = dict(f["controller"].attrs)
    return err, attrs


def test_computed_torque_on_a_damped_urdf_arm_tracks_as_without_damping(tmp_path):
    """Through the CLI: damping 0.1 on a 3-link URDF arm no longer multiplies computed torque's error."""
    (tmp_path / "chain3.urdf").write_text(chain_urdf(3))
    undamped, _ = _run_cli(tmp_path, "chain3.urdf", "none")
    damped, attrs = _run_cli(tmp_path, "chain3.urdf", 0.1)
    assert damped < 1.5 * undamped + 1e-6, (damped, undamped)
    np.testing.assert_allclose(attrs["model_damping"], [0.1, 0.1, 0.1])
    assert bool(attrs["model_perfect"]) and attrs["model_leaves_out"] == ""


def test_the_log_says_what_the_model_leaves_out(tmp_path):
    """An arm file with dry friction: the model cannot know it, and the log says so instead of model_perfect."""
    text = chain_mjcf(3).replace('range="-2 2"/>', 'range="-2 2" frictionloss="0.05"/>')
    (tmp_path / "rough3.xml").write_text(text)
    _, attrs = _run_cli(tmp_path, "rough3.xml", "file")
    assert not bool(attrs["model_perfect"])
    assert "frictionloss 0.05, 0.05, 0.05" in attrs["model_leaves_out"]
    assert json.dumps(str(attrs["model_passive"])) == '"plant"'
