"""`tvblf tune`: the tune file's bad inputs (one line, exit 2, nothing written), the search (seeded: the same trials
whatever --jobs; resumed after Ctrl-C or SIGKILL of the client with no trial lost or told twice), what it writes
(trials.csv/.json, a best.yaml that runs and reproduces its trial's objective, a Pareto front), failed and
early-stopped trials. Short runs (0.4 s of the article's Fig. 1) and a handful of trials."""

from __future__ import annotations

import contextlib
import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from tests.conftest import PAPER, main_in_process
from tvblf_cli.experiments import tune as tu

FIG1 = PAPER / "fig1_tracking.yaml"
TIGHT = PAPER / "tight_envelope_nn.yaml"


def _file(tmp: Path, name: str = "t.yaml", **changes) -> Path:
    body = {
        "scenario": str(FIG1), "overrides": {"duration": 0.4},
        "space": {"controller.k2": "loguniform(10, 100)", "controller.k1": "uniform(2, 6)"},
        "objective": {"minimize": "rms_e1", "joints": "max", "after": 0.1},
        "constraints": ["min_margin > 0"], "trials": 4, "batch": 2, "sampler": {"kind": "tpe", "seed": 3, "startup": 2},
    }
    for k, v in changes.items():
        if v is None:
            body.pop(k, None)
        else:
            body[k] = v
    path = tmp / name
    path.write_text(yaml.safe_dump(body, sort_keys=False))
    return path


@pytest.fixture(scope="module")
def cluster():
    """Two single-threaded worker processes shared by this module's tunes (`--scheduler`)."""
    import logging

    from distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                      scheduler_kwargs={"dashboard_address": ":0"}, silence_logs=logging.CRITICAL) as lc:
        yield lc


@contextlib.contextmanager
def _study_ops():
    """The asks and tells every study sees meanwhile, in order ("ask 3", "tell 0", ...)."""
    import optuna

    ops: list[str] = []
    ask, tell = optuna.Study.ask, optuna.Study.tell

    def spy_ask(self, *a, **k):
        trial = ask(self, *a, **k)
        ops.append(f"ask {trial.number}")
        return trial

    def spy_tell(self, trial, *a, **k):
        ops.append(f"tell {trial if isinstance(trial, int) else trial.number}")
        return tell(self, trial, *a, **k)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(optuna.Study, "ask", spy_ask)
        mp.setattr(optuna.Study, "tell", spy_tell)
        yield ops


@pytest.fixture(scope="module")
def reference(cluster, tmp_path_factory):
    """The 6-trial tune of the default file, uninterrupted, on the module's two workers; its ``ops``: the asks and
    tells the study saw, in order."""
    tmp = tmp_path_factory.mktemp("reference")
    with _study_ops() as ops:
        res = tu.run_tune(tu.load_tune_file(_file(tmp, trials=6)), tmp / "out", scheduler=cluster.scheduler_address,
                          figures=False)
    res.ops = ops
    return res


def _params(out: Path) -> list[dict]:
    doc = json.loads((out / "trials.json").read_text())
    return [t["params"] for t in doc["trials"]]


# ---------------------------------------------------------------------------------------------------------------
# Bad input: one line, exit 2, nothing written


