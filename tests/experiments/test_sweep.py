"""tvblf sweep: planning and up-front validation, execution on Dask (local processes and a LocalCluster), resume,
failures that do not stop a sweep, interruption, and Monte Carlo rows equal to the same runs done alone."""

from __future__ import annotations

import csv
import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import EXAMPLES, PAPER
from tvblf_cli.experiments import sweep as sw
from tvblf_cli.errors import ScenarioError

FIG1 = PAPER / "fig1_tracking.yaml"
SHORT = ["duration=0.5"]


@pytest.fixture(scope="module")
def cluster():
    """A Dask LocalCluster of two single-threaded worker processes, shared by this module (started once: ~2 s).
    Worker processes rather than threads of the test process: the runs then share nothing with the objects
    other tests left in this process, as on a real cluster."""
    import logging

    from distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                      scheduler_kwargs={"dashboard_address": ":0"}, silence_logs=logging.CRITICAL) as lc:
        yield lc


def _plan(tmp: Path, axes: list[str], samples: int | None = None, seed: int = 0, after: float = 0.2,
          force: bool = False, base: Path = FIG1) -> sw.SweepPlan:
    return sw.plan(sw.make_spec(base, axes, samples, seed), tmp, after=after, force=force)


def _stable(doc: dict) -> list[dict]:
    """The rows of summary.json without what depends on when and where a run was executed."""
    return [{k: v for k, v in row.items() if k not in sw.EXECUTION_FIELDS} for row in doc["runs"]]


def _csv_stable(path: Path) -> list[dict]:
    with open(path, newline="") as fh:
        return [{k: v for k, v in row.items() if k not in sw.EXECUTION_FIELDS} for row in csv.DictReader(fh)]


def test_plan_is_the_cartesian_product_in_axis_order(tmp_path):
    p = _plan(tmp_path, [*SHORT, "controller.k2=10,20,30", "controller.k1=2,4"])
    assert len(p.runs) == 6 and [a.key for a in p.grid_axes] == ["controller.k2", "controller.k1"]
    assert [r.values for r in p.runs[:3]] == [{"controller.k2": 10, "controller.k1": 2},
                                              {"controller.k2": 10, "controller.k1": 4},
                                              {"controller.k2": 20, "controller.k1": 2}]
    assert p.runs[1].overrides == ("duration=0.5", "controller.k2=10", "controller.k1=4")
    assert p.runs[1].name == "fig1_tracking__controller.k2-10__controller.k1-4"
    assert p.runs[1].task.overrides[-1] == f"name={p.runs[1].name}"
    assert not tmp_path.joinpath("runs").exists()  # planning writes nothing


def test_monte_carlo_combines_with_the_grid_by_common_samples(tmp_path):
    p = _plan(tmp_path, [*SHORT, "controller.k1=2,4", "controller.k2=uniform(10,40)"], samples=3, seed=7)
    assert len(p.runs) == 6 and [r.sample for r in p.runs] == [0, 1, 2, 0, 1, 2]
    k2 = [r.values["controller.k2"] for r in p.runs]
    assert k2[:3] == k2[3:]  # each grid point sees the same draws
    assert k2[:3] == sw.draw_samples(p.random_axes[0], 3, 7)
    assert p.runs[4].name.endswith("__controller.k1-4__s0001")


@pytest.mark.parametrize("axes, samples, message", [
    (["controller.k2=10,-5"], None, "axis controller.k2=10,-5"),
    (["controller.k2=10,abc"], None, "axis controller.k2=10,abc"),
    (["controller.k22=1,2"], None, "axis controller.k22=1,2"),
    (["trajectory.offset=0,-4"], None, "sweep run trajectory.offset=-4: "),  # the envelope check, not the schema
    (["disturbances.3.mass=1,2"], None, "disturbances.3.mass"),
    (["controller.k2=uniform(10,40)"], None, "give --samples"),
    (["controller.k2=10,20"], 5, "--samples needs a random axis"),
    (["controller.k2=10,20", "controller.k2=30"], None, "given more than once"),
])
def test_bad_values_fail_up_front_naming_the_axis(tmp_path, axes, samples, message):
    with pytest.raises(ScenarioError if "samples" not in message and "once" not in message else sw.SweepError) \
            as info:
        _plan(tmp_path / "out", [*SHORT, *axes], samples=samples)
    assert message in str(info.value) and "\n" not in str(info.value)
    assert not (tmp_path / "out").exists()


