"""Cartesian waypoints timed like joint waypoints (tasks/waypoints.py's closed form, shared): from the flange's
linear and angular limits, with dwell and repetition; the IK's reference stays on the path at every instant."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from tests.tasks.test_ik import IIWA, _check_consistent, _load
from tvblf_cli.tasks import ik
from tvblf_cli.tasks.cartesian import CartesianSpec, WaypointsPath, sample_path
from tvblf_cli.tasks.waypoints import PEAK_ACC, PEAK_VEL

PTS = [[0.6, 0.0, 0.55], [0.6, 0.12, 0.6], [0.52, 0.1, 0.5]]


def _path(**kw):
    return WaypointsPath(points=kw.pop("points", PTS), **kw)


def test_times_from_limits_are_the_joint_rule_on_the_segment_length():
    """Each rest-to-rest segment lasts max(15/8 D/v, sqrt(10/sqrt(3) D/a)) of its length D; the sampled peak
    speed of the segment where velocity binds is v, and of the one where acceleration binds, its peak
    acceleration a (to the grid's resolution)."""
    v, a = 0.2, 1.0
    sch = _path(velocity_limit=v, acceleration_limit=a).schedule()
    D = np.linalg.norm(np.diff(np.asarray(PTS), axis=0), axis=1)
    want = np.maximum(PEAK_VEL * D / v, np.sqrt(PEAK_ACC * D / a))
    np.testing.assert_allclose(np.diff(sch.arrive), want, rtol=1e-12)
    spec = CartesianSpec(path=_path(velocity_limit=v, acceleration_limit=a), orientation="free")
    t = np.linspace(0.0, sch.arrive[-1], 200_001)
    p = sample_path(spec, t, None, 7)
    speed = np.linalg.norm(p.dx, axis=1)
    acc = np.linalg.norm(p.ddx, axis=1)
    assert speed.max() <= v * (1 + 1e-9) and acc.max() <= a * (1 + 1e-6)
    binding = max(speed.max() / v, acc.max() / a)
    assert binding == pytest.approx(1.0, abs=1e-4)


def test_angular_limit_times_a_pure_rotation_and_dwell_holds():
    """A turn in place (same position, new orientation) is timed by the angular limit; a dwell holds the point
    and its orientation for that long after arriving."""
    ori = [[0.0, 2.5, 0.0], [0.0, 2.5, 0.6], [0.0, 2.5, 0.6]]
    pts = [PTS[0], PTS[0], PTS[1]]
    path = _path(points=pts, orientations=ori, angular_velocity_limit=0.5, velocity_limit=0.1, dwell=[0.0, 0.25, 0.0])
    sch = path.schedule()
    assert sch.arrive[1] == pytest.approx(PEAK_VEL * 0.6 / 0.5, rel=1e-12)  # the yaw turn of 0.6 rad
    D = float(np.linalg.norm(np.subtract(pts[2], pts[1])))
    assert sch.arrive[2] - sch.arrive[1] == pytest.approx(0.25 + PEAK_VEL * D / 0.1, rel=1e-12)
    spec = CartesianSpec(path=path)
    t = np.linspace(sch.arrive[1], sch.arrive[1] + 0.25, 51)
    p = sample_path(spec, t, None, 7)
    assert np.abs(p.x - pts[1]).max() == 0.0 and np.abs(p.dx).max() == 0.0
    assert np.abs(p.R - p.R[0]).max() < 1e-15 and np.abs(p.w).max() < 1e-15


def test_repeat_plays_a_closed_path_again_then_holds():
    closed = PTS + [PTS[0]]
    path = _path(points=closed, times=[0.0, 0.3, 0.6, 0.9], repeat=2)
    spec = CartesianSpec(path=path, orientation="free")
    t = np.array([0.1, 0.45, 1.0, 1.35, 1.8, 2.5])
    p = sample_path(spec, t, None, 7)
    np.testing.assert_allclose(p.x[2], sample_path(spec, np.array([0.1]), None, 7).x[0], atol=1e-15)
    np.testing.assert_allclose(p.x[3], p.x[1], atol=1e-15)
    np.testing.assert_allclose(p.x[4:], [closed[-1]] * 2, atol=1e-15)  # after the second play: held at the end
    assert np.abs(p.dx[4:]).max() == 0.0
    assert ik.breakpoints(spec, 2.0) == pytest.approx([0.0, 0.3, 0.6, 0.9, 0.9, 1.2, 1.5, 1.8])


def test_iiwa_waypoints_timed_from_limits_through_the_ik(tmp_path):
    """Timed from the flange's limits, with a dwell and orientations: the IK's reference is on the path at every
    control instant (knots on the arrivals and dwell ends), its derivatives are those of q, the joints rest during
    the dwell (the flange held at the point to the check's 1e-7 m; between knots the interpolant's flange velocity
    is not exactly 0, the joints drift towards the posture in the null space)."""
    ori = [[0.0, 2.5, 0.0], [0.15, 2.4, 0.1], [-0.1, 2.6, -0.1]]
    traj = {"kind": "cartesian", "posture": IIWA,
            "path": {"kind": "waypoints", "points": PTS, "orientations": ori, "velocity_limit": 0.4,
                     "angular_velocity_limit": 1.0, "dwell": [0.0, 0.2, 0.0]}}
    sch = WaypointsPath(**traj["path"]).schedule()
    loaded = _load(tmp_path, traj, model="iiwa14", duration=float(sch.arrive[-1]) + 0.1)
    q, dq, ddq = _check_consistent(loaded)
    times = ik.control_instants(loaded.scenario)
    dwelling = (times > sch.arrive[1] + 1e-9) & (times < sch.arrive[1] + 0.2 - 1e-9)
    assert dwelling.any()
    fk = ik._Flange(loaded.scenario.robot, loaded.arm)
    held = np.array([fk.pose(q[k])[0] for k in np.flatnonzero(dwelling)])
    assert np.abs(held - PTS[1]).max() < 1e-7


@pytest.mark.parametrize("kw,words", [
    ({"times": [0.0, 0.3, 0.6], "velocity_limit": 0.1}, "not both"),
    ({}, "give times"),
    ({"velocity_limit": 0.1, "orientations": [[0.0, 2.5, 0.0], [0.0, 0.0, 0.0, 0.0], [0.0, 2.5, 0.0]]},
     "zero quaternion"),
    ({"angular_velocity_limit": 1.0}, "angular limits need orientations"),
    ({"times": [0.0, 0.3, 0.6], "dwell": [0.0, 0.4, 0.0]}, "leaves no time"),
    ({"times": [0.0, 0.3, 0.6], "repeat": 2}, "closed path"),
    ({"velocity_limit": -1.0}, "greater than 0"),
    ({"times": [0.0, 0.3, 0.6], "dwell": [0.1, 0.0]}, "dwell has 2 values"),
])
def test_bad_timing_refused(kw, words):
    with pytest.raises(ValidationError, match=words):
        _path(**kw)
