"""The adapter to Chipmunk, below pymunk's API: the calls the compiled run makes itself.

The compiled run builds a pymunk space when it first needs one, steps it and takes it down,
all by Chipmunk's own functions (`CALLS`), called by symbol from the kernels (numba's
`ExternalFunction`; in plain-Python mode through pymunk's cffi module, the same calls). It
reads and writes Chipmunk's memory through array views (`int64s_at`, `float64s_at`: the
cpBody's position and velocity, a collision handler's fields), and Chipmunk calls back into
compiled code (`on_begin`, `on_separate`, numba `cfunc`s) when a contact begins or parts.

This leans on pymunk's private layer (`pymunk._chipmunk`) and on Chipmunk 7's struct layouts,
so pyproject.toml pins pymunk and tests/sim/test_physics.py fails loudly when a release
changes any of it. Nothing else in trustcli imports `pymunk._chipmunk`.

A pointer is an integer address everywhere here (int64 in the kernels' arrays). A `cpVect`
argument is passed as two doubles, as the x86-64 and AArch64 calling conventions pass a
struct of two doubles.
"""

from __future__ import annotations

import ctypes

import numba
import numpy as np
from pymunk._chipmunk import ffi as _ffi
from pymunk._chipmunk import lib as _cp

from trustcli.sim.compiled import PURE_PYTHON, kernel

#: Chipmunk's functions the kernels call, by name: what they return and take, "p" a pointer,
#: "d" a double, "v" a cpVect (two doubles), "t" a collision type, "" nothing.
CALLS = {
    "cpSpaceNew": ("p", ""),
    "cpSpaceFree": ("", "p"),
    "cpSpaceSetDamping": ("", "pd"),
    "cpSpaceAddBody": ("p", "pp"),
    "cpSpaceAddShape": ("p", "pp"),
    "cpSpaceRemoveBody": ("", "pp"),
    "cpSpaceRemoveShape": ("", "pp"),
    "cpSpaceAddCollisionHandler": ("p", "ptt"),
    "cpSpaceStep": ("", "pd"),
    "cpBodyNew": ("p", "dd"),
    "cpBodyFree": ("", "p"),
    "cpBodySetPosition": ("", "pv"),
    "cpBodySetVelocity": ("", "pv"),
    "cpBodySetForce": ("", "pv"),
    "cpShapeSetBody": ("", "pp"),
    "cpCircleShapeSetRadius": ("", "pd"),
    "cpCircleShapeSetOffset": ("", "pv"),
    "cpArbiterGetShapes": ("", "ppp"),
}

#: A cpBody's first float64 numbers, and where its position and velocity are among them.
BODY_DOUBLES, BODY_P, BODY_V = 12, 8, 10
#: A cpCollisionHandler's fields, as 8-byte words: its begin and separate functions and the
#: data they are called with.
HANDLER_WORDS, HANDLER_BEGIN, HANDLER_SEPARATE, HANDLER_DATA = 7, 2, 5, 6


def address(pointer) -> int:
    """A cffi pointer as the integer the kernels take."""
    return int(_ffi.cast("uintptr_t", pointer))


if PURE_PYTHON:  # pragma: no cover - exercised with TRUST_PURE_PYTHON=1

    def _call(name: str):
        function = getattr(_cp, name)
        types = _ffi.typeof(function)
        out, takes = CALLS[name]
        pointers = [t for t in types.args if t.kind == "pointer"]

        def call(*args):
            given, p, k = [], 0, 0
            for kind in takes:
                if kind == "p":
                    given.append(_ffi.cast(pointers[p], args[k]))
                    p += 1
                    k += 1
                elif kind == "v":
                    given.append((args[k], args[k + 1]))
                    k += 2
                else:
                    given.append(args[k])
                    k += 1
            result = function(*given)
            return address(result) if out == "p" else None

        return call

    def _int64_pointer(at):
        return ctypes.cast(int(at), ctypes.POINTER(ctypes.c_int64))

    def _float64_pointer(at):
        return ctypes.cast(int(at), ctypes.POINTER(ctypes.c_double))

