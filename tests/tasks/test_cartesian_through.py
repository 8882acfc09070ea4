"""Cartesian waypoints with ``motion: through`` (tasks/cartesian.py): the minimum-jerk spline through the points,
timed from times or from the flange's limits (an initial allocation of rest-to-rest durations, then one common
stretch per piece so that the spline's peak speed / acceleration / jerk meets the binding limit), stopping at every
point with a dwell. Checked here by dense sampling of the path (not by the exact peak search the timing uses), by
central differences, and through the IK on the iiwa14 (FK at every control instant on MuJoCo's model)."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from tests.tasks.test_ik import IIWA, _check_consistent, _load
from tvblf_cli.tasks import ik
from tvblf_cli.tasks.cartesian import (CartesianSpec, WaypointsPath, sample_path, spline_peaks, through_spline,
                                       through_stretch)
from tvblf_cli.tasks.waypoints import rest_to_rest_durations

PTS = [[0.6, 0.0, 0.55], [0.62, 0.08, 0.6], [0.58, 0.12, 0.62], [0.55, 0.05, 0.58], [0.5, 0.0, 0.55],
       [0.52, -0.05, 0.6]]
LIMITS = ("velocity_limit", "acceleration_limit", "jerk_limit")


def _through(**kw):
    return WaypointsPath(points=kw.pop("points", PTS), motion="through", **kw)


def _dense(path, n=400_001):
    """Speed, acceleration and (one-sided difference) jerk norms on a fine grid of the whole motion."""
    sch = path.schedule()
    t = np.linspace(0.0, sch.period, n)
    p = sample_path(CartesianSpec(path=path, orientation="free"), t, None, 7)
    jerk = np.linalg.norm(np.diff(p.ddx, axis=0), axis=1) / (t[1] - t[0])
    return t, p, np.linalg.norm(p.dx, axis=1), np.linalg.norm(p.ddx, axis=1), jerk


@pytest.mark.parametrize("limits", [
    {"velocity_limit": 0.2},
    {"acceleration_limit": 1.0},
    {"jerk_limit": 8.0},
    {"velocity_limit": 0.2, "acceleration_limit": 0.5, "jerk_limit": 10.0},
    {"velocity_limit": 0.2, "acceleration_limit": 1.0, "jerk_limit": 4.0},
])
def test_limits_are_met_and_the_binding_one_is_reached(limits):
    """On a grid of 400 001 instants: no limit exceeded (1e-9; the jerk as a one-sided difference, which never
    exceeds the true peak), and the binding one reached to 1e-6 (speed, acceleration) or 1e-3 (the jerk's
    difference, within snap x grid step of its peak): the stretch is not merely conservative."""
    _, _, speed, acc, jerk = _dense(_through(**limits))
    ratios = {"velocity_limit": speed.max(), "acceleration_limit": acc.max(), "jerk_limit": jerk.max()}
    for key, lim in limits.items():
        assert ratios[key] <= lim * (1 + 1e-9), key
    binding = max(limits, key=lambda k: ratios[k] / limits[k])
    assert ratios[binding] / limits[binding] == pytest.approx(1.0, abs=1e-3 if binding == "jerk_limit" else 1e-6)


def test_the_times_are_one_common_stretch_of_the_rest_to_rest_durations():
    """Initial allocation: each move's rest-to-rest duration on its chord (tasks.waypoints' closed form); then
    every move of the piece times the same factor f, which brings the spline's peak speed exactly to the limit."""
    v = 0.25
    sch = _through(velocity_limit=v).schedule()
    D = np.linalg.norm(np.diff(np.asarray(PTS), axis=0), axis=1)[:, None]
    initial = rest_to_rest_durations(D, np.array([v]), None, None)
    f = np.diff(sch.arrive) / initial
    np.testing.assert_allclose(f, f[0], rtol=1e-13)
    peak0 = spline_peaks(through_spline(np.concatenate([[0.0], np.cumsum(initial)]), np.asarray(PTS)))[0]
    assert f[0] == pytest.approx(peak0 / v, rel=1e-12)
    assert f[0] < 1.0  # passing through is faster than stopping at every point


