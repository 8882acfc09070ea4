"""Reference trajectories: analytic derivatives against finite differences."""

from __future__ import annotations

import numpy as np

from tvblf_cli.tasks.reference import SinusoidSpec, sample


def test_article_reference_is_sin_cos_minus_sin():
    t = np.linspace(0, 20, 201)
    q, dq, ddq, dddq = sample(SinusoidSpec(), t)
    np.testing.assert_allclose(q, np.sin(t)[:, None].repeat(7, 1), atol=1e-15)
    np.testing.assert_allclose(dq, np.cos(t)[:, None].repeat(7, 1), atol=1e-15)
    np.testing.assert_allclose(ddq, -np.sin(t)[:, None].repeat(7, 1), atol=1e-15)
    np.testing.assert_allclose(dddq, -np.cos(t)[:, None].repeat(7, 1), atol=1e-15)


def test_derivatives_match_central_differences():
    spec = SinusoidSpec(amplitude=[0.3, 1, 2, 0.5, 0.1, 1.5, 0.7], frequency=[0.5, 1, 2, 3, 0.2, 1.3, 2.2],
                        phase=[0, 0.3, 1, 2, 3, -1, 0.5], offset=[0, 0.1, -0.2, 0.3, 0, 0, 1])
    h = 1e-5
    t = np.linspace(0.1, 5, 50)
    q, dq, ddq, dddq = sample(spec, t)
    qp, dqp, ddqp, _ = sample(spec, t + h)
    qm, dqm, ddqm, _ = sample(spec, t - h)
    # central differences are exact to O(h^2 * third derivative); values here are O(10), so 1e-6 is generous
    np.testing.assert_allclose((qp - qm) / (2 * h), dq, atol=1e-6)
    np.testing.assert_allclose((dqp - dqm) / (2 * h), ddq, atol=1e-6)
    np.testing.assert_allclose((ddqp - ddqm) / (2 * h), dddq, atol=1e-5)


def test_every_parameter_per_joint_against_the_closed_form():
    """q_d = A sin(w t + phi) + c with a different A, w, phi and c on every joint, against numpy's sin and cos:
    the derivative checks above cannot see a wrong sign of phi or phi and c swapped (both sides move together)."""
    A = np.array([0.3, 1.0, 2.0, 0.5, 0.1, 1.5, 0.7])
    w = np.array([0.5, 1.0, 2.0, 3.0, 0.2, 1.3, 2.2])
    phi = np.array([0.0, 0.3, 1.0, 2.0, 3.0, -1.0, 0.5])
    c = np.array([0.0, 0.1, -0.2, 0.3, 0.4, -0.5, 1.0])
    t = np.linspace(0.0, 5.0, 11)
    q, dq, ddq, dddq = sample(SinusoidSpec(amplitude=A.tolist(), frequency=w.tolist(), phase=phi.tolist(),
                                          offset=c.tolist()), t)
    arg = w * t[:, None] + phi
    np.testing.assert_allclose(q, A * np.sin(arg) + c, rtol=0, atol=1e-14)
    np.testing.assert_allclose(dq, A * w * np.cos(arg), rtol=0, atol=1e-14)
    np.testing.assert_allclose(ddq, -A * w ** 2 * np.sin(arg), rtol=0, atol=1e-13)
    np.testing.assert_allclose(dddq, -A * w ** 3 * np.cos(arg), rtol=0, atol=1e-13)


def test_shapes_and_the_default_joint_count():
    from tvblf_cli.tasks.reference import pack

    kind, P = pack(SinusoidSpec())
    assert P.shape == (4, 7)  # amplitude, frequency, phase, offset for the iiwa's 7 joints
    out = sample(SinusoidSpec(), np.array([[0.0, 1.0], [2.0, 3.0]]), n=3)  # any shape of times, flattened
    assert all(a.shape == (4, 3) for a in out)
    np.testing.assert_allclose(out[0][:, 0], np.sin([0.0, 1.0, 2.0, 3.0]), atol=1e-15)
