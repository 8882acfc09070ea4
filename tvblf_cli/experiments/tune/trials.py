"""One trial: its runs (one per condition, each a sweep task: the same worker code, logs and metrics as
``tvblf sweep``), and what their rows make of it: the objective, the constraints, and Optuna's state."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from tvblf_cli.errors import ScenarioError
from tvblf_cli.experiments.sweep.plan import Task
from tvblf_cli.experiments.tune.spec import TuneSpec

EARLY_STOP_OVERRIDE = "simulation.stop_outside_envelope=true"


def run_name(number: int, condition: str) -> str:
    return f"t{number:04d}__{condition}"[:120]


def trial_overrides(spec: TuneSpec, params: dict[str, Any]) -> list[str]:
    """The overrides that turn a condition into this trial (the space's values; not the fixed ones)."""
    from tvblf_cli.experiments.sweep.grammar import value_text

    return [f"{dim.key}={value_text(dim.value(params[dim.key]))}" for dim in spec.space]


def scenario_values(spec: TuneSpec, params: dict[str, Any]) -> dict[str, Any]:
    """The scenario values of a trial (a scaled vector written out), keyed by scenario key."""
    return {dim.key: dim.value(params[dim.key]) for dim in spec.space}


@dataclass
class TrialPlan:
    """A trial's tasks, or why it could not be planned (a value the scenario refuses: the trial fails)."""

    number: int
    tasks: list[Task] = field(default_factory=list)
    error: str = ""


def plan_trial(spec: TuneSpec, number: int, params: dict[str, Any], runs_dir: Path,
               feasible: dict[str, None] | None = None) -> TrialPlan:
    """The trial's tasks. ``feasible`` memoises the checks ``tvblf validate`` makes beyond the schema (envelope
    against reference and start: ~0.2 s a run), which gains do not change: pass one dict for the whole tune."""
    from tvblf_cli.experiments.sweep.plan import _check_feasible
    from tvblf_cli.scenario import load_scenario

    plan = TrialPlan(number)
    extra = [EARLY_STOP_OVERRIDE] if spec.early_stop else []
    for cond in spec.conditions:
        name = run_name(number, cond.name)
        overrides = [*cond.overrides, *trial_overrides(spec, params), *extra]
        try:
            loaded = load_scenario(cond.path, [*overrides, f"name={name}"])
            _check_feasible(loaded.scenario, {} if feasible is None else feasible, loaded.arm)
        except ScenarioError as exc:
            plan.error = f"{cond.name}: {exc}"
            plan.tasks = []
            return plan
        plan.tasks.append(Task(
            name=name, log_path=str((runs_dir / f"{name}.h5").resolve()), scenario_path=str(loaded.path),
            source_text=loaded.source_text, overrides=tuple(loaded.overrides),
            extends_chain=tuple(loaded.extends_chain), resolved_yaml=loaded.resolved_yaml(),
            after=spec.objective.after, cutoff_hz=spec.objective.cutoff_hz, force=False))
    return plan


@dataclass
class Outcome:
    """What a trial's rows say, ready for Optuna: ``state`` is complete, pruned (a run diverged or was stopped
    early: hopeless, which the samplers count as bad) or fail (a run could not produce metrics)."""

    state: str
    values: list[float] | None
    constraints: list[float]
    violations: list[float]
    feasible: bool
    reason: str
    statuses: dict[str, str]


def _reduce(values: list[float], how: str) -> float:
    arr = np.asarray(values, dtype=np.float64)
    return float(np.max(arr) if how == "max" else np.mean(arr))


def judge(spec: TuneSpec, rows: list[dict[str, Any]]) -> Outcome:
    """A trial's outcome from its rows (one per condition, in the conditions' order)."""
    statuses = {c.name: r.get("status", "failed") for c, r in zip(spec.conditions, rows)}
    failed = [(c.name, r) for c, r in zip(spec.conditions, rows) if r.get("status") == "failed" or not r.get("metrics")]
    n_con = len(spec.constraints)
    if failed:
        name, row = failed[0]
        return Outcome("fail", None, [math.nan] * n_con, [1e300] * n_con, False,
                       f"{name}: {row.get('reason') or 'no metrics'}", statuses)
    measured = []
    violations = []
    for con in spec.constraints:
        per_condition = [con.measure(r["metrics"][con.metric]) for r in rows]
        # the condition that does worst on it speaks for the trial
        cvals = [con.violation(x) for x in per_condition]
        worst = int(np.argmax(cvals))
        measured.append(per_condition[worst])
        violations.append(cvals[worst])
    feasible = all(v <= 0 for v in violations)
    values = []
    for metric in spec.objective.metrics:
        per_condition = [_reduce(r["metrics"][metric], spec.objective.joints) for r in rows]
        values.append(_reduce(per_condition, spec.objective.conditions))
    early = [(c.name, r) for c, r in zip(spec.conditions, rows) if r.get("status") in ("diverged", "stopped")]
    if early:
        name, row = early[0]
        return Outcome("pruned", values, measured, violations, False,
                       f"{name}: {row['status']}: {row.get('reason', '')}", statuses)
    bad = [m for m, v in zip(spec.objective.metrics, values) if not math.isfinite(v)]
    if bad:
        return Outcome("fail", None, measured, violations, feasible,
                       f"objective {bad[0]} is not finite (a metric this law or run does not have?)", statuses)
    return Outcome("complete", values, measured, violations, feasible, "", statuses)
