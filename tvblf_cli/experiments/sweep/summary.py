"""The summary of a sweep: one row per planned run, in run order, written atomically to DIR/summary.csv and
DIR/summary.json (docs/sweeps.md); the worst-joint statistic and the aggregates over Monte Carlo samples."""

from __future__ import annotations

import csv
import io
import json
import math
import shlex
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from tvblf_cli.experiments.sweep.plan import SweepPlan
from tvblf_cli.experiments.sweep.task import metric_function
from tvblf_cli.logs.targets import write_text_atomic


@dataclass
class SweepResult:
    plan: SweepPlan
    rows: list[dict[str, Any]]
    summary_csv: Path
    summary_json: Path
    elapsed_s: float
    counts: dict[str, int] = field(default_factory=dict)


SUMMARY_FORMAT = "tvblf-sweep-summary/1"


AGGREGATES = ("min", "mean", "max")
"""Per-joint metrics are also summarized over the joints by each of these (NaN joints ignored)."""


EXECUTION_FIELDS = ("wall_time_s", "task_time_s", "reused", "worker")
"""Row fields that depend on when and where a run was executed, not on what it computed."""


def _metric_names(rows: list[dict[str, Any] | None]) -> list[str]:
    names: dict[str, None] = {}
    for row in rows:
        for name in (row or {}).get("metrics") or {}:
            names.setdefault(name, None)
    return list(names)


def _joint_names(rows: list[dict[str, Any] | None], width: int) -> list[str]:
    for row in rows:
        joints = (row or {}).get("joints")
        if joints and len(joints) == width:
            return [str(j) for j in joints]
    return [f"joint{i + 1}" for i in range(width)]


def summary_stat(metric: str) -> str:
    """The joint that speaks for a run in tables and plots: the worst one (:func:`metrics.worst_joint`)."""
    from tvblf_cli.analysis.metrics import worst_joint

    return worst_joint(metric)


def aggregate(values: list[float], how: str) -> float:
    arr = np.asarray(values, dtype=np.float64)
    if arr.size == 0 or np.all(np.isnan(arr)):
        return math.nan
    return float({"min": np.nanmin, "mean": np.nanmean, "max": np.nanmax}[how](arr))


def _json_float(x: Any) -> Any:
    if isinstance(x, float) and not math.isfinite(x):
        return None if math.isnan(x) else ("inf" if x > 0 else "-inf")
    return x


def build_rows(sweep: SweepPlan, rows: list[dict[str, Any] | None]) -> tuple[list[dict[str, Any]], list[str],
                                                                           dict[str, int]]:
    """The summary rows (one per planned run, in run order) and the metric names."""
    names = _metric_names(rows)
    out = []
    for spec, row in zip(sweep.runs, rows):
        row = row or {"status": "not_run", "reason": "the sweep stopped before this run finished", "reused": False}
        out.append({
            "run": spec.name, "index": spec.index, "sample": spec.sample, "values": dict(spec.values),
            "overrides": list(spec.overrides), "status": row.get("status", ""), "reason": row.get("reason", ""),
            "reused": bool(row.get("reused", False)), "wall_time_s": row.get("wall_time_s", math.nan),
            "task_time_s": row.get("task_time_s", math.nan), "worker": row.get("worker", ""),
            "log": f"runs/{spec.name}.h5",
            "joints": row.get("joints"), "metrics": row.get("metrics") or {},
        })
    counts: dict[str, int] = {}
    for row in out:
        counts[row["status"]] = counts.get(row["status"], 0) + 1
    counts["reused"] = sum(1 for r in out if r["reused"])
    return out, names, counts


def write_summary(sweep: SweepPlan, raw_rows: list[dict[str, Any] | None], elapsed_s: float) -> SweepResult:
    """Write DIR/summary.csv and DIR/summary.json atomically (docs/sweeps.md describes both)."""
    rows, names, counts = build_rows(sweep, raw_rows)
    widths = {}
    for name in names:
        widths[name] = max((len(r["metrics"][name]) for r in rows if name in r["metrics"]), default=1)
    max_width = max(widths.values(), default=7)
    joints = _joint_names(raw_rows, max_width)
    axes = [a for a in sweep.spec.axes if a.kind != "fixed"]

    header = ["run", "index", "sample", *[a.key for a in axes], "status", "reason", "reused", "wall_time_s",
              "task_time_s", "worker", "overrides", "log"]
    metric_cols: list[tuple[str, str, Any]] = []
    for name in names:
        if widths[name] == 1:
            metric_cols.append((name, name, 0))
        else:
            metric_cols += [(f"{name}.{joints[j] if j < len(joints) else j}", name, j) for j in range(widths[name])]
            metric_cols += [(f"{name}.{how}", name, how) for how in AGGREGATES]
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(header + [c[0] for c in metric_cols])
    for r in rows:
        cells: list[Any] = [r["run"], r["index"], "" if r["sample"] is None else r["sample"]]
        cells += [_csv_value(r["values"].get(a.key)) for a in axes]
        cells += [r["status"], r["reason"], r["reused"], _csv_float(r["wall_time_s"]), _csv_float(r["task_time_s"]),
                  r["worker"],
                  shlex.join(r["overrides"]), r["log"]]
        for _, name, j in metric_cols:
            vals = r["metrics"].get(name)
            if vals is None:
                cells.append("")
            elif isinstance(j, str):
                cells.append(_csv_float(aggregate(vals, j)))
            else:
                cells.append(_csv_float(vals[j]) if j < len(vals) else "")
        writer.writerow(cells)

    doc = {
        "format": SUMMARY_FORMAT,
        "scenario": str(sweep.spec.scenario),
        "sweep_file": str(sweep.spec.sweep_file) if sweep.spec.sweep_file else None,
        "description": sweep.spec.description,
        "axes": [{"key": a.key, "kind": a.kind, "spec": a.spec, **({"values": list(a.values)} if a.kind == "grid"
                                                                     else {"dist": a.dist, "params": list(a.params)})}
                 for a in axes],
        "fixed": [a.override(0) for a in sweep.spec.axes if a.kind == "fixed"],
        "samples": sweep.spec.samples,
        "seed": sweep.spec.seed,
        "after": sweep.after,
        "cutoff_hz": sweep.cutoff_hz,
        "metric_function": metric_function()[0],
        "metrics": names,
        "joints": joints,
        "aggregates": list(AGGREGATES),
        "counts": counts,
        "elapsed_s": elapsed_s,
        "runs": [{**{k: v for k, v in r.items() if k not in ("joints", "metrics")},
                  "wall_time_s": _json_float(r["wall_time_s"]), "task_time_s": _json_float(r["task_time_s"]),
                  "metrics": {n: [_json_float(x) for x in v] for n, v in r["metrics"].items()},
                  "aggregates": {n: {how: _json_float(aggregate(v, how)) for how in AGGREGATES}
                                 for n, v in r["metrics"].items() if len(v) > 1}}
                 for r in rows],
    }
    out = sweep.out_dir
    csv_path, json_path = out / "summary.csv", out / "summary.json"
    write_text_atomic(csv_path, buf.getvalue())
    write_text_atomic(json_path, json.dumps(doc, indent=1, allow_nan=False) + "\n")
    return SweepResult(sweep, rows, csv_path, json_path, elapsed_s, counts)


def _csv_float(x: Any) -> str:
    if x is None:
        return ""
    x = float(x)
    return "nan" if math.isnan(x) else repr(x)


def _csv_value(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, (list, dict)):
        return json.dumps(v)
    return str(v)
