"""Reading scenario files: size limits, a safe YAML loader with duplicate-key, alias and depth checks, ``extends``
(presets merged underneath), ``key.path=value`` overrides, then validation against the schema."""

from __future__ import annotations

import copy
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from tvblf_cli.errors import ScenarioError
from tvblf_cli.robots.arm import Arm
from tvblf_cli.scenario.arm_fit import fit_arm
from tvblf_cli.scenario.schema import Scenario, dump_yaml
from tvblf_cli.scenario.wording import _compose, _defines, describe_validation_error


MAX_FILE_BYTES = 1_000_000
"""Scenario files are small; anything larger is refused before parsing."""


MAX_EXTENDS_DEPTH = 16


@dataclass(frozen=True)
class LoadedScenario:
    """A validated scenario with where it came from."""

    scenario: Scenario
    path: Path
    source_text: str
    overrides: tuple[str, ...]
    extends_chain: tuple[str, ...]
    arm: Arm | None = None
    """The arm ``robot.model`` names, read and checked against the scenario (robots.arm.Arm)."""

    def resolved_yaml(self) -> str:
        """The scenario with every default made explicit: running this text again reproduces the run."""
        return dump_yaml(self.scenario)


def _read_text(path: Path) -> str:
    try:
        if not path.exists():
            raise ScenarioError(f"{path}: no such file")
        if path.is_dir():
            raise ScenarioError(f"{path}: is a directory, expected a scenario YAML file")
        if not path.is_file():  # /dev/zero, a FIFO, a terminal: reading could block or never end
            raise ScenarioError(f"{path}: not a regular file, expected a scenario YAML file")
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise ScenarioError(f"{path}: file is {size} bytes; scenario files are limited to {MAX_FILE_BYTES} bytes")
        with open(path, "rb") as fh:
            raw = fh.read(MAX_FILE_BYTES + 1)  # the file may have grown since stat
        if len(raw) > MAX_FILE_BYTES:
            raise ScenarioError(f"{path}: scenario files are limited to {MAX_FILE_BYTES} bytes")
    except (OSError, ValueError) as exc:  # unreadable, a name too long, an embedded NUL ...
        raise ScenarioError(f"{path}: cannot read ({getattr(exc, 'strerror', None) or exc})") from None
    if b"\x00" in raw:
        raise ScenarioError(f"{path}: binary file (contains NUL bytes), expected a YAML text file")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"{path}: not UTF-8 text (byte {exc.start}): expected a YAML file") from None


MAX_YAML_NODES = 1_000_000
"""Nodes of a YAML document counted with every alias expanded. A scenario has a few hundred and a file within
MAX_FILE_BYTES cannot hold more than about 350 000 without aliases; aliases that expand into millions or billions
("billion laughs") are refused before anything walks the expanded tree."""


MAX_YAML_DEPTH = 32
"""Nesting depth of a YAML document (a scenario needs about 6)."""


_BaseSafeLoader: Any = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _SafeLoader(_BaseSafeLoader):  # type: ignore[misc, valid-type]
    """PyYAML's safe loader (no tag constructs an object), reading exponent floats the YAML 1.2 way.

    YAML 1.1, which PyYAML implements, reads ``1e-3`` and ``1.0e12`` as strings (it wants a dot and a signed
    exponent); a gain written like that would be refused as "not a number". YAML 1.2 and every other tool read
    them as numbers, and so does this loader.
    """


_SafeLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."),
)


def _mark_text(mark: Any) -> str:
    return f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""


def _children(node: Any) -> list[Any]:
    if isinstance(node, yaml.MappingNode):
        return [c for pair in node.value for c in pair]
    if isinstance(node, yaml.SequenceNode):
        return node.value
    return []


def _check_duplicates(node: Any, where: str) -> None:
    seen: dict[str, Any] = {}
    for k, _ in node.value:
        if isinstance(k, yaml.ScalarNode) and k.tag != "tag:yaml.org,2002:merge":
            if k.value in seen:
                raise ScenarioError(
                    f"{where}: {_mark_text(k.start_mark)}duplicate key {k.value!r} (first at line "
                    f"{seen[k.value].start_mark.line + 1}); each key may appear once in a mapping"
                )
            seen[k.value] = k