def test_exact_peaks_agree_with_dense_sampling():
    """spline_peaks (the polynomial extrema the timing uses) against the spline sampled on 10^6 points."""
    times = np.array([0.0, 0.4, 0.7, 1.3, 1.6, 2.2])
    spl = through_spline(times, np.asarray(PTS))
    t = np.linspace(0.0, times[-1], 1_000_001)
    sampled = [np.linalg.norm(spl(t, d), axis=1).max() for d in (1, 2, 3)]
    np.testing.assert_allclose(spline_peaks(spl), sampled, rtol=1e-8)
    # two points: the rest-to-rest quintic, whose peaks are closed forms (tasks.waypoints)
    from tvblf_cli.tasks.waypoints import PEAK_ACC, PEAK_JERK, PEAK_VEL

    D, T = float(np.linalg.norm(np.subtract(PTS[1], PTS[0]))), 0.7
    np.testing.assert_allclose(spline_peaks(through_spline(np.array([0.0, T]), np.asarray(PTS[:2]))),
                               [PEAK_VEL * D / T, PEAK_ACC * D / T ** 2, PEAK_JERK * D / T ** 3], rtol=1e-12)


def test_derivatives_and_continuous_acceleration():
    """dx and ddx are the central differences of x and dx (h = 1e-6 s); position, velocity and acceleration are
    continuous at every knot, at the start and end (the flange rests before and after) and across the dwell."""
    path = _through(velocity_limit=0.2, acceleration_limit=1.0, dwell=[0.0, 0.0, 0.3, 0.0, 0.0, 0.0])
    spec = CartesianSpec(path=path, orientation="free")
    sch = path.schedule()
    t = np.linspace(0.01, sch.period - 0.01, 997)
    h = 1e-6
    p, pp, pm = (sample_path(spec, t + s, None, 7) for s in (0.0, h, -h))
    np.testing.assert_allclose((pp.x - pm.x) / (2 * h), p.dx, rtol=0, atol=1e-7)
    np.testing.assert_allclose((pp.dx - pm.dx) / (2 * h), p.ddx, rtol=0, atol=1e-6)
    eps = 1e-9
    for tk in sch.times:
        lo, hi = (sample_path(spec, np.array([tk + s]), None, 7) for s in (-eps, eps))
        assert np.abs(hi.x - lo.x).max() < 1e-9
        assert np.abs(hi.dx - lo.dx).max() < 1e-7
        assert np.abs(hi.ddx - lo.ddx).max() < 1e-6, tk


def test_few_points_start_and_end_without_an_acceleration_jump():
    """4 points with times (until 24 Dec a cubic spline, whose acceleration jumped by 3.9 m/s^2 at t = 0 and
    4.2 m/s^2 at the end, where the flange rests): the quintic starts and ends at zero acceleration; 2 points are
    the rest-to-rest quintic of motion: rest exactly."""
    spec = CartesianSpec(path=_through(points=PTS[:4], times=[0.0, 0.3, 0.6, 0.9]), orientation="free")
    p = sample_path(spec, np.array([1e-9, 0.9 - 1e-9]), None, 7)
    assert np.abs(p.ddx).max() < 1e-6
    two = dict(points=PTS[:2], times=[0.0, 0.7])
    t = np.linspace(-0.1, 0.8, 901)
    a = sample_path(CartesianSpec(path=_through(**two), orientation="free"), t, None, 7)
    b = sample_path(CartesianSpec(path=WaypointsPath(**two), orientation="free"), t, None, 7)
    for u, w in ((a.x, b.x), (a.dx, b.dx), (a.ddx, b.ddx)):
        np.testing.assert_allclose(u, w, rtol=0, atol=1e-12)
    three = sample_path(CartesianSpec(path=_through(points=PTS[:3], times=[0.0, 0.4, 0.8]), orientation="free"),
                        np.array([0.4]), None, 7)  # 3 points pass the middle one (until 24 Dec: a stop there)
    np.testing.assert_allclose(three.x[0], PTS[1], atol=1e-12)
    assert np.linalg.norm(three.dx[0]) > 0.1


def test_a_dwell_stops_the_spline_and_each_piece_meets_its_binding_limit():
    """A dwell at points[2] splits the path into two splines, each from rest to rest: the flange holds the point
    exactly for the dwell, and each piece's own stretch brings its peak speed to the limit."""
    v = 0.2
    path = _through(velocity_limit=v, dwell=[0.0, 0.0, 0.4, 0.0, 0.0, 0.0])
    sch = path.schedule()
    assert sch.pieces == ((0, 2), (3, 6))
    t, p, speed, _, _ = _dense(path)
    arrive2 = sch.arrive[2]
    held = (t >= arrive2) & (t <= arrive2 + 0.4)
    assert np.abs(p.x[held] - PTS[2]).max() < 1e-14 and np.abs(p.dx[held]).max() < 1e-12
    for lo, hi in ((0.0, arrive2), (arrive2 + 0.4, sch.period)):
        inside = (t > lo) & (t < hi)
        assert speed[inside].max() == pytest.approx(v, rel=1e-6)


