"""The regressor's cost on the iiwa14 beside the inverse dynamics it replaces (issue 27: at most 2x mj_rne).

Three compiled loops of CALLS calls each, timed in one process, interleaved (A, B, C, A, B, C, ...) REPEATS times,
and the median per call reported, so that shared-machine load hits them alike (run it under ``nice``):

- ``regressor``: kit.regressor (mj_kinematics + the two-velocity RNEA regressor, 7 x 84 entries);
- ``inverse_dynamics``: kit.inverse_dynamics (mj_kinematics, mj_comPos, mj_comVel, mj_rne: what computed torque
  calls every update);
- ``mj_rne``: mj_rne alone on already computed kinematics (the function the issue names).

    PYTHONPATH=. nice python benchmarks/bench_regressor.py
"""

from __future__ import annotations

import time

import numpy as np
from numba import njit

from tvblf_cli.engine import mjc
from tvblf_cli.laws import kit
from tvblf_cli.laws import model_based as mb
from tvblf_cli.laws import regressor as reg
from tvblf_cli.laws.door import Arm, build_model
from tvblf_cli.robots.model import DEFAULT_ARM

CALLS = 20000
REPEATS = 15


@njit
def _regressor(model, q, dq, Y, calls):  # type: ignore[no-untyped-def]
    for k in range(calls):
        q[0] = 1e-6 * k
        kit.regressor(model, q, dq, dq, dq, Y)
    return Y[0, 0]


@njit
def _inverse_dynamics(model, q, dq, tau, calls):  # type: ignore[no-untyped-def]
    for k in range(calls):
        q[0] = 1e-6 * k
        kit.inverse_dynamics(model, q, dq, dq, tau)
    return tau[0]


@njit
def _rne(model, calls):  # type: ignore[no-untyped-def]
    for _ in range(calls):
        mjc.call_md_i_p(model.fn[mjc.MJ_RNE], model.mp, model.dp, 1, model.addrs[mb.I_QFRC_INVERSE])
    return 0.0


def main() -> None:
    arm = Arm(7, tuple(f"joint{i}" for i in range(1, 8)), "iiwa14", DEFAULT_ARM)
    cm = build_model(arm, None)
    h = cm.handle
    rng = np.random.default_rng(0)
    q, dq = rng.uniform(-1, 1, 7), rng.uniform(-1, 1, 7)
    Y, tau = np.zeros((7, reg.n_parameters(cm.model))), np.zeros(7)
    kit.inverse_dynamics(cm.python, q, dq, dq, tau)  # leaves the kinematics in place for the bare mj_rne loop
    cases = {"regressor": lambda c: _regressor(h, q, dq, Y, c),
             "inverse_dynamics": lambda c: _inverse_dynamics(h, q, dq, tau, c),
             "mj_rne": lambda c: _rne(h, c)}
    for f in cases.values():
        f(10)  # compile
    times: dict[str, list[float]] = {k: [] for k in cases}
    for _ in range(REPEATS):
        for name, f in cases.items():
            t0 = time.perf_counter()
            f(CALLS)
            times[name].append((time.perf_counter() - t0) / CALLS * 1e6)
    med = {k: float(np.median(v)) for k, v in times.items()}
    for k, v in med.items():
        print(f"{k:18s} {v:7.3f} us per call (median of {REPEATS} x {CALLS})")
    print(f"regressor / mj_rne           = {med['regressor'] / med['mj_rne']:.2f}")
    print(f"regressor / inverse_dynamics = {med['regressor'] / med['inverse_dynamics']:.2f}")


if __name__ == "__main__":
    main()
