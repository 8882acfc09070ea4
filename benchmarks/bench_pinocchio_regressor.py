"""A second source for the regressor's cost ratio (issue 27): Pinocchio's computeJointTorqueRegressor against its
own rnea on the same iiwa14 file, both called from Python with the same arguments (each computes its own
kinematics, so this is the whole-call ratio). Thread CPU time, best of 7 blocks of 20 000 calls, three rounds;
the empty call's cost is printed so the binding overhead can be taken off both.

    PYTHONPATH=. nice python benchmarks/bench_pinocchio_regressor.py
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pinocchio as pin

ARM = Path(__file__).resolve().parents[1] / "tvblf_cli" / "robots" / "arms" / "iiwa14.xml"
CALLS = 20_000


def _best(fn, model, data, q, v, a) -> float:  # type: ignore[no-untyped-def]
    best = float("inf")
    for _ in range(7):
        t0 = time.thread_time()
        for _ in range(CALLS):
            fn(model, data, q, v, a)
        best = min(best, (time.thread_time() - t0) / CALLS)
    return best


def main() -> None:
    model = pin.buildModelFromMJCF(str(ARM))
    data = model.createData()
    rng = np.random.default_rng(0)
    q, v, a = (rng.uniform(-1.0, 1.0, model.nv) for _ in range(3))
    cases = {"empty call": lambda m, d, q, v, a: None, "rnea": pin.rnea,
             "computeJointTorqueRegressor": pin.computeJointTorqueRegressor}
    times: dict[str, list[float]] = {k: [] for k in cases}
    for _ in range(3):  # interleaved rounds
        for name, fn in cases.items():
            times[name].append(_best(fn, model, data, q, v, a))
    med = {k: float(np.median(v)) for k, v in times.items()}
    for name, t in med.items():
        print(f"{name:>28}: {t * 1e6:7.3f} us")
    over = med["empty call"]
    raw = med["computeJointTorqueRegressor"] / med["rnea"]
    print(f"regressor / rnea: {raw:.2f} as called; the empty call's cost taken off both: "
          f"{(med['computeJointTorqueRegressor'] - over) / (med['rnea'] - over):.2f}")


if __name__ == "__main__":
    main()
