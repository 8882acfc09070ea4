"""trajectory.kind: cartesian: the joint reference inverse kinematics makes of a flange path (tasks/ik.py).

What must hold (issue 25): forward kinematics of q_d(t) within 1e-6 m and 1e-6 rad of the path at every control
instant, checked here with MuJoCo's kinematics of the plant (the IK itself runs on Pinocchio: a second source);
dq_d and ddq_d the time derivatives of q_d (central differences of the evaluated reference); no jump between
instants; joint ranges respected; bad paths refused with one line naming the waypoint or time and the distance.
Paths are short (about a second at 1 kHz) to keep the tests fast."""

from __future__ import annotations

import numpy as np
import pytest

from tvblf_cli.errors import ScenarioError
from tvblf_cli.robots import read_arm
from tvblf_cli.scenario import load_scenario
from tvblf_cli.sim.task_log import FlangeKinematics, quat_angle
from tvblf_cli.tasks import ik, reference
from tvblf_cli.tasks.cartesian import plane_axes, rotation, sample_path
from tests.robots.arm_files import chain_urdf, write

READY = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
IIWA = [0.0, 0.5, 0.0, -1.2, 0.0, 0.8, 0.0]


def _load(tmp_path, trajectory, model="panda", duration=1.0, name="cart", extra=None):
    import yaml

    body = {"name": name, "duration": duration, "robot": {"model": model}, "trajectory": trajectory,
            "controller": {"kind": "pd", "kp": 100.0, "kd": 20.0, "gravity_compensation": False}, **(extra or {})}
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(body, sort_keys=False))
    return load_scenario(path)


def _plant_fk(loaded):
    from tvblf_cli.robots import build_mujoco

    model, _ = build_mujoco(loaded.scenario.robot, arm=loaded.arm)
    return FlangeKinematics(model, loaded.arm.n)


def _quat(R):
    from tvblf_cli.sim.task_log import _mat_to_quat

    out = np.zeros((len(R), 4))
    for k in range(len(R)):
        _mat_to_quat(np.ascontiguousarray(R[k]).reshape(9), out[k])
    return out


def _check_consistent(loaded, orient=True, tol=1e-6):
    """FK of q_d at every control instant on the path; derivatives by central differences; no jump; in range."""
    sc, arm = loaded.scenario, loaded.arm
    n = arm.n
    times = ik.control_instants(sc)
    q, dq, ddq, dddq = reference.sample(sc.trajectory, times, n)
    pos, quat = _plant_fk(loaded)(q)
    result = sc.trajectory._ik[0]
    R_post = None
    if orient:
        fk = ik._Flange(sc.robot, arm)
        R_post = fk.pose(ik.default_posture(sc, arm))[1]
    path = sample_path(sc.trajectory, times, R_post, n)
    assert np.abs(pos - path.x).max() < tol
    if orient:
        assert quat_angle(quat, _quat(path.R)).max() < tol
    # derivatives: central differences of the evaluated reference between the instants (h = 1e-5 s)
    h = 1e-5
    t = times[1:-1] + 3.3e-4
    qp, dqp, _, _ = reference.sample(sc.trajectory, t + h, n)
    qm, dqm, _, _ = reference.sample(sc.trajectory, t - h, n)
    _, dq_t, ddq_t, _ = reference.sample(sc.trajectory, t, n)
    np.testing.assert_allclose((qp - qm) / (2 * h), dq_t, rtol=0, atol=1e-6 * max(1.0, np.abs(dq_t).max()))
    np.testing.assert_allclose((dqp - dqm) / (2 * h), ddq_t, rtol=0, atol=1e-5 * max(1.0, np.abs(ddq_t).max()))
    # the knots' own velocities are the positions' rate of change: the interpolant does not wiggle between
    # instants (a knot velocity off by dv would bend each segment's acceleration by ~dv / dt)
    dt = times[1] - times[0]
    # q(t + dt/2) of a smooth motion is the knots' mean less dt^2/16 (ddq_k + ddq_k+1), to O(dt^4 d4q/dt4)
    mid = 0.5 * (q[1:] + q[:-1]) - dt * dt / 16 * (ddq[1:] + ddq[:-1])
    qmid, _, ddq_mid, _ = reference.sample(sc.trajectory, times[:-1] + dt / 2, n)
    # (knot velocities inconsistent with the positions, the failure this guards against, gave ~1e-6; with knots
    # wider apart than the control instants (knot_every: null) the instants fall inside segments, and where the
    # path itself has a jerk jump, inside a segment, the interpolant differs from the motion's own curvature there
    # by more than this bound; the flange check above still holds, at every instant)
    if np.isclose(result.times[1] - result.times[0], dt):
        assert np.abs(qmid - mid).max() < 1e-8 * max(1.0, np.abs(ddq).max())
    assert result.control_position_error < 1e-7 and result.control_orientation_error < 1e-7
    assert np.abs(np.diff(q, axis=0)).max() <= np.abs(dq).max() * dt * 1.01 + 1e-12  # no jump
    assert np.abs(ddq_mid).max() < 1.5 * np.abs(ddq).max() + 1e-9
    lo, hi = arm.ranges[:, 0], arm.ranges[:, 1]
    assert np.all(q >= lo) and np.all(q <= hi)
    assert result.max_position_error < 1e-10
    return q, dq, ddq


