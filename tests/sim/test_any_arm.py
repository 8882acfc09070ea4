"""Any arm through the run: arms of 1, 2, 3 and 7 joints, from MJCF and from URDF, under every controller kind and
with the disturbances that apply, each for a fraction of a second of simulated time. The log is self-contained
about its arm (the file's text and hash) and sized by it."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import h5py
import numpy as np
import pytest
import yaml

from tests.conftest import ROOT
from tests.robots.arm_files import chain_mjcf, chain_urdf
from tvblf_cli.laws import registry
from tvblf_cli.scenario import load_scenario
from tvblf_cli.sim.driver import run

ARMS = {
    "chain1.xml": (chain_mjcf(1), 1),
    "chain1.urdf": (chain_urdf(1), 1),
    "planar2": (None, 2),
    "planar2.urdf": (None, 2),
    "chain3.xml": (chain_mjcf(3, slide_last=True), 3),
    "chain3.urdf": (chain_urdf(3, continuous_first=True), 3),
    "chain7.xml": (chain_mjcf(7), 7),
    "chain7.urdf": (chain_urdf(7), 7),
}
"""name -> (file text, or None for the shipped file; joints)."""

GAINS = {
    "tvblf_nn": {"w_bar": 0.5},
    "nn": {"w_bar": 0.5},
    "pd": {"kp": 20.0, "kd": 2.0},
    "computed_torque": {"kp": 400.0, "kd": 40.0},
    "smc": {"lam": 10.0, "k": 1.0, "boundary_layer": 0.05},
    "ppc": {"k2": 0.5},        # velocity gain near e2 = 0: 2 k2 / rho2 = 2 N m s/rad, as pd's kd
    # the default velocity funnel (0.1 rad/s) is narrower than the speed gravity gives these light links in one
    # control period before the law reacts; at its edge the funnel gain is unbounded and the unlimited drives
    # overshoot (measured: diverges within 20 ms on planar2 at any gain). 1 rad/s holds.
    "funnel": {"gain": 10.0, "velocity_funnel": {"initial": 1.0, "final": 1.0, "rate": 0.0}},
    "slotine_li": {"lam": 4.0, "kd": 2.0},   # kd as pd's: the regressor is built for every arm, slide joints too
    "tdc": {},                               # W_bar from each arm's own M(0), the error dynamics of the article
    "cbf": {},                               # computed torque under the filter, on each arm's own model
}
"""Gains for arms of 0.05-1 kg m^2 (every generated arm gets 0.05 kg m^2 of armature): stable at 1 ms."""

DISTURBANCES = [
    {"kind": "payload", "mass": 0.5, "start": 0.01},
    {"kind": "drag", "mass": 1.0, "mu": 0.5, "start": 0.01},
    {"kind": "wrench", "force": [2.0, 0.0, 1.0], "start": 0.01},
    {"kind": "joint_friction", "viscous": 0.05, "coulomb": 0.02},
    {"kind": "sensor_noise", "q_std": 1e-5, "dq_std": 1e-4},
    {"kind": "acceleration", "source": "filtered", "cutoff": 50.0},
    {"kind": "delay", "periods": 2},
]


def _model_ref(tmp_path: Path, name: str) -> str:
    text, _ = ARMS[name]
    if name == "planar2":
        return "planar2"
    if name == "planar2.urdf":
        return str(ROOT / "scenarios" / "examples" / "arms" / "planar2.urdf")
    (tmp_path / "arms").mkdir(exist_ok=True)
    (tmp_path / "arms" / name).write_text(text)
    return f"arms/{name}"


def _run(tmp_path: Path, name: str, controller: dict, disturbances: list | None = None, duration: float = 0.05):
    body = {"name": "any_arm", "duration": duration,
            "robot": {"model": _model_ref(tmp_path, name), "armature": 0.05 if name.startswith("chain") else "file"},
            "controller": controller, "disturbances": disturbances or []}
    path = tmp_path / "case.yaml"
    path.write_text(yaml.safe_dump(body, sort_keys=False))
    loaded = load_scenario(path)
    result = run(loaded, tmp_path / "out")
    return loaded, result.path


@pytest.mark.parametrize("kind", registry.kinds())
@pytest.mark.parametrize("name", list(ARMS))
def test_every_arm_runs_every_law(tmp_path, name, kind):
    loaded, path = _run(tmp_path, name, {"kind": kind, **GAINS[kind]})
    n = ARMS[name][1]
    arm = loaded.arm
    with h5py.File(path) as f:
        assert f.attrs["status"] == "completed"
        q, tau = f["state/q"][()], f["control/tau"][()]
        assert q.shape == (50, n) and tau.shape == (50, n)
        assert np.isfinite(q).all() and np.isfinite(tau).all()
        assert np.abs(tau).max() > 0  # the law acted
        assert json.loads(f.attrs["joint_names"]) == list(arm.joints)
        assert f.attrs["robot_model_sha256"] == hashlib.sha256(arm.path.read_bytes()).hexdigest()
        assert f.attrs["robot_model_text"] == arm.path.read_text()
        assert f.attrs["robot_model_builtin"] == ("planar2" if name == "planar2" else "")
        assert f.attrs["robot_model_format"] == ("urdf" if name.endswith(".urdf") else "mjcf")


@pytest.mark.parametrize("name", list(ARMS))
def test_every_arm_takes_the_disturbances(tmp_path, name):
    """Payload at the flange, drag, a wrench on the last link, friction, noise, filtered acceleration and delay:
    the force kinds reach the joints once their window opens and not before."""
    loaded, path = _run(tmp_path, name, {"kind": "tvblf_nn", "w_bar": 0.5}, DISTURBANCES)
    with h5py.File(path) as f:
        assert f.attrs["status"] == "completed"
        t, tau_ext = f["time"][()], f["disturbance/tau_ext"][()]
        bodies = json.loads(f["disturbance"].attrs["bodies"])
        assert "measured/q" in f
    assert np.isfinite(tau_ext).all()
    assert np.abs(tau_ext[t >= 0.02]).max() > 0
    arm = loaded.arm
    assert bodies[:3] == [f"flange ({arm.flange_body})", f"flange ({arm.flange_body})", arm.last_link]


def test_a_named_body_takes_the_wrench_and_the_flange_defaults_to_the_tool_link(tmp_path):
    """On the URDF chain the flange is the fixed link tool0 (0.3 m beyond l3's origin), the last link is l3; a
    wrench, a payload and a drag on l1 act on joint 1 alone (only joint 1 moves l1)."""
    from tvblf_cli.sim.driver import build_plant

    loaded, _ = _run(tmp_path, "chain3.urdf", {"kind": "pd", **GAINS["pd"]},
                     [{"kind": "wrench", "body": "l1", "force": [0.0, 5.0, 0.0], "point": [0.1, 0.0, 0.0]},
                      {"kind": "payload", "body": "l1", "mass": 1.0, "com": [0.1, 0.0, 0.0]},
                      {"kind": "drag", "body": "l1", "mass": 1.0, "mu": 0.5}])
    assert loaded.arm.flange_body == "tool0" and loaded.arm.last_link == "l3"
    with h5py.File(tmp_path / "out" / "any_arm.h5") as f:
        tau_ext = f["disturbance/tau_ext"][()]
        assert json.loads(f["disturbance"].attrs["bodies"]) == ["l1", "l1", "l1"]
    assert np.abs(tau_ext[:, 0]).max() > 0 and np.all(tau_ext[:, 1:] == 0)
    plant = build_plant(loaded.scenario, loaded.arm)
    assert plant.model.site("flange").bodyid == plant.model.body("tool0").id


def test_planar2_as_urdf_runs_as_the_builtin_does(tmp_path):
    """The same arm from two files and two readers: the logs agree to rounding (MuJoCo's URDF reader diagonalises
    the inertia the MJCF gives as principal moments; the products of inertia are zero, so only rounding differs)."""
    logs = []
    for name in ("planar2", "planar2.urdf"):
        (tmp_path / name.replace(".", "_")).mkdir()
        _, path = _run(tmp_path / name.replace(".", "_"), name, {"kind": "tvblf_nn", "w_bar": [10.0, 2.0]},
                       duration=1.0)
        with h5py.File(path) as f:
            logs.append(f["state/q"][()])
    np.testing.assert_allclose(logs[0], logs[1], rtol=0, atol=1e-12)


def test_runs_of_different_arm_sizes_share_the_compiled_cache(run_cli, tmp_path):
    """One process per run, alternating a 2- and a 7-joint arm under the same law: numba's cache index of the law
    then names the entry modules of both sizes, and each process must still load it (it failed with "No module named
    'tvblf_entry_...'" until the entry folder was importable)."""
    for name, model in (("p2", "planar2"), ("p7", "panda"), ("p2b", "planar2")):
        body = {"name": name, "duration": 0.01, "robot": {"model": model},
                "controller": {"kind": "computed_torque", "kp": 400.0, "kd": 40.0}}
        if model == "panda":  # sin t about 0 takes joint 4 outside its range [-3.07, -0.07]: refused before the run
            body["trajectory"] = {"kind": "sinusoid", "offset": [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]}
        (tmp_path / f"{name}.yaml").write_text(yaml.safe_dump(body))
        res = run_cli("run", tmp_path / f"{name}.yaml", "--out", tmp_path / "out", "--quiet")
        assert res.returncode == 0, res.stderr
