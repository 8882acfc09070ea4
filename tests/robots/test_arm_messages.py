"""Arm files that MuJoCo or the URDF parser under Pinocchio misreport or talk about on stderr, through the CLI
entry point (issue 28): each is tvblf's one line (exit 2) or, in `tvblf model`, a line of its report, and nothing
else reaches stderr (the libraries' own multi-line messages are folded in)."""

from __future__ import annotations

import sys

import pytest

from tests.robots.arm_files import chain_mjcf, chain_urdf

LIMIT = '<limit lower="-2" upper="2" effort="40" velocity="2"/>'
XACRO = ('<?xml version="1.0"?><robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="a">'
         '<xacro:property name="len" value="0.3"/><link name="base"/><link name="l1"><inertial><mass value="1"/>'
         '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>'
         '<xacro:macro name="j"><joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>'
         f'<axis xyz="0 0 1"/>{LIMIT}</joint></xacro:macro><xacro:j/></robot>')

BAD = {
    "dup_joint.urdf": (chain_urdf(2).replace('name="j2"', 'name="j1"'),
                       "joint name 'j1' is used twice (the joints to links 'l1' and 'l2')"),
    "mimic.urdf": (chain_urdf(2).replace('<axis xyz="0 1 0"/>', '<axis xyz="0 1 0"/><mimic joint="j1"/>', 1),
                   "joint 'j2' mimics 'j1' (a URDF <mimic>); tvblf drives every joint independently"),
    "macros.urdf": (XACRO, "a xacro file (ROS macros"),
    "nan_mass.xml": (chain_mjcf(2).replace('mass="1"', 'mass="nan"', 1),
                     "MuJoCo cannot compile it: Error: mass and inertia of moving bodies must be larger than "
                     "mjMINVAL; Element name 'l1', id 1, line 1 (MuJoCo warned: XML contains a 'NaN'"),
}


def _main(monkeypatch, capfd, *args) -> tuple[int, str, str]:
    """The console entry point in this process; stdout and stderr at the file-descriptor level (what a C++
    library prints is there too)."""
    from tvblf_cli.cli import main

    monkeypatch.setattr(sys, "argv", ["tvblf", *map(str, args)])
    capfd.readouterr()
    try:
        main()
        code = 0
    except SystemExit as exc:
        code = int(exc.code or 0)
    out, err = capfd.readouterr()
    return code, out, err


@pytest.mark.parametrize("name", sorted(BAD))
def test_misread_arm_file_is_one_line_exit_2(name, tmp_path, monkeypatch, capfd):
    text, expected = BAD[name]
    (tmp_path / name).write_text(text)
    scenario = tmp_path / "case.yaml"
    scenario.write_text(f"name: case\nduration: 0.01\nrobot: {{model: {name}}}\ncontroller: {{kind: pd}}\n")
    monkeypatch.chdir(tmp_path)
    for args in (["model", name], ["validate", scenario]):
        code, _, err = _main(monkeypatch, capfd, *args)
        lines = err.strip().splitlines()
        assert code == 2 and len(lines) == 1, err
        assert lines[0].startswith("tvblf: error: ") and expected in lines[0], lines[0]
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()


def test_a_xacro_file_by_its_name(tmp_path, monkeypatch, capfd):
    (tmp_path / "arm.urdf.xacro").write_text(XACRO)
    monkeypatch.chdir(tmp_path)
    code, _, err = _main(monkeypatch, capfd, "model", "arm.urdf.xacro")
    assert code == 2 and err.strip().startswith("tvblf: error: 'arm.urdf.xacro': a xacro file (ROS macros"), err


def test_model_of_an_unknown_name_has_no_empty_field(tmp_path, monkeypatch, capfd):
    monkeypatch.chdir(tmp_path)
    code, _, err = _main(monkeypatch, capfd, "model", "arms")
    assert code == 2 and err.strip().startswith("tvblf: error: 'arms' is neither a built-in arm"), err


@pytest.mark.parametrize("case", ["two_roots", "revolute_without_limit"])
def test_urdfdom_messages_folded_into_the_report(case, tmp_path, monkeypatch, capfd):
    """MuJoCo reads these files; Pinocchio's URDF parser (urdfdom) refuses them, printing its reason over several
    lines of stderr: the reason is now in the report's line, stderr is empty, exit 1 (the check not done)."""
    text = chain_urdf(2)
    if case == "two_roots":
        text, said = text.replace('<link name="tool0"/>', '<link name="tool0"/><link name="orphan"/>'), \
            "Two root links found: [base] and [orphan]"
    else:
        text, said = text.replace(LIMIT, "", 1), "Joint [j1] is of type REVOLUTE but it does not specify limits"
    (tmp_path / "arm.urdf").write_text(text)
    monkeypatch.chdir(tmp_path)
    code, out, err = _main(monkeypatch, capfd, "model", "arm.urdf")
    assert code == 1 and err == "", err
    line = next(ln for ln in out.splitlines() if ln.startswith("dynamics check"))
    assert "Pinocchio cannot read it" in line and f"{said}" in line and "(urdfdom: " in line and "model.cpp" not in line, line


def test_a_mimic_between_locked_joints_is_dropped_with_a_note(tmp_path):
    from tvblf_cli.robots.arm import read_arm

    text = chain_urdf(3).replace('<axis xyz="1 0 0"/>', '<axis xyz="1 0 0"/><mimic joint="j2"/>', 1)
    path = tmp_path / "arm.urdf"
    path.write_text(text)
    arm = read_arm(str(path), ["j1"])
    assert "joint 'j3' mimics 'j2' (a URDF <mimic>): both locked, the mimic dropped" in arm.notes


def test_files_without_these_faults_read_as_before(tmp_path):
    from tvblf_cli.robots.arm import read_arm

    for name, text in (("a.urdf", chain_urdf(3)), ("a.xml", chain_mjcf(3))):
        (tmp_path / name).write_text(text)
        arm = read_arm(str(tmp_path / name))
        assert arm.joints == ("j1", "j2", "j3") and not any("MuJoCo warned" in n for n in arm.notes)
