"""Disturbances: a scenario's ``disturbances`` list. The kinds are being added (issue 4); until then the list must
be empty, and saying so is a validation error rather than a silent no-op."""

from __future__ import annotations

from typing import Any

from pydantic import AfterValidator
from typing_extensions import Annotated


def _none_yet(value: Any) -> Any:
    raise ValueError("no disturbance kinds are available in this version; the list must be empty")


DisturbanceSpec = Annotated[dict, AfterValidator(_none_yet)]