@pytest.mark.parametrize("changes, message", [
    ({"space": {"controller.k22": "loguniform(10, 100)"}}, "controller.k22: unknown key; did you mean 'k2'?"),
    ({"space": {"controler.k2": "loguniform(10, 100)"}}, "controler: unknown key; did you mean 'controller'?"),
    ({"space": {"controller.k2": "loguniform(10, 10)"}}, "loguniform(10, 10) is an empty range"),
    ({"space": {"controller.k2": "uniform(100, 10)"}}, "uniform(100, 10) is inverted"),
    ({"space": {"controller.p": "int(3, 1)"}}, "int(3, 1) is inverted"),
    ({"space": {"controller.k2": "loguniform(0, 10)"}}, "needs low > 0"),
    ({"space": {"controller.k2": "uniform(-5, 10)"}}, "controller.k2: every value must be > 0"),
    ({"space": {"controller.k2": "normal(1, 2)"}}, "unknown distribution normal()"),
    ({"space": {"controller.k2": "choice()"}}, "choice() needs at least one value"),
    ({"objective": {"minimize": "rms_e"}}, "unknown metric 'rms_e'; did you mean 'rms_e1'?"),
    ({"objective": {"minimize": "rms_e1", "joints": "min"}}, "objective.joints: expected max or mean"),
    ({"objective": {"minimize": "rms_e1", "after": 5.0}}, "objective.after: 5 s is not shorter than the duration"),
    ({"constraints": ["min_marginn > 0"]}, "unknown metric 'min_marginn'; did you mean 'min_margin'?"),
    ({"constraints": ["min_margin = 0"]}, "expected [all|any|max|mean] METRIC OP VALUE"),
    ({"trials": 0}, "trials: the budget must be a whole number >= 1, got 0"),
    ({"trials": -3}, "trials: the budget must be a whole number >= 1"),
    ({"trials": None}, "trials: required"),
    ({"sampler": {"kind": "tp"}}, "unknown sampler 'tp'; did you mean 'tpe'?"),
    ({"scenario": "nowhere.yaml"}, "scenario: nowhere.yaml: no such file"),
    ({"budget": 3}, "budget: unknown key in a tune file"),
])
def test_bad_input_is_one_line_exit_2_and_nothing_written(changes, message, tmp_path, monkeypatch, capsys):
    path = _file(tmp_path, **changes)
    out = tmp_path / "out"
    code, err = main_in_process(monkeypatch, capsys, "tune", path, "--out", out)
    assert code == 2, err
    assert message in err, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not out.exists()


def test_a_budget_of_zero_on_the_command_line_is_refused(tmp_path, monkeypatch, capsys):
    code, err = main_in_process(monkeypatch, capsys, "tune", _file(tmp_path), "--trials", "0", "--out",
                                tmp_path / "out")
    assert code == 2 and "--trials: the budget must be a whole number >= 1" in err and not (tmp_path / "out").exists()


def test_a_study_of_another_tune_file_is_refused_untouched_and_force_starts_afresh(tmp_path, cluster, monkeypatch,
                                                                                 capsys):
    out = tmp_path / "out"
    tu.run_tune(tu.load_tune_file(_file(tmp_path, trials=2)), out, scheduler=cluster.scheduler_address,
                figures=False)
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    other = _file(tmp_path, "other.yaml", space={"controller.k2": "loguniform(20, 200)"}, trials=2)
    code, err = main_in_process(monkeypatch, capsys, "tune", other, "--out", out, "--scheduler",
                                cluster.scheduler_address)
    assert code == 2 and "the study of another tune file" in err and "--force" in err, err
    assert {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()} == before
    res = tu.run_tune(tu.load_tune_file(other), out, scheduler=cluster.scheduler_address, force=True, figures=False)
    assert len(res.summaries) == 2
    assert all(20 <= s["params"]["controller.k2"] <= 200 for s in res.summaries)
    # raising the budget of the same file continues its study (not "another tune file")
    more = tu.run_tune(tu.load_tune_file(other, trials=3), out, scheduler=cluster.scheduler_address, figures=False)
    assert [s["trial"] for s in more.summaries] == [0, 1, 2] and more.told == 1


# ---------------------------------------------------------------------------------------------------------------
# The search


def test_same_file_and_seed_give_the_same_trials_whatever_jobs(tmp_path, reference, cluster):
    """--jobs 1 (a LocalCluster of one worker) against the reference on two workers, where runs finish out of order."""
    a = tu.run_tune(tu.load_tune_file(_file(tmp_path, trials=6)), tmp_path / "a", jobs=1, figures=False)
    assert [s["params"] for s in a.summaries] == [s["params"] for s in reference.summaries]
    assert [s["objective"] for s in a.summaries] == [s["objective"] for s in reference.summaries]
    assert len({s["params"]["controller.k2"] for s in a.summaries}) == 6
    # another seed, other trials (the first two: TPE's startup trials, drawn from the seed alone)
    c = tu.run_tune(tu.load_tune_file(_file(tmp_path, "c.yaml", trials=2, sampler={"kind": "tpe", "seed": 4})),
                    tmp_path / "c", scheduler=cluster.scheduler_address, figures=False)
    assert [s["params"] for s in c.summaries] != [s["params"] for s in a.summaries[:2]]


