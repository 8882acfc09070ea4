"""`tvblf plot` and tvblf_cli.figures: the figures exist, have the promised size, show something, overlay runs,
and bad input fails with one line (exit 2) before anything is written."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import PAPER, main_in_process, read_png

PNG_DPI = 150  # the lowest resolution the command allows: fastest to write, still what a paper gets


@pytest.fixture(scope="module")
def logs(tmp_path_factory) -> dict[str, Path]:
    """Short (1 s) runs of the Fig. 1 scenario, of Fig. 1 without the sat term, and of a funnel that binds."""
    from tvblf_cli.scenario import load_scenario
    from tvblf_cli.sim.driver import run

    out = tmp_path_factory.mktemp("plot_logs")
    made = {
        "fig1": run(load_scenario(PAPER / "fig1_tracking.yaml", ["duration=1"]), out).path,
        "nosat": run(load_scenario(PAPER / "fig1_tracking.yaml",
                                   ["duration=1", "name=fig1_k3_zero", "controller.k3=0"]), out).path,
        # a funnel that narrows to 0.5 mrad within the first 0.5 s: its edges come within the error's scale
        "funnel": run(load_scenario(PAPER / "fig1_tracking.yaml", [
            "duration=1", "name=funnel", "envelope={kind: funnel, below: {initial: 0.2, final: 0.0005, rate: 15}, "
            "above: {initial: 0.2, final: 0.0005, rate: 15}}"]), out).path,
    }
    return made




def _not_blank(img: np.ndarray) -> None:
    # A figure with axes, curves and text has thousands of dark pixels and a large spread; a blank one has none.
    assert img.std() > 15.0
    assert (img.min(axis=2) < 128).mean() > 0.005


def _texts(fig) -> list[str]:
    from matplotlib.text import Text

    return [t.get_text() for t in fig.findobj(Text)]


def test_one_run_writes_every_figure_at_its_size(run_cli, logs, tmp_path):
    from tvblf_cli.figures import FIGURES

    res = run_cli("plot", logs["fig1"], "--dpi", str(PNG_DPI))
    assert res.returncode == 0, res.stderr
    folder = logs["fig1"].parent / "fig1_tracking" / "figures"  # the default: beside the log
    written = [Path(line) for line in res.stdout.split()]
    assert sorted(p.name for p in written) == sorted(f"{name}.png" for name in FIGURES)
    for name in ("position_error", "velocity_error", "acceleration", "torque", "estimate", "reference"):
        img = read_png(folder / f"{name}.png")
        # double-column width exactly (no bbox cropping): 7.16 in at 150 dpi
        assert img.shape[1] == round(7.16 * PNG_DPI), name
        _not_blank(img)


def test_figure_pixel_size_is_figsize_times_dpi(logs, tmp_path):
    from tvblf_cli.figures import Style, load_runs, plot_position_error, save_figure

    runs = load_runs([logs["fig1"]])
    for size, width in (("single", 3.5), ("double", 7.16)):
        fig = plot_position_error(runs, Style(size=size))
        w_in, h_in = fig.get_size_inches()
        assert w_in == pytest.approx(width)
        out = save_figure(fig, tmp_path / f"{size}.png", "png", PNG_DPI)
        img = read_png(out)
        assert img.shape[:2] == (round(h_in * PNG_DPI), round(w_in * PNG_DPI))
        _not_blank(img)


def test_vector_formats_are_vectors(logs, tmp_path):
    from tvblf_cli.figures import Style, load_runs, plot_torque, save_figure

    runs = load_runs([logs["fig1"]])
    fig = plot_torque(runs, Style())
    pdf = save_figure(fig, tmp_path / "torque.pdf", "pdf", PNG_DPI).read_bytes()
    svg = save_figure(fig, tmp_path / "torque.svg", "svg", PNG_DPI).read_text()
    assert pdf.startswith(b"%PDF") and b"/Subtype /Image" not in pdf  # lines, not an embedded raster
    assert "<svg" in svg and "<path" in svg and "<image" not in svg


def test_several_runs_overlay_with_one_legend_entry_each(run_cli, logs):
    from tvblf_cli.figures import FIGURES, Style, load_runs

    res = run_cli("plot", logs["fig1"], logs["nosat"], "--dpi", str(PNG_DPI), "-f", "position_error",
                  "-f", "reference")
    assert res.returncode == 0, res.stderr
    folder = logs["fig1"].parent / "fig1_tracking_vs_fig1_k3_zero" / "figures"
    for name in ("position_error", "reference"):
        _not_blank(read_png(folder / f"{name}.png"))
    runs = load_runs([logs["fig1"], logs["nosat"]])
    for name in ("velocity_error", "estimate"):
        texts = _texts(FIGURES[name](runs, Style()))
        for label in ("fig1_tracking (tvblf_nn)", "fig1_k3_zero (tvblf_nn)"):
            assert texts.count(label) == 1, (name, label)


def test_reference_draws_identical_joints_once(logs):

    from tvblf_cli.figures import Style, load_runs, plot_reference

    fig = plot_reference(load_runs([logs["fig1"], logs["nosat"]]), Style())
    # sin t on all seven joints of both runs: one curve per panel, labelled as such
    assert "all joints (1–7)" in _texts(fig)
    for ax in fig.axes[:3]:
        assert len([ln for ln in ax.get_lines() if len(ln.get_xdata())]) == 1


def test_tiny_error_is_not_squashed_by_the_wide_envelope(logs):
    from tvblf_cli.figures import Style, load_runs, plot_position_error

    runs = load_runs([logs["fig1"]])
    fig = plot_position_error(runs, Style())
    e = (runs[0]["state/q"] - runs[0]["reference/q"]) * 1e3  # the panels are in mrad
    for j, ax in enumerate(fig.axes[:7]):
        lo, hi = ax.get_ylim()
        peak = float(np.abs(e[:, j]).max())
        # the article's envelope is ~2.3 rad away: drawing it would make the error a flat line. The axis must
        # stay within a few times the error (padding only), and the panel must say the envelope is off scale.
        assert hi - lo < 3.0 * 2 * peak
        assert "margin ≥" in ax.get_title("right")
    assert "mrad" in "".join(_texts(fig))


def _edge_lines(ax):
    from tvblf_cli.figures.tracking import ENVELOPE_COLOR, OWN_EDGE_LW

    shared = [ln for ln in ax.get_lines() if ln.get_color() == ENVELOPE_COLOR]
    own = [ln for ln in ax.get_lines() if ln.get_linewidth() == OWN_EDGE_LW]
    return shared, own


def test_a_shared_envelope_is_drawn_once_in_a_neutral_style(logs):
    """Four runs under one funnel: each error panel has two edge lines (not eight), neutral grey and solid, unlike
    every run's colour and dash; the legend says 'envelope edges' once."""
    from tvblf_cli.figures import Style, load_runs, plot_position_error
    from tvblf_cli.figures.style import RUN_COLORS

    runs = load_runs([logs["funnel"]] * 4)
    fig = plot_position_error(runs, Style())
    for ax in fig.axes[:7]:
        shared, own = _edge_lines(ax)
        assert len(shared) == 2 and not own
        assert all(ln.get_linestyle() == "-" for ln in shared)
        runs_lines = [ln for ln in ax.get_lines() if ln.get_color() in RUN_COLORS]
        assert len(runs_lines) == 4  # the four errors, nothing else in a run's colour
    assert _texts(fig).count("envelope edges") == 1


