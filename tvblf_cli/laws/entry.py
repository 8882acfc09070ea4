"""Bind a law to a run: the buffers it shares with the loop, the context array, and its entry (compiled or Python).

:func:`bind` is called once per run, after the law's parameters and state were prepared (:mod:`tvblf_cli.laws.door`).
It returns a :class:`BoundLaw` whose ``address`` and ``ctx_address`` the loop passes to :func:`abi.call_law`.

Compiled laws get a numba ``cfunc`` generated for exactly this law and these shapes: its source is written to the
tvblf cache folder under a name that hashes the generated text (which names the law's SHA-256 and the package's
law sources), so numba's on-disk cache serves the next run, and an edited law never meets a stale entry.
"""

from __future__ import annotations

import ctypes
import hashlib
import importlib.util
import inspect
import os
import re
import sys
import textwrap
import traceback
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any, Callable

import numpy as np

from tvblf_cli.laws import abi
from tvblf_cli.laws.interface import ARGUMENTS, ENV_ROWS
from tvblf_cli.laws.source import LawError, LawSource, one_line


@dataclass
class LawBuffers:
    """The arrays the loop and the law share (owned by the driver; the loop writes inputs, the law outputs)."""

    scal: np.ndarray   # (2,) t, dt
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    qd: np.ndarray
    dqd: np.ndarray
    ddqd: np.ndarray
    env: np.ndarray    # (6, n)
    lower: np.ndarray
    upper: np.ndarray
    tau: np.ndarray
    n_hat: np.ndarray
    aux: np.ndarray    # (n_signals, n); (1, n) when the law has no signals, so its address is valid

    @classmethod
    def standalone(cls, n: int, n_signals: int) -> "LawBuffers":
        """Buffers of their own (tests and the Python API; the driver passes views of the loop's work arrays)."""
        return cls(np.zeros(2), *(np.zeros(n) for _ in range(6)), np.zeros((6, n)), np.zeros(n), np.zeros(n),  # type: ignore[call-arg]
                   np.zeros(n), np.zeros(n), np.zeros((max(n_signals, 1), n)))


@dataclass
class BoundLaw:
    address: int
    ctx: np.ndarray
    compiled: bool
    explain: Callable[[int], str]
    """A one-line reason for a non-zero status returned at the current inputs."""
    keep_alive: list[Any] = field(default_factory=list)

    @property
    def ctx_address(self) -> int:
        return int(self.ctx.ctypes.data)


