"""The log's task/ group (sim/task_log.py): the flange's actual and desired pose from the logged rows, after the
loop, for every run; envelope.task's margin; the Cartesian metrics of compare; the cartesian figure and render's
desired path. Short runs (0.3 s) on the article's preset and on the Panda."""

from __future__ import annotations

import json

import h5py
import numpy as np
import pytest
import yaml

from tests.conftest import EXAMPLES, ROOT

READY = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]


def _run(tmp_path, body, name):
    from tvblf_cli.scenario import load_scenario
    from tvblf_cli.sim.driver import run

    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump({"name": name, **body}, sort_keys=False))
    return run(load_scenario(path), tmp_path / "out").path


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("task")
    sinus = _run(tmp, {"extends": str(ROOT / "configs" / "article.yaml"), "duration": 0.3,
                       "envelope": {"kind": "affine", "task": {"kind": "box", "half": [0.01, 0.02, 0.03]}}}, "sinus")
    circle = _run(tmp, {"duration": 0.3, "robot": {"model": "panda"},
                        "trajectory": {"kind": "cartesian", "posture": READY, "path": {
                            "kind": "circle", "center": [0.307, 0.0, 0.59], "radius": 0.1, "normal": [1.0, 0.0, 0.0],
                            "period": 1.0}},
                        "envelope": {"kind": "affine", "task": {"kind": "tube", "radius": {
                            "initial": 0.01, "final": 1e-4, "rate": 20.0}}},
                        "controller": {"kind": "pd", "kp": 400.0, "kd": 40.0}}, "circle")
    return sinus, circle


def test_task_datasets_are_the_flange_kinematics_of_the_logged_rows(logs):
    """Against Pinocchio's forward kinematics of state/q and reference/q (a second source)."""
    import pinocchio as pin

    from tvblf_cli.robots import build_mujoco, build_pinocchio, read_arm
    from tvblf_cli.robots.flange import add_flange_frame
    from tvblf_cli.robots.model import DEFAULT_ARM, pinocchio_configuration

    arm = read_arm("iiwa14")
    pm, _ = build_pinocchio(DEFAULT_ARM, arm)
    fid = add_flange_frame(pm, build_mujoco(DEFAULT_ARM, arm=arm)[0])
    pd = pm.createData()
    with h5py.File(logs[0]) as f:
        assert f["task/flange_pos"].shape == (len(f["time"]), 3) and f["task/flange_pos"].attrs["units"] == "m"
        for k in (0, 57, len(f["time"]) - 1):
            for qkey, pkey, quat in (("state/q", "task/flange_pos", "task/flange_quat"),
                                     ("reference/q", "task/flange_pos_d", "task/flange_quat_d")):
                pin.framesForwardKinematics(pm, pd, pinocchio_configuration(pm, arm, f[qkey][k]))
                np.testing.assert_allclose(f[pkey][k], pd.oMf[fid].translation, atol=1e-12)
                R = pin.Quaternion(*f[quat][k]).toRotationMatrix()  # Pinocchio's constructor takes w, x, y, z
                np.testing.assert_allclose(R, pd.oMf[fid].rotation, atol=1e-9)
            p, p_d = f["task/flange_pos"][k], f["task/flange_pos_d"][k]
            assert f["task/position_error"][k] == pytest.approx(np.linalg.norm(p - p_d), abs=1e-15)
            margin = np.min(np.array([0.01, 0.02, 0.03]) - np.abs(p - p_d))
            assert f["task/margin"][k] == pytest.approx(margin, abs=1e-15)