@pytest.mark.parametrize("knot_every", [None, 1])
def test_panda_circle_with_fixed_orientation(tmp_path, knot_every):
    """Knots as the check at every control instant chooses them (knot_every: null, the default: 40 ms here) or at
    every control instant: on the path at every control instant alike."""
    traj = {"kind": "cartesian", "posture": READY, "knot_every": knot_every,
            "path": {"kind": "circle", "center": [0.307, 0.0, 0.59], "radius": 0.1, "normal": [1.0, 0.0, 0.0],
                     "period": 1.0, "ramp": 0.3}}
    loaded = _load(tmp_path, traj, duration=1.2)
    q, dq, ddq = _check_consistent(loaded)
    # the ramp starts from rest: joints at rest, acceleration exactly the rule's derivative there (0)
    assert np.abs(dq[0]).max() < 1e-10 and np.abs(ddq[0]).max() < 1e-9


def test_iiwa_line_rest_to_rest_and_held(tmp_path):
    traj = {"kind": "cartesian", "posture": IIWA,
            "path": {"kind": "line", "start": [0.6, -0.1, 0.5], "end": [0.55, 0.15, 0.7], "duration": 0.8}}
    loaded = _load(tmp_path, traj, model="iiwa14", duration=1.0)
    q, dq, ddq = _check_consistent(loaded)
    times = ik.control_instants(loaded.scenario)
    after = times >= 0.8
    assert np.abs(dq[0]).max() < 1e-10  # the joints start at rest: the first pose is the one nearest the posture
    # after the end the flange rests while the joints may still drift towards the posture in the null space
    fk = ik._Flange(loaded.scenario.robot, loaded.arm)
    for k in np.flatnonzero(after)[::50]:
        assert np.abs(fk.pose_jacobian(q[k])[2] @ dq[k]).max() < 1e-9
    # without the posture task (least joint velocity only) the joints rest too
    still = _load(tmp_path, {**traj, "posture_gain": 0.0}, model="iiwa14", duration=1.0, name="still")
    q0, dq0, *_ = reference.sample(still.scenario.trajectory, times, 7)
    assert np.abs(dq0[after]).max() < 1e-12 and np.abs(dq0[0]).max() < 1e-12