def argument_names(source: LawSource) -> list[str]:
    """The parameters ``control`` declares, checked against :data:`ARGUMENTS`."""
    fn = source.control
    py = getattr(fn, "py_func", fn)
    try:
        sig = inspect.signature(py)
    except (TypeError, ValueError):
        raise LawError(f"{source.label}: the signature of control cannot be read") from None
    names = []
    for p in sig.parameters.values():
        if p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
            raise LawError(f"{source.label}: control(*args/**kwargs) is not allowed; name the arguments it needs "
                           f"from: {', '.join(ARGUMENTS)}")
        if p.name not in ARGUMENTS:
            import difflib

            close = difflib.get_close_matches(p.name, list(ARGUMENTS), n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise LawError(f"{source.label}: control has an argument '{p.name}' that tvblf does not pass{hint}; "
                           f"allowed: {', '.join(ARGUMENTS)}")
        names.append(p.name)
    return names


# --- Python laws: a ctypes callback ------------------------------------------------------------------------------

_CALLBACK = ctypes.CFUNCTYPE(ctypes.c_int64, ctypes.c_int64)


class LawInterrupted(BaseException):
    """Raised by the run's signal handler inside a plain-Python law's control (tvblf_cli/sim/stop.py): a
    BaseException, so that a law's ``except Exception`` does not swallow it."""


def inside_python_law(frame: Any) -> bool:
    """Whether ``frame`` runs inside a plain-Python law's callback (the ``entry`` below), e.g. in its control."""
    here = __file__
    while frame is not None:
        code = frame.f_code
        if code.co_name == "entry" and code.co_filename == here:
            return True
        frame = frame.f_back
    return False


def _python_args(names: list[str], buf: LawBuffers, n: int, params: Any, state: Any, model: Any,
                 signals: Any) -> list[Any]:
    values: dict[str, Any] = {
        "n": n, "q": buf.q, "dq": buf.dq, "ddq": buf.ddq, "qd": buf.qd, "dqd": buf.dqd, "ddqd": buf.ddqd,
        "lower": buf.lower, "upper": buf.upper, "env": buf.env, "params": params, "state": state, "model": model,
        "tau": buf.tau, "n_hat": buf.n_hat, "signals": signals, "aux": buf.aux, "t": 0.0, "dt": 0.0,
    }
    for i, row in enumerate(ENV_ROWS):
        values[row] = buf.env[i]
    return [values[name] for name in names]


def bind_python(source: LawSource, names: list[str], buf: LawBuffers, n: int, params: Any, state: Any,
                model: Any, signals: Any) -> BoundLaw:
    control = getattr(source.control, "py_func", source.control)
    argv = _python_args(names, buf, n, params, state, model, signals)
    i_t = names.index("t") if "t" in names else -1
    i_dt = names.index("dt") if "dt" in names else -1
    fills_tau = "tau" in names
    tau = buf.tau
    scal = buf.scal
    failure: dict[str, str] = {}

    def entry(_ctx: int) -> int:
        try:
            if i_t >= 0:
                argv[i_t] = float(scal[0])
            if i_dt >= 0:
                argv[i_dt] = float(scal[1])
            out = control(*argv)
            if out is None:
                if not fills_tau:
                    failure["why"] = ("control returned None; return one torque per joint, or take a 'tau' "
                                      "argument and fill it")
                    return abi.BAD_RETURN
                return abi.OK
            arr = np.asarray(out)
            if arr.dtype.kind not in "fiu":  # complex would lose its imaginary part, booleans become 0/1 silently
                kind = {"c": "complex", "b": "boolean"}.get(arr.dtype.kind, f"{arr.dtype}")
                failure["why"] = (f"control returned {kind} values ({arr.dtype}); torques are real numbers, "
                                  f"{n} floats (one per joint)")
                return abi.BAD_RETURN
            arr = arr.astype(np.float64, copy=False)
            if arr.shape != (n,):
                failure["why"] = f"control returned shape {arr.shape}; it must return {n} torques (one per joint)"
                return abi.BAD_RETURN
            tau[:] = arr
            return abi.OK
        except LawInterrupted:
            return abi.STOPPED
        except BaseException as exc:  # noqa: BLE001 (reported as the law's failure, never swallowed)
            failure["why"] = _exception_text(source, exc)
            return abi.RAISED

    callback = _CALLBACK(entry)
    address = ctypes.cast(callback, ctypes.c_void_p).value
    assert address is not None  # a ctypes callback always has one
    ctx = np.zeros(abi.CTX_SLOTS, dtype=np.int64)
    return BoundLaw(int(address), ctx, False, lambda status: failure.get("why", f"status {status}"),
                    [callback, entry, argv])


def _exception_text(source: LawSource, exc: BaseException) -> str:
    from tvblf_cli.laws.source import exit_text

    line = None
    if source.path is not None:
        for frame in traceback.extract_tb(exc.__traceback__):
            if Path(frame.filename).resolve() == source.path:
                line = frame.lineno
    where = f" (line {line})" if line is not None else ""
    exited = exit_text(exc)
    if exited is not None:
        return f"control {exited}{where}; a law must return its torque, not end the process"
    return f"control raised {one_line(exc)}{where}"


# --- compiled laws: a generated cfunc ----------------------------------------------------------------------------

def cache_dir() -> Path:
    base = os.environ.get("TVBLF_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "tvblf")
    return Path(base) / "laws"


@lru_cache(maxsize=1)
def _package_digest() -> str:
    """Hash of the law room's own sources: built-in laws import helpers, and an edit there must not reuse an entry."""
    here = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for path in sorted(here.rglob("*.py")):
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


@dataclass
class _Slot:
    """One field of params/state: how the generated entry rebuilds it from the context."""

    name: str
    expr: str


def _scalar_code(kind: str, index: int) -> str:
    return f"_ps[{index}]" if kind == "f" else f"_pi[{index}]"


def _pack_fields(prefix: str, values: dict[str, Any], ctx: list[int], pscal: list[float], pint: list[int],
                 keep: list[Any], label: str) -> list[_Slot]:
    slots = []
    for name, value in values.items():
        if isinstance(value, np.ndarray):
            if value.dtype == np.float64:
                arr, ptr = np.ascontiguousarray(value), "_fptr"
            elif value.dtype.kind in "iub":
                arr, ptr = np.ascontiguousarray(value, dtype=np.int64), "_iptr"
            else:
                raise LawError(f"{label}: {prefix} '{name}' has dtype {value.dtype}; compiled laws take float64 or "
                               "int64 arrays")
            if arr is not value and prefix == "state":
                raise LawError(f"{label}: state '{name}' must be a C-contiguous float64 array")
            keep.append(arr)
            ctx.append(int(arr.ctypes.data) if arr.size else int(np.zeros(1).ctypes.data))
            if not arr.size:
                keep.append(arr)
            shape = tuple(int(s) for s in arr.shape)
            slots.append(_Slot(name, f"carray({ptr}(_c[{len(ctx) - 1}]), {shape!r})"))
        elif isinstance(value, bool):
            pint.append(int(value))
            slots.append(_Slot(name, f"(_pi[{len(pint) - 1}] != 0)"))
        elif isinstance(value, int):
            pint.append(value)
            slots.append(_Slot(name, f"_pi[{len(pint) - 1}]"))
        elif isinstance(value, float):
            pscal.append(value)
            slots.append(_Slot(name, f"_ps[{len(pscal) - 1}]"))
        elif isinstance(value, str):
            slots.append(_Slot(name, repr(value)))
        else:
            raise LawError(f"{label}: {prefix} '{name}' is a {type(value).__name__}; compiled laws take numbers, "
                           "strings, booleans and float arrays")
    return slots


def _tuple_def(var: str, cls: str, slots: list[_Slot]) -> str:
    fields = ", ".join(repr(s.name) for s in slots)
    return f"{cls} = namedtuple({cls!r}, ({fields}{',' if len(slots) == 1 else ''}))"


def generate(source: LawSource, names: list[str], n: int, n_aux: int, signal_names: list[str],
             param_slots: list[_Slot], state_slots: list[_Slot], model_slot: int,
             n_ctx: int, n_pscal: int, n_pint: int, n_fn: int, n_addrs: int) -> str:
    """The text of the entry module for one law, one arm size and one parameter layout."""
    lines = [
        f"# Generated by tvblf for the law {source.label!r} (sha256 {source.sha256}); package {_package_digest()}.",
        "# The loop calls entry(ctx) through its address; see tvblf_cli/laws/abi.py. Safe to delete.",
        "from collections import namedtuple",
        "from numba import carray, cfunc, types",
        "from tvblf_cli.laws.abi import Model, int_ptr as _iptr, store_tau as _store_tau, check_none as _check_none",
        "from tvblf_cli.laws.abi import readonly as _ro",
        "from tvblf_cli.engine.mjc import float_ptr as _fptr",
        "from tvblf_cli.laws.source import by_key, has_key",
        "# numba's cache index of a law names the entry modules its types came from, and imports them when it is read;",
        "# such an import, in a process that never loaded this law, must not fail.",
        f"_control = by_key({source.key!r}).control if has_key({source.key!r}) else None",
        _tuple_def("params", "Params", param_slots),
        _tuple_def("state", "State", state_slots),
        _tuple_def("signals", "Signals", [_Slot(s, "") for s in signal_names]),
        "",
        "@cfunc(types.int64(types.int64), cache=True)",
        "def entry(ctx):",
        f"    _c = carray(_iptr(ctx), ({n_ctx},))",
        "    _s = carray(_fptr(_c[1]), (2,))",
        f"    _ps = carray(_fptr(_c[14]), ({max(n_pscal, 1)},))",
        f"    _pi = carray(_iptr(_c[15]), ({max(n_pint, 1)},))",
    ]
    slot_of = {"q": 2, "dq": 3, "ddq": 4, "qd": 5, "dqd": 6, "ddqd": 7, "lower": 9, "upper": 10, "tau": 11,
               "n_hat": 12}
    need = set(names)
    need.add("tau")
    # The inputs are the loop's own rows, typed read-only (abi.readonly): a law cannot write into what is logged.
    for name in ("q", "dq", "ddq", "qd", "dqd", "ddqd", "lower", "upper", "tau", "n_hat"):
        if name in need:
            view = f"carray(_fptr(_c[{slot_of[name]}]), ({n},))"
            lines.append(f"    {name} = {view if name in ('tau', 'n_hat') else f'_ro({view})'}")
    if need & {"env", *ENV_ROWS}:
        lines.append(f"    env = _ro(carray(_fptr(_c[8]), (6, {n})))")
        for i, row in enumerate(ENV_ROWS):
            if row in need:
                lines.append(f"    {row} = env[{i}]")
    if need & {"aux", "signals"}:
        lines.append(f"    aux = carray(_fptr(_c[13]), ({max(n_aux, 1)}, {n}))")
        if "signals" in need:
            lines.append(f"    signals = Signals({', '.join(f'aux[{i}]' for i in range(n_aux))})")
    if "t" in need:
        lines.append("    t = _s[0]")
    if "dt" in need:
        lines.append("    dt = _s[1]")
    if "n" in need:
        lines.append(f"    n = {n}")
    if "params" in need:
        lines.append(f"    params = Params({', '.join(s.expr for s in param_slots)})")
    if "state" in need:
        lines.append(f"    state = State({', '.join(s.expr for s in state_slots)})")
    if "model" in need:
        m = model_slot
        lines.append(f"    model = Model(carray(_iptr(_c[{m}]), ({n_fn},)), _c[{m + 1}], _c[{m + 2}], "
                     f"carray(_iptr(_c[{m + 3}]), ({n_addrs},)))")
    call = f"_control({', '.join(names)})"
    lines += ["    try:", f"        _out = {call}", "    except Exception:", "        return 1"]
    lines += ["    return _check_none(_out)" if "tau" in names else "    return _store_tau(_out, tau)", ""]
    # cfunc compiles when the module is imported: only where the law is loaded (see the comment on _control)
    start = lines.index("@cfunc(types.int64(types.int64), cache=True)")
    lines[start:] = ["if _control is not None:", *("    " + ln if ln else ln for ln in lines[start:])]
    return "\n".join(lines)


def _import_entry(text: str) -> Any:
    digest = hashlib.sha256(text.encode()).hexdigest()[:20]
    name = f"tvblf_entry_{digest}"
    if name in sys.modules:
        return sys.modules[name]
    folder = cache_dir()
    folder.mkdir(parents=True, exist_ok=True)
    # numba's cache index of a law's compiled functions names every entry module it was compiled for; unpickling
    # it imports them by name, so the folder must be importable (else a second arm size, or another parameter
    # layout, breaks the first one's runs: "No module named 'tvblf_entry_...'")
    if str(folder) not in sys.path:
        sys.path.append(str(folder))
    path = folder / f"{name}.py"
    if not path.exists() or path.read_text() != text:
        tmp = folder / f".{name}.{os.getpid()}.tmp"
        tmp.write_text(text)
        os.replace(tmp, path)  # atomic: parallel sweep workers may generate the same entry
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)  # type: ignore[arg-type]
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)  # type: ignore[union-attr]
    except Exception:
        del sys.modules[name]
        raise
    return module