def test_times_with_a_dwell_take_it_out_of_the_next_move():
    times = [0.0, 0.4, 0.9, 1.5, 2.0, 2.6]
    path = _through(times=times, dwell=[0.0, 0.0, 0.2, 0.0, 0.0, 0.0])
    sch = path.schedule()
    np.testing.assert_array_equal(sch.arrive, times)
    spec = CartesianSpec(path=path, orientation="free")
    p = sample_path(spec, np.asarray(times), None, 7)
    np.testing.assert_allclose(p.x, PTS, atol=1e-12)
    q = sample_path(spec, np.array([1.0, 1.1]), None, 7)  # inside the dwell (0.9 .. 1.1 s)
    assert np.abs(q.x - PTS[2]).max() < 1e-14 and np.abs(q.dx).max() == 0.0


def test_repeat_of_a_closed_through_path_is_smooth_across_plays():
    closed = PTS[:4] + [PTS[0]]
    path = _through(points=closed, velocity_limit=0.2, repeat=2)
    sch = path.schedule()
    spec = CartesianSpec(path=path, orientation="free")
    T = sch.period
    a = sample_path(spec, np.array([T - 1e-9, T + 1e-9]), None, 7)
    assert np.abs(np.diff(a.ddx, axis=0)).max() < 1e-6 and np.abs(a.dx).max() < 1e-7
    b = sample_path(spec, np.array([0.3, T + 0.3]), None, 7)
    np.testing.assert_allclose(b.x[1], b.x[0], atol=1e-14)


ORI = [[0.0, 2.5, 0.0], [0.15, 2.4, 0.1], [-0.1, 2.6, -0.1], [0.2, 2.3, 0.3], [0.0, 2.5, 0.2], [0.1, 2.45, 0.0]]


@pytest.mark.parametrize("rotations", [ORI[:4], [[0.0, 0.0, 0.0], [0.0, 0.0, 2e-3], [1e-3, 0.0, 3e-3], [0.0, 0.0, 0.0]]])
def test_rotation_spline_is_exact(rotations):
    """R(t) = R_a Exp(phi(t)) through the orientations: R equals each at its time (1e-15), rests at both ends, w is
    the rate of R (Log(R(t+h) R(t-h)^T) / 2h, h = 1e-5) and dw the rate of w (central differences), also for
    rotations of a few mrad, where the left Jacobian's coefficients come from their series."""
    from tvblf_cli.tasks.cartesian import _log3, rotation
    from tvblf_cli.tasks.through import RotationSpline

    Rs = [rotation(o) for o in rotations]
    times = np.array([0.0, 0.4, 0.9, 1.3])
    spline = RotationSpline(times, Rs)
    R, w, dw = spline(times)
    assert max(np.abs(R[k] - Rs[k]).max() for k in range(4)) < 1e-15
    assert np.abs(w[[0, -1]]).max() == 0.0 and np.abs(dw[[0, -1]]).max() == 0.0
    t, h = np.linspace(0.05, 1.25, 61), 1e-5
    (Rp, wp, _), (Rm, wm, _), (_, w, dw) = spline(t + h), spline(t - h), spline(t)
    rate = np.array([_log3(Rp[k] @ Rm[k].T) for k in range(len(t))]) / (2 * h)
    np.testing.assert_allclose(rate, w, rtol=0, atol=1e-8 * max(1e-3, np.abs(w).max()))
    np.testing.assert_allclose((wp - wm) / (2 * h), dw, rtol=0, atol=1e-7 * max(1e-3, np.abs(dw).max()))


def test_rotation_spline_follows_a_turn_of_more_than_pi():
    """Orientations 0, 2 and 4 rad about z: the third is Log'd to -2.28 rad, but the spline takes the turn on (the
    representative nearest the previous one): w_z > 0 throughout, and R is each orientation at its time."""
    from tvblf_cli.tasks.cartesian import rotation
    from tvblf_cli.tasks.through import RotationSpline

    Rs = [rotation([0.0, 0.0, y]) for y in (0.0, 2.0, 4.0)]
    spline = RotationSpline(np.array([0.0, 1.0, 2.0]), Rs)
    np.testing.assert_allclose(spline.phis[:, 2], [0.0, 2.0, 4.0], atol=1e-12)
    R, w, _ = spline(np.linspace(0.01, 1.99, 199))
    assert w[:, 2].min() > 0.0
    np.testing.assert_allclose(spline(np.array([2.0]))[0][0], Rs[2], atol=1e-14)


