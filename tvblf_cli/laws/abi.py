"""The one call between the compiled loop and any law: ``status = law(ctx)``.

``ctx`` is the address of an int64 array (:data:`CTX_SLOTS` first, then the law's own parameter, state and model
slots) holding the addresses of the buffers the law reads and writes. The loop writes its inputs into those
buffers before the call and reads tau, n_hat and the signals after it, so nothing is copied or allocated, and the
loop itself, which only ever sees two integers, is compiled and cached once for every law there is.

A compiled law is a numba ``cfunc`` generated for it (:mod:`tvblf_cli.laws.entry`); a plain-Python law is a ctypes
callback with the same C signature. Both return a status (:data:`OK`, :data:`RAISED`, :data:`BAD_RETURN`).
"""

from __future__ import annotations

from collections import namedtuple

from llvmlite import ir
from numba import types
from numba.extending import intrinsic

OK = 0
RAISED = 1
BAD_RETURN = 2
STOPPED = 3
"""A plain-Python law interrupted by SIGINT/SIGTERM inside control (the driver's handler raised in it)."""

# Fixed slots of the context array.
(C_N, C_SCAL, C_Q, C_DQ, C_DDQ, C_QD, C_DQD, C_DDQD, C_ENV, C_LOWER, C_UPPER, C_TAU, C_NHAT, C_AUX,
 C_PSCAL, C_PINT) = range(16)
CTX_SLOTS = 16
"""Slots C_PSCAL / C_PINT hold the law's scalar float / integer parameters; array parameters, state arrays and
the model follow from slot CTX_SLOTS on, in the order the generated entry reads them."""

Model = namedtuple("Model", ("fn", "mp", "dp", "addrs"))
"""What a compiled law receives as ``model``. Defined here, not in each generated entry module, because the kit's
cached overloads record the type of their arguments: a class of a generated module would make numba's cache index
of ``kit.gravity`` name that module, and every later process would import it (and any law file it names)."""


@intrinsic
def int_ptr(typingctx, addr):  # type: ignore[no-untyped-def]
    """An int64 address as ``int64*`` (for ``numba.carray``)."""
    sig = types.CPointer(types.int64)(types.int64)

    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        return builder.inttoptr(args[0], context.get_value_type(types.CPointer(types.int64)))

    return sig, codegen


@intrinsic
def readonly(typingctx, arr):  # type: ignore[no-untyped-def]
    """The same array typed read-only: what a compiled law receives as its inputs (q, qd, env, ...). A write into
    one then fails when numba compiles the law (one line, exit 2, before the run) and costs nothing per step, where
    copying the inputs for every update and comparing them after it cost ~0.15 us (issue 28, docs/laws.md)."""
    if not isinstance(arr, types.Array):
        return None
    result = arr.copy(readonly=True)

    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        from numba.core.imputils import impl_ret_borrowed

        return impl_ret_borrowed(context, builder, result, args[0])  # one data model: the same struct

    return result(arr), codegen


@intrinsic
def call_law(typingctx, fn, ctx):  # type: ignore[no-untyped-def]
    """``int64 fn(int64 ctx)``: the law's entry, by address (a run-time value, so the caller stays cacheable)."""
    sig = types.int64(types.int64, types.int64)

    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        fnty = ir.FunctionType(ir.IntType(64), [ir.IntType(64)])
        f = builder.inttoptr(args[0], fnty.as_pointer())
        return builder.call(f, [args[1]])

    return sig, codegen


def store_tau(out, tau):  # type: ignore[no-untyped-def]
    """Copy control's returned torque into tau; returns OK or BAD_RETURN (wrong length). Compiled use only."""
    raise NotImplementedError  # pragma: no cover (replaced by the overload below inside compiled code)


def check_none(out):  # type: ignore[no-untyped-def]
    raise NotImplementedError  # pragma: no cover


RETURN_HINT = "TVBLF_RETURN:"
"""Marks our own typing errors inside numba's long messages, so that one line of ours reaches the user."""


def _install_overloads() -> None:
    from numba.core import types as nbt
    from numba.core.errors import TypingError
    from numba.extending import overload

    @overload(store_tau, inline="always")
    def _store_tau(out, tau):  # type: ignore[no-untyped-def]
        if isinstance(out, nbt.Array) and out.ndim == 1 and isinstance(out.dtype, (nbt.Float, nbt.Integer)):
            def impl(out, tau):  # type: ignore[no-untyped-def]
                if out.shape[0] != tau.shape[0]:
                    return BAD_RETURN
                for i in range(tau.shape[0]):
                    tau[i] = out[i]
                return OK
            return impl
        if isinstance(out, nbt.NoneType):
            raise TypingError(f"{RETURN_HINT} control returns nothing; return one torque per joint, or take a "
                              "'tau' argument and fill it")
        raise TypingError(f"{RETURN_HINT} control returns {out}; it must return a 1-D float array with one torque "
                          "per joint (or fill a 'tau' argument and return None)")

    @overload(check_none, inline="always")
    def _check_none(out):  # type: ignore[no-untyped-def]
        if isinstance(out, nbt.NoneType):
            return lambda out: OK
        raise TypingError(f"{RETURN_HINT} control takes a 'tau' argument but returns {out}; fill tau and return "
                          "None, or drop the argument and return the torque")


_install_overloads()
