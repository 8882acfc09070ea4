"""The regressor's cost on the iiwa14 beside the inverse dynamics it replaces (issue 27: at most 2x mj_rne): the
dense Y, and the two products an adaptive law needs (Y theta, Y^T s) computed without it.

What is compared. Both kit.regressor and kit.inverse_dynamics first run the same shared kinematics (mj_kinematics,
mj_comPos, mj_comVel at (q, dq): frames, com-frame dof axes cdof, cdof_dot and body velocities cvel); a law that
calls either pays those once. The fair ratio is therefore each one's *own* work over that shared state:

- ``shared``: mj_kinematics + mj_comPos + mj_comVel (with qpos, qvel written);
- ``mj_rne``: mj_rne alone (flg_acc = 1) on the shared state: the function the issue names;
- ``regressor_own``: kit.regressor_at_kinematics, the regressor's own work on the same state (7 x 84 entries);
- ``products_own``: kit.regressor_products_at_kinematics, Y theta and Y^T s in O(n) without Y (what slotine_li
  uses) on the same state;
- ``dense_products_own``: the same two products through the dense Y (its own work, then the two dense products);
- ``inverse_dynamics``, ``regressor``, ``products``: kit.inverse_dynamics, kit.regressor and kit.regressor_products
  whole, as a law calls them.

Each case is a compiled loop of CALLS calls; the cases are timed interleaved (A, B, C, ...) REPEATS times in one
process, by the thread's CPU time (time.thread_time: a shared machine's time slicing does not count), and the
median per call reported. Absolute values depend on the machine and its load; the ratios are the result.

    PYTHONPATH=. nice python benchmarks/bench_regressor.py
"""

from __future__ import annotations

import time

import numpy as np
from numba import carray, njit

from tvblf_cli.engine import mjc
from tvblf_cli.laws import kit
from tvblf_cli.laws import model_based as mb
from tvblf_cli.laws import regressor as reg
from tvblf_cli.laws.door import Arm, build_model
from tvblf_cli.robots.model import DEFAULT_ARM

CALLS = 5000
REPEATS = 41


@njit
def _set_state(model, q, dq):  # type: ignore[no-untyped-def]
    n = q.shape[0]
    qpos = carray(mjc.float_ptr(model.addrs[mb.I_QPOS]), n)
    qvel = carray(mjc.float_ptr(model.addrs[mb.I_QVEL]), n)
    qacc = carray(mjc.float_ptr(model.addrs[mb.I_QACC]), n)
    for i in range(n):
        qpos[i] = q[i]
        qvel[i] = dq[i]
        qacc[i] = dq[i]


@njit
def _shared(model, q, dq, calls):  # type: ignore[no-untyped-def]
    for _ in range(calls):
        _set_state(model, q, dq)
        mjc.call_md(model.fn[mjc.MJ_KINEMATICS], model.mp, model.dp)
        mjc.call_md(model.fn[mjc.MJ_COMPOS], model.mp, model.dp)
        mjc.call_md(model.fn[mjc.MJ_COMVEL], model.mp, model.dp)
    return 0.0


@njit
def _rne(model, calls):  # type: ignore[no-untyped-def]
    for _ in range(calls):
        mjc.call_md_i_p(model.fn[mjc.MJ_RNE], model.mp, model.dp, 1, model.addrs[mb.I_QFRC_INVERSE])
    return 0.0


@njit
def _regressor_own(model, dq, Y, calls):  # type: ignore[no-untyped-def]
    for _ in range(calls):
        kit.regressor_at_kinematics(model, dq, dq, Y)
    return Y[0, 0]


@njit
def _products_own(model, dq, theta, s, tau, grad, calls):  # type: ignore[no-untyped-def]
    for _ in range(calls):
        kit.regressor_products_at_kinematics(model, dq, dq, theta, s, tau, grad)
    return tau[0] + grad[0]


@njit
def _dense_products_own(model, dq, theta, s, Y, tau, grad, calls):  # type: ignore[no-untyped-def]
    """What slotine_li did before kit.regressor_products: the dense Y, then Y theta and Y^T s."""
    n, P = Y.shape
    for _ in range(calls):
        kit.regressor_at_kinematics(model, dq, dq, Y)
        for i in range(n):
            acc = 0.0
            for c in range(P):
                acc += Y[i, c] * theta[c]
            tau[i] = acc
        for c in range(P):
            g = 0.0
            for i in range(n):
                g += Y[i, c] * s[i]
            grad[c] = g
    return tau[0] + grad[0]


