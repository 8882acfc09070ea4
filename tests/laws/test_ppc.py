"""Prescribed performance control (laws/builtin/ppc.py) against its equations, written out here independently:

    eps1 = ln((1 + e1/k_a)/(1 - e1/k_b)),  alpha = dqd - k1 eps1,  e2 = dq - alpha,
    eps2 = ln((1 + e2/rho2)/(1 - e2/rho2)),  tau = -k2 eps2       (docs/rivals.md, section 1)
"""

from __future__ import annotations

from math import exp, log

import numpy as np
import pytest

from tests.laws.rival_cases import binding_run, env_block, random_inside
from tvblf_cli.laws.bands import GUARD
from tvblf_cli.laws.door import Stepper

BAND1 = {"initial": 1.0, "final": 1.0}


def _call(step, q, dq, qd, dqd, k_a, k_b, t=0.0):
    n = np.size(q)
    z = np.zeros(n)
    return step(np.atleast_1d(q), np.atleast_1d(dq), z, np.atleast_1d(qd), np.atleast_1d(dqd), z,
                env_block(k_a, k_b), t=t)


def test_hand_computed_torque_in_an_asymmetric_band():
    """k_a = 0.2, k_b = 0.1, e1 = 0.05: eps1 = ln(1.25/0.5) = ln 2.5; dqd = 1, k1 = 2: alpha = 1 - 2 ln 2.5.
    With dq = alpha + 0.5 and rho2 = 1: e2 = 0.5, eps2 = ln(1.5/0.5) = ln 3, so tau = -k2 ln 3 = -10 ln 3."""
    step = Stepper.of("ppc", n=1, k1=2.0, k2=10.0, velocity_band=BAND1)
    out = _call(step, 0.05, 1.5 - 2 * log(2.5), 0.0, 1.0, 0.2, 0.1)
    assert out.tau[0] == pytest.approx(-10 * log(3), rel=1e-13)
    assert out.signals["eps1"][0] == pytest.approx(log(2.5), rel=1e-13)
    assert out.signals["alpha"][0] == pytest.approx(1 - 2 * log(2.5), rel=1e-13)
    assert out.signals["e2"][0] == pytest.approx(0.5, rel=1e-12)


def test_a_symmetric_band_gives_the_papers_transformation():
    """k_a = k_b = rho: eps1 = ln((1 + xi)/(1 - xi)) with xi = e1/rho; at xi = 1/2 that is ln 3."""
    step = Stepper.of("ppc", n=1, k1=1.0, k2=1.0, velocity_band=BAND1)
    out = _call(step, 0.15, 0.0, 0.0, 0.0, 0.3, 0.3)
    assert out.signals["eps1"][0] == pytest.approx(log(3), rel=1e-13)


def test_without_feedforward_alpha_is_the_papers():
    step = Stepper.of("ppc", n=1, k1=2.0, k2=10.0, velocity_band=BAND1, velocity_feedforward=False)
    out = _call(step, 0.05, 0.0, 0.0, 1.0, 0.2, 0.1)
    assert out.signals["alpha"][0] == pytest.approx(-2 * log(2.5), rel=1e-13)


def test_the_velocity_band_decays_as_the_performance_function():
    step = Stepper.of("ppc", n=1, k2=1.0, velocity_band={"initial": 2.0, "final": 0.5, "rate": 3.0})
    out = _call(step, 0.0, 0.0, 0.0, 0.0, 0.1, 0.1, t=0.4)
    assert out.signals["rho2"][0] == pytest.approx(1.5 * exp(-1.2) + 0.5, rel=1e-13)


def test_compiled_law_equals_the_equations_at_random_states():
    rng = np.random.default_rng(7)
    # |k1 eps1| <= 3 ln(1.95/0.05) < 11 rad/s inside 95 % of the band: rho2 = 50 rad/s holds every e2 inside
    k1, k2, rho2 = rng.uniform(0.1, 3, 7), rng.uniform(1, 500, 7), 50.0
    step = Stepper.of("ppc", k1=k1.tolist(), k2=k2.tolist(), velocity_band={"initial": rho2, "final": rho2})
    for _ in range(20):
        s = random_inside(rng)
        e1 = s["q"] - s["qd"]
        eps1 = np.log((1 + e1 / s["k_a"]) / (1 - e1 / s["k_b"]))
        e2 = s["dq"] - (s["dqd"] - k1 * eps1)
        assert np.all(np.abs(e2) < rho2)
        eps2 = np.log((1 + e2 / rho2) / (1 - e2 / rho2))
        out = _call(step, s["q"], s["dq"], s["qd"], s["dqd"], s["k_a"], s["k_b"])
        np.testing.assert_allclose(out.tau, -k2 * eps2, rtol=1e-11, atol=1e-9)
        assert np.all(np.isnan(out.n_hat))


def test_dq_gain_is_the_derivative_of_the_torque():
    """The logged d tau/d dq (for simulation.feedback: implicit) against a central difference of the law."""
    step = Stepper.of("ppc", n=1, k1=0.5, k2=100.0, velocity_band={"initial": 0.5, "final": 0.5})
    h = 1e-7
    args = (0.0004, 0.001, 0.0, 0.3, 0.001, 0.002)
    g = _call(step, *args).signals["dq_gain"][0]
    up = _call(step, args[0], args[1] + h, *args[2:]).tau[0]
    down = _call(step, args[0], args[1] - h, *args[2:]).tau[0]
    assert g == pytest.approx((up - down) / (2 * h), rel=1e-6)


@pytest.mark.parametrize("e1, sign", [(0.3, -1.0), (-0.5, 1.0)])
def test_outside_the_band_the_law_pushes_back_with_its_largest_value(e1, sign):
    """The paper assumes e1 starts inside. Outside, the factor that crossed zero is held at GUARD, so eps1 keeps
    its sign at its largest magnitude, ln(other factor) - ln(GUARD) (not NaN), and the torque restores."""
    step = Stepper.of("ppc", n=1, k1=1.0, k2=10.0, velocity_band=BAND1)
    out = _call(step, e1, 0.0, 0.0, 0.0, 0.2, 0.1)
    other = 1 + e1 / 0.2 if e1 > 0 else 1 - e1 / 0.1
    expected = (log(other) - log(GUARD)) * (1.0 if e1 > 0 else -1.0)
    assert out.signals["eps1"][0] == pytest.approx(expected, rel=1e-12)
    assert np.isfinite(out.tau[0]) and np.sign(out.tau[0]) == sign


def test_keeps_the_binding_funnel_with_its_defaults(write_scenario, tmp_path):
    """5 s of sin t in claim C7's funnel (0.2 rad -> 1 mrad): every joint strictly inside at every step."""
    log = binding_run(write_scenario, tmp_path, "ppc")
    assert log.status == "completed"
    e = log["state/q"] - log["reference/q"]
    k_a = log["reference/q"] - log["envelope/lower"]
    k_b = log["envelope/upper"] - log["reference/q"]
    assert np.all(e > -k_a) and np.all(e < k_b)
    # the band at 5 s is 1.05 mrad: staying inside it is not vacuous
    assert k_b[-1].max() < 1.1e-3
