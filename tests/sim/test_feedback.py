"""simulation.feedback: implicit — the same law, integrated with its velocity feedback treated implicitly.

What must hold (docs/performance.md, "Implicit velocity feedback"):
* the laws' dq_gain is the derivative of their torque with respect to the measured velocity;
* the logged applied torque and acceleration are what the plant integrated (inverse dynamics reproduces them);
* explicit and implicit runs converge to the same torques as the step shrinks (first order in the step);
* with the article's gains and no drive inertia, explicit 1 ms diverges while implicit 1 ms matches a converged
  fine-step explicit run's maximum errors within a few percent.
"""

from __future__ import annotations

import numpy as np
import pytest

from tvblf_cli.errors import ScenarioError, SimulationDiverged
from tvblf_cli.logs import read_log
from tvblf_cli.scenario import load_scenario
from tvblf_cli.sim.driver import run
from tests.conftest import PAPER, cli_in_process

FIG1 = PAPER / "fig1_tracking.yaml"
IMPLICIT = ["simulation.integrator=implicitfast", "simulation.feedback=implicit"]


def _run(tmp_path, name, overrides):
    loaded = load_scenario(FIG1, [f"name={name}", *overrides])
    return read_log(run(loaded, tmp_path).path)


def test_implicit_needs_the_implicitfast_integrator():
    with pytest.raises(ScenarioError, match="feedback: implicit needs integrator: implicitfast"):
        load_scenario(FIG1, ["simulation.feedback=implicit"])


@pytest.mark.parametrize("kind", ["pd", "computed_torque", "smc"])
def test_implicit_with_a_law_without_dq_gain_is_refused(kind, tmp_path, monkeypatch, capsys):
    """It used to run explicitly while the log's resolved scenario said implicit: one line, exit 2, no output."""
    out = tmp_path / "out"
    code, _, err = cli_in_process(monkeypatch, capsys, "run", FIG1, *IMPLICIT, f"controller={{kind: {kind}}}",
                                  "duration=0.01", "--out", out)
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1
    assert "simulation.feedback: implicit needs a law that logs a dq_gain signal" in err and kind in err
    assert not out.exists() or not any(out.iterdir())


@pytest.mark.parametrize("kind", ["tvblf_nn", "nn"])
@pytest.mark.parametrize("offset", [0.01, 3.0], ids=["sat-linear", "sat-saturated"])
def test_dq_gain_is_the_torque_derivative_in_dq(kind, offset):
    """Central difference of the compiled law in dq against its reported dq_gain. With the network's weights at 0
    and Gamma = 0 the law is exactly affine in dq on either side of the sat corner, so the only error is rounding:
    ~1e-16 * |tau| / step = 1e-16 * 1e3 / 1e-6 = 1e-7 relative at worst; 1e-6 is the tolerance."""
    from tvblf_cli.tasks import envelope, reference
    from tvblf_cli.laws.door import Stepper

    loaded = load_scenario(FIG1, [f"controller={{kind: {kind}, rbf: {{gamma: 0.0}}}}"])
    step = Stepper.of(loaded.scenario.controller)
    packed = step.law
    assert packed.dq_gain_aux >= 0 and packed.aux_names[packed.dq_gain_aux] == "dq_gain"
    n, t = 7, 0.7
    ref = [np.zeros(n) for _ in range(4)]
    ek, eP = envelope.pack(loaded.scenario.envelope, n)
    rk, rP = reference.pack(loaded.scenario.trajectory, n)
    reference.evaluate(rk, rP, t, *ref)
    env, lo, up = np.zeros((6, n)), np.zeros(n), np.zeros(n)
    envelope.evaluate(ek, eP, t, ref[0], ref[1], ref[2], lo, up, env)
    q = ref[0] + np.linspace(-0.02, 0.02, n)
    dq0 = ref[1] + offset * np.linspace(-1.0, 1.0, n) + 1e-3  # |r| far below or above sat_width (1 rad/s)

    def law(dq):
        out = step(q, dq, ref[2].copy(), ref[0], ref[1], ref[2], env, t=t)
        return out.tau, out.aux[packed.dq_gain_aux]

    _, gain = law(dq0)
    h = 1e-6
    for j in range(n):
        plus, minus = dq0.copy(), dq0.copy()
        plus[j] += h
        minus[j] -= h
        fd = (law(plus)[0][j] - law(minus)[0][j]) / (2 * h)
        assert fd == pytest.approx(gain[j], rel=1e-6), (kind, j)
    assert (gain < 0).all()  # velocity feedback is damping


@pytest.mark.parametrize("feedback", ["explicit", "implicit"])
def test_logged_torque_and_acceleration_are_what_the_plant_integrated(tmp_path, feedback):
    """Inverse dynamics of each logged (q, dq, ddq) gives the logged applied torque, so n_true = tau - W_bar ddq is
    the article's N for the plant as simulated in both modes. In implicit mode MuJoCo's d.qacc and d.actuator_force
    are the explicit, start-of-step values; they differ from what implicitfast integrated by g h qacc, ~1-10 N m
    here, so logging them would fail this by 1e8 times the tolerance. Tolerance 1e-8 N m: the torque is the
    difference of terms of size |g dq| <~ 1e4 N m (rounding 1e-12) and ddq is a difference quotient (1e-13 rad/s^2)."""
    import mujoco

    from tvblf_cli.robots import build_mujoco

    extra = IMPLICIT if feedback == "implicit" else ["simulation.integrator=implicitfast"]
    log = _run(tmp_path, feedback, ["duration=0.2", *extra])
    s = load_scenario(FIG1, ["duration=0.2", *extra]).scenario
    m, d = build_mujoco(s.robot, s.simulation)
    tau = np.zeros_like(log["control/tau"])
    for k in range(len(log.time)):
        d.qpos[:] = log["state/q"][k]
        d.qvel[:] = log["state/dq"][k]
        d.qacc[:] = log["state/ddq"][k]
        mujoco.mj_inverse(m, d)
        tau[k] = d.qfrc_inverse
    np.testing.assert_allclose(tau, log["control/tau"], rtol=0, atol=1e-8)
    if feedback == "implicit":
        # the implicit part is not negligible here: applied torque != the law's torque at its update
        assert np.abs(log["control/tau"] - log["control/tau_cmd"]).max() > 1e-3


