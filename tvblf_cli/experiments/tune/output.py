"""What a tune writes: DIR/trials.csv and .json (every trial: values, objective, constraints, status), DIR/best.yaml
(the best trial's scenario, runnable as is; DIR/best/<condition>.yaml for each condition) and DIR/figures/.

Every file is written to a temporary name and renamed, so an interrupted tune never leaves half a table."""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path
from typing import Any

from tvblf_cli.experiments.tune.spec import TuneSpec
from tvblf_cli.experiments.tune.study import trial_record
from tvblf_cli.experiments.tune.trials import scenario_values
from tvblf_cli.logs.targets import write_text_atomic

TRIALS_FORMAT = 1


def _state_name(state: Any) -> str:
    return {"COMPLETE": "complete", "PRUNED": "pruned", "FAIL": "failed", "RUNNING": "running",
            "WAITING": "waiting"}.get(state.name, state.name.lower())


def summaries(study: Any, spec: TuneSpec, told: dict[int, dict[str, Any]] | None = None) -> list[dict[str, Any]]:
    """One JSON-ready record per trial of the study, in trial order. ``told`` memoises the records of finished
    trials (never changed once told) over a tune's calls: rebuilt each time, they cost the client O(trials) per
    told trial (~1.3 ms a trial at 96 trials, growing with the budget)."""
    out = []
    for t in study.get_trials(deepcopy=False):
        if told is not None and t.number in told:
            out.append(told[t.number])
            continue
        ua = trial_record(t)
        state = _state_name(t.state)
        values = list(t.values) if t.values is not None else None
        feasible = bool(ua.get("feasible", False)) and state == "complete"
        out.append({
            "trial": t.number, "state": state, "feasible": feasible,
            "params": dict(t.params), "values": scenario_values(spec, t.params) if t.params else {},
            "objective": values, "objective_measured": ua.get("objective_measured"),
            "constraints": [{"constraint": c.text, "value": v, "holds": c.holds(v) if v is not None else False}
                            for c, v in zip(spec.constraints, ua.get("constraint_values") or [])],
            "statuses": ua.get("statuses", {}), "reason": ua.get("reason", ""), "runs": ua.get("runs", []),
            "reused": ua.get("reused", False), "wall_time_s": ua.get("wall_time_s"),
        })
        if told is not None and t.state.is_finished():
            told[t.number] = out[-1]
    return out


def _dominates(a: list[float], b: list[float]) -> bool:
    return all(x <= y for x, y in zip(a, b)) and any(x < y for x, y in zip(a, b))


def best_of(rows: list[dict[str, Any]], spec: TuneSpec) -> list[dict[str, Any]]:
    """The best feasible complete trial (one objective; the lowest number wins a tie), or the Pareto front of the
    feasible complete trials (several objectives), by first objective then number."""
    ok = [r for r in rows if r["feasible"] and r["objective"] is not None and r["trial"] < spec.trials]
    if not ok:
        return []
    if not spec.multi:
        return [min(ok, key=lambda r: (r["objective"][0], r["trial"]))]
    front = [r for r in ok if not any(_dominates(o["objective"], r["objective"]) for o in ok)]
    return sorted(front, key=lambda r: (r["objective"], r["trial"]))


