"""`tvblf plot` for a paper (issue 29): labels, a joint subset, a time window, the notes' RMS over compare's window,
every run's margin in the envelope panel, a single-column figure that fits a column, integer sweep histograms; and
the figures drawn in parallel are the figures drawn one after another, pixel for pixel."""

from __future__ import annotations

import csv
import inspect
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import PAPER, cli_in_process, read_png

DPI = "150"


class _Res:
    def __init__(self, code: int, out: str, err: str) -> None:
        self.returncode, self.stdout, self.stderr = code, out, err


@pytest.fixture
def cli(monkeypatch, capsys):
    """`tvblf ARGS` through the console entry point, in this process (exit code, stdout, stderr)."""
    return lambda *args: _Res(*cli_in_process(monkeypatch, capsys, *args))


@pytest.fixture(scope="module")
def logs(tmp_path_factory) -> dict[str, Path]:
    """Two 2 s runs of the Fig. 1 scenario (with and without the saturation term) and a 2 s funnel run that binds."""
    from tvblf_cli.scenario import load_scenario
    from tvblf_cli.sim.driver import run

    out = tmp_path_factory.mktemp("paper_logs")
    return {
        "fig1": run(load_scenario(PAPER / "fig1_tracking.yaml", ["duration=2"]), out).path,
        "nosat": run(load_scenario(PAPER / "fig1_tracking.yaml",
                                   ["duration=2", "name=fig1_k3_zero", "controller.k3=0"]), out).path,
        "funnel": run(load_scenario(PAPER / "fig1_tracking.yaml", [
            "duration=2", "name=funnel", "envelope={kind: funnel, below: {initial: 0.2, final: 0.0005, rate: 15}, "
            "above: {initial: 0.2, final: 0.0005, rate: 15}}"]), out).path,
    }


def _texts(fig) -> list[str]:
    from matplotlib.text import Text

    return [t.get_text() for t in fig.findobj(Text)]


def _notes(fig) -> list[str]:
    """The right-hand note of each panel that has one, in panel order."""
    return [ax._right_title.get_text() for ax in fig.axes if ax._right_title.get_text()]


def test_the_notes_rms_is_compare_s_rms_on_every_joint(logs, tmp_path, cli):
    """Both start at t = 1 s by default (compare --after), and at the same --after when given."""
    from tvblf_cli.commands.compare import compare
    from tvblf_cli.commands.plot import plot
    from tvblf_cli.figures import FIGURES, Style, load_runs
    from tvblf_cli.figures.data import RMS_AFTER

    default = {name: inspect.signature(f).parameters["after"].default for name, f in (("compare", compare),
                                                                                      ("plot", plot))}
    assert default["compare"] == default["plot"] == RMS_AFTER == 1.0
    for after in (None, 0.5):
        extra = [] if after is None else ["--after", str(after)]
        table = tmp_path / f"cmp{after}.csv"
        res = cli("compare", logs["fig1"], logs["fig1"], "--csv", table, *extra)
        assert res.returncode == 0, res.stderr
        rows = list(csv.DictReader(table.read_text().splitlines()))
        runs = load_runs([logs["fig1"]], after=RMS_AFTER if after is None else after)
        for figure, metric in (("position_error", "rms_e1"), ("velocity_error", "rms_de1")):
            fig = FIGURES[figure](runs, Style())
            notes = _notes(fig)[:7]
            assert f"notes over t ≥ {RMS_AFTER if after is None else after:g} s" in " ".join(_texts(fig))
            for j, note in enumerate(notes):
                row = next(r for r in rows if r["metric"] == metric and r["joint"] == f"joint{j + 1}")
                expected = float(row["value"]) * 1e3  # mrad, mrad/s: every error of this run is below 1
                shown = float(note.split("RMS ")[1].split()[0])
                assert shown == pytest.approx(float(f"{expected:.3g}"), rel=0, abs=0), (figure, j, note)
    # and not the whole record's RMS, which is what the panels said before (the transient in t < 1 s counts there)
    runs = load_runs([logs["fig1"]], after=0.0)
    whole = _notes(FIGURES["position_error"](runs, Style()))[0]
    steady = _notes(FIGURES["position_error"](load_runs([logs["fig1"]]), Style()))[0]
    assert whole.split(" · ")[0] != steady.split(" · ")[0]


