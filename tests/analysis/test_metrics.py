"""Metric functions on synthetic signals with known answers, and all_metrics on a synthetic log."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tvblf_cli.analysis import metrics
from tvblf_cli.logs import REQUIRED_DATASETS, RunLog

DT = 1e-3


def _t(duration, dt=DT):
    return np.arange(int(round(duration / dt)) + 1) * dt


def test_rms_of_a_pure_sine_over_whole_periods():
    t = _t(2.0)[:-1]  # 2000 samples = 10 whole periods of 5 Hz
    x = 3.0 * np.sin(2 * np.pi * 5.0 * t + 0.3)
    assert metrics.rms(x[:, None])[0] == pytest.approx(3.0 / np.sqrt(2), rel=1e-12)
    # the sampled peak misses the true one by at most half a sample: 1 - cos(2 pi 5 Hz dt / 2) = 1.2e-4
    assert metrics.max_abs(x[:, None])[0] == pytest.approx(3.0, rel=1.3e-4)


def test_total_variation_of_a_square_wave():
    """+-A switching every 100 samples for 2 s: 20 jumps of 2A, i.e. 4 A f per second with f = 5 Hz."""
    k = np.arange(2001)
    A = 2.5
    x = np.where((k // 100) % 2 == 0, A, -A).astype(float)
    assert metrics.total_variation_rate(x[:, None], DT)[0] == pytest.approx(4 * A * 5.0, rel=1e-12)
    # a constant has none, a ramp travels exactly its slope per second
    assert metrics.total_variation_rate(np.ones((100, 1)), DT)[0] == 0.0
    assert metrics.total_variation_rate((7.0 * _t(1.0))[:, None], DT)[0] == pytest.approx(7.0, rel=1e-12)


@pytest.mark.parametrize("freq", [37.3, 120.0, 400.1])
def test_tone_above_the_cutoff_keeps_its_power(freq):
    """A stationary tone of amplitude A has mean square A^2/2; the window correction keeps that between bins."""
    t = _t(19.0)
    A = 0.7
    x = A * np.sin(2 * np.pi * freq * t + 1.0)
    assert metrics.hf_power(x[:, None], DT, 10.0)[0] == pytest.approx(A ** 2 / 2, rel=1e-3)


@pytest.mark.parametrize("freq", [0.159, 2.0, 7.3])
def test_tone_below_the_cutoff_contributes_nothing(freq):
    """The Hann window's leakage falls as 1/f^3: a loud tone 3 Hz or more below the cut-off leaks < 1e-9 of its power."""
    t = _t(19.0)
    A = 50.0
    x = A * np.sin(2 * np.pi * freq * t + 0.4)
    assert metrics.hf_power(x[:, None], DT, 10.0)[0] < 1e-9 * A ** 2 / 2


def test_small_high_tone_under_a_large_slow_signal_and_a_trend():
    """The tracking torque (large, slow, with an offset and a drift) must not mask a small chattering tone."""
    t = _t(19.0)
    x = 60.0 * np.sin(t) + 5.0 + 2.0 * t + 0.1 * np.sin(2 * np.pi * 50.0 * t)
    assert metrics.hf_power(x[:, None], DT, 10.0)[0] == pytest.approx(0.1 ** 2 / 2, rel=2e-3)


def test_power_spectrum_obeys_parseval_for_a_stationary_signal():
    t = _t(10.0)
    x = 1.5 * np.sin(2 * np.pi * 3.1 * t) + 0.5 * np.sin(2 * np.pi * 77.7 * t)
    f, P = metrics.power_spectrum(x[:, None], DT)
    assert 499.9 < f[-1] <= 500.0  # up to the Nyquist frequency of 1 kHz sampling
    assert P.sum() == pytest.approx((1.5 ** 2 + 0.5 ** 2) / 2, rel=1e-3)


def test_zero_crossing_rate():
    t = _t(10.0)
    # a 3 Hz sine changes sign 6 times a second (60 times in 10 s, +-1 at the ends)
    zc = metrics.zero_crossing_rate(np.sin(2 * np.pi * 3.0 * t + 0.1)[:, None], DT)[0]
    assert abs(zc * 10.0 - 60) <= 1
    # alternating signs: every sample, 1/dt per second
    alt = np.where(np.arange(1001) % 2 == 0, 1.0, -1.0)
    assert metrics.zero_crossing_rate(alt[:, None], DT)[0] == pytest.approx(1000.0)
    # touching zero is not crossing it
    touch = np.array([1.0, 0.0, 1.0, 0.0, 0.0, 1.0])
    assert metrics.zero_crossing_rate(touch[:, None], DT)[0] == 0.0


