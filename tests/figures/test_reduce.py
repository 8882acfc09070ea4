"""Long logs reduced for the figures (figures.reduce): the whole-record statistics equal those of the full arrays
(the second source), every extreme the figures take is kept, a figure drawn from the reduced run says and scales
what the full one does, and a one-sample spike in a long log is still drawn."""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import pytest

from tests.conftest import PAPER
from tvblf_cli.figures import FIGURES, Style, load_runs, plot_acceleration
from tvblf_cli.figures.data import NEEDED
from tvblf_cli.figures.quantiles import Tails, quantiles
from tvblf_cli.figures.reduce import reduced_run


@pytest.fixture(scope="module")
def log2s(tmp_path_factory) -> Path:
    from tvblf_cli.scenario import load_scenario
    from tvblf_cli.sim.driver import run

    return run(load_scenario(PAPER / "fig1_tracking.yaml", ["duration=2"]), tmp_path_factory.mktemp("red")).path


def _full(path: Path) -> dict[str, np.ndarray]:
    with h5py.File(path, "r") as f:
        return {k: f[k][()] for k in ("time",) + NEEDED}


def _keep_few(monkeypatch):
    """Every log counts as long: 2000 rows in 40 buckets of 50."""
    import tvblf_cli.figures.reduce as red

    monkeypatch.setattr(red, "REDUCE_ABOVE_ROWS", 100)
    monkeypatch.setattr(red, "BUCKETS", 40)


@pytest.mark.parametrize("sizes", [(5000,), (3000, 7000)])
def test_quantiles_from_tails_equal_numpy(sizes):
    rng = np.random.default_rng(1)
    arrays = [rng.standard_t(2, size) for size in sizes]
    arrays[0][::97] = np.nan  # NaN is left out, as the figures do
    k = int(np.ceil(0.0025 * 2 * sum(sizes))) + 2
    tails = []
    for a in arrays:
        f = np.sort(a[np.isfinite(a)])
        tails.append(Tails(f.size, f[:k], f[-k:]))
    finite = np.concatenate([a[np.isfinite(a)] for a in arrays])
    qs = [0.0025, 0.9975]
    assert quantiles(tails, qs) == [float(x) for x in np.quantile(finite, qs)]  # exact


def test_reduced_run_keeps_every_extreme_and_the_whole_record_statistics(log2s, monkeypatch):
    _keep_few(monkeypatch)
    full = _full(log2s)
    run = reduced_run(log2s, buckets=40)
    assert run.full.rows == 2000 and run.full.kept < 2000 * 0.6
    assert np.all(np.diff(run.time) > 0)
    derived = {
        "e1": lambda d: d["state/q"] - d["reference/q"], "dde1": lambda d: d["state/ddq"] - d["reference/ddq"],
        "gap": lambda d: np.minimum(d["state/q"] - d["envelope/lower"], d["envelope/upper"] - d["state/q"]),
        "below": lambda d: d["envelope/lower"] - d["reference/q"],
    }
    for name in NEEDED:
        for bucket in range(40):
            rows = (full["time"] >= bucket * 0.05 - 1e-9) & (full["time"] < (bucket + 1) * 0.05 - 1e-9)
            kept = (run.time >= bucket * 0.05 - 1e-9) & (run.time < (bucket + 1) * 0.05 - 1e-9)
            np.testing.assert_array_equal(run[name][kept].max(axis=0), full[name][rows].max(axis=0), err_msg=name)
            np.testing.assert_array_equal(run[name][kept].min(axis=0), full[name][rows].min(axis=0), err_msg=name)
    for name, fn in derived.items():
        np.testing.assert_array_equal(fn(run.signals).max(axis=0), fn(full).max(axis=0), err_msg=name)
        np.testing.assert_array_equal(fn(run.signals).min(axis=0), fn(full).min(axis=0), err_msg=name)
    e1 = derived["e1"](full)
    steady = full["time"] >= 1.0 - 1e-12  # the notes' RMS and N_hat's fit: t >= RunData.after (compare's window)
    np.testing.assert_allclose(run.full.rms["e1"], np.sqrt(np.mean(e1[steady] ** 2, axis=0)), rtol=1e-12)
    whole = reduced_run(log2s, buckets=40, after=0.0)
    np.testing.assert_allclose(whole.full.rms["e1"], np.sqrt(np.mean(e1 ** 2, axis=0)), rtol=1e-12)
    dde1 = derived["dde1"](full)
    for j in range(7):
        got = quantiles([run.full.tails["dde1"][j]], [0.0025, 0.9975])
        assert got == [float(x) for x in np.quantile(dde1[:, j], [0.0025, 0.9975])]
    true, est = full["estimate/n_true"], full["estimate/n_hat"]
    np.testing.assert_allclose(run.full.fit[0], np.sum(true[steady] ** 2, axis=0), rtol=1e-12)
    np.testing.assert_allclose(run.full.fit[1], np.sum((est - true)[steady] ** 2, axis=0), rtol=1e-12)
    assert run.full.interval == pytest.approx(0.001)


