"""Validation errors in the user's words: one line naming the file, the field path as written in the YAML (not
pydantic's internal path), what was given and what is allowed."""

from __future__ import annotations

import difflib
import re
import types
from dataclasses import dataclass
from typing import Annotated, Any, Mapping, Union, get_args, get_origin

from pydantic import BaseModel, ValidationError

from tvblf_cli.scenario.schema import Scenario


def _loc_text(loc: tuple[Any, ...]) -> str:
    """A key path as written in YAML; keys that are not plain words are quoted."""
    if not loc:
        return "(top level)"
    return ".".join(p if isinstance(p, str) and _PLAIN_KEY.match(p) else str(p) if isinstance(p, int) else repr(p)
                    for p in loc)


_PLAIN_KEY = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_-]*$")


def _leaves(annotation: Any) -> list[Any]:
    """The members of a (possibly nested, possibly Annotated) union, flattened; [annotation] for anything else."""
    out: list[Any] = []
    stack = [annotation]
    while stack:
        a = stack.pop(0)
        origin = get_origin(a)
        if origin is Annotated:
            stack.insert(0, get_args(a)[0])
        elif origin is Union or origin is types.UnionType:
            stack[0:0] = list(get_args(a))
        else:
            out.append(a)
    return out


def _is_model(a: Any) -> bool:
    return isinstance(a, type) and issubclass(a, BaseModel)


def _kind_of(model: Any) -> Any:
    field = model.model_fields.get("kind") if _is_model(model) else None
    return field.default if field is not None else None


_LABEL = re.compile(r"^(function-[a-z]+\[|literal\[|list\[|dict\[|union\[|tagged-union\[|constrained-[a-z]+$|float$|int$|"
                    r"str$|bool$|none$)")


@dataclass(frozen=True)
class _Place:
    """Where a pydantic error is, as the user wrote it."""

    loc: tuple[Any, ...]
    parent: Any
    """The model owning the last key of ``loc`` (for 'did you mean'), or None."""
    annotation: Any
    """The declared type at ``loc`` (None when unknown)."""


def _user_place(model: Any, raw_loc: tuple[Any, ...]) -> _Place:
    """Walk a pydantic error location along the schema, dropping the union members pydantic names in it.

    pydantic puts the union member it tried into the location: a discriminator tag (``tvblf_nn``) or a type label
    (``float``, ``list[float]``, ``function-after[...]``). Users never wrote those, so they are left out; the model
    reached is kept to list the keys allowed there.
    """
    current: Any = model
    out: list[Any] = []
    parent: Any = None
    at_loc: Any = model
    for part in raw_loc:
        # Optional[X] is not a union to pydantic (no label in the location): drop None before deciding.
        members = [m for m in _leaves(current) if m is not type(None)] if current is not None else []
        if len(members) > 1:
            chosen = None
            for m in members:
                if (_is_model(m) and (_kind_of(m) == part or m.__name__ == part)) or (
                        isinstance(part, str) and part.startswith("list[") and get_origin(m) is list) or (
                        part in ("float", "int", "str", "bool") and m is {"float": float, "int": int, "str": str,
                                                                         "bool": bool}[part]):
                    chosen = m
                    break
            if chosen is not None:
                current = chosen
                continue
            if isinstance(part, str) and (_LABEL.match(part) or any(_kind_of(m) is not None for m in members)):
                continue  # a label of a member we cannot tell apart: stay on the union
        elif members:
            current = members[0]
        if _is_model(current):
            if part not in current.model_fields and _kind_of(current) == part:
                continue  # the tag of a one-member discriminated union
            parent = current
            out.append(part)
            field = current.model_fields.get(part) if isinstance(part, str) else None
            current = field.annotation if field is not None else None
        else:
            if current is None and isinstance(part, str) and _LABEL.match(part):
                continue
            out.append(part)
            parent = None
            args = get_args(current) if current is not None else ()
            origin = get_origin(current)
            current = args[0] if origin is list and args else args[1] if origin is dict and len(args) == 2 else None
        at_loc = current
    return _Place(tuple(out), parent, at_loc if out else model)


_NOUNS = {
    "float_type": "a number", "float_parsing": "a number", "finite_number": "a finite number",
    "int_type": "an integer", "int_parsing": "an integer", "int_from_float": "an integer",
    "string_type": "a string", "bool_type": "true or false", "bool_parsing": "true or false",
    "list_type": "a list", "dict_type": "a mapping", "model_type": "a mapping",
    "model_attributes_type": "a mapping",
}


MAX_ERRORS_EXAMINED = 200


_RANK = {"extra_forbidden": 0, "value_error": 1, "assertion_error": 1, "missing": 3}


def _rank(err: Mapping[str, Any]) -> float:
    """Sort key of an error. A scalar or list member of a union failing on a mapping the user wrote (a layout, a
    rule) says less than the mapping member's own errors, a missing key included, so it comes after them."""
    if err["type"] in _NOUNS and err["type"] not in ("dict_type", "model_type", "model_attributes_type") \
            and isinstance(err.get("input"), dict):
        return 3.5
    return _RANK.get(err["type"], 2)


