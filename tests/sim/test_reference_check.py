"""The reference against the arm before the run, and the new kinds through the compiled loop (on a URDF arm)."""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from tests.conftest import cli_in_process
from tests.robots.arm_files import chain_urdf
from tvblf_cli.tasks.reference import sample


@pytest.fixture
def arm2(tmp_path):
    path = tmp_path / "chain2.urdf"  # ranges [-2, 2], effort 40
    path.write_text(chain_urdf(2))
    return path


def _scenario(write_scenario, arm2, trajectory, name="case", **extra):
    return write_scenario({"name": name, "duration": 1.0, "robot": {"model": str(arm2), "armature": "none",
                                                                     "damping": "none"},
                           "trajectory": trajectory, "envelope": {"kind": "affine", "lower": {"scale": 0.0,
                           "offset": -3.0}, "upper": {"scale": 0.0, "offset": 3.0}},
                           "controller": {"kind": "computed_torque", "kp": 400.0, "kd": 40.0}, **extra},
                          name=f"{name}.yaml")


def test_a_reference_outside_a_range_is_refused_naming_joint_time_value(write_scenario, arm2, tmp_path,
                                                                        monkeypatch, capsys):
    path = _scenario(write_scenario, arm2, {"kind": "waypoints", "points": [[0.0, 0.0], [0.5, 2.5]],
                                            "times": [0.0, 1.0]})
    # j2 = 2.5 s(t), s the minimum-jerk shape: it crosses 2 where s = 0.8; the first control instant after that
    roots = np.roots([6.0, -15.0, 10.0, 0.0, 0.0, -0.8])
    cross = min(r.real for r in roots if abs(r.imag) < 1e-12 and 0 < r.real < 1)
    first = np.ceil(cross / 0.001) * 0.001
    for command in (["validate", path], ["run", path, "-o", tmp_path / "out"]):
        code, out, err = cli_in_process(monkeypatch, capsys, *command)
        assert code == 2, err
        assert "the reference takes j2 to 2.0" in err and "outside its range [-2, 2]" in err
        assert f"at t = {first:.6g} s" in err
        assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_torque_beyond_the_limits_is_a_warning_with_the_peaks_printed(write_scenario, arm2, monkeypatch, capsys):
    path = _scenario(write_scenario, arm2, {"kind": "fourier", "base_frequency": 3.0, "a": [[0.5, 0.3]]},
                     robot={"model": str(arm2), "armature": "none", "damping": "none", "torque_limits": 0.5})
    code, out, err = cli_in_process(monkeypatch, capsys, "validate", path)
    assert code == 0, err
    assert "# reference along the run, per joint" in out and "EXCEEDS" in out
    assert "warning: trajectory: following the reference exactly needs up to" in err and "on j2" in err


@pytest.mark.parametrize("trajectory", [
    {"kind": "waypoints", "points": [[0.0, 0.0], [0.4, -0.3], [0.0, 0.0]], "times": [0.0, 0.5, 1.0],
     "dwell": [0.0, 0.1, 0.0]},
    {"kind": "fourier", "base_frequency": 6.28, "a": [[0.2, 0.1], [0.0, -0.3]]},
    "file",
])
def test_each_kind_runs_and_the_loop_logs_the_reference_the_python_side_samples(write_scenario, arm2, tmp_path,
                                                                                 monkeypatch, capsys, trajectory):
    if trajectory == "file":
        t = np.linspace(0, 1.2, 25)
        (tmp_path / "m.csv").write_text("".join(f"{x},{0.3 * np.sin(3 * x)},{0.2 * x * x}\n" for x in t))
        trajectory = {"kind": "file", "path": "m.csv"}
    path = _scenario(write_scenario, arm2, trajectory)
    code, out, err = cli_in_process(monkeypatch, capsys, "run", path, "-o", tmp_path / "out", "-q")
    assert code == 0, err
    from tvblf_cli.scenario import load_scenario

    spec = load_scenario(path).scenario.trajectory
    with h5py.File(tmp_path / "out" / "case.h5") as f:
        t = f["time"][()]
        logged = [f[k][()] for k in ("reference/q", "reference/dq", "reference/ddq")]
        err_max = np.abs(f["state/q"][()] - logged[0]).max()
    for a, b in zip(logged, sample(spec, t, n=2)[:3]):
        np.testing.assert_array_equal(a, b)
    assert err_max < 1e-3  # computed torque on a perfect model follows it


@pytest.mark.parametrize("arm, trajectory, refused", [
    ("planar2", {"kind": "waypoints", "points": [[0.0, 0.0], [0.5, -0.4]], "velocity_limit": 1.0}, None),
    ("panda", {"kind": "fourier", "base_frequency": 1.0, "a": [[0.2]]}, "joint4"),  # q4 = 0 is outside [-3.07, -0.07]
    ("panda", {"kind": "fourier", "base_frequency": 1.0, "a": [[0.2]], "offset": [0, 0, 0, -1.5, 0, 1.5, 0]}, None),
])
def test_the_built_in_arms(write_scenario, monkeypatch, capsys, arm, trajectory, refused):
    path = write_scenario({"name": "case", "duration": 1.0, "robot": {"model": arm}, "trajectory": trajectory,
                           "controller": {"kind": "computed_torque", "kp": 400.0, "kd": 40.0}}, extends_article=False)
    code, out, err = cli_in_process(monkeypatch, capsys, "validate", path)
    if refused:
        assert code == 2 and f"the reference takes {refused} to" in err
    else:
        assert code == 0, err
        assert "# reference along the run, per joint" in out
