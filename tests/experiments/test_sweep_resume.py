"""Sweep resume and summary without Dask: one run's task on this process after each possible state of its log, and
the summary's numbers on rows whose metrics are known. Plus the sweep's error paths, one line each.

Resume rule (docs/sweeps.md): a log under the run's final name whose status is final (``completed`` or
``diverged``) and whose resolved scenario equals the run's is reused; anything else (no log, ``interrupted``, an
unknown status, a damaged file, another scenario, ``--force``) is run again.
"""

from __future__ import annotations

import csv
import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import PAPER
from tvblf_cli.experiments import sweep as sw

FIG1 = PAPER / "fig1_tracking.yaml"


def _plan(out: Path, axes=("duration=0.2", "controller.k2=10,20"), force: bool = False) -> sw.SweepPlan:
    return sw.plan(sw.make_spec(FIG1, list(axes)), out, after=0.1, force=force)


def _set_attr(path: Path, key: str, value) -> None:
    import h5py

    with h5py.File(path, "a") as f:
        f.attrs[key] = value


@pytest.fixture(scope="module")
def done(tmp_path_factory):
    """A plan whose first run has been done once: (plan, its task, the row, the log's bytes and mtime)."""
    out = tmp_path_factory.mktemp("sweep")
    p = _plan(out)
    task = p.runs[0].task
    row = sw.run_task(task)
    assert row["status"] == "completed" and row["reused"] is False, row
    log = Path(task.log_path)
    return p, task, row, log.read_bytes()


@pytest.fixture
def fresh(done, tmp_path):
    """The done run's log copied into a folder of its own, and the task pointing there."""
    from dataclasses import replace

    _, task, row, data = done
    log = tmp_path / "runs" / Path(task.log_path).name
    log.parent.mkdir(parents=True)
    log.write_bytes(data)
    return replace(task, log_path=str(log)), log, row


def _stamp(path: Path) -> int:
    return path.stat().st_mtime_ns


@pytest.mark.parametrize("status, reused", [("completed", True), ("diverged", True), ("interrupted", False)])
def test_resume_after_each_status(status, reused, fresh):
    task, log, first = fresh
    _set_attr(log, "status", status)
    before = _stamp(log)
    row = sw.run_task(task)
    assert row["reused"] is reused, row
    if reused:
        assert _stamp(log) == before and row["status"] == status
        np.testing.assert_equal(row["metrics"], first["metrics"])  # the kept log's metrics, recomputed (NaN == NaN)
    else:
        # an interrupted run's data stop early: it is run again, and the new log is complete
        assert _stamp(log) != before and row["status"] == "completed"
        np.testing.assert_equal(row["metrics"], first["metrics"])  # the same scenario on the same machine: bit-identical


@pytest.mark.parametrize("damage", ["unknown_status", "other_scenario", "not_hdf5", "empty_file"])
def test_a_log_that_is_not_this_runs_final_log_is_redone(damage, fresh):
    task, log, first = fresh
    if damage == "unknown_status":
        _set_attr(log, "status", "exploded")
    elif damage == "other_scenario":
        _set_attr(log, "scenario_yaml", task.resolved_yaml.replace("k2: 10", "k2: 11"))
    elif damage == "not_hdf5":
        log.write_text("time,q\n0,1\n")
    else:
        log.write_bytes(b"")
    row = sw.run_task(task)
    assert row["reused"] is False and row["status"] == "completed", row
    np.testing.assert_equal(row["metrics"], first["metrics"])  # NaN metrics (laws without one) compare equal


def test_force_redoes_a_complete_log(fresh):
    from dataclasses import replace

    task, log, _ = fresh
    before = _stamp(log)
    row = sw.run_task(replace(task, force=True))
    assert row["reused"] is False and _stamp(log) != before


