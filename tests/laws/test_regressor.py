"""kit.regressor / kit.parameters (laws/regressor.py): the inverse dynamics as Y(q, dq, dqr, ddqr) theta.

Checked, on the three built-in arms and on generated MJCF (with a slide joint) and URDF chains:
- Y(q, dq, dq, ddq) @ parameters == kit.inverse_dynamics (MuJoCo's RNE) to 1e-9 of the torque's scale;
- each link's 10 columns against Pinocchio's computeJointTorqueRegressor after the change from MuJoCo's body frame to
  Pinocchio's joint frame (an independent numpy transform of the parameters), 1e-9 of the columns' scale;
- the two-velocity form: Y(q, dq, dqr, ddqr) theta = M ddqr + C dqr + G with M from kit.mass_matrix, and
  dM/dt - 2C skew-symmetric, dM/dt by central differences of M along dq (the C that Y defines is not Pinocchio's
  computeCoriolisMatrix: a skew-symmetric-compatible C is not unique, so only the property is checked);
- hand-computed columns of a one-link pendulum;
- the compiled form gives the same bits as the Python form (that it allocates nothing per step is checked by the
  contract test through slotine_li, which calls kit.regressor_products every step);
- kit.regressor_products (Y theta and Y^T s in O(n), without Y) against the dense Y's products, 1e-12 of the scale.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from numba import njit

from tests.robots.arm_files import chain_mjcf, chain_urdf, write
from tvblf_cli.laws import kit
from tvblf_cli.laws import regressor as reg
from tvblf_cli.laws.door import Arm, build_model
from tvblf_cli.robots import build_pinocchio
from tvblf_cli.robots.arm import read_arm
from tvblf_cli.robots.model import pinocchio_configuration, pinocchio_indices
from tvblf_cli.scenario import RobotSpec

ARMS = {"iiwa14": None, "planar2": None, "panda": None, "chain3.xml": chain_mjcf(3, slide_last=True),
        "chain4.urdf": chain_urdf(4, continuous_first=True)}


def _arm(tmp_path_factory: pytest.TempPathFactory, name: str):  # type: ignore[no-untyped-def]
    text = ARMS[name]
    ref = name if text is None else str(write(tmp_path_factory.mktemp("arms"), name, text))
    robot = RobotSpec(model=ref)
    file = read_arm(ref)
    cm = build_model(Arm(file.n, file.joints, file.label, robot, file), None)
    return robot, file, cm


@pytest.fixture(scope="module", params=list(ARMS))
def arm(request, tmp_path_factory):  # type: ignore[no-untyped-def]
    return _arm(tmp_path_factory, request.param)


def _states(n: int, seed: int = 0, count: int = 4):  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(seed)
    for _ in range(count):
        yield (rng.uniform(-1.5, 1.5, n), rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(-3, 3, n))


def _Y(cm, q, dq, dqr, ddqr):  # type: ignore[no-untyped-def]
    out = np.zeros((q.size, reg.n_parameters(cm.model)))
    kit.regressor(cm.python, q, dq, dqr, ddqr, out)
    return out


def test_parameters_times_regressor_is_the_inverse_dynamics(arm):  # type: ignore[no-untyped-def]
    _, file, cm = arm
    theta = kit.parameters(cm.python)
    assert theta.shape == (reg.N_LINK * file.n + 2 * file.n,) and len(reg.column_names(cm.model)) == theta.size
    for q, dq, _, ddq in _states(file.n):
        tau = np.zeros(file.n)
        kit.inverse_dynamics(cm.python, q, dq, ddq, tau)
        np.testing.assert_allclose(_Y(cm, q, dq, dq, ddq) @ theta, tau, rtol=0, atol=1e-9 * np.abs(tau).max())


def _frame_change(theta: np.ndarray, R: np.ndarray, p: np.ndarray) -> np.ndarray:
    """A link's 10 parameters in frame B -> in frame A, where x_A = R x_B + p (linear in theta)."""
    m, h = theta[0], theta[1:4]
    xx, xy, yy, xz, yz, zz = theta[4:]
    I_B = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    Rh = R @ h

    def ss(a, b):  # type: ignore[no-untyped-def]
        return (a @ b) * np.eye(3) - np.outer(b, a)  # S(a) S(b)^T

    I_A = R @ I_B @ R.T + m * ss(p, p) + ss(Rh, p) + ss(p, Rh)
    return np.array([m, *(Rh + m * p), I_A[0, 0], I_A[0, 1], I_A[1, 1], I_A[0, 2], I_A[1, 2], I_A[2, 2]])