def test_every_caller_shares_the_one_packed_joint_reference(tmp_path):
    """packed() hands out the conversion's own array, not a copy per call (an hour's table is 35 MB; a run packs
    it dozens of times before the loop): safe because the evaluator writes only its segment hint there and no answer
    depends on it (tests/tasks/test_ppoly.py); the plant and the checks before the run read the same array."""
    from tvblf_cli.sim.driver import build_plant

    traj = {"kind": "cartesian", "posture": IIWA,
            "path": {"kind": "line", "start": [0.6, -0.1, 0.5], "end": [0.55, 0.15, 0.7], "duration": 0.4}}
    loaded = _load(tmp_path, traj, model="iiwa14", duration=0.5)
    spec = loaded.scenario.trajectory
    _, P = spec.packed(7)
    assert spec.packed(7)[1] is P and reference.pack(spec, 7)[1] is P
    times = ik.control_instants(loaded.scenario)
    first = reference.sample(spec, times, 7)
    P[1, 0] = 3.0  # a stale hint left by another caller: the same answers
    again = reference.sample(spec, times[::-1], 7)
    assert all(np.array_equal(a, b[::-1]) for a, b in zip(first, again))
    assert build_plant(loaded.scenario, loaded.arm).ref_P is P


def test_the_conversion_samples_the_path_in_blocks_with_the_same_result(tmp_path, monkeypatch):
    """solve samples the path a block of knots at a time (an hour's path whole was 22 MB): blocks of 4 knots give
    the table of blocks larger than the path bit for bit (but the evaluator's segment hint, P[1, 0])."""
    traj = {"kind": "cartesian", "posture": READY, "knot_every": 5,
            "path": {"kind": "circle", "center": [0.307, 0.0, 0.59], "radius": 0.1, "normal": [1.0, 0.0, 0.0],
                     "period": 1.0, "ramp": 0.1}}
    tables = []
    for block in (4, 10**9):
        monkeypatch.setattr(ik, "PATH_BLOCK", block)
        monkeypatch.setattr(ik, "_CACHE", {})
        P = _load(tmp_path, traj, duration=0.2, name=f"b{block}").scenario.trajectory.packed(7)[1].copy()
        P[1, 0] = 0.0
        tables.append(P)
    assert tables[0].shape[0] > 4 * 7 and np.array_equal(tables[0], tables[1])


def test_waypoints_with_orientations(tmp_path):
    traj = {"kind": "cartesian", "posture": IIWA,
            "path": {"kind": "waypoints", "points": [[0.6, 0.0, 0.55], [0.6, 0.15, 0.6], [0.5, 0.1, 0.5]],
                     "times": [0.0, 0.4, 0.9],
                     "orientations": [[0.0, 2.5, 0.0], [0.15, 2.4, 0.1], [-0.1, 2.6, -0.1]]}}
    loaded = _load(tmp_path, traj, model="iiwa14", duration=0.9)
    sc, arm = loaded.scenario, loaded.arm
    times = ik.control_instants(sc)
    q, *_ = reference.sample(sc.trajectory, times, arm.n)
    pos, quat = _plant_fk(loaded)(q)
    path = sample_path(sc.trajectory, times, None, arm.n)
    assert np.abs(pos - path.x).max() < 1e-6
    assert quat_angle(quat, _quat(path.R)).max() < 1e-6
    k = int(np.argmin(np.abs(times - 0.4)))  # at waypoint 1 the flange has waypoint 1's orientation
    assert quat_angle(quat[k:k + 1], _quat(rotation([0.15, 2.4, 0.1])[None]))[0] < 1e-6


def test_through_motion_passes_the_points(tmp_path):
    pts = [[0.6, 0.0, 0.55], [0.62, 0.08, 0.6], [0.58, 0.12, 0.62], [0.55, 0.05, 0.58]]
    traj = {"kind": "cartesian", "posture": IIWA, "orientation": "free",
            "path": {"kind": "waypoints", "points": pts, "times": [0.0, 0.3, 0.6, 0.9], "motion": "through"}}
    loaded = _load(tmp_path, traj, model="iiwa14", duration=0.9)
    _check_consistent(loaded, orient=False)
    path = sample_path(loaded.scenario.trajectory, np.array([0.0, 0.3, 0.6, 0.9]), None, 7)
    np.testing.assert_allclose(path.x, pts, atol=1e-12)
    assert np.abs(path.dx[[0, -1]]).max() < 1e-12