def test_tube_margin_and_the_cartesian_metrics(logs, tmp_path):
    from tvblf_cli.analysis.compare import compare, format_table
    from tvblf_cli.logs import read_log

    log = read_log(logs[1])
    t = log.time
    r = (0.01 - 1e-4) * np.exp(-20.0 * t) + 1e-4
    np.testing.assert_allclose(log["task/margin"], r - log["task/position_error"], atol=1e-15)
    cmp = compare(logs[0], [logs[1]], after=0.1)
    task = cmp.runs[1].task
    e = log["task/position_error"][t >= 0.1 - 1e-12]
    assert task["max_pos_err"] == pytest.approx(e.max()) and task["rms_pos_err"] == pytest.approx(np.sqrt(np.mean(e**2)))
    assert task["min_task_margin"] == pytest.approx(log["task/margin"].min())
    assert task["task_violation_time"] == pytest.approx(np.sum(log["task/margin"] < 0) * (t[1] - t[0]))
    text = format_table(cmp)
    assert "== task (the flange, world frame) ==" in text and "max_pos_err [m]" in text
    data = cmp.to_json()
    assert set(data["runs"][1]["task_metrics"]) == set(data["task_units"])
    assert "flange" in cmp.to_csv()


def test_old_log_without_task_group_gives_nan_and_a_note(logs, tmp_path):
    import shutil

    from tvblf_cli.analysis.compare import compare

    old = tmp_path / "old.h5"
    shutil.copy(logs[0], old)
    with h5py.File(old, "a") as f:
        del f["task"]
    cmp = compare(old, [logs[0]], after=0.1)
    assert np.isnan(cmp.runs[0].task["max_pos_err"]) and np.isfinite(cmp.runs[1].task["max_pos_err"])
    assert any("no task/ group" in n for n in cmp.notes)


def test_cartesian_figure_and_render_path(logs, tmp_path, run_cli):
    res = run_cli("plot", str(logs[1]), str(logs[0]), "-f", "cartesian", "-o", str(tmp_path / "fig"))
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "fig" / "cartesian.png").stat().st_size > 10_000
    res = run_cli("render", str(logs[1]), "--path", "-t", "0.2", "--size", "160x120", "-o", str(tmp_path / "r"))
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "r" / "frames.png").exists()


def test_render_path_refused_without_the_group(logs, tmp_path, run_cli):
    import shutil

    old = tmp_path / "old.h5"
    shutil.copy(logs[0], old)
    with h5py.File(old, "a") as f:
        del f["task"]
    res = run_cli("render", str(old), "--path", "-t", "0.1", "--size", "160x120", "-o", str(tmp_path / "r"))
    assert res.returncode == 2 and "task/flange_pos_d" in res.stderr and not (tmp_path / "r").exists()


@pytest.mark.parametrize("task, words", [
    ({"kind": "tube", "radius": 0.0}, "radius"),
    ({"kind": "tube", "radius": {"initial": 0.01, "final": -1.0, "rate": 1.0}}, "final"),
    ({"kind": "box", "half": [0.1, 0.1]}, "half"),
    ({"kind": "sphere"}, "kind"),
])
def test_bad_task_envelope(tmp_path, task, words):
    from tvblf_cli.errors import ScenarioError
    from tvblf_cli.scenario import load_scenario

    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump({"extends": str(ROOT / "configs" / "article.yaml"), "name": "bad",
                                    "duration": 0.1, "envelope": {"kind": "affine", "task": task}}))
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert "envelope.task" in str(info.value) and words in str(info.value)


def test_task_space_law_example_tracks_the_circle(tmp_path):
    """The example law file (compiled, kit's kinematics) keeps the flange on the circle to well under a mm."""
    body = yaml.safe_load((EXAMPLES / "tasks" / "panda_circle_task_space_pd.yaml").read_text())
    body["duration"] = 0.5
    body["controller"]["path"] = str(EXAMPLES / "laws" / "task_space_pd.py")
    path = _run(tmp_path, {k: v for k, v in body.items() if k != "name"}, "law")
    with h5py.File(path) as f:
        assert f["task/position_error"][:].max() < 1e-4
        assert f["task/margin"][:].min() > 0
        assert json.loads(f.attrs["joint_names"]) if isinstance(f.attrs["joint_names"], str) else True