def test_two_batches_are_in_flight_and_results_are_told_in_trial_order(reference):
    """The study sees one fixed sequence, whatever the workers do (batch 2): batches 0 and 1 asked, then batch k+2
    asked right after batch k is told. So batch 1's runs go on while batch 0's last one finishes (no barrier), and
    a trial that finished early waits, untold, for the ones before it."""
    assert reference.ops == ["ask 0", "ask 1", "ask 2", "ask 3", "tell 0", "tell 1", "ask 4", "ask 5",
                             "tell 2", "tell 3", "tell 4", "tell 5"]
    assert [s["state"] for s in reference.summaries] == ["complete"] * 6


def test_a_study_made_before_the_pipeline_keeps_its_batch_barrier(tmp_path, cluster, monkeypatch):
    """A journal without the lag attribute (written by the batch-barrier schedule) is resumed by that schedule,
    batch k+1 asked only once batch k is told, so its trials stay the ones it would have had."""
    import optuna

    from tvblf_cli.experiments.tune import study as study_module

    with study_module.quiet_optuna():
        assert study_module.study_lag(optuna.create_study()) == 1
    monkeypatch.setattr(study_module, "LAG", 1)
    with _study_ops() as ops:
        tu.run_tune(tu.load_tune_file(_file(tmp_path, trials=4)), tmp_path / "out",
                    scheduler=cluster.scheduler_address, figures=False)
    assert ops == ["ask 0", "ask 1", "tell 0", "tell 1", "ask 2", "ask 3", "tell 2", "tell 3"]


@pytest.mark.parametrize("kind", ["random", "cmaes"])
def test_each_sampler_is_seeded(kind, tmp_path, cluster):
    path = _file(tmp_path, trials=4, sampler={"kind": kind, "seed": 1, "startup": 1})
    a = tu.run_tune(tu.load_tune_file(path), tmp_path / "a", scheduler=cluster.scheduler_address, figures=False)
    b = tu.run_tune(tu.load_tune_file(path), tmp_path / "b", scheduler=cluster.scheduler_address, figures=False)
    assert [s["params"] for s in a.summaries] == [s["params"] for s in b.summaries]
    assert all(s["state"] == "complete" for s in a.summaries)