INPUT_NAMES = ("q", "dq", "ddq", "qd", "dqd", "ddqd", "lower", "upper", "env", *ENV_ROWS)
"""The arguments a law reads and must not write (tau, n_hat and signals are its outputs)."""


def _about_readonly(exc: BaseException) -> bool:
    """Whether numba refused the law for writing into a read-only input. numba says "readonly array" in most
    cases; an in-place operator on one (``q += 1``) fails inside numba itself with an AttributeError."""
    text = str(exc)
    return "readonly array" in text or (isinstance(exc, AttributeError) and "'args'" in text)


def input_write(source: LawSource, names: list[str]) -> str | None:
    """The first write into an input in ``control``'s source, as "'qd' (line 6: qd[:] = -5)": a subscript
    assignment, an augmented assignment (in place, for an array), ``.fill``/``.sort``/``np.copyto`` or ``out=``.
    None when the source shows none (a write through another name)."""
    import ast

    fn = getattr(source.control, "py_func", source.control)
    try:
        lines, first = inspect.getsourcelines(fn)
        tree = ast.parse(textwrap.dedent("".join(lines)))
    except (OSError, TypeError, SyntaxError):
        return None
    inputs = set(INPUT_NAMES) & set(names)

    def base(node: ast.AST) -> str | None:
        while isinstance(node, (ast.Subscript, ast.Attribute)) and not (
                isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.attr in ("T",)):
            node = node.value
        return node.id if isinstance(node, ast.Name) and node.id in inputs else None

    found: list[tuple[int, str]] = []
    for node in ast.walk(tree):
        targets: list[ast.AST] = []
        if isinstance(node, ast.Assign):
            targets = [t for t in node.targets if isinstance(t, ast.Subscript)]
        elif isinstance(node, ast.AugAssign):
            targets = [node.target]
        elif isinstance(node, ast.Call):
            f = node.func
            if isinstance(f, ast.Attribute) and f.attr in ("fill", "sort", "put", "itemset"):
                targets = [f.value]
            elif isinstance(f, ast.Attribute) and f.attr == "copyto" and node.args:
                targets = [node.args[0]]
            targets += [k.value for k in node.keywords if k.arg == "out"]
        for target in targets:
            name = base(target)
            if name is not None:
                found.append((getattr(node, "lineno", 1), name))
    if not found:
        return None
    line, name = min(found)
    text = lines[line - 1].strip() if line - 1 < len(lines) else ""
    return f"'{name}' (line {first + line - 1}: {text})"


