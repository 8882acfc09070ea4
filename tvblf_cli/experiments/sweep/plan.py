"""Planning a sweep: the user's request (axes from the command line or a sweep file, Monte Carlo draws), one
RunSpec per run with its name and overrides, every run's scenario validated before anything is run or written."""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import re
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from tvblf_cli.errors import ScenarioError, TvblfError
from tvblf_cli.experiments.sweep.grammar import Axis, axis_from_yaml, check_key, parse_axis, value_text


MAX_RUNS = 1_000_000


NAME_MAX = 120
"""Scenario names (hence run names) are limited to 120 characters by the schema."""


SWEEP_FILE_KEYS = ("scenario", "description", "overrides", "axes", "samples", "seed")


class SweepError(TvblfError):
    """A sweep that cannot be planned or started (bad axis, unreachable scheduler, locked folder)."""


@dataclass(frozen=True)
class SweepSpec:
    """What the user asked for: a base scenario, axes, and the Monte Carlo sample count and seed."""

    scenario: Path
    axes: tuple[Axis, ...]
    samples: int | None = None
    seed: int = 0
    sweep_file: Path | None = None
    description: str = ""


@dataclass(frozen=True)
class Task:
    """Everything a worker needs for one run (picklable; the worker reads no scenario file)."""

    name: str
    log_path: str
    scenario_path: str
    source_text: str
    overrides: tuple[str, ...]
    extends_chain: tuple[str, ...]
    resolved_yaml: str
    after: float
    cutoff_hz: float
    force: bool


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep: its place, its axis values and the overrides that make it."""

    index: int
    name: str
    sample: int | None
    values: dict[str, Any]
    overrides: tuple[str, ...]
    """Overrides applied to the base scenario (fixed ones first, then the axes), without the run's name: exactly
    what ``tvblf run SCENARIO <overrides>`` needs to repeat this run alone."""
    task: Task


@dataclass
class SweepPlan:
    spec: SweepSpec
    out_dir: Path
    runs: list[RunSpec]
    after: float
    cutoff_hz: float

    @property
    def grid_axes(self) -> list[Axis]:
        return [a for a in self.spec.axes if a.kind == "grid"]

    @property
    def random_axes(self) -> list[Axis]:
        return [a for a in self.spec.axes if a.kind == "random"]

    @property
    def fixed_axes(self) -> list[Axis]:
        return [a for a in self.spec.axes if a.kind == "fixed"]


def load_sweep_file(path: Path) -> SweepSpec:
    """Read a sweep file: ``scenario`` (relative to the file), ``overrides`` (fixed, every run), ``axes``,
    optional ``samples``, ``seed``, ``description`` (docs/sweeps.md)."""
    from tvblf_cli.scenario.loading import _load_mapping

    data, _ = _load_mapping(path)
    return _sweep_spec_from_mapping(data, path)


def is_sweep_file(path: Path) -> bool:
    """A sweep file is a YAML mapping with ``scenario:`` or ``axes:``; a scenario has neither key."""
    from tvblf_cli.scenario.loading import _load_mapping

    data, _ = _load_mapping(path)
    return "scenario" in data or "axes" in data


def _sweep_spec_from_mapping(data: dict[str, Any], path: Path) -> SweepSpec:
    unknown = [k for k in data if k not in SWEEP_FILE_KEYS]
    if unknown:
        raise SweepError(f"{path}: {unknown[0]}: unknown key in a sweep file (allowed: {', '.join(SWEEP_FILE_KEYS)})")
    base = data.get("scenario")
    if not isinstance(base, str) or not base.strip():
        raise SweepError(f"{path}: scenario: required, the base scenario's path relative to this file")
    axes_map = data.get("axes")
    if axes_map is None:
        axes_map = {}
    if not isinstance(axes_map, dict):
        raise SweepError(f"{path}: axes: expected a mapping of key.path: values")
    fixed_map = data.get("overrides")
    if fixed_map is None:
        fixed_map = {}
    if not isinstance(fixed_map, dict):
        raise SweepError(f"{path}: overrides: expected a mapping of key.path: value (applied to every run)")
    fixed = tuple(Axis(check_key(str(k), f"{path}: overrides.{k}"), "fixed", value_text(v), (v,), (value_text(v),))
                  for k, v in fixed_map.items())
    axes = fixed + tuple(axis_from_yaml(k, v, str(path)) for k, v in axes_map.items())
    samples = data.get("samples")
    if samples is not None and (isinstance(samples, bool) or not isinstance(samples, int) or samples < 1):
        raise SweepError(f"{path}: samples: expected a whole number >= 1, got {samples!r}")
    seed = data.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise SweepError(f"{path}: seed: expected a whole number >= 0, got {seed!r}")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise SweepError(f"{path}: description: expected text")
    return SweepSpec((path.parent / base).resolve(), axes, samples, seed, path, description)


def make_spec(target: Path, axis_texts: list[str] | tuple[str, ...] = (), samples: int | None = None,
              seed: int | None = None) -> SweepSpec:
    """A SweepSpec from the command line: a scenario (or a sweep file) and axes; CLI axes come after the file's,
    and --samples/--seed given on the command line win over the file's."""
    from dataclasses import replace

    if is_sweep_file(target):
        spec = load_sweep_file(target)
    else:
        spec = SweepSpec(target, ())
    axes = spec.axes + tuple(parse_axis(t) for t in axis_texts)
    return replace(spec, axes=axes, samples=samples if samples is not None else spec.samples,
                   seed=seed if seed is not None else spec.seed)