def _check_document(root: Any, where: str) -> None:
    """Refuse documents whose alias expansion is huge, recursive or deeply nested, and duplicate keys.

    Without aliases every node is reached once and the tree is checked in one pass. With aliases (a node reached
    twice) the composed graph is walked again computing, once per distinct node, the size and height it would have
    with every alias expanded, so a "billion laughs" document costs as much as its text.
    """
    visited: set[int] = set()
    stack: list[tuple[Any, int]] = [(root, 1)]
    while stack:
        node, depth = stack.pop()
        if id(node) in visited:
            return _check_expanded(root, where)
        visited.add(id(node))
        if depth > MAX_YAML_DEPTH:
            raise ScenarioError(f"{where}: {_mark_text(node.start_mark)}nested more than {MAX_YAML_DEPTH} levels deep")
        if isinstance(node, yaml.MappingNode):
            _check_duplicates(node, where)
        stack.extend((c, depth + 1) for c in _children(node))
    return None


def _check_expanded(root: Any, where: str) -> None:
    size: dict[int, int] = {}
    height: dict[int, int] = {}
    entered: set[int] = set()
    stack: list[tuple[Any, bool]] = [(root, False)]
    while stack:
        node, leaving = stack.pop()
        key = id(node)
        children = _children(node)
        if leaving:
            entered.discard(key)
            size[key] = 1 + sum(size[id(c)] for c in children)
            height[key] = 1 + max((height[id(c)] for c in children), default=0)
            if size[key] > MAX_YAML_NODES:
                raise ScenarioError(
                    f"{where}: {_mark_text(node.start_mark)}document expands to more than {MAX_YAML_NODES} values "
                    "with its aliases (*name) expanded; scenario files are small"
                )
            if height[key] > MAX_YAML_DEPTH:
                raise ScenarioError(
                    f"{where}: {_mark_text(node.start_mark)}nested more than {MAX_YAML_DEPTH} levels deep"
                )
            continue
        if key in size:
            continue
        if key in entered:
            raise ScenarioError(
                f"{where}: {_mark_text(node.start_mark)}an alias refers to the node that contains it; recursive "
                "structures are not allowed"
            )
        entered.add(key)
        stack.append((node, True))
        stack.extend((c, False) for c in children)


def _parse_yaml(text: str, where: str) -> Any:
    """Parse one YAML document safely: plain values only, bounded size after alias expansion, bounded depth."""
    loader = _SafeLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _check_document(node, where)
        return loader.construct_document(node)
    except yaml.constructor.ConstructorError as exc:
        mark = exc.problem_mark
        if "constructor for the tag" in str(exc.problem):
            raise ScenarioError(f"{where}: {_mark_text(mark)}tag not allowed ({exc.problem}); plain YAML values "
                                "only") from None
        raise ScenarioError(f"{where}: {_mark_text(mark)}{exc.problem}") from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark
        raise ScenarioError(f"{where}: {_mark_text(mark)}YAML syntax error: {exc.problem}") from None
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{where}: YAML error: {str(exc).splitlines()[0] if str(exc) else exc!r}") from None
    except RecursionError:
        raise ScenarioError(f"{where}: nested more than {MAX_YAML_DEPTH} levels deep") from None
    finally:
        loader.dispose()


_PARSED: dict[tuple[str, str], Any] = {}
"""Parsed documents by (file name, text). A tune or sweep loads the same scenario and its presets once per run it
plans; the file is read (and checked) every time, so an edited file is never stale, but the same text is parsed
once. Kept small: callers get a deep copy, never the cached object."""
_PARSED_MAX = 64


def _parse_cached(text: str, where: str) -> Any:
    key = (where, text)
    if key not in _PARSED:
        if len(_PARSED) >= _PARSED_MAX:
            _PARSED.clear()
        _PARSED[key] = _parse_yaml(text, where)
    return copy.deepcopy(_PARSED[key])


def _load_mapping(path: Path) -> tuple[dict[str, Any], str]:
    text = _read_text(path)
    data = _parse_cached(text, str(path))
    if data is None:
        raise ScenarioError(f"{path}: empty file, expected a YAML mapping with at least name, duration, controller")
    if not isinstance(data, dict):
        raise ScenarioError(f"{path}: top level is a {type(data).__name__}, expected a mapping of scenario keys")
    return data, text


def deep_merge(base: dict[str, Any], top: dict[str, Any]) -> dict[str, Any]:
    """Mappings merge key by key, recursively; any other value in ``top`` replaces the one in ``base``.

    A mapping whose ``kind`` differs from the base's replaces it whole: the fields of another kind (an affine
    envelope's ``lower`` under a funnel, say) would only be errors.
    """
    out = dict(base)
    for key, value in top.items():
        old = out.get(key)
        if isinstance(value, dict) and isinstance(old, dict) and value.get("kind", old.get("kind")) == old.get("kind"):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = value
    return out


