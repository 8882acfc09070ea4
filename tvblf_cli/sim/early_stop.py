"""Ending a run early when it has already lost: ``simulation.stop_outside_envelope`` (tvblf tune's early stop of
hopeless trials, docs/tuning.md).

A row sink (:data:`tvblf_cli.logs.writer.RowSink`) watches the logged rows as they stream: the driver asks it
between chunks whether to stop. It lives outside the compiled loop, so the loop and every log without the option
stay exactly as they were; the price is that the run ends at the next chunk boundary (at most
``CHUNK_STEPS * log_every`` steps after the exit), not at the exit itself.
"""

from __future__ import annotations

import numpy as np


class EnvelopeExit:
    """Sees every logged row; :meth:`reason` says, once a joint that has been inside the envelope is outside it,
    where and when (a joint that starts outside, which ``robot.initial.outside_envelope: allow`` permits, is
    watched only from when it first enters)."""

    def __init__(self, n: int) -> None:
        self.entered = np.zeros(n, dtype=bool)
        self.exit: tuple[int, float] | None = None

    def __call__(self, views: dict[str, np.ndarray], r0: int, r1: int) -> None:
        if self.exit is not None or r1 <= r0:
            return
        q = views["state/q"][r0:r1]
        inside = (q >= views["envelope/lower"][r0:r1]) & (q <= views["envelope/upper"][r0:r1])
        # a row is an exit when the joint is outside and was inside at some earlier row (this chunk or before)
        entered = np.logical_or.accumulate(inside, axis=0) | self.entered
        seen_before = np.vstack([self.entered[None, :], entered[:-1]])
        bad = ~inside & seen_before
        self.entered = entered[-1]
        if bad.any():
            row, joint = np.argwhere(bad)[0]
            self.exit = (int(joint), float(views["time"][r0 + row]))

    def reason(self) -> str | None:
        if self.exit is None:
            return None
        joint, t = self.exit
        return f"joint {joint + 1} left the envelope at t = {t:.6g} s (simulation.stop_outside_envelope)"
