"""Envelopes: the article's affine edges and the funnel, with analytic derivatives."""

from __future__ import annotations

import numpy as np
import pytest

from tvblf_cli.tasks.envelope import AffineEnvelope, FunnelEdge, FunnelEnvelope, sample
from tvblf_cli.tasks.reference import SinusoidSpec
from tvblf_cli.tasks.reference import sample as ref_sample


def _along_sin(spec, t):
    qd, dqd, ddqd, _ = ref_sample(SinusoidSpec(), t)
    return qd, sample(spec, qd, dqd, ddqd, t)


def test_article_envelope_bands():
    """With theta_d = sin t and lambda_d = 0: k_a = 0.8 sin t + 3.14 in [2.34, 3.94], k_b = 0.5 sin t + 3.14."""
    t = np.linspace(0, 2 * np.pi, 1001)
    qd, (lower, upper, env) = _along_sin(AffineEnvelope(), t)
    np.testing.assert_allclose(env[:, 0, 0], 0.8 * np.sin(t) + 3.14, atol=1e-12)
    np.testing.assert_allclose(env[:, 3, 0], 0.5 * np.sin(t) + 3.14, atol=1e-12)
    np.testing.assert_allclose(lower[:, 0], 0.2 * np.sin(t) - 3.14, atol=1e-12)
    np.testing.assert_allclose(upper[:, 0], 1.5 * np.sin(t) + 3.14, atol=1e-12)
    assert env[:, 0].min() == pytest.approx(2.34, abs=1e-6)
    assert env[:, 3].max() == pytest.approx(3.64, abs=1e-6)


@pytest.mark.parametrize("spec", [
    AffineEnvelope(lambda_d=0.3),
    FunnelEnvelope(below=FunnelEdge(initial=0.2, final=0.01, rate=2.0),
                   above=FunnelEdge(initial=[0.3] * 7, final=0.02, rate=[0.5, 1, 2, 3, 4, 5, 6])),
])
def test_envelope_derivatives_match_finite_differences(spec):
    h = 1e-5
    t = np.linspace(0.05, 4, 40)
    _, (_, _, env) = _along_sin(spec, t)
    _, (_, _, envp) = _along_sin(spec, t + h)
    _, (_, _, envm) = _along_sin(spec, t - h)
    for value, deriv in ((0, 1), (1, 2), (3, 4), (4, 5)):
        fd = (envp[:, value] - envm[:, value]) / (2 * h)
        np.testing.assert_allclose(fd, env[:, deriv], atol=2e-6)


def test_funnel_contains_reference_and_shrinks():
    spec = FunnelEnvelope(below=FunnelEdge(initial=0.2, final=0.005, rate=2.0),
                          above=FunnelEdge(initial=0.1, final=0.003, rate=1.0))
    t = np.linspace(0, 10, 101)
    qd, (lower, upper, env) = _along_sin(spec, t)
    assert np.all(lower < qd) and np.all(qd < upper)
    np.testing.assert_allclose(env[0, 0], 0.2)
    np.testing.assert_allclose(env[-1, 0], 0.005 + 0.195 * np.exp(-20), rtol=1e-12)
    assert np.all(np.diff(env[:, 3, 0]) < 0)


def test_shapes_and_the_default_joint_count():
    from tvblf_cli.tasks.envelope import pack

    assert pack(AffineEnvelope())[1].shape == (5, 7)
    assert pack(FunnelEnvelope(below=FunnelEdge(initial=0.2, final=0.1, rate=1.0),
                               above=FunnelEdge(initial=0.2, final=0.1, rate=1.0)))[1].shape == (6, 7)
    t = np.array([0.0, 0.5, 1.0, 1.5])
    qd, dqd, ddqd, _ = ref_sample(SinusoidSpec(), t, n=3)
    lower, upper, env = sample(AffineEnvelope(), qd, dqd, ddqd, t)
    assert lower.shape == upper.shape == (4, 3) and env.shape == (4, 6, 3)


def test_affine_edges_per_joint_against_the_closed_form():
    """Every coefficient different on every joint: edge = scale (q_d + lambda_d) + offset, k_a = q_d - lower with
    rates (1 - a_l) dq_d, (1 - a_l) ddq_d, k_b = upper - q_d with rates (a_u - 1) dq_d, (a_u - 1) ddq_d."""
    al = np.array([0.1, 0.2, 0.3, -0.4, 0.5, 0.0, 0.7])
    ol = np.array([-3.0, -2.5, -2.0, -1.5, -1.0, -0.5, -4.0])
    au = np.array([1.1, 1.2, 1.3, 1.4, 2.5, 1.6, 0.9])
    ou = np.array([3.0, 2.5, 2.0, 1.5, 1.0, 0.5, 4.0])
    lam = np.array([0.0, 0.1, -0.2, 0.3, 0.05, -0.1, 0.2])
    spec = AffineEnvelope(lower={"scale": al.tolist(), "offset": ol.tolist()},
                          upper={"scale": au.tolist(), "offset": ou.tolist()}, lambda_d=lam.tolist())
    t = np.linspace(0, 3, 7)
    qd, dqd, ddqd, _ = ref_sample(SinusoidSpec(), t)
    lower, upper, env = sample(spec, qd, dqd, ddqd, t)
    np.testing.assert_allclose(lower, al * (qd + lam) + ol, atol=1e-14)
    np.testing.assert_allclose(upper, au * (qd + lam) + ou, atol=1e-14)
    want = [qd - lower, (1 - al) * dqd, (1 - al) * ddqd, upper - qd, (au - 1) * dqd, (au - 1) * ddqd]
    for row, value in enumerate(want):
        np.testing.assert_allclose(env[:, row], value, atol=1e-14, err_msg=str(row))


def test_funnel_edges_per_joint_against_the_closed_form():
    """k(t) = (k0 - kf) exp(-r t) + kf, dk = -r (k0 - kf) exp(-r t), ddk = r^2 (k0 - kf) exp(-r t), each side with
    its own numbers on every joint."""
    k0a, kfa, ra = np.linspace(0.2, 0.8, 7), np.linspace(0.01, 0.07, 7), np.linspace(0.5, 3.5, 7)
    k0b, kfb, rb = np.linspace(0.9, 0.3, 7), np.linspace(0.05, 0.02, 7), np.linspace(4.0, 1.0, 7)
    spec = FunnelEnvelope(below=FunnelEdge(initial=k0a.tolist(), final=kfa.tolist(), rate=ra.tolist()),
                          above=FunnelEdge(initial=k0b.tolist(), final=kfb.tolist(), rate=rb.tolist()))
    t = np.linspace(0, 2, 9)
    qd, dqd, ddqd, _ = ref_sample(SinusoidSpec(), t)
    lower, upper, env = sample(spec, qd, dqd, ddqd, t)
    ga = (k0a - kfa) * np.exp(-ra * t[:, None])
    gb = (k0b - kfb) * np.exp(-rb * t[:, None])
    want = [ga + kfa, -ra * ga, ra ** 2 * ga, gb + kfb, -rb * gb, rb ** 2 * gb]
    for row, value in enumerate(want):
        np.testing.assert_allclose(env[:, row], value, rtol=1e-13, atol=1e-15, err_msg=str(row))
    np.testing.assert_allclose(lower, qd - env[:, 0], atol=1e-15)
    np.testing.assert_allclose(upper, qd + env[:, 3], atol=1e-15)