def test_labels_in_order_and_as_name_label_pairs(logs, cli, tmp_path):
    from tvblf_cli.figures import FIGURES, Style, load_runs

    two = [logs["fig1"], logs["nosat"]]
    for labels in (["with sat", "without sat"], ["fig1_k3_zero:without sat", "fig1_tracking:with sat"]):
        texts = _texts(FIGURES["velocity_error"](load_runs(two, labels=labels), Style()))
        assert texts.count("with sat") == 1 and texts.count("without sat") == 1, labels
        assert "fig1_tracking (tvblf_nn)" not in texts
    # one pair: that run relabelled, the other keeps its default
    texts = _texts(FIGURES["torque"](load_runs(two, labels=["fig1_k3_zero:k3 = 0"]), Style()))
    assert "k3 = 0" in texts and "fig1_tracking (tvblf_nn)" in texts
    res = cli("plot", *two, "--label", "A", "--label", "B", "-f", "torque", "--dpi", DPI, "-o", tmp_path / "ok")
    assert res.returncode == 0, res.stderr
    for bad, says in ((["--label", "only one"], "1 label(s) for 2 log(s)"), (["--label", "fig1_tracking:"], "empty")):
        res = cli("plot", *two, *bad, "-o", tmp_path / "bad")
        assert res.returncode == 2 and says in res.stderr and "Traceback" not in res.stderr, res.stderr
        assert len(res.stderr.strip().splitlines()) == 1
        assert not (tmp_path / "bad").exists()


def test_two_logs_of_one_scenario_are_told_apart(logs, tmp_path):
    import shutil

    from tvblf_cli.figures import load_runs

    copy = tmp_path / "fig1_again.h5"
    shutil.copy(logs["fig1"], copy)
    labels = [r.label for r in load_runs([logs["fig1"], copy])]
    assert len(set(labels)) == 2 and "fig1_again" in labels[1], labels


def test_a_joint_subset_draws_those_joints_only(logs, cli, tmp_path):
    from tvblf_cli.figures import FIGURES, Style, load_runs

    runs = load_runs([logs["fig1"]], joints="1,3,7")
    for name in ("position_error", "velocity_error", "torque", "estimate"):
        texts = _texts(FIGURES[name](runs, Style()))
        assert [t for t in texts if t.startswith("joint ") and "envelope" not in t] == ["joint 1", "joint 3",
                                                                                         "joint 7"], name
    assert "joints 1, 3, 7" in _texts(FIGURES["reference"](runs, Style()))
    res = cli("plot", logs["fig1"], "--joints", "2-4", "-f", "velocity_error", "--dpi", DPI, "-o", tmp_path)
    assert res.returncode == 0, res.stderr
    res = cli("plot", logs["fig1"], "--joints", "1,9", "-o", tmp_path / "bad")
    assert res.returncode == 2 and "joint 9 is not in fig1_tracking, which has 7" in res.stderr, res.stderr
    assert not (tmp_path / "bad").exists()


def test_a_time_window_draws_its_rows_and_refuses_an_empty_one(logs, cli, tmp_path):
    from tvblf_cli.figures import FIGURES, Style, load_runs

    runs = load_runs([logs["fig1"]], start=0.5, end=1.5)
    assert runs[0].time[0] >= 0.5 - 1e-12 and runs[0].time[-1] <= 1.5 + 1e-12
    fig = FIGURES["torque"](runs, Style())
    lo, hi = fig.axes[0].get_xlim()
    assert lo == pytest.approx(0.5, abs=1e-9) and hi == pytest.approx(1.5, abs=2e-3)
    for bad, says in ((["--from", "1.5", "--to", "0.5"], "the window is empty"),
                      (["--from", "30"], "fewer than 2 rows"), (["--from", "-1"], "0 or more")):
        res = cli("plot", logs["fig1"], *bad, "-o", tmp_path / "bad")
        assert res.returncode == 2 and says in res.stderr, (bad, res.stderr)
        assert not (tmp_path / "bad").exists()


