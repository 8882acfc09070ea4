"""Running a tune: trials asked from the study in batches, their runs on the sweep's Dask executor, the results
told back in trial order, two batches in flight; resumable at any point (docs/tuning.md).

The schedule is one fixed sequence of study operations, whatever --jobs, the cluster or the order in which runs
finish (``lag`` = 2 batches of ``batch`` = B trials)::

    ask batches 0 .. lag-1
    for k = 0, 1, ...:   tell batch k (in trial order)  ->  ask batch k + lag

Trial numbers are asked only when the told count reaches a batch boundary, and a result is told only when every
trial before it has been: a trial finished early waits, unreported, so the sampler never sees timing-dependent
state. Meanwhile the workers run batch k+1 while batch k's last runs finish: no barrier (with lag 1, the schedule
of tunes made before it, every batch waited for its slowest run).

A client that died (SIGKILL, power) leaves trials RUNNING in the journal and a prefix of that sequence done: the
told count says where it stopped, so the next start asks what the dead client would have asked next, runs the
RUNNING trials again (which reuses every complete log) and tells them in order. Ctrl-C tells nothing more; the same
holds. So a trial is told once, and an interrupted tune gives the trials an uninterrupted one gives.
"""

from __future__ import annotations

import queue
import secrets
import signal
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tvblf_cli.errors import Interrupted
from tvblf_cli.experiments.tune.spec import TuneError, TuneSpec
from tvblf_cli.experiments.tune.trials import TrialPlan, judge, plan_trial

WAKE_S = 0.1
"""The longest the tune's loop sleeps waiting for a run: how soon it sees Ctrl-C or the wall-time deadline."""
TABLES_EVERY_S = 10.0
"""During a tune the tables (and best.yaml) are rewritten at a batch boundary at most this often: a write of
trials.csv/.json and of the best scenario per condition took ~46 ms of the client's CPU with three conditions,
~6 ms a trial of the tuned study's (CPU the two workers lack on two cores). The end of a tune, Ctrl-C, a timeout
always write them; after a SIGKILL the resume does."""


class TuneProgress:
    """Receives each trial as it is told; the CLI prints it. The default does nothing."""

    def start(self, total: int, done: int) -> None:
        pass

    def update(self, summary: dict[str, Any], best: dict[str, Any] | None) -> None:
        pass

    def close(self) -> None:
        pass


@dataclass
class TuneResult:
    out_dir: Path
    summaries: list[dict[str, Any]]
    best: list[dict[str, Any]]
    """The best feasible trial (one objective) or the Pareto front (several), as summaries."""
    elapsed_s: float
    told: int
    """Trials told in this invocation."""
    timed_out: bool = False


def _finished(state: Any) -> bool:
    from optuna.trial import TrialState

    return state in (TrialState.COMPLETE, TrialState.PRUNED, TrialState.FAIL)


def run_tune(spec: TuneSpec, out_dir: Path, jobs: int | None = None, scheduler: str | None = None,
             force: bool = False, progress: TuneProgress | None = None, figures: bool = True) -> TuneResult:
    """Run (or resume) the tune into ``out_dir``.

    Raises:
        TuneError: DIR holds another tune file's study (before anything is written), or is being tuned already.
        Interrupted: SIGINT/SIGTERM; the trials told so far are in DIR/trials.csv, the rest resume.
    """
    from tvblf_cli.experiments.sweep.execute import _folder_lock, _remove_stale_temporaries, _stop_on_signals
    from tvblf_cli.experiments.tune import output
    from tvblf_cli.experiments.tune.study import STUDY_FILE, _stored_fingerprint, open_study
    from tvblf_cli.logs import check_writable

    journal = out_dir / STUDY_FILE
    if journal.exists() and not force and _stored_fingerprint(journal) != spec.fingerprint():
        open_study(spec, out_dir, force)  # raises the refusal, having written nothing
    runs_dir = out_dir / "runs"
    check_writable(runs_dir)
    progress = progress or TuneProgress()
    started = time.perf_counter()
    told = 0
    timed_out = False
    with _folder_lock(out_dir):
        study = open_study(spec, out_dir, force)
        _remove_stale_temporaries(runs_dir)
        progress.start(spec.trials, sum(1 for t in study.get_trials(deepcopy=False)
                                        if t.number < spec.trials and _finished(t.state)))
        with _stop_on_signals() as flag:
            try:
                if flag.signum is None and _pending(study, spec):
                    from tvblf_cli.experiments.sweep.execute import dask_client

                    deadline = None if spec.timeout is None else started + spec.timeout
                    with dask_client(jobs, scheduler) as client:
                        pipe = _Pipeline(client, study, spec, runs_dir, flag, progress)
                        told, timed_out = pipe.run(deadline)
            finally:
                progress.close()
                summaries = output.write_outputs(study, spec, out_dir, figures=figures and flag.signum is None)
    best = output.best_of(summaries, spec)
    if flag.signum is not None:
        name = signal.Signals(flag.signum).name
        done = sum(1 for s in summaries if s["state"] != "running")
        raise Interrupted(f"{out_dir}: tune interrupted by {name} after {done} of {spec.trials} trials; "
                          f"{out_dir / 'trials.csv'} has them; run the same command again to resume", flag.signum)
    return TuneResult(out_dir, summaries, best, time.perf_counter() - started, told, timed_out)


