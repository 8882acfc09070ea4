"""The article's law, piece by piece, against hand computation and finite differences."""

from __future__ import annotations

import numpy as np
import pytest

from tvblf_cli.laws.builtin.tvblf_nn import TvblfNnConfig, barrier_term, prepare
from tvblf_cli.laws.door import Stepper
from tvblf_cli.laws.rbf import network_output, network_step
from tvblf_cli.logs import read_log
from tvblf_cli.scenario import load_scenario
from tvblf_cli.sim.driver import run


def test_barrier_is_continuous_and_smooth_at_zero():
    for p in (1, 2, 3):
        eps = 1e-7
        lo = barrier_term(-eps, 2.0, p)
        hi = barrier_term(eps, 3.0, p)
        assert abs(lo) < 1e-6 and abs(hi) < 1e-6
        assert barrier_term(0.0, 2.0, p) == 0.0
    # p = 2: A ~ e^3/k^4 near zero, so its slope vanishes at 0 (C1)
    assert barrier_term(1e-3, 1.0, 2) / 1e-3 < 1e-5


@pytest.mark.parametrize("p", [1, 2, 3])
def test_barrier_grows_without_bound_at_both_edges(p):
    ka, kb = 0.8, 1.3
    below = [abs(barrier_term(-ka * (1 - d), ka, p)) for d in (1e-1, 1e-2, 1e-3, 1e-4)]
    above = [barrier_term(kb * (1 - d), kb, p) for d in (1e-1, 1e-2, 1e-3, 1e-4)]
    assert np.all(np.diff(below) > 0) and np.all(np.diff(above) > 0)
    assert below[-1] > 1e3 and above[-1] > 1e3
    # each decade closer to the edge multiplies the barrier by about ten (a simple pole at the edge)
    assert above[-1] / above[-2] == pytest.approx(10, rel=0.01)
    # the lower edge uses k_a, the upper k_b (the switch of eq. 8)
    assert barrier_term(-0.5, ka, p) == pytest.approx(-(0.5 ** (2 * p - 1)) / (ka ** (2 * p) - 0.5 ** (2 * p)))
    assert barrier_term(0.5, kb, p) == pytest.approx(0.5 ** (2 * p - 1) / (kb ** (2 * p) - 0.5 ** (2 * p)))


def test_network_output_matches_hand_computation():
    cfg = TvblfNnConfig()
    packed = prepare(cfg, 7)
    X, I = packed["X"], packed["I"]
    S = np.zeros((7, 7))
    S[2] = np.arange(1.0, 8.0)
    q, dq, ddq = 0.3, -0.7, 0.2
    c = np.array([-1.5, -1.0, -0.5, 0.0, 0.5, 1.0, 1.5])
    h = np.exp(-((q - c) ** 2 + (dq - c) ** 2 + (ddq - c) ** 2) / (2 * 0.4 ** 2))
    expected = float(np.dot(np.arange(1.0, 8.0), h))
    got = network_output(S, X, I, 2, 0.4, q, dq, ddq, 0, 0, 0, 0, 0, 0, 0, 0.0, 0.0, 0.0)
    assert got == pytest.approx(expected, rel=1e-14)
    # one adaptive step: W <- W - gamma dt (h e2 + sigma W)
    before = S[2].copy()
    network_output(S, X, I, 2, 0.4, q, dq, ddq, 0, 0, 0, 0, 0, 0, 0, 0.25, 5.0 * 1e-3, 0.01)
    np.testing.assert_allclose(S[2], before - 5e-3 * (h * 0.25 + 0.01 * before), rtol=1e-14)


def test_far_from_every_centre_nothing_is_active_and_nothing_is_learned():
    """An input 1000 rad from every centre: every Gaussian underflows to exactly 0 (exp(-9.4e6)), so the output is 0,
    the largest activation h_max is 0 (the signal that tells a user the state is outside the network), and the
    adaptive step leaves only the sigma-modification's decay: W <- W (1 - gamma dt sigma)."""
    packed = prepare(TvblfNnConfig(), 7)
    X, I = packed["X"], packed["I"]
    S = np.zeros((7, 7))
    S[4] = np.linspace(-1.0, 1.0, 7)
    before = S[4].copy()
    f, h_max, w_norm = network_step(S, X, I, 4, 0.4, 1e3, 1e3, 1e3, 0, 0, 0, 0, 0, 0, 0, 0.25, 5e-3, 0.01)
    assert f == 0.0 and h_max == 0.0
    np.testing.assert_allclose(S[4], before * (1 - 5e-3 * 0.01), rtol=1e-15)
    assert w_norm == pytest.approx(np.linalg.norm(S[4]), rel=1e-15)


@pytest.mark.parametrize("kind", ["tvblf_nn", "nn"])
def test_network_signals_are_the_largest_activation_and_the_updated_weight_norm(kind):
    """controller/h_max and controller/w_norm: max_j h_j at this step's input, |W_hat_i| after this step's update."""
    P = Stepper.of(kind, rbf={"gamma": 5.0, "sigma": 0.01})
    P.state.S[:] = np.arange(7.0)[:, None] * 0.1  # joint i's weights all 0.1 i
    rng = np.random.default_rng(5)
    q, dq, ddq, qd, dqd, ddqd = (rng.uniform(-1, 1, 7) for _ in range(6))
    env = np.vstack([np.full(7, 3.0), np.zeros(7), np.zeros(7), np.full(7, 3.0), np.zeros(7), np.zeros(7)])
    out = P(q, dq, ddq, qd, dqd, ddqd, env, t=0.0, dt=1e-3)
    c = np.array([-1.5, -1.0, -0.5, 0.0, 0.5, 1.0, 1.5])
    h = np.exp(-((q[:, None] - c) ** 2 + (dq[:, None] - c) ** 2 + (ddq[:, None] - c) ** 2) / 0.32)
    names = P.law.signal_names
    np.testing.assert_allclose(out.aux[names.index("h_max")], h.max(axis=1), rtol=1e-14)
    np.testing.assert_allclose(out.aux[names.index("w_norm")], np.linalg.norm(P.state.S, axis=1), rtol=1e-14)
    e2 = out.aux[names.index("e2")]  # the update moved the weights: the norm is not the old one (0.1 i sqrt 7)
    assert np.all(np.abs(out.aux[names.index("w_norm")][1:] - 0.1 * np.arange(1, 7) * np.sqrt(7)) > 0)
    assert np.all(np.isfinite(e2))


