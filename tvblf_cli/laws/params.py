"""A law's parameters: checked against the law's PARAMS (a pydantic model, or a dict of typed defaults), then turned
into the values ``control`` receives (a named tuple: lists become float arrays, numbers floats; in plain Python it
reads by key too, ``params["k1"]``, while a compiled law must write ``params.k1``).

``PARAMS`` as a dict: each value is either a default (``4.7``, ``[1, 2]``, ``"fast"``, ``True``) or a type meaning
"required" (``float``, ``int``, ``list``, ``str``, ``bool``); :func:`per_joint` marks a per-joint value (one number
for every joint, or a list of one number per joint). Without PARAMS any keys are accepted.
"""

from __future__ import annotations

import difflib
from collections import namedtuple
from functools import lru_cache
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from tvblf_cli.laws.source import LawError


@dataclass(frozen=True)
class per_joint:  # noqa: N801 (reads as a marker in a PARAMS dict)
    """A per-joint parameter: ``per_joint(4.7)`` (default for every joint), ``per_joint()`` (required)."""

    default: Any = None
    positive: bool = False

    @property
    def required(self) -> bool:
        return self.default is None


_TYPES = (float, int, list, str, bool)
_NAMES = {float: "a number", int: "a whole number", list: "a list of numbers", str: "a string", bool: "true or false"}


def _did_you_mean(key: str, allowed: list[str]) -> str:
    close = difflib.get_close_matches(key, allowed, n=1)
    return f"did you mean '{close[0]}'? " if close else ""


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _kind_of(spec: Any) -> type:
    if isinstance(spec, per_joint):
        return per_joint
    if isinstance(spec, type):
        return spec
    if isinstance(spec, bool):
        return bool
    if _is_number(spec):
        return float if isinstance(spec, float) else int
    return type(spec)


def _check_value(key: str, value: Any, spec: Any, n: int, where: str, arm_label: str) -> Any:
    kind = _kind_of(spec)
    if kind is per_joint:
        values = [value] if _is_number(value) else value
        if not isinstance(values, list) or not all(_is_number(v) for v in values):
            raise LawError(f"{where}.{key}: must be one number or a list of {n} numbers (one per joint)")
        if len(values) not in (1, n) or (len(values) == 1 and not _is_number(value)):
            raise LawError(f"{where}.{key} has {len(values)} values; {arm_label} has {n} joints")
        if not all(np.isfinite(v) for v in values):
            raise LawError(f"{where}.{key}: every value must be finite")
        if spec.positive and not all(v > 0 for v in values):
            raise LawError(f"{where}.{key}: every value must be > 0")
        return value
    if kind is float or kind is int:
        if not _is_number(value) or (kind is int and not isinstance(value, int)):
            raise LawError(f"{where}.{key}: must be {_NAMES[kind]}, got {value!r}")
        return value
    if kind is list:
        if not isinstance(value, list):
            raise LawError(f"{where}.{key}: must be {_NAMES[list]}, got {value!r}")
        return value
    if kind in (str, bool):
        if not isinstance(value, kind):
            raise LawError(f"{where}.{key}: must be {_NAMES[kind]}, got {value!r}")
        return value
    return value


def validate(schema: Any, given: Mapping[str, Any] | None, n: int, where: str, arm_label: str) -> dict[str, Any]:
    """The law's parameters with defaults filled in, checked against ``schema`` (the law's PARAMS)."""
    given = dict(given or {})
    if schema is None:
        return given
    if isinstance(schema, dict):
        allowed = list(schema)
        for key in given:
            if key not in schema:
                raise LawError(f"{where}.{key}: unknown parameter; {_did_you_mean(key, allowed)}"
                               f"allowed: {', '.join(allowed)}")
        out: dict[str, Any] = {}
        for key, spec in schema.items():
            if key in given:
                out[key] = _check_value(key, given[key], spec, n, where, arm_label)
            elif isinstance(spec, type) or (isinstance(spec, per_joint) and spec.required):
                raise LawError(f"{where}.{key}: required parameter is missing")
            else:
                out[key] = spec.default if isinstance(spec, per_joint) else spec
        return out
    return _validate_pydantic(schema, given, where)