# cartesian: its path panels draw every n-th point of the kept rows (a different subset from the full log's), so
# their limits are compared apart, below
@pytest.mark.parametrize("name", sorted(n for n in FIGURES if n != "cartesian"))
def test_a_figure_of_the_reduced_run_says_and_scales_as_the_full_one(log2s, monkeypatch, name):
    from matplotlib.text import Text

    plot = FIGURES[name]
    full_fig = plot(load_runs([log2s]), Style())
    _keep_few(monkeypatch)
    runs = load_runs([log2s])
    assert runs[0].full is not None
    red_fig = plot(runs, Style())
    texts = lambda fig: sorted(t.get_text() for t in fig.findobj(Text) if t.get_text())  # noqa: E731
    assert texts(red_fig) == texts(full_fig)  # RMS notes, margins, relative errors, labels
    for a, b in zip(red_fig.axes, full_fig.axes):
        np.testing.assert_allclose(a.get_ylim(), b.get_ylim(), rtol=1e-12)
        np.testing.assert_allclose(a.get_xlim(), b.get_xlim(), rtol=1e-12)


@pytest.mark.parametrize("window", [(0.3, 1.7), (None, 1.2)])
def test_a_window_of_a_long_log_says_and_scales_as_the_window_of_the_full_one(log2s, monkeypatch, window):
    """--from/--to on a long log are applied while it is read: the figure says and scales what the same window of
    the whole log does."""
    from matplotlib.text import Text

    full_fig = FIGURES["position_error"](load_runs([log2s], start=window[0], end=window[1]), Style())
    _keep_few(monkeypatch)
    runs = load_runs([log2s], start=window[0], end=window[1])
    assert runs[0].full is not None
    red_fig = FIGURES["position_error"](runs, Style())
    texts = lambda fig: sorted(t.get_text() for t in fig.findobj(Text) if t.get_text())  # noqa: E731
    assert texts(red_fig) == texts(full_fig)
    for a, b in zip(red_fig.axes, full_fig.axes):
        np.testing.assert_allclose(a.get_ylim(), b.get_ylim(), rtol=1e-12)
        np.testing.assert_allclose(a.get_xlim(), b.get_xlim(), rtol=1e-12)


def test_a_one_sample_spike_in_a_long_log_is_drawn(log2s, monkeypatch, tmp_path):
    """One row of joint 3's acceleration raised by 500 rad/s^2 in a copy of the log: the reduced run keeps that row,
    the acceleration figure's line for joint 3 reaches it, and (clipped off the axis as an isolated spike) a marker
    sits at its time."""
    from matplotlib.lines import Line2D

    spiked = tmp_path / "spiked.h5"
    spiked.write_bytes(log2s.read_bytes())
    with h5py.File(spiked, "r+") as f:
        ddq = f["state/ddq"]
        value = ddq[1234, 2] + 500.0
        ddq[1234, 2] = value
        t_spike = float(f["time"][1234])
    _keep_few(monkeypatch)
    runs = load_runs([spiked])
    assert runs[0].full is not None and t_spike in runs[0].time
    fig = plot_acceleration(runs, Style())
    ax = fig.axes[2]
    drawn = [ln for ln in ax.findobj(Line2D) if ln.get_label() == r"$\ddot\theta$"]
    assert drawn and max(float(np.max(ln.get_ydata())) for ln in drawn) == value
    markers = [ln for ln in ax.findobj(Line2D) if ln.get_label() == "peak beyond the axis"]
    assert any(np.isclose(ln.get_xdata(), t_spike).any() for ln in markers)


