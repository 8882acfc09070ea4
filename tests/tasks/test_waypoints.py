"""trajectory.kind: waypoints -- the timing rules, the velocity rule, dwell, repetition, and what is refused."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError

from tvblf_cli.tasks import ppoly, waypoints
from tvblf_cli.tasks.reference import PPOLY, pack, period, sample
from tvblf_cli.tasks.waypoints import WaypointsSpec

PTS = [[0.0, 0.0], [0.6, -0.3], [1.0, 0.2], [0.0, 0.0]]


def test_rest_to_rest_is_the_minimum_jerk_quintic_and_stops_at_every_point():
    spec = WaypointsSpec(points=PTS, times=[0.0, 1.0, 2.5, 4.0])
    t = np.array([0.0, 1.0, 2.5, 4.0])
    q, dq, ddq, _ = sample(spec, t, n=2)
    np.testing.assert_array_equal(q, np.array(PTS))
    np.testing.assert_array_equal(dq, 0.0)
    np.testing.assert_array_equal(ddq, 0.0)
    s = np.linspace(0, 1, 11)
    q = sample(spec, 1.0 + 1.5 * s, n=2)[0]
    shape = 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5
    np.testing.assert_allclose(q, np.array(PTS[1]) + np.outer(shape, np.subtract(PTS[2], PTS[1])), atol=1e-13)


def test_timing_from_limits_is_the_closed_form_and_meets_the_binding_limit():
    v, a, j = [1.0, 0.5], [2.0, 3.0], [20.0, 50.0]
    spec = WaypointsSpec(points=PTS, velocity_limit=v, acceleration_limit=a, jerk_limit=j)
    seg = spec.segments(2)
    D = np.abs(np.diff(np.array(PTS), axis=0))
    expect = np.max([15 / 8 * D / v, np.sqrt(10 / math.sqrt(3) * D / a), np.cbrt(60 * D / j)], axis=(0, 2))
    np.testing.assert_allclose(np.diff(seg.times), expect, rtol=1e-14)
    _, dq, ddq, dddq = waypoints._dense(seg, per_segment=2000)
    peaks = np.array([np.abs(dq).max(0) / v, np.abs(ddq).max(0) / a, np.abs(dddq).max(0) / j])
    assert peaks.max() <= 1 + 1e-9  # never beyond a limit
    assert peaks.max() >= 1 - 1e-4  # and on the binding one, reached (sampled peak)


def test_pass_through_velocity_rule_and_uniform_stretch():
    spec = WaypointsSpec(points=[[0.0], [1.0], [2.0], [1.5], [0.0]], times=[0, 1, 2, 3, 4], rest=False)
    seg = spec.segments(1)
    # via 1: slopes 1 and 1 -> 1; via 2: slopes 1 and -0.5 change sign -> 0; via 3: -0.5 and -1.5 -> -1
    np.testing.assert_allclose(seg.dq[:, 0], [0.0, 1.0, 0.0, -1.0, 0.0])
    np.testing.assert_array_equal(seg.ddq, 0.0)
    limited = WaypointsSpec(points=[[0.0], [1.0], [2.0], [1.5], [0.0]], rest=False, velocity_limit=0.8)
    _, dq, _, _ = waypoints._dense(limited.segments(1), per_segment=2000)
    assert np.abs(dq).max() == pytest.approx(0.8, rel=1e-5)


def test_dwell_holds_the_point_and_repeat_loops_a_closed_path():
    spec = WaypointsSpec(points=[[0.0], [1.0], [0.0]], times=[0.0, 1.0, 2.5], dwell=[0.0, 0.5, 0.5], repeat=2)
    q, dq, _, _ = sample(spec, np.array([1.0, 1.2, 1.49, 2.5, 2.9]), n=1)
    np.testing.assert_array_equal(q[:3, 0], 1.0)
    np.testing.assert_array_equal(dq[:3, 0], 0.0)
    assert period(spec, 1) == pytest.approx(3.0)  # last arrival 2.5 + its dwell 0.5
    a = sample(spec, np.array([0.3, 3.3, 6.3]), n=1)[0][:, 0]
    assert a[0] == pytest.approx(a[1], abs=1e-12) and a[2] == 0.0  # the second play, then the hold
    kind, P = pack(spec, 1)
    assert kind == PPOLY and ppoly.end_time(P) == pytest.approx(6.0)


@pytest.mark.parametrize("kw, words", [
    (dict(points=[[0.0, 1.0], [0.0]], times=[0, 1]), "points[1] has 1 values; points[0] has 2"),
    (dict(points=[[0.0], [1.0]], times=[0, 1, 2]), "times has 3 values for 2 points"),
    (dict(points=[[0.0], [1.0]], times=[0.5, 1]), "times[0] is 0.5"),
    (dict(points=[[0.0], [1.0], [2.0]], times=[0, 1, 1]), "times[2] = 1 s is not after times[1]"),
    (dict(points=[[0.0], [1.0]]), "give times"),
    (dict(points=[[0.0], [1.0]], times=[0, 1], velocity_limit=1.0), "not both"),
    (dict(points=[[0.0], [1.0]], velocity_limit=0.0), "must be > 0"),
    (dict(points=[[0.0], [1.0]], velocity_limit=-1.0), "must be > 0"),
    (dict(points=[[0.0], [1.0]], times=[0, 1], dwell=1.0), "dwell[0] = 1 s leaves no time"),
    (dict(points=[[0.0], [1.0]], times=[0, 1], repeat=2), "closed path"),
    (dict(points=[[0.0], [0.0]], velocity_limit=1.0), "are the same"),
    (dict(points=[[0.0], [float("nan")]], times=[0, 1]), "finite number"),
    (dict(points=[[0.0]], times=[0]), "at least 2"),
])
def test_bad_waypoints_name_the_key_and_item(kw, words):
    with pytest.raises(ValidationError) as info:
        WaypointsSpec(**kw)
    assert words in str(info.value)


def test_points_of_the_wrong_width_for_the_arm():
    assert WaypointsSpec(points=PTS, times=[0, 1, 2, 3]).misfit(7) == ("points", "each point has 2 values; the arm "
                                                                        "has 7 joints")