def test_columns_match_pinocchio(arm):  # type: ignore[no-untyped-def]
    import mujoco

    robot, file, cm = arm
    pm, pdata = build_pinocchio(robot, file)
    vi = pinocchio_indices(pm, file)
    links = reg.links(cm.model)
    assert len(links) == file.n
    for q, dq, _, ddq in _states(file.n, seed=1, count=3):
        Y = _Y(cm, q, dq, dq, ddq)
        x = pinocchio_configuration(pm, file, q)
        v, a = np.zeros(pm.nv), np.zeros(pm.nv)
        v[vi], a[vi] = dq, ddq
        Yp = pin.computeJointTorqueRegressor(pm, pdata, x, v, a)[vi]
        pin.forwardKinematics(pm, pdata, x)
        mujoco.mj_kinematics(cm.model, cm.data)  # the frames at q (kit.regressor left them there too)
        for i, b in enumerate(links):
            k = int(cm.model.body_dofadr[b])
            jid = pm.getJointId(mujoco.mj_id2name(cm.model, mujoco.mjtObj.mjOBJ_JOINT, int(cm.model.dof_jntid[k])))
            oMi = pdata.oMi[jid]
            R = oMi.rotation.T @ cm.data.xmat[b].reshape(3, 3)
            p = oMi.rotation.T @ (cm.data.xpos[b] - oMi.translation)
            T = np.column_stack([_frame_change(e, R, p) for e in np.eye(10)])
            ref = Yp[:, 10 * (jid - 1): 10 * jid] @ T
            got = Y[:, 10 * i: 10 * (i + 1)]
            np.testing.assert_allclose(got, ref, rtol=0, atol=1e-9 * max(np.abs(ref).max(), 1.0))


def _mass(cm, q):  # type: ignore[no-untyped-def]
    M = np.zeros((q.size, q.size))
    kit.mass_matrix(cm.python, q, M)
    return M


def test_two_velocity_form_and_skew_symmetry(arm):  # type: ignore[no-untyped-def]
    _, file, cm = arm
    n = file.n
    theta = kit.parameters(cm.python)
    zero = np.zeros(n)
    for q, dq, dqr, ddqr in _states(n, seed=2, count=3):
        G = np.zeros(n)
        kit.gravity(cm.python, q, G)
        C = np.column_stack([_Y(cm, q, dq, e, zero) @ theta - G for e in np.eye(n)])
        C = C - np.diag(theta[reg.N_LINK * n + n:])  # the damping column is D dqr, not part of C
        M = _mass(cm, q)
        lhs = _Y(cm, q, dq, dqr, ddqr) @ theta
        rhs = M @ ddqr + C @ dqr + G + theta[reg.N_LINK * n + n:] * dqr
        np.testing.assert_allclose(lhs, rhs, rtol=0, atol=1e-9 * np.abs(rhs).max())
        h = 1e-5
        dM = (_mass(cm, q + h * dq) - _mass(cm, q - h * dq)) / (2 * h)
        N = dM - 2 * C
        scale = np.abs(dM).max() + np.abs(C).max()
        np.testing.assert_allclose(N + N.T, 0.0, atol=1e-7 * scale)  # central differences: O(h^2) ~ 1e-10
        # C dq is the Coriolis/centrifugal torque of the ordinary inverse dynamics
        b = np.zeros(n)
        kit.bias(cm.python, q, dq, b)
        np.testing.assert_allclose(C @ dq + G + theta[reg.N_LINK * n + n:] * dq, b, atol=1e-9 * np.abs(b).max())


PENDULUM = """<mujoco><option gravity="0 0 -9.81"/><worldbody><body name="l1" pos="0 0 0">
<joint name="j1" type="hinge" axis="0 1 0"/><inertial pos="0.5 0 0" mass="2" diaginertia="0.01 0.02 0.03"/>
</body></worldbody></mujoco>"""


def test_pendulum_columns_by_hand(tmp_path: Path) -> None:
    """A hinge about +y at the origin: M = I_yy (about the origin) + armature, C = 0, and gravity. Rotating by q
    about +y takes a body point (x, 0, z) to (x cos q + z sin q, 0, -x sin q + z cos q); gravity (0, 0, -m g) at the
    centre then has the moment m g (c_x cos q + c_z sin q) about +y, in the direction of +q, so the motor's share
    is G = -g (m c_x cos q + m c_z sin q). The columns are these closed forms."""
    path = write(tmp_path, "pendulum.xml", PENDULUM)
    robot = RobotSpec(model=str(path), armature=0.1)
    file = read_arm(str(path))
    cm = build_model(Arm(1, file.joints, file.label, robot, file), None)
    q, dq, dqr, ddqr = np.array([0.3]), np.array([0.7]), np.array([-0.4]), np.array([1.1])
    Y = _Y(cm, q, dq, dqr, ddqr)[0]
    g = 9.81
    expected = np.zeros(12)
    expected[1] = -g * np.cos(q[0])          # m c_x
    expected[3] = -g * np.sin(q[0])          # m c_z
    expected[6] = ddqr[0]                   # I_yy (about the origin, body frame)
    expected[10] = ddqr[0]                  # armature
    expected[11] = dqr[0]                   # damping
    np.testing.assert_allclose(Y, expected, rtol=0, atol=1e-12)
    theta = kit.parameters(cm.python)
    np.testing.assert_allclose(theta[:10], [2, 1.0, 0, 0, 0.01, 0, 0.02 + 2 * 0.25, 0, 0, 0.03 + 2 * 0.25],
                               rtol=0, atol=1e-12)
    assert theta[10] == pytest.approx(0.1)