@njit
def _products(model, q, dq, theta, s, tau, grad, calls):  # type: ignore[no-untyped-def]
    for _ in range(calls):
        kit.regressor_products(model, q, dq, dq, dq, theta, s, tau, grad)
    return tau[0] + grad[0]


@njit
def _inverse_dynamics(model, q, dq, tau, calls):  # type: ignore[no-untyped-def]
    for _ in range(calls):
        kit.inverse_dynamics(model, q, dq, dq, tau)
    return tau[0]


@njit
def _regressor(model, q, dq, Y, calls):  # type: ignore[no-untyped-def]
    for _ in range(calls):
        kit.regressor(model, q, dq, dq, dq, Y)
    return Y[0, 0]


def main() -> None:
    arm = Arm(7, tuple(f"joint{i}" for i in range(1, 8)), "iiwa14", DEFAULT_ARM)
    cm = build_model(arm, None)
    h = cm.handle
    rng = np.random.default_rng(0)
    q, dq = rng.uniform(-1, 1, 7), rng.uniform(-1, 1, 7)
    P = reg.n_parameters(cm.model)
    Y, tau = np.zeros((7, P)), np.zeros(7)
    theta, s = kit.parameters(cm.python) * rng.uniform(0.5, 1.5, P), rng.uniform(-1, 1, 7)
    tau_p, grad_p, tau_d, grad_d = np.zeros(7), np.zeros(P), np.zeros(7), np.zeros(P)
    # the own-work cases run on the state the shared case leaves (the same q, dq every call)
    cases = {"shared": lambda c: _shared(h, q, dq, c),
             "mj_rne": lambda c: _rne(h, c),
             "regressor_own": lambda c: _regressor_own(h, dq, Y, c),
             "products_own": lambda c: _products_own(h, dq, theta, s, tau_p, grad_p, c),
             "dense_products_own": lambda c: _dense_products_own(h, dq, theta, s, Y, tau_d, grad_d, c),
             "inverse_dynamics": lambda c: _inverse_dynamics(h, q, dq, tau, c),
             "regressor": lambda c: _regressor(h, q, dq, Y, c),
             "products": lambda c: _products(h, q, dq, theta, s, tau_p, grad_p, c)}
    for f in cases.values():
        f(10)  # compile
    _shared(h, q, dq, 1)
    Y_check = np.zeros_like(Y)
    kit.regressor(cm.python, q, dq, dq, dq, Y_check)
    _regressor_own(h, dq, Y, 1)
    assert np.array_equal(Y, Y_check)  # the own-work case computes the real thing
    _products_own(h, dq, theta, s, tau_p, grad_p, 1)
    Yt, Ys = Y_check @ theta, Y_check.T @ s
    assert np.abs(tau_p - Yt).max() <= 1e-12 * np.abs(Yt).max()  # the products are Y's, to rounding
    assert np.abs(grad_p - Ys).max() <= 1e-12 * np.abs(Ys).max()
    times: dict[str, list[float]] = {k: [] for k in cases}
    for _ in range(REPEATS):
        for name, f in cases.items():
            if name in ("mj_rne", "regressor_own", "products_own", "dense_products_own"):
                _shared(h, q, dq, 1)
            t0 = time.thread_time()
            f(CALLS)
            times[name].append((time.thread_time() - t0) / CALLS * 1e6)
    med = {k: float(np.median(v)) for k, v in times.items()}
    for k, v in med.items():
        print(f"{k:18s} {v:7.3f} us per call (median of {REPEATS} x {CALLS}, thread CPU time)")
    print(f"regressor_own / mj_rne          = {med['regressor_own'] / med['mj_rne']:.2f}   (the issue's ratio)")
    print(f"regressor / inverse_dynamics    = {med['regressor'] / med['inverse_dynamics']:.2f}   (as a law calls them)")
    print(f"products_own / mj_rne           = {med['products_own'] / med['mj_rne']:.2f}   (Y theta and Y^T s in O(n): "
          "what slotine_li uses)")
    print(f"dense_products_own / mj_rne     = {med['dense_products_own'] / med['mj_rne']:.2f}   (the same two "
          "products through the dense Y)")
    print(f"products / inverse_dynamics     = {med['products'] / med['inverse_dynamics']:.2f}   (as a law calls them)")


if __name__ == "__main__":
    main()
