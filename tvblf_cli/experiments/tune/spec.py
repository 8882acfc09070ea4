"""The tune file (docs/tuning.md): what to tune, over which conditions, towards which objective, under which
constraints, on which budget. Read and checked whole before anything is run or written: every error is one line
naming the file and the key."""

from __future__ import annotations

import difflib
import hashlib
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from tvblf_cli.errors import ScenarioError, TvblfError


class TuneError(TvblfError):
    """A tune that cannot be planned or started (bad tune file, a study of another tune file in DIR)."""


TUNE_FILE_KEYS = ("scenario", "description", "overrides", "space", "objective", "constraints", "trials", "timeout",
                  "batch", "sampler", "early_stop", "quick")
OBJECTIVE_KEYS = ("minimize", "joints", "after", "conditions", "cutoff_hz")
SAMPLER_KEYS = ("kind", "seed", "startup")
QUICK_KEYS = ("trials", "overrides")
SAMPLERS = ("tpe", "cmaes", "random")
DISTRIBUTIONS = ("loguniform", "uniform", "int", "choice")
REDUCTIONS = ("max", "mean")
REQUIRES = ("all", "any", "max", "mean")
DEFAULT_BATCH = 8
"""Trials asked before any is told. The batch, not --jobs, fixes the order in which the sampler sees results, so
the same file and seed give the same trials whatever --jobs is (docs/tuning.md, Determinism)."""
MAX_TRIALS = 100_000


@dataclass(frozen=True)
class Dimension:
    """One key of ``space``: the scenario key, its distribution, and for ``* [vector]`` the vector it scales."""

    key: str
    dist: Literal["loguniform", "uniform", "int", "choice"]
    low: float = 0.0
    high: float = 0.0
    choices: tuple[Any, ...] = ()
    times: tuple[float, ...] | None = None
    text: str = ""

    def value(self, x: Any) -> Any:
        """The scenario value of the sampled ``x`` (a list when the dimension scales a vector)."""
        if self.times is not None:
            return [float(x) * v for v in self.times]
        return x

    def values_at_edges(self) -> list[Any]:
        """The values whose scenarios are validated up front: both ends of a range, every choice."""
        if self.dist == "choice":
            return [self.value(c) for c in self.choices]
        lo, hi = (int(self.low), int(self.high)) if self.dist == "int" else (self.low, self.high)
        return [self.value(lo), self.value(hi)]


@dataclass(frozen=True)
class Constraint:
    """``[REDUCE] METRIC OP VALUE`` (the claims files' threshold: REDUCE over joints is all, any, max or mean;
    all = every joint must satisfy it). It must hold under every condition."""

    metric: str
    op: str
    value: float
    require: str
    text: str

    def measure(self, per_joint: list[float]) -> float:
        """The joints reduced the way the criterion reads them: for ``all`` the worst joint, for ``any`` the best."""
        import numpy as np

        v = np.asarray(per_joint, dtype=np.float64)
        upper = self.op in ("<", "<=")
        if self.require == "max":
            return float(np.max(v))
        if self.require == "mean":
            return float(np.mean(v))
        worst = self.require == "all"
        return float(np.max(v) if upper == worst else np.min(v))

    def violation(self, x: float) -> float:
        """Optuna's reading of a constraint: <= 0 is feasible. A strict comparison met with equality is infeasible:
        the smallest positive number then."""
        if not math.isfinite(x):
            return 1e300
        c = x - self.value if self.op in ("<", "<=") else self.value - x
        if c == 0.0 and self.op in ("<", ">"):
            return 5e-324
        return c

    def holds(self, x: float) -> bool:
        from tvblf_cli.analysis.claims import _OPS

        return math.isfinite(x) and bool(_OPS[self.op](x, self.value))


@dataclass(frozen=True)
class Objective:
    metrics: tuple[str, ...]
    joints: str = "max"
    after: float = 1.0
    conditions: str = "max"
    cutoff_hz: float = 10.0


@dataclass(frozen=True)
class Condition:
    """One scenario the gains must hold under (its file, the fixed overrides, its short name in run names)."""

    name: str
    path: Path
    overrides: tuple[str, ...]


