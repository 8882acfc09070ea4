"""What every disturbance entry has: a kind and a window [start, end) in seconds of simulated time; shared field
types."""

from __future__ import annotations

import math
from typing import Annotated, Optional

from pydantic import AfterValidator, Field, model_validator

from tvblf_cli.scenario.types import StrictModel


BODY_NAMES = ("link1", "link2", "link3", "link4", "link5", "link6", "link7")
"""The iiwa14's moving bodies (kept for older callers; a body is now any body of the scenario's arm)."""


BodyName = Annotated[str, Field(min_length=1, max_length=200)]
"""A body of the arm (checked against the arm file when the scenario is loaded: tvblf_cli.scenario.arm_fit)."""


def _vec3(value: list[float]) -> list[float]:
    if len(value) != 3:
        raise ValueError(f"must be a list of 3 numbers (x, y, z), got {len(value)} numbers")
    if not all(math.isfinite(v) for v in value):
        raise ValueError("must be finite numbers")
    return value


def _nonneg3(value: list[float]) -> list[float]:
    _vec3(value)
    if any(v < 0 for v in value):
        raise ValueError("every value must be >= 0")
    return value


Vec3 = Annotated[list[float], AfterValidator(_vec3)]


NonNegVec3 = Annotated[list[float], AfterValidator(_nonneg3)]


class _Window(StrictModel):
    kind: str = Field(description="The disturbance kind (each subclass narrows it to its literal)")
    start: float = Field(default=0.0, ge=0, description="Start of the active window (s)")
    end: Optional[float] = Field(default=None, description="End of the active window (s, exclusive); null = to the "
                                 "end of the run")

    @model_validator(mode="after")
    def _window(self) -> "_Window":
        if not math.isfinite(self.start):
            raise ValueError("start must be finite")
        if self.end is not None and not (self.end > self.start):
            raise ValueError(f"end ({self.end:g} s) must be greater than start ({self.start:g} s)")
        return self
