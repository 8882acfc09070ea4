"""What copying a law's inputs before each update and comparing them after it costs (issue 28), in isolation.

    nice python benchmarks/bench_input_copies.py

The loop's ``_law_inputs`` and ``_law_wrote`` (tvblf_cli/sim/loop.py) on the loop's (29, 7) work buffer and (6, 7)
envelope block, with ~0.3 us of unrelated arithmetic between the copy and the compare (a law runs there; without
it the compare reads what the copy just stored and the figure is inflated). Prints ns per update over the same loop
without them, minimum of 40 repeats of 100 000 updates (CPU time).
"""

from __future__ import annotations

import time

import numpy as np
from numba import njit

from tvblf_cli.sim import loop


@njit(inline="always")
def _busy(x):  # type: ignore[no-untyped-def]
    for _ in range(150):
        x = x * 0.9999999 + 1e-12
    return x


@njit(nogil=True)
def _without(work, env, steps):  # type: ignore[no-untyped-def]
    n = work.shape[1]
    x = 1.0
    for k in range(steps):
        work[loop.W_QM, k % n] += 1e-9
        x = _busy(x)
    return x


@njit(nogil=True)
def _with(work, env, steps):  # type: ignore[no-untyped-def]
    n = work.shape[1]
    x = 1.0
    for k in range(steps):
        work[loop.W_QM, k % n] += 1e-9
        loop._law_inputs(work, env, n)
        x = _busy(x)
        if loop._law_wrote(work, env, n):
            x += 1.0
    return x


def main() -> None:
    work = np.random.default_rng(0).random((loop.N_WORK_ROWS, 7))
    env = np.random.default_rng(1).random((6, 7))
    best: dict[str, float] = {}
    for f in (_without, _with):
        f(work, env, 10)
    for _ in range(40):
        for f in (_without, _with):
            t0 = time.process_time_ns()
            f(work, env, 100_000)
            best[f.__name__] = min(best.get(f.__name__, 1e18), (time.process_time_ns() - t0) / 100_000)
    print(f"without: {best['_without']:.1f} ns/update, with copy + compare: {best['_with']:.1f} ns/update "
          f"(+{best['_with'] - best['_without']:.1f} ns)")


if __name__ == "__main__":
    main()
