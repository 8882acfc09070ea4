"""MuJoCo's C API, callable from compiled (numba) code.

The closed loop runs inside one numba function so that a step costs about what ``mj_step`` costs. Numba can call
C through ctypes, but it then bakes the function's address into the machine code and refuses to cache it, so every
process would pay the compilation again. Instead, the addresses of the few MuJoCo functions the loop needs are
looked up once per process (:func:`function_table`) and passed in as plain integers; the small intrinsics below
cast such an integer to a C function pointer and call it. Compiled code then holds no process-specific constant and
numba's on-disk cache works.

Pointers to ``mjModel``/``mjData`` are the ``_address`` of the Python objects; the caller keeps those objects alive
for as long as compiled code uses the addresses.
"""

from __future__ import annotations

import ctypes
import glob
import os
from functools import lru_cache

import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

# Indices into the table returned by function_table(); the compiled loop addresses functions by these.
MJ_STEP = 0
MJ_STEP1 = 1
MJ_STEP2 = 2
MJ_FORWARD = 3
MJ_RNE = 4
MJ_MULM = 5
MJ_JACSITE = 6
MJ_FWDPOSITION = 7
MJ_FWDVELOCITY = 8
MJ_INVERSE = 9
MJ_KINEMATICS = 10
MJ_COMPOS = 11
MJ_COMVEL = 12
MJ_JACDOT = 13
MJ_PASSIVE = 14
_NAMES = (
    "mj_step",
    "mj_step1",
    "mj_step2",
    "mj_forward",
    "mj_rne",
    "mj_mulM",
    "mj_jacSite",
    "mj_fwdPosition",
    "mj_fwdVelocity",
    "mj_inverse",
    "mj_kinematics",
    "mj_comPos",
    "mj_comVel",
    "mj_jacDot",
    "mj_passive",
)


def _library_path() -> str:
    import mujoco

    folder = os.path.dirname(mujoco.__file__)
    for pattern in ("libmujoco.so*", "libmujoco*.dylib", "mujoco*.dll"):
        found = sorted(glob.glob(os.path.join(folder, pattern)))
        if found:
            return found[0]
    raise RuntimeError(f"MuJoCo's shared library was not found next to {mujoco.__file__}")


@lru_cache(maxsize=1)
def function_table() -> np.ndarray:
    """Addresses of the MuJoCo C functions used by compiled code, as an int64 array (index with MJ_*)."""
    lib = ctypes.CDLL(_library_path())
    return np.array([ctypes.cast(getattr(lib, name), ctypes.c_void_p).value for name in _NAMES], dtype=np.int64)


_I8P = ir.IntType(8).as_pointer()
_I32 = ir.IntType(32)


def _as_ptr(builder, value):  # type: ignore[no-untyped-def]
    return builder.inttoptr(value, _I8P)


@intrinsic
def call_md(typingctx, fn, m, d):  # type: ignore[no-untyped-def]
    """``fn(const mjModel* m, mjData* d)``: mj_step, mj_forward, mj_step1, mj_step2, ..."""
    sig = types.void(types.int64, types.intp, types.intp)

    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        fnty = ir.FunctionType(ir.VoidType(), [_I8P, _I8P])
        f = builder.inttoptr(args[0], fnty.as_pointer())
        builder.call(f, [_as_ptr(builder, args[1]), _as_ptr(builder, args[2])])
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def call_md_i_p(typingctx, fn, m, d, flag, out):  # type: ignore[no-untyped-def]
    """``fn(m, d, int flag, mjtNum* out)``: mj_rne."""
    sig = types.void(types.int64, types.intp, types.intp, types.int64, types.intp)

    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        fnty = ir.FunctionType(ir.VoidType(), [_I8P, _I8P, _I32, _I8P])
        f = builder.inttoptr(args[0], fnty.as_pointer())
        flag32 = builder.trunc(args[3], _I32)
        builder.call(f, [_as_ptr(builder, args[1]), _as_ptr(builder, args[2]), flag32, _as_ptr(builder, args[4])])
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def call_md_p_p(typingctx, fn, m, d, a, b):  # type: ignore[no-untyped-def]
    """``fn(m, d, mjtNum* a, const mjtNum* b)``: mj_mulM."""
    sig = types.void(types.int64, types.intp, types.intp, types.intp, types.intp)

    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        fnty = ir.FunctionType(ir.VoidType(), [_I8P, _I8P, _I8P, _I8P])
        f = builder.inttoptr(args[0], fnty.as_pointer())
        builder.call(f, [_as_ptr(builder, a) for a in args[1:]])
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def call_md_p_p_i(typingctx, fn, m, d, a, b, idx):  # type: ignore[no-untyped-def]
    """``fn(m, d, mjtNum* a, mjtNum* b, int id)``: mj_jacSite, mj_jacBody."""
    sig = types.void(types.int64, types.intp, types.intp, types.intp, types.intp, types.int64)

    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        fnty = ir.FunctionType(ir.VoidType(), [_I8P, _I8P, _I8P, _I8P, _I32])
        f = builder.inttoptr(args[0], fnty.as_pointer())
        ptrs = [_as_ptr(builder, a) for a in args[1:5]]
        builder.call(f, ptrs + [builder.trunc(args[5], _I32)])
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def call_md_p_p_p_i(typingctx, fn, m, d, a, b, c, idx):  # type: ignore[no-untyped-def]
    """``fn(m, d, mjtNum* a, mjtNum* b, const mjtNum* c, int id)``: mj_jacDot (jacp, jacr, point, body)."""
    sig = types.void(types.int64, types.intp, types.intp, types.intp, types.intp, types.intp, types.int64)

    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        fnty = ir.FunctionType(ir.VoidType(), [_I8P, _I8P, _I8P, _I8P, _I8P, _I32])
        f = builder.inttoptr(args[0], fnty.as_pointer())
        ptrs = [_as_ptr(builder, a) for a in args[1:6]]
        builder.call(f, ptrs + [builder.trunc(args[6], _I32)])
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def float_ptr(typingctx, addr):  # type: ignore[no-untyped-def]
    """An int64 address as a ``double*``, so that ``numba.carray(float_ptr(addr), n)`` views C memory (an mjData
    array) without copying or allocating. The address is a run-time value, so compiled code stays cacheable."""
    sig = types.CPointer(types.float64)(types.int64)

    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        return builder.inttoptr(args[0], context.get_value_type(types.CPointer(types.float64)))

    return sig, codegen


def array_address(array: np.ndarray) -> int:
    """The address of a C-contiguous float64 array's first element (e.g. ``data.qpos`` of an MjData)."""
    if array.dtype != np.float64 or not array.flags.c_contiguous:
        raise ValueError("array_address needs a C-contiguous float64 array")
    return int(array.ctypes.data)