def test_cli_bad_axis_exits_2_with_one_line_before_any_run(run_cli, tmp_path):
    res = run_cli("sweep", FIG1, "duration=0.5", "controller.k2=10,20,-5", "--out", tmp_path / "o")
    assert res.returncode == 2, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "axis controller.k2=10,20,-5" in lines[0] and "Traceback" not in res.stderr
    assert not (tmp_path / "o").exists()
    res = run_cli("sweep", FIG1, "duration=0.5", "controller.k2=10,20", "--after", "1", "--out", tmp_path / "o")
    assert res.returncode == 2 and "--after 1 s is not shorter than duration 0.5 s" in res.stderr


def test_grid_on_local_processes_and_on_a_cluster_give_identical_summaries(run_cli, tmp_path, cluster):
    """The issue's 3 x 3 gain grid over fig1_tracking: `--jobs 2` (a LocalCluster of 2 worker processes made by the
    command) and a Dask cluster given by address run the same tasks and must write the same summary (apart from
    timing): each run is deterministic (same scenario, same machine -> bit-identical log)."""
    axes = ["duration=0.5", "controller.k2=10,20,30", "controller.k1=2,4,8"]
    local = tmp_path / "local"
    res = run_cli("sweep", FIG1, *axes, "--jobs", "2", "--after", "0.2", "--out", local)
    assert res.returncode == 0, res.stderr
    assert "9 completed" in res.stdout
    p = _plan(tmp_path / "dask", axes)
    result = sw.run_sweep(p, scheduler=cluster.scheduler_address)
    assert result.counts.get("completed") == 9
    a = json.loads((local / "summary.json").read_text())
    b = json.loads((tmp_path / "dask" / "summary.json").read_text())
    assert _stable(a) == _stable(b)
    assert a["metric_function"] == b["metric_function"] and a["metrics"] and a["axes"] == b["axes"]
    assert _csv_stable(local / "summary.csv") == _csv_stable(tmp_path / "dask" / "summary.csv")
    # workers stay warm: the 9 runs of `--jobs 2` ran in (at most) 2 processes, not one process per run
    assert len({r["worker"] for r in a["runs"]}) <= 2 and all(r["worker"] for r in a["runs"])
    # every metric is in both per-joint and aggregated form
    first = a["runs"][0]
    name = a["metrics"][0]
    assert len(first["metrics"][name]) == 7 and set(first["aggregates"][name]) == {"min", "mean", "max"}
    assert max(first["metrics"][name]) == first["aggregates"][name]["max"]
    # `tvblf plot DIR` on the sweep folder: per metric a heat map (two grid axes) and lines, one per value of the
    # second axis (it has 3 values, at most figures.sweep.MAX_LINE_GROUPS)
    res = run_cli("plot", local, "--dpi", "150")
    assert res.returncode == 0, res.stderr
    written = sorted(Path(line).name for line in res.stdout.split())
    assert written == sorted([f"heatmap_{m}.png" for m in a["metrics"]] + [f"lines_{m}.png" for m in a["metrics"]])
    assert all((local / "plots" / f).stat().st_size > 1000 for f in written)


def test_rerun_reuses_complete_logs_and_force_redoes_them(tmp_path, cluster):
    axes = ["duration=0.3", "controller.k2=10,20", "controller.k1=2,4"]
    first = sw.run_sweep(_plan(tmp_path, axes, after=0.1), scheduler=cluster.scheduler_address)
    assert first.counts == {"completed": 4, "reused": 0}, [r["reason"] for r in first.rows]
    logs = sorted((tmp_path / "runs").glob("*.h5"))
    stamps = {p: p.stat().st_mtime_ns for p in logs}
    again = sw.run_sweep(_plan(tmp_path, axes, after=0.1), scheduler=cluster.scheduler_address)
    assert again.counts == {"completed": 4, "reused": 4}
    assert {p: p.stat().st_mtime_ns for p in logs} == stamps  # nothing rewritten
    np.testing.assert_equal([r["metrics"] for r in again.rows], [r["metrics"] for r in first.rows])  # NaN == NaN
    logs[0].unlink()
    third = sw.run_sweep(_plan(tmp_path, axes, after=0.1), scheduler=cluster.scheduler_address)
    assert [r["reused"] for r in third.rows] == [r["run"] != logs[0].stem for r in third.rows]
    forced = sw.run_sweep(_plan(tmp_path, axes, after=0.1, force=True), scheduler=cluster.scheduler_address)
    assert forced.counts["reused"] == 0
    # the same run names with another resolved scenario (a fixed override changed) are not reused
    changed = sw.run_sweep(_plan(tmp_path, ["duration=0.4", *axes[1:]], after=0.1),
                           scheduler=cluster.scheduler_address)
    assert changed.counts["reused"] == 0 and changed.counts["completed"] == 4


