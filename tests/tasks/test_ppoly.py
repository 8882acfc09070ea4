"""The piecewise quintic-Hermite evaluator: knots reproduced, C2 at knots, derivatives against finite differences."""

from __future__ import annotations

import numpy as np
import pytest

from tvblf_cli.errors import ScenarioError
from tvblf_cli.tasks import ppoly


def _knots(K=7, n=3, seed=1):
    rng = np.random.default_rng(seed)
    t = np.cumsum(np.r_[0.0, rng.uniform(0.2, 1.0, K - 1)])
    return t, rng.normal(size=(K, n)), rng.normal(size=(K, n)), rng.normal(size=(K, n))


def test_value_velocity_acceleration_equal_the_knots():
    t, q, dq, ddq = _knots()
    P = ppoly.pack(ppoly.build(t, q, dq, ddq))
    Q, DQ, DDQ, _ = ppoly.sample(P, t)
    np.testing.assert_array_equal(Q, q)  # a segment's constant term is its knot: exact, not rounded
    np.testing.assert_allclose(DQ, dq, rtol=0, atol=1e-12)
    np.testing.assert_allclose(DDQ, ddq, rtol=0, atol=1e-12)


def test_continuous_position_velocity_acceleration_across_each_knot():
    t, q, dq, ddq = _knots()
    P = ppoly.pack(ppoly.build(t, q, dq, ddq))
    eps = 1e-9
    before = ppoly.sample(P, t[1:-1] - eps)
    after = ppoly.sample(P, t[1:-1] + eps)
    # across a knot a C2 function moves by O(eps * next derivative); jerk (index 3) may jump
    for d, tol in ((0, 1e-7), (1, 1e-6), (2, 1e-5)):
        np.testing.assert_allclose(before[d], after[d], rtol=0, atol=tol)


def test_derivatives_match_central_differences_inside_segments():
    t, q, dq, ddq = _knots()
    P = ppoly.pack(ppoly.build(t, q, dq, ddq))
    h = 1e-5
    mids = 0.5 * (t[:-1] + t[1:])
    ts = np.sort(np.r_[mids, t[:-1] + 0.3 * np.diff(t)])
    x = ppoly.sample(P, ts)
    xp = ppoly.sample(P, ts + h)
    xm = ppoly.sample(P, ts - h)
    for d in range(3):  # each derivative against the central difference of the one below (O(h^2) error)
        scale = 1.0 + np.abs(x[d + 1]).max()
        np.testing.assert_allclose((xp[d] - xm[d]) / (2 * h), x[d + 1], rtol=0, atol=1e-5 * scale)


def test_derived_derivatives_interpolate_and_are_c2():
    """Without dq/ddq, a quintic spline through the samples: it reproduces a quintic polynomial exactly."""
    t = np.linspace(0.0, 2.0, 9)
    poly = np.polynomial.Polynomial([0.1, -0.4, 0.3, 0.2, -0.05, 0.01])
    P = ppoly.pack(ppoly.build(t, poly(t)[:, None]))
    ts = np.linspace(0.0, 2.0, 101)[:-1]
    Q, DQ, DDQ, DDDQ = ppoly.sample(P, ts)
    np.testing.assert_allclose(Q[:, 0], poly(ts), atol=1e-12)
    np.testing.assert_allclose(DQ[:, 0], poly.deriv(1)(ts), atol=1e-10)
    np.testing.assert_allclose(DDQ[:, 0], poly.deriv(2)(ts), atol=1e-9)
    np.testing.assert_allclose(DDDQ[:, 0], poly.deriv(3)(ts), atol=1e-7)


def test_holds_at_rest_outside_the_knots_and_the_hint_does_not_change_answers():
    t, q, dq, ddq = _knots()
    P = ppoly.pack(ppoly.build(t, q, dq, ddq))
    Q, DQ = ppoly.sample(P, np.array([-1.0, t[-1] + 1.0]))[:2]
    np.testing.assert_array_equal(Q[0], q[0])
    np.testing.assert_array_equal(Q[1], q[-1])
    np.testing.assert_array_equal(DQ, 0.0)
    ts = np.linspace(-0.5, t[-1] + 0.5, 301)
    forward = ppoly.sample(P, ts)
    shuffled = np.random.default_rng(0).permutation(len(ts))
    backward = ppoly.sample(P, ts[shuffled])
    for a, b in zip(forward, backward):
        np.testing.assert_array_equal(a[shuffled], b)


def test_packing_a_block_at_a_time_gives_the_whole_table_s_coefficients():
    """pack writes the coefficients into the table a block of segments at a time (temporaries a few MB for any
    length): the table is bit for bit the coefficients of all segments at once, across block edges."""
    rng = np.random.default_rng(5)
    S = 2 * ppoly.PACK_BLOCK + 3
    t = np.cumsum(rng.uniform(0.001, 0.05, S + 1))
    seg = ppoly.build(t, *(rng.normal(size=(S + 1, 3)) for _ in range(3)))
    P = ppoly.pack(seg)
    whole = ppoly.coefficients(seg)
    assert whole.shape == (S, 6, 3)
    assert np.array_equal(P[ppoly.HEADER + S + 4:], whole.reshape(6 * S, 3))


def test_periodic_repeat_then_hold():
    t = np.array([0.0, 1.0, 2.0])
    q = np.array([[0.0], [1.0], [0.0]])
    z = np.zeros_like(q)
    P = ppoly.pack(ppoly.build(t, q, z, z), period=2.0, plays=3)
    a = ppoly.sample(P, np.array([0.5, 2.5, 4.5, 6.5]))[0][:, 0]
    np.testing.assert_allclose(a[:3], a[0], rtol=0, atol=1e-12)
    assert a[3] == 0.0  # after the third play: the last knot at rest
    assert ppoly.end_time(P) == 6.0


@pytest.mark.parametrize("times, q, message", [
    ([0.0], [[0.0]], "at least 2"),
    ([0.0, 1.0], [[0.0, 1.0]], "shape (2, n)"),
    ([0.0, 1.0, 1.0], [[0.0], [1.0], [2.0]], "strictly increase; times[2]"),
    ([0.0, 2.0, 1.0], [[0.0], [1.0], [2.0]], "strictly increase; times[2]"),
    ([0.0, 1.0], [[0.0], [np.nan]], "q[1, 0] is nan"),
])
def test_bad_knots_name_the_item(times, q, message):
    with pytest.raises(ScenarioError, match=None) as info:
        ppoly.build(np.array(times), np.array(q), where="trajectory")
    assert message in str(info.value) and str(info.value).startswith("trajectory: ")