def test_stale_temporaries_are_removed(tmp_path):
    runs = tmp_path / "runs"
    runs.mkdir()
    (runs / ".a.h5.tmp-123").write_bytes(b"x")
    (runs / ".b.h5.tmp-9").write_bytes(b"x")
    (runs / "a.h5").write_bytes(b"keep")
    from tvblf_cli.experiments.sweep.execute import _remove_stale_temporaries

    assert _remove_stale_temporaries(runs) == 2
    assert sorted(p.name for p in runs.iterdir()) == ["a.h5"]


# ----------------------------------------------------------------------------------------------------------------
# The summary's numbers


def _rows(p: sw.SweepPlan) -> list:
    joints = [f"j{i}" for i in range(1, 8)]
    return [
        {"run": p.runs[0].name, "status": "completed", "reason": "", "reused": True, "wall_time_s": 1.5,
         "task_time_s": 2.0, "worker": "h:1", "joints": joints,
         "metrics": {"rms_e1": [1.0, 2.0, 3.0, math.nan, 5.0, 6.0, 7.0], "min_margin": [0.5, 0.25, 1, 2, 3, 4, 5.0],
                     "scalar": [4.5]}},
        None,  # not finished
    ]


def test_summary_numbers_aggregates_and_missing_rows(tmp_path):
    p = _plan(tmp_path)
    result = sw.write_summary(p, _rows(p), elapsed_s=3.25)
    with open(result.summary_csv, newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["run"] for r in rows] == [r.name for r in p.runs]
    a, b = rows
    assert a["status"] == "completed" and a["reused"] == "True" and a["controller.k2"] == "10"
    assert b["status"] == "not_run" and b["reason"] == "the sweep stopped before this run finished"
    assert a["rms_e1.j1"] == "1.0" and a["rms_e1.j7"] == "7.0" and a["rms_e1.j4"] == "nan"
    # aggregates over the joints ignore NaN: min 1, mean (1+2+3+5+6+7)/6 = 4, max 7
    assert (a["rms_e1.min"], a["rms_e1.mean"], a["rms_e1.max"]) == ("1.0", "4.0", "7.0")
    assert (a["min_margin.min"], a["min_margin.max"]) == ("0.25", "5.0")
    assert a["scalar"] == "4.5" and "scalar.mean" not in a  # a single value has no per-joint columns
    assert b["rms_e1.j1"] == "" and b["rms_e1.mean"] == "" and b["scalar"] == ""
    assert a["wall_time_s"] == "1.5" and b["wall_time_s"] == "nan"
    assert a["log"] == f"runs/{p.runs[0].name}.h5"
    doc = json.loads(result.summary_json.read_text())
    assert doc["counts"] == {"completed": 1, "not_run": 1, "reused": 1}
    assert doc["elapsed_s"] == 3.25 and doc["after"] == 0.1 and doc["joints"] == [f"j{i}" for i in range(1, 8)]
    first = doc["runs"][0]
    assert first["metrics"]["rms_e1"][3] is None  # NaN is null in JSON
    assert first["aggregates"]["rms_e1"] == {"min": 1.0, "mean": 4.0, "max": 7.0}
    assert "scalar" not in first["aggregates"]
    assert doc["runs"][1]["metrics"] == {} and doc["runs"][1]["wall_time_s"] is None
    assert doc["axes"] == [{"key": "controller.k2", "kind": "grid", "spec": "10,20", "values": [10, 20]}]
    assert doc["fixed"] == ["duration=0.2"]


def test_aggregates_and_the_joint_that_speaks_for_a_run():
    assert sw.aggregate([math.nan, math.nan], "mean") != sw.aggregate([math.nan, math.nan], "mean")  # NaN
    assert sw.aggregate([], "max") != sw.aggregate([], "max")
    assert sw.aggregate([3.0, -1.0, math.nan], "min") == -1.0
    assert sw.summary_stat("min_margin") == "min" and sw.summary_stat("rms_e1") == "max"
    assert sw.summary_stat("violation_time") == "max"


