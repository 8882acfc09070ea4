"""Find and import a law module: a file beside a scenario, an installed entry point, or a built-in law.

Each becomes a :class:`LawSource`: the imported module, where it came from, its text and SHA-256 (recorded in the
log, so a log says exactly which law ran). A file is imported under a name derived from its path and its hash, so
two files with the same stem, or a file edited between two runs of one process, never share a module object.
Problems are :class:`LawError`s with one line naming the file (and the line, for a syntax error or an exception
raised while importing it).
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib
import importlib.util
import inspect
import os
import signal
import sys
import threading
import traceback
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any, Callable, Iterator

from tvblf_cli.errors import Interrupted, ScenarioError

ENTRY_POINT_GROUP = "tvblf.controllers"
BUILTIN_PACKAGE = "tvblf_cli.laws.builtin"


class LawError(ScenarioError):
    """A law file or module that cannot be used (exit 2 before the run)."""


REAL_OS_EXIT = os._exit
"""The real ``os._exit``, for tvblf's own emergency stop while :func:`exits_refused` has replaced it."""


class LawCalledExit(BaseException):
    """Raised in place of ``os._exit(code)`` called by a law (:func:`exits_refused`): the process would end at once,
    with no message, no log and its temporary file left behind."""

    def __init__(self, code: Any) -> None:
        super().__init__(code)
        self.code = code

    def __str__(self) -> str:
        return f"os._exit({self.code!r})"


@contextlib.contextmanager
def exits_refused() -> Iterator[None]:
    """While a law's code may run (import, hooks, control) in the main thread of a tvblf command, ``os._exit``
    raises :class:`LawCalledExit` instead of ending the process (a sweep's worker threads are left alone: the
    replacement is process-wide, and a forked child must keep the real one)."""
    if threading.current_thread() is not threading.main_thread() or os._exit is not REAL_OS_EXIT:
        yield
        return

    def refuse(code: Any = 0) -> None:
        raise LawCalledExit(code)

    os._exit = refuse  # type: ignore[assignment]
    try:
        yield
    finally:
        os._exit = REAL_OS_EXIT


def exit_text(exc: BaseException) -> str | None:
    """'called sys.exit(3)' / 'called os._exit(0)' for the exits a law may call, else None."""
    if isinstance(exc, SystemExit):
        return f"called sys.exit({exc.code!r})" if exc.code is not None else "called sys.exit()"
    if isinstance(exc, LawCalledExit):
        return f"called os._exit({exc.code!r})"
    return None


def interrupted_in(label: str, what: str) -> Interrupted:
    return Interrupted(f"{label}: interrupted (SIGINT) while {what}; nothing was written", signal.SIGINT)


@dataclass(frozen=True)
class LawSource:
    module: ModuleType | Any
    """The law's namespace: an imported module, or an object with the same attributes (a notebook law)."""
    label: str
    """How messages name the law: the file as the user wrote it, or the entry point / built-in name."""
    origin: str
    """'file', 'entry_point', 'builtin' or 'function'."""
    path: Path | None
    text: str
    sha256: str
    key: str
    """Import key, unique per (place, content): the generated entry module imports the law by this key."""

    @property
    def control(self) -> Callable[..., Any]:
        return self.module.control


_BY_KEY: dict[str, LawSource] = {}
"""Every law loaded in this process, by key (the generated entry modules look their law up here)."""


PYTHON_PREFIX = "python:"
"""controller.path of a law defined in Python (not a file): python:<key>."""


def by_key(key: str) -> LawSource:
    return _BY_KEY[key]


def has_key(key: str) -> bool:
    return key in _BY_KEY


