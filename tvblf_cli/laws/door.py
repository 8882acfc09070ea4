"""The law door: from a scenario's ``controller`` section to a law bound to the run's buffers.

Every law comes through here, the built-in ones included: a law is a module (:mod:`tvblf_cli.laws.source`) with a
``control`` function and optional hooks; :func:`prepare` validates its parameters, runs its hooks once per run
(``prepare`` → the values ``control`` receives as ``params``, ``init`` → its ``state``), builds the controller's
model when the law asks for one, and returns a :class:`PreparedLaw`. The driver then :meth:`PreparedLaw.bind`\\ s it
to the loop's buffers, which generates (or loads from cache) the compiled entry, or wraps a Python law in a C
callback (:mod:`tvblf_cli.laws.entry`).
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from tvblf_cli.laws import entry as entry_
from tvblf_cli.laws import params as params_
from tvblf_cli.laws.interface import DQ_GAIN_SIGNAL, W_BAR_PARAM
from tvblf_cli.laws.source import LawError, LawSource


@dataclass(frozen=True)
class Arm:
    """What a law's hooks learn about the arm (plain values; no scenario models)."""

    n: int
    joint_names: tuple[str, ...]
    label: str = "the arm"
    robot: Any = None
    """The scenario's robot options, for building the controller's model."""
    file: Any = None
    """The arm file the plant was built from (tvblf_cli.robots.arm.Arm): the controller's model is built from the
    same file. None: the one ``robot.model`` names (the iiwa14 for the default options)."""


@dataclass
class ControllerModel:
    """The controller's own MuJoCo model and the handle compiled code reads it through (kit functions)."""

    model: Any
    data: Any
    handle: Any
    """The named tuple compiled laws receive (function table, model/data addresses, array addresses)."""
    python: Any
    """What plain-Python laws receive (:class:`tvblf_cli.laws.kit.PyModel`)."""
    scratch: list[np.ndarray]
    facts: dict[str, Any]


@dataclass
class PreparedLaw:
    source: LawSource
    names: list[str]
    compiled: bool
    n: int
    params: dict[str, Any]
    """The values control receives as params (numbers, strings, booleans, float/int arrays)."""
    state0: dict[str, np.ndarray]
    signal_names: tuple[str, ...]
    signal_units: tuple[str, ...]
    w_bar: np.ndarray | None
    model: ControllerModel | None
    attrs: dict[str, Any] = field(default_factory=dict)
    last_state: Any = None
    """The state named tuple of the latest bind (what the law has learnt so far; tests and the Python API)."""

    @property
    def aux_names(self) -> tuple[str, ...]:
        return self.signal_names

    @property
    def aux_units(self) -> tuple[str, ...]:
        return self.signal_units

    @property
    def dq_gain_aux(self) -> int:
        return self.signal_names.index(DQ_GAIN_SIGNAL) if DQ_GAIN_SIGNAL in self.signal_names else -1

    @property
    def needs_model(self) -> bool:
        return self.model is not None

    def bind(self, buf: entry_.LawBuffers) -> entry_.BoundLaw:
        """A fresh state (copied from state0) bound with ``buf``: call once per run."""
        if "n_hat" not in self.names:
            buf.n_hat[:] = np.nan  # a law without an estimate logs NaN (docs/log-format.md), never an estimate of 0
        state = {k: np.array(v, dtype=np.float64, order="C", copy=True) for k, v in self.state0.items()}
        handle = self.model.handle if self.model is not None else None  # what the compiled entry packs
        py_model = self.model.python if self.model is not None else None
        params_t = params_.as_tuple("Params", self.params)
        state_t = params_.as_tuple("State", state)
        signals_t = params_.as_tuple("Signals", {s: buf.aux[i] for i, s in enumerate(self.signal_names)})

        def python_view() -> entry_.BoundLaw:
            # Also a compiled law's replay after it raised: Python semantics, Python model.
            return entry_.bind_python(self.source, self.names, buf, self.n, params_t, state_t, py_model, signals_t)

        if not self.compiled:
            bound = python_view()
        else:
            bound = entry_.bind_compiled(self.source, self.names, buf, self.n, self.params, state, handle,
                                         list(self.signal_names), python_view)
        bound.keep_alive += [state, params_t, state_t, signals_t, self]
        self.last_state = state_t  # tests and the Python API read the state after a run
        return bound