else:
    import llvmlite.binding
    from numba import types
    from numba.extending import intrinsic

    _TYPES = {"p": (types.uint64,), "d": (types.float64,), "t": (types.uint64,),
              "v": (types.float64, types.float64)}  # fmt: skip

    def _call(name: str):
        # Named symbols, unlike addresses held in the code, can be cached: they are
        # registered again in every process before a cached kernel is loaded.
        llvmlite.binding.add_symbol(f"trust_{name}", address(_ffi.addressof(_cp, name)))
        out, takes = CALLS[name]
        returns = types.uint64 if out == "p" else types.void
        args = [t for kind in takes for t in _TYPES[kind]]
        return types.ExternalFunction(f"trust_{name}", returns(*args))

    def _pointer_intrinsic(target):
        @intrinsic
        def pointer(typingctx, at):
            def codegen(context, builder, signature, args):
                return builder.inttoptr(args[0], context.get_value_type(signature.return_type))

            return types.CPointer(target)(at), codegen

        return pointer

    _int64_pointer = _pointer_intrinsic(types.int64)
    _float64_pointer = _pointer_intrinsic(types.float64)


space_new = _call("cpSpaceNew")
space_free = _call("cpSpaceFree")
space_set_damping = _call("cpSpaceSetDamping")
space_add_body = _call("cpSpaceAddBody")
space_add_shape = _call("cpSpaceAddShape")
space_remove_body = _call("cpSpaceRemoveBody")
space_remove_shape = _call("cpSpaceRemoveShape")
space_add_collision_handler = _call("cpSpaceAddCollisionHandler")
space_step = _call("cpSpaceStep")
body_new = _call("cpBodyNew")
body_free = _call("cpBodyFree")
body_set_position = _call("cpBodySetPosition")
body_set_velocity = _call("cpBodySetVelocity")
body_set_force = _call("cpBodySetForce")
shape_set_body = _call("cpShapeSetBody")
circle_set_radius = _call("cpCircleShapeSetRadius")
circle_set_offset = _call("cpCircleShapeSetOffset")
arbiter_get_shapes = _call("cpArbiterGetShapes")


def callback(function):
    """The address of a C function for Chipmunk to call when a contact begins or parts,
    `void (cpArbiter *, cpSpace *, void *data)`: `function(arbiter, space, data)` itself,
    with the arbiter's and the space's addresses and the handler's data as an int64 pointer
    (for `numba.carray`); compiled (a numba `cfunc`, cached with the kernels) or, in
    plain-Python mode, called through cffi. The module keeps it for the process's life."""
    if PURE_PYTHON:  # pragma: no cover - exercised with TRUST_PURE_PYTHON=1

        def called(arbiter, space, data):
            function(address(arbiter), address(space), _int64_pointer(address(data)))

        made = _ffi.callback("void(cpArbiter *, cpSpace *, void *)", called)
        _CALLBACKS.append(made)
        return address(made)
    from numba import types

    from trustcli.sim.compiled import CACHE

    signature = types.void(types.uint64, types.uint64, types.CPointer(types.int64))
    # numba takes the cache folder when it compiles a cfunc, which it does at once.
    saved, numba.config.CACHE_DIR = numba.config.CACHE_DIR, str(CACHE)
    try:
        made = numba.cfunc(signature, cache=CACHE is not None)(function)
    finally:
        numba.config.CACHE_DIR = saved
    _CALLBACKS.append(made)
    return made.address


#: The callbacks made (`callback`): Chipmunk holds only their addresses.
_CALLBACKS: list = []


@kernel
def int64s_at(at, count):
    """The `count` int64 numbers at address `at`, as an array (read and written in place)."""
    return numba.carray(_int64_pointer(at), count)


@kernel
def float64s_at(at, count):
    """The `count` float64 numbers at address `at`, as an array (read and written in place)."""
    return numba.carray(_float64_pointer(at), count)


@kernel
def arbiter_shapes(arbiter):
    """The addresses of the two shapes of a collision (cpArbiterGetShapes' order)."""
    shapes = np.zeros(2, dtype=np.int64)
    at = shapes.ctypes.data
    arbiter_get_shapes(arbiter, at, at + 8)
    return shapes[0], shapes[1]