def _wait_for(cond, timeout: float) -> bool:
    end = time.time() + timeout
    while time.time() < end:
        if cond():
            return True
        time.sleep(0.05)
    return False


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL])
def test_interrupt_or_kill_of_the_client_then_resume_gives_the_uninterrupted_trials(sig, tmp_path, reference,
                                                                                     cluster):
    """A real Ctrl-C (exit 130, tables written) or SIGKILL (nothing tidied: trials left RUNNING in the journal) of a
    running `tvblf tune`, sent once the first run's log exists; the same command then finishes the tune. Every
    trial number is told once, and the trials equal those of an uninterrupted tune of the same file."""
    path = _file(tmp_path, trials=6)
    out = tmp_path / "out"
    args = [sys.executable, "-m", "tvblf_cli", "tune", str(path), "--out", str(out), "--scheduler",
            cluster.scheduler_address, "--no-figures"]
    proc = subprocess.Popen(args, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert _wait_for(lambda: any((out / "runs").glob("t*.h5")), 240)
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    if sig == signal.SIGINT:
        assert proc.returncode == 130 and "interrupted by SIGINT" in err and "Traceback" not in err, err
    else:
        assert proc.returncode == -signal.SIGKILL
    res = subprocess.run(args, cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    doc = json.loads((out / "trials.json").read_text())
    assert [t["trial"] for t in doc["trials"]] == list(range(6))
    assert all(t["state"] == "complete" for t in doc["trials"])
    trials = _journal_trials(out)
    assert len(trials) == 6 and all(t.state.name == "COMPLETE" for t in trials)  # none told twice, none extra
    assert [t["params"] for t in doc["trials"]] == [s["params"] for s in reference.summaries]
    assert [t["objective"] for t in doc["trials"]] == [s["objective"] for s in reference.summaries]


def _journal_trials(out: Path) -> list:
    import optuna

    from tvblf_cli.experiments.tune.study import STUDY_FILE, quiet_optuna

    with quiet_optuna():
        storage = optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(str(out / STUDY_FILE)))
        return optuna.load_study(study_name="tvblf-tune", storage=storage).get_trials()


def test_a_worker_killed_mid_run_loses_nothing_and_counts_no_trial_twice(tmp_path, reference, cluster):
    """SIGKILL of a worker process while it writes a run's log (its hidden temporary log names its pid): the
    nanny restarts it, the scheduler runs the task again, and the tune completes with the uninterrupted trials,
    each told once."""
    import os
    import threading

    from distributed import Client

    with Client(cluster.scheduler_address) as c:
        workers = set(c.run(os.getpid).values())
    out = tmp_path / "out"
    killed: list[str] = []

    def kill_one() -> None:
        end = time.time() + 120
        while time.time() < end:
            for tmp in (out / "runs").glob(".t*.h5.tmp-*"):
                pid = int(tmp.name.rsplit("-", 1)[1])
                if pid in workers and tmp.name.startswith(".t0001"):
                    os.kill(pid, signal.SIGKILL)
                    killed.append(tmp.name)
                    return
            time.sleep(0.002)

    killer = threading.Thread(target=kill_one, daemon=True)
    killer.start()
    res = tu.run_tune(tu.load_tune_file(_file(tmp_path, trials=6)), out, scheduler=cluster.scheduler_address,
                      figures=False)
    killer.join()
    assert killed, "no run of trial 1 was seen writing its log"
    assert [s["state"] for s in res.summaries] == ["complete"] * 6, [s["reason"] for s in res.summaries]
    assert [s["params"] for s in res.summaries] == [s["params"] for s in reference.summaries]
    assert [s["objective"] for s in res.summaries] == [s["objective"] for s in reference.summaries]
    trials = _journal_trials(out)
    assert len(trials) == 6 and all(t.state.name == "COMPLETE" for t in trials)


def test_a_trial_is_recorded_in_one_journal_append_and_old_per_field_records_read_alike(tmp_path, reference):
    """What a tune measured of a trial is one user attribute (`tvblf`: one fsync'd journal append, not eight). A
    journal of the tunes before it, one user attribute per field, gives the same tables and constraint values: the
    reference's journal rewritten in that form for trials 0-2 (a study resumed across the change holds both)."""
    import optuna

    from tvblf_cli.experiments.tune import output
    from tvblf_cli.experiments.tune.study import RECORD_ATTR, STUDY_FILE, constraint_values, quiet_optuna

    lines = (reference.out_dir / STUDY_FILE).read_text().splitlines()
    ops = [json.loads(line) for line in lines]
    per_trial = [op["trial_id"] for op in ops if "user_attr" in op and "trial_id" in op]
    assert sorted(per_trial) == list(range(6))  # one append per trial
    old = []
    for op in ops:
        if "user_attr" in op and op.get("trial_id", 99) < 3:  # every field its own attribute, its own append
            old += [json.dumps({**op, "user_attr": {k: v}}) for k, v in op["user_attr"][RECORD_ATTR].items()]
        else:
            old.append(json.dumps(op))
    (tmp_path / STUDY_FILE).write_text("\n".join(old) + "\n")
    spec = tu.load_tune_file(_file(tmp_path, trials=6))
    with quiet_optuna():
        storage = optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(str(tmp_path / STUDY_FILE)))
        study = optuna.load_study(study_name="tvblf-tune", storage=storage)
        trials = study.get_trials()
        assert "feasible" in trials[0].user_attrs and RECORD_ATTR not in trials[0].user_attrs
        assert RECORD_ATTR in trials[3].user_attrs
        assert output.summaries(study, spec) == reference.summaries
    # what TPE's constraints function reads: one violation per constraint, <= 0 where the trial is feasible
    assert [[v <= 0 for v in constraint_values(t)] for t in trials] == [[s["feasible"]] for s in reference.summaries]


def test_summaries_memoised_over_told_trials_equal_fresh_ones_and_a_running_trial_is_not_kept(tmp_path, reference):
    """The pipeline keeps the summaries of told trials between calls (they never change once told); a trial still
    running is rebuilt every call, so its record follows the trial when it is told."""
    import shutil

    import optuna
    from optuna.trial import TrialState

    from tvblf_cli.experiments.tune import output
    from tvblf_cli.experiments.tune.study import STUDY_FILE, quiet_optuna

    shutil.copy(reference.out_dir / STUDY_FILE, tmp_path / STUDY_FILE)
    spec = tu.load_tune_file(_file(tmp_path, trials=6))
    with quiet_optuna():
        storage = optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(str(tmp_path / STUDY_FILE)))
        study = optuna.load_study(study_name="tvblf-tune", storage=storage)
        memo: dict = {}
        assert output.summaries(study, spec, memo) == reference.summaries == output.summaries(study, spec, memo)
        assert sorted(memo) == list(range(6))
        extra = study.ask()
        running = output.summaries(study, spec, memo)
        assert running[-1]["state"] == "running" and extra.number not in memo
        study.tell(extra.number, state=TrialState.FAIL)
        assert output.summaries(study, spec, memo)[-1]["state"] == output.summaries(study, spec)[-1]["state"] == "failed"
        assert output.summaries(study, spec, memo) == output.summaries(study, spec)