def draw_samples(axis: Axis, n: int, seed: int) -> list[float | int]:
    """``n`` draws of a random axis. The stream depends only on (seed, axis key): adding, removing or reordering
    other axes does not change this axis's values, and the first k of n draws equal the k draws of a smaller
    sweep (numpy's generators fill arrays in order), so raising --samples keeps the runs already done."""
    rng = np.random.default_rng(np.random.SeedSequence([seed, zlib.crc32(axis.key.encode())]))
    a, b = axis.params
    if axis.dist == "uniform":
        return [float(x) for x in rng.uniform(a, b, n)]
    if axis.dist == "normal":
        return [float(x) for x in rng.normal(a, b, n)]
    if axis.dist == "loguniform":
        return [float(x) for x in np.exp(rng.uniform(math.log(a), math.log(b), n))]
    if axis.dist == "randint":
        return [int(x) for x in rng.integers(int(a), int(b), n)]
    raise AssertionError(axis.dist)  # pragma: no cover - the grammar admits no other


_UNSAFE = re.compile(r"[^A-Za-z0-9_.-]")


def run_name(base: str, tokens: list[str], canonical: str) -> str:
    """``<base>__<key>-<value>__...``; characters a file name should not hold become ``_``. When that loses
    information, or the name would pass 120 characters, it is cut and ends in ``-`` + 8 hex digits of a hash of
    the run's overrides, so distinct runs never share a name."""
    full = "__".join([base, *tokens]) if tokens else base
    safe = _UNSAFE.sub("_", full)
    if safe == full and len(full) <= NAME_MAX:
        return full
    digest = hashlib.sha1(canonical.encode()).hexdigest()[:8]
    return safe[: NAME_MAX - 9] + "-" + digest


def _blame(axes: list[Axis], message: str) -> list[Axis]:
    """The axes whose key the validation message names (field path or a sub-path of it)."""
    hits = []
    for axis in axes:
        pattern = rf"(^|[\s'\"]){re.escape(axis.key)}(?=[:.=\s'\"]|$)"
        if re.search(pattern, message):
            hits.append(axis)
    return hits