def test_the_envelope_panel_gives_every_run_s_smallest_margin(logs):
    from tvblf_cli.analysis.metrics import all_metrics
    from tvblf_cli.figures import Style, load_runs, plot_position_error
    from tvblf_cli.logs import read_log

    per_joint = [all_metrics(read_log(logs[k]))["min_margin"] for k in ("fig1", "funnel")]
    closest = int(np.argmin(np.minimum(*per_joint)))
    for order in (("fig1", "funnel"), ("funnel", "fig1")):  # whichever run comes first
        panel = plot_position_error(load_runs([logs[k] for k in order]), Style()).axes[7]
        assert panel.get_title(loc="left").startswith(f"joint {closest + 1}:")
        note = panel._right_title.get_text()
        parts = note.split("|")
        assert len(parts) == 2, note
        for part, key in zip(parts, order):
            m = float(np.min(per_joint[("fig1", "funnel").index(key)]))
            assert f"{m:.3g}" in part or f"{m * 1e3:.3g}" in part, (note, key, m)


def test_a_single_column_figure_of_seven_joints_fits_a_column(logs, cli, tmp_path):
    res = cli("plot", logs["fig1"], "--size", "single", "-f", "position_error", "-f", "torque", "--dpi", DPI,
                  "-o", tmp_path)
    assert res.returncode == 0, res.stderr
    for name in ("position_error", "torque"):
        h, w = read_png(tmp_path / f"{name}.png").shape[:2]
        assert w == round(3.5 * 150)
        assert h <= 6.0 * 150, (name, h / 150)  # a 9.5 in column keeps room for the caption


def test_sweep_histograms_count_whole_runs_with_units(tmp_path):
    from tvblf_cli.figures.sweep import SweepData, monte_carlo_figure

    runs = [{"status": "completed", "values": {"robot.payload": 0.1 * i},
             "metrics": {"rms_e1": [0.001 * (1 + (i % 5))] * 7, "max_band_use": [0.5] * 7}} for i in range(9)]
    axes = [{"key": "robot.payload", "kind": "random", "spec": "uniform(0, 1)", "values": None}]
    data = SweepData(tmp_path, axes, ["rms_e1", "max_band_use"], [f"joint{i + 1}" for i in range(7)], runs)
    for metric, unit in (("rms_e1", "[mrad]"), ("max_band_use", "[1]")):  # rad below 1: in mrad, as run figures
        fig = monte_carlo_figure(data, metric)
        hist = fig.axes[0]
        fig.canvas.draw()
        ticks = [t for t in hist.get_yticks() if hist.get_ylim()[0] <= t <= hist.get_ylim()[1]]
        assert ticks and all(float(t).is_integer() for t in ticks), ticks
        assert hist.get_ylabel() == "runs [count]" and hist.get_xlabel().endswith(unit)


def test_figures_drawn_in_parallel_are_the_figures_drawn_one_by_one(logs, tmp_path, cli):
    names = ["position_error", "band"]
    args = [a for n in names for a in ("-f", n)]
    for jobs in ("1", "2"):
        res = cli("plot", logs["fig1"], logs["funnel"], *args, "--dpi", DPI, "--jobs", jobs, "-o",
                      tmp_path / jobs)
        assert res.returncode == 0, res.stderr
        assert [Path(p).name for p in res.stdout.split()] == [f"{n}.png" for n in names]  # in the order asked
    for name in names:
        np.testing.assert_array_equal(read_png(tmp_path / "1" / f"{name}.png"),
                                      read_png(tmp_path / "2" / f"{name}.png"))
    res = cli("plot", logs["fig1"], "--jobs", "0", "-o", tmp_path / "bad")
    assert res.returncode == 2 and "--jobs" in res.stderr