def _validate_pydantic(model: Any, given: dict[str, Any], where: str) -> dict[str, Any]:
    from pydantic import ValidationError

    try:
        value = model.model_validate(given)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = ".".join(str(p) for p in err["loc"])
        if err["type"] == "extra_forbidden":
            allowed = list(model.model_fields)
            raise LawError(f"{where}.{loc}: unknown parameter; {_did_you_mean(str(err['loc'][-1]), allowed)}"
                           f"allowed: {', '.join(allowed)}") from None
        raise LawError(f"{where}.{loc}: {err['msg']}") from None
    return value.model_dump()


def to_value(value: Any, n: int, spec: Any = None) -> Any:
    """What ``control`` receives for one parameter: float arrays for lists, floats for numbers."""
    if isinstance(value, np.ndarray):
        return np.ascontiguousarray(value)
    if isinstance(spec, per_joint):
        arr = np.asarray(value, dtype=np.float64)
        return np.full(n, float(arr)) if arr.ndim == 0 else np.ascontiguousarray(arr)
    if isinstance(value, bool) or isinstance(value, str):
        return value
    if isinstance(value, int) and (spec is int or isinstance(spec, int) and not isinstance(spec, bool)):
        return int(value)
    if _is_number(value):
        return float(value)
    if isinstance(value, (list, tuple)):
        try:
            return np.ascontiguousarray(np.asarray(value, dtype=np.float64))
        except (TypeError, ValueError):
            raise LawError(f"parameter list {value!r} is not numeric") from None
    return value


class _ByName(tuple):  # type: ignore[type-arg]
    """Mapping-style reading of a named tuple's fields: ``params["k1"]`` and ``params.get("k1")`` as well as
    ``params.k1`` (a YAML mapping's natural reading). Integer indexing and iteration stay those of a tuple."""

    __slots__ = ()
    _fields: tuple[str, ...]

    def __getitem__(self, key: Any) -> Any:
        if isinstance(key, str):
            if key in self._fields:
                return getattr(self, key)
            raise KeyError(f"{key!r} (there is: {', '.join(self._fields) or 'nothing'})")
        return super().__getitem__(key)

    def __contains__(self, key: object) -> bool:
        return key in self._fields if isinstance(key, str) else super().__contains__(key)

    def keys(self) -> tuple[str, ...]:
        return self._fields

    def items(self) -> list[tuple[str, Any]]:
        return [(k, getattr(self, k)) for k in self._fields]

    def get(self, key: str, default: Any = None) -> Any:
        return getattr(self, key) if key in self._fields else default


class ReadableDict(dict):  # type: ignore[type-arg]
    """A dict whose keys also read as attributes: what ``describe(params)`` receives for a law file, so that the
    same ``params.k1`` / ``params["k1"]`` spelling works in ``describe`` as in a plain-Python ``control``."""

    def __getattr__(self, key: str) -> Any:
        try:
            return self[key]
        except KeyError:
            raise AttributeError(f"{key!r} (there is: {', '.join(self) or 'nothing'})") from None


def valid_name(key: Any) -> bool:
    """Whether ``key`` can name a parameter, state array or signal: it becomes a field of a named tuple (and a
    log dataset), so a Python identifier, and not starting with '_' (named tuples refuse those)."""
    return isinstance(key, str) and key.isidentifier() and not key.startswith("_")


def as_tuple(name: str, values: Mapping[str, Any]) -> Any:
    """A named tuple of ``values`` (field order as given), also readable by key (``params["k1"]``, ``.get``,
    ``.keys()``); an empty mapping gives an empty named tuple."""
    for key in values:
        if not valid_name(key):
            raise LawError(f"'{key}' cannot be a parameter, state or signal name: use a Python identifier "
                           "not starting with '_'")
    return _tuple_class(name, tuple(values))(*values.values())


@lru_cache(maxsize=256)
def _tuple_class(name: str, fields: tuple[str, ...]) -> Any:
    """One class per name and field list: ``namedtuple`` builds its class with ``eval``, ~0.15 ms, and every run
    binds three of them (params, state, signals), which a 1000-step run paid as ~0.5 us per step."""
    base = namedtuple(name, list(fields))  # type: ignore[misc]
    return type(name, (_ByName, base), {"__slots__": ()})
