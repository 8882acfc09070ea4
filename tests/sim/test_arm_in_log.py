"""What a log says about its arm, through the CLI entry point (issue 28): a slide (prismatic) joint's columns carry
m and N (``joint_units``), and an arm file over ARM_TEXT_IN_LOG_BYTES is stored by hash and size, not whole."""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

import h5py
import yaml

from tests.conftest import cli_in_process
from tests.robots.arm_files import chain_mjcf
from tvblf_cli.logs.provenance import ARM_TEXT_IN_LOG_BYTES


def _scenario(tmp_path: Path, model: str) -> Path:
    body = {"name": "arm_log", "duration": 0.02, "robot": {"model": model, "armature": 0.05},
            "controller": {"kind": "pd", "kp": 20.0, "kd": 2.0}}
    path = tmp_path / "case.yaml"
    path.write_text(yaml.safe_dump(body, sort_keys=False))
    return path


def test_a_slide_joint_is_logged_in_m_and_n(tmp_path, monkeypatch, capsys):
    (tmp_path / "chain3.xml").write_text(chain_mjcf(3, slide_last=True))
    code, _, err = cli_in_process(monkeypatch, capsys, "run", _scenario(tmp_path, "chain3.xml"), "--out",
                                  tmp_path / "out", "--quiet")
    assert code == 0, err
    log = tmp_path / "out" / "arm_log.h5"
    with h5py.File(log) as f:
        for name, rot, lin in (("state/q", "rad", "m"), ("state/dq", "rad/s", "m/s"),
                               ("state/ddq", "rad/s^2", "m/s^2"), ("reference/q", "rad", "m"),
                               ("envelope/upper", "rad", "m"), ("control/tau", "N m", "N"),
                               ("estimate/n_true", "N m", "N"), ("disturbance/tau_ext", "N m", "N")):
            assert f[name].attrs["units"] == rot  # the schema's unit, which every reader checks
            assert json.loads(f[name].attrs["joint_units"]) == [rot, rot, lin], name
        assert "joint_units" not in f["time"].attrs
    code, _, err = cli_in_process(monkeypatch, capsys, "export", log, "--csv", "--out", tmp_path / "q.csv",
                                  "--datasets", "state/q,control/tau")
    assert code == 0, err
    units = next(ln for ln in (tmp_path / "q.csv").read_text().splitlines() if ln.startswith("# units:"))
    assert units == "# units: s,rad,rad,m,N m,N m,N"


def test_an_arm_of_hinges_has_no_joint_units(tmp_path, monkeypatch, capsys):
    (tmp_path / "chain2.xml").write_text(chain_mjcf(2))
    code, _, err = cli_in_process(monkeypatch, capsys, "run", _scenario(tmp_path, "chain2.xml"), "--out",
                                  tmp_path / "out", "--quiet")
    assert code == 0, err
    with h5py.File(tmp_path / "out" / "arm_log.h5") as f:
        assert not any("joint_units" in f[name].attrs for name in ("state/q", "control/tau"))
        assert f.attrs["robot_model_text"] == (tmp_path / "chain2.xml").read_text()  # a small file: whole
        assert f.attrs["robot_model_size"] == (tmp_path / "chain2.xml").stat().st_size


def test_a_large_arm_file_is_stored_by_hash_and_size(tmp_path, monkeypatch, capsys):
    text = chain_mjcf(2).replace("<worldbody>", "<!--" + "x" * ARM_TEXT_IN_LOG_BYTES + "--><worldbody>")
    arm = tmp_path / "big" / "chain2.xml"
    arm.parent.mkdir()
    arm.write_text(text)
    size = arm.stat().st_size
    assert size > ARM_TEXT_IN_LOG_BYTES
    code, _, err = cli_in_process(monkeypatch, capsys, "run", _scenario(tmp_path, "big/chain2.xml"), "--out",
                                  tmp_path / "out", "--quiet")
    assert code == 0, err
    log = tmp_path / "out" / "arm_log.h5"
    with h5py.File(log) as f:
        assert f.attrs["robot_model_text"] == ""
        assert f.attrs["robot_model_size"] == size
        assert f.attrs["robot_model_sha256"] == hashlib.sha256(arm.read_bytes()).hexdigest()
    assert log.stat().st_size < size  # the log does not carry the file
    # The file moved away: what needs the arm says so in one line.
    shutil.move(str(arm.parent), str(tmp_path / "moved"))
    code, _, err = cli_in_process(monkeypatch, capsys, "render", log, "--out", tmp_path / "frames", "--times", "0",
                                  "--size", "320x240")
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1, err
    assert f"stored by hash only (files over {ARM_TEXT_IN_LOG_BYTES} bytes are)" in lines[0], lines[0]