@pytest.mark.parametrize("limits", [
    {"angular_velocity_limit": 0.5},
    {"angular_acceleration_limit": 2.0},
    {"angular_jerk_limit": 20.0},
    {"velocity_limit": 0.3, "angular_velocity_limit": 0.8, "angular_acceleration_limit": 3.0},
])
def test_angular_limits_are_met_and_the_binding_one_is_reached(limits):
    """With orientations the angular limits bound |w|, |dw| and the angular jerk along the rotation spline: on a
    grid of 100 001 instants none is exceeded (1e-7: the peak search refines to ~1e-9) and the binding one is
    reached (1e-6; the angular jerk's one-sided difference 1e-3)."""
    path = _through(points=PTS[:5], orientations=ORI[:5], **limits)
    sch = path.schedule()
    t = np.linspace(0.0, sch.period, 100_001)
    p = sample_path(CartesianSpec(path=path), t, None, 7)
    got = {"velocity_limit": np.linalg.norm(p.dx, axis=1).max(),
           "angular_velocity_limit": np.linalg.norm(p.w, axis=1).max(),
           "angular_acceleration_limit": np.linalg.norm(p.dw, axis=1).max(),
           "angular_jerk_limit": (np.linalg.norm(np.diff(p.dw, axis=0), axis=1) / (t[1] - t[0])).max()}
    for key, lim in limits.items():
        assert got[key] <= lim * (1 + 1e-7), key
    binding = max(limits, key=lambda k: got[k] / limits[k])
    assert got[binding] / limits[binding] == pytest.approx(1.0, abs=1e-3 if "jerk" in binding else 1e-6)


def test_iiwa_through_path_with_orientations_through_the_ik(tmp_path):
    """Orientations at the via points, a spline through them timed from linear and angular limits with a dwell:
    FK of the IK's reference is on the path (position and orientation) at every control instant."""
    traj = {"kind": "cartesian", "posture": IIWA,
            "path": {"kind": "waypoints", "points": PTS[:4], "orientations": ORI[:4], "motion": "through",
                     "velocity_limit": 0.4, "angular_velocity_limit": 1.0, "dwell": [0.0, 0.2, 0.0, 0.0]}}
    sch = WaypointsPath(**traj["path"]).schedule()
    loaded = _load(tmp_path, traj, model="iiwa14", duration=float(sch.period) + 0.1)
    _check_consistent(loaded)


def test_iiwa_through_path_from_limits_with_a_dwell_through_the_ik(tmp_path):
    """Timed from the flange's limits with a dwell: the IK's joint reference is on the path at every control
    instant (FK on the plant's MuJoCo model, 1e-6 m and rad), its derivatives are those of q, inside the ranges,
    and the flange holds the dwell point."""
    traj = {"kind": "cartesian", "posture": IIWA,
            "path": {"kind": "waypoints", "points": PTS[:5], "motion": "through", "velocity_limit": 0.3,
                     "acceleration_limit": 1.5, "dwell": [0.0, 0.0, 0.2, 0.0, 0.0]}}
    sch = WaypointsPath(**traj["path"]).schedule()
    loaded = _load(tmp_path, traj, model="iiwa14", duration=float(sch.period) + 0.1)
    q, _, _ = _check_consistent(loaded)
    times = ik.control_instants(loaded.scenario)
    dwelling = (times > sch.arrive[2] + 1e-9) & (times < sch.arrive[2] + 0.2 - 1e-9)
    assert dwelling.any()
    fk = ik._Flange(loaded.scenario.robot, loaded.arm)
    held = np.array([fk.pose(q[k])[0] for k in np.flatnonzero(dwelling)])
    assert np.abs(held - PTS[2]).max() < 1e-7


@pytest.mark.parametrize("kw,words", [
    ({"times": [0.0, 0.3, 0.6, 0.9, 1.2, 1.5], "velocity_limit": 0.1}, "not both"),
    ({}, "give times"),
    ({"velocity_limit": 0.0}, "greater than 0"),
    ({"jerk_limit": -2.0}, "greater than 0"),
    ({"angular_velocity_limit": 1.0}, "angular limits need orientations"),
    ({"velocity_limit": 0.1, "orientations": [[0.0, 2.5, 0.0]] * 5}, "give one per point"),
    ({"times": [0.0, 0.3, 0.6, 0.9, 1.2, 1.5], "dwell": [0.0, 0.0, 0.4, 0.0, 0.0, 0.0]}, "leaves no time"),
    ({"points": PTS[:2] + PTS[1:], "velocity_limit": 0.1}, "are the same"),
    ({"velocity_limit": 0.1, "loop": True}, "closed path"),
])
def test_bad_timing_refused(kw, words):
    with pytest.raises(ValidationError, match=words):
        _through(**kw)