def plan(spec: SweepSpec, out_dir: Path, after: float = 1.0, cutoff_hz: float = 10.0,
         force: bool = False) -> SweepPlan:
    """Expand the axes into runs and validate every run's scenario before anything is run or written.

    Raises:
        SweepError/ScenarioError: one line naming the axis (and the run) at fault.
    """
    from tvblf_cli.scenario import load_scenario

    if not spec.scenario.exists():
        raise SweepError(f"{spec.scenario}: no such file (the sweep's base scenario)")
    keys = [a.key for a in spec.axes]
    for key in keys:
        if keys.count(key) > 1:
            raise SweepError(f"axis {key}: given more than once")
    grid = [a for a in spec.axes if a.kind == "grid"]
    rand = [a for a in spec.axes if a.kind == "random"]
    fixed = [a for a in spec.axes if a.kind == "fixed"]
    if rand and spec.samples is None:
        raise SweepError(f"axis {rand[0].key}={rand[0].spec} is random: give --samples N (how many draws)")
    if spec.samples is not None and not rand:
        raise SweepError("--samples needs a random axis (uniform, normal, loguniform or randint)")
    if not math.isfinite(after) or after < 0:
        raise SweepError(f"--after: expected a time >= 0 in seconds, got {after!r}")
    n_samples = spec.samples or 1
    n_grid = math.prod(len(a.values) for a in grid)
    total = n_grid * n_samples
    if total > MAX_RUNS:
        raise SweepError(f"the sweep has {total} runs; at most {MAX_RUNS}")

    base = load_scenario(spec.scenario, [a.override(0) for a in fixed])
    base_name = base.scenario.name
    draws = {a.key: draw_samples(a, n_samples, spec.seed) for a in rand}
    fixed_overrides = [a.override(0) for a in fixed]
    sample_width = max(4, len(str(n_samples - 1)))
    runs_dir = (out_dir / "runs").resolve()
    feasible: dict[str, None] = {}
    runs: list[RunSpec] = []
    names: set[str] = set()
    too_short: tuple[float, str] | None = None
    index = 0
    for combo in itertools.product(*(range(len(a.values)) for a in grid)):
        for sample in range(n_samples):
            values: dict[str, Any] = {}
            axis_overrides: list[str] = []
            tokens: list[str] = []
            for axis, i in zip(grid, combo):
                values[axis.key] = axis.values[i]
                axis_overrides.append(axis.override(i))
                tokens.append(f"{axis.key}-{axis.texts[i]}")
            for axis in rand:
                v = draws[axis.key][sample]
                values[axis.key] = v
                axis_overrides.append(f"{axis.key}={value_text(v)}")
            if rand:
                tokens.append(f"s{sample:0{sample_width}d}")
            overrides = tuple(fixed_overrides + axis_overrides)
            name = run_name(base_name, tokens, "\n".join(overrides) + f"\nsample={sample}")
            if name in names:  # pragma: no cover - run_name hashes whenever names could collide
                raise SweepError(f"two runs would share the name {name}; rename an axis value")
            names.add(name)
            where = f"sweep run {' '.join(axis_overrides) or '(base)'}"
            try:
                loaded = load_scenario(spec.scenario, [*overrides, f"name={name}"])
                _check_feasible(loaded.scenario, feasible, loaded.arm)
            except ScenarioError as exc:
                blamed = _blame(spec.axes, str(exc))
                label = f"axis {blamed[0].key}={blamed[0].spec}" if blamed else where
                raise ScenarioError(f"{label}: {exc}" + (f" [in {where}]" if blamed and grid + rand else "")) from None
            if after >= loaded.scenario.duration and too_short is None:
                too_short = (loaded.scenario.duration, where)
            task = Task(
                name=name, log_path=str(runs_dir / f"{name}.h5"), scenario_path=str(loaded.path),
                source_text=loaded.source_text, overrides=tuple(loaded.overrides),
                extends_chain=tuple(loaded.extends_chain), resolved_yaml=loaded.resolved_yaml(), after=after,
                cutoff_hz=cutoff_hz, force=force,
            )
            runs.append(RunSpec(index, name, sample if rand else None, values, overrides, task))
            index += 1
    if too_short is not None:  # after every scenario is known valid: a bad value is the more basic error
        raise SweepError(f"--after {after:g} s is not shorter than duration {too_short[0]:g} s ({too_short[1]}): "
                         "every metric window would be empty; pass a smaller --after")
    return SweepPlan(spec, out_dir, runs, after, cutoff_hz)


def _check_feasible(scenario: Any, memo: dict[str, None], arm: Any) -> None:
    """The checks ``tvblf validate`` makes beyond the schema (the envelope contains the reference and the initial
    state), without building the MuJoCo model. They cost ~80 ms per scenario, so each distinct combination of the
    fields they read is checked once: a gain sweep checks once in all."""
    from tvblf_cli.tasks import reference
    from tvblf_cli.sim.driver import _check_envelope, _initial_state
    from tvblf_cli.sim.reference_check import check_ranges

    dumped = scenario.model_dump(mode="json")
    key = json.dumps([dumped["trajectory"], dumped["envelope"], dumped["duration"], dumped["simulation"]["timestep"],
                      dumped["robot"]["initial"], arm.joints,
                      dumped["robot"]["model"], dumped["simulation"]["control_period"]], sort_keys=True)
    if key in memo:
        return
    ref_kind, ref_P = reference.pack(scenario.trajectory, arm.n)
    q0, _ = _initial_state(scenario, ref_kind, ref_P, arm.n)
    _check_envelope(scenario, q0, arm.n, arm.joints)
    check_ranges(scenario, arm.ranges, arm.joints)
    memo[key] = None