_TUPLE_VARS = {"Params": "params", "State": "state", "Signals": "signals"}
_BY_KEY = re.compile(r"getitem\((Params|State|Signals)\(.*?\), (?:Literal\[str\]\((\w+)\)|unicode_type)\)")


def _numba_reason(exc: BaseException) -> str:
    """The line of numba's error text that says what is wrong (ours when a return convention is broken)."""
    lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip()]
    for ln in lines:
        if abi.RETURN_HINT in ln:
            return ln.split(abi.RETURN_HINT, 1)[1].strip()
    by_key = _BY_KEY.search(str(exc))
    if by_key:  # params["k1"]: the compiled law's params/state/signals are named tuples (fields, not keys)
        var, key = _TUPLE_VARS[by_key.group(1)], by_key.group(2) or "k1"
        return f"{var} is a named tuple in a compiled law: write {var}.{key}, not {var}['{key}']"
    skip = ("Failed in", "During:", "File ", "^", "- Resolution failure", "No implementation")
    useful = [ln for ln in lines if not ln.startswith(skip) and not ln.startswith(">")]
    return (useful[0] if useful else one_line(exc))[:300]


def bind_compiled(source: LawSource, names: list[str], buf: LawBuffers, n: int, params: dict[str, Any],
                  state: dict[str, Any], model: Any, signal_names: list[str], python_view: Callable[[], BoundLaw]
                  ) -> BoundLaw:
    """Generate, compile (or load from cache) and bind the cfunc entry of a compiled law."""
    keep: list[Any] = [buf]
    ctx: list[int] = [n, *(int(a.ctypes.data) for a in (buf.scal, buf.q, buf.dq, buf.ddq, buf.qd, buf.dqd,
                                                         buf.ddqd, buf.env, buf.lower, buf.upper, buf.tau,
                                                         buf.n_hat, buf.aux)), 0, 0]
    pscal: list[float] = []
    pint: list[int] = []
    param_slots = _pack_fields("parameter", params, ctx, pscal, pint, keep, source.label)
    state_slots = _pack_fields("state", state, ctx, pscal, pint, keep, source.label)
    model_slot = len(ctx)
    n_fn = n_addrs = 1
    if model is not None:
        ctx += [int(model.fn.ctypes.data), int(model.mp), int(model.dp), int(model.addrs.ctypes.data)]
        keep.append(model)
        n_fn, n_addrs = len(model.fn), len(model.addrs)
    ps = np.array(pscal or [0.0], dtype=np.float64)
    pi = np.array(pint or [0], dtype=np.int64)
    keep += [ps, pi]
    ctx[abi.C_PSCAL] = int(ps.ctypes.data)
    ctx[abi.C_PINT] = int(pi.ctypes.data)
    ctx_arr = np.array(ctx, dtype=np.int64)

    if not hasattr(source.control, "py_func"):  # a plain function run with controller.compiled: true
        from numba import njit

        source.module.control = njit(source.control)  # type: ignore[union-attr]
    py = python_view()
    text = generate(source, names, n, buf.aux.shape[0] if signal_names else 0, signal_names, param_slots,
                    state_slots, model_slot, len(ctx_arr), len(pscal), len(pint), n_fn, n_addrs)
    try:
        module = _import_entry(text)
    except LawError:
        raise
    except Exception as exc:  # noqa: BLE001 (numba's errors are pages long: one line of them)
        wrote = input_write(source, names) if _about_readonly(exc) else None
        if wrote is not None:
            raise LawError(f"{source.label}: control writes into its input {wrote}; a compiled law's inputs are "
                           f"read-only: change a copy (x = {wrote.split(chr(39))[1]}.copy())") from None
        if _about_readonly(exc):
            raise LawError(f"{source.label}: control writes into one of its inputs (numba: {_numba_reason(exc)}); "
                           "a compiled law's inputs are read-only: change a copy (x = qd.copy())") from None
        raise LawError(f"{source.label}: numba cannot compile control: {_numba_reason(exc)}") from None
    address = int(module.entry.address)

    def explain(status: int) -> str:
        if status == abi.BAD_RETURN:
            return f"control returned the wrong number of torques; it must return {n} (one per joint)"
        # numba keeps no exception message in compiled code: replay the step in Python to find it.
        replay = py.address and py.keep_alive[1](0)
        if replay != abi.OK:
            return py.explain(replay) + " (replayed in Python after the compiled law raised)"
        return ("the compiled law raised an exception (numba keeps no message); run it with "
                "controller.compiled: false to see it")

    return BoundLaw(address, ctx_arr, True, explain, [*keep, module, py])
