"""Sliding-mode control: the law against Pinocchio's inverse dynamics, and the boundary layer against chattering."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from tvblf_cli.laws.builtin import smc
from tvblf_cli.laws.door import Stepper
from tvblf_cli.logs import read_log
from tvblf_cli.analysis.metrics import all_metrics
from tvblf_cli.robots import build_pinocchio
from tvblf_cli.scenario import RobotSpec, load_scenario
from tvblf_cli.sim.driver import run
from tests.conftest import EXAMPLES


def test_switching_function():
    assert smc.switching(0.3, 0.0) == 1.0 and smc.switching(-1e-300, 0.0) == -1.0 and smc.switching(0.0, 0.0) == 0.0
    assert smc.switching(0.01, 0.05) == pytest.approx(0.2) and smc.switching(-0.2, 0.05) == -1.0


@pytest.mark.parametrize("phi", [0.0, 0.3])
def test_law_written_out_with_pinocchio(phi):
    """tau = rnea(q, dq, ddqd - lam de1) - K sat(s/phi), s = de1 + lam e1, on a model with 10 % heavier links."""
    cfg = smc.SmcConfig(lam=[5, 6, 7, 8, 9, 10, 11], k=3.0, boundary_layer=phi, model_error={"mass_scale": 1.1})
    step = Stepper.of(cfg)
    rng = np.random.default_rng(8)
    q, dq, qd, dqd, ddqd = (rng.uniform(-1, 1, 7) for _ in range(5))
    out = step(q, dq, np.zeros(7), qd, dqd, ddqd, np.zeros((6, 7)))
    tau = out.tau
    pm, pd = build_pinocchio(RobotSpec())
    for j in range(1, 8):
        inertia = pm.inertias[j]
        pm.inertias[j] = pin.Inertia(inertia.mass * 1.1, inertia.lever, inertia.inertia * 1.1)
    lam = np.arange(5.0, 12.0)
    de1 = dq - dqd
    s = de1 + lam * (q - qd)
    sw = np.sign(s) if phi == 0 else np.clip(s / phi, -1, 1)
    expected = pin.rnea(pm, pd, q, dq, ddqd - lam * de1) - 3.0 * sw
    np.testing.assert_allclose(tau, expected, rtol=0, atol=1e-10 * np.abs(expected).max())
    np.testing.assert_allclose(out.signals["s"], s, rtol=1e-14)


@pytest.fixture(scope="module")
def smc_pair(tmp_path_factory):
    out = tmp_path_factory.mktemp("smc")
    logs = {}
    for phi in (0.0, 0.5):
        loaded = load_scenario(EXAMPLES / "smc.yaml", ["duration=4", f"controller.boundary_layer={phi}",
                                                        f"name=smc_{phi}"])
        logs[phi] = read_log(run(loaded, out).path)
    return logs


def test_zero_boundary_layer_chatters_measurably_more(smc_pair):
    """sign(s) flips the torque by up to 2K every 1 ms period once s reaches 0 (a wide layer keeps it smooth). The
    metrics must see it on every joint: total variation rises by 2K/dt against the smooth law's tens of N m/s, the
    torque's power above 10 Hz by ~K^2 against numerical noise, and the acceleration error changes sign at a large
    fraction of the 1 kHz rate instead of with the trajectory. The factors below are far inside those gaps."""
    sharp = all_metrics(smc_pair[0.0])
    wide = all_metrics(smc_pair[0.5])
    for log in smc_pair.values():
        assert log.status == "completed"
    assert np.all(sharp["tv_tau"] > 100 * wide["tv_tau"])
    assert np.all(sharp["hf_tau"] > 1e6 * wide["hf_tau"])
    assert np.all(sharp["hf_ddq"] > 1e6 * wide["hf_ddq"])
    assert np.all(sharp["zcr_dde1"] > 100.0) and np.all(wide["zcr_dde1"] < 10.0)
    # and both track: the chattering is not a failure to follow the reference
    assert np.all(sharp["max_e1"] < 1e-3) and np.all(wide["max_e1"] < 1e-3)