@pytest.mark.parametrize("feedback", ["explicit", "implicit"])
def test_logged_n_true_is_eq3_by_pinocchio(tmp_path, feedback):
    """The loop computes n_true = tau - W_bar ddq from quantities the step already produced (no mass matrix, no
    bias forces). Pinocchio, the second source of dynamics, gives eq. 3 independently: (W - W_bar) ddq + C + G =
    rnea(q, dq, ddq) - W_bar ddq. The two libraries agree to 1e-9 relative (tests/robots/test_model.py), hence the
    tolerance 1e-9 of the terms' size."""
    import pinocchio as pin

    from tvblf_cli.robots import build_pinocchio

    extra = IMPLICIT if feedback == "implicit" else []
    log = _run(tmp_path, f"pin_{feedback}", ["duration=0.2", *extra])
    pm, pd = build_pinocchio(load_scenario(FIG1).scenario.robot)
    w_bar = np.asarray(log.attrs["w_bar"])
    q, dq, ddq = log["state/q"], log["state/dq"], log["state/ddq"]
    eq3 = np.array([pin.rnea(pm, pd, q[k], dq[k], ddq[k]) for k in range(len(q))]) - w_bar * ddq
    scale = np.abs(eq3).max() + np.abs(w_bar * ddq).max()
    np.testing.assert_allclose(log["estimate/n_true"], eq3, rtol=0, atol=1e-9 * scale)


def test_clipped_joints_hold_their_limit_exactly(tmp_path):
    """A saturated drive has no velocity feedback: where the command exceeds the limit the applied torque is the
    limit itself (bit for bit), and elsewhere it follows the law's linear velocity feedback within the step."""
    log = _run(tmp_path, "clip", ["duration=0.5", "robot.torque_limits=2.0", *IMPLICIT])
    cmd, tau = log["control/tau_cmd"], log["control/tau"]
    clipped = np.abs(cmd) > 2.0
    assert clipped.any() and (~clipped).any()
    np.testing.assert_array_equal(tau[clipped], np.clip(cmd, -2.0, 2.0)[clipped])


def _max_abs_tau_diff(a, b):
    return float(np.abs(a["control/tau"] - b["control/tau"]).max())


def test_explicit_and_implicit_converge_to_the_same_torques(tmp_path):
    """Same law, two integrations: their difference is O(h). Logged at common times (every 1 ms) for h = 1 ms,
    250 us, 62.5 us, each 4x refinement must shrink the largest torque difference by at least 3x (first order gives
    4x; measured 5.5x then 4.0x), and at 62.5 us it must be below 0.1 % of the largest torque."""
    diffs, peak = [], 0.0
    for h, every in ((1e-3, 1), (2.5e-4, 4), (6.25e-5, 16)):
        common = ["duration=0.5", f"simulation.timestep={h!r}", f"simulation.log_every={every}"]
        ex = _run(tmp_path / f"ex{every}", "ex", common)
        im = _run(tmp_path / f"im{every}", "im", common + IMPLICIT)
        assert len(ex.time) == len(im.time) == 500
        diffs.append(_max_abs_tau_diff(ex, im))
        peak = max(peak, float(np.abs(ex["control/tau"]).max()))
    assert diffs[0] / diffs[1] > 3.0 and diffs[1] / diffs[2] > 3.0, diffs
    assert diffs[2] < 1e-3 * peak, (diffs, peak)


def test_article_gains_without_drive_inertia(tmp_path):
    """The side study of issue 7: armature none, the article's gains, no torque limits (so divergence is not
    masked by saturation). Explicit 1 ms diverges within milliseconds (K2 W_bar/W h is ~150 on the wrist); explicit
    10 us is converged (5 us gives the same maxima to 3e-4); implicit 1 ms must match its per-joint maximum
    position error within 5 % ("a few percent"). Measured: -1.6 % to -2.3 %."""
    base = ["duration=1.0", "robot.armature=none", "robot.torque_limits=none"]
    with pytest.raises(SimulationDiverged):
        _run(tmp_path / "ex1ms", "ex1ms", base)
    diverged = read_log(tmp_path / "ex1ms" / "ex1ms.h5")
    assert diverged.time[-1] < 0.05
    im = _run(tmp_path / "im", "im1ms", base + IMPLICIT)
    fine = _run(tmp_path / "fine", "ex10us", base + ["simulation.timestep=1e-5", "simulation.log_every=100"])
    assert im.status == fine.status == "completed"
    e_im = np.abs(im["state/q"] - im["reference/q"]).max(axis=0)
    e_fine = np.abs(fine["state/q"] - fine["reference/q"]).max(axis=0)
    np.testing.assert_allclose(e_im, e_fine, rtol=0.05)
