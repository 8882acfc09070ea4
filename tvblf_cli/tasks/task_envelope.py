"""``envelope.task``: a region in task space around the desired flange path, checked and reported as a margin.

The joint envelope (tasks/envelope.py) is what a constrained law keeps q inside; this one is a promise about the
flange, judged from the log whatever the law constrains: a ``tube`` of radius r(t) around the desired flange
position p_d(t) (r constant, or shrinking as a funnel: r(t) = (initial - final) exp(-rate t) + final), or a
``box`` of half-widths (hx, hy, hz) along the world axes centred on p_d(t). The margin (m) is the distance left
to the region's surface: r(t) - |p - p_d| for the tube, min_i (h_i - |p_i - p_d,i|) for the box; negative
outside. The log keeps it as ``task/margin`` (sim/task_log.py), ``tvblf compare`` reports ``min_task_margin``
and ``task_violation_time``, and a claim can be judged on them (analysis/claims.py).
"""

from __future__ import annotations

from typing import Annotated, Literal, Union

import numpy as np
from pydantic import Field

from tvblf_cli.scenario.types import StrictModel


class FunnelRadius(StrictModel):
    initial: float = Field(gt=0, description="Radius at t = 0 (m)")
    final: float = Field(gt=0, description="Radius as t -> infinity (m)")
    rate: float = Field(ge=0, description="Exponential rate (1/s)")


class TubeEnvelope(StrictModel):
    """A tube of radius r(t) around the desired flange path."""

    kind: Literal["tube"] = "tube"
    radius: Union[Annotated[float, Field(gt=0)], FunnelRadius] = Field(
        description="Radius (m): a number, or {initial, final, rate} shrinking exponentially")


class BoxEnvelope(StrictModel):
    """A box of half-widths along the world axes, centred on the desired flange position."""

    kind: Literal["box"] = "box"
    half: Annotated[list[Annotated[float, Field(gt=0)]], Field(min_length=3, max_length=3)] = Field(
        description="Half-widths (m) along the world x, y, z axes")


TaskEnvelope = Annotated[Union[TubeEnvelope, BoxEnvelope], Field(discriminator="kind")]


def radius(spec: TubeEnvelope, t: np.ndarray) -> np.ndarray:
    r = spec.radius
    if isinstance(r, FunnelRadius):
        return (r.initial - r.final) * np.exp(-r.rate * np.asarray(t, dtype=np.float64)) + r.final
    return np.full(np.shape(t), float(r))


def margin(spec: TubeEnvelope | BoxEnvelope, t: np.ndarray, pos: np.ndarray, pos_d: np.ndarray) -> np.ndarray:
    """Distance (m) of the flange inside the region at each row (< 0: outside)."""
    if isinstance(spec, TubeEnvelope):
        return radius(spec, t) - np.linalg.norm(pos - pos_d, axis=1)
    return np.min(np.asarray(spec.half)[None, :] - np.abs(pos - pos_d), axis=1)