def test_torque_matches_the_written_law():
    """One call of the compiled law against the formulas of docs/paper.md, written out in numpy."""
    cfg = TvblfNnConfig(k2=[30, 20, 10, 5, 4, 3, 2])
    P = Stepper.of(cfg)
    P.state.S[:] = 0.1
    rng = np.random.default_rng(3)
    q, dq, ddq, qd, dqd, ddqd = (rng.uniform(-1, 1, 7) for _ in range(6))
    env = np.vstack([rng.uniform(2, 3, 7), rng.uniform(-1, 1, 7), rng.uniform(-1, 1, 7),
                     rng.uniform(2, 3, 7), rng.uniform(-1, 1, 7), rng.uniform(-1, 1, 7)])
    out = P(q, dq, ddq, qd, dqd, ddqd, env)
    tau, nhat, aux = out.tau, out.n_hat, out.aux
    w_bar = np.array([100, 250, 80, 10, 5, 5, 5.0])
    k2 = np.array([30, 20, 10, 5, 4, 3, 2.0])
    e1, de1 = q - qd, dq - dqd
    a, b = env[1] / env[0], env[4] / env[3]
    s = np.sqrt(a ** 2 + b ** 2 + 0.5)
    ds = (a * (env[2] / env[0] - a ** 2) + b * (env[5] / env[3] - b ** 2)) / s
    alpha = -(4 + s) * e1 + dqd
    dalpha = -ds * e1 - (4 + s) * de1 + ddqd
    e2 = dq - alpha
    k = np.where(e1 > 0, env[3], env[0])
    A = e1 ** 3 / (k ** 4 - e1 ** 4)
    sat = np.clip(5 * e1 + de1, -1, 1)
    c = np.array([-1.5, -1.0, -0.5, 0.0, 0.5, 1.0, 1.5])
    h = np.exp(-((q[:, None] - c) ** 2 + (dq[:, None] - c) ** 2 + (ddq[:, None] - c) ** 2) / 0.32)
    f_hat = 0.1 * h.sum(axis=1)
    np.testing.assert_allclose(tau, w_bar * (dalpha - k2 * e2 - A - 0.5 * sat + f_hat), rtol=1e-12)
    np.testing.assert_allclose(nhat, w_bar * f_hat, rtol=1e-12)
    names = P.law.signal_names
    np.testing.assert_allclose(aux[names.index("alpha")], alpha, rtol=1e-12)
    np.testing.assert_allclose(aux[names.index("e2")], e2, rtol=1e-12)


def test_dalpha_matches_finite_difference_along_a_run(tmp_path, write_scenario):
    """The analytic alpha-dot equals the time derivative of the logged alpha along a simulated run."""
    path = write_scenario({"duration": 2.0, "simulation": {"timestep": 0.0002}}, name="dalpha.yaml")
    log = read_log(run(load_scenario(path), tmp_path).path)
    t, alpha, dalpha = log.time, log["controller/alpha"], log["controller/dalpha"]
    dt = t[1] - t[0]
    fd = (alpha[2:] - alpha[:-2]) / (2 * dt)
    # semi-implicit Euler makes the velocity piecewise linear; the central difference then agrees with the analytic
    # derivative to O(dt * d(ddq)/dt). Away from the initial transient that is far below the signal (~1 rad/s^2).
    keep = t[1:-1] > 0.2
    err = np.abs(fd - dalpha[1:-1])[keep]
    scale = np.abs(dalpha[1:-1][keep]).max()
    assert scale > 0.5
    assert err.max() < 2e-3 * scale


def test_beta_outside_root_kinks_where_the_article_says():
    """The printed s = sqrt(a^2 + b^2) + beta has a corner where dk_a = dk_b = 0 (t = pi/2 for sin t)."""
    def s_at(t, placement):
        cfg = TvblfNnConfig(beta_placement=placement)
        P = Stepper.of(cfg)
        env = np.vstack([np.full(7, 0.8 * np.sin(t) + 3.14), np.full(7, 0.8 * np.cos(t)), np.full(7, -0.8 * np.sin(t)),
                         np.full(7, 0.5 * np.sin(t) + 3.14), np.full(7, 0.5 * np.cos(t)), np.full(7, -0.5 * np.sin(t))])
        z = np.zeros(7)
        return P(z, z, z, z, z, z, env, t=t).signals["s"][0]

    h = 1e-4
    for placement, kinked in (("outside", True), ("inside", False)):
        left = (s_at(np.pi / 2, placement) - s_at(np.pi / 2 - h, placement)) / h
        right = (s_at(np.pi / 2 + h, placement) - s_at(np.pi / 2, placement)) / h
        assert (abs(right - left) > 0.1) == kinked