def _is_file_path(keys: tuple[str, ...], value: Any) -> bool:
    if not isinstance(value, str) or not value or value.startswith("python:"):
        return False
    if keys == ("robot", "model"):  # a built-in arm is a bare name; a file has a suffix
        return value.endswith((".xml", ".urdf", ".mjcf"))
    return True


PATH_FIELDS: tuple[tuple[str, ...], ...] = (("controller", "path"), ("robot", "model"), ("trajectory", "path"))
"""Keys that hold a file path. A relative path is read relative to the file that writes it (a preset's own folder
for a preset), and one given in an override relative to the working folder; the resolved scenario holds absolute
paths, so the log's copy of it runs from anywhere."""


def anchor_paths(data: Any, folder: Path) -> None:
    """Make the relative paths of PATH_FIELDS in one file's own mapping absolute, relative to ``folder``."""
    for keys in PATH_FIELDS:
        node = data
        for key in keys[:-1]:
            node = node.get(key) if isinstance(node, dict) else None
        if isinstance(node, dict) and _is_file_path(keys, node.get(keys[-1])):
            value = Path(node[keys[-1]]).expanduser()
            if not value.is_absolute():
                node[keys[-1]] = str((folder / value).resolve())


def _resolve_extends(data: dict[str, Any], path: Path, stack: tuple[Path, ...],
                     layers: list[tuple[Path, Any]] | None = None) -> tuple[dict[str, Any], list[str]]:
    """Merge the presets ``data`` extends underneath it; ``layers`` collects (file, its own mapping) in the order
    their values win: this file first, then the presets it extends from the last named to the first (each followed
    by its own presets), so the first layer defining a key is the file whose value the scenario has."""
    anchor_paths(data, path.resolve().parent)
    ext = data.pop("extends", None)
    if ext is None:
        if layers is not None:
            layers.append((path, data))
        return data, []
    targets = [ext] if isinstance(ext, str) else ext
    if not isinstance(targets, list) or not all(isinstance(t, str) for t in targets):
        raise ScenarioError(f"{path}: extends: expected a path or a list of paths (relative to this file)")
    merged: dict[str, Any] = {}
    chain: list[str] = []
    below: list[list[tuple[Path, Any]]] = []
    for target in targets:
        try:
            tpath = (path.parent / target).resolve()
            found = tpath.exists()
        except (OSError, ValueError) as exc:
            raise ScenarioError(f"{path}: extends: {target[:80]!r} is not a usable path "
                                f"({getattr(exc, 'strerror', None) or exc})") from None
        if tpath in stack:
            cycle = " -> ".join(str(p) for p in (*stack, tpath))
            raise ScenarioError(f"{path}: extends: cycle {cycle}")
        if len(stack) >= MAX_EXTENDS_DEPTH:
            raise ScenarioError(f"{path}: extends: more than {MAX_EXTENDS_DEPTH} levels")
        if not found:
            raise ScenarioError(f"{path}: extends: {target!r} not found (looked for {tpath})")
        base, _ = _load_mapping(tpath)
        below.append([])
        base, sub = _resolve_extends(base, tpath, (*stack, tpath), below[-1])
        merged = deep_merge(merged, base)
        chain.extend(sub + [str(tpath)])
    if layers is not None:
        layers.append((path, data))
        for group in reversed(below):  # a later preset's values win over an earlier one's
            layers.extend(group)
    return deep_merge(merged, data), chain


def apply_overrides(data: dict[str, Any], overrides: list[str] | tuple[str, ...]) -> dict[str, Any]:
    """Apply ``key.path=value`` overrides (values parsed as YAML; list items addressed by index).

    A changed ``kind`` replaces its mapping, as a changed ``kind`` in a file does (:func:`deep_merge`): the
    mapping keeps only the keys earlier overrides set in it (``controller.kind=ppc controller.k2=1`` in either
    order), so a preset's keys of the former kind are dropped rather than refused."""
    given: dict[int, set[str]] = {}  # id of a mapping -> its keys set by the overrides so far
    for item in overrides:
        if "=" not in item:
            raise ScenarioError(f"override {item!r}: expected key.path=value")
        key, _, text = item.partition("=")
        parts = key.strip().split(".")
        if not key.strip() or any(p == "" for p in parts):
            raise ScenarioError(f"override {item!r}: empty key path")
        try:
            value = _parse_yaml(text, "value") if text.strip() else None
        except ScenarioError as exc:
            detail = str(exc)[len("value: "):]
            raise ScenarioError(f"override {item!r}: value {text!r} is not valid YAML ({detail})") from None
        node: Any = data
        for depth, part in enumerate(parts):
            last = depth == len(parts) - 1
            where = ".".join(parts[: depth + 1])
            if isinstance(node, list):
                if not part.lstrip("-").isdigit() or not -len(node) <= int(part) < len(node):
                    raise ScenarioError(
                        f"override {item!r}: {where}: list index must be an integer in 0..{len(node) - 1}"
                    )
                idx = int(part)
                if last:
                    node[idx] = value
                else:
                    node = node[idx]
            elif isinstance(node, dict):
                if last and part == "kind" and isinstance(node.get("kind"), str) and value != node["kind"]:
                    keep = {k: node[k] for k in given.get(id(node), ()) if k in node}
                    node.clear()
                    node.update(keep)
                given.setdefault(id(node), set()).add(part)
                if last:
                    node[part] = value
                else:
                    if node.get(part) is None:
                        node[part] = {}
                    elif not isinstance(node[part], (dict, list)):
                        raise ScenarioError(
                            f"override {item!r}: {where} is a value ({node[part]!r}), not a mapping; "
                            f"write {where}=VALUE"
                        )
                    node = node[part]
            else:
                raise ScenarioError(f"override {item!r}: {'.'.join(parts[:depth])} is a value, not a mapping")
    return data


