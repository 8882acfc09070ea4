"""Metrics computed from logs alone (formulas in docs/metrics.md).

Every function takes arrays from a :class:`~tvblf_cli.logio.RunLog` and returns one value per joint.
"""

from __future__ import annotations

import numpy as np

from tvblf_cli.logio import RunLog


def window(log: RunLog, after: float = 0.0, until: float | None = None) -> np.ndarray:
    """Boolean mask of the rows with after <= t (<= until)."""
    t = log.time
    mask = t >= after - 1e-12
    if until is not None:
        mask &= t <= until + 1e-12
    return mask


def position_error(log: RunLog) -> np.ndarray:
    """e1 = q - q_d, (T, n) in rad."""
    return log["state/q"] - log["reference/q"]


def rms(x: np.ndarray) -> np.ndarray:
    """Root mean square over time (axis 0); NaN for an empty window."""
    if x.shape[0] == 0:
        return np.full(x.shape[1:], np.nan)
    return np.sqrt(np.mean(np.square(x), axis=0))


def max_abs(x: np.ndarray) -> np.ndarray:
    if x.shape[0] == 0:
        return np.full(x.shape[1:], np.nan)
    return np.max(np.abs(x), axis=0)


def constraint_margin(log: RunLog) -> np.ndarray:
    """Signed distance of q to the nearer envelope edge, (T, n) in rad: negative means the constraint is violated."""
    q = log["state/q"]
    return np.minimum(q - log["envelope/lower"], log["envelope/upper"] - q)


def run_summary(log: RunLog, after: float = 1.0) -> dict[str, np.ndarray]:
    """The per-joint summary printed by ``tvblf run``."""
    mask = window(log, after)
    e1 = position_error(log)[mask]
    return {
        "rms_e1": rms(e1),
        "max_e1": max_abs(e1),
        "min_margin": np.min(constraint_margin(log), axis=0) if len(log.time) else np.full(e1.shape[1], np.nan),
        "max_tau": max_abs(log["control/tau"]),
    }