@njit
def _compiled(model, q, dq, dqr, ddqr, out, theta):  # type: ignore[no-untyped-def]
    kit.regressor(model, q, dq, dqr, ddqr, out)
    p = kit.parameters(model)
    for i in range(p.shape[0]):
        theta[i] = p[i]


def test_compiled_form_is_the_python_form(arm):  # type: ignore[no-untyped-def]
    _, file, cm = arm
    P = reg.n_parameters(cm.model)
    theta = np.zeros(P)
    for q, dq, dqr, ddqr in _states(file.n, seed=3, count=2):
        out = np.zeros((file.n, P))
        _compiled(cm.handle, q, dq, dqr, ddqr, out, theta)
        assert np.array_equal(out, _Y(cm, q, dq, dqr, ddqr))
        assert np.array_equal(theta, kit.parameters(cm.python))


def test_products_are_the_dense_products(arm):  # type: ignore[no-untyped-def]
    """kit.regressor_products (Y theta and Y^T s in O(n), without Y) against the dense Y's products at random
    states, random parameter vectors (one, and two at once) and random s: 1e-12 of each product's scale. The two
    rows of a (2, P) theta give the bits of two single calls."""
    _, file, cm = arm
    n, P = file.n, reg.n_parameters(cm.model)
    rng = np.random.default_rng(11)
    for q, dq, dqr, ddqr in _states(n, seed=7):
        Y = _Y(cm, q, dq, dqr, ddqr)
        theta = kit.parameters(cm.python) * rng.uniform(0.5, 1.5, P) + rng.uniform(-0.1, 0.1, P)
        thetas = np.vstack([theta, rng.uniform(-1, 1, P)])
        s = rng.uniform(-1, 1, n)
        tau, grad = np.zeros((2, n)), np.zeros(P)
        kit.regressor_products(cm.python, q, dq, dqr, ddqr, thetas, s, tau, grad)
        for j in range(2):
            want = Y @ thetas[j]
            np.testing.assert_allclose(tau[j], want, rtol=0, atol=1e-12 * np.abs(want).max())
            one, grad_one = np.zeros(n), np.zeros(P)
            kit.regressor_products(cm.python, q, dq, dqr, ddqr, thetas[j], s, one, grad_one)
            assert np.array_equal(one, tau[j]) and np.array_equal(grad_one, grad)
        want = Y.T @ s
        np.testing.assert_allclose(grad, want, rtol=0, atol=1e-12 * np.abs(want).max())


BRANCHED = """<mujoco><worldbody>
<body name="a" pos="0 0 0.1"><joint name="a1" axis="0 0 1"/><joint name="a2" axis="0 1 0"/>
  <inertial pos="0.01 0.02 0.1" mass="1.5" diaginertia="0.02 0.03 0.01"/>
  <body name="b" pos="0.1 0 0.3"><joint name="b1" axis="1 0 0"/>
    <inertial pos="0 0.02 0.1" mass="1.0" diaginertia="0.01 0.01 0.004"/>
    <body name="b_welded" pos="0 0 0.2"><inertial pos="0.03 0 0" mass="0.4" diaginertia="0.001 0.002 0.001"/></body>
  </body>
  <body name="c" pos="-0.1 0 0.3" quat="0.9 0.1 0.3 0.2"><joint name="c1" type="slide" axis="0 0 1"/>
    <inertial pos="0 0 0.05" mass="0.7" diaginertia="0.003 0.003 0.001"/></body>
</body></worldbody></mujoco>"""
"""A tree no arm file has: a body with two hinges (its first dof is no link's last), a welded child lumped into its
parent, and two branches off one body (the backward pass sums both)."""