def test_an_envelope_only_one_run_has_is_drawn_in_its_colour(logs):
    """The funnel run beside three runs of the wide envelope: the wide envelope is the shared one (the largest
    group); the funnel's edges come in the funnel run's colour, dotted, labelled with that run."""
    from tvblf_cli.figures import Style, load_runs, plot_position_error
    from tvblf_cli.figures.style import RUN_COLORS
    from tvblf_cli.figures.tracking import envelope_groups

    runs = load_runs([logs["fig1"], logs["funnel"], logs["fig1"], logs["nosat"]])
    assert envelope_groups(runs, 0) == [[0, 2, 3], [1]]
    fig = plot_position_error(runs, Style())
    panels = [_edge_lines(ax) for ax in fig.axes[:7]]
    assert any(own for _, own in panels)
    for _, own in panels:
        assert all(ln.get_color() == RUN_COLORS[1] for ln in own)
    assert any(t.startswith("envelope of ") and runs[1].label in t for t in _texts(fig))


def test_band_figure_shows_every_run_on_one_scale_with_the_edges_once(logs):
    """The band figure: |u| is the metric's band use (analysis.metrics, a second implementation), the edges u = +-1
    are two neutral lines per panel however many runs, and each panel notes every run's peak |u|."""
    from tvblf_cli.analysis import metrics
    from tvblf_cli.figures import Style, load_runs, plot_band
    from tvblf_cli.figures.band import Y_LIMIT, signed_band_use
    from tvblf_cli.logs import read_log

    runs = load_runs([logs["funnel"], logs["fig1"], logs["funnel"]])
    np.testing.assert_allclose(np.abs(signed_band_use(runs[0])), metrics.band_use(read_log(logs["funnel"])),
                               rtol=1e-12)
    fig = plot_band(runs, Style())
    peaks = [np.abs(signed_band_use(r)).max(axis=0) for r in runs]
    for j, ax in enumerate(fig.axes[:7]):
        shared, own = _edge_lines(ax)
        assert len(shared) == 2 and not own
        assert ax.get_ylim() == (-Y_LIMIT, Y_LIMIT)
        note = ax.get_title("right")
        assert note.startswith("peak |u| ") and note.count("|") == 2 + 2  # "|u|" and two separators
        assert f"{peaks[1][j]:.3g}" in note
    assert _texts(fig).count("band edges (u = ±1)") == 1


