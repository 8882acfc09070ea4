"""``tvblf compare``: the metrics of several run logs side by side, each run as a ratio to a baseline.

Everything comes from the logs (:func:`tvblf_cli.analysis.metrics.all_metrics`). Logs that cover different time spans are
all cut to their common span first; logs on different time grids keep their own samples; logs of different
trajectories are compared anyway. Each of these is said in the output (``notes``), never silently.
"""

from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from tvblf_cli.analysis import metrics
from tvblf_cli.errors import LogFormatError, TvblfError
from tvblf_cli.logs import RunLog, read_log


@dataclass
class RunEntry:
    file: str
    scenario: str
    controller: str
    status: str
    metrics: dict[str, np.ndarray]
    ratio: dict[str, np.ndarray]
    task: dict[str, float] = field(default_factory=dict)
    """The flange's metrics (metrics.TASK_METRICS): one value each."""
    task_ratio: dict[str, float] = field(default_factory=dict)
    joints: list[str] = field(default_factory=list)
    """This run's joints (its arm's), the order of its metrics; the ratio of each is to the baseline's joint of the
    same name (NaN where the baseline has none)."""


@dataclass
class Comparison:
    baseline: str
    after: float
    cutoff_hz: float
    span: tuple[float, float]
    joints: list[str]
    runs: list[RunEntry]
    """The baseline first, then the other runs in the order given."""
    notes: list[str] = field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        return {
            "baseline": self.baseline,
            "after": self.after,
            "cutoff_hz": self.cutoff_hz,
            "span": list(self.span),
            "joints": self.joints,
            "notes": self.notes,
            "units": {name: info.unit for name, info in metrics.METRICS.items()},
            "task_units": {name: info.unit for name, info in metrics.TASK_METRICS.items()},
            "runs": [
                {"file": r.file, "scenario": r.scenario, "controller": r.controller, "status": r.status,
                 "joints": r.joints,
                 "metrics": {k: _json_list(v) for k, v in r.metrics.items()},
                 "ratio_to_baseline": {k: _json_list(v) for k, v in r.ratio.items()},
                 "task_metrics": {k: _json_list(np.array([v]))[0] for k, v in r.task.items()},
                 "task_ratio_to_baseline": {k: _json_list(np.array([v]))[0] for k, v in r.task_ratio.items()}}
                for r in self.runs
            ],
        }

    def to_csv(self) -> str:
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(["file", "scenario", "controller", "metric", "unit", "joint", "value", "ratio_to_baseline"])
        for r in self.runs:
            for name, values in r.metrics.items():
                for j, joint in enumerate(r.joints):
                    w.writerow([r.file, r.scenario, r.controller, name, metrics.METRICS[name].unit, joint,
                                _csv_num(values[j]), _csv_num(r.ratio[name][j])])
            for name, value in r.task.items():  # the flange's metrics: one row each, joint column "flange"
                w.writerow([r.file, r.scenario, r.controller, name, metrics.TASK_METRICS[name].unit, "flange",
                            _csv_num(value), _csv_num(r.task_ratio[name])])
        return buf.getvalue()


def _json_list(values: np.ndarray) -> list[float | None]:
    return [float(v) if math.isfinite(v) else None for v in np.asarray(values, dtype=float)]


def _csv_num(v: float) -> str:
    return repr(float(v)) if math.isfinite(v) else ""


def ratio(value: np.ndarray, base: np.ndarray) -> np.ndarray:
    """value / base per joint; 1 where both are 0, inf where only the baseline is 0, NaN where either is NaN."""
    value = np.asarray(value, dtype=float)
    base = np.asarray(base, dtype=float)
    out = np.full(value.shape, np.nan)
    ok = np.isfinite(value) & np.isfinite(base)
    nz = ok & (base != 0)
    out[nz] = value[nz] / base[nz]
    both0 = ok & (base == 0) & (value == 0)
    out[both0] = 1.0
    only_base0 = ok & (base == 0) & (value != 0)
    out[only_base0] = np.inf * np.sign(value[only_base0])
    return out


def _trajectory_text(log: RunLog) -> str:
    import yaml

    try:
        data = yaml.safe_load(str(log.attrs.get("scenario_yaml", "")))
    except yaml.YAMLError:
        return ""
    if not isinstance(data, dict):
        return ""
    return json.dumps(data.get("trajectory"), sort_keys=True)


