"""tvblf from Python (a notebook, a script): load a scenario, run it, read logs. Stable names, docs/python-api.md.

    from tvblf_cli import api

    sc = api.load("scenarios/paper/fig1_tracking.yaml", "duration=5", {"controller.k2": 20})
    log = api.run(sc, out="outputs")                 # a RunLog: numpy arrays by HDF5 path
    log["state/q"], log.time, log.status
    api.to_pandas(log)                                # pandas, with `pip install '.[pandas]'`

    def control(q, dq, qd, dqd, params):             # a law defined right here (docs/laws.md)
        return params.kp * (qd - q) + params.kd * (dqd - dq)
    log = api.run(sc, law=control, params={"kp": 400.0, "kd": 40.0})

Input errors raise :class:`tvblf_cli.errors.TvblfError` subclasses with the same one-line messages as the CLI;
a run that diverges or whose law fails returns its log (``log.status`` says so) instead of raising.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping

from tvblf_cli.errors import LawFailed, SimulationDiverged, TvblfError
from tvblf_cli.logs import RunLog, read_log
from tvblf_cli.scenario import LoadedScenario, load_scenario

__all__ = ["LoadedScenario", "RunLog", "TvblfError", "joint_names", "load", "read", "run", "to_pandas", "with_law"]


def _override_strings(overrides: Iterable[str | Mapping[str, Any]]) -> list[str]:
    import yaml

    out: list[str] = []
    for item in overrides:
        if isinstance(item, str):
            out.append(item)
        else:
            for key, value in item.items():
                text = yaml.safe_dump(value, default_flow_style=True).strip()
                out.append(f"{key}={text.removesuffix('...').strip()}")
    return out


def load(path: str | Path, *overrides: str | Mapping[str, Any]) -> LoadedScenario:
    """A scenario file with overrides: strings ``"key.path=value"`` or mappings ``{"key.path": value}``."""
    return load_scenario(path, _override_strings(overrides))


def run(scenario: LoadedScenario | str | Path, out: str | Path = "outputs", *,
        law: Callable[..., Any] | None = None, params: Mapping[str, Any] | None = None,
        compiled: bool | None = None, **hooks: Any) -> RunLog:
    """Run a scenario and return its log read back into memory.

    ``law``: a ``control`` function defined in Python (a plain function, or a ``numba.njit`` one for the compiled
    form) replacing the scenario's controller; ``params`` its parameters; ``hooks`` any of PARAMS, SIGNALS,
    prepare, init, describe (docs/laws.md). The log records the function's source text and hash; its resolved
    scenario names the law ``python:...`` and cannot be rerun without the function.
    """
    from tvblf_cli.sim.driver import run as run_scenario

    loaded = load(scenario) if isinstance(scenario, (str, Path)) else scenario
    if law is not None:
        loaded = with_law(loaded, law, params, compiled, **hooks)
    try:
        result = run_scenario(loaded, out)
        path = result.path
    except (SimulationDiverged, LawFailed) as exc:  # the log is kept: the caller reads its status
        path = exc.path
    return read_log(path, warn=False)


def with_law(loaded: LoadedScenario, law: Callable[..., Any], params: Mapping[str, Any] | None = None,
             compiled: bool | None = None, **hooks: Any) -> LoadedScenario:
    """The scenario with its controller replaced by a law defined in Python."""
    from tvblf_cli.laws import source as source_
    from tvblf_cli.laws.registry import PluginConfig

    law_source = source_.from_function(law, **hooks)
    controller = PluginConfig(kind="plugin", path=f"python:{law_source.key}", params=dict(params or {}),
                              compiled=compiled)
    scenario = loaded.scenario.model_copy(update={"controller": controller})
    return dataclasses.replace(loaded, scenario=scenario)


def read(path: str | Path, datasets: Iterable[str] | None = None) -> RunLog:
    """A log file as numpy arrays (``log["state/q"]``, ``log.time``, ``log.attrs``); checked like the CLI checks."""
    return read_log(path, datasets, warn=False)


def joint_names(log: RunLog) -> list[str]:
    """The arm's driven joints, the columns of every per-joint dataset (the log stores them as a JSON list)."""
    import json

    names = log.attrs.get("joint_names", [])
    return [str(x) for x in (json.loads(names) if isinstance(names, str) else names)]


def to_pandas(log: RunLog | str | Path, datasets: Iterable[str] | None = None) -> Any:
    """A log as a pandas DataFrame indexed by time, columns (dataset, joint). Needs pandas (the [pandas] extra)."""
    try:
        import pandas as pd
    except ImportError:
        raise TvblfError("to_pandas needs pandas: pip install 'tvblf-cli[pandas]' (or pip install pandas)") from None
    if not isinstance(log, RunLog):
        log = read(log)
    names = list(datasets) if datasets is not None else [k for k in log.data if k != "time"]
    joints = joint_names(log) or None
    frames = {}
    for name in names:
        arr = log[name]
        if arr.ndim == 1:
            frames[(name, "")] = arr
            continue
        labels = joints if joints is not None and len(joints) == arr.shape[1] else [str(j) for j in range(arr.shape[1])]
        for j, label in enumerate(labels):
            frames[(name, label)] = arr[:, j]
    frame = pd.DataFrame(frames, index=pd.Index(log.time, name="time"))
    frame.columns = pd.MultiIndex.from_tuples(frame.columns, names=["dataset", "joint"])
    return frame
