"""The only bridge from a log to the figures: :func:`run_data` turns an in-memory RunLog into a :class:`RunData`
(arrays, labels, torque limits, disturbance windows). It reads no file."""

from __future__ import annotations

from typing import TYPE_CHECKING
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from tvblf_cli.logs import RunLog


RMS_AFTER = 1.0
"""The default start of the steady-state window: ``tvblf compare``'s ``--after`` default (tests/figures/
test_paper_controls.py holds the two together)."""


@dataclass(frozen=True)
class Window:
    """A time interval to shade (a disturbance's active window)."""

    start: float
    end: float
    label: str = "disturbance"


@dataclass
class RunData:
    """What the figures need from one run, as arrays (T,) and (T, n)."""

    label: str
    name: str
    controller: str
    status: str
    status_reason: str
    time: np.ndarray
    signals: dict[str, np.ndarray]
    joint_names: tuple[str, ...]
    torque_limits: np.ndarray | None = None
    windows: tuple[Window, ...] = ()
    period: float | None = None
    """The reference's period (s), when it has one (sinusoids with one frequency on every moving joint)."""
    full: Any = None
    """A :class:`tvblf_cli.figures.reduce.FullRecord` when the arrays hold only a long log's per-bucket extremes
    (figures.reduce): the statistics over every row that the figures print or clip by. None: the arrays are the log."""
    source: str = ""
    """The log file's name without its suffix ("" for a log not read from a file)."""
    law: str = ""
    """The law as the legend names it: the controller kind, or a plugin law's file name."""
    numbers: tuple[int, ...] = ()
    """The joints' numbers in the arm (1-based), when only some joints are drawn (``--joints``); () for all."""
    display: str = ""
    """The run's name in titles: its label without the status tag."""
    after: float = RMS_AFTER
    """Where the steady state starts (s): the panel notes' RMS and N_hat's fit cover t >= after, the window of
    ``tvblf compare --after`` (default RMS_AFTER, compare's default), so that figure and table agree."""

    @property
    def joint_numbers(self) -> tuple[int, ...]:
        return self.numbers or tuple(range(1, self.n + 1))

    @property
    def n(self) -> int:
        return self.signals["state/q"].shape[1]

    @property
    def failed(self) -> bool:
        return self.status not in ("", "completed")

    def __getitem__(self, key: str) -> np.ndarray:
        return self.signals[key]


def _pretty_joint(name: str) -> str:
    if name.startswith("joint") and name[5:].isdigit():
        return f"joint {name[5:]}"
    return name


def disturbance_windows(attrs: dict[str, Any]) -> tuple[Window, ...]:
    """Active windows of the run's disturbances, from the log attributes, tolerant of logs without them.

    Looked for, in order: a root attribute ``disturbance_windows`` (JSON: a list of ``[start, end]`` pairs or of
    objects with ``start``/``end`` and optionally ``kind``/``label``/``name``), then any attribute whose name ends in
    ``_window`` or ``_windows``, then the ``start``/``end`` keys of the entries of ``disturbances`` in the resolved
    scenario (``scenario_yaml``). Windows that are empty or not finite are dropped; an unbounded end is kept as +inf
    (drawn to the end of the plot).
    """
    found: list[Window] = []
    keys = ["disturbance_windows"] + sorted(
        k for k in attrs if k != "disturbance_windows" and (k.endswith("_window") or k.endswith("_windows"))
    )
    for key in keys:
        if key in attrs:
            default = key[: -len("_windows")] if key.endswith("_windows") else key[: -len("_window")]
            found.extend(_parse_windows(attrs[key], default if key != "disturbance_windows" else "disturbance"))
    if not found and isinstance(attrs.get("scenario_yaml"), str):
        try:
            import yaml

            scenario = yaml.safe_load(attrs["scenario_yaml"]) or {}
        except Exception:  # a damaged scenario text only loses the shading
            scenario = {}
        entries = scenario.get("disturbances") if isinstance(scenario, dict) else None
        if isinstance(entries, list):
            found.extend(_parse_windows(entries, "disturbance"))
    unique: list[Window] = []
    for w in found:
        if w not in unique:
            unique.append(w)
    return tuple(unique)


def _parse_windows(value: Any, default_label: str) -> list[Window]:
    if isinstance(value, (bytes, str)):
        try:
            value = json.loads(value)
        except (ValueError, TypeError):
            return []
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, dict):
        value = [value]
    out: list[Window] = []
    if not isinstance(value, list):
        return out
    if len(value) == 2 and all(isinstance(v, (int, float)) for v in value):
        value = [value]
    for item in value:
        start = end = None
        label = default_label
        if isinstance(item, (list, tuple)) and len(item) == 2:
            start, end = item
        elif isinstance(item, dict):
            if item.get("active_in_run") is False:
                continue
            label = str(item.get("label") or item.get("name") or item.get("kind") or default_label)
            if "window" in item and isinstance(item["window"], (list, tuple)) and len(item["window"]) == 2:
                start, end = item["window"]
            else:
                start = item.get("start", item.get("t_start"))
                end = item.get("end", item.get("t_end", item.get("stop")))
                if start is None and end is None:
                    continue
                start = 0.0 if start is None else start
                end = math.inf if end is None else end
        try:
            s, e = float(start), float(end)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            continue
        if math.isfinite(s) and e > s:
            out.append(Window(s, e, label))
    return out