def test_json_infinities_are_text(tmp_path):
    p = _plan(tmp_path)
    rows = _rows(p)
    rows[0]["metrics"]["rms_e1"] = [math.inf, 1, 1, 1, 1, 1, 1.0]
    rows[0]["metrics"]["min_margin"] = [-math.inf, 1, 1, 1, 1, 1, 1.0]
    doc = json.loads(sw.write_summary(p, rows, 0.0).summary_json.read_text())
    assert doc["runs"][0]["metrics"]["rms_e1"][0] == "inf" and doc["runs"][0]["metrics"]["min_margin"][0] == "-inf"
    assert doc["runs"][0]["aggregates"]["rms_e1"]["max"] == "inf"


def test_the_task_row_has_the_metrics_of_its_log(done):
    """run_task's metrics are all_metrics of the log over t >= after, per joint, as plain floats, and the flange
    metrics of its task/ group (one value each)."""
    from tvblf_cli.logs import read_log
    from tvblf_cli.analysis.metrics import TASK_METRICS, all_metrics, task_metrics

    _, task, row, _ = done
    log = read_log(task.log_path)
    want = all_metrics(log, after=task.after, cutoff_hz=task.cutoff_hz)
    flange = task_metrics(log, after=task.after)
    assert set(row["metrics"]) == set(want) | set(TASK_METRICS)
    for name, value in flange.items():
        got = row["metrics"][name]
        assert len(got) == 1 and ((np.isnan(value) and (got[0] is None or np.isnan(got[0]))) or got[0] == value), name
    for name, values in want.items():
        got = np.array([np.nan if v is None else v for v in row["metrics"][name]])
        np.testing.assert_array_equal(got, values, err_msg=name)
    assert row["joints"] == ["joint1", "joint2", "joint3", "joint4", "joint5", "joint6", "joint7"] or \
        len(row["joints"]) == 7
    assert row["wall_time_s"] > 0 and row["task_time_s"] >= row["wall_time_s"]


# ----------------------------------------------------------------------------------------------------------------
# Error paths of `tvblf sweep`, each one line


def _main(monkeypatch, capsys, *args) -> tuple[int, str]:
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


SWEEP_FILES = {
    "unknown_key": ("scenario: base.yaml\naxis: {}\n", "axis: unknown key in a sweep file (allowed: scenario, "
                    "description, overrides, axes, samples, seed)"),
    "no_scenario": ("axes: {controller.k2: [10, 20]}\n", "scenario: required, the base scenario's path relative "
                    "to this file"),
    "axes_not_mapping": ("scenario: base.yaml\naxes: [1, 2]\n", "axes: expected a mapping of key.path: values"),
    "overrides_not_mapping": ("scenario: base.yaml\noverrides: [duration=1]\n",
                              "overrides: expected a mapping of key.path: value (applied to every run)"),
    "samples_zero": ("scenario: base.yaml\nsamples: 0\n", "samples: expected a whole number >= 1, got 0"),
    "samples_bool": ("scenario: base.yaml\nsamples: true\n", "samples: expected a whole number >= 1, got True"),
    "seed_negative": ("scenario: base.yaml\nseed: -1\n", "seed: expected a whole number >= 0, got -1"),
    "description_not_text": ("scenario: base.yaml\ndescription: [a]\n", "description: expected text"),
    "missing_base": ("scenario: nowhere.yaml\naxes: {controller.k2: [10, 20]}\n", "nowhere.yaml: no such file"),
}


@pytest.mark.parametrize("case", sorted(SWEEP_FILES))
def test_sweep_file_keys_are_checked_with_one_line(case, tmp_path, monkeypatch, capsys):
    shutil.copy(FIG1, tmp_path / "base.yaml")
    text, expected = SWEEP_FILES[case]
    path = tmp_path / "s.yaml"
    path.write_text(text.replace("base.yaml", str(FIG1)))
    code, err = _main(monkeypatch, capsys, "sweep", path, "--out", tmp_path / "out", "--jobs", "1")
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and expected in lines[0], err
    assert not (tmp_path / "out").exists()


