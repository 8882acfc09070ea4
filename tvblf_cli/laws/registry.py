"""Which laws exist: tvblf's built-in laws (one module per law in ``laws/builtin/``) and the laws installed packages
register under the ``tvblf.controllers`` entry-point group, plus ``kind: plugin`` for a law file beside a scenario.

The registry knows nothing of the scenario schema; the schema asks it for the config models of every kind
(:func:`config_models`) and assembles its discriminated union from them.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any, Literal, Optional

from pydantic import ConfigDict, Field, create_model

from tvblf_cli.laws import source as source_
from tvblf_cli.laws.source import LawError, LawSource
from tvblf_cli.scenario.types import StrictModel

PLUGIN_KIND = "plugin"


class PluginConfig(StrictModel):
    """A law file of your own (docs/laws.md): ``control`` and optional hooks in one .py file."""

    kind: Literal["plugin"] = "plugin"
    path: str = Field(description="The law file (.py), relative to the scenario file that names it, or absolute")
    params: dict[str, Any] = Field(default_factory=dict,
                                   description="The law's parameters, checked against its PARAMS; lists arrive as "
                                   "float arrays")
    compiled: Optional[bool] = Field(
        default=None, description="true: compile control with numba (runs inside the loop); false: run it as "
        "Python; null: compiled when control is a numba function (@numba.njit)")


class _OpenConfig(StrictModel):
    """A registered law whose PARAMS is a dict: any keys here, checked by the door against PARAMS."""

    model_config = ConfigDict(extra="allow", frozen=True, strict=True, allow_inf_nan=False)


@lru_cache(maxsize=1)
def _entry_points() -> dict[str, Any]:
    try:
        eps = source_.entry_points()
    except Exception:  # noqa: BLE001 (a broken installed distribution must not stop tvblf)
        return {}
    builtin = set(source_.builtin_names())
    return {name: ep for name, ep in eps.items() if name not in builtin and name != PLUGIN_KIND}


def kinds() -> list[str]:
    """Every registered kind: built-in first, then installed entry points (``plugin`` is not listed)."""
    return [*source_.builtin_names(), *sorted(_entry_points())]


@lru_cache(maxsize=None)
def load(kind: str) -> LawSource:
    if kind in source_.builtin_names():
        return source_.load_builtin(kind)
    eps = _entry_points()
    if kind in eps:
        return source_.load_entry_point(kind, eps[kind])
    raise LawError(f"controller.kind: unknown law '{kind}'; known: {', '.join(kinds())}, or plugin")


def summary(kind: str) -> str:
    """The first line of the law module's docstring."""
    doc = (load(kind).module.__doc__ or "").strip()
    return doc.splitlines()[0] if doc else ""


@lru_cache(maxsize=None)
def config_model(kind: str) -> type[StrictModel]:
    """The scenario config of a registered kind: its PARAMS model with ``kind`` fixed, flat keys."""
    law = load(kind)
    params = getattr(law.module, "PARAMS", None)
    if isinstance(params, type) and hasattr(params, "model_fields"):
        if "kind" in params.model_fields:
            return params  # type: ignore[return-value]
        return create_model(f"{kind}_config", __base__=params,  # type: ignore[call-overload]
                            kind=(Literal[kind], kind))  # type: ignore[valid-type, arg-type]
    # A dict PARAMS (or none): the schema takes any keys; the door checks them against PARAMS when the run is built.
    return create_model(f"{kind}_config", __base__=_OpenConfig,  # type: ignore[call-overload]
                        kind=(Literal[kind], kind))  # type: ignore[valid-type, arg-type]


def config_models() -> tuple[type[StrictModel], ...]:
    return (*(config_model(kind) for kind in kinds()), PluginConfig)