def call_hook(fn: Any, label: str, hook: str, **available: Any) -> Any:
    """Call a hook with the arguments it names (from ``available``), as ``control`` is called."""
    try:
        names = list(inspect.signature(fn).parameters)
    except (TypeError, ValueError):
        names = []
    unknown = [nm for nm in names if nm not in available]
    if unknown:
        raise LawError(f"{label}: {hook}() has an argument '{unknown[0]}' that tvblf does not pass; allowed: "
                       f"{', '.join(available)}")
    from tvblf_cli.laws.source import exit_text, interrupted_in, one_line

    from tvblf_cli.laws.source import exits_refused

    try:
        with exits_refused():
            return fn(**{nm: available[nm] for nm in names})
    except LawError:
        raise
    except KeyboardInterrupt:
        raise interrupted_in(label, f"running its {hook}()") from None
    except BaseException as exc:  # noqa: BLE001 (sys.exit and os._exit too: one line, exit 2)
        exited = exit_text(exc)
        if exited is not None:
            raise LawError(f"{label}: {hook}() {exited}; a hook must return, not end the process") from None
        raise LawError(f"{label}: {hook}() raised {one_line(exc)}") from None


def _signals(source: LawSource) -> tuple[tuple[str, ...], tuple[str, ...]]:
    spec = getattr(source.module, "SIGNALS", None)
    if spec is None:
        spec = {}
    if isinstance(spec, (list, tuple)):
        spec = {name: "" for name in spec}
    if not isinstance(spec, Mapping):
        raise LawError(f"{source.label}: SIGNALS must map signal names to units, e.g. {{'e2': 'rad/s'}} (got "
                       f"{_shown(spec)})")
    for name, units in spec.items():
        if not params_.valid_name(name):
            raise LawError(f"{source.label}: SIGNALS: {name!r} is not a valid signal name (a Python identifier "
                           "not starting with '_')")
        if not isinstance(units, str):
            raise LawError(f"{source.label}: SIGNALS: the units of '{name}' must be a string such as 'rad/s' (got "
                           f"{_shown(units)})")
    return tuple(spec), tuple(spec.values())


def _shown(value: Any) -> str:
    """A value as a message shows it: its type, and its text when short."""
    name = type(value).__name__
    text = " ".join(repr(value).split())
    if len(text) <= 40 and isinstance(value, (int, float, complex, str, bytes, list, tuple, dict, np.ndarray)):
        return f"{name} {text}"
    return f"{'an' if name[:1] in 'aeiou' else 'a'} {name}"


def check_static_hooks(source: LawSource, registered: bool) -> None:
    """PARAMS of a usable kind and hooks that are functions, before anything is called."""
    from tvblf_cli.laws.interface import HOOKS

    module, label = source.module, source.label
    for hook in HOOKS:
        value = getattr(module, hook, None)
        if hook.isupper() or value is None:
            continue
        if not callable(value):
            raise LawError(f"{label}: {hook} must be a function (def {hook}(...)), got {_shown(value)}")
    schema = getattr(module, "PARAMS", None)
    if registered or schema is None or isinstance(schema, type) and hasattr(schema, "model_validate"):
        return
    if not isinstance(schema, dict):
        raise LawError(f"{label}: PARAMS must be a dict of defaults or types, e.g. {{'kp': 400.0, 'kd': float}}, "
                       f"or a pydantic model class; got {_shown(schema)}")
    from tvblf_cli.laws.params import per_joint

    for key, spec in schema.items():
        if not params_.valid_name(key):
            raise LawError(f"{label}: PARAMS: {key!r} is not a valid parameter name (a Python identifier not "
                           "starting with '_')")
        # a default of a plain kind (a mapping too: model_error), a type meaning "required", or per_joint(...)
        ok = spec in (float, int, list, str, bool) or isinstance(
            spec, (per_joint, bool, int, float, str, list, tuple, dict, np.ndarray))
        if not ok:
            raise LawError(f"{label}: PARAMS['{key}']: expected a default (a number, string, boolean, list or "
                           f"mapping), a type (float, int, list, str, bool) or per_joint(...); got {_shown(spec)}")


