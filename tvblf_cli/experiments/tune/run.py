"""Running a tune: batches of trials asked from the study, their runs on the sweep's Dask executor, the results
told back in trial order; resumable at any point (docs/tuning.md).

The loop, per batch of ``batch`` trial numbers [b*B, (b+1)*B)::

    ask every number of the batch not yet in the study (a fresh sampler seeded by (seed, number) for each)
    run every RUNNING trial of the batch: one sweep task per condition (a complete log is reused)
    tell them in number order; rewrite DIR/trials.csv, .json and best.yaml

A client that died (SIGKILL, power) leaves its batch's trials RUNNING in the journal: the next start finds them
there, asks the rest of their batch exactly as the dead client would have (the same trials are RUNNING at each
ask), and runs them again, which reuses every log that was complete. Ctrl-C tells nothing of the batch it stops;
the same holds. So a trial is told once, and an interrupted tune gives the trials an uninterrupted one gives.
"""

from __future__ import annotations

import secrets
import signal
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tvblf_cli.errors import Interrupted
from tvblf_cli.experiments.tune.spec import TuneError, TuneSpec
from tvblf_cli.experiments.tune.trials import judge, plan_trial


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

                    feasible: dict[str, None] = {}
                    with dask_client(jobs, scheduler) as client:
                        while flag.signum is None and _pending(study, spec):
                            if spec.timeout is not None and time.perf_counter() - started > spec.timeout:
                                timed_out = True
                                break
                            told += _run_batch(client, study, spec, runs_dir, flag, progress, feasible)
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


def _run_batch(client: Any, study: Any, spec: TuneSpec, runs_dir: Path, flag: Any, progress: TuneProgress,
               feasible: dict[str, None]) -> int:
    from optuna.trial import TrialState

    from tvblf_cli.experiments.tune import output
    from tvblf_cli.experiments.tune.study import distribution, make_sampler, quiet_optuna

    trials = study.get_trials(deepcopy=False)
    stale = [t for t in trials if not _finished(t.state)]
    b = stale[0].number // spec.batch if stale else len(trials) // spec.batch
    start, end = b * spec.batch, min((b + 1) * spec.batch, spec.trials)
    dists = {d.key: distribution(d) for d in spec.space}
    with quiet_optuna():
        for number in range(len(trials), end):
            study.sampler = make_sampler(spec, number)
            trial = study.ask(fixed_distributions=dists)
            if trial.number != number:
                raise TuneError(f"{runs_dir.parent}: trial {trial.number} was created where {number} was expected: "
                                "another process is writing to this study")
    batch = [t for t in study.get_trials(deepcopy=False)
             if start <= t.number < max(end, start + 1) and not _finished(t.state)]
    plans: list[Any] = []
    # each trial's runs are submitted as soon as it is planned: the workers start while the rest are planned
    rows = _execute(client, (plan_trial(spec, t.number, t.params, runs_dir, feasible) for t in batch), plans, flag)
    if flag.signum is not None:
        return 0
    count = 0
    with quiet_optuna():
        for t, plan in zip(batch, plans):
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
            import optuna

            handle = optuna.trial.Trial(study, t._trial_id)
            for key, value in attrs.items():
                handle.set_user_attr(key, _jsonable(value))
            if out is None or out.state == "fail":
                study.tell(t.number, state=TrialState.FAIL)
            elif out.state == "pruned":
                study.tell(t.number, state=TrialState.PRUNED)
            else:
                study.tell(t.number, values=out.values)
            count += 1
    summaries = output.summaries(study, spec)
    for t in batch:  # the best so far as of each trial, in trial order
        best = output.best_of(summaries[: t.number + 1], spec)
        progress.update(summaries[t.number], best[0] if best else None)
    output.write_tables(summaries, spec, runs_dir.parent)
    return count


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


def _execute(client: Any, planned: Any, plans: list[Any], flag: Any) -> dict[str, dict[str, Any]]:
    """Every task of the batch on the Dask client (the sweep's worker function), rows by run name. ``planned``
    yields the trials' plans, each appended to ``plans`` and its tasks submitted at once."""
    from distributed import as_completed

    from tvblf_cli.experiments.sweep.task import run_task

    tag = secrets.token_hex(4)
    futures: dict[Any, str] = {}
    pending = as_completed()
    for plan in planned:
        plans.append(plan)
        for task in plan.tasks:
            fut = client.submit(run_task, task, key=f"tvblf-tune-{tag}-{task.name}", pure=False,
                                priority=-len(futures))
            futures[fut] = task.name
            pending.add(fut)
        if flag.signum is not None:
            break
    rows: dict[str, dict[str, Any]] = {}
    try:
        while not pending.is_empty():
            if flag.signum is not None:
                break
            done = pending.next_batch(block=False)
            if not done:
                time.sleep(0.02)
                continue
            for fut in done:
                try:
                    rows[futures[fut]] = fut.result()
                except Exception as exc:  # the worker died (KilledWorker) or the task could not be sent
                    rows[futures[fut]] = {"run": futures[fut], "status": "failed", "reused": False,
                                          "reason": f"worker lost: {type(exc).__name__}: {exc}"}
    finally:
        if flag.signum is not None or not pending.is_empty():
            import contextlib

            with contextlib.suppress(Exception):
                client.cancel(list(futures))
    return rows
