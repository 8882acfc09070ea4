"""Metrics computed from logs alone (formulas and the reasons for them in docs/metrics.md).

Every metric is one value per joint. :func:`all_metrics` is the aggregate API used by ``tvblf compare``,
``tvblf reproduce`` and sweeps; its keys and units are listed in :data:`METRICS` and never change meaning.
The building blocks (:func:`total_variation_rate`, :func:`hf_power`, :func:`zero_crossing_rate`, ...) take plain
time-major arrays, so they are tested on synthetic signals with known answers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tvblf_cli.logs import RunLog


@dataclass(frozen=True)
class MetricInfo:
    group: str
    unit: str
    text: str


METRICS: dict[str, MetricInfo] = {
    "rms_e1": MetricInfo("tracking", "rad", "RMS of e1 = q - q_d"),
    "max_e1": MetricInfo("tracking", "rad", "max |e1|"),
    "rms_de1": MetricInfo("tracking", "rad/s", "RMS of de1 = dq - dq_d"),
    "min_margin": MetricInfo("constraint", "rad", "min distance of q to the nearer envelope edge (< 0: violated)"),
    "violations": MetricInfo("constraint", "count", "number of separate intervals with q outside the envelope"),
    "violation_time": MetricInfo("constraint", "s", "total time with q outside the envelope"),
    "max_band_use": MetricInfo("constraint", "1", "largest share of the band used: e1/k_b above the reference, "
                               "-e1/k_a below (1 = on the edge, > 1 outside)"),
    "near_edge_time": MetricInfo("constraint", "s", "total time with the band use >= NEAR_EDGE (0.9)"),
    "tv_tau": MetricInfo("chattering", "N m/s", "total variation of the applied torque per second"),
    "hf_tau": MetricInfo("chattering", "(N m)^2", "mean-square torque above the cut-off frequency"),
    "hf_ddq": MetricInfo("chattering", "(rad/s^2)^2", "mean-square joint acceleration above the cut-off frequency"),
    "zcr_dde1": MetricInfo("chattering", "1/s", "sign changes per second of the acceleration error ddq - ddq_d"),
    "effort": MetricInfo("effort", "N^2 m^2 s", "integral of tau^2 dt"),
    "peak_tau": MetricInfo("effort", "N m", "max |tau|"),
    "sat_fraction": MetricInfo("effort", "1", "fraction of time with |tau| at the torque limit"),
    "rms_n_err": MetricInfo("estimation", "N m", "RMS of n_hat - n_true (NaN for laws without an estimate)"),
    "rms_n_true": MetricInfo("estimation", "N m", "RMS of n_true, the scale rms_n_err is judged against"),
    "fit_ratio": MetricInfo("estimation", "1", "rms_n_err / rms_n_true: 1 = nothing learned, 0 = a perfect fit"),
    "param_err": MetricInfo("estimation", "1", "relative error of the law's physical-parameter estimate per link "
                            "at the window's end (controller/param_err; NaN for laws without one)"),
    "rms_y_err": MetricInfo("estimation", "N m", "RMS of the torque the parameter estimate gets wrong, "
                            "Y (a_hat - theta) (controller/y_err; NaN for laws without one)"),
}
"""Every key of :func:`all_metrics`, in display order, with its group, unit and one-line meaning."""

METRIC_DATASETS = (
    "time", "state/q", "state/dq", "state/ddq", "reference/q", "reference/dq", "reference/ddq", "envelope/lower",
    "envelope/upper", "control/tau", "estimate/n_hat", "estimate/n_true",
)
"""The datasets :func:`all_metrics` reads (with the attribute ``torque_limits``)."""

CONSTRAINT_METRICS = ("min_margin", "violations", "violation_time", "max_band_use", "near_edge_time")
"""Computed over the whole log; every other metric over t >= after."""


def worst_joint(metric: str) -> str:
    """How the joint that speaks for a run in tables and plots is picked: the worst one. For a margin
    (``min_margin``: negative means violated) that is the smallest value ("min"); for every other metric tvblf
    computes (errors, band use, effort, chattering) the largest ("max")."""
    return "min" if metric.startswith("min") or "margin" in metric else "max"


# ----------------------------------------------------------------------------------------------------------------
# Windows and basic signals


def window(log: RunLog, after: float = 0.0, until: float | None = None) -> np.ndarray:
    """Boolean mask of the rows with after <= t (<= until)."""
    t = log.time
    mask = t >= after - 1e-12
    if until is not None:
        mask &= t <= until + 1e-12
    return mask


def restrict(log: RunLog, start: float, end: float | None = None) -> RunLog:
    """A copy of ``log`` holding only the rows with start <= t <= end (attributes shared)."""
    mask = window(log, start, end)
    return RunLog(log.path, log.attrs, {k: v[mask] for k, v in log.data.items()}, log.dataset_attrs)


def position_error(log: RunLog) -> np.ndarray:
    """e1 = q - q_d, (T, n) in rad."""
    return log["state/q"] - log["reference/q"]


def velocity_error(log: RunLog) -> np.ndarray:
    """de1 = dq - dq_d, (T, n) in rad/s."""
    return log["state/dq"] - log["reference/dq"]


def acceleration_error(log: RunLog) -> np.ndarray:
    """dde1 = ddq - ddq_d, (T, n) in rad/s^2."""
    return log["state/ddq"] - log["reference/ddq"]


def rms(x: np.ndarray) -> np.ndarray:
    """Root mean square over time (axis 0); NaN for an empty window."""
    if x.shape[0] == 0:
        return np.full(x.shape[1:], np.nan)
    return np.sqrt(np.mean(np.square(x), axis=0))


def learning_curve(time: np.ndarray, e1: np.ndarray, n_hat: np.ndarray, n_true: np.ndarray,
                   span: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """RMS |e1| and the fit ratio RMS(n_hat - n_true)/RMS(n_true) over consecutive windows of ``span`` seconds
    from the first row (a reference period: each window then sees the same task). Only whole windows count.

    Returns (window end times (K,), rms_e1 (K, n), fit (K, n)); K = 0 when the run is shorter than one window.
    """
    if len(time) == 0 or not span > 0:
        n = e1.shape[1] if e1.ndim == 2 else 0
        return np.zeros(0), np.zeros((0, n)), np.zeros((0, n))
    k = np.floor((time - time[0]) / span + 1e-9).astype(np.int64)
    step = float(np.median(np.diff(time))) if len(time) > 1 else 0.0
    whole = int(np.floor((time[-1] - time[0] + step) / span + 1e-9))
    ends, err, fit = [], [], []
    for i in range(whole):
        rows = k == i
        ends.append(time[0] + (i + 1) * span)
        err.append(rms(e1[rows]))
        with np.errstate(divide="ignore", invalid="ignore"):
            fit.append(rms(n_hat[rows] - n_true[rows]) / rms(n_true[rows]))
    n = e1.shape[1]
    return (np.array(ends), np.array(err).reshape(-1, n), np.array(fit).reshape(-1, n))


def max_abs(x: np.ndarray) -> np.ndarray:
    if x.shape[0] == 0:
        return np.full(x.shape[1:], np.nan)
    return np.max(np.abs(x), axis=0)


def sample_period(t: np.ndarray) -> float:
    """The log's row spacing (s): the median time step, NaN with fewer than two rows."""
    if len(t) < 2:
        return float("nan")
    return float(np.median(np.diff(t)))