def _prepared_value(label: str, key: Any, value: Any, n: int, spec: Any) -> Any:
    if not params_.valid_name(key):
        raise LawError(f"{label}: prepare() returned the key {key!r}; parameter names are Python identifiers not "
                       "starting with '_'")
    if isinstance(value, (complex, np.complexfloating)) or (isinstance(value, np.ndarray) and value.dtype.kind == "c"):
        raise LawError(f"{label}: prepare() returned a complex value for '{key}'; parameters are real")
    try:
        return params_.to_value(value, n, spec)
    except LawError:
        raise LawError(f"{label}: prepare() returned '{key}' = {_shown(value)}: a list must be numbers (one "
                       "rectangular array)") from None


def _state_array(label: str, key: Any, value: Any) -> np.ndarray:
    if not params_.valid_name(key):
        raise LawError(f"{label}: init() returned the key {key!r}; state names are Python identifiers not "
                       "starting with '_'")
    bad = isinstance(value, (str, bytes, Mapping, complex)) or value is None
    if not bad:
        try:
            raw = np.asarray(value)
            bad = raw.dtype.kind not in "fiub"
        except (TypeError, ValueError):  # a ragged list
            bad = True
    if bad:
        raise LawError(f"{label}: init() returned '{key}' = {_shown(value)}; each state entry must be a number or "
                       "an array of numbers (one rectangular array)")
    arr = np.asarray(value, dtype=np.float64)
    return np.ascontiguousarray(arr.reshape(1) if arr.ndim == 0 else arr)


def _attribute(label: str, key: Any, value: Any) -> Any:
    """A describe() entry as the log's attribute can hold it (strings, numbers, booleans, numeric arrays)."""
    if not isinstance(key, str) or not key:
        raise LawError(f"{label}: describe() returned the key {key!r}; attribute names are non-empty strings")
    if isinstance(value, (str, bool, int, float, np.integer, np.floating, np.bool_)):
        return value
    if isinstance(value, (list, tuple, np.ndarray)):
        try:
            arr = np.asarray(value)
        except (TypeError, ValueError):
            arr = None
        if arr is not None and (arr.dtype.kind in "fiub" or (arr.dtype.kind == "U" and arr.ndim == 1)):
            return arr
    raise LawError(f"{label}: describe() returned '{key}' = {_shown(value)}; the log's attributes take strings, "
                   "numbers, booleans and lists of numbers")


def _wants_model(source: LawSource, names: list[str]) -> bool:
    if "model" in names:
        return True
    hook = getattr(source.module, "prepare", None)
    if hook is not None:
        try:
            return "model" in inspect.signature(hook).parameters
        except (TypeError, ValueError):
            return False
    return False


def build_model(arm: Arm, model_error: Any) -> ControllerModel:
    from collections import namedtuple

    from tvblf_cli.laws import kinematics, kit
    from tvblf_cli.laws import model_based as mb
    from tvblf_cli.engine import mjc

    spec = model_error if model_error is not None else mb.ModelErrorSpec()
    if isinstance(spec, Mapping):
        spec = mb.ModelErrorSpec.model_validate(dict(spec))
    model, data = mb.build_controller_model(arm.robot, spec, arm.file)
    from tvblf_cli.laws import regressor

    scratch = [np.zeros(arm.n), np.zeros(arm.n)]
    flange, flange_scratch = kinematics.addresses(model, data)
    reg_arrays = regressor.handle_arrays(model, data)  # kit.A_REG_* slots, after the flange's block
    addrs = np.array([*mb.model_iparams(data), *(int(a.ctypes.data) for a in scratch), *flange,
                      *(int(a.ctypes.data) for a in reg_arrays)], dtype=np.int64)
    scratch += flange_scratch + reg_arrays
    assert len(addrs) == kit.N_ADDRS
    Model = namedtuple("Model", ("fn", "mp", "dp", "addrs"))
    handle = Model(mjc.function_table(), int(model._address), int(data._address), addrs)
    return ControllerModel(model, data, handle, kit.PyModel(model, data), scratch,
                           mb.model_facts(arm.robot, spec, arm.file))