def test_the_wall_time_budget_stops_at_a_batch_boundary_and_a_rerun_resumes(tmp_path, reference, cluster,
                                                                            monkeypatch):
    """`timeout: 600`, and the tune's clock jumps past it once trial 0 is told: no trial is asked after that, the
    batch being told (trials 0, 1) is finished, the next one (2, 3: already asked and running) is left RUNNING in
    the journal. The same file again finishes the tune: the uninterrupted trials, none told twice."""
    import types

    from tvblf_cli.experiments.tune import run as run_module

    path = _file(tmp_path, trials=6, timeout=600)
    out = tmp_path / "out"
    jump = [0.0]

    class Jump(tu.TuneProgress):
        def update(self, summary, best) -> None:
            if summary["trial"] == 0:
                jump[0] = 1e4

    clock = types.SimpleNamespace(perf_counter=lambda: time.perf_counter() + jump[0], sleep=time.sleep)
    monkeypatch.setattr(run_module, "time", clock)
    res = tu.run_tune(tu.load_tune_file(path), out, scheduler=cluster.scheduler_address, progress=Jump(),
                      figures=False)
    assert res.timed_out and res.told == 2
    assert [s["state"] for s in res.summaries] == ["complete", "complete", "running", "running"]
    assert "running" in (out / "trials.csv").read_text()
    jump[0] = 0.0
    again = tu.run_tune(tu.load_tune_file(path), out, scheduler=cluster.scheduler_address, figures=False)
    assert not again.timed_out and again.told == 4
    assert [s["params"] for s in again.summaries] == [s["params"] for s in reference.summaries]
    assert [s["objective"] for s in again.summaries] == [s["objective"] for s in reference.summaries]
    trials = _journal_trials(out)
    assert len(trials) == 6 and all(t.state.name == "COMPLETE" for t in trials)


# ---------------------------------------------------------------------------------------------------------------
# What it writes


def test_outputs_and_a_best_yaml_that_runs_and_reproduces_its_trial(tmp_path, cluster, run_cli):
    out = tmp_path / "out"
    res = tu.run_tune(tu.load_tune_file(_file(tmp_path)), out, scheduler=cluster.scheduler_address)
    doc = json.loads((out / "trials.json").read_text())
    assert len(doc["trials"]) == 4 and doc["objective"]["minimize"] == ["rms_e1"]
    best = min((t for t in doc["trials"] if t["feasible"]), key=lambda t: t["objective"][0])
    assert doc["best"] == [best["trial"]] and res.best[0]["trial"] == best["trial"]
    lines = (out / "trials.csv").read_text().splitlines()
    assert lines[0].startswith("trial,state,feasible,controller.k2,controller.k1,rms_e1,min_margin > 0")
    assert len(lines) == 5
    assert {p.name for p in (out / "figures").glob("*.png")} >= {"history.png", "parallel.png"}
    # best.yaml runs as is, and its run is the trial's run: the same objective
    run = run_cli("run", out / "best.yaml", "--out", tmp_path / "again", "-q")
    assert run.returncode == 0, run.stderr
    from tvblf_cli.analysis.metrics import all_metrics
    from tvblf_cli.logs import read_log

    log = read_log(Path(run.stdout.strip()), warn=False)
    again = float(max(all_metrics(log, after=0.1)["rms_e1"]))
    assert again == pytest.approx(best["objective"][0], rel=1e-12)
    text = (out / "best.yaml").read_text()
    assert f"trial {best['trial']}" in text and "stop_outside_envelope: false" in text