def test_binding_funnel_is_drawn_in_the_error_panels(logs):
    from tvblf_cli.figures import Style, load_runs, plot_position_error

    runs = load_runs([logs["funnel"]])
    fig = plot_position_error(runs, Style())
    assert "outside the envelope" in _texts(fig)
    # the band ends at 0.5 mrad on both sides; the error panels (in mrad) reach it
    for ax in fig.axes[:7]:
        lo, hi = ax.get_ylim()
        assert lo < -0.5 and hi > 0.5
        assert "margin" in ax.get_title("right") and "off scale" not in ax.get_title("right")


def test_failed_run_is_plotted_and_marked(run_cli, logs, tmp_path):
    import h5py

    log = tmp_path / "stopped.h5"
    shutil.copy(logs["fig1"], log)
    with h5py.File(log, "r+") as f:
        f.attrs["status"] = "interrupted"
        f.attrs["status_reason"] = "SIGINT at t = 1 s"
    from tvblf_cli.figures import Style, load_runs, plot_velocity_error

    fig = plot_velocity_error(load_runs([log]), Style())
    assert any("INTERRUPTED: SIGINT at t = 1 s" in t for t in _texts(fig))
    res = run_cli("plot", log, "--dpi", str(PNG_DPI), "-f", "torque", "--out", tmp_path / "f")
    assert res.returncode == 0, res.stderr
    _not_blank(read_png(tmp_path / "f" / "torque.png"))


def test_disturbance_window_is_shaded(logs):
    from tvblf_cli.figures import Style, Window, load_runs, plot_torque

    runs = load_runs([logs["fig1"]])
    runs[0].windows = (Window(0.3, 0.6, "drag"),)
    texts = _texts(plot_torque(runs, Style()))
    assert "drag active" in texts


@pytest.mark.parametrize("attrs, expected", [
    ({}, []),
    ({"disturbance_windows": json.dumps([{"index": 0, "kind": "drag", "start": 4.5, "end": 14.0,
                                          "active_in_run": True}])}, [(4.5, 14.0, "drag")]),
    ({"disturbance_windows": json.dumps([{"kind": "payload", "start": 2.0, "end": None}])},
     [(2.0, float("inf"), "payload")]),
    ({"disturbance_windows": json.dumps([{"kind": "drag", "start": 30.0, "end": 40.0, "active_in_run": False}])}, []),
    ({"disturbance_windows": "[[1, 2], [3, 4]]"}, [(1.0, 2.0, "disturbance"), (3.0, 4.0, "disturbance")]),
    ({"disturbance_windows": "not json"}, []),
    ({"drag_window": np.array([4.5, 14.0])}, [(4.5, 14.0, "drag")]),
    ({"scenario_yaml": "disturbances:\n- {kind: wrench, start: 1.0, end: 2.0}\n"}, [(1.0, 2.0, "wrench")]),
    ({"scenario_yaml": "disturbances: []\n"}, []),
])
def test_disturbance_windows_are_read_tolerantly(attrs, expected):
    from tvblf_cli.figures import disturbance_windows

    assert [(w.start, w.end, w.label) for w in disturbance_windows(attrs)] == expected


def test_minmax_decimation_keeps_the_extremes():
    from tvblf_cli.figures import minmax_decimate

    rng = np.random.default_rng(1)
    t = np.linspace(0, 10, 100_003)
    y = np.sin(t) + 0.1 * rng.standard_normal(t.size)  # a chattering signal
    tt, yy = minmax_decimate(t, y, 2000)
    assert len(tt) <= 2000 + 10
    assert np.all(np.diff(tt) > 0)
    # the drawn envelope is the signal's: global extremes and every bucket's extremes are kept exactly
    assert yy.max() == y.max() and yy.min() == y.min()
    assert tt[0] == t[0] and tt[-1] == t[-1]