def prepare(source: LawSource, config: Any, given: Mapping[str, Any] | None, arm: Arm, where: str,
            compiled: bool | None = None) -> PreparedLaw:
    """Validate parameters and run the law's hooks once for a run on ``arm``.

    ``config`` is the validated pydantic config of a registered law (its flat scenario keys), or None for a law
    file whose parameters ``given`` are checked here against its PARAMS."""
    check_static_hooks(source, registered=config is not None)
    names = entry_.argument_names(source)
    schema = getattr(source.module, "PARAMS", None)
    if config is not None:
        checked: Any = config
        values = config.model_dump(exclude={"kind"})
    else:
        values = params_.validate(schema, given, arm.n, where, arm.label)
        checked = values
    model = None
    if _wants_model(source, names):
        model = build_model(arm, values.get("model_error") if isinstance(values, dict) else None)
    readable = params_.ReadableDict(checked) if isinstance(checked, dict) else checked  # params.k1 or ["k1"]
    available = {"params": readable, "arm": arm, "n": arm.n, "model": model.python if model else None}
    hook = getattr(source.module, "prepare", None)
    if hook is not None:
        raw = call_hook(hook, source.label, "prepare", **available)
        if not isinstance(raw, Mapping):
            raise LawError(f"{source.label}: prepare() must return a dict of parameter values, got {_shown(raw)}")
        spec_of: dict[str, Any] = {}
    else:
        raw = values
        spec_of = schema if isinstance(schema, dict) else {}
    prepared = {k: _prepared_value(source.label, k, v, arm.n, spec_of.get(k)) for k, v in raw.items()
                if k != "model_error" or hook is not None}
    state0: dict[str, np.ndarray] = {}
    init = getattr(source.module, "init", None)
    if init is not None:
        raw_state = call_hook(init, source.label, "init", **available)
        if not isinstance(raw_state, Mapping):
            raise LawError(f"{source.label}: init() must return a dict of state arrays, got {_shown(raw_state)}")
        for k, v in raw_state.items():
            state0[k] = _state_array(source.label, k, v)
    signal_names, signal_units = _signals(source)
    w_bar = prepared.get(W_BAR_PARAM)
    if w_bar is not None:
        w_bar = np.asarray(w_bar, dtype=np.float64)
        if w_bar.shape != (arm.n,):
            w_bar = None
    attrs: dict[str, Any] = {}
    describe = getattr(source.module, "describe", None)
    if describe is not None:
        described = call_hook(describe, source.label, "describe", **available)
        if described is not None and not isinstance(described, Mapping):
            raise LawError(f"{source.label}: describe() must return a dict of log attributes (or None), got "
                           f"{_shown(described)}")
        attrs.update({k: _attribute(source.label, k, v) for k, v in (described or {}).items()})
    if model is not None:
        attrs.update(model.facts)
    is_compiled = compiled if compiled is not None else hasattr(source.control, "py_func")
    attrs.update(law_origin=source.origin, law_label=source.label, law_path=str(source.path or ""),
                 law_sha256=source.sha256, law_source=source.text, law_compiled=bool(is_compiled))
    return PreparedLaw(source, names, bool(is_compiled), arm.n, prepared, state0, signal_names, signal_units,
                       w_bar.copy() if w_bar is not None else None, model, attrs)


def prepare_controller(config: Any, arm: Arm, where: str = "controller") -> PreparedLaw:
    """Prepare the law a scenario's ``controller`` section names: a registered kind, or ``kind: plugin``."""
    from tvblf_cli.laws import registry, source as source_

    if config.kind == registry.PLUGIN_KIND:
        if config.path.startswith(source_.PYTHON_PREFIX):  # a law defined in Python (tvblf_cli.api.run(law=...))
            key = config.path[len(source_.PYTHON_PREFIX):]
            if not source_.has_key(key):
                raise LawError(f"controller.path: {config.path} names a law defined in another Python process; "
                               "run it with tvblf_cli.api.run(..., law=...)")
            law = source_.by_key(key)
        else:
            law = source_.load_file(config.path, label=config.path)
            if not config.compiled:  # module state fresh for every run (a sweep's worker runs many): docs/laws.md
                law = source_.fresh(law)
        return prepare(law, None, config.params, arm, f"{where}.params", compiled=config.compiled)
    law = registry.load(config.kind)
    if getattr(config, "model_extra", None) is not None and isinstance(config, registry._OpenConfig):
        return prepare(law, None, dict(config.model_extra or {}), arm, where)
    return prepare(law, config, None, arm, where)