def test_cli_refuses_a_bad_limit_with_exit_2_and_writes_nothing(tmp_path, monkeypatch, capsys):
    import yaml

    from tests.conftest import cli_in_process

    body = {"name": "bad", "duration": 0.5, "robot": {"model": "iiwa14"},
            "trajectory": {"kind": "cartesian", "posture": IIWA, "path": {
                "kind": "waypoints", "points": PTS, "motion": "through", "acceleration_limit": 0.0}},
            "controller": {"kind": "pd", "kp": 100.0, "kd": 20.0}}
    (tmp_path / "bad.yaml").write_text(yaml.safe_dump(body))
    monkeypatch.chdir(tmp_path)
    for command in (("validate", "bad.yaml"), ("run", "bad.yaml", "--out", "out")):
        code, _, err = cli_in_process(monkeypatch, capsys, *command)
        assert code == 2, err
        lines = err.strip().splitlines()
        assert len(lines) == 1 and "acceleration_limit" in lines[0] and "greater than 0" in lines[0], lines
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def test_stretch_of_a_single_move_is_the_closed_form():
    assert through_stretch(np.asarray(PTS[:2]), np.array([0.5]), [0.1, None, None]) == 1.0


def test_a_sweep_over_a_limit_retimes_each_run(tmp_path, monkeypatch, capsys):
    """`tvblf sweep ... trajectory.path.velocity_limit=a,b`: each run's logged desired flange path is the spline
    timed from its own limit (at the rule's arrival times it is at the points; its peak speed, from differences of
    the logged rows, is that run's limit to 1 %: the 1 kHz rows resolve the peak to about (dt / T)^2)."""
    import h5py
    import yaml

    from tests.conftest import cli_in_process

    pts = PTS[:4]
    body = {"name": "thr", "duration": 1.2, "robot": {"model": "iiwa14"},
            "trajectory": {"kind": "cartesian", "posture": IIWA, "orientation": "free",
                           "path": {"kind": "waypoints", "points": pts, "motion": "through", "velocity_limit": 0.4}},
            "controller": {"kind": "computed_torque", "kp": 400.0, "kd": 40.0}}
    (tmp_path / "thr.yaml").write_text(yaml.safe_dump(body, sort_keys=False))
    monkeypatch.chdir(tmp_path)
    code, _, err = cli_in_process(monkeypatch, capsys, "sweep", "thr.yaml", "trajectory.path.velocity_limit=0.4,0.6",
                                  "--jobs", "1", "--out", tmp_path / "sweep")
    assert code == 0, err
    logs = sorted((tmp_path / "sweep").rglob("*.h5"))
    assert len(logs) == 2
    for log, v in zip(logs, (0.4, 0.6)):
        sch = _through(points=pts, velocity_limit=v).schedule()
        with h5py.File(log, "r") as f:
            t, x_d = f["time"][()], f["task/flange_pos_d"][()]
        k = np.rint(sch.arrive / (t[1] - t[0])).astype(int)
        k = k[k < len(t)]
        assert len(k) >= 3
        np.testing.assert_allclose(x_d[k], np.asarray(pts)[: len(k)], atol=2e-4 * v / 0.4)  # rows on the 1 ms grid
        speed = np.linalg.norm(np.diff(x_d, axis=0), axis=1) / (t[1] - t[0])
        assert speed.max() == pytest.approx(v, rel=1e-2), log.name


def test_the_example_validates_and_prints_its_timing(monkeypatch, capsys):
    """scenarios/examples/tasks/iiwa_through_limits.yaml: validate converts it and prints, per piece between stops,
    the peaks along the spline beside the limits, the binding one marked."""
    from pathlib import Path

    from tests.conftest import cli_in_process

    example = Path(__file__).resolve().parents[2] / "scenarios/examples/tasks/iiwa_through_limits.yaml"
    code, out, err = cli_in_process(monkeypatch, capsys, "validate", example)
    assert code == 0, err
    lines = [line for line in out.splitlines() if line.startswith("#   points ")]
    assert len(lines) == 2 and all("binding" in line for line in lines), out[-2000:]
    assert "motion: through, timed from velocity_limit, acceleration_limit, jerk_limit" in out