def compare(baseline: str | Path, runs: Sequence[str | Path], after: float = 1.0,
            cutoff_hz: float = 10.0) -> Comparison:
    """Read the logs (refusing non-tvblf files), cut them to their common span and compute every metric."""
    if not math.isfinite(after) or after < 0:
        raise TvblfError(f"--after: must be a finite number of seconds >= 0, got {after:g}")
    if not math.isfinite(cutoff_hz) or cutoff_hz <= 0:
        raise TvblfError(f"--cutoff-hz: must be a positive frequency in Hz, got {cutoff_hz:g}")
    paths = [Path(baseline), *map(Path, runs)]
    logs = [read_log(p) for p in paths]
    for p, log in zip(paths, logs):
        if len(log.time) < 2:
            raise LogFormatError(f"{p}: the log has {len(log.time)} rows; at least 2 are needed for metrics")
    starts = [float(log.time[0]) for log in logs]
    ends = [float(log.time[-1]) for log in logs]
    t0, t1 = max(starts), min(ends)
    notes: list[str] = []
    if t1 < t0:
        raise TvblfError(f"the logs have no common time span (they cover t from {t0:g} s and up to {t1:g} s)")
    if after > max(ends):
        raise TvblfError(f"--after {after:g} s: past the end of every log (the longest ends at t = {max(ends):g} s); "
                         "pass a smaller --after")
    # A log that stopped early (diverged, interrupted) can end the common span before --after: that is a result,
    # not bad input. The steady-state window is then empty and those metrics are NaN, as docs/metrics.md says of a
    # metric with no rows; the constraint metrics still cover the common span.
    early = t1 < after
    if early:
        notes.append(f"the common span ends at t = {t1:g} s, before --after {after:g} s (a log stopped early): only "
                     "the constraint metrics have rows, every other metric is NaN")
    if len({round(s, 9) for s in starts}) > 1 or len({round(e, 9) for e in ends}) > 1:
        notes.append(f"the logs cover different time spans; every metric is computed on their common span "
                     f"t in [{t0:g}, {t1:g}] s")
    periods = [metrics.sample_period(log.time) for log in logs]
    if max(periods) - min(periods) > 1e-9 * max(periods):
        notes.append("the logs have different time grids (row spacing "
                     + ", ".join(f"{p:g} s" for p in periods) + "); each log's metrics use its own samples")
    nyquist = 0.5 / max(periods)
    if cutoff_hz >= nyquist:
        notes.append(f"the cut-off {cutoff_hz:g} Hz is at or above the Nyquist frequency {nyquist:g} Hz of the "
                     "coarsest log: its high-frequency powers are 0 by construction")
    traj = [_trajectory_text(log) for log in logs]
    if len(set(traj)) > 1:
        differing = [str(p) for p, t in zip(paths, traj) if t != traj[0]]
        notes.append("different reference trajectories than the baseline in " + ", ".join(differing)
                     + ": the ratios compare different tasks")
    for p, log in zip(paths, logs):
        if log.status != "completed":
            reason = log.attrs.get("status_reason", "")
            notes.append(f"{p} ended {log.status!r}" + (f" ({reason})" if reason else ""))
    if early:
        notes.append(f"constraint metrics cover t in [{t0:g}, {t1:g}] s")
    elif after > t0:
        notes.append(f"constraint metrics cover t in [{t0:g}, {t1:g}] s; all others t in [{after:g}, {t1:g}] s")
    else:
        notes.append(f"every metric covers t in [{t0:g}, {t1:g}] s")
    values = [metrics.all_metrics(metrics.restrict(log, t0, t1), after=after, cutoff_hz=cutoff_hz) for log in logs]
    tasks = [metrics.task_metrics(metrics.restrict(log, t0, t1), after=after) for log in logs]
    missing = [str(p) for p, log in zip(paths, logs) if "task/position_error" not in log.data]
    if missing and len(missing) < len(paths):  # a difference between the logs (none has it: the task rows are NaN)
        notes.append("no task/ group (a log from before tvblf logged the flange) in " + ", ".join(missing)
                     + ": its flange metrics are NaN")
    names = [log_joints(log) for log in logs]
    for p, joints in zip(paths[1:], names[1:]):
        if joints != names[0]:
            common = [j for j in joints if j in names[0]]
            notes.append(f"{p} has other joints than the baseline ({len(joints)}: {', '.join(joints)}); its ratios "
                         + (f"compare the joints of the same name only ({', '.join(common)})" if common
                            else "are undefined (no joint of the same name)"))
    entries = []
    for p, log, vals, joints, task in zip(paths, logs, values, names, tasks):
        match = [names[0].index(j) if j in names[0] else -1 for j in joints]
        entries.append(RunEntry(
            file=str(p), scenario=log.name, controller=log.controller, status=log.status, metrics=vals,
            ratio={k: ratio(v, _aligned(values[0][k], match)) for k, v in vals.items()}, joints=joints,
            task=task, task_ratio={k: float(ratio(np.array([v]), np.array([tasks[0][k]]))[0]) for k, v in task.items()},
        ))
    return Comparison(baseline=str(paths[0]), after=after, cutoff_hz=cutoff_hz, span=(t0, t1), joints=names[0],
                      runs=entries, notes=notes)