def _pending(study: Any, spec: TuneSpec) -> bool:
    """Whether a trial number below the budget is not yet told (absent, or RUNNING from a dead client)."""
    trials = [t for t in study.get_trials(deepcopy=False) if t.number < spec.trials]
    return len(trials) < spec.trials or any(not _finished(t.state) for t in trials)


@dataclass
class _InFlight:
    """A trial asked and submitted: its plan, its runs' futures, and the rows of those finished."""

    trial: Any
    plan: TrialPlan
    futures: dict[Any, str] = field(default_factory=dict)
    rows: dict[str, dict[str, Any]] = field(default_factory=dict)

    def done(self) -> bool:
        return len(self.rows) == len(self.plan.tasks)


class _Pipeline:
    """The schedule of the module docstring on one Dask client."""

    def __init__(self, client: Any, study: Any, spec: TuneSpec, runs_dir: Path, flag: Any,
                 progress: TuneProgress) -> None:
        from tvblf_cli.experiments.tune.study import distribution, study_lag

        self.client, self.study, self.spec, self.runs_dir = client, study, spec, runs_dir
        self.flag, self.progress = flag, progress
        self.lag = study_lag(study)
        self.dists = {d.key: distribution(d) for d in spec.space}
        self.feasible: dict[str, None] = {}  # the envelope checks, memoised over the tune (plan_trial)
        self.tag = secrets.token_hex(4)
        self.inflight: dict[int, _InFlight] = {}
        self.by_future: dict[Any, int] = {}
        # runs' futures as they finish, put by Dask's callback thread: the loop sleeps until one arrives (polling
        # every 20 ms cost the client ~5 ms of CPU per trial, from the two cores the workers need)
        self.finished: queue.SimpleQueue[Any] = queue.SimpleQueue()
        self.best: list[int] | None = None  # the best trial(s) when best.yaml was last written
        self.tables_at = -TABLES_EVERY_S  # when the tables were last written (perf_counter)
        self.told_summaries: dict[int, dict[str, Any]] = {}  # output.summaries' records of told trials
        trials = study.get_trials(deepcopy=False)
        self.asked = len(trials)
        # told in trial order: the told trials are a prefix of the numbers
        self.next_tell = next((t.number for t in trials if not _finished(t.state)), self.asked)

    def target(self) -> int:
        """How many trials the schedule has asked once ``next_tell`` trials are told."""
        b = self.spec.batch
        return min(self.spec.trials, (self.next_tell // b + self.lag) * b)

    def run(self, deadline: float | None) -> tuple[int, bool]:
        """Ask, run and tell until the budget is told, a signal, or the deadline (then no trial is asked, the batch
        being told is finished and the next one's runs are cancelled: its trials stay RUNNING for a resume, which
        reuses their complete logs). Returns (trials told, whether the deadline stopped it)."""
        told = 0
        timed_out = False
        stale = [t for t in self.study.get_trials(deepcopy=False)
                 if self.next_tell <= t.number < self.spec.trials and not _finished(t.state)]
        for t in stale:  # RUNNING trials of a client that died, or of a Ctrl-C: run again (complete logs reused)
            self._submit(t)
        try:
            while self.flag.signum is None and self.next_tell < self.spec.trials:
                if deadline is not None and not timed_out and time.perf_counter() > deadline:
                    timed_out = True
                if timed_out and self.next_tell % self.spec.batch == 0:
                    break
                if not timed_out:
                    self._ask_to_target()
                if self.flag.signum is not None:
                    break
                n = self._tell_ready()
                told += n
                if not n:  # wait for a run to finish; at most WAKE_S, to see a signal or the deadline
                    self._collect(WAKE_S)
        finally:
            if self.inflight:
                import contextlib

                with contextlib.suppress(Exception):
                    self.client.cancel(list(self.by_future))
        return told, timed_out

    def _ask_to_target(self) -> None:
        from tvblf_cli.experiments.tune.study import make_sampler, quiet_optuna

        while self.asked < self.target() and self.flag.signum is None:
            number = self.asked
            with quiet_optuna():
                self.study.sampler = make_sampler(self.spec, number)
                trial = self.study.ask(fixed_distributions=self.dists)
            if trial.number != number:
                raise TuneError(f"{self.runs_dir.parent}: trial {trial.number} was created where {number} was "
                                "expected: another process is writing to this study")
            self.asked += 1
            # submitted at once: the workers start on it while the next trials are asked and planned
            self._submit(trial)

    def _submit(self, trial: Any) -> None:
        from tvblf_cli.experiments.sweep.task import run_task

        params = self._finish_ask(trial) if any(k not in trial.params for k in self.dists) else trial.params
        if params is None:
            plan = TrialPlan(trial.number, error="the client was stopped while this trial was asked and its stored "
                                                 "parameters cannot be drawn again: counted as failed")
        else:
            plan = plan_trial(self.spec, trial.number, params, self.runs_dir, self.feasible)
        entry = _InFlight(trial, plan)
        for i, task in enumerate(plan.tasks):
            # the lower the trial number, the sooner its runs start: the trial told next is never starved
            fut = self.client.submit(run_task, task, key=f"tvblf-tune-{self.tag}-{task.name}", pure=False,
                                     priority=-(trial.number * 64 + i))
            entry.futures[fut] = task.name
            self.by_future[fut] = trial.number
            fut.add_done_callback(self.finished.put)
        self.inflight[trial.number] = entry

    def _finish_ask(self, trial: Any) -> dict[str, Any] | None:
        """The parameters of a trial whose ask was cut short (the client killed between Optuna's journal writes:
        the trial exists with some parameters stored): the missing ones drawn as that ask would have drawn them.

        Nothing has been told since that ask (tells come after a batch's asks, and the client died inside one), so
        a sampler seeded for this trial number sees the study as the ask did. The stored parameters are drawn again
        first, in the ask's order, to bring the sampler's random state to where the ask left it, and each must
        equal what is stored (else None: the trial is failed with that reason). Samplers that draw all parameters
        at once (CMA-ES's relative sampling) give them again at the first missing one. Private Optuna calls, the
        same ones ``Study.ask`` makes (optuna 5.1)."""
        import optuna

        from tvblf_cli.experiments.tune.study import make_sampler, quiet_optuna

        with quiet_optuna():
            self.study.sampler = make_sampler(self.spec, trial.number)
            handle = optuna.trial.Trial(self.study, trial._trial_id)
            for name, dist in self.dists.items():
                if name not in trial.params:
                    handle._suggest(name, dist)
                elif not handle._is_relative_param(name, dist):
                    latest = handle._get_latest_trial()
                    again = self.study.sampler.sample_independent(self.study, latest, name, dist)
                    if again != trial.params[name]:
                        return None
            return dict(handle.params)

    def _collect(self, timeout: float) -> None:
        """Take the rows of the runs that finished, waiting up to ``timeout`` s for the first."""
        try:
            fut = self.finished.get(timeout=timeout)
        except queue.Empty:
            return
        while True:
            number = self.by_future.pop(fut, None)
            if number is not None:  # (else a future seen already)
                entry = self.inflight[number]
                name = entry.futures[fut]
                try:
                    entry.rows[name] = fut.result()
                except Exception as exc:  # the worker died (KilledWorker) or the task could not be sent
                    entry.rows[name] = {"run": name, "status": "failed", "reused": False,
                                        "reason": f"worker lost: {type(exc).__name__}: {exc}"}
            try:
                fut = self.finished.get_nowait()
            except queue.Empty:
                return

    def _tell_ready(self) -> int:
        """Tell, in trial order, every trial whose runs are done and whose predecessors are told; the tables are
        rewritten at a batch boundary (at most every TABLES_EVERY_S). Returns how many were told."""
        from tvblf_cli.experiments.tune import output

        told: list[int] = []
        while self.next_tell in self.inflight and self.inflight[self.next_tell].done():
            entry = self.inflight.pop(self.next_tell)
            _tell(self.study, self.spec, entry.trial, entry.plan, entry.rows)
            told.append(self.next_tell)
            self.next_tell += 1
            if self.next_tell % self.spec.batch == 0:
                break  # the schedule asks the next batch before anything more is told
        if told:
            summaries = output.summaries(self.study, self.spec, self.told_summaries)
            for number in told:  # the best so far as of each trial, in trial order
                best = output.best_of(summaries[: number + 1], self.spec)
                self.progress.update(summaries[number], best[0] if best else None)
            boundary = self.next_tell % self.spec.batch == 0 or self.next_tell >= self.spec.trials
            if boundary and time.perf_counter() - self.tables_at >= TABLES_EVERY_S:
                best_now = [r["trial"] for r in output.best_of(summaries, self.spec)]
                output.write_tables(summaries, self.spec, self.runs_dir.parent, best_yaml=best_now != self.best)
                self.best = best_now
                self.tables_at = time.perf_counter()
        return len(told)


def _tell(study: Any, spec: TuneSpec, trial: Any, plan: TrialPlan, rows: dict[str, dict[str, Any]]) -> None:
    """Judge a trial from its runs' rows, keep what was measured in its user attribute ``tvblf`` (one JSON object:
    each journal operation is an fsync'd append, which under other processes' disk traffic took 7 ms, so one, not
    eight), tell Optuna."""
    import optuna
    from optuna.trial import TrialState

    from tvblf_cli.experiments.tune.study import RECORD_ATTR, quiet_optuna

    if plan.error:
        out = None
        reason = plan.error
    else:
        out = judge(spec, [rows[task.name] for task in plan.tasks])
        reason = out.reason
    attrs = {
        "runs": [task.name for task in plan.tasks], "reason": reason,
        "statuses": out.statuses if out else {},
        "constraint_values": out.constraints if out else [],
        "constraint_violations": out.violations if out else [],
        "feasible": bool(out.feasible) if out else False,
        "objective_measured": out.values if out and out.values is not None else None,
        "wall_time_s": sum(float(rows[task.name].get("wall_time_s") or 0.0) for task in plan.tasks),
        "reused": all(bool(rows[task.name].get("reused")) for task in plan.tasks) if plan.tasks else False,
    }
    with quiet_optuna():
        optuna.trial.Trial(study, trial._trial_id).set_user_attr(RECORD_ATTR, _jsonable(attrs))
        if out is None or out.state == "fail":
            study.tell(trial.number, state=TrialState.FAIL)
        elif out.state == "pruned":
            study.tell(trial.number, state=TrialState.PRUNED)
        else:
            study.tell(trial.number, values=out.values)


def _jsonable(value: Any) -> Any:
    import json
    import math

    def clean(v: Any) -> Any:
        if isinstance(v, float) and not math.isfinite(v):
            return None if math.isnan(v) else (1e300 if v > 0 else -1e300)
        if isinstance(v, dict):
            return {k: clean(x) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [clean(x) for x in v]
        return v

    return json.loads(json.dumps(clean(value)))