def test_several_conditions_and_two_objectives_give_a_pareto_front(tmp_path, cluster):
    noise = tmp_path / "noise.yaml"
    noise.write_text(yaml.safe_dump({"extends": str(FIG1), "name": "noise", "seed": 1, "disturbances": [
        {"kind": "sensor_noise", "q_std": 1e-4, "dq_std": 1e-2}]}))
    path = _file(tmp_path, scenario=[str(FIG1), "noise.yaml"], trials=6, batch=3,
                 objective={"minimize": ["rms_e1", "tv_tau"], "after": 0.1, "conditions": "max"})
    out = tmp_path / "out"
    res = tu.run_tune(tu.load_tune_file(path), out, scheduler=cluster.scheduler_address)
    rows = res.summaries
    assert all(len(r["runs"]) == 2 for r in rows) and (out / "runs" / "t0000__noise.h5").exists()
    front = [r["objective"] for r in res.best]
    assert front
    for r in rows:  # nothing feasible dominates a member of the front, and every feasible trial off it is dominated
        if r["feasible"]:
            dominated = any(all(f <= x for f, x in zip(p, r["objective"])) and p != r["objective"] for p in front)
            assert dominated != (r["objective"] in front)
    assert (out / "pareto.csv").read_text().count("\n") == len(front) + 1
    assert (out / "best" / "noise.yaml").exists() and (out / "figures" / "pareto.png").exists()


def test_a_trial_that_cannot_run_is_failed_with_its_reason_and_the_tune_goes_on(tmp_path, cluster):
    """control_period must be a whole multiple of the step: both ends of the range are, values between are not."""
    path = _file(tmp_path, trials=3, batch=3, space={"simulation.control_period": "uniform(0.001, 0.002)"})
    res = tu.run_tune(tu.load_tune_file(path), tmp_path / "out", scheduler=cluster.scheduler_address,
                      figures=False)
    failed = [s for s in res.summaries if s["state"] == "failed"]
    assert len(failed) == 3 and all("whole multiple of timestep" in s["reason"] for s in failed)
    assert res.best == [] and not (tmp_path / "out" / "best.yaml").exists()
    assert "failed" in (tmp_path / "out" / "trials.csv").read_text()


def test_a_trial_that_leaves_the_envelope_is_stopped_early_and_pruned(tmp_path, cluster):
    path = _file(tmp_path, scenario=str(TIGHT), overrides={"duration": 6.0}, trials=2, batch=2,
                 space={"controller.k2": "loguniform(1, 3)"}, objective={"minimize": "rms_e1", "after": 1.0})
    spec = tu.load_tune_file(path)
    assert spec.early_stop  # on by default with a constraint min_margin > 0
    res = tu.run_tune(spec, tmp_path / "out", scheduler=cluster.scheduler_address, figures=False)
    for s in res.summaries:
        assert s["state"] == "pruned" and "stopped" in s["reason"] and "left the envelope" in s["reason"], s
        assert s["constraints"][0]["holds"] is False
    from tvblf_cli.logs import read_log

    log = read_log(tmp_path / "out" / "runs" / "t0000__tight_envelope_nn.h5", warn=False)
    assert log.status == "stopped" and log.time[-1] < 5.0


def test_a_trial_whose_ask_was_cut_short_gets_what_the_ask_would_have_drawn(tmp_path, reference, cluster):
    """The client killed between the journal writes of an ask (seen once in the SIGKILL test above, at random):
    trials 0 and 1 asked, trial 2 created with only its first parameter stored. The resumed tune draws trial 2's
    other parameter as the ask would have, and the tune equals the uninterrupted one, each trial told once."""
    import optuna

    from tvblf_cli.experiments.tune.study import distribution, make_sampler, open_study, quiet_optuna

    spec = tu.load_tune_file(_file(tmp_path, trials=6))
    out = tmp_path / "out"
    with quiet_optuna():
        study = open_study(spec, out, force=False)
        dists = {d.key: distribution(d) for d in spec.space}
        for number in range(2):  # the schedule's first asks, as run.py makes them
            study.sampler = make_sampler(spec, number)
            study.ask(fixed_distributions=dists)
        study.sampler = make_sampler(spec, 2)
        handle = optuna.trial.Trial(study, study._storage.create_new_trial(study._study_id))
        first = next(iter(dists))
        handle._suggest(first, dists[first])  # the ask's first parameter written; then the client died
        del study, handle
    assert sorted(_journal_trials(out)[2].params) == [first]
    res = tu.run_tune(spec, out, scheduler=cluster.scheduler_address, figures=False)
    assert [s["state"] for s in res.summaries] == ["complete"] * 6, [s["reason"] for s in res.summaries]
    assert [s["params"] for s in res.summaries] == [s["params"] for s in reference.summaries]
    trials = _journal_trials(out)
    assert len(trials) == 6 and all(t.state.name == "COMPLETE" for t in trials)