def test_diverged_and_failed_runs_are_recorded_and_do_not_stop_the_sweep(tmp_path, cluster):
    axes = ["duration=2", "robot.torque_limits=none", "robot.armature=none,reflected", "controller.k2=20,30"]
    p = _plan(tmp_path, axes)
    # a run whose log cannot be written: a folder stands where its log should go
    (tmp_path / "runs").mkdir()
    (tmp_path / "runs" / f"{p.runs[3].name}.h5").mkdir()
    result = sw.run_sweep(p, scheduler=cluster.scheduler_address)
    status = [r["status"] for r in result.rows]
    # armature=none with unlimited torque diverges (tests/test_cli.py shows it for k2=30)
    assert status[0] == "diverged" and status[1] == "diverged", result.rows[:2]
    assert status[2] == "completed" and status[3] == "failed"
    assert result.rows[0]["reason"] and result.rows[3]["reason"]
    assert result.rows[0]["metrics"]  # a diverged run keeps its log, and the summary has its metrics
    doc = json.loads(result.summary_json.read_text())
    assert doc["counts"]["diverged"] == 2 and doc["counts"]["failed"] == 1
    # a diverged log is complete: a re-run reuses it rather than diverging again
    (tmp_path / "runs" / f"{p.runs[3].name}.h5").rmdir()
    again = sw.run_sweep(_plan(tmp_path, axes), scheduler=cluster.scheduler_address)
    assert [r["reused"] for r in again.rows] == [True, True, True, False]
    assert [r["status"] for r in again.rows] == ["diverged", "diverged", "completed", "completed"]


def test_cli_exits_1_when_a_run_failed_and_still_writes_the_summary(run_cli, tmp_path):
    out = tmp_path / "s"
    (out / "runs" / "fig1_tracking__controller.k2-20.h5").mkdir(parents=True)  # this run cannot write its log
    res = run_cli("sweep", FIG1, "duration=0.3", "controller.k2=10,20", "--jobs", "1", "--after", "0.1",
                  "--out", out)
    assert res.returncode == 1, res.stderr
    assert "1 of 2 runs failed" in res.stderr and "Traceback" not in res.stderr
    doc = json.loads((out / "summary.json").read_text())
    assert [r["status"] for r in doc["runs"]] == ["completed", "failed"]


def test_monte_carlo_of_50_payload_masses_equals_the_runs_done_alone(tmp_path, cluster):
    """The issue's check: a Monte Carlo sweep of 50 payload masses (scenarios/examples/payload_mc_sweep.yaml,
    shortened) writes, for each run, exactly the metrics of `tvblf run SCENARIO <its overrides>` done alone. Exact
    equality: the sweep adds only the run's name, and the same scenario on the same machine gives a bit-identical
    log (architecture.md, determinism)."""
    import numpy as np

    from tvblf_cli.logs import read_log
    from tvblf_cli.analysis.metrics import all_metrics, task_metrics
    from tvblf_cli.scenario import load_scenario
    from tvblf_cli.sim.driver import run

    spec = sw.make_spec(EXAMPLES / "payload_mc_sweep.yaml", ["duration=0.3"])
    assert spec.samples == 50
    p = sw.plan(spec, tmp_path / "mc", after=0.1)
    result = sw.run_sweep(p, scheduler=cluster.scheduler_address)
    assert result.counts.get("completed") == 50, [r["reason"] for r in result.rows if r["status"] != "completed"]
    doc = json.loads(result.summary_json.read_text())
    masses = [r["values"]["disturbances.0.mass"] for r in doc["runs"]]
    assert len(set(masses)) == 50 and all(5 <= m < 15 for m in masses)
    base = spec.scenario
    for row in doc["runs"]:
        assert row["overrides"][-1] == f"disturbances.0.mass={sw.value_text(row['values']['disturbances.0.mass'])}"
        alone = run(load_scenario(base, row["overrides"]), tmp_path / "alone")
        alone_log = read_log(alone.path)
        expected = all_metrics(alone_log, after=0.1, cutoff_hz=10.0)
        # and the flange metrics, one value per run, from the log's task/ group (experiments/sweep/task.py)
        expected.update({k: np.array([v]) for k, v in task_metrics(alone_log, after=0.1).items()})
        assert set(row["metrics"]) == set(expected)
        for name, values in expected.items():
            got = np.array([np.nan if v is None else v for v in row["metrics"][name]])
            np.testing.assert_array_equal(got, values, err_msg=f"{row['run']} {name}")  # exact (see docstring)
    # the axis took effect: joint 2's error is a monotone function of the mass here (rows that ignored the mass
    # would be equal, and their correlation undefined)
    rms2 = [r["metrics"]["rms_e1"][1] for r in doc["runs"]]
    assert abs(np.corrcoef(masses, rms2)[0, 1]) > 0.9