def test_effort_saturation_and_violations():
    tau = np.full((1000, 2), 3.0)
    assert metrics.effort(tau, DT)[0] == pytest.approx(9.0 * 1.0)  # 1000 samples of 1 ms held at 3 N m
    tau[:250, 0] = -10.0
    np.testing.assert_allclose(metrics.saturation_fraction(tau, np.array([10.0, np.inf])), [0.25, 0.0])
    margin = np.ones((100, 2))
    margin[10:20, 0] = -0.1
    margin[50:55, 0] = -0.2
    margin[0:3, 1] = -1.0
    count, duration = metrics.violation_stats(margin, DT)
    np.testing.assert_array_equal(count, [2, 1])
    np.testing.assert_allclose(duration, [15 * DT, 3 * DT])


def _synthetic_log(T=4001, n=2, dt=DT):
    t = np.arange(T) * dt
    qd = np.sin(t)[:, None] * np.ones(n)
    e = np.where(t < 1.0, 0.5, 0.01 * np.sin(2 * np.pi * t))[:, None] * np.ones(n)
    data = {name: np.zeros((T, n)) for name in REQUIRED_DATASETS if name != "time"}
    data["time"] = t
    data["reference/q"] = qd
    data["state/q"] = qd + e
    data["envelope/lower"] = qd - 0.4  # violated while e = 0.5 (t < 1), never after
    data["envelope/upper"] = qd + 0.4
    data["control/tau"] = np.full((T, n), 2.0)
    data["estimate/n_true"] = np.full((T, n), 3.0)
    data["estimate/n_hat"] = np.full((T, n), 2.0)
    attrs = {"torque_limits": np.array([2.0, 5.0]), "scenario_name": "synthetic"}
    return RunLog(Path("synthetic.h5"), attrs, data)


def test_all_metrics_keys_shapes_and_windows():
    log = _synthetic_log()
    m = metrics.all_metrics(log, after=1.0)
    assert list(m) == list(metrics.METRICS)
    assert all(v.shape == (2,) for v in m.values())
    # tracking after 1 s sees only the 0.01 rad sine over 3 whole periods
    np.testing.assert_allclose(m["rms_e1"], 0.01 / np.sqrt(2), rtol=1e-3)
    # the constraint metrics see the whole run: one violation of 1 s (rows t < 1), margin -0.1
    np.testing.assert_allclose(m["min_margin"], -0.1)
    np.testing.assert_array_equal(m["violations"], [1, 1])
    np.testing.assert_allclose(m["violation_time"], 1.0, rtol=1e-12)
    np.testing.assert_allclose(m["sat_fraction"], [1.0, 0.0])
    # band use: 0.5/0.4 = 1.25 while outside (t < 1, 1000 rows), at most 0.01/0.4 after: never near the edge again
    np.testing.assert_allclose(m["max_band_use"], 1.25, rtol=1e-12)
    np.testing.assert_allclose(m["near_edge_time"], 1000 * DT, rtol=1e-12)
    np.testing.assert_allclose(m["rms_n_err"], 1.0)
    np.testing.assert_allclose(m["rms_n_true"], 3.0)
    np.testing.assert_allclose(m["fit_ratio"], 1.0 / 3.0)  # |2 - 3| / 3
    np.testing.assert_allclose(m["effort"], 4.0 * 3001 * DT)
    assert np.all(m["tv_tau"] == 0.0) and np.all(m["hf_tau"] < 1e-20)


def test_all_metrics_on_an_empty_window_is_nan_not_an_error():
    m = metrics.all_metrics(_synthetic_log(), after=100.0)
    assert np.all(np.isnan(m["rms_e1"])) and np.all(np.isnan(m["effort"]))
    assert np.all(np.isfinite(m["min_margin"]))


def test_nan_estimate_gives_nan_estimation_metrics():
    log = _synthetic_log()
    log.data["estimate/n_hat"][:] = np.nan
    assert np.all(np.isnan(metrics.all_metrics(log)["rms_n_err"]))
    assert np.all(np.isnan(metrics.all_metrics(log)["fit_ratio"]))


def test_restrict_keeps_the_span():
    log = metrics.restrict(_synthetic_log(), 0.5, 1.5)
    assert log.time[0] == pytest.approx(0.5) and log.time[-1] == pytest.approx(1.5)
    assert all(len(v) == len(log.time) for v in log.data.values())


def test_band_use_of_an_asymmetric_band():
    """k_a = 0.2 below and k_b = 0.1 above the reference: 0.05 above uses half the band, 0.15 below three quarters,
    0.12 above is 1.2 (outside), on the reference 0."""
    e = np.array([0.05, -0.15, 0.12, 0.0])
    log = RunLog(Path("band.h5"), {}, {"time": np.arange(4) * DT, "reference/q": np.zeros((4, 1)),
                                        "state/q": e[:, None], "envelope/lower": np.full((4, 1), -0.2),
                                        "envelope/upper": np.full((4, 1), 0.1)})
    np.testing.assert_allclose(metrics.band_use(log)[:, 0], [0.5, 0.75, 1.2, 0.0], rtol=1e-12)


# --- edges: an empty log, a band used exactly to NEAR_EDGE, learning curves off the origin ------------------------