def test_planar_arm_position_only_in_its_plane(tmp_path):
    """planar2 moves in the x-z plane: orientation free by default (fewer than 6 joints), the plane normal a
    structural zero of its Jacobian, not a singular pose."""
    traj = {"kind": "cartesian", "posture": [0.5, 0.5],
            "path": {"kind": "circle", "center": [1.2, 0.0, 2.6], "radius": 0.2, "normal": [0.0, 1.0, 0.0],
                     "period": 1.0, "ramp": 0.2}}
    loaded = _load(tmp_path, traj, model="planar2", duration=0.6,
                   extra={"controller": {"kind": "pd", "kp": [100.0, 100.0], "kd": [20.0, 20.0], "gravity_compensation": False}})
    _check_consistent(loaded, orient=False)


def test_urdf_arm(tmp_path):
    urdf = write(tmp_path, "chain6.urdf", chain_urdf(6))
    arm = read_arm(str(urdf))
    posture = [0.5, 0.6, 0.6, -0.9, 0.7, 0.5]
    from tvblf_cli.robots.model import RobotOptions

    x0 = ik._Flange(RobotOptions(model=str(urdf)), arm).pose(np.array(posture))[0]
    traj = {"kind": "cartesian", "posture": posture, "orientation": "free",
            "path": {"kind": "line", "start": x0.tolist(), "end": (x0 + [0.05, -0.03, 0.04]).tolist(),
                     "duration": 0.5}}
    loaded = _load(tmp_path, traj, model=str(urdf), duration=0.5,
                   extra={"controller": {"kind": "pd", "kp": 100.0, "kd": 20.0, "gravity_compensation": False}})
    assert arm.n == 6
    _check_consistent(loaded, orient=False)


def test_ik_is_fast_enough():
    """A few seconds for 20 s at 1 kHz (issue 25): here 2 s of path, which must take well under a second of the
    budget's tenth (loose: the machine is shared)."""
    from tvblf_cli.robots.model import RobotOptions
    from tvblf_cli.tasks.cartesian import CartesianSpec

    arm = read_arm("panda")
    spec = CartesianSpec.model_validate({"kind": "cartesian", "path": {
        "kind": "circle", "center": [0.307, 0.0, 0.59], "radius": 0.1, "normal": [1.0, 0.0, 0.0], "period": 2.0}})
    result = ik.solve(spec, arm, RobotOptions(model="panda"), np.arange(2001) * 1e-3, np.array(READY))
    assert result.seconds < 10.0  # ~0.2 s unloaded (docs/tasks.md); loose: the machine is shared


# ----------------------------------------------------------------------------------------------------------------
# Refused paths: one line naming the waypoint or time and the distance left


def _refused(tmp_path, traj, model="iiwa14", duration=1.0):
    with pytest.raises(ScenarioError) as info:
        _load(tmp_path, traj, model=model, duration=duration)
    message = str(info.value)
    assert "\n" not in message
    return message


def test_unreachable_waypoint_is_named_with_the_distance(tmp_path):
    msg = _refused(tmp_path, {"kind": "cartesian", "posture": IIWA, "orientation": "free", "path": {
        "kind": "waypoints", "points": [[0.6, 0.0, 0.55], [0.6, 0.2, 0.6], [2.0, 0.0, 0.5]], "times": [0, 0.4, 1.0]}})
    assert "trajectory.path" in msg and "cannot reach" in msg
    assert "between waypoints 1 and 2" in msg and " m left" in msg


def test_singular_pose_is_refused(tmp_path):
    """A line up the iiwa's vertical axis to the stretched arm: the Jacobian loses rank before the end."""
    msg = _refused(tmp_path, {"kind": "cartesian", "posture": [0.0, 0.3, 0.0, -0.6, 0.0, 0.3, 0.0],
                              "orientation": "free", "path": {
                                  "kind": "line", "start": [0.0, 0.0, 1.2], "end": [0.0, 0.0, 1.36], "duration": 1.0}})
    assert ("singular pose at t = " in msg) or ("cannot reach" in msg)


