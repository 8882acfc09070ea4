"""Network design as data: generated layouts of the RBF network's centres, and a width rule.

``controller.rbf.centers`` is an explicit matrix (one row per network input, one column per node; the article's
printed 3 x 7 is the default) or a generated layout:

    {kind: grid, ranges: [[lo, hi], ...], nodes: [n1, n2, ...]}    a grid over the given range of each input
    {kind: orbit, nodes: 16}                                         nodes along the reference's orbit, sampled from
                                                                     the trajectory itself at equal time steps
    {kind: random, ranges: [[lo, hi], ...], nodes: 16, seed: 0}      uniform in the ranges, from its own seed

``controller.rbf.width`` is a number or ``{rule: spacing, factor: 1.0}``: factor x the mean distance from each node
to its nearest neighbour (with factor 1 a node's Gaussian is exp(-1/2) = 0.61 at its neighbour).

Why an orbit layout: a node helps only where the state passes, and along the reference the state stays on one closed
curve (for sin t on (q, dq), the unit circle). The article's printed centres lie on the line x1 = x2 = x3, which that
curve never comes near and which is symmetric in a way that makes the lumped term unfittable (docs/paper.md, "Why
the printed network is inert").

The grid and random layouts need nothing but their own fields and are resolved when the network is validated; the
orbit layout needs the scenario's trajectory and is resolved by :func:`resolve_networks` when the scenario is
validated. Nothing here runs in the compiled loop.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Callable, Iterator, Literal, Union

import numpy as np
from pydantic import BaseModel, Field, model_validator

from tvblf_cli.scenario.types import StrictModel

MAX_NODES = 4096
"""Nodes per joint's network. The compiled law evaluates every node of every joint at each control step (about
10 ns a node and input), so a layout past this is a typo, not a design."""

Range = Annotated[list[float], Field(min_length=2, max_length=2)]
"""[low, high] of one network input (a list: YAML has no tuples)."""


class GridLayout(StrictModel):
    """Nodes on a regular grid: ``nodes[r]`` points from ``ranges[r][0]`` to ``ranges[r][1]`` along input r."""

    kind: Literal["grid"] = "grid"
    ranges: list[Range] = Field(min_length=1, description="[low, high] of each network input, in the order of "
                                "controller.rbf.inputs (rad, rad/s, rad/s^2)")
    nodes: Union[int, list[int]] = Field(description="Grid points along each input's range (one number: the same "
                                         "for every input); the network has their product")

    @model_validator(mode="after")
    def _check(self) -> "GridLayout":
        counts = self.counts()
        if len(counts) != len(self.ranges):
            raise ValueError(f"nodes lists {len(counts)} counts but ranges has {len(self.ranges)} inputs")
        if any(c < 1 for c in counts):
            raise ValueError("every node count must be at least 1")
        if math.prod(counts) > MAX_NODES:
            raise ValueError(f"the grid has {math.prod(counts)} nodes; at most {MAX_NODES} are allowed")
        _check_ranges(self.ranges)
        return self

    def counts(self) -> list[int]:
        return [self.nodes] * len(self.ranges) if isinstance(self.nodes, int) else list(self.nodes)


class OrbitLayout(StrictModel):
    """Nodes on the reference's orbit: the network inputs evaluated on the reference (e1 = e2 = 0, alpha = dq_d,
    dalpha = ddq_d) at ``nodes`` equally spaced times over one period of the reference (or over the run)."""

    kind: Literal["orbit"] = "orbit"
    nodes: int = Field(ge=1, le=MAX_NODES, description="Nodes, at equal time steps along the reference")
    span: Literal["period", "duration"] = Field(
        default="period", description="'period': one period of a periodic reference; 'duration': the whole run")


class RandomLayout(StrictModel):
    """Nodes drawn uniformly in the given ranges from the layout's own seed (the same seed, the same nodes)."""

    kind: Literal["random"] = "random"
    ranges: list[Range] = Field(min_length=1, description="[low, high] of each network input")
    nodes: int = Field(ge=1, le=MAX_NODES, description="Nodes")
    seed: int = Field(default=0, ge=0, lt=2**63, description="Seed of this layout's draws (not the scenario's seed)")

    @model_validator(mode="after")
    def _check(self) -> "RandomLayout":
        _check_ranges(self.ranges)
        return self


Layout = Annotated[Union[GridLayout, OrbitLayout, RandomLayout], Field(discriminator="kind")]