@dataclass(frozen=True)
class TuneSpec:
    path: Path
    conditions: tuple[Condition, ...]
    space: tuple[Dimension, ...]
    objective: Objective
    constraints: tuple[Constraint, ...]
    trials: int
    timeout: float | None
    batch: int
    sampler: str
    seed: int
    startup: int
    early_stop: bool
    description: str = ""
    resolved: tuple[str, ...] = field(default=(), compare=False)
    """Each condition's resolved scenario YAML (with the fixed overrides): part of the study's fingerprint."""

    @property
    def multi(self) -> bool:
        return len(self.objective.metrics) > 1

    def fingerprint(self) -> str:
        """What makes two tune files the same study (everything but the budget): a study database in DIR with
        another fingerprint is refused."""
        doc = {
            "conditions": [[c.name, list(c.overrides)] for c in self.conditions], "resolved": list(self.resolved),
            "space": [[d.key, d.dist, d.low, d.high, list(d.choices), d.times] for d in self.space],
            "objective": [list(self.objective.metrics), self.objective.joints, self.objective.after,
                          self.objective.conditions, self.objective.cutoff_hz],
            "constraints": [[c.metric, c.op, c.value, c.require] for c in self.constraints],
            "batch": self.batch, "sampler": [self.sampler, self.seed, self.startup], "early_stop": self.early_stop,
        }
        return hashlib.sha256(json.dumps(doc, sort_keys=True, default=str).encode()).hexdigest()


def _metric(name: Any, where: str) -> str:
    from tvblf_cli.analysis.metrics import METRICS

    if not isinstance(name, str) or name not in METRICS:
        close = difflib.get_close_matches(str(name), list(METRICS), n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise TuneError(f"{where}: unknown metric {name!r}{hint} (known: {', '.join(METRICS)}; docs/metrics.md)")
    return name


_DIST = re.compile(r"^\s*([A-Za-z_]\w*)\s*\((.*)\)\s*(?:\*\s*(\[.*\]))?\s*$", re.DOTALL)


def parse_dimension(key: Any, text: Any, where: str) -> Dimension:
    """``loguniform(a, b)``, ``uniform(a, b)``, ``int(a, b)`` (both ends included), ``choice(x, y, ...)``;
    a range may scale a per-joint vector: ``loguniform(0.1, 10) * [868.5, 2171.25, ...]``."""
    from tvblf_cli.experiments.sweep.grammar import _numbers, _parse_value, check_key, split_top_level

    if not isinstance(key, str):
        raise TuneError(f"{where}: key {key!r} must be a dotted scenario path like controller.k2")
    here = f"{where}.{key}"
    try:
        key = check_key(key, here)
    except ScenarioError as exc:
        raise TuneError(str(exc)) from None
    if not isinstance(text, str) or not (m := _DIST.match(text)):
        raise TuneError(f"{here}: expected loguniform(a, b), uniform(a, b), int(a, b) or choice(x, y, ...), "
                        f"got {text!r}")
    name, args, vector = m.group(1), m.group(2), m.group(3)
    if name not in DISTRIBUTIONS:
        close = difflib.get_close_matches(name, DISTRIBUTIONS, n=1)
        hint = f"; did you mean {close[0]}()?" if close else ""
        raise TuneError(f"{here}: unknown distribution {name}(){hint} (allowed: {', '.join(DISTRIBUTIONS)})")
    try:
        if name == "choice":
            if vector:
                raise TuneError(f"{here}: choice(...) cannot scale a vector; list the vectors' values instead")
            pieces = [p for p in split_top_level(args)]
            if pieces == [""] or any(not p.strip() for p in pieces):
                raise TuneError(f"{here}: choice() needs at least one value, none empty")
            choices = tuple(_parse_value(p, here) for p in pieces)
            for c in choices:
                if c is not None and not isinstance(c, (bool, int, float, str)):
                    raise TuneError(f"{here}: choice(): {c!r} is not a number, string or boolean")
            if len(set(map(repr, choices))) != len(choices):
                raise TuneError(f"{here}: choice(): a value is listed twice")
            return Dimension(key, "choice", choices=choices, text=text.strip())
        lo, hi = _numbers(args, name, here, (2,))
    except (ScenarioError, ValueError) as exc:
        raise TuneError(str(exc)) from None
    if name == "int" and not (isinstance(lo, int) and isinstance(hi, int)):
        raise TuneError(f"{here}: int(low, high) needs whole numbers, got {lo!r}, {hi!r}")
    if lo == hi:
        raise TuneError(f"{here}: {name}({lo:g}, {hi:g}) is an empty range; give low < high (or fix the value "
                        "under overrides)")
    if lo > hi:
        raise TuneError(f"{here}: {name}({lo:g}, {hi:g}) is inverted; give low < high")
    if name == "loguniform" and lo <= 0:
        raise TuneError(f"{here}: loguniform(low, high) needs low > 0, got {lo:g}")
    times = None
    if vector:
        try:
            parsed = _parse_value(vector, here)
        except ScenarioError as exc:
            raise TuneError(str(exc)) from None
        if not isinstance(parsed, list) or not parsed or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in parsed):
            raise TuneError(f"{here}: '* [...]' needs a list of finite numbers (one per joint), got {vector}")
        if name == "int":
            raise TuneError(f"{here}: int(...) cannot scale a vector; use uniform or loguniform")
        times = tuple(float(v) for v in parsed)
    return Dimension(key, name, float(lo), float(hi), times=times, text=text.strip())  # type: ignore[arg-type]