def _fmt(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return "" if math.isnan(v) else repr(v)
    if isinstance(v, (list, dict)):
        return json.dumps(v)
    return str(v)


def write_tables(rows: list[dict[str, Any]], spec: TuneSpec, out_dir: Path, best_yaml: bool = True) -> None:
    """trials.csv/.json (and pareto.csv), and best.yaml unless ``best_yaml`` is false (a tune in progress skips
    it while its best trial is unchanged: it loads the scenario twice, the bulk of writing the tables)."""
    best = best_of(rows, spec)
    doc = {
        "format": TRIALS_FORMAT, "tune_file": str(spec.path), "trials_budget": spec.trials,
        "objective": {"minimize": list(spec.objective.metrics), "joints": spec.objective.joints,
                      "after": spec.objective.after, "conditions": spec.objective.conditions},
        "constraints": [c.text for c in spec.constraints], "conditions": [c.name for c in spec.conditions],
        "sampler": {"kind": spec.sampler, "seed": spec.seed, "startup": spec.startup, "batch": spec.batch},
        "early_stop": spec.early_stop,
        "best": [r["trial"] for r in best], "trials": rows,
    }
    write_text_atomic(out_dir / "trials.json", json.dumps(doc, indent=1, allow_nan=False, default=str) + "\n")
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    keys = [d.key for d in spec.space]
    scaled = [d.key for d in spec.space if d.times is not None]
    header = ["trial", "state", "feasible", *keys, *[f"{k} (factor)" for k in scaled], *spec.objective.metrics, *[c.text for c in spec.constraints],
              *[f"status:{c.name}" for c in spec.conditions], "reason"]
    writer.writerow(header)
    for r in rows:
        obj = r["objective"] or r["objective_measured"] or [None] * len(spec.objective.metrics)
        cons = [c["value"] for c in r["constraints"]] or [None] * len(spec.constraints)
        writer.writerow([r["trial"], r["state"], r["feasible"], *[_fmt(r["values"].get(k)) for k in keys],
                         *[_fmt(r["params"].get(k)) for k in scaled],
                         *[_fmt(v) for v in obj], *[_fmt(v) for v in cons],
                         *[r["statuses"].get(c.name, "") for c in spec.conditions], r["reason"]])
    write_text_atomic(out_dir / "trials.csv", buf.getvalue())
    if spec.multi:
        front = io.StringIO()
        w = csv.writer(front, lineterminator="\n")
        w.writerow(["trial", *keys, *spec.objective.metrics])
        for r in best:
            w.writerow([r["trial"], *[_fmt(r["values"].get(k)) for k in keys], *[_fmt(v) for v in r["objective"]]])
        write_text_atomic(out_dir / "pareto.csv", front.getvalue())
    if best_yaml:
        write_best(best[0] if best else None, spec, out_dir)


def best_scenario_text(row: dict[str, Any], spec: TuneSpec, condition_index: int = 0) -> str:
    """The scenario of a trial under one condition, resolved (every default explicit, the early stop off), named
    ``<scenario name>_tuned``: what ``tvblf run`` runs as is."""
    import yaml

    from tvblf_cli.experiments.tune.trials import trial_overrides
    from tvblf_cli.scenario import load_scenario

    cond = spec.conditions[condition_index]
    base = load_scenario(cond.path, list(cond.overrides))
    name = f"{base.scenario.name}_tuned"[:120]
    loaded = load_scenario(cond.path, [*cond.overrides, *trial_overrides(spec, row["params"]), f"name={name}"])
    objective = ", ".join(f"{m} = {v:.6g}" for m, v in zip(spec.objective.metrics, row["objective"]))
    head = [f"# tvblf tune {spec.path.name}: trial {row['trial']}, the best feasible trial of {spec.trials} "
            f"({objective}; {spec.objective.joints} over joints, {spec.objective.conditions} over "
            f"{len(spec.conditions)} condition(s), t >= {spec.objective.after:g} s)",
            f"# condition {cond.name}: {cond.path}",
            "# tuned values:"]
    head += [f"#   {k}: {yaml.safe_dump(v, default_flow_style=True).strip().removesuffix('...').strip()}"
             for k, v in row["values"].items()]
    return "\n".join(head) + "\n" + loaded.resolved_yaml()


def write_best(row: dict[str, Any] | None, spec: TuneSpec, out_dir: Path) -> None:
    if row is None:
        return
    write_text_atomic(out_dir / "best.yaml", best_scenario_text(row, spec, 0))
    if len(spec.conditions) > 1:
        folder = out_dir / "best"
        folder.mkdir(exist_ok=True)
        for i, cond in enumerate(spec.conditions):
            write_text_atomic(folder / f"{cond.name}.yaml", best_scenario_text(row, spec, i))


def write_outputs(study: Any, spec: TuneSpec, out_dir: Path, figures: bool = True) -> list[dict[str, Any]]:
    rows = summaries(study, spec)
    write_tables(rows, spec, out_dir)
    if figures and any(r["state"] == "complete" for r in rows):
        from tvblf_cli.experiments.tune.figures import draw

        draw(study, spec, rows, out_dir / "figures")
    return rows