def test_a_locked_sweep_folder_is_refused(tmp_path, monkeypatch, capsys):
    """Another sweep holds DIR/.sweep.lock: this one stops before any run, naming the folder."""
    import fcntl

    out = tmp_path / "out"
    out.mkdir()
    with open(out / ".sweep.lock", "a+") as held:
        fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)
        code, err = _main(monkeypatch, capsys, "sweep", FIG1, "duration=0.2", "controller.k2=10,20", "--out", out,
                          "--jobs", "1", "--after", "0.1")
    assert code == 2, err
    assert err.strip().splitlines() == [f"tvblf: error: {out}: another sweep is writing to this folder; wait for "
                                        "it or use --out"]
    assert not list((out / "runs").glob("*.h5")) and not (out / "summary.csv").exists()


def test_an_unreachable_scheduler_is_one_line(tmp_path):
    """Nothing listens on the port: the client gives up after its timeout (1 s here; 20 s from the CLI) with one
    line naming the address."""
    import socket

    with socket.socket() as s:  # a free port on this machine, closed again: nothing listens there
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    with pytest.raises(sw.SweepError) as info:
        with sw.dask_client(scheduler=address, timeout=1.0):
            pass
    text = str(info.value)
    assert "\n" not in text and text.startswith(f"--scheduler {address}: cannot connect to a Dask scheduler there")


def test_reading_a_just_renamed_log_retries_only_while_its_lock_is_held(monkeypatch):
    """A log another thread's child briefly keeps locked (HDF5's 'unable to lock file') is read again after
    10, 20, 40, ... ms, eight attempts in all; any other refusal is final at once."""
    import time as time_module

    from tvblf_cli import logs
    from tvblf_cli.errors import LogFormatError
    from tvblf_cli.experiments.sweep import task

    slept: list[float] = []
    monkeypatch.setattr(time_module, "sleep", slept.append)
    calls = {"n": 0}

    def locked_seven_times(path, warn=True, datasets=None):
        calls["n"] += 1
        if calls["n"] < 8:
            raise LogFormatError(f"{path}: unreadable (unable to lock file, errno = 11)")
        return "the log"

    monkeypatch.setattr(logs, "read_log", locked_seven_times)
    assert task._read_log_retrying(Path("x.h5")) == "the log"
    assert slept == pytest.approx([0.01 * 2 ** k for k in range(7)], rel=1e-12)

    calls["n"] = -100  # locked for longer than the attempts last: the last refusal is raised
    slept.clear()
    with pytest.raises(LogFormatError, match="unable to lock file"):
        task._read_log_retrying(Path("x.h5"))
    assert len(slept) == 7

    def damaged(path, warn=True, datasets=None):
        calls["n"] += 1
        raise LogFormatError(f"{path}: not an HDF5 file")

    calls["n"] = 0
    slept.clear()
    monkeypatch.setattr(logs, "read_log", damaged)
    with pytest.raises(LogFormatError, match="not an HDF5 file"):
        task._read_log_retrying(Path("x.h5"))
    assert calls["n"] == 1 and slept == []


def test_summary_cells_for_other_kinds_of_rows(tmp_path):
    """Text axis values as they are (not quoted), the sample column empty on a grid, a shorter metric list than
    another row's leaves its missing joints empty, rows without joint names get joint1.., and a sweep in which no
    run finished still names seven joints."""
    p = sw.plan(sw.make_spec(FIG1, ["duration=0.2", "robot.armature=none,reflected"]), tmp_path, after=0.1)
    rows = [
        {"run": p.runs[0].name, "status": "completed", "metrics": {"m": [1.0] * 7, "one": [5.0]}},
        {"run": p.runs[1].name, "status": "completed", "metrics": {"m": [2.0] * 6}},
    ]
    result = sw.write_summary(p, rows, 0.0)
    with open(result.summary_csv, newline="") as fh:
        a, b = list(csv.DictReader(fh))
    assert (a["robot.armature"], b["robot.armature"]) == ("none", "reflected")
    assert a["sample"] == "" and b["sample"] == ""
    assert a["m.joint7"] == "1.0" and b["m.joint6"] == "2.0" and b["m.joint7"] == ""
    assert a["one"] == "5.0" and sw.aggregate([5.0], "mean") == 5.0
    doc = json.loads(sw.write_summary(p, [None, None], 0.0).summary_json.read_text())
    assert doc["joints"] == [f"joint{i}" for i in range(1, 8)]