class SpacingWidth(StrictModel):
    """The Gaussian width from the layout: ``factor`` x the mean nearest-neighbour distance between nodes."""

    rule: Literal["spacing"] = "spacing"
    factor: float = Field(default=1.0, gt=0, description="Width = factor x mean nearest-neighbour distance")


def _check_ranges(ranges: list[Range]) -> None:
    for lo, hi in ranges:
        if not lo <= hi:
            raise ValueError(f"range [{lo:g}, {hi:g}]: low must not exceed high")


class Placed:
    """A network's resolved centres (inputs, nodes) and width. Equal when the numbers are (a spec holding one
    compares by value, as pydantic models do)."""

    __slots__ = ("centers", "width")

    def __init__(self, centers: np.ndarray, width: float) -> None:
        self.centers = centers
        self.width = float(width)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Placed) and self.width == other.width and np.array_equal(self.centers, other.centers)

    __hash__ = None  # type: ignore[assignment]


# --- generators -------------------------------------------------------------------------------------------------

ON_REFERENCE: dict[str, int | None] = {
    "q": 0, "q_d": 0, "dq": 1, "dq_d": 1, "alpha": 1, "ddq": 2, "ddq_d": 2, "dalpha": 2, "e1": None, "e2": None,
}
"""Which reference signal (0 q_d, 1 dq_d, 2 ddq_d) each network input equals on the reference; None: zero there."""

Sampler = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]
"""times (k,) -> (q_d, dq_d, ddq_d), each (k, joints)."""


def grid_centers(layout: GridLayout) -> np.ndarray:
    """(inputs, nodes); the first input varies slowest (C order of the grid)."""
    axes = [np.linspace(lo, hi, c) for (lo, hi), c in zip(layout.ranges, layout.counts())]
    mesh = np.meshgrid(*axes, indexing="ij")
    return np.ascontiguousarray(np.vstack([m.reshape(-1) for m in mesh]))


def random_centers(layout: RandomLayout) -> np.ndarray:
    rng = np.random.default_rng(layout.seed)
    lo = np.array([r[0] for r in layout.ranges])[:, None]
    hi = np.array([r[1] for r in layout.ranges])[:, None]
    return np.ascontiguousarray(lo + (hi - lo) * rng.random((len(layout.ranges), layout.nodes)))


def orbit_times(layout: OrbitLayout, period: float | None, duration: float) -> np.ndarray:
    if layout.span == "period":
        if period is None:
            raise ValueError("kind orbit with span: period needs a periodic reference with one period on every "
                             "joint; use span: duration")
        span = period
    else:
        span = duration
    return np.arange(layout.nodes) * (span / layout.nodes)


def orbit_centers(layout: OrbitLayout, inputs: list[str], sample: Sampler, period: float | None,
                  duration: float) -> np.ndarray:
    """The inputs on the reference at the layout's times, (inputs, nodes). One matrix serves every joint's network,
    so the joints' orbits must coincide (the article's sin t on every joint)."""
    times = orbit_times(layout, period, duration)
    ref = sample(times)
    rows = []
    for name in inputs:
        k = ON_REFERENCE[name]
        rows.append(np.zeros_like(ref[0]) if k is None else ref[k])
    per_joint = np.stack(rows)  # (inputs, nodes, joints)
    if not np.array_equal(per_joint, np.broadcast_to(per_joint[:, :, :1], per_joint.shape)):
        raise ValueError("kind orbit: the joints' references differ, but one centre matrix serves every joint's "
                         "network; give the centres explicitly or as a grid")
    return np.ascontiguousarray(per_joint[:, :, 0])


def nearest_spacing(centers: np.ndarray) -> float:
    """Mean distance from each node to its nearest neighbour; NaN for fewer than two distinct nodes."""
    if centers.shape[1] < 2:
        return float("nan")
    d2 = ((centers[:, :, None] - centers[:, None, :]) ** 2).sum(0)
    np.fill_diagonal(d2, np.inf)
    return float(np.sqrt(d2.min(1)).mean())


def width_value(width: float | SpacingWidth, centers: np.ndarray) -> float:
    if not isinstance(width, SpacingWidth):
        return float(width)
    spacing = nearest_spacing(centers)
    if not spacing > 0:  # NaN (one node) or 0 (coinciding nodes)
        raise ValueError("rule spacing needs at least two nodes, not all at one point; give the width as a number")
    return width.factor * spacing