def parse_constraint(text: Any, where: str) -> Constraint:
    """``"min_margin > 0"``, ``"max peak_tau < 300"``, ``"any violations <= 0"``."""
    if not isinstance(text, str):
        raise TuneError(f"{where}: expected a comparison like \"min_margin > 0\", got {text!r}")
    m = re.match(r"^\s*(?:(all|any|max|mean)\s+)?([A-Za-z_][A-Za-z0-9_]*)\s*(<=|>=|<|>)\s*(\S+)\s*$", text)
    if not m:
        raise TuneError(f"{where}: {text!r}: expected [all|any|max|mean] METRIC OP VALUE with OP one of <, <=, >, >= "
                        "(e.g. \"min_margin > 0\")")
    require, metric, op, number = m.group(1) or "all", m.group(2), m.group(3), m.group(4)
    metric = _metric(metric, f"{where}: {text!r}")
    try:
        value = float(number)
    except ValueError:
        raise TuneError(f"{where}: {text!r}: {number!r} is not a number") from None
    if not math.isfinite(value):
        raise TuneError(f"{where}: {text!r}: the bound must be finite")
    return Constraint(metric, op, value, require, text.strip())


def _mapping(value: Any, where: str, allowed: tuple[str, ...]) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise TuneError(f"{where}: expected a mapping (keys: {', '.join(allowed)})")
    for k in value:
        if k not in allowed:
            close = difflib.get_close_matches(str(k), allowed, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise TuneError(f"{where}.{k}: unknown key{hint} (allowed: {', '.join(allowed)})")
    return value


def _whole(value: Any, where: str, low: int, high: int = MAX_TRIALS) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise TuneError(f"{where}: expected a whole number in {low}..{high}, got {value!r}")
    return value


def _number(value: Any, where: str, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or (
            value <= 0 if positive else value < 0):
        raise TuneError(f"{where}: expected a finite number {'> 0' if positive else '>= 0'}, got {value!r}")
    return float(value)


def _fixed_overrides(value: Any, where: str) -> tuple[str, ...]:
    from tvblf_cli.experiments.sweep.grammar import value_text

    if value is None:
        return ()
    if not isinstance(value, dict):
        raise TuneError(f"{where}: expected a mapping of key.path: value (applied to every trial)")
    return tuple(f"{k}={value_text(v)}" for k, v in value.items())


def load_tune_file(path: Path, trials: int | None = None, quick: bool = False) -> TuneSpec:
    """Read and check a tune file; ``trials`` (``--trials``) replaces the file's budget, ``quick`` applies its
    ``quick:`` block (fewer trials, shorter runs). Every scenario and every range end is validated here.

    Raises:
        TuneError/ScenarioError: one line naming the file and the key.
    """
    from tvblf_cli.scenario.loading import _load_mapping

    path = Path(path)
    data, _ = _load_mapping(path)
    where = str(path)
    for k in data:
        if k not in TUNE_FILE_KEYS:
            close = difflib.get_close_matches(str(k), TUNE_FILE_KEYS, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise TuneError(f"{where}: {k}: unknown key in a tune file{hint} (allowed: {', '.join(TUNE_FILE_KEYS)})")
    scen = data.get("scenario")
    paths = [scen] if isinstance(scen, str) else scen
    if not isinstance(paths, list) or not paths or not all(isinstance(p, str) and p.strip() for p in paths):
        raise TuneError(f"{where}: scenario: required, a scenario path relative to this file or a list of them "
                        "(the conditions the gains must hold under)")
    fixed = _fixed_overrides(data.get("overrides"), f"{where}: overrides")
    quick_block = _mapping(data.get("quick") or {}, f"{where}: quick", QUICK_KEYS)
    if quick:
        fixed = fixed + _fixed_overrides(quick_block.get("overrides"), f"{where}: quick.overrides")
    conditions = []
    names: set[str] = set()
    for i, p in enumerate(paths):
        full = (path.parent / p).resolve()
        if not full.exists():
            raise TuneError(f"{where}: scenario{'' if isinstance(scen, str) else f'.{i}'}: {p}: no such file")
        name = re.sub(r"[^A-Za-z0-9_.-]", "_", full.stem)
        if name in names:
            name = f"{name}{i}"
        names.add(name)
        conditions.append(Condition(name, full, fixed))

    space_map = data.get("space")
    if not isinstance(space_map, dict) or not space_map:
        raise TuneError(f"{where}: space: required, a mapping of scenario key: loguniform(a, b) | uniform(a, b) | "
                        "int(a, b) | choice(x, ...)")
    space = tuple(parse_dimension(k, v, f"{where}: space") for k, v in space_map.items())

    obj = _mapping(data.get("objective"), f"{where}: objective", OBJECTIVE_KEYS)
    raw = obj.get("minimize")
    metrics = [raw] if isinstance(raw, str) else raw
    if not isinstance(metrics, list) or not metrics:
        raise TuneError(f"{where}: objective.minimize: required, a metric of docs/metrics.md (or a list of them: "
                        "a Pareto front)")
    metrics = [_metric(m, f"{where}: objective.minimize") for m in metrics]
    if len(set(metrics)) != len(metrics):
        raise TuneError(f"{where}: objective.minimize: a metric is listed twice")
    joints = obj.get("joints", "max")
    if joints not in REDUCTIONS:
        raise TuneError(f"{where}: objective.joints: expected max or mean, got {joints!r}")
    over = obj.get("conditions", "max")
    if over not in REDUCTIONS:
        raise TuneError(f"{where}: objective.conditions: expected max or mean, got {over!r}")
    objective = Objective(tuple(metrics), joints, _number(obj.get("after", 1.0), f"{where}: objective.after"), over,
                          _number(obj.get("cutoff_hz", 10.0), f"{where}: objective.cutoff_hz", positive=True))

    raw_constraints = data.get("constraints") or []
    if not isinstance(raw_constraints, list):
        raise TuneError(f"{where}: constraints: expected a list of comparisons like \"min_margin > 0\"")
    constraints = tuple(parse_constraint(c, f"{where}: constraints.{i}") for i, c in enumerate(raw_constraints))

    n_trials = trials if trials is not None else (quick_block.get("trials") if quick and "trials" in quick_block
                                                  else data.get("trials"))
    if n_trials is None:
        raise TuneError(f"{where}: trials: required, the budget (a whole number >= 1), or give --trials")
    if isinstance(n_trials, bool) or not isinstance(n_trials, int) or n_trials <= 0:
        label = "--trials" if trials is not None else "trials"
        raise TuneError(f"{where}: {label}: the budget must be a whole number >= 1, got {n_trials!r}")
    if n_trials > MAX_TRIALS:
        raise TuneError(f"{where}: trials: at most {MAX_TRIALS}, got {n_trials}")
    timeout = data.get("timeout")
    if timeout is not None:
        timeout = _number(timeout, f"{where}: timeout", positive=True)
    batch = _whole(data.get("batch", DEFAULT_BATCH), f"{where}: batch", 1, 1024)
    samp = _mapping(data.get("sampler") or {}, f"{where}: sampler", SAMPLER_KEYS)
    kind = samp.get("kind", "tpe")
    if kind not in SAMPLERS:
        close = difflib.get_close_matches(str(kind), SAMPLERS, n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise TuneError(f"{where}: sampler.kind: unknown sampler {kind!r}{hint} (allowed: {', '.join(SAMPLERS)})")
    seed = _whole(samp.get("seed", 0), f"{where}: sampler.seed", 0, 2**32 - 1)
    startup = _whole(samp.get("startup", 10), f"{where}: sampler.startup", 0)
    early = data.get("early_stop")
    if early is None:  # on when a run that leaves the envelope has already failed a constraint
        early = any(c.metric == "min_margin" and c.op in (">", ">=") and c.value >= 0 for c in constraints)
    elif not isinstance(early, bool):
        raise TuneError(f"{where}: early_stop: expected true or false, got {early!r}")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise TuneError(f"{where}: description: expected text")
    spec = TuneSpec(path, tuple(conditions), space, objective, tuple(constraints), n_trials, timeout, batch, kind,
                    seed, startup, early, description)
    return _validated(spec)


def _validated(spec: TuneSpec) -> TuneSpec:
    """Load every condition, and every condition at both ends of every range (each choice), so that a typo in a
    key (did-you-mean from the scenario's schema) or a range the schema refuses is found before a trial runs."""
    from dataclasses import replace

    from tvblf_cli.experiments.sweep.grammar import value_text
    from tvblf_cli.scenario import load_scenario

    resolved = []
    for cond in spec.conditions:
        base = load_scenario(cond.path, list(cond.overrides))
        if spec.objective.after >= base.scenario.duration:
            raise TuneError(f"{spec.path}: objective.after: {spec.objective.after:g} s is not shorter than the "
                            f"duration of {cond.path.name} ({base.scenario.duration:g} s): the metrics' window would "
                            "be empty")
        resolved.append(base.resolved_yaml())
        for dim in spec.space:
            if dim.key == "name":
                raise TuneError(f"{spec.path}: space.name: the tune names each trial's runs itself")
            for v in dim.values_at_edges():
                try:
                    load_scenario(cond.path, [*cond.overrides, f"{dim.key}={value_text(v)}"])
                except ScenarioError as exc:
                    raise TuneError(f"{spec.path}: space.{dim.key}: {dim.text}: at {value_text(v)}: {exc}") from None
    return replace(spec, resolved=tuple(resolved))