def test_a_diverged_run_is_a_row_with_its_log_and_metrics(tmp_path, capsys):
    """A run that raises (diverged) but leaves its own log is a 'diverged' row with metrics, read without a warning
    line (the summary records the status); a run that cannot write its log is 'failed' with the reason."""
    p = _plan(tmp_path, ("duration=2", "robot.torque_limits=none", "robot.armature=none", "controller.k2=30,20"))
    capsys.readouterr()
    row = sw.run_task(p.runs[0].task)
    assert row["status"] == "diverged" and row["reason"] and row["metrics"], row
    assert "tvblf: warning" not in capsys.readouterr().err
    blocked = Path(p.runs[1].task.log_path)
    blocked.mkdir(parents=True)  # a folder where the log should go
    row = sw.run_task(p.runs[1].task)
    assert row["status"] == "failed" and "is a folder" in row["reason"] and "metrics" not in row, row


def test_an_internal_error_in_one_run_is_a_failed_row_and_a_traceback_file(tmp_path, monkeypatch):
    from tvblf_cli.sim import driver

    def broken(*args, **kwargs):
        raise RuntimeError("a bug")

    monkeypatch.setattr(driver, "run", broken)
    p = _plan(tmp_path / "deep" / "sweep")
    # neither runs/ nor the sweep's folder: run_sweep makes them on the client's disk, a remote worker may not see them
    shutil.rmtree(tmp_path / "deep", ignore_errors=True)
    assert not (tmp_path / "deep").exists()
    row = sw.run_task(p.runs[0].task)
    name = p.runs[0].name
    assert row["status"] == "failed"
    assert row["reason"] == f"internal error RuntimeError: a bug (see {name}.error.txt)"
    text = (Path(p.runs[0].task.log_path).parent / f"{name}.error.txt").read_text()
    assert text.startswith("Traceback") and "RuntimeError: a bug" in text


def test_an_internal_error_whose_traceback_cannot_be_saved_says_so(tmp_path, monkeypatch):
    from tvblf_cli.sim import driver

    def broken(*args, **kwargs):
        raise RuntimeError("a bug")

    monkeypatch.setattr(driver, "run", broken)
    p = _plan(tmp_path)
    (tmp_path / "runs").write_text("a file where the runs folder should be")
    row = sw.run_task(p.runs[0].task)
    assert row["status"] == "failed"
    assert row["reason"].startswith("internal error RuntimeError: a bug (traceback not saved: "), row["reason"]


def test_the_task_metrics_use_the_sweeps_cut_off(done):
    from dataclasses import replace

    from tvblf_cli.analysis.metrics import all_metrics
    from tvblf_cli.logs import read_log

    _, task, _, _ = done
    high = replace(task, cutoff_hz=300.0)
    row = sw.run_task(high)
    assert row["reused"] is True
    want = all_metrics(read_log(task.log_path), after=task.after, cutoff_hz=300.0)["hf_ddq"]
    assert row["metrics"]["hf_ddq"] == [float(x) for x in want]
    assert row["metrics"]["hf_ddq"] != sw.run_task(task)["metrics"]["hf_ddq"]


def test_summary_of_monte_carlo_rows_carries_their_sample_index(tmp_path):
    p = sw.plan(sw.make_spec(FIG1, ["duration=0.2", "controller.k2=uniform(10,20)"], samples=2), tmp_path,
                after=0.1)
    with open(sw.write_summary(p, [None, None], 0.0).summary_csv, newline="") as fh:
        assert [r["sample"] for r in csv.DictReader(fh)] == ["0", "1"]