NEEDED = (
    "state/q", "state/dq", "state/ddq", "reference/q", "reference/dq", "reference/ddq", "envelope/lower",
    "envelope/upper", "control/tau", "control/tau_cmd", "estimate/n_hat", "estimate/n_true",
)

OPTIONAL = ("controller/w_norm", "controller/h_max", "task/flange_pos", "task/flange_pos_d", "task/position_error",
            "task/orientation_error")
"""Signals some laws log (the RBF network's weight norm and largest activation, tvblf_nn and nn), and the flange's
pose (the task/ group, figures/cartesian.py; absent from logs written before it): read when there."""


def reference_period(attrs: dict[str, Any]) -> float | None:
    """The period of the run's reference, from the resolved scenario in the log (None: not periodic, or unknown)."""
    text = attrs.get("scenario_yaml")
    if not isinstance(text, str):
        return None
    try:
        import yaml

        from tvblf_cli.tasks.reference import SinusoidSpec, period

        trajectory = (yaml.safe_load(text) or {}).get("trajectory")
        if not isinstance(trajectory, dict) or trajectory.get("kind", "sinusoid") != "sinusoid":
            return None
        return period(SinusoidSpec.model_validate(trajectory))
    except Exception:  # a log from another version, or a damaged text, just has no period
        return None


def law_name(attrs: dict[str, Any], controller: str) -> str:
    """The controller kind, or for a plugin law its file's name (every plugin law logs the kind 'plugin')."""
    if controller != "plugin" or not isinstance(attrs.get("scenario_yaml"), str):
        return controller
    try:
        import yaml

        path = ((yaml.safe_load(attrs["scenario_yaml"]) or {}).get("controller") or {}).get("path")
    except Exception:  # a damaged scenario text keeps the kind
        return controller
    return Path(str(path)).stem if path else controller


def run_data(log: "RunLog", label: str | None = None) -> RunData:
    """The figures' view of a log already in memory."""
    attrs = log.attrs
    n = log["state/q"].shape[1] if log["state/q"].ndim == 2 else 0
    names = attrs.get("joint_names")
    try:
        joints = tuple(json.loads(names)) if isinstance(names, str) else tuple(names)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        joints = ()
    if len(joints) != n:
        joints = tuple(f"joint{i + 1}" for i in range(n))
    limits = attrs.get("torque_limits")
    limits_arr = np.asarray(limits, dtype=float).reshape(-1) if limits is not None and not isinstance(limits, str) else None
    if limits_arr is not None and limits_arr.shape != (n,):
        limits_arr = None
    name = log.name
    controller = log.controller
    law = law_name(attrs, controller)
    return RunData(
        label=label or (f"{name} ({law})" if law else name),
        name=name,
        controller=controller,
        status=log.status,
        status_reason=str(attrs.get("status_reason", "") or ""),
        time=np.asarray(log.time, dtype=float),
        signals={k: np.asarray(log[k], dtype=float) for k in NEEDED + OPTIONAL if k in log.data},
        joint_names=joints,
        torque_limits=limits_arr,
        windows=disturbance_windows(attrs),
        period=reference_period(attrs),
        source=Path(log.path).stem if getattr(log, "path", None) else "",
        law=law,
    )


def label_runs(runs: Sequence[RunData], labels: Sequence[str | None] | None = None) -> None:
    """Legend labels: the one given per run (``tvblf plot --label``), else 'scenario (law)'; two runs that would
    read the same are told apart by their log file's name (else '#2', '#3'); a failed run gets its status."""
    given = list(labels or [])
    given += [None] * (len(runs) - len(given))
    bases = [g if g else (f"{r.name} ({r.law or r.controller})" if (r.law or r.controller) else r.name)
             for r, g in zip(runs, given)]
    for i, (run, base) in enumerate(zip(runs, bases)):
        same = [k for k, b in enumerate(bases) if b == base and not given[k]]
        if not given[i] and len(same) > 1:
            stems = [runs[k].source for k in same]
            if all(stems) and len(set(stems)) == len(stems) and any(st != run.name for st in stems):
                base = f"{base} [{run.source}]"
            elif same.index(i) > 0:
                base = f"{base} #{same.index(i) + 1}"
        run.display = base
        run.label = base + (f" [{run.status.upper()}]" if run.failed else "")