def activations_along(centers: np.ndarray, width: float, inputs: list[str], sample: Sampler,
                      times: np.ndarray) -> np.ndarray:
    """h_j at the reference for each time and joint, (times, joints, nodes): what the network sees on the task."""
    ref = sample(times)
    x = np.stack([np.zeros_like(ref[0]) if ON_REFERENCE[n] is None else ref[ON_REFERENCE[n]]  # type: ignore[index]
                  for n in inputs])
    d2 = ((x[:, :, :, None] - centers[:, None, None, :]) ** 2).sum(0)
    return np.exp(-d2 / (2.0 * width * width))


# --- resolution in a scenario -----------------------------------------------------------------------------------


def iter_networks(model: Any) -> Iterator[Any]:
    """Every network spec (an object with ``resolve_orbit``) inside a pydantic model, depth first."""
    if not isinstance(model, BaseModel):
        return
    if hasattr(model, "resolve_orbit"):
        yield model
        return
    for name in type(model).model_fields:
        value = getattr(model, name)
        if isinstance(value, BaseModel):
            yield from iter_networks(value)
        elif isinstance(value, (list, tuple)):
            for item in value:
                yield from iter_networks(item)


def _width(trajectory: Any) -> int:
    """How many joints the trajectory itself describes: the longest per-joint list among its fields (1 when every
    field is one number for all joints). The networks are placed while the scenario is validated, before its
    vectors are fitted to the arm, so the arm's joint count is not known here; a list of the wrong length is
    reported by that fit, not here."""
    own = getattr(trajectory, "n_joints", None)  # kinds whose data fixes the joint count (waypoints, file)
    if isinstance(own, int):
        return own
    lengths = [len(v) for v in (getattr(trajectory, f) for f in type(trajectory).model_fields) if isinstance(v, list)]
    return max(lengths, default=1)


def reference_of(trajectory: Any, duration: float) -> tuple[Sampler, float | None, float]:
    """A scenario's reference as (sampler, period or None, duration), for placing and describing networks."""
    from tvblf_cli.tasks import reference

    n = _width(trajectory)

    def sample(times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        q, dq, ddq, _ = reference.sample(trajectory, times, n)
        return q, dq, ddq

    return sample, reference.period(trajectory, n), float(duration)


def resolve_networks(controller: Any, trajectory: Any, duration: float) -> None:
    """Place the orbit layouts of the controller's networks on the scenario's reference (grid, random and explicit
    centres are placed when the network is validated). Raises ValueError naming the field."""
    sample, period, duration = reference_of(trajectory, duration)
    for net in iter_networks(controller):
        net.resolve_orbit(sample, period, duration)


def generated(net: Any) -> bool:
    """True when the network's centres or width come from a layout or a rule rather than numbers written out."""
    return not isinstance(net.centers, list) or isinstance(net.width, SpacingWidth)


def describe(net: Any, sample: Sampler | None = None, period: float | None = None,
             duration: float | None = None) -> list[str]:
    """Lines for ``tvblf validate``: the resolved centres and width of one network, and what it sees along the
    reference (largest activation, sum of squared activations; docs/paper.md explains why these decide whether the
    network can learn)."""
    X, b = net.centers_matrix(), net.width_value()
    head = f"controller.rbf resolved: {X.shape[1]} nodes on inputs [{', '.join(net.inputs)}], width {b:.6g}"
    if isinstance(net.width, SpacingWidth):
        head += f" ({net.width.factor:g} x the mean nearest-neighbour distance {nearest_spacing(X):.6g})"
    lines = [head, "centers:"]
    lines += ["  - [" + ", ".join(f"{v:.6g}" for v in row) + "]" for row in X]
    if sample is not None and duration is not None:
        span = period if period is not None else duration
        times = np.linspace(0.0, span, 400, endpoint=False)
        h = activations_along(X, b, list(net.inputs), sample, times)
        hs = (h ** 2).sum(-1)
        lines.append(f"along the reference ({'one period' if period is not None else 'the whole run'}): largest "
                     f"activation {h.max():.3g}; sum of squared activations {hs.mean():.3g} on average, "
                     f"{hs.max():.3g} at most")
    return lines


def validate_notes(scenario: Any) -> list[str]:
    """``describe`` for every network of the scenario whose centres or width were generated."""
    sample, period, duration = reference_of(scenario.trajectory, scenario.duration)
    lines: list[str] = []
    for net in iter_networks(scenario.controller):
        if generated(net):
            lines += describe(net, sample, period, duration)
    return lines
