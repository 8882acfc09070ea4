"""Figures, pictures and comparisons of logs of other arms: the joint grid follows the arm (1 to 12 joints), the
camera frames an arm of any size, a log renders after its arm file is gone (it holds the file), and compare takes
logs of different arms."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest
import yaml

from tests.conftest import PAPER, read_png
from tests.robots.arm_files import chain_mjcf, chain_urdf

os.environ.setdefault("MUJOCO_GL", "egl")


def _run_arm(folder: Path, name: str, text: str | None, duration: float = 0.3, model: str | None = None,
             armature: object = 0.05) -> Path:
    from tvblf_cli.scenario import load_scenario
    from tvblf_cli.sim.driver import run

    folder.mkdir(parents=True, exist_ok=True)
    if text is not None:
        (folder / name).write_text(text)
    body = {"name": Path(name).stem, "duration": duration, "robot": {"model": model or name, "armature": armature},
            "trajectory": {"kind": "sinusoid", "amplitude": 0.3},
            "controller": {"kind": "tvblf_nn", "w_bar": 0.5}}
    (folder / "case.yaml").write_text(yaml.safe_dump(body, sort_keys=False))
    return run(load_scenario(folder / "case.yaml"), folder / "out").path


@pytest.mark.parametrize("n", [1, 12])
def test_joint_grid_follows_the_arm(tmp_path, n):
    """One panel per joint, titled with the arm's joint names, for 1 and 12 joints (two columns, and one)."""
    from tvblf_cli.figures import FIGURES, Style, load_runs
    from tvblf_cli.figures.panels import COLUMN_PANEL_IN

    log = _run_arm(tmp_path, f"chain{n}.xml", chain_mjcf(n))
    runs = load_runs([log])
    for size in ("double", "single"):
        fig = FIGURES["position_error"](runs, Style(size=size))
        titles = [ax.get_title(loc="left") for ax in fig.axes]
        assert [f"j{i + 1}" for i in range(n)] == [t for t in titles if t in {f"j{i + 1}" for i in range(n)}]
        height = fig.get_size_inches()[1]
        per_joint = 0.9 / 2 if size == "double" else COLUMN_PANEL_IN  # a stacked panel: 0.6 in (fits a column)
        assert height > per_joint * n  # the figure grows with the joints


def test_render_a_urdf_arm_from_its_log_alone(tmp_path, monkeypatch, capsys):
    """The log holds the arm file's text: after the file is deleted the log still renders, framed on the arm."""
    log = _run_arm(tmp_path / "a", "chain3.urdf", chain_urdf(3))
    (tmp_path / "a" / "chain3.urdf").unlink()
    out = tmp_path / "r"
    code = 0
    from tvblf_cli.cli import app

    app(["render", str(log), "--times", "0,0.29", "--size", "320x240", "--out", str(out)], standalone_mode=False)
    frames = sorted(out.glob("frame[0-9]*.png"))
    assert code == 0 and len(frames) == 2
    for frame in frames:
        assert read_png(frame).std() > 10.0
    from tvblf_cli.figures.render import model_from_log
    from tvblf_cli.logs import read_log

    model = model_from_log(read_log(log))
    assert model.nu == 3 and model.body("tool0").id > 0


def test_render_planar2_frames_the_arm(tmp_path):
    """The camera frames the 2 m planar arm as it frames the iiwa: every arm pixel off the border."""
    import mujoco

    from tvblf_cli.figures.render import Scene, frame_camera, model_from_log
    from tvblf_cli.logs import read_log

    log = read_log(_run_arm(tmp_path, "planar2", None, model="planar2", armature="file"))
    model = model_from_log(log)
    qs = [log["state/q"][0], log["state/q"][-1]]
    scene = Scene(model, 320, 240, frame_camera(model, qs, aspect=320 / 240))
    try:
        for q in qs:
            scene.render(q)
            scene.renderer.enable_segmentation_rendering()
            seg = scene.renderer.render()
            scene.renderer.disable_segmentation_rendering()
            body = model.geom_bodyid[np.clip(seg[:, :, 0], 0, None)]
            arm = (seg[:, :, 1] == int(mujoco.mjtObj.mjOBJ_GEOM)) & (body > 0)
            assert not np.concatenate([arm[0], arm[-1], arm[:, 0], arm[:, -1]]).any()
            assert arm.mean() > 0.01
    finally:
        scene.close()


def test_compare_logs_of_different_arms(tmp_path):
    """planar2 against the iiwa14: each run keeps its own joints; ratios only between joints of the same name."""
    from tvblf_cli.analysis.compare import compare, format_table
    from tvblf_cli.scenario import load_scenario
    from tvblf_cli.sim.driver import run

    iiwa = run(load_scenario(PAPER / "fig1_tracking.yaml", ["duration=0.3"]), tmp_path / "iiwa").path
    planar = _run_arm(tmp_path / "p", "planar2", None, model="planar2", armature="file")
    chain = _run_arm(tmp_path / "c", "chain3.xml", chain_mjcf(3).replace('name="j1"', 'name="joint1"'))
    cmp = compare(iiwa, [planar, chain], after=0.0)
    assert cmp.joints == [f"joint{i}" for i in range(1, 8)]
    assert cmp.runs[1].joints == ["shoulder", "elbow"] and cmp.runs[2].joints == ["joint1", "j2", "j3"]
    assert np.all(np.isnan(cmp.runs[1].ratio["rms_e1"]))
    chain_ratio = cmp.runs[2].ratio["rms_e1"]
    assert np.isfinite(chain_ratio[0]) and np.all(np.isnan(chain_ratio[1:]))
    np.testing.assert_allclose(chain_ratio[0], cmp.runs[2].metrics["rms_e1"][0] / cmp.runs[0].metrics["rms_e1"][0])
    text = format_table(cmp)
    assert "has other joints than the baseline (2: shoulder, elbow)" in text and "shoulder" in text
    rows = [r.split(",") for r in cmp.to_csv().splitlines()[1:]]
    assert {r[5] for r in rows if r[1] == "planar2" and r[5] != "flange"} == {"shoulder", "elbow"}  # flange: task metrics
    assert json.loads(json.dumps(cmp.to_json()))["runs"][1]["joints"] == ["shoulder", "elbow"]