def _digest(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _law_frame(exc: BaseException, path: Path) -> str:
    """' (line N)' of the deepest traceback frame inside the law file, or ''."""
    line = None
    for frame in traceback.extract_tb(exc.__traceback__):
        if Path(frame.filename).resolve() == path.resolve():
            line = frame.lineno
    return f", line {line}" if line is not None else ""


def one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return f"{type(exc).__name__}: {text}" if not isinstance(exc, (SyntaxError,)) else text


def _check_module(module: Any, label: str) -> None:
    control = getattr(module, "control", None)
    if control is None:
        found = sorted(name for name in vars(module) if not name.startswith("_") and callable(getattr(module, name)))
        hint = f" (it defines: {', '.join(found)})" if found else ""
        raise LawError(f"{label}: no function named 'control' was found{hint}; a law file defines "
                       "def control(q, dq, qd, dqd, ddqd, params) returning one torque per joint (docs/laws.md)")
    if not callable(control):
        raise LawError(f"{label}: 'control' is a {type(control).__name__}, not a function")


def load_file(path: str | Path, label: str | None = None) -> LawSource:
    """Import a law file (``path`` absolute, or relative to the current folder)."""
    path = Path(path)
    label = label or str(path)
    if not path.exists():
        raise LawError(f"{label}: law file not found")
    if not path.is_file():
        raise LawError(f"{label}: is not a file (a law is one .py file)")
    if path.suffix != ".py":
        raise LawError(f"{label}: a law file is a Python file ending in .py")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise LawError(f"{label}: cannot be read ({one_line(exc)})") from None
    sha = _digest(text)
    key = f"tvblf_law_{path.stem}_{_digest(str(path.resolve()))[:8]}_{sha[:12]}"
    if key in _BY_KEY:
        return _BY_KEY[key]
    try:
        code = compile(text, str(path), "exec")
    except SyntaxError as exc:
        raise LawError(f"{label}, line {exc.lineno}: syntax error: {exc.msg}") from None
    module = ModuleType(key)
    module.__file__ = str(path.resolve())
    sys.modules[key] = module  # numba's cache re-imports a compiled function's module by name
    try:
        with exits_refused():
            exec(code, module.__dict__)
    except KeyboardInterrupt:  # Ctrl-C while the law imports (or the law raised it)
        del sys.modules[key]
        raise interrupted_in(label, "importing the law") from None
    except BaseException as exc:  # the user's module raised (or exited) while being imported
        del sys.modules[key]
        exited = exit_text(exc)
        if exited is not None:
            raise LawError(f"{label}{_law_frame(exc, path)}: importing the law {exited}; a law file must not end "
                           "the process") from None
        raise LawError(f"{label}{_law_frame(exc, path)}: importing the law raised {one_line(exc)}") from None
    _check_module(module, label)
    source = LawSource(module, label, "file", path.resolve(), text, sha, key)
    _BY_KEY[key] = source
    return source


def fresh(source: LawSource) -> LawSource:
    """The law file imported anew: module-level state (a counter, a list of calls, a cache) starts as a fresh
    process would have it, so each run of a sweep's warm worker is what the same run alone would be. Only for a
    plain-Python ``control``: a compiled law cannot change its module's globals (numba freezes them), and its
    generated entry is bound to the module first imported."""
    if source.origin != "file" or source.path is None or hasattr(source.control, "py_func"):
        return source
    module = ModuleType(source.key)
    module.__file__ = str(source.path)
    try:
        with exits_refused():
            exec(compile(source.text, str(source.path), "exec"), module.__dict__)
    except KeyboardInterrupt:
        raise interrupted_in(source.label, "importing the law") from None
    except BaseException as exc:  # the first import succeeded: a law whose import is not repeatable
        raise LawError(f"{source.label}{_law_frame(exc, source.path)}: importing the law again for this run "
                       f"raised {one_line(exc)}") from None
    _check_module(module, source.label)
    sys.modules[source.key] = module  # the run's module is the one a reader of sys.modules finds
    return LawSource(module, source.label, source.origin, source.path, source.text, source.sha256, source.key)


def _module_source(module: ModuleType, label: str, origin: str) -> LawSource:
    _check_module(module, label)
    file = getattr(module, "__file__", None)
    text = Path(file).read_text(encoding="utf-8") if file else ""
    sha = _digest(text)
    key = module.__name__
    source = LawSource(module, label, origin, Path(file) if file else None, text, sha, key)
    _BY_KEY[key] = source
    return source


def load_builtin(name: str) -> LawSource:
    module = importlib.import_module(f"{BUILTIN_PACKAGE}.{name}")
    return _module_source(module, name, "builtin")


def builtin_names() -> list[str]:
    """The built-in laws: one module per law in tvblf_cli/laws/builtin/ (adding a file adds a law)."""
    import pkgutil

    package = importlib.import_module(BUILTIN_PACKAGE)
    return sorted(m.name for m in pkgutil.iter_modules(package.__path__) if not m.name.startswith("_"))


def entry_points() -> dict[str, Any]:
    """Laws registered by installed packages under the ``tvblf.controllers`` entry-point group."""
    from importlib.metadata import entry_points as _eps

    return {ep.name: ep for ep in _eps(group=ENTRY_POINT_GROUP)}


def load_entry_point(name: str, ep: Any) -> LawSource:
    label = f"entry point {name} ({ep.value})"
    try:
        module = ep.load()
    except Exception as exc:
        raise LawError(f"{label}: cannot be imported ({one_line(exc)})") from None
    return _module_source(module, label, "entry_point")


def from_function(control: Callable[..., Any], **hooks: Any) -> LawSource:
    """A law defined in a notebook or script: ``control`` and optional hooks (PARAMS, SIGNALS, prepare, init)."""
    from types import SimpleNamespace

    py = getattr(control, "py_func", control)
    try:
        text = inspect.getsource(py)
    except (OSError, TypeError):
        text = ""
    name = getattr(py, "__qualname__", "control")
    namespace = SimpleNamespace(control=control, **hooks)
    sha = _digest(text + repr(sorted(hooks)))
    key = f"tvblf_law_fn_{name.replace('.', '_').replace('<', '').replace('>', '')}_{sha[:12]}_{id(control):x}"
    source = LawSource(namespace, f"function {name}", "function", None, text, sha, key)
    _BY_KEY[key] = source
    return source
