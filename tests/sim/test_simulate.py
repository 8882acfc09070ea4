"""End-to-end runs of the closed loop: the article's experiment, a binding funnel, divergence."""

from __future__ import annotations

import numpy as np
import pytest

from tvblf_cli.errors import ScenarioError, SimulationDiverged
from tvblf_cli.logs import REQUIRED_DATASETS, read_log
from tvblf_cli.analysis.metrics import constraint_margin, position_error
from tvblf_cli.scenario import load_scenario
from tvblf_cli.sim.driver import run
from tests.conftest import EXAMPLES, PAPER


@pytest.fixture(scope="module")
def fig1_log(tmp_path_factory):
    out = tmp_path_factory.mktemp("fig1")
    return read_log(run(load_scenario(PAPER / "fig1_tracking.yaml"), out).path)


def test_fig1_tracks_every_joint_inside_the_envelope(fig1_log):
    """Issue 2's acceptance: after t = 2 s every joint's max |theta - theta_d| < 0.02 rad, strictly inside."""
    log = fig1_log
    assert log.status == "completed"
    assert log.time[-1] == pytest.approx(19.999)
    late = log.time >= 2.0
    assert np.abs(position_error(log)[late]).max(axis=0).max() < 0.02
    assert constraint_margin(log).min() > 0.0


def test_fig1_log_has_every_dataset_and_attribute(fig1_log):
    log = fig1_log
    for name in REQUIRED_DATASETS:
        assert name in log.data
        assert log[name].shape[0] == 20000
        assert log.dataset_attrs[name]["units"]
    for key in ("schema_version", "tvblf_version", "scenario_name", "scenario_yaml", "status", "controller",
                "mujoco_version", "pinocchio_version", "created_utc", "wall_time_s", "steps"):
        assert key in log.attrs
    assert log.attrs["steps"] == 20000 and log.controller == "tvblf_nn"


def test_n_true_is_the_articles_lumped_term(fig1_log):
    """n_true = tau - W_bar ddq (eq. 2), which equals (W - W_bar) ddq + C + G (eq. 3 with the sign fixed) here."""
    log = fig1_log
    w_bar = np.array([100, 250, 80, 10, 5, 5, 5.0])
    np.testing.assert_allclose(log["estimate/n_true"], log["control/tau"] - w_bar * log["state/ddq"], rtol=1e-12)


def test_applied_torque_is_the_clipped_command(tmp_path, write_scenario):
    path = write_scenario({"duration": 0.5, "robot": {"torque_limits": 2.0}}, name="clip.yaml")
    log = read_log(run(load_scenario(path), tmp_path).path)
    np.testing.assert_array_equal(log["control/tau"], np.clip(log["control/tau_cmd"], -2.0, 2.0))
    assert np.abs(log["control/tau_cmd"]).max() > 2.0


def test_tight_funnel_keeps_theta_inside(tmp_path):
    log = read_log(run(load_scenario(EXAMPLES / "tight_funnel.yaml"), tmp_path).path)
    assert log.status == "completed"
    final_band = log["envelope/upper"][-1] - log["reference/q"][-1]
    assert np.all(final_band < 0.006)  # a few milliradians: the envelope binds
    assert constraint_margin(log).min() > 0.0


def test_zero_order_hold_between_control_updates(tmp_path, write_scenario):
    path = write_scenario({"duration": 0.1, "simulation": {"timestep": 0.0005, "control_period": 0.002}},
                          name="zoh.yaml")
    log = read_log(run(load_scenario(path), tmp_path).path)
    tau = log["control/tau"]
    assert np.array_equal(tau[0], tau[3]) and not np.array_equal(tau[3], tau[4])


def test_log_every_decimates(tmp_path, write_scenario):
    path = write_scenario({"duration": 1.0, "simulation": {"log_every": 10}}, name="deci.yaml")
    log = read_log(run(load_scenario(path), tmp_path).path)
    assert len(log.time) == 100
    np.testing.assert_allclose(np.diff(log.time), 0.01)


def test_divergence_stops_the_run_and_keeps_the_log(tmp_path, write_scenario):
    """No armature and the article's W_bar: the loop gain K2 W_bar/W explodes at 1 kHz (derivation notes 5.1)."""
    path = write_scenario({"duration": 2.0, "robot": {"armature": "none", "torque_limits": "none"}}, name="div.yaml")
    with pytest.raises(SimulationDiverged, match="diverged"):
        run(load_scenario(path), tmp_path)
    log = read_log(tmp_path / "div.h5")
    assert log.status == "diverged"
    assert log.attrs["status_reason"]
    assert 0 < len(log.time) < 2000
    assert np.all(np.isfinite(log["state/q"]))


@pytest.mark.parametrize("case, overrides, reason", [
    ("range", {"robot": {"armature": "none", "torque_limits": "none"}}, "left its mechanical range"),
    ("mujoco", {"controller": {"k2": 1e14}, "robot": {"torque_limits": "none"},
                "simulation": {"joint_range_margin": 1e9}}, "MuJoCo reported"),
])
def test_a_divergence_ends_at_the_step_that_failed(tmp_path, write_scenario, case, overrides, reason):
    """The loop checks the state after each step; the failing step is the last one logged (its row holds the state
    before it), so at log_every 1 the log has one row per step done and ends at the status time."""
    path = write_scenario({"duration": 2.0, **overrides}, name=f"div_{case}.yaml")
    with pytest.raises(SimulationDiverged, match=reason):
        run(load_scenario(path), tmp_path)
    log = read_log(tmp_path / f"div_{case}.h5")
    assert log.attrs["steps"] == len(log.time) and len(log.time) < 2000
    assert log.attrs["status_time"] == log.time[-1]
    assert f"(step {len(log.time) - 1})" in log.attrs["status_reason"]