def test_range_violation_names_the_joint(tmp_path):
    """The chain's joints have ranges +-2 rad: a circle that needs j1 to turn all the way round leaves them."""
    urdf = write(tmp_path, "chain3.urdf", chain_urdf(3))
    msg = _refused(tmp_path, {"kind": "cartesian", "posture": [0.0, 0.5, 0.8], "path": {
        "kind": "circle", "center": [0.0, 0.0, 0.5], "radius": 0.3, "normal": [0.0, 0.0, 1.0], "period": 1.0,
        "ramp": 0.1}}, model=str(urdf), duration=1.0)
    assert "would leave its range" in msg and "joint j" in msg and "t = " in msg


@pytest.mark.parametrize("path, words", [
    ({"kind": "waypoints", "points": [[0.6, 0, 0.5], [0.6, 0.1, 0.5]], "times": [0.0, 0.0]}, "strictly increase"),
    ({"kind": "waypoints", "points": [[0.6, 0, 0.5], [0.6, 0.1, 0.5]], "times": [0.0]}, "one per point"),
    ({"kind": "waypoints", "points": [[0.6, 0, 0.5], [0.6, 0.1, 0.5]], "times": [0.5, 1.0]}, "t = 0"),
    ({"kind": "waypoints", "points": [[0.6, 0, 0.5], [0.6, 0.1]], "times": [0.0, 1.0]}, "points"),
    ({"kind": "waypoints", "points": [[0.6, 0, 0.5], [0.6, 0.1, 0.5]], "times": [0.0, 1.0], "motion": "through",
      "orientations": [[0, 0, 0]]}, "give one per point"),
    ({"kind": "circle", "center": [0.5, 0, 0.5], "radius": 0.1, "normal": [0, 0, 0], "period": 1.0}, "non-zero"),
    ({"kind": "circle", "center": [0.5, 0, 0.5], "radius": -0.1, "period": 1.0}, "radius"),
    ({"kind": "line", "start": [0.5, 0, 0.5], "end": [0.5, 0, 0.6], "duration": 0.0}, "duration"),
])
def test_bad_path_keys(tmp_path, path, words):
    msg = _refused(tmp_path, {"kind": "cartesian", "posture": IIWA, "path": path})
    assert words in msg and "trajectory" in msg


def test_orientation_on_a_planar_arm_is_refused(tmp_path):
    msg = _refused(tmp_path, {"kind": "cartesian", "orientation": "fixed", "posture": [0.5, 0.5], "path": {
        "kind": "line", "start": [1.4, 0.0, 3.4], "end": [1.3, 0.0, 3.3], "duration": 0.5}}, model="planar2")
    assert "orientation: free" in msg


def test_cli_refuses_with_exit_2_and_writes_nothing(tmp_path, run_cli):
    import yaml

    body = {"name": "far", "duration": 0.5, "robot": {"model": "iiwa14"},
            "trajectory": {"kind": "cartesian", "posture": IIWA, "path": {
                "kind": "line", "start": [0.6, 0.0, 0.55], "end": [3.0, 0.0, 0.55], "duration": 0.5}},
            "controller": {"kind": "pd", "kp": 100.0, "kd": 20.0}}
    (tmp_path / "far.yaml").write_text(yaml.safe_dump(body))
    res = run_cli("run", "far.yaml", "--out", "out")
    assert res.returncode == 2
    assert len(res.stderr.strip().splitlines()) == 1 and "cannot reach" in res.stderr
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def test_plane_axes_are_orthonormal_and_right_handed():
    for normal in ([0, 0, 1], [1, 0, 0], [0.3, -0.2, 0.9]):
        a, b, n = plane_axes(np.array(normal, dtype=float))
        M = np.stack([a, b, n])
        np.testing.assert_allclose(M @ M.T, np.eye(3), atol=1e-15)
        assert np.linalg.det(M) > 0