def scenario_from_mapping(data: dict[str, Any], where: str, overrides: tuple[str, ...] | list[str] = (),
                          layers: list[tuple[Path, Any]] | None = None) -> Scenario:
    """Validate a merged mapping. An error in a key that only a preset defines names that preset's file."""
    try:
        return Scenario.model_validate(data)
    except ValidationError as exc:
        loc, msg = describe_validation_error(exc)
        message = _compose(where, loc, msg, overrides)
        if layers and len(layers) > 1 and "(set by override" not in message:
            if loc and not _defines(layers[0][1], loc):
                origin = next((f for f, m in layers[1:] if _defines(m, loc)), None)
                if origin is not None:
                    message = f"{origin}{message[len(where):]} (in a preset {where} extends)"
        raise ScenarioError(message) from None
    except RecursionError:
        raise ScenarioError(f"{where}: nested too deeply") from None


def load_scenario(path: str | Path, overrides: list[str] | tuple[str, ...] = ()) -> LoadedScenario:
    """Load, merge, override and validate one scenario file."""
    path = Path(path)
    data, text = _load_mapping(path)
    layers: list[tuple[Path, Any]] = []
    data, chain = _resolve_extends(data, path, (path.resolve(),), layers)
    try:
        data = apply_overrides(data, list(overrides))
    except ScenarioError as exc:
        raise ScenarioError(f"{path}: {exc}") from None
    anchor_paths(data, Path.cwd())  # what overrides set is relative to the working folder
    scenario = scenario_from_mapping(data, str(path), tuple(overrides), layers)
    arm = fit_arm(scenario, str(path), path.parent, tuple(overrides), layers)
    scenario = check_law_file(scenario, str(path), arm)
    return LoadedScenario(scenario, path, text, tuple(overrides), tuple(chain), arm)


def check_law_file(scenario: Scenario, where: str, arm: Arm | None = None) -> Scenario:
    """A law file's parameters checked against its PARAMS now, so that ``tvblf validate`` catches a typo and the
    resolved scenario shows every default; the file is imported once here (and reused by the run)."""
    from tvblf_cli.errors import Interrupted, TvblfError
    from tvblf_cli.laws import params as params_
    from tvblf_cli.laws import registry, source as source_
    from tvblf_cli.laws.door import check_static_hooks

    controller = scenario.controller
    if controller.kind != registry.PLUGIN_KIND or controller.path.startswith(source_.PYTHON_PREFIX):
        return scenario
    try:
        law = source_.load_file(controller.path)
        check_static_hooks(law, registered=False)
        if arm is None:
            arm = fit_arm(scenario, where)
        checked = params_.validate(getattr(law.module, "PARAMS", None), controller.params, arm.n, "controller.params",
                                   arm.label)
    except Interrupted:  # Ctrl-C while the law imported: exit 130, not a bad scenario
        raise
    except TvblfError as exc:
        raise ScenarioError(f"{where}: {exc}") from None
    return scenario.model_copy(update={"controller": controller.model_copy(update={"params": checked})})


def load_scenario_text(text: str, where: str = "<scenario>") -> Scenario:
    """Validate a scenario given as YAML text (e.g. the resolved scenario stored in a log). The arm is not read:
    :func:`tvblf_cli.scenario.arm_fit.fit_arm` does that where the file's folder is known."""
    data = _parse_yaml(text, where)
    if not isinstance(data, dict):
        raise ScenarioError(f"{where}: expected a YAML mapping")
    return scenario_from_mapping(data, where)