def test_infeasible_envelope_is_refused_before_running(tmp_path, write_scenario):
    path = write_scenario({"duration": 1.0, "envelope": {"kind": "affine", "lower": {"scale": 1.0, "offset": 0.1}}},
                          name="bad_env.yaml")
    with pytest.raises(ScenarioError, match="k_a"):
        run(load_scenario(path), tmp_path)
    assert not (tmp_path / "bad_env.h5").exists()


def test_initial_state_outside_envelope_is_refused(tmp_path, write_scenario):
    path = write_scenario({"duration": 1.0, "robot": {"initial": {"q": 0.5}},
                           "envelope": {"kind": "funnel", "below": {"initial": 0.1, "final": 0.1, "rate": 0.0},
                                        "above": {"initial": 0.1, "final": 0.1, "rate": 0.0}}}, name="bad_q0.yaml")
    with pytest.raises(ScenarioError, match="robot.initial.q.*outside_envelope: allow"):
        run(load_scenario(path), tmp_path)
    assert not (tmp_path / "bad_q0.h5").exists()


def test_a_start_outside_the_envelope_runs_when_allowed(tmp_path, write_scenario):
    """robot.initial.outside_envelope: allow is the experiment of scenarios/constrained/narrow_*: the log's first
    row is the requested start, outside the band (a negative margin)."""
    path = write_scenario({"duration": 0.05, "robot": {"initial": {"q": 0.5, "outside_envelope": "allow"}},
                           "envelope": {"kind": "funnel", "below": {"initial": 0.1, "final": 0.1, "rate": 0.0},
                                        "above": {"initial": 0.1, "final": 0.1, "rate": 0.0}}}, name="q0_out.yaml")
    log = read_log(run(load_scenario(path), tmp_path).path)
    assert log.status == "completed"
    np.testing.assert_array_equal(log["state/q"][0], np.full(7, 0.5))
    assert np.all(log["envelope/upper"][0] < 0.5)


def test_same_scenario_twice_is_bit_identical(tmp_path, write_scenario):
    path = write_scenario({"duration": 0.5}, name="det.yaml")
    a = read_log(run(load_scenario(path), tmp_path / "a").path)
    b = read_log(run(load_scenario(path), tmp_path / "b").path)
    for name in a.data:
        assert np.array_equal(a[name], b[name]), name


def test_writer_chunk_boundaries_do_not_change_the_log(tmp_path):
    """The loop writes rows in place into the writer's chunks and stops where a chunk is full, so the chunk size
    (here 7 rows, which no chunk of physics steps, event or log_every divides) changes where run_chunk returns, never
    what is logged: every dataset equals that of a run in one chunk. A payload picked up and dropped (events) and
    log_every 3 (rows at steps 0, 3, 6, ...) put boundaries between rows and at events."""
    from tvblf_cli.logs import LogWriter
    from tvblf_cli.sim.driver import build_plant, log_columns, simulate

    loaded = load_scenario(EXAMPLES / "payload.yaml",
                           ["duration=0.1", "disturbances.0.start=0.0305", "disturbances.0.end=0.07",
                            "simulation.log_every=3"])
    logs = {}
    for name, chunk_rows in (("small", 7), ("one", 4096)):
        plant = build_plant(loaded.scenario, loaded.arm)
        w = LogWriter(tmp_path / f"{name}.h5", log_columns(plant), chunk_rows=chunk_rows)
        status, _, steps, _ = simulate(plant, w)
        assert (status, steps) == ("completed", 100)
        assert w.rows == 34  # steps 0, 3, ..., 99
        w.set_attrs({"schema_version": 1})
        w.finish()
        import h5py

        with h5py.File(tmp_path / f"{name}.h5") as f:
            logs[name] = {k: f[k][()] for k, _, _ in log_columns(plant)}
    assert np.abs(np.diff(logs["one"]["disturbance/tau_ext"], axis=0)).max() > 0  # the payload acted
    for name, values in logs["one"].items():
        np.testing.assert_array_equal(logs["small"][name], values, err_msg=name)
    np.testing.assert_allclose(logs["one"]["time"], np.arange(34) * 0.003, rtol=0, atol=1e-12)


def test_simulate_refuses_a_writer_laid_out_for_another_plant(tmp_path):
    """The loop writes into the writer's buffer without bounds checks: a writer of other columns must be refused."""
    from tvblf_cli.logs import LogWriter
    from tvblf_cli.sim.driver import build_plant, log_columns, simulate

    plant = build_plant(load_scenario(PAPER / "fig1_tracking.yaml", ["duration=0.01"]).scenario)
    w = LogWriter(tmp_path / "x.h5", log_columns(plant)[:-1])
    with pytest.raises(ValueError, match="log_columns"):
        simulate(plant, w)
    w.abort()


def test_the_compiled_loop_releases_the_gil():
    """The log writer's thread writes a full chunk while the loop fills the next one (tvblf_cli/logs/background.py):
    that overlap needs the loop compiled with nogil."""
    from tvblf_cli.sim import loop

    assert loop.run_chunk.targetoptions.get("nogil") is True
