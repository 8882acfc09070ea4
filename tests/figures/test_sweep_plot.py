"""Sweep figures from summary data: the numbers drawn are the summary's (worst joint, medians over samples), and
runs that did not complete are left out and marked."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from tvblf_cli.errors import LogFormatError
from tvblf_cli.experiments.sweep import SUMMARY_FORMAT
from tvblf_cli.figures.sweep import (SweepData, heatmap_figure, line_figure, lines_figure, load_sweep,
                                  monte_carlo_figure, sweep_figures, write_sweep_figures)

JOINTS = [f"joint{i + 1}" for i in range(7)]


def _run(values: dict, rms: list[float], margin: list[float], status: str = "completed") -> dict:
    return {"status": status, "values": values, "metrics": {"rms_e1": rms, "min_margin": margin}}


def _grid2() -> SweepData:
    """k2 in (10, 20, 30) x k1 in (2, 4); rms_e1 on joint j = k1 * k2 / 1000 + j / 1e4 (worst: joint 7)."""
    runs = []
    for k2 in (10, 20, 30):
        for k1 in (2, 4):
            rms = [k1 * k2 / 1000 + j / 1e4 for j in range(7)]
            margin = [1.0 - k1 / 10 - j / 100 for j in range(7)]
            status = "diverged" if (k2, k1) == (30, 4) else "completed"
            runs.append(_run({"controller.k2": k2, "controller.k1": k1}, rms, margin, status))
    axes = [{"key": "controller.k2", "kind": "grid", "spec": "10,20,30", "values": [10, 20, 30]},
            {"key": "controller.k1", "kind": "grid", "spec": "2,4", "values": [2, 4]}]
    return SweepData(Path("."), axes, ["rms_e1", "min_margin"], JOINTS, runs)


def test_heat_map_shows_the_worst_joint_and_masks_runs_that_did_not_complete():
    data = _grid2()
    fig = heatmap_figure(data, "rms_e1")
    image = fig.axes[0].images[0].get_array()
    expected = np.array([[k1 * k2 / 1000 + 6 / 1e4 for k2 in (10, 20, 30)] for k1 in (2, 4)])  # rows: k1
    assert image.mask[1, 2] and not image.mask[0, 2]  # (k2=30, k1=4) diverged: no value drawn
    np.testing.assert_allclose(image.data[~image.mask], expected[~image.mask], rtol=0, atol=0)
    # margins speak through their smallest joint (joint 7 here)
    margin = heatmap_figure(data, "min_margin").axes[0].images[0].get_array()
    assert margin[0, 0] == pytest.approx(1.0 - 0.2 - 0.06, abs=1e-15)
    assert "1 of 6 runs not completed" in fig.get_suptitle()


def test_line_plot_has_every_joint_and_the_worst_and_marks_failures():
    data = _grid2()
    data.axes = data.axes[:1]
    data.runs = [r for r in data.runs if r["values"]["controller.k1"] == 2]
    data.runs[1]["status"] = "failed"
    fig = line_figure(data, "rms_e1")
    lines = {line.get_label(): line for line in fig.axes[0].get_lines()}
    worst = lines["worst joint"].get_ydata()
    np.testing.assert_array_equal(worst[[0, 2]], [2 * 10 / 1000 + 6e-4, 2 * 30 / 1000 + 6e-4])
    assert np.isnan(worst[1])
    assert all(name in lines for name in JOINTS)
    assert list(lines["run not completed"].get_xdata()) == [20]


def test_two_axes_with_few_values_also_draw_one_line_per_value():
    data = _grid2()
    fig = lines_figure(data, "rms_e1")
    lines = {line.get_label(): line.get_ydata() for line in fig.axes[0].get_lines()}
    np.testing.assert_array_equal(lines["controller.k1 = 2"], [2 * k2 / 1000 + 6e-4 for k2 in (10, 20, 30)])
    assert np.isnan(lines["controller.k1 = 4"][2])  # (k2 = 30, k1 = 4) diverged
    assert fig.axes[0].get_xscale() == "linear"  # 10 to 30: not worth a log scale
    assert "lines_rms_e1" in [stem for stem, _ in sweep_figures(data, ["rms_e1"])]
    # a gain from 3 to 1000 (a factor 333) is drawn on a log axis
    data.axes[0] = {"key": "controller.k2", "kind": "grid", "spec": "3,1000", "values": [3, 300, 1000]}
    for run, k2 in zip(data.runs, (3, 3, 300, 300, 1000, 1000)):
        run["values"]["controller.k2"] = k2
    assert lines_figure(data, "rms_e1").axes[0].get_xscale() == "log"


def test_monte_carlo_histogram_counts_every_completed_sample():
    rng = np.random.default_rng(0)
    runs = []
    for i, mass in enumerate(rng.uniform(5, 15, 40)):
        status = "failed" if i in (3, 17) else "completed"
        runs.append(_run({"disturbances.0.mass": float(mass)}, [mass / 1000] * 7, [1.0] * 7, status))
    data = SweepData(Path("."), [{"key": "disturbances.0.mass", "kind": "random", "spec": "uniform(5,15)",
                                  "dist": "uniform", "params": [5, 15]}], ["rms_e1"], JOINTS, runs, 40)
    fig = monte_carlo_figure(data, "rms_e1")
    hist_ax, scatter_ax = fig.axes[:2]
    assert hist_ax.get_legend().get_texts()[0].get_text() == "all samples (n=38)"  # 40 minus the 2 failed
    # the scatter holds exactly the completed samples, at their sampled mass
    dots = scatter_ax.get_lines()[0]
    completed = [r for r in runs if r["status"] == "completed"]
    x = np.asarray(dots.get_xdata(), dtype=float)
    y = np.asarray(dots.get_ydata(), dtype=float)
    ok = ~np.isnan(y)
    assert ok.sum() == len(completed) == 38
    np.testing.assert_array_equal(y[ok], (x[ok] / 1000) * 1e3)  # rad below 1: drawn in mrad, as it says
    assert scatter_ax.get_ylabel().endswith("[mrad]") and hist_ax.get_xlabel().endswith("[mrad]")
    assert [name for name, _ in sweep_figures(data)] == ["mc_rms_e1"]


def test_histograms_per_grid_point_when_few():
    runs = [_run({"a.b": float(v), "c.d": k}, [v * k] * 7, [1.0] * 7) for k in (1, 2) for v in np.linspace(0, 1, 9)]
    data = SweepData(Path("."), [{"key": "c.d", "kind": "grid", "spec": "1,2", "values": [1, 2]},
                                 {"key": "a.b", "kind": "random", "spec": "uniform(0,1)", "dist": "uniform",
                                  "params": [0, 1]}], ["rms_e1"], JOINTS, runs, 9)
    fig = monte_carlo_figure(data, "rms_e1")
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert labels == ["c.d=1 (n=9)", "c.d=2 (n=9)"]
    assert [name for name, _ in sweep_figures(data)] == ["line_rms_e1", "mc_rms_e1"]


def _write_summary(folder: Path, data: SweepData) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "summary.csv").write_text("run\n")
    doc = {"format": SUMMARY_FORMAT, "axes": data.axes, "metrics": data.metrics, "joints": data.joints,
           "runs": data.runs, "samples": data.samples}
    (folder / "summary.json").write_text(json.dumps(doc))


def test_write_sweep_figures_and_bad_folders(tmp_path):
    _write_summary(tmp_path / "s", _grid2())
    written = write_sweep_figures(tmp_path / "s", formats=("png", "pdf"), dpi=150)
    # two grid axes, the second with 2 values: heat maps, and lines per value of the second axis
    assert sorted(p.name for p in written) == ["heatmap_min_margin.pdf", "heatmap_min_margin.png",
                                               "heatmap_rms_e1.pdf", "heatmap_rms_e1.png",
                                               "lines_min_margin.pdf", "lines_min_margin.png",
                                               "lines_rms_e1.pdf", "lines_rms_e1.png"]
    assert all(p.parent == tmp_path / "s" / "plots" and p.stat().st_size > 1000 for p in written)
    with pytest.raises(LogFormatError, match="no summary.json"):
        load_sweep(tmp_path)
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "summary.json").write_text("{}")
    with pytest.raises(LogFormatError, match="not a tvblf sweep summary"):
        load_sweep(tmp_path / "bad")
    with pytest.raises(LogFormatError, match="metric 'nope' is not in the summary"):
        sweep_figures(load_sweep(tmp_path / "s"), ["nope"])