def constraint_margin(log: RunLog) -> np.ndarray:
    """Signed distance of q to the nearer envelope edge, (T, n) in rad: negative means the constraint is violated."""
    q = log["state/q"]
    return np.minimum(q - log["envelope/lower"], log["envelope/upper"] - q)


def band_use(log: RunLog) -> np.ndarray:
    """How far into its band e1 = q - q_d has gone, (T, n): e1/k_b when e1 >= 0, -e1/k_a below, with
    k_a = q_d - lower and k_b = upper - q_d. 0 on the reference, 1 on an edge, > 1 outside. Unlike the margin (rad)
    it compares a 1 mrad band with a 3 rad one, and it says which law crowds its edge."""
    e1 = position_error(log)
    k_a = log["reference/q"] - log["envelope/lower"]
    k_b = log["envelope/upper"] - log["reference/q"]
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(e1 >= 0.0, e1 / k_b, -e1 / k_a)


NEAR_EDGE = 0.9
"""A joint is near its edge when it uses at least 90 % of its band on that side."""


# ----------------------------------------------------------------------------------------------------------------
# Signal metrics on (T, n) arrays sampled every dt seconds


def violation_stats(margin: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """(number of separate violation intervals, total violated time) per column of a (T, n) margin.

    A NaN margin (a NaN position) counts as outside: nothing shows the joint inside its envelope there."""
    bad = ~(margin >= 0.0)
    if bad.shape[0] == 0:
        nan = np.full(bad.shape[1:], np.nan)
        return nan, nan
    starts = bad[0].astype(np.int64) + np.sum(bad[1:] & ~bad[:-1], axis=0)
    return starts.astype(np.float64), np.sum(bad, axis=0) * dt


def total_variation_rate(x: np.ndarray, dt: float) -> np.ndarray:
    """sum_k |x[k+1] - x[k]| / ((T - 1) dt): how far the signal travels per second (units of x per s)."""
    if x.shape[0] < 2:
        return np.full(x.shape[1:], np.nan)
    return np.sum(np.abs(np.diff(x, axis=0)), axis=0) / ((x.shape[0] - 1) * dt)


def detrend(x: np.ndarray) -> np.ndarray:
    """x minus its least-squares straight line, per column."""
    T = x.shape[0]
    s = np.arange(T, dtype=np.float64) - (T - 1) / 2.0
    mean = x.mean(axis=0)
    slope = (s @ (x - mean)) / max(float(s @ s), 1e-300)
    return x - mean - np.outer(s, slope)


def power_spectrum(x: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """One-sided power spectrum of the detrended, Hann-windowed signal: (frequencies in Hz, (F, n) power).

    Normalised so that the powers sum to the signal's mean square (Parseval), corrected for the window's mean
    square: a stationary tone of amplitude A contributes A^2/2, wherever it falls between the bins.
    """
    T = x.shape[0]
    w = np.hanning(T) if T > 2 else np.ones(T)
    y = detrend(x) * w[:, None]
    Y = np.fft.rfft(y, axis=0)
    f = np.fft.rfftfreq(T, dt)
    weight = np.full(len(f), 2.0)
    weight[0] = 1.0
    if T % 2 == 0:
        weight[-1] = 1.0
    P = weight[:, None] * np.abs(Y) ** 2 / (T * T * np.mean(w * w))
    return f, P


def hf_power(x: np.ndarray, dt: float, cutoff_hz: float) -> np.ndarray:
    """Mean-square power of x above cutoff_hz (units of x squared), from :func:`power_spectrum`."""
    if x.shape[0] < 4:
        return np.full(x.shape[1:], np.nan)
    f, P = power_spectrum(x, dt)
    return np.sum(P[f > cutoff_hz], axis=0)


def zero_crossing_rate(x: np.ndarray, dt: float) -> np.ndarray:
    """Sign changes per second, per column. Exact zeros are skipped (a touch of zero is not a crossing)."""
    T = x.shape[0]
    out = np.full(x.shape[1:], np.nan)
    if T < 2:
        return out
    duration = (T - 1) * dt
    for j in range(x.shape[1]):
        s = np.sign(x[:, j])
        s = s[s != 0]
        out[j] = np.count_nonzero(s[1:] != s[:-1]) / duration
    return out


def effort(tau: np.ndarray, dt: float) -> np.ndarray:
    """sum_k tau_k^2 dt: the integral of tau^2 for a zero-order-held torque logged every dt."""
    return np.sum(np.square(tau), axis=0) * dt


def saturation_fraction(tau: np.ndarray, limits: np.ndarray) -> np.ndarray:
    """Fraction of samples with |tau| at (or beyond) its limit; 0 for unlimited joints."""
    if tau.shape[0] == 0:
        return np.full(tau.shape[1:], np.nan)
    lim = np.asarray(limits, dtype=np.float64)
    at = np.abs(tau) >= lim * (1.0 - 1e-12)
    at &= np.isfinite(lim)
    return np.mean(at, axis=0)


# ----------------------------------------------------------------------------------------------------------------
# Aggregates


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


def torque_limits(log: RunLog) -> np.ndarray:
    """The per-joint torque limits the run clipped to (log attribute ``torque_limits``; +inf if absent)."""
    n = log["control/tau"].shape[1]
    raw = log.attrs.get("torque_limits")
    if raw is None:
        return np.full(n, np.inf)
    return np.broadcast_to(np.asarray(raw, dtype=np.float64), (n,)).copy()


def all_metrics(log: RunLog, after: float = 1.0, cutoff_hz: float = 10.0) -> dict[str, np.ndarray]:
    """Every metric of :data:`METRICS`, each of shape (n_joints,).

    The constraint metrics cover the whole log; all others the rows with t >= ``after`` (the steady state: the
    initial transient would dominate them). Chattering uses ``cutoff_hz`` as the edge of "high frequency".
    A metric with no rows to work on is NaN.
    """
    t_all = log.time
    dt = sample_period(t_all)
    margin = constraint_margin(log)
    n = margin.shape[1]
    count, duration = violation_stats(margin, dt)
    use = band_use(log)
    out: dict[str, np.ndarray] = {
        "min_margin": np.min(margin, axis=0) if margin.shape[0] else np.full(n, np.nan),
        "violations": count,
        "violation_time": duration,
        "max_band_use": np.max(use, axis=0) if use.shape[0] else np.full(n, np.nan),
        "near_edge_time": np.sum(use >= NEAR_EDGE, axis=0) * dt if use.shape[0] else np.full(n, np.nan),
    }
    mask = window(log, after)
    e1 = position_error(log)[mask]
    de1 = velocity_error(log)[mask]
    tau = log["control/tau"][mask]
    nan = np.full(n, np.nan)
    empty = e1.shape[0] == 0
    out["rms_e1"] = rms(e1)
    out["max_e1"] = max_abs(e1)
    out["rms_de1"] = rms(de1)
    out["tv_tau"] = total_variation_rate(tau, dt)
    out["hf_tau"] = hf_power(tau, dt, cutoff_hz)
    out["hf_ddq"] = hf_power(log["state/ddq"][mask], dt, cutoff_hz)
    out["zcr_dde1"] = zero_crossing_rate(acceleration_error(log)[mask], dt)
    out["effort"] = nan.copy() if empty else effort(tau, dt)
    out["peak_tau"] = max_abs(tau)
    out["sat_fraction"] = saturation_fraction(tau, torque_limits(log))
    n_true = log["estimate/n_true"][mask]
    out["rms_n_err"] = rms(log["estimate/n_hat"][mask] - n_true)
    out["rms_n_true"] = rms(n_true)
    with np.errstate(divide="ignore", invalid="ignore"):  # NaN for laws without an estimate, inf for N = 0
        out["fit_ratio"] = np.asarray(out["rms_n_err"]) / np.asarray(out["rms_n_true"])
    # physical-parameter laws (slotine_li): their own signals, when the log has them
    param_err = log.data.get("controller/param_err")
    out["param_err"] = param_err[mask][-1] if param_err is not None and not empty else nan.copy()
    y_err = log.data.get("controller/y_err")
    out["rms_y_err"] = rms(y_err[mask]) if y_err is not None else nan.copy()
    return {name: np.asarray(out[name], dtype=np.float64) for name in METRICS}


# ----------------------------------------------------------------------------------------------------------------
# Task space: the flange (one value per run, not per joint)

TASK_METRICS: dict[str, MetricInfo] = {
    "rms_pos_err": MetricInfo("task", "m", "RMS of the flange position error |p - p_d| (world frame)"),
    "max_pos_err": MetricInfo("task", "m", "max flange position error |p - p_d|"),
    "rms_rot_err": MetricInfo("task", "rad", "RMS of the flange orientation error (angle of R_d^T R)"),
    "max_rot_err": MetricInfo("task", "rad", "max flange orientation error"),
    "min_task_margin": MetricInfo("task", "m", "min distance of the flange inside envelope.task (< 0: outside; "
                                  "NaN without one)"),
    "task_violation_time": MetricInfo("task", "s", "total time with the flange outside envelope.task"),
}
"""Every key of :func:`task_metrics`: one value per run, from the log's task/ group (the flange's pose)."""

TASK_DATASETS = ("task/position_error", "task/orientation_error")
"""What :func:`task_metrics` reads (and task/margin when the log has it); logs written before the task/ group
existed have none: every task metric is then NaN."""


def task_metrics(log: RunLog, after: float = 1.0) -> dict[str, float]:
    """Every metric of :data:`TASK_METRICS`. Errors over t >= ``after`` (as the per-joint tracking metrics),
    the task envelope's margin over the whole log (as the joint envelope's)."""
    out = {name: float("nan") for name in TASK_METRICS}
    if "task/position_error" not in log.data:
        return out
    mask = window(log, after)
    for key, name in (("pos", "task/position_error"), ("rot", "task/orientation_error")):
        e = log[name][mask]
        if e.shape[0]:
            out[f"rms_{key}_err"] = float(np.sqrt(np.mean(np.square(e))))
            out[f"max_{key}_err"] = float(np.max(np.abs(e)))
    if "task/margin" in log.data and log["task/margin"].shape[0]:
        margin = log["task/margin"]
        out["min_task_margin"] = float(np.min(margin))
        out["task_violation_time"] = float(np.sum(margin < 0.0) * sample_period(log.time))
    return out