def test_validate_prints_the_conversion(tmp_path, run_cli):
    import yaml

    body = {"name": "line", "duration": 0.3, "robot": {"model": "iiwa14"},
            "trajectory": {"kind": "cartesian", "posture": IIWA, "path": {
                "kind": "line", "start": [0.6, 0.0, 0.55], "end": [0.62, 0.05, 0.55], "duration": 0.3}},
            "controller": {"kind": "pd", "kp": 100.0, "kd": 20.0}}
    (tmp_path / "line.yaml").write_text(yaml.safe_dump(body))
    res = run_cli("validate", "line.yaml")
    assert res.returncode == 0, res.stderr
    # knot_every: null: 40 ms knots first, kept (a smooth line), checked at every 1 ms control instant; 0..320 ms
    # and the line's end at 300 ms, a breakpoint
    assert "# inverse kinematics: 10 knots (0.04 s apart) in" in res.stdout
    assert "at every control instant" in res.stdout


def test_range_push_keeps_a_joint_inside_where_least_velocity_leaves_it(tmp_path):
    """An iiwa14 line towards the base, position only, least joint velocity (posture_gain 0): without the range push
    joint 4 would leave its range (refused, naming it, the time and the distance); with it (the default gain) the
    null space holds it inside, the reference is still on the path at every control instant, and its derivatives
    are exact (the push is C2 and its slope enters ddq)."""
    fk = None
    probe = _load(tmp_path, {"kind": "cartesian", "posture": IIWA, "path": {
        "kind": "line", "start": [0.6, 0.0, 0.55], "end": [0.6, 0.0, 0.56], "duration": 0.5}}, model="iiwa14",
        duration=0.5, name="probe")
    fk = ik._Flange(probe.scenario.robot, probe.arm)
    start = fk.pose(np.array(IIWA))[0].tolist()
    traj = {"kind": "cartesian", "posture": IIWA, "orientation": "free", "posture_gain": 0.0,
            "path": {"kind": "line", "start": start, "end": [0.3, 0.0, 0.5], "duration": 1.0}}
    with pytest.raises(ScenarioError, match=r"joint joint4 would leave its range \[-2.094, 2.094\] at t = .* below"):
        _load(tmp_path, {**traj, "range_gain": 0.0}, model="iiwa14", duration=1.2, name="off")
    loaded = _load(tmp_path, traj, model="iiwa14", duration=1.2, name="on")
    q, dq, ddq = _check_consistent(loaded, orient=False)
    lo, hi = loaded.arm.ranges[:, 0], loaded.arm.ranges[:, 1]
    assert np.min(np.minimum(q - lo, hi - q)) > 0.01
    band = 0.1 * (hi[3] - lo[3])
    assert q[:, 3].min() < lo[3] + band  # it did enter the band, where the push works


def test_range_push_is_c2_and_its_slope_is_its_derivative():
    lo, hi = np.array([-1.0, -np.inf]), np.array([1.0, np.inf])
    width = np.array([0.2, np.inf])
    qs = np.linspace(-1.1, 1.1, 2201)
    push = np.array([ik.range_push(np.array([x, x]), lo, hi, width, 5.0)[0] for x in qs])
    slope = np.array([ik.range_push(np.array([x, x]), lo, hi, width, 5.0)[1] for x in qs])
    assert np.all(push[:, 1] == 0) and np.all(slope[:, 1] == 0)  # no range: no push
    assert np.all(push[(qs > -0.8) & (qs < 0.8), 0] == 0)  # the middle of the range is free
    assert np.all(push[qs > 0.8, 0] < 0) and np.all(push[qs < -0.8, 0] > 0)  # always inwards
    h = qs[1] - qs[0]
    np.testing.assert_allclose(np.gradient(push[:, 0], h)[1:-1], slope[1:-1, 0], atol=5.0 * 3 * h)