def test_every_metric_of_a_log_with_no_rows_is_nan_per_joint():
    """docs/metrics.md: a metric with no rows to work on is NaN, still one value per joint."""
    full = _synthetic_log()
    empty = RunLog(full.path, full.attrs, {k: v[:0] for k, v in full.data.items()})
    m = metrics.all_metrics(empty, after=0.0)
    for name, value in m.items():
        assert value.shape == (2,), name
        assert np.all(np.isnan(value)), name


def test_a_band_used_exactly_to_near_edge_counts_as_near():
    """NEAR_EDGE is inclusive (>= 0.9): e1 = 0.9 in a band of 1 above the reference is 0.9 exactly (both binary
    fractions round the same way, and e1/k_b = 0.9/1.0 is exact), four rows of it are 4 dt near the edge."""
    log = _synthetic_log()
    T = len(log.time)
    qd = log.data["reference/q"] = np.zeros((T, 2))  # so that e1 = q - q_d is q itself, exactly
    e = np.zeros((T, 2))
    e[10:14] = 0.9
    log.data["state/q"] = e
    log.data["envelope/upper"] = qd + 1.0
    log.data["envelope/lower"] = qd - 1.0
    assert np.count_nonzero(metrics.band_use(log) == metrics.NEAR_EDGE) == 8  # 4 rows x 2 joints, exactly 0.9
    np.testing.assert_allclose(metrics.all_metrics(log)["near_edge_time"], 4 * DT, rtol=1e-12)


def _learning_rows(t0: float, duration: float, span: float):
    """e1 = 0.01 (k + 1) in window k after t0 (RMS 0.01 (k + 1)), n_true = 2, n_hat = 2 - 1/(k + 1): fit 1/(2(k+1))."""
    t = t0 + np.arange(0.0, duration, DT)
    k = np.floor((t - t0) / span + 1e-9)
    e1 = (0.01 * (k + 1))[:, None] * np.ones(2)
    n_true = np.full((len(t), 2), 2.0)
    n_hat = n_true - (1.0 / (k + 1))[:, None]
    return t, e1, n_hat, n_true


def test_learning_curve_windows_start_at_the_first_row_not_at_t_0():
    t, e1, n_hat, n_true = _learning_rows(5.0, 6.0, 2.0)
    ends, err, fit = metrics.learning_curve(t, e1, n_hat, n_true, 2.0)
    np.testing.assert_allclose(ends, [7.0, 9.0, 11.0], rtol=1e-12)
    np.testing.assert_allclose(err, [[0.01] * 2, [0.02] * 2, [0.03] * 2], rtol=1e-12)
    np.testing.assert_allclose(fit, [[0.5] * 2, [0.25] * 2, [1 / 6] * 2], rtol=1e-12)


def test_learning_curve_of_a_window_that_just_fits_counts_it():
    """6000 rows of 1 ms are exactly three 2 s windows (the last row at 5.999 s plus its step): all three count."""
    t, e1, n_hat, n_true = _learning_rows(0.0, 6.0, 2.0)
    assert len(t) == 6000 and len(metrics.learning_curve(t, e1, n_hat, n_true, 2.0)[0]) == 3
    assert len(metrics.learning_curve(t[:-1], e1[:-1], n_hat[:-1], n_true[:-1], 2.0)[0]) == 2


@pytest.mark.parametrize("rows, span", [(0, 2.0), (1, 0.5), (100, 0.0), (100, -1.0)],
                         ids=["no rows", "one row", "span 0", "negative span"])
def test_learning_curve_without_a_whole_window_is_empty_with_the_joint_count(rows, span):
    """No rows, a single row (it spans no time: its step is 0), or a span that is not positive: no window, and the
    arrays still say how many joints there are."""
    t, e1, n_hat, n_true = _learning_rows(0.0, 0.2, 0.1)
    ends, err, fit = metrics.learning_curve(t[:rows], e1[:rows], n_hat[:rows], n_true[:rows], span)
    assert ends.shape == (0,) and err.shape == (0, 2) and fit.shape == (0, 2)


def test_a_margin_of_exactly_zero_is_on_the_edge_not_outside():
    """The envelope is closed: q on its edge (margin 0) satisfies the constraint; only a negative margin violates."""
    margin = np.zeros((5, 1))
    margin[3] = -1e-300
    count, duration = metrics.violation_stats(margin, DT)
    np.testing.assert_array_equal(count, [1])
    np.testing.assert_allclose(duration, [DT], rtol=1e-12)


def test_band_use_on_the_reference_is_zero_even_where_one_side_of_the_band_is_empty():
    """e1 = 0 uses none of the band. With the reference on the lower edge (k_a = 0) the side below is empty; the
    zero error still reads 0 (e1 / k_b), not 0 / 0."""
    log = _synthetic_log(T=3)
    qd = log.data["reference/q"] = np.zeros((3, 2))
    log.data["state/q"] = qd.copy()
    log.data["envelope/lower"] = qd.copy()  # k_a = 0
    log.data["envelope/upper"] = qd + 1.0
    np.testing.assert_array_equal(metrics.band_use(log), np.zeros((3, 2)))