def _wait_for(predicate, timeout: float) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.05)
    return False


def test_interrupt_then_rerun_resumes_without_redoing_finished_runs(tmp_path):
    """A real SIGINT to a running `tvblf sweep`: it exits 130 with a summary of what finished, leaves no partial
    log under a final name, and the same command afterwards reuses every finished log untouched.

    Independent of machine speed: the last run cannot finish before the signal, however fast the others go. Its
    log's final name is taken by a named pipe (FIFO) placed there before the sweep starts; the resume check opens an
    existing log to read its status, and opening a pipe for reading blocks until someone opens it for writing, which
    nobody does. So the single worker stops at the last run, with every earlier run done or in progress, and the
    signal (sent once one log exists) always lands mid-sweep. After the interruption the test removes the pipe, and
    the rerun does the last run for real. (The blocked worker is killed by the sweep's shutdown: ~4 s.)"""
    import os

    out = tmp_path / "s"
    args = [sys.executable, "-m", "tvblf_cli", "sweep", str(FIG1), "duration=1", "controller.k2=10,15,20,25,30,35",
            "--jobs", "1", "--out", str(out), "--after", "0.5"]
    runs = out / "runs"
    runs.mkdir(parents=True)
    last = sw.plan(sw.make_spec(FIG1, args[5:7]), out, after=0.5).runs[-1]
    gate = runs / f"{last.name}.h5"
    os.mkfifo(gate)

    def finished_logs() -> list[Path]:
        return [p for p in runs.glob("*.h5") if p.is_file()]

    proc = subprocess.Popen(args, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert _wait_for(lambda: len(finished_logs()) >= 1, 180), proc.stderr
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    assert "interrupted by SIGINT" in err and "Traceback" not in err
    gate.unlink()
    # every log under a final name is complete (atomic rename); killed runs left at most hidden temporaries
    from tvblf_cli.logs import read_log

    logs = {p.name: p.stat().st_mtime_ns for p in finished_logs()}
    assert 1 <= len(logs) <= 5 and f"{last.name}.h5" not in logs  # stopped mid-sweep, the gated run not done
    assert all(read_log(runs / name).status == "completed" for name in logs)
    doc = json.loads((out / "summary.json").read_text())
    finished = [r for r in doc["runs"] if r["status"] == "completed"]
    # a run is in the summary once its row reached the main process; its log may be renamed just before that
    assert {Path(r["log"]).name for r in finished} <= set(logs)
    assert len(doc["runs"]) == 6 and sum(r["status"] == "not_run" for r in doc["runs"]) == 6 - len(finished)
    assert doc["runs"][-1]["status"] == "not_run"
    res = subprocess.run(args, cwd=tmp_path, capture_output=True, text=True, timeout=240)
    assert res.returncode == 0, res.stderr
    doc = json.loads((out / "summary.json").read_text())
    assert doc["counts"]["completed"] == 6 and doc["counts"]["reused"] >= len(logs)
    for name, stamp in logs.items():
        assert (runs / name).stat().st_mtime_ns == stamp  # finished runs were not redone
    assert [r["reused"] for r in doc["runs"]][-1] is False  # the gated run was run now
    assert not list(runs.glob(".*tmp*"))  # stale temporaries of killed runs are cleaned


@pytest.mark.parametrize("storage", [[], ["simulation.log_float32=[state, control/tau]"]])
def test_task_metrics_kept_in_memory_equal_the_log_read_back(tmp_path, storage):
    """A run's metrics come from the rows kept while it streams (no read-back); the second source is its log, read
    by tvblf's reader as `tvblf compare` does. Exact, float32 storage included (kept as stored)."""
    import numpy as np

    from tvblf_cli.analysis.metrics import all_metrics
    from tvblf_cli.experiments.sweep.task import run_task
    from tvblf_cli.logs import read_log

    p = _plan(tmp_path, ["duration=0.5", "simulation.timestep=0.0005", *storage, "controller.k2=20"], after=0.1)
    row = run_task(p.runs[0].task)
    assert row["status"] == "completed", row["reason"]
    expected = all_metrics(read_log(p.runs[0].task.log_path), after=0.1, cutoff_hz=10.0)
    for name, values in expected.items():
        np.testing.assert_array_equal(np.array(row["metrics"][name], dtype=float), values, err_msg=name)