def test_plotting_leaves_global_matplotlib_state_alone(logs):
    import sys

    import matplotlib

    from tvblf_cli.figures import FIGURES, Style, load_runs

    # dict.items reads the stored values: RcParams.__getitem__('backend') would itself import pyplot
    before = dict(dict.items(matplotlib.rcParams))
    pyplot_before = "matplotlib.pyplot" in sys.modules  # imported by another test of the session (tune's figures)
    runs = load_runs([logs["fig1"]])
    for name in ("position_error", "reference"):
        FIGURES[name](runs, Style(size="single"))
    after = dict(dict.items(matplotlib.rcParams))
    assert {k: v for k, v in after.items() if before.get(k) != v} == {}
    assert pyplot_before or "matplotlib.pyplot" not in sys.modules


def test_bad_input_is_one_line_exit_2_and_writes_nothing(run_cli, monkeypatch, capsys, logs, tmp_path):
    import h5py

    truncated = tmp_path / "truncated.h5"
    truncated.write_bytes(logs["fig1"].read_bytes()[:4000])
    text = tmp_path / "notes.h5"
    text.write_text("not a log\n")
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as f:
        f["x"] = np.zeros(3)
    cases = [
        ((truncated,), "truncated.h5"),
        ((text,), "not an HDF5 file"),
        ((foreign,), "not a tvblf run log"),
        ((tmp_path / "missing.h5",), "no such file"),
        ((logs["fig1"], foreign), "foreign.h5"),  # the good first log is not plotted either
        ((logs["fig1"], "--figure", "bode"), "--figure: unknown figure 'bode'"),
        ((logs["fig1"], "--format", "jpg"), "--format: unknown format 'jpg'"),
        ((logs["fig1"], "--dpi", "72"), "--dpi: 72"),
        ((tmp_path,), "is a directory"),
    ]
    out = tmp_path / "out"
    res = run_cli("plot", truncated, "--out", out)  # one real process: exit code and stderr as a user sees them
    assert res.returncode == 2 and len(res.stderr.strip().splitlines()) == 1 and "Traceback" not in res.stderr
    for args, expected in cases:
        code, err = main_in_process(monkeypatch, capsys, "plot", *args, "--out", out)
        assert code == 2, (args, err)
        lines = err.strip().splitlines()
        assert len(lines) == 1 and expected in lines[0], (args, err)
        assert not out.exists(), args


def test_tick_labels_never_need_a_multiplier(logs):
    """Joints of very different sizes share one unit (mrad/s below 1 rad/s), so no panel shows a '1e-3' offset."""
    from tvblf_cli.figures import Style, load_runs, plot_velocity_error

    runs = load_runs([logs["fig1"]])
    t = runs[0].time
    runs[0].signals["state/dq"][:, 3] += 0.3 * np.sin(20 * t)  # joint 4: 0.3 rad/s, the others a few mrad/s
    fig = plot_velocity_error(runs, Style())
    fig.draw_without_rendering()
    assert "mrad/s" in "".join(_texts(fig))
    for ax in fig.axes[:7]:
        assert ax.yaxis.get_offset_text().get_text() == ""


def test_isolated_spike_is_clipped_and_marked_unless_the_run_failed(logs):
    from tvblf_cli.figures import Style, load_runs, plot_acceleration_error

    runs = load_runs([logs["fig1"]])
    # a one-sample impulse (as a force step gives): 0.1 % of this 1000-row log, below the 0.25 % clipping quantile
    runs[0].signals["state/ddq"][500, 0] += 1000.0
    fig = plot_acceleration_error(runs, Style())
    lo, hi = fig.axes[0].get_ylim()
    # the rest of joint 1's acceleration error is tens of mrad/s^2 at most: the axis must not stretch to 1000
    assert hi < 1.0 and "peak beyond the axis" in _texts(fig)
    runs[0].status = "diverged"
    fig = plot_acceleration_error(runs, Style())
    assert fig.axes[0].get_ylim()[1] > 1000.0  # a failed run's extremes are the story: never clipped


def test_estimate_of_a_law_without_w_bar_says_so(tmp_path):
    from tests.conftest import EXAMPLES
    from tvblf_cli.figures import Style, load_runs, plot_estimate
    from tvblf_cli.scenario import load_scenario
    from tvblf_cli.sim.driver import run

    log = run(load_scenario(EXAMPLES / "pd.yaml", ["duration=0.5"]), tmp_path).path
    fig = plot_estimate(load_runs([log]), Style())
    texts = _texts(fig)
    # pd has neither W̄ (so N = τ − W̄θ̈ is NaN in the log) nor an estimate: each panel says so instead of staying empty
    assert texts.count("not defined for pd:\nno W̄ and no estimate N̂ in the log") == 7