@dataclass
class StepResult:
    tau: np.ndarray
    n_hat: np.ndarray
    signals: dict[str, np.ndarray]
    aux: np.ndarray
    status: int


class Stepper:
    """A law called directly at inputs you give, outside the closed loop, through the same entry the loop calls
    (compiled cfunc or Python callback). For unit tests of a law and for probing one from a notebook::

        step = Stepper.of("tvblf_nn", k2=20.0)
        out = step(q, dq, ddq, qd, dqd, ddqd, env)      # out.tau, out.n_hat, out.signals["e2"]
        step.state.S                                      # the law's state after the calls so far
    """

    def __init__(self, law: PreparedLaw) -> None:
        import ctypes

        self.law = law
        self.buf = entry_.LawBuffers.standalone(law.n, len(law.signal_names))
        self.bound = law.bind(self.buf)
        self._entry = ctypes.CFUNCTYPE(ctypes.c_int64, ctypes.c_int64)(self.bound.address)
        self.state = law.last_state

    @classmethod
    def of(cls, kind: str | Any, n: int | None = None, robot: Any = None, **config: Any) -> "Stepper":
        """A registered law by kind (config keys as keyword arguments), or an already validated config, for the arm
        ``robot`` names (default the iiwa14: 7 joints) or, for a law without a model, any ``n`` joints."""
        from tvblf_cli.laws import registry
        from tvblf_cli.robots.model import DEFAULT_ARM, arm_of

        cfg = registry.config_model(kind).model_validate({"kind": kind, **config}) if isinstance(kind, str) else kind
        robot = robot if robot is not None else DEFAULT_ARM
        file = arm_of(robot)
        if n is not None and n != file.n and robot is not DEFAULT_ARM:
            raise LawError(f"Stepper.of: n={n}, but {file.label} has {file.n} joints; leave n out")
        n = file.n if n is None else n
        names = file.joints if n == file.n else tuple(f"joint{i + 1}" for i in range(n))
        arm = Arm(n, names, file.label if n == file.n else "the arm", robot, file if n == file.n else None)
        return cls(prepare_controller(cfg, arm))

    def __call__(self, q: Any, dq: Any, ddq: Any, qd: Any, dqd: Any, ddqd: Any, env: Any = None, t: float = 0.0,
                 dt: float = 1e-3, lower: Any = None, upper: Any = None) -> StepResult:
        b = self.buf
        b.scal[:] = (t, dt)
        n = self.law.n
        for name, dst, src in (("q", b.q, q), ("dq", b.dq, dq), ("ddq", b.ddq, ddq), ("qd", b.qd, qd),
                               ("dqd", b.dqd, dqd), ("ddqd", b.ddqd, ddqd)):
            value = np.asarray(src, dtype=np.float64)
            if value.shape != (n,):  # numpy would broadcast one value to every joint without a word
                raise LawError(f"{self.law.source.label}: {name} has shape {value.shape}; this Stepper's arm has "
                               f"{n} joints (Stepper.of(..., n=...) or robot=...)")
            dst[:] = value
        b.env[:] = env if env is not None else np.array([[1.0], [0.0], [0.0], [1.0], [0.0], [0.0]])
        b.lower[:] = lower if lower is not None else b.qd - b.env[0]
        b.upper[:] = upper if upper is not None else b.qd + b.env[3]
        status = int(self._entry(self.bound.ctx_address))
        if status != 0:
            raise LawError(f"{self.law.source.label}: {self.bound.explain(status)}")
        names = self.law.signal_names
        return StepResult(b.tau.copy(), b.n_hat.copy(), {s: b.aux[i].copy() for i, s in enumerate(names)},
                          b.aux[: len(names)].copy(), status)
