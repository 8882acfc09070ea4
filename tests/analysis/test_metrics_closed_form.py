"""Every metric of `tvblf compare`, and the run summary of `tvblf run`, on a log built so that each answer is known
in closed form, different for every joint and different for every dataset.

Construction (rows k = 0..3000, dt = 1 ms, ``after`` = 1 s, so the window holds rows 1000..3000, 2001 rows):

* each signal that enters a metric is ``amplitude_j * (-1)^k`` (or a constant, or a clipped pattern) inside the
  window: its RMS and max are the amplitude exactly, its sum of squares a count times the square;
* before ``after`` every windowed signal is 1000 times larger, so a metric computed over the whole run instead of
  t >= after is off by orders of magnitude;
* the position error, velocity error, acceleration error, applied and commanded torque, n_hat and n_true all have
  different amplitudes per joint and from each other, so a metric reading the wrong dataset or the wrong joint is
  off by a known factor.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from tvblf_cli.analysis import metrics
from tvblf_cli.logs import REQUIRED_DATASETS, RunLog

DT = 1e-3
T = 3001
AFTER = 1.0
K0 = 1000  # first row with t >= AFTER
NW = T - K0  # rows in the window: 2001
J = np.arange(1, 8, dtype=float)  # 1..7, a different factor per joint

E1 = 0.01 * J  # position error amplitude (rad)
DE1 = 0.3 * J + 0.05  # velocity error amplitude (rad/s), not a multiple of E1
LIM = np.array([176.0, 176.0, 110.0, 110.0, 110.0, 40.0, 40.0]) * (1 + 0.01 * J)  # torque limits (N m)
N_TRUE = 2.0 * J + 1.0
N_ERR = 0.1 * J + 0.02
DDE1_FREQ = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.5])  # Hz: acceleration error sin(2 pi f t + 0.3)
DDQ_AMP = 0.5 * J  # measured acceleration: a 100 Hz tone of this amplitude in the window
VIOL = [(100, 150), (1200, 1210), (2500, 2600)]  # row intervals [a, b) with q above the upper edge
OVER = 0.05 * J  # how far above (rad): min_margin = -OVER


def _alt(amp: np.ndarray, big_before: bool = True) -> np.ndarray:
    k = np.arange(T)
    x = np.where(k % 2 == 0, 1.0, -1.0)[:, None] * amp
    if big_before:
        x[:K0] *= 1000.0
    return x


def build() -> RunLog:
    k = np.arange(T)
    t = k * DT
    qd = 0.3 * np.sin(t)[:, None] * np.ones(7)
    e1 = _alt(E1)
    q = qd + e1
    # the envelope: 0.5 rad either side of q outside the violation intervals, OVER_j below q inside them
    upper = q + 0.5
    for a, b in VIOL:
        upper[a:b] = q[a:b] - OVER
    lower = q - 0.5
    dqd = 0.3 * np.cos(t)[:, None] * np.ones(7)
    dq = dqd + _alt(DE1)
    ddq = np.sin(2 * np.pi * 100.0 * t)[:, None] * DDQ_AMP
    ddq[:K0] *= 1000.0
    dde1 = np.sin(2 * np.pi * DDE1_FREQ[None, :] * t[:, None] + 0.3)
    ddqd = ddq - dde1
    # commanded torque: twice the limit on rows k % 4 in {0, 1}, half of it on the others, alternating in sign;
    # applied torque: the commanded one clipped to the limit
    pattern = np.where(k % 4 < 2, 2.0, 0.5)[:, None] * np.where(k % 2 == 0, 1.0, -1.0)[:, None]
    tau_cmd = pattern * LIM
    tau = np.clip(tau_cmd, -LIM, LIM)
    n_true = _alt(N_TRUE)
    n_hat = n_true + N_ERR
    data = {name: np.zeros((T, 7)) for name in REQUIRED_DATASETS if name != "time"}
    data.update({"time": t, "state/q": q, "state/dq": dq, "state/ddq": ddq, "reference/q": qd, "reference/dq": dqd,
                 "reference/ddq": ddqd, "envelope/lower": lower, "envelope/upper": upper, "control/tau": tau,
                 "control/tau_cmd": tau_cmd, "estimate/n_hat": n_hat, "estimate/n_true": n_true})
    attrs = {"torque_limits": LIM, "scenario_name": "closed_form", "controller": "tvblf_nn"}
    return RunLog(Path("closed_form.h5"), attrs, data)


# rows of the window with k % 4 in {0, 1} (saturated): k = 1000..3000, 1000 % 4 == 0: 500 whole cycles of 4 rows
# (1000 saturated rows, 1000 others) and row 3000 (saturated)
N_SAT, N_LIN = 1001, 1000

EXPECTED = {
    "rms_e1": E1,
    "max_e1": E1,
    "rms_de1": DE1,
    "min_margin": -OVER,
    "violations": np.full(7, 3.0),
    "violation_time": np.full(7, sum(b - a for a, b in VIOL) * DT),
    # |tau| of consecutive rows has opposite signs: a step travels |a_k| + |a_k+1|; over one cycle of four rows
    # (S S L L, S = LIM, L = LIM/2) that is 2 + 1.5 + 1 + 1.5 = 6 LIM, and the window's 2000 steps are 500 cycles
    "tv_tau": 500 * 6.0 * LIM / (2000 * DT),
    "effort": (N_SAT + 0.25 * N_LIN) * LIM ** 2 * DT,
    "peak_tau": LIM,
    "sat_fraction": np.full(7, N_SAT / NW),
    "rms_n_err": N_ERR,
    "rms_n_true": N_TRUE,
    # sign changes of sin(2 pi f t + 0.3) over the window's 2 s: 2 f per second (+-1 crossing at the ends)
    "zcr_dde1": 2 * DDE1_FREQ,
}


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_metric_has_its_closed_form(name):
    m = metrics.all_metrics(build(), after=AFTER, cutoff_hz=10.0)
    if name == "zcr_dde1":
        # a crossing more or less at either end of the 2 s window: +-0.5 per second
        np.testing.assert_allclose(m[name], EXPECTED[name], atol=0.5 + 1e-12)
    else:
        # sums of 2001 float64 terms: 1e-12 relative covers their rounding
        np.testing.assert_allclose(m[name], EXPECTED[name], rtol=1e-12, err_msg=name)


def test_high_frequency_powers_have_their_closed_form():
    """hf_ddq: a 100 Hz tone of amplitude A has mean square A^2/2, all above a 10 Hz cut-off (the window correction
    keeps it to ~1e-3, tests/test_metrics.py). hf_tau: the torque pattern has frequencies 250 and 500 Hz only (period
    4 rows, alternating), all above the cut-off: its power is its mean square, (N_SAT + N_LIN/4) LIM^2 / 2001, to
    the O(1/T) of the detrending and window edges."""
    m = metrics.all_metrics(build(), after=AFTER, cutoff_hz=10.0)
    np.testing.assert_allclose(m["hf_ddq"], DDQ_AMP ** 2 / 2, rtol=2e-3)
    np.testing.assert_allclose(m["hf_tau"], (N_SAT + 0.25 * N_LIN) * LIM ** 2 / NW, rtol=5e-3)
    # and nothing of either stays below a cut-off above both: a cut-off at 499 Hz keeps only the 500 Hz part of tau
    m_hi = metrics.all_metrics(build(), after=AFTER, cutoff_hz=300.0)
    assert np.all(m_hi["hf_ddq"] < 1e-6 * DDQ_AMP ** 2)


TESTED_ELSEWHERE = {"fit_ratio", "max_band_use", "near_edge_time", "param_err", "rms_y_err"}
"""Metrics added by the learning and constrained studies, checked on constructed signals in tests/analysis/test_metrics.py."""


def test_parameter_estimate_metrics_read_the_laws_signals():
    """param_err: the signal's last row in the window; rms_y_err: the RMS of controller/y_err; NaN without them
    (param_err and rms_y_err are also checked on a slotine_li run in tests/laws/test_canon.py)."""
    log = build()
    m = metrics.all_metrics(log, after=AFTER)
    assert np.all(np.isnan(m["param_err"])) and np.all(np.isnan(m["rms_y_err"]))
    T, n = log["state/q"].shape
    ramp = np.linspace(1.0, 0.0, T)[:, None] * np.ones(n)
    log.data["controller/param_err"] = ramp
    sign = np.where(np.arange(T) % 2 == 0, 1.0, -1.0)[:, None]
    log.data["controller/y_err"] = 0.3 * sign * np.ones(n)
    m = metrics.all_metrics(log, after=AFTER)
    np.testing.assert_allclose(m["param_err"], 0.0, atol=1e-15)
    np.testing.assert_allclose(m["rms_y_err"], 0.3, rtol=1e-12)


def test_every_metric_is_covered_here():
    assert set(EXPECTED) | {"hf_tau", "hf_ddq"} | TESTED_ELSEWHERE == set(metrics.METRICS)


def test_run_summary_numbers_are_over_t_after_and_the_whole_run():
    """tvblf run's table: RMS and max |e1| over t >= after (the start-up transient excluded), min margin and
    max |tau| over the whole run (docs: 'min margin', 'max |tau|' without a window)."""
    s = metrics.run_summary(build(), after=AFTER)
    np.testing.assert_allclose(s["rms_e1"], E1, rtol=1e-12)
    np.testing.assert_allclose(s["max_e1"], E1, rtol=1e-12)
    np.testing.assert_allclose(s["min_margin"], -OVER, rtol=1e-12)
    np.testing.assert_allclose(s["max_tau"], LIM, rtol=0)
    # with after = 0 the transient (1000 x larger) dominates
    s0 = metrics.run_summary(build(), after=0.0)
    np.testing.assert_allclose(s0["max_e1"], 1000 * E1, rtol=1e-12)


def test_run_summary_window_starts_at_one_second_by_default():
    """The default `after` is tvblf run's settling second: with e1 doubled for 1 <= t < 2 s, the default window sees
    the doubled error (a window from 2 s would not)."""
    log = build()
    second = (log.time >= 1.0 - 1e-12) & (log.time < 2.0 - 1e-12)
    log.data["state/q"] = log["state/q"].copy()
    log.data["state/q"][second] += log["state/q"][second] - log["reference/q"][second]
    np.testing.assert_allclose(metrics.run_summary(log)["max_e1"], 2 * E1, rtol=1e-12)
    np.testing.assert_allclose(metrics.run_summary(log, after=2.0)["max_e1"], E1, rtol=1e-12)


UNITS = {  # docs/log-format.md
    "time": "s", "state/q": "rad", "state/dq": "rad/s", "state/ddq": "rad/s^2", "reference/q": "rad",
    "reference/dq": "rad/s", "reference/ddq": "rad/s^2", "envelope/lower": "rad", "envelope/upper": "rad",
    "control/tau": "N m", "control/tau_cmd": "N m", "estimate/n_hat": "N m", "estimate/n_true": "N m",
    "disturbance/tau_ext": "N m",
}


def _write_log(path: Path, log: RunLog, n_joints: int = 7) -> Path:
    """The constructed log as a file that `tvblf compare` accepts (a schema 1 log's datasets and attributes)."""
    import h5py

    from tvblf_cli import SCHEMA_VERSION

    with h5py.File(path, "w") as f:
        for name, arr in log.data.items():
            ds = f.create_dataset(name, data=arr if arr.ndim == 1 else arr[:, :n_joints])
            ds.attrs["units"] = UNITS[name]
        f.attrs.update(schema_version=SCHEMA_VERSION, scenario_name=path.stem, scenario_yaml="name: x\n",
                       status="completed", controller="tvblf_nn", torque_limits=LIM[:n_joints],
                       joint_names=json.dumps([f"j{i + 1}" for i in range(n_joints)]))
    return path


def _main(monkeypatch, capsys, *args) -> tuple[int, str]:
    """The console entry point in this process: (exit code, stderr); 0 when it returns normally."""
    import sys

    from tvblf_cli.cli import main

    monkeypatch.setattr(sys, "argv", ["tvblf", *map(str, args)])
    capsys.readouterr()
    try:
        main()
        code = 0
    except SystemExit as exc:
        code = int(exc.code or 0)
    return code, capsys.readouterr().err


def test_compare_reports_the_closed_forms_through_the_cli(tmp_path, monkeypatch, capsys):
    """The same numbers through `tvblf compare --json`: the command cuts the logs to their common span and applies
    --after exactly as all_metrics does."""
    base = _write_log(tmp_path / "a.h5", build())
    other = build()
    other.data["state/q"] = other.data["state/q"] + (other.data["state/q"] - other.data["reference/q"])  # 2 e1
    run = _write_log(tmp_path / "b.h5", other)
    code, err = _main(monkeypatch, capsys, "compare", base, run, "--after", AFTER, "--json",
                                tmp_path / "c.json")
    assert code == 0, err
    doc = json.loads((tmp_path / "c.json").read_text())
    a, b = doc["runs"]
    for name, expected in EXPECTED.items():
        if name != "zcr_dde1":  # (its +-1 end crossing is checked above)
            np.testing.assert_allclose(a["metrics"][name], expected, rtol=1e-12, err_msg=name)
    np.testing.assert_allclose(b["metrics"]["rms_e1"], 2 * E1, rtol=1e-12)
    np.testing.assert_allclose(b["ratio_to_baseline"]["rms_e1"], 2.0, rtol=1e-12)
    np.testing.assert_allclose(b["ratio_to_baseline"]["rms_de1"], 1.0, rtol=1e-12)
    assert doc["joints"] == [f"j{i + 1}" for i in range(7)]


def test_compare_of_logs_with_different_joint_counts_pairs_joints_by_name(tmp_path, monkeypatch, capsys):
    """Logs of different arms are compared (issue 14): ratios exist only between joints of the same name, and a
    note says so. Same signals on j1..j6, so every shared ratio is exactly 1 and the baseline's j7 has none."""
    seven = _write_log(tmp_path / "seven.h5", build())
    six = _write_log(tmp_path / "six.h5", build(), n_joints=6)
    code, err = _main(monkeypatch, capsys, "compare", seven, six, "--after", AFTER, "--json", tmp_path / "c.json")
    assert code == 0 and "Traceback" not in err, err
    doc = json.loads((tmp_path / "c.json").read_text())
    assert any("has other joints than the baseline (6:" in note for note in doc["notes"])
    run = doc["runs"][1]
    np.testing.assert_allclose(run["ratio_to_baseline"]["rms_e1"], 1.0, rtol=1e-12)
    assert len(run["ratio_to_baseline"]["rms_e1"]) == 6


def test_run_prints_its_summary_numbers(tmp_path, run_cli):
    """`tvblf run`'s table against the log it wrote: RMS and max |e1| over t >= 1 s recomputed here in numpy, min
    margin and max |tau| over the whole run, each to the printed precision (3 significant digits: half a unit of
    the last digit, 5e-3 relative at worst; margin to 5e-4 rad; torque to 0.05 N m)."""
    from tests.conftest import PAPER
    from tvblf_cli.logs import read_log

    res = run_cli("run", PAPER / "fig1_tracking.yaml", "duration=1.5", "robot.initial.q=0.2", "--out", tmp_path)
    assert res.returncode == 0, res.stderr
    log = read_log(tmp_path / "fig1_tracking.h5")
    t = log.time
    e1 = log["state/q"] - log["reference/q"]
    w = t >= 1.0 - 1e-12
    want = {
        "rms": np.sqrt(np.mean(e1[w] ** 2, axis=0)),
        "max": np.abs(e1[w]).max(axis=0),
        "margin": np.minimum(log["state/q"] - log["envelope/lower"], log["envelope/upper"] - log["state/q"]).min(0),
        "tau": np.abs(log["control/tau"]).max(axis=0),
    }
    assert np.all(np.abs(e1[~w]).max(axis=0) > 2 * want["max"])  # a whole-run max would be the start-up transient
    assert "RMS |e1| (t>=1 s) [rad]" in res.stdout and "max |e1| (t>=1 s) [rad]" in res.stdout
    parsed = {}
    for line in res.stdout.splitlines():
        cells = [c.strip() for c in line.split("│") if c.strip()]
        if len(cells) == 5 and cells[0] in json.loads(log.attrs["joint_names"]):
            parsed[cells[0]] = [float(c) for c in cells[1:]]
    names = json.loads(log.attrs["joint_names"])
    assert list(parsed) == names, res.stdout
    got = np.array([parsed[n] for n in names])
    np.testing.assert_allclose(got[:, 0], want["rms"], rtol=5e-3)
    np.testing.assert_allclose(got[:, 1], want["max"], rtol=5e-3)
    np.testing.assert_allclose(got[:, 2], want["margin"], rtol=0, atol=5e-4 + 1e-12)
    np.testing.assert_allclose(got[:, 3], want["tau"], rtol=0, atol=0.05 + 1e-9)


# ----------------------------------------------------------------------------------------------------------------
# Edges of the building blocks (found by mutation testing: each of these changed nothing the tests above see)


def test_sample_period_needs_two_rows_and_no_more():
    assert metrics.sample_period(np.array([0.0, 0.004])) == 0.004
    assert np.isnan(metrics.sample_period(np.array([0.0])))


def test_a_violation_in_the_first_row_is_one_interval():
    margin = np.ones((10, 2))
    margin[0, 0] = -1.0  # only the first row
    margin[1:3, 1] = -1.0  # rows 1 and 2
    count, duration = metrics.violation_stats(margin, 0.5)
    np.testing.assert_array_equal(count, [1, 1])
    np.testing.assert_array_equal(duration, [0.5, 1.0])


@pytest.mark.parametrize("T", [2, 3, 1000, 1001])
def test_detrend_removes_a_straight_line_exactly(T):
    x = (3.0 - 0.25 * np.arange(T))[:, None] * np.array([1.0, -2.0])
    np.testing.assert_allclose(metrics.detrend(x), 0.0, atol=1e-12)


def test_an_even_length_keeps_the_nyquist_bin_once():
    """For an even number of samples the Nyquist bin has no mirror image: it counts once. A tone at Nyquist (the
    alternating sequence +-A) has mean square A^2; its Hann-windowed power falls in the last two bins."""
    T = 2000
    A = 1.5
    x = A * np.where(np.arange(T) % 2 == 0, 1.0, -1.0)[:, None]
    f, P = metrics.power_spectrum(x, DT)
    assert f[-1] == 500.0
    # the window and detrending cost O(1/T) of it
    assert P.sum() == pytest.approx(A ** 2, rel=2e-3)


def test_run_summary_of_a_log_without_rows_is_nan_per_joint():
    log = build()
    empty = RunLog(log.path, log.attrs, {k: v[:0] for k, v in log.data.items()})
    s = metrics.run_summary(empty, after=0.0)
    assert all(v.shape == (7,) and np.all(np.isnan(v)) for v in s.values())


def test_too_short_signals_give_nan_not_an_error():
    """hf_power needs 4 samples, the zero-crossing rate 2: fewer give NaN (a log cut very short is still summarised)."""
    assert np.isnan(metrics.hf_power(np.ones((3, 1)), DT, 10.0)[0])
    assert np.isnan(metrics.zero_crossing_rate(np.ones((1, 1)), DT)[0])
    assert metrics.zero_crossing_rate(np.array([[1.0], [-1.0]]), DT)[0] == 1 / DT


def test_three_samples_are_hann_windowed():
    """From 3 samples on the Hann window applies (hanning(3) = [0, 1, 0]): for x = [0, 1, 0] the detrended signal is
    [-1/3, 2/3, -1/3], windowed [0, 2/3, 0], so the power is (4/9) / 3 divided by the window's mean square 1/3 = 4/9
    (without the window it would be the mean square 2/9)."""
    f, P = metrics.power_spectrum(np.array([[0.0], [1.0], [0.0]]), DT)
    assert P.sum() == pytest.approx(4 / 9, rel=1e-12)


def test_window_edges_are_inclusive():
    log = build()
    mask = metrics.window(log, 1.0, 2.0)
    assert mask.sum() == 1001 and log.time[mask][0] == 1.0 and log.time[mask][-1] == 2.0
    assert metrics.window(log).all()  # by default every row (t >= 0)


@pytest.mark.parametrize("T", [7, 8])
def test_power_spectrum_obeys_parseval_exactly(T):
    """Sum of the one-sided powers = mean square of the detrended, windowed signal over the window's mean square,
    exactly (Parseval's theorem for the real FFT; the DC and, for even T, the Nyquist bin counted once): for any
    signal, including one whose DC bin is not empty after windowing (a parabola)."""
    t = np.arange(T, dtype=float)
    x = np.stack([0.3 * t ** 2 - t + 2.0, np.cos(1.3 * t) + 0.1 * t], axis=1)
    w = np.hanning(T)
    y = metrics.detrend(x) * w[:, None]
    f, P = metrics.power_spectrum(x, DT)
    assert np.all(P[0] > 1e-6)  # the DC bin carries power here
    np.testing.assert_allclose(P.sum(axis=0), np.mean(y ** 2, axis=0) / np.mean(w ** 2), rtol=1e-12)


def test_the_shortest_signals_each_block_accepts():
    """Two samples: a total variation and a (zero) power, no NaN, no warning; one sample: NaN of the right shape."""
    x2 = np.array([[1.0, 5.0], [3.0, 4.0]])
    np.testing.assert_allclose(metrics.total_variation_rate(x2, 0.5), [4.0, 2.0])
    f, P = metrics.power_spectrum(x2, DT)  # detrending two points leaves nothing
    np.testing.assert_allclose(P, 0.0, atol=1e-30)
    np.testing.assert_allclose(metrics.detrend(np.array([[2.0, 3.0]])), 0.0)  # one sample: no slope, no warning
    one = np.ones((1, 3))
    assert metrics.total_variation_rate(one, DT).shape == (3,) and np.all(np.isnan(metrics.total_variation_rate(one, DT)))
    assert metrics.hf_power(np.ones((3, 2)), DT, 10.0).shape == (2,)
    assert np.isfinite(metrics.hf_power(np.arange(8.0).reshape(4, 2) ** 2, DT, 10.0)).all()  # four samples suffice
    count, duration = metrics.violation_stats(np.ones((0, 3)), DT)
    assert count.shape == duration.shape == (3,) and np.all(np.isnan(count)) and np.all(np.isnan(duration))


def test_all_metrics_of_a_log_without_rows_is_nan():
    log = build()
    empty = RunLog(log.path, log.attrs, {k: v[:0] for k, v in log.data.items()})
    m = metrics.all_metrics(empty, after=0.0)
    assert all(v.shape == (7,) and np.all(np.isnan(v)) for k, v in m.items() if k != "sat_fraction"), m


def test_all_metrics_defaults_are_the_documented_ones():
    """after = 1 s, cut-off = 10 Hz (docs/metrics.md; `tvblf compare`'s defaults)."""
    log = build()
    a = metrics.all_metrics(log)
    b = metrics.all_metrics(log, after=1.0, cutoff_hz=10.0)
    for name in a:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)
    c = metrics.all_metrics(log, after=1.0, cutoff_hz=300.0)
    assert not np.array_equal(a["hf_ddq"], c["hf_ddq"])  # the cut-off does matter for this log


def test_metric_descriptions_are_frozen():
    import dataclasses

    with pytest.raises(dataclasses.FrozenInstanceError):
        metrics.METRICS["rms_e1"].unit = "deg"  # type: ignore[misc]