def log_joints(log: Any) -> list[str]:
    """The joint names a log records (joint1..jointN when it records none that fit its columns)."""
    n = log["state/q"].shape[1]
    recorded = log.attrs.get("joint_names")
    try:
        joints = [str(j) for j in (json.loads(recorded) if isinstance(recorded, str) else recorded)]
    except (TypeError, ValueError):
        joints = []
    return joints if len(joints) == n else [f"joint{i + 1}" for i in range(n)]


def _aligned(base: np.ndarray, match: list[int]) -> np.ndarray:
    """The baseline's per-joint values in a run's joint order (``match[j]``: index in the baseline, -1: none)."""
    base = np.asarray(base, dtype=float)
    return np.array([base[i] if i >= 0 else np.nan for i in match])


# ----------------------------------------------------------------------------------------------------------------
# Text output


def _fmt(v: float) -> str:
    if not math.isfinite(v):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf")
    if v == 0:
        return "0"
    if 1e-2 <= abs(v) < 1e4:
        return f"{v:.4g}"
    return f"{v:.3e}"


def _fmt_ratio(v: float) -> str:
    if not math.isfinite(v):
        return "-" if math.isnan(v) else ("x inf" if v > 0 else "x -inf")
    return f"x{v:.4g}"


def format_table(cmp: Comparison) -> str:
    """The comparison as plain text: per metric, the baseline's values and each run's values and ratio."""
    labels = [f"{r.scenario} [{r.controller}]" for r in cmp.runs]
    labels[0] += " (baseline)"
    name_w = max(24, max(len(s) for s in labels) + 2)
    # 11 characters hold every number _fmt writes ("-1.234e+04"); a longer joint name ("panda_joint1") widens every
    # column, so that names never run into each other
    col_w = max(11, 2 + max(len(j) for r in cmp.runs for j in (r.joints or cmp.joints)))
    lines = [f"baseline: {cmp.runs[0].file}"]
    for r in cmp.runs[1:]:
        lines.append(f"run:      {r.file}")
    lines.append(f"window: after = {cmp.after:g} s, cut-off = {cmp.cutoff_hz:g} Hz")
    for note in cmp.notes:
        lines.append(f"note: {note}")
    header = " " * name_w + "".join(f"{j:>{col_w}}" for j in cmp.joints)
    group = None
    for name, info in metrics.METRICS.items():
        if info.group != group:
            group = info.group
            lines.append("")
            lines.append(f"== {group} ==")
        lines.append(f"{name} [{info.unit}]: {info.text}")
        lines.append(header)
        for k, (r, label) in enumerate(zip(cmp.runs, labels)):
            vals = r.metrics[name]
            if r.joints and r.joints != cmp.joints:  # another arm: its own joint names above its values
                lines.append(" " * name_w + "".join(f"{j:>{col_w}}" for j in r.joints))
            lines.append(f"  {label:<{name_w - 2}}" + "".join(f"{_fmt(v):>{col_w}}" for v in vals))
            if k > 0:
                lines.append(f"  {'  ratio to baseline':<{name_w - 2}}"
                             + "".join(f"{_fmt_ratio(v):>{col_w}}" for v in r.ratio[name]))
    lines.append("")
    lines.append("== task (the flange, world frame) ==")
    for name, info in metrics.TASK_METRICS.items():
        lines.append(f"{name} [{info.unit}]: {info.text}")
        for k, (r, label) in enumerate(zip(cmp.runs, labels)):
            value = r.task.get(name, float("nan"))
            extra = f"  ({_fmt_ratio(r.task_ratio.get(name, float('nan')))} baseline)" if k > 0 else ""
            lines.append(f"  {label:<{name_w - 2}}{_fmt(value):>{col_w}}{extra}")
    return "\n".join(lines) + "\n"