def test_products_on_a_branched_tree_with_a_two_dof_body():
    import mujoco

    model = mujoco.MjModel.from_xml_string(BRANCHED)
    m = kit.PyModel(model, mujoco.MjData(model))
    n, P = model.nv, reg.n_parameters(model)
    assert n == 4 and P == 10 * 3 + 2 * n
    theta = kit.parameters(m)
    rng = np.random.default_rng(17)
    for q, dq, dqr, ddqr in _states(n, seed=9):
        Y = np.zeros((n, P))
        kit.regressor(m, q, dq, dq, ddqr, Y)
        d = mujoco.MjData(model)
        d.qpos[:], d.qvel[:], d.qacc[:] = q, dq, ddqr
        mujoco.mj_inverse(model, d)  # no armature, damping or constraint here: the rigid-body inverse dynamics
        np.testing.assert_allclose(Y @ theta, d.qfrc_inverse, rtol=0, atol=1e-9 * np.abs(d.qfrc_inverse).max())
        kit.regressor(m, q, dq, dqr, ddqr, Y)
        th, s = theta * rng.uniform(0.5, 1.5, P), rng.uniform(-1, 1, n)
        tau, grad = np.zeros(n), np.zeros(P)
        kit.regressor_products(m, q, dq, dqr, ddqr, th, s, tau, grad)
        np.testing.assert_allclose(tau, Y @ th, rtol=0, atol=1e-12 * np.abs(Y @ th).max())
        np.testing.assert_allclose(grad, Y.T @ s, rtol=0, atol=1e-12 * np.abs(Y.T @ s).max())


@njit
def _compiled_products(model, q, dq, dqr, ddqr, theta, s, tau, grad):  # type: ignore[no-untyped-def]
    kit.regressor_products(model, q, dq, dqr, ddqr, theta, s, tau, grad)


def test_compiled_products_are_the_python_products(arm):  # type: ignore[no-untyped-def]
    _, file, cm = arm
    n, P = file.n, reg.n_parameters(cm.model)
    rng = np.random.default_rng(13)
    for q, dq, dqr, ddqr in _states(n, seed=5, count=2):
        s = rng.uniform(-1, 1, n)
        for theta in (rng.uniform(-1, 1, P), rng.uniform(-1, 1, (3, P))):
            tau, grad = np.zeros(theta.shape[:-1] + (n,)), np.zeros(P)
            tau_c, grad_c = np.zeros_like(tau), np.zeros_like(grad)
            kit.regressor_products(cm.python, q, dq, dqr, ddqr, theta, s, tau, grad)
            _compiled_products(cm.handle, q, dq, dqr, ddqr, theta, s, tau_c, grad_c)
            assert np.array_equal(tau, tau_c) and np.array_equal(grad, grad_c)


def test_refuses_passive_forces_it_cannot_represent(arm) -> None:  # type: ignore[no-untyped-def]
    _, _, cm = arm
    if not reg.includes_damping():
        pytest.skip("the controller's model has no passive forces on this main")
    saved = cm.model.jnt_stiffness.copy()
    cm.model.jnt_stiffness[:] = 1.0
    try:
        with pytest.raises(ValueError, match="jnt_stiffness"):
            kit.parameters(cm.python)
    finally:
        cm.model.jnt_stiffness[:] = saved


def test_identifiable_combinations_along_the_study_reference(tmp_path_factory):  # type: ignore[no-untyped-def]
    """The rank of the regressor stacked along the adaptive study's reference (sin t on every joint of the iiwa14)
    is the rank of Pinocchio's regressor stacked at the same states (its joint-frame columns plus the armature and
    damping columns: a second source; an invertible frame change per link keeps the rank), and the same as at
    random states (the reference excites every combination any motion can). Link 1's mass is not identifiable by
    hand: joint 1's axis is vertical through link 1's origin, so a mass there neither moves nor feels gravity."""
    robot, file, cm = _arm(tmp_path_factory, "iiwa14")
    pm, pdata = build_pinocchio(robot, file)
    vi = pinocchio_indices(pm, file)
    n, P = file.n, reg.n_parameters(cm.model)
    ours, theirs = [], []
    for t in np.linspace(0.0, 20.0, 121):
        q, dq = np.full(n, np.sin(t)), np.full(n, np.cos(t))
        ours.append(_Y(cm, q, dq, dq, -q))
        v, a = np.zeros(pm.nv), np.zeros(pm.nv)
        v[vi], a[vi] = dq, -q
        Yp = pin.computeJointTorqueRegressor(pm, pdata, pinocchio_configuration(pm, file, q), v, a)[vi]
        theirs.append(np.hstack([Yp, np.diag(-q), np.diag(dq)]))
    rank, row, null = reg.identifiable(np.vstack(ours))
    rank_p, _, _ = reg.identifiable(np.vstack(theirs))
    assert rank == rank_p and 0 < rank < P and row.shape == (rank, P) and null.shape == (P - rank, P)
    rng = np.random.default_rng(5)
    random = []
    for _ in range(121):
        q, dq = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n)
        random.append(_Y(cm, q, dq, dq, rng.uniform(-3, 3, n)))
    assert reg.identifiable(np.vstack(random))[0] == rank
    e = np.zeros(P)
    e[0] = 1.0  # column 0: the first link's mass
    assert np.linalg.norm(row @ e) < 1e-9  # link 1's mass lies in the null space
