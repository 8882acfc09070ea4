"""`tvblf compare`: the article's Fig. 1/2/3 logs side by side, the common time span, and refused inputs."""

from __future__ import annotations

import csv
import json

import h5py
import numpy as np
import pytest

from tvblf_cli.analysis import compare as cmp
from tvblf_cli.analysis import metrics
from tvblf_cli.errors import LogFormatError, TvblfError
from tvblf_cli.logs import read_log
from tvblf_cli.scenario import load_scenario
from tvblf_cli.sim.driver import run
from tests.conftest import EXAMPLES, PAPER


@pytest.fixture(scope="module")
def paper_logs(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    return {name: run(load_scenario(PAPER / f"{name}.yaml"), out).path
            for name in ("fig1_tracking", "fig2_unconstrained", "fig3_no_sat")}


def test_compare_fig1_2_3_prints_the_table_and_writes_json_and_csv(paper_logs, run_cli, tmp_path):
    js, cs = tmp_path / "cmp.json", tmp_path / "cmp.csv"
    res = run_cli("compare", paper_logs["fig1_tracking"], paper_logs["fig2_unconstrained"],
                  paper_logs["fig3_no_sat"], "--json", js, "--csv", cs)
    assert res.returncode == 0, res.stderr
    for name in metrics.METRICS:
        assert f"{name} [" in res.stdout
    assert "fig1_tracking [tvblf_nn] (baseline)" in res.stdout and "fig2_unconstrained [nn]" in res.stdout
    assert "ratio to baseline" in res.stdout
    data = json.loads(js.read_text())
    assert data["baseline"] == str(paper_logs["fig1_tracking"])
    assert [r["scenario"] for r in data["runs"]] == ["fig1_tracking", "fig2_unconstrained", "fig3_no_sat"]
    assert [r["controller"] for r in data["runs"]] == ["tvblf_nn", "nn", "tvblf_nn"]
    for r in data["runs"]:
        assert set(r) >= {"file", "scenario", "controller", "metrics"}
        assert list(r["metrics"]) == list(metrics.METRICS)
        assert all(len(v) == 7 for v in r["metrics"].values())
    # the JSON holds exactly what all_metrics computes from each log
    direct = metrics.all_metrics(read_log(paper_logs["fig2_unconstrained"]))
    np.testing.assert_allclose(data["runs"][1]["metrics"]["rms_e1"], direct["rms_e1"], rtol=1e-15)
    assert all(v == 1.0 for v in data["runs"][0]["ratio_to_baseline"]["rms_e1"])
    with cs.open() as fh:
        rows = list(csv.DictReader(fh))
    joint_rows = [r for r in rows if r["joint"] != "flange"]  # the flange's metrics: one row per run and metric
    assert len(joint_rows) == 3 * len(metrics.METRICS) * 7
    assert {r["metric"] for r in joint_rows} == set(metrics.METRICS)
    assert len(rows) - len(joint_rows) == 3 * len(metrics.TASK_METRICS)
    assert {r["metric"] for r in rows if r["joint"] == "flange"} == set(metrics.TASK_METRICS)


def test_different_durations_are_compared_on_the_common_span(paper_logs, tmp_path):
    short = run(load_scenario(PAPER / "fig2_unconstrained.yaml", ["duration=5", "name=short"]), tmp_path).path
    result = cmp.compare(paper_logs["fig1_tracking"], [short])
    assert result.span == pytest.approx((0.0, 4.999))
    assert any("common span" in note for note in result.notes)
    # the baseline's metrics are those of its first 5 s only
    base = metrics.all_metrics(metrics.restrict(read_log(paper_logs["fig1_tracking"]), 0.0, 4.999))
    for name, values in base.items():
        np.testing.assert_array_equal(result.runs[0].metrics[name], values, err_msg=name)
    assert "note: the logs cover different time spans" in cmp.format_table(result)


def test_different_time_grids_and_trajectories_are_said(paper_logs, tmp_path):
    coarse = run(load_scenario(PAPER / "fig1_tracking.yaml", ["duration=3", "simulation.log_every=5",
                                                              "trajectory.amplitude=0.5", "name=coarse"]),
                 tmp_path).path
    result = cmp.compare(paper_logs["fig1_tracking"], [coarse])
    assert any("different time grids" in note for note in result.notes)
    assert any("different reference trajectories" in note for note in result.notes)


def test_ratio_rules():
    r = cmp.ratio(np.array([2.0, 0.0, 3.0, np.nan]), np.array([4.0, 0.0, 0.0, 1.0]))
    assert r[0] == 0.5 and r[1] == 1.0 and np.isinf(r[2]) and np.isnan(r[3])


def test_non_tvblf_files_are_refused_with_one_line(paper_logs, run_cli, tmp_path):
    text = tmp_path / "notes.h5"
    text.write_text("not a log\n")
    plain = tmp_path / "plain.h5"
    with h5py.File(plain, "w") as f:
        f["x"] = np.zeros(3)
    js = tmp_path / "out.json"
    for bad in (text, plain, tmp_path / "missing.h5"):
        res = run_cli("compare", paper_logs["fig1_tracking"], bad, "--json", js)
        assert res.returncode == 2, res.stderr
        lines = res.stderr.strip().splitlines()
        assert len(lines) == 1 and str(bad) in lines[0] and "Traceback" not in res.stderr
        assert not js.exists()


def test_other_schema_version_is_refused(paper_logs, tmp_path):
    import shutil

    other = tmp_path / "v99.h5"
    shutil.copy(paper_logs["fig3_no_sat"], other)
    with h5py.File(other, "a") as f:
        f.attrs["schema_version"] = 99
    with pytest.raises(LogFormatError, match="schema_version 99"):
        cmp.compare(paper_logs["fig1_tracking"], [other])


def test_bad_options_are_refused_before_any_output(paper_logs, run_cli, tmp_path):
    base = paper_logs["fig1_tracking"]
    res = run_cli("compare", base, base, "--json", tmp_path / "no" / "such" / "dir.json")
    assert res.returncode == 2 and "does not exist" in res.stderr
    with pytest.raises(TvblfError, match="--after"):
        cmp.compare(base, [base], after=-1.0)
    with pytest.raises(TvblfError, match=r"--after 50 s: past the end of every log \(the longest ends at t = 19.999"):
        cmp.compare(base, [base], after=50.0)


def test_a_run_that_diverged_before_after_gets_nan_metrics_not_an_error(paper_logs, tmp_path, write_scenario):
    """A diverged log is a result: its steady-state window is empty (NaN, docs/metrics.md), its constraint metrics
    cover the common span, and a note says why."""
    from tvblf_cli.errors import SimulationDiverged

    path = write_scenario({"duration": 2.0, "robot": {"armature": "none", "torque_limits": "none"}}, name="div.yaml")
    with pytest.raises(SimulationDiverged):
        run(load_scenario(path), tmp_path)
    diverged = tmp_path / "div.h5"
    result = cmp.compare(paper_logs["fig1_tracking"], [diverged], after=1.0)
    got = result.runs[1].metrics
    assert np.all(np.isnan(got["rms_e1"])) and np.all(np.isnan(got["tv_tau"]))
    assert np.all(np.isfinite(got["min_margin"]))
    assert any("before --after 1 s" in note for note in result.notes)


def test_chattering_shows_up_in_the_comparison(tmp_path):
    """The sign-function SMC against its boundary-layer version: every chattering ratio is large."""
    smooth = run(load_scenario(EXAMPLES / "smc.yaml", ["duration=3"]), tmp_path).path
    sharp = run(load_scenario(EXAMPLES / "smc_sign.yaml", ["duration=3"]), tmp_path).path
    result = cmp.compare(smooth, [sharp])
    ratios = result.runs[1].ratio
    # sign(s) switches by 2K at 1 kHz (K = 2..20 N m) where the boundary-layer law's torque follows sin t
    assert np.all(ratios["tv_tau"] > 100) and np.all(ratios["zcr_dde1"] > 10)


def test_cutoff_has_one_name_and_the_old_one_still_works(paper_logs, run_cli, tmp_path):
    """--cutoff-hz as in tvblf sweep; --cutoff (its former name) is a hidden alias of it."""
    base, other = paper_logs["fig1_tracking"], paper_logs["fig3_no_sat"]
    outs = []
    for option in ("--cutoff-hz", "--cutoff"):
        js = tmp_path / f"{option.strip('-')}.json"
        res = run_cli("compare", base, other, option, "25", "--json", js)
        assert res.returncode == 0, res.stderr
        outs.append(json.loads(js.read_text()))
    assert outs[0]["cutoff_hz"] == outs[1]["cutoff_hz"] == 25.0
    assert outs[0]["runs"] == outs[1]["runs"]
    help_text = run_cli("compare", "--help").stdout
    assert "--cutoff-hz" in help_text and "--cutoff " not in help_text
