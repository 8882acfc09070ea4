"""The command line as a user meets it: real processes, real exit codes, one-line errors."""

from __future__ import annotations

import json

from tests.conftest import PAPER


def test_help_lists_commands(run_cli):
    res = run_cli("--help")
    assert res.returncode == 0
    for cmd in ("run", "validate", "schema"):
        assert cmd in res.stdout


def test_run_writes_log_and_prints_summary(run_cli, tmp_path):
    res = run_cli("run", PAPER / "fig1_tracking.yaml", "duration=1.5", "--out", tmp_path / "o")
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "o" / "fig1_tracking.h5").exists()
    assert "joint7" in res.stdout and "status: completed" in res.stdout


def test_bad_input_is_one_line_and_exit_2(run_cli, tmp_path):
    cases = [
        (("run", tmp_path / "missing.yaml"), "no such file"),
        (("run", PAPER / "fig1_tracking.yaml", "controller.k22=1"), "controller.k22: unknown key"),
        (("run", PAPER / "fig1_tracking.yaml", "simulation.control_period=0.0015"), "whole multiple"),
        (("validate", PAPER / "fig1_tracking.yaml", "duration=-2"), "duration"),
    ]
    not_yaml = tmp_path / "not.yaml"
    not_yaml.write_text("key: [unclosed\n")
    cases.append((("run", not_yaml), "YAML syntax error"))
    for args, expected in cases:
        res = run_cli(*args, "--out", tmp_path / "o2") if args[0] == "run" else run_cli(*args)
        assert res.returncode == 2, (args, res.stderr)
        lines = res.stderr.strip().splitlines()
        assert len(lines) == 1 and expected in lines[0], (args, res.stderr)
        assert "Traceback" not in res.stderr
    assert not (tmp_path / "o2").exists() or not any((tmp_path / "o2").iterdir())


def test_diverged_run_exits_3_and_keeps_log(run_cli, tmp_path):
    res = run_cli("run", PAPER / "fig1_tracking.yaml", "robot.armature=none", "robot.torque_limits=none",
                  "duration=2", "--out", tmp_path)
    assert res.returncode == 3, res.stderr
    assert "diverged" in res.stderr and (tmp_path / "fig1_tracking.h5").exists()
    assert "status: diverged" in res.stdout


def test_validate_prints_resolved_scenario(run_cli):
    res = run_cli("validate", PAPER / "fig1_tracking.yaml", "controller.k2=10")
    assert res.returncode == 0, res.stderr
    assert "k2: 10" in res.stdout and "kind: tvblf_nn" in res.stdout


def test_schema_prints_json(run_cli):
    res = run_cli("schema")
    assert res.returncode == 0
    assert json.loads(res.stdout)["title"] == "tvblf scenario"


def test_usage_errors_exit_2_without_traceback(run_cli):
    for args in (("run",), ("nosuch",), ("run", "--no-such-option", "x.yaml")):
        res = run_cli(*args)
        assert res.returncode == 2, (args, res.stderr)
        assert "Traceback" not in res.stderr and "Error" in res.stderr


def test_version_is_the_packages_and_the_one_logs_record(run_cli, tmp_path):
    """`tvblf --version` prints the version pyproject.toml declares, which every log records as tvblf_version."""
    import tomllib

    import h5py

    import tvblf_cli
    from tests.conftest import ROOT

    declared = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    assert tvblf_cli.__version__ == declared
    res = run_cli("--version")
    assert res.returncode == 0, res.stderr
    assert res.stdout.startswith(f"tvblf {declared} (mujoco ") and len(res.stdout.strip().splitlines()) == 1
    res = run_cli("run", PAPER / "fig1_tracking.yaml", "duration=0.01", "--out", tmp_path / "o", "--quiet")
    assert res.returncode == 0, res.stderr
    with h5py.File(tmp_path / "o" / "fig1_tracking.h5") as f:
        assert f.attrs["tvblf_version"] == declared