def _noun(err: Mapping[str, Any]) -> str | None:
    if err["type"] == "literal_error":
        return str(err.get("ctx", {}).get("expected", "")) or None
    return _NOUNS.get(err["type"])


def _got(err: Mapping[str, Any], msg: str) -> str:
    if "input" not in err or "got " in msg or isinstance(err["input"], dict):
        return ""
    shown = repr(err["input"])
    if isinstance(err["input"], str) and _float_like(err["input"]):
        return f" (got the string {shown}: quoted in YAML?)"
    return f" (got {shown})" if len(shown) <= 60 else ""


def _float_like(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def describe_validation_error(exc: ValidationError, model: Any = None) -> tuple[tuple[Any, ...], str]:
    """The most useful error of a ValidationError as (location as the user wrote it, one-line message).

    Unknown keys come first (a typo usually also makes a required key 'missing'), then the schema's own checks,
    then type errors; the errors pydantic reports for each member of a union at one place become one "expected
    X or Y" message.
    """
    model = Scenario if model is None else model
    errs = exc.errors(include_url=False)
    total = len(errs)
    errs = errs[:MAX_ERRORS_EXAMINED]
    places = [_user_place(model, tuple(e["loc"])) for e in errs]
    order = sorted(range(len(errs)), key=lambda i: (_rank(errs[i]), -len(places[i].loc), i))
    best = order[0]
    err, place = errs[best], places[best]
    loc = place.loc
    msg = str(err["msg"])
    for prefix in ("Value error, ", "Assertion failed, "):
        if msg.startswith(prefix):
            msg = msg[len(prefix):]
    etype = err["type"]
    if etype == "extra_forbidden":
        msg = "unknown key"
        if _is_model(place.parent):
            allowed = list(place.parent.model_fields)
            close = difflib.get_close_matches(str(loc[-1]), allowed, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            msg += f"{hint} (allowed: {', '.join(allowed)})"
    elif etype == "missing":
        msg = "required field is missing"
    elif etype in ("union_tag_invalid", "union_tag_not_found"):
        ctx = err.get("ctx", {})
        kinds = [str(_kind_of(m)) for m in _leaves(place.annotation) if _kind_of(m) is not None]
        key = str(ctx.get("discriminator", "kind")).strip("'")
        loc = (*loc, key)
        if etype == "union_tag_not_found":
            msg = f"required field is missing (allowed: {', '.join(kinds)})"
        else:
            tag = str(ctx.get("tag", ""))
            close = difflib.get_close_matches(tag, kinds, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            msg = f"unknown {key} {tag!r}{hint} (allowed: {', '.join(kinds)})"
    else:
        siblings = [errs[i] for i in range(len(errs)) if places[i].loc == loc]
        nouns = [_noun(e) for e in siblings]
        if len(siblings) > 1 and all(nouns):
            leaves = _leaves(place.annotation) if place.annotation is not None else []
            if float in leaves and any(get_origin(a) is list for a in leaves):
                nouns = [x for x in nouns if x not in ("a number", "a list")]
                nouns.append("one number or a list of numbers (one per joint)")
            msg = "expected " + " or ".join(dict.fromkeys(x for x in nouns if x))
        elif etype in ("model_type", "dict_type", "model_attributes_type"):
            msg = "expected a mapping (key: value pairs)"
        msg += _got(err, msg)
    others = {places[i].loc for i in range(len(errs))}
    others = {o for o in others if o[: len(place.loc)] != place.loc and place.loc[: len(o)] != o}
    if total > len(errs):
        msg += f" [and more errors: {total} reported]"
    elif others:
        msg += f" [and {len(others)} more error{'s' if len(others) > 1 else ''}]"
    return loc, msg


def format_validation_error(exc: ValidationError, where: str, data: Any = None, model: Any = None,
                            overrides: tuple[str, ...] | list[str] = ()) -> str:
    """One line: ``where: field.path: what is wrong and what is allowed``; names the override that set the field.

    ``model`` is the validated model class (default :class:`Scenario`); ``data`` is accepted for compatibility.
    """
    return _compose(where, *describe_validation_error(exc, model), overrides)


def _compose(where: str, loc: tuple[Any, ...], msg: str, overrides: tuple[str, ...] | list[str] = ()) -> str:
    text = f"{where}: {_loc_text(loc)}: {msg}"
    for item in overrides:
        parts = tuple(item.partition("=")[0].strip().split("."))
        user = tuple(str(p) for p in loc)
        if user and (user[: len(parts)] == parts or parts[: len(user)] == user):
            text += f" (set by override {item!r})"
            break
    return text


def _defines(mapping: Any, loc: tuple[Any, ...]) -> bool:
    node = mapping
    for part in loc:
        if isinstance(node, dict) and part in node:
            node = node[part]
        elif isinstance(node, list) and isinstance(part, int) and -len(node) <= part < len(node):
            node = node[part]
        else:
            return False
    return True