def test_a_log_that_cannot_be_read_or_measured_is_a_failed_row(fresh, monkeypatch):
    from tvblf_cli.errors import LogFormatError
    from tvblf_cli.experiments.sweep import task as task_module

    task, _, _ = fresh

    def unreadable(path, attempts=8):
        raise LogFormatError(f"{path}: unreadable HDF5 file (truncated or damaged?)")

    monkeypatch.setattr(task_module, "_read_log_retrying", unreadable)
    row = sw.run_task(task)
    assert row["status"] == "failed" and row["reason"].endswith("unreadable HDF5 file (truncated or damaged?)")
    monkeypatch.undo()

    def no_metrics(log, after, cutoff_hz):
        raise ValueError("cannot cope")

    monkeypatch.setattr(task_module, "compute_metrics", no_metrics)
    row = sw.run_task(task)
    assert row["status"] == "failed" and row["reason"] == "metrics failed: ValueError: cannot cope"
    # the time a task took: positive and, for a reused 0.2 s run, far below a minute on any machine
    assert 0 < row["task_time_s"] < 60


@pytest.mark.parametrize("keep_bytes, reads_back", [(None, False), (1000, True)],
                         ids=["kept in memory", "too large: read back"])
def test_a_task_keeps_its_metric_rows_only_when_they_fit(tmp_path, monkeypatch, keep_bytes, reads_back):
    """A 0.2 s run's twelve metric datasets are ~0.2 MB: kept in memory under the documented 256 MB bound, read back
    from the log when the bound is below them (1000 bytes); the metrics are the same either way (the log's)."""
    from tvblf_cli.analysis.metrics import all_metrics
    from tvblf_cli.experiments.sweep import task as task_module
    from tvblf_cli.logs import read_log

    calls = []
    real = task_module._read_log_retrying
    if keep_bytes is not None:
        monkeypatch.setattr(task_module, "KEEP_BYTES", keep_bytes)
    monkeypatch.setattr(task_module, "_read_log_retrying", lambda path, *a: calls.append(path) or real(path, *a))
    p = _plan(tmp_path)
    row = sw.run_task(p.runs[0].task)
    assert row["status"] == "completed"
    assert bool(calls) is reads_back
    want = all_metrics(read_log(p.runs[0].task.log_path), after=p.runs[0].task.after,
                       cutoff_hz=p.runs[0].task.cutoff_hz)["rms_e1"]
    assert row["metrics"]["rms_e1"] == [float(x) for x in want]


@pytest.mark.parametrize("rows, kept", [(2**20, True), (2**20 + 1, False)], ids=["at the bound", "one row over"])
def test_the_keep_in_memory_bound_is_256_mib(monkeypatch, rows, kept):
    """docs/sweeps.md: runs whose metric datasets would pass 256 MB (2^28 bytes) read them back instead (a worker's
    peak memory). 32 float64 values a row (time counted as one), so 2^20 rows are exactly 2^28 bytes. (The kept
    buffers are np.zeros: allocated, not touched, so the test does not use that memory.)"""
    from types import SimpleNamespace

    from tvblf_cli.analysis.metrics import METRIC_DATASETS
    from tvblf_cli.experiments.sweep import task as task_module
    from tvblf_cli.sim import driver

    widths = {name: 1 for name in METRIC_DATASETS}
    widths["time"] = 0
    widths["state/q"] = 32 - (len(METRIC_DATASETS) - 1)
    monkeypatch.setattr(driver, "log_columns", lambda plant: [(n, w, "") for n, w in widths.items()])
    loaded = SimpleNamespace(scenario=SimpleNamespace(simulation=SimpleNamespace(log_float32="none")))
    sinks = task_module._MetricRows(loaded).begin(SimpleNamespace(n_steps=rows, log_every=1))
    assert bool(sinks) is kept


def test_a_reused_diverged_log_is_read_without_a_warning(fresh, capsys):
    """A sweep reads many logs that ended early on purpose; the reader's one-line warning is for a user's compare or
    plot, not for every row of a sweep (the row's status says it)."""
    task, log, _ = fresh
    _set_attr(log, "status", "diverged")
    capsys.readouterr()
    row = sw.run_task(task)
    assert row["reused"] is True and row["status"] == "diverged"
    assert capsys.readouterr().err == ""
