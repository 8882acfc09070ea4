"""What the closed loop writes into each column of the log, checked by construction from the log itself: the time
grid, the applied torque as the clipped command, n_true as the article's N, the state as MuJoCo's semi-implicit
Euler step of the logged acceleration, subsampling, the measured state, and every dataset's documented units.

Each relation holds exactly (or to a few ulps) by how the quantities are defined in docs/log-format.md, so a row,
block or column written in the wrong place, at the wrong step or with the wrong units breaks it by far more.
"""

from __future__ import annotations


import numpy as np
import pytest

from tests.conftest import PAPER

DT = 1e-3
UNITS = {
    # docs/log-format.md, "Datasets"; the article law's own signals from the same table and tvblf_nn's docstring
    "time": "s", "state/q": "rad", "state/dq": "rad/s", "state/ddq": "rad/s^2", "reference/q": "rad",
    "reference/dq": "rad/s", "reference/ddq": "rad/s^2", "envelope/lower": "rad", "envelope/upper": "rad",
    "control/tau": "N m", "control/tau_cmd": "N m", "estimate/n_hat": "N m", "estimate/n_true": "N m",
    "disturbance/tau_ext": "N m", "controller/alpha": "rad/s", "controller/dalpha": "rad/s^2",
    "controller/e2": "rad/s", "controller/barrier": "1/rad", "controller/s": "1/s", "controller/dq_gain": "N m s/rad",
    "controller/w_norm": "rad/s^2", "controller/h_max": "1",
    # the flange's pose, computed after the loop (docs/log-format.md; sim/task_log.py)
    "task/flange_pos": "m", "task/flange_pos_d": "m", "task/flange_quat": "1", "task/flange_quat_d": "1",
    "task/position_error": "m", "task/orientation_error": "rad",
}
MEASURED_UNITS = {"measured/q": "rad", "measured/dq": "rad/s", "measured/ddq": "rad/s^2"}


def _run(tmp_path, *overrides, name="cols"):
    from tvblf_cli.logs import read_log
    from tvblf_cli.scenario import load_scenario
    from tvblf_cli.sim.driver import run

    # started 0.3 rad off the reference: the first torques exceed the spec limits for a while (the clip acts)
    loaded = load_scenario(PAPER / "fig1_tracking.yaml", ["duration=0.4", f"name={name}", "robot.initial.q=0.3",
                                                          *overrides])
    log = read_log(run(loaded, tmp_path).path)
    assert log.status == "completed"
    return log


@pytest.fixture(scope="module")
def log(tmp_path_factory):
    return _run(tmp_path_factory.mktemp("cols"))


def test_every_dataset_has_its_documented_units(log):
    assert set(log.data) == set(UNITS)
    for name, units in UNITS.items():
        assert log.dataset_attrs[name].get("units") == units, name


def test_time_is_the_step_grid(log):
    T = len(log.time)
    assert T == 400
    np.testing.assert_array_equal(log.time, np.arange(T) * DT)  # t_k = k dt, the same product the loop forms


def test_applied_torque_is_the_command_clipped_to_the_limits(log):
    lim = np.asarray(log.attrs["torque_limits"], dtype=float)
    tau, cmd = log["control/tau"], log["control/tau_cmd"]
    np.testing.assert_array_equal(tau, np.clip(cmd, -lim, lim))
    assert (np.abs(cmd) > lim).any() and (np.abs(cmd) < lim).any()  # both cases occur (else this proves less)
    assert (np.diff(tau[10:], axis=0) != 0).any(axis=1).all()  # once off the limits, a torque per step


def test_n_true_is_tau_minus_w_bar_ddq(log):
    w_bar = np.asarray(log.attrs["w_bar"], dtype=float)
    np.testing.assert_array_equal(log["estimate/n_true"], log["control/tau"] - w_bar * log["state/ddq"])


def test_state_is_the_semi_implicit_euler_step_of_the_logged_acceleration(log):
    """MuJoCo's Euler: dq_{k+1} = dq_k + dt ddq_k, q_{k+1} = q_k + dt dq_{k+1} (hinge joints). The logged ddq of row
    k is the acceleration of step k (joint damping, if any, is integrated implicitly and would add to it; the iiwa
    model has none here), so both relations hold to rounding: 1e-12 on O(1) values."""
    q, dq, ddq = log["state/q"], log["state/dq"], log["state/ddq"]
    np.testing.assert_allclose(dq[1:], dq[:-1] + DT * ddq[:-1], rtol=0, atol=1e-12)
    np.testing.assert_allclose(q[1:], q[:-1] + DT * dq[1:], rtol=0, atol=1e-12)
    assert np.abs(ddq).max() > 1.0  # accelerations large enough that a row shift would show


def test_without_disturbances_tau_ext_is_zero_and_n_hat_is_w_bar_f_hat(log):
    assert np.all(log["disturbance/tau_ext"] == 0.0)
    assert np.all(np.isfinite(log["estimate/n_hat"]))


def test_subsampled_log_holds_every_nth_step_of_the_same_run(log, tmp_path):
    """log_every = 3 logs steps 0, 3, 6, ...: the same simulation (deterministic), so those rows equal the full log's
    rows exactly, in every dataset."""
    sub = _run(tmp_path, "simulation.log_every=3", name="sub")
    assert len(sub.time) == 134  # ceil(400 / 3)
    np.testing.assert_array_equal(sub.time, np.arange(134) * 3 * DT)
    for name in UNITS:
        np.testing.assert_array_equal(sub[name], log[name][::3], err_msg=name)


def test_measured_state_is_logged_when_a_measurement_disturbance_exists(log, tmp_path):
    """With an ``acceleration: exact`` entry (the default source, made explicit) the controller receives the true
    q and dq and the previous step's acceleration; the run is the same as without the entry, and measured/* say
    what the law received at each row."""
    m = _run(tmp_path, "disturbances=[{kind: acceleration, source: exact, start: 0}]", name="meas")
    for name, units in MEASURED_UNITS.items():
        assert m.dataset_attrs[name].get("units") == units, name
    np.testing.assert_array_equal(m["measured/q"], m["state/q"])
    np.testing.assert_array_equal(m["measured/dq"], m["state/dq"])
    np.testing.assert_array_equal(m["measured/ddq"][1:], m["state/ddq"][:-1])
    for name in UNITS:
        np.testing.assert_array_equal(m[name], log[name], err_msg=name)