def test_ik_is_reported_in_the_log_and_claims_read_task_metrics(logs):
    from tvblf_cli.analysis.claims import Window
    from tvblf_cli.experiments.reproduce import _metric_lookup
    from tvblf_cli.logs import read_log

    log = read_log(logs[1])
    # knot_every: null: knots 40 ms apart (a smooth circle passes the check at every control instant first time)
    assert log.attrs["ik_knot_spacing"] == pytest.approx(0.04) and log.attrs["ik_knots"] < 20
    assert log.attrs["ik_max_position_error"] < 1e-10
    assert log.attrs["ik_control_position_error"] < 1e-7 and log.attrs["ik_control_orientation_error"] < 1e-7
    assert 0 < log.attrs["ik_seconds"] < 60
    assert "ik_seconds" not in read_log(logs[0]).attrs  # a joint reference has no conversion
    metric_of = _metric_lookup({"circle": log})
    value = metric_of("circle", "min_task_margin", Window(start=0.0))
    assert value.shape == (1,) and value[0] == pytest.approx(log["task/margin"].min())


def _group(path):
    with h5py.File(path) as f:
        return {name: f["task"][name][()] for name in f["task"]}


@pytest.mark.parametrize("float32", [False, True])
def test_the_group_is_computed_on_the_writer_thread_and_equals_the_kinematics_of_the_stored_rows(
        tmp_path, monkeypatch, float32):
    """The task/ rows are computed chunk by chunk on the log writer's thread during the loop (LogWriter.derive), and
    are bit for bit what the same kinematics gives on the log read back whole (task_log.compute, the old post-loop
    way), and what a run with every chunk written in line (no thread) stores. 64-row chunks, so that the run has
    many of them and a partial last one; with log_float32: all, from the float32 rows as stored."""
    import threading

    from tvblf_cli.logs import background
    from tvblf_cli.robots import build_mujoco, read_arm
    from tvblf_cli.robots.model import DEFAULT_ARM
    from tvblf_cli.scenario import load_scenario
    from tvblf_cli.sim import driver, task_log
    from tvblf_cli.tasks import task_envelope

    real_writer, real_call = driver.LogWriter, task_log.TaskRows.__call__
    monkeypatch.setattr(driver, "LogWriter", lambda *a, **k: real_writer(*a, **{**k, "chunk_rows": 64}))
    threads = []

    def call(self, rows):
        threads.append(threading.current_thread().name)
        return real_call(self, rows)

    monkeypatch.setattr(task_log.TaskRows, "__call__", call)
    over = ["duration=0.5", "simulation.log_every=3", "envelope.task={kind: tube, radius: {initial: 0.01, "
            "final: 1.0e-4, rate: 20.0}}"] + (["simulation.log_float32=all"] if float32 else [])
    spec = tmp_path / "thread.yaml"
    spec.write_text(yaml.safe_dump({"extends": str(ROOT / "configs" / "article.yaml"), "name": "thread"}))
    scenario = load_scenario(spec, over)
    path = driver.run(scenario, tmp_path / "thread").path
    rows = -(-501 // 3)
    assert len(threads) == -(-rows // 64) and threads[:-1] == ["tvblf-log-writer"] * (len(threads) - 1)
    got = _group(path)
    model = build_mujoco(DEFAULT_ARM, arm=read_arm("iiwa14"))[0]
    with h5py.File(path) as f:
        assert f["time"].shape == (rows,)
        again = task_log.compute(f, model, 7, margin=lambda t, p, pd: task_envelope.margin(
            scenario.scenario.envelope.task, t, p, pd))
    assert sorted(got) == sorted(name.split("/")[1] for name in again)
    for name, values in again.items():
        stored = got[name.split("/")[1]]
        assert stored.dtype == (np.float32 if float32 else np.float64) and stored.shape[0] == rows
        assert np.array_equal(stored, values.astype(stored.dtype)), name
    monkeypatch.setattr(background.Background, "submit", lambda self, job: job())  # every chunk in line
    inline = _group(driver.run(scenario, tmp_path / "inline").path)
    assert all(np.array_equal(inline[name], got[name]) for name in got) and sorted(inline) == sorted(got)