def test_learning_curves_of_a_reduced_run_are_those_of_every_row(tmp_path, monkeypatch):
    """13 s of fig1 logged every 5th step: two whole reference periods (2 pi s). The reduced run's learning curves
    (per-period RMS e1 and fit ratio) are analysis.metrics.learning_curve of the whole log, exactly; the learning
    figure drawn from it says what the full one does (its N_hat-against-N panel keeps every row of the last
    period)."""
    from matplotlib.text import Text

    from tvblf_cli.analysis.metrics import learning_curve
    from tvblf_cli.figures.learning import plot_learning
    from tvblf_cli.scenario import load_scenario
    from tvblf_cli.sim.driver import run

    path = run(load_scenario(PAPER / "fig1_tracking.yaml", ["duration=13", "simulation.log_every=5"]), tmp_path).path
    full = _full(path)
    want = learning_curve(full["time"], full["state/q"] - full["reference/q"], full["estimate/n_hat"],
                          full["estimate/n_true"], 2 * np.pi)
    assert len(want[0]) == 2
    full_fig = plot_learning(load_runs([path]), Style())
    _keep_few(monkeypatch)
    runs = load_runs([path])
    got = runs[0].full.learning
    for a, b in zip(got, want):
        np.testing.assert_array_equal(a, b)
    red_fig = plot_learning(runs, Style())
    texts = lambda fig: sorted(t.get_text() for t in fig.findobj(Text) if t.get_text())  # noqa: E731
    assert texts(red_fig) == texts(full_fig)
    for a, b in zip(red_fig.axes, full_fig.axes):
        np.testing.assert_allclose(a.get_ylim(), b.get_ylim(), rtol=1e-12)


def test_the_cartesian_figure_of_a_reduced_run_draws_the_path(log2s, monkeypatch):
    """The reduced run carries the task/ group at its kept rows and at each bucket's extremes of the errors and the
    path's coordinates: the figure prints the same peak errors as the full one, its error panels scale alike, and
    each plane's path spans what the full one does (the path panels subsample differently: 2 % of the span)."""
    from matplotlib.text import Text

    full_fig = FIGURES["cartesian"](load_runs([log2s]), Style())
    runs = [reduced_run(log2s, buckets=4)]  # 500 rows a bucket: room to leave rows out (the joint series keep ~280)
    assert runs[0].full is not None and runs[0].full.kept < 2000
    with h5py.File(log2s) as f:
        for name in ("task/flange_pos", "task/position_error"):
            whole = f[name][()]
            got = runs[0][name]
            assert got.shape[0] == runs[0].time.shape[0] < whole.shape[0]
            assert np.nanmax(got, axis=0).tolist() == np.nanmax(whole, axis=0).tolist()  # the extremes are kept
            assert np.nanmin(got, axis=0).tolist() == np.nanmin(whole, axis=0).tolist()
    red_fig = FIGURES["cartesian"](runs, Style())
    texts = lambda fig: sorted(t.get_text() for t in fig.findobj(Text) if t.get_text())  # noqa: E731
    assert texts(red_fig) == texts(full_fig) and not any("no task/" in t for t in texts(red_fig))
    planes, errors = red_fig.axes[:3], red_fig.axes[3:5]
    for a, b in zip(errors, full_fig.axes[3:5]):
        np.testing.assert_allclose(a.get_ylim(), b.get_ylim(), rtol=1e-12)
    for a, b in zip(planes, full_fig.axes[:3]):
        for lim_a, lim_b in ((a.dataLim.intervalx, b.dataLim.intervalx), (a.dataLim.intervaly, b.dataLim.intervaly)):
            span = lim_b[1] - lim_b[0]
            assert abs(lim_a[0] - lim_b[0]) <= 0.02 * span and abs(lim_a[1] - lim_b[1]) <= 0.02 * span
