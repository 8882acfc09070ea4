"""Issue 25's "done when", as one matrix: every reference kind (waypoints, fourier, file, cartesian) on the three
built-in arms and on a URDF arm, through `validate`, `run`, `compare`, `plot`, `sweep` and `reproduce` (a claim on
each run), from the command line as a user would type it.

What is asserted is what each command must do whatever the numbers: exit 0, a log with the run's rows and the
`task/` group, the flange metrics in compare's output, the figures written, a sweep point per value, a verdict per
claim. The claims' thresholds are loose bounds a tracking law must meet on a 0.3 s task (computed torque on the
controller's perfect model keeps the flange within 5 mm and the joints within 5 mrad even on these fast moves,
0.1 rad in 0.15 s; docs/tasks.md gives the errors measured on the examples),
not numbers copied from a run.
"""

from __future__ import annotations

import json

import h5py
import numpy as np
import pytest
import yaml

from tests.conftest import cli_in_process
from tests.robots.arm_files import chain_urdf

DURATION = 0.3
ARMS = {  # a posture inside every range, and where the flange is asked to go (a short line, orientation free)
    "iiwa14": [0.0, 0.4, 0.0, -1.2, 0.0, 0.8, 0.0],
    "planar2": [0.5, 0.5],
    "panda": [0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8],
    "chain3.urdf": [0.2, 0.4, 0.6],
}
KINDS = ("waypoints", "fourier", "file", "cartesian")


def _flange_start(model: str, q0: list[float]) -> np.ndarray:
    from tvblf_cli.robots.arm import read_arm
    from tvblf_cli.robots.model import RobotOptions
    from tvblf_cli.tasks import ik

    return ik._Flange(RobotOptions(model=model), read_arm(model)).pose(np.array(q0))[0]


def _trajectory(kind: str, model: str, q0: list[float], folder) -> dict:
    q0a = np.array(q0)
    if kind == "waypoints":
        return {"kind": "waypoints", "points": [q0, (q0a + 0.1).tolist(), q0], "times": [0.0, 0.15, DURATION]}
    if kind == "fourier":
        return {"kind": "fourier", "base_frequency": 3.0, "offset": q0, "a": [[0.05] * len(q0)],
                "b": [[0.02] * len(q0)]}
    if kind == "file":
        t = np.linspace(0.0, DURATION, 16)
        rows = np.column_stack([t, q0a[None, :] + 0.05 * np.sin(4.0 * t)[:, None]])
        path = folder / "motion.csv"
        np.savetxt(path, rows, delimiter=",", header="t," + ",".join(f"q{i + 1}" for i in range(len(q0))),
                   comments="")
        return {"kind": "file", "path": str(path)}
    x0 = _flange_start(model, q0)
    # planar2 moves in its x-z plane: the line stays in it
    step = np.array([0.03, 0.0, -0.02]) if model == "planar2" else np.array([0.02, -0.02, 0.02])
    return {"kind": "cartesian", "posture": q0, "orientation": "free",
            "path": {"kind": "line", "start": x0.tolist(), "end": (x0 + step).tolist(), "duration": DURATION}}


def _scenario(folder, model: str, q0: list[float], kind: str):
    n = len(q0)
    body = {"name": f"{kind}", "duration": DURATION,
            "robot": {"model": model},
            "trajectory": _trajectory(kind, model, q0, folder),
            "envelope": {"kind": "affine", "lower": {"scale": 0.0, "offset": -3.0},
                         "upper": {"scale": 0.0, "offset": 3.0}},
            "controller": {"kind": "computed_torque", "kp": [400.0] * n, "kd": [40.0] * n}}
    path = folder / f"{kind}.yaml"
    path.write_text(yaml.safe_dump(body, sort_keys=False))
    return path


@pytest.mark.parametrize("arm", list(ARMS))
def test_every_kind_through_every_command(tmp_path, monkeypatch, capsys, arm):
    monkeypatch.chdir(tmp_path)
    model = arm
    if arm.endswith(".urdf"):
        (tmp_path / arm).write_text(chain_urdf(3))
        model = str(tmp_path / arm)
    q0 = ARMS[arm]
    scenarios = {kind: _scenario(tmp_path, model, q0, kind) for kind in KINDS}
    out = tmp_path / "out"

    logs = {}
    for kind, path in scenarios.items():
        code, stdout, err = cli_in_process(monkeypatch, capsys, "validate", path)
        assert code == 0, f"{arm} {kind} validate: {err}"
        assert "# reference along the run, per joint" in stdout
        code, stdout, err = cli_in_process(monkeypatch, capsys, "run", path, "-o", out)
        assert code == 0, f"{arm} {kind} run: {err}"
        logs[kind] = out / f"{kind}.h5"
        with h5py.File(logs[kind], "r") as f:
            rows = f["time"].shape[0]
            assert rows == round(DURATION / 1e-3)
            assert f["task/flange_pos"].shape == (rows, 3) and f["task/flange_pos_d"].shape == (rows, 3)
            assert f["state/q"].shape == (rows, len(q0))
            # computed torque on a perfect model: the flange within 5 mm of the asked path (0.1 rad in 0.15 s)
            err_pos = np.linalg.norm(f["task/flange_pos"][()] - f["task/flange_pos_d"][()], axis=1)
            assert np.all(np.isfinite(err_pos)) and err_pos.max() < 5e-3, (arm, kind, err_pos.max())

    code, stdout, err = cli_in_process(monkeypatch, capsys, "compare", *logs.values(), "--after", "0.1",
                                       "--json", tmp_path / "compare.json")
    assert code == 0, err
    assert "== task (the flange" in stdout and "max_pos_err" in stdout
    report = json.loads((tmp_path / "compare.json").read_text())
    assert len(report["runs"]) == len(KINDS)
    assert all("max_pos_err" in run["task_metrics"] for run in report["runs"]), report["runs"][0].keys()

    figures = tmp_path / "figs"
    code, stdout, err = cli_in_process(monkeypatch, capsys, "plot", logs["cartesian"], "-f", "cartesian",
                                       "-o", figures)
    assert code == 0, err
    assert list(figures.rglob("*.png"))

    code, stdout, err = cli_in_process(monkeypatch, capsys, "sweep", scenarios["cartesian"], "controller.kp=200,400",
                                       "--jobs", "1", "--after", "0.1", "--out", tmp_path / "sweep")
    assert code == 0, err
    assert len(list((tmp_path / "sweep").rglob("*.h5"))) == 2

    claims = {
        "runs": {kind: {"scenario": str(path)} for kind, path in scenarios.items()},
        "claims": [{"id": f"{kind}_tracks", "statement": f"computed torque tracks the {kind} task",
                    "criteria": [{"kind": "threshold", "run": kind, "metric": "max_e1", "window": {"start": 0.1},
                                  "op": "<", "value": 0.005},
                                 {"kind": "threshold", "run": kind, "metric": "max_pos_err",
                                  "window": {"start": 0.1}, "op": "<", "value": 0.005}],
                    "expected": "reproduced"} for kind in KINDS]}
    claims_path = tmp_path / "claims.yaml"
    claims_path.write_text(yaml.safe_dump(claims, sort_keys=False))
    code, stdout, err = cli_in_process(monkeypatch, capsys, "reproduce", "--claims", claims_path, "--out",
                                       tmp_path / "repro", "--no-figures", "--jobs", "1")
    assert code == 0, err
    verdicts = [line for line in stdout.splitlines() if "_tracks" in line]
    assert len(verdicts) >= len(KINDS) and all("reproduced" in line for line in verdicts), stdout
