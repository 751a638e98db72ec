"""Compiled kernels: numba when it is installed, the same functions in plain Python when not.

A kernel is a plain function over floats, tuples and numpy arrays, written once; `kernel`
compiles it with numba (`@njit`, no fastmath, so no reassociation and no FMA contraction;
`cache=True`, so a fresh process loads it from the cache folder, `_cache_folder`, instead of
compiling it) and keeps the plain function as `.py_func`. Without numba, or with
`TRUST_PURE_PYTHON=1` in the environment, `kernel` returns the function itself and everything
runs in CPython.

The two paths give the same bits because a kernel's arithmetic is IEEE double arithmetic in
the written order in both, with four exceptions, which this module settles:

- `hypot`: CPython's `math.hypot` is its own algorithm (`vector_norm` in mathmodule.c), not
  libm's `hypot`, which numba calls and which differs in the last bit in ~0.6 % of calls. The
  compiled `hypot` is CPython's algorithm, transcribed.
- `square`: CPython's `x ** 2` calls libm's `pow(x, 2.0)`, which is not always `x * x`
  (~0.1 % of calls differ); LLVM would turn `pow(x, 2)` into `x * x`. The compiled `square`
  calls libm's `pow` itself.
- `dot2`: numpy's 2-vector dot products (`np.linalg.norm` of one vector, `@` of small
  matrices) go through BLAS, whose kernels on this CPU fuse the second product with the
  first (`fma(b0, b1, a0 * a1)`). Which way numpy rounds is probed once at import, and the
  compiled `dot2` does the same, through libm's `fma`.
- Random draws: a kernel draws the run's uniforms from the run's own generator, in its
  order: `generator_state` views the PCG64 state numpy keeps in memory, and `next_double`
  steps it as numpy's PCG64 does (XSL-RR 128/64) and makes numpy's double of it, so numpy's
  later draws go on from where the kernel left off. (numba can take a Generator itself, but
  typing one costs ~17 µs a call.) A probe at import checks the stream against numpy's; a
  kernel given no state (`NO_STATE`) leaves its draws to Python.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import hashlib
import math
import os
import sys
from pathlib import Path

import numpy as np

try:  # pragma: no cover - which branch runs depends on the installation
    if os.environ.get("TRUST_PURE_PYTHON"):
        raise ImportError("TRUST_PURE_PYTHON is set")
    import numba
except ImportError:  # pragma: no cover
    numba = None

#: Whether kernels are compiled (numba present and not switched off).
COMPILED = numba is not None


#: Cache folders not touched for this long are another version's, and removed [s].
_STALE_CACHE_S = 7 * 24 * 3600


def _cache_folder(here: Path | None = None, settings: str = "") -> Path:
    """Where numba keeps the compiled kernels: a folder named for the sources of every
    module in `trustcli.sim` and for `settings` (what else the machine code depends on:
    the rounding probes below, numpy's and Python's versions).

    numba checks a cached kernel against its own file only, yet a kernel's machine code
    holds the kernels it calls from other modules: after an edit of one module another's
    cache would run the old code (or fail). Keyed by all the sources, an edit anywhere
    starts a fresh cache. In the package's `__pycache__` when that can be written, else in
    the user's cache folder (`NUMBA_CACHE_DIR`, or XDG_CACHE_HOME, or ~/.cache). Sibling
    folders untouched for a week are removed.
    """
    here = Path(__file__).resolve().parent if here is None else here
    digest = hashlib.sha256(settings.encode())
    for source in sorted(here.glob("*.py")):
        digest.update(source.name.encode() + b"\0" + source.read_bytes())
    name = f"numba-{digest.hexdigest()[:16]}"
    in_tree = here / "__pycache__"
    try:
        in_tree.mkdir(exist_ok=True)
        folder = in_tree / name if os.access(in_tree, os.W_OK) else None
    except OSError:
        folder = None
    if folder is None:
        user = os.environ.get("NUMBA_CACHE_DIR") or os.environ.get("XDG_CACHE_HOME")
        root = Path(user) if user else Path.home() / ".cache"
        folder = root / "trustcli" / name
    _prune(folder)
    return folder


def _prune(folder: Path) -> None:
    """Remove the `numba-*` folders beside `folder` that nothing has used for a week."""
    import shutil
    import time

    try:
        for other in folder.parent.glob("numba-*"):
            if other != folder and time.time() - other.stat().st_mtime > _STALE_CACHE_S:
                shutil.rmtree(other, ignore_errors=True)
    except OSError:
        pass


def kernel(function):
    """`function` compiled in nopython mode (no fastmath, cached on disk in `_CACHE`), or
    `function` itself without numba. The plain function stays reachable as `.py_func`."""
    if numba is None:
        function.py_func = function
        return function
    # numba takes the cache folder when a function is decorated: set for ours alone, so
    # other libraries' cached functions (and a user's NUMBA_CACHE_DIR for them) are as
    # they were.
    saved, numba.config.CACHE_DIR = numba.config.CACHE_DIR, str(_CACHE)
    try:
        return numba.njit(cache=True, fastmath=False, error_model="python")(function)
    finally:
        numba.config.CACHE_DIR = saved


def _probe_fused() -> bool:
    """Whether numpy's BLAS computes a0·a1 + b0·b1 as fma(b0, b1, a0·a1) on this machine: on
    random pairs the fused and the plain roundings differ in about one call in ten."""
    pairs = np.random.default_rng(0).uniform(-5, 5, (256, 2)).tolist()
    return any(float(np.linalg.norm((x, y))) != math.sqrt(x * x + y * y) for x, y in pairs)


def _probe_matmul_fused() -> bool:
    """The same question of numpy's matrix product (a (k, 2) @ (2, k)), as `Polygons` uses."""
    rng = np.random.default_rng(1)
    a, b = rng.uniform(-5, 5, (8, 2)), rng.uniform(-1, 1, (8, 2))
    plain = a[:, 0, None] * b[None, :, 0] + a[:, 1, None] * b[None, :, 1]
    return bool((a @ b.T != plain).any())


#: Whether numpy's 2-vector dot products and small matrix products fuse (see above).
BLAS_FUSED = _probe_fused()
MATMUL_FUSED = _probe_matmul_fused()

#: The kernels' cache folder (see `_cache_folder`).
_CACHE = _cache_folder(
    settings=f"{BLAS_FUSED} {MATMUL_FUSED} numpy {np.__version__} python {sys.version}"
)

_T27 = 134217729.0  # 2**27 + 1, Veltkamp's splitter
_DBL_MIN = 2.2250738585072014e-308

if COMPILED:  # pragma: no cover - exercised when numba is installed
    import llvmlite.binding
    from numba import types

    # libm's pow and fma under names of our own: LLVM rewrites a call it knows as `pow(x, 2)`
    # into x * x, and code that names a symbol, unlike one that holds a ctypes pointer, can be
    # cached (the names are registered again in every process before a kernel is loaded).
    _libm = ctypes.CDLL(ctypes.util.find_library("m"))
    for _name in ("pow", "fma"):
        llvmlite.binding.add_symbol(
            f"trust_libm_{_name}", ctypes.cast(getattr(_libm, _name), ctypes.c_void_p).value
        )
    _c_pow = types.ExternalFunction("trust_libm_pow", types.float64(types.float64, types.float64))
    _c_fma = types.ExternalFunction(
        "trust_libm_fma", types.float64(types.float64, types.float64, types.float64)
    )

    @kernel
    def _vector_norm(x: float, y: float, m: float) -> float:
        """CPython 3.11's `vector_norm` for two finite coordinates |x|, |y| ≤ m, m > 0."""
        _, e = math.frexp(m)
        if e < -1023:
            return _DBL_MIN * _vector_norm(x / _DBL_MIN, y / _DBL_MIN, m / _DBL_MIN)
        scale = math.ldexp(1.0, -e)
        csum, frac1, frac2, frac3 = 1.0, 0.0, 0.0, 0.0
        for v in (x, y):
            v *= scale
            t = v * _T27
            hi = t - (t - v)
            lo = v - hi
            v = hi * hi
            old = csum
            csum += v
            frac1 += (old - csum) + v
            v = 2.0 * hi * lo
            old = csum
            csum += v
            frac2 += (old - csum) + v
            frac3 += lo * lo
        h = math.sqrt(csum - 1.0 + (frac1 + frac2 + frac3))
        t = h * _T27
        hi = t - (t - h)
        lo = h - hi
        v = -hi * hi
        old = csum
        csum += v
        frac1 += (old - csum) + v
        v = -2.0 * hi * lo
        old = csum
        csum += v
        frac2 += (old - csum) + v
        v = -lo * lo
        old = csum
        csum += v
        frac3 += (old - csum) + v
        v = csum - 1.0 + (frac1 + frac2 + frac3)
        return (h + v / (2.0 * h)) / scale

    @kernel
    def hypot(x: float, y: float) -> float:
        """CPython's `math.hypot(x, y)`, bit for bit (for normal floats: CPython 3.11's own
        rescaling of subnormal inputs is not reproduced, and no simulated length is one)."""
        x, y = abs(x), abs(y)
        if math.isinf(x) or math.isinf(y):
            return math.inf
        if math.isnan(x) or math.isnan(y):
            return math.nan
        m = x if x > y else y
        if m == 0.0:
            return m
        return _vector_norm(x, y, m)

    @kernel
    def square(x: float) -> float:
        """CPython's `x ** 2` (libm's pow), bit for bit."""
        return _c_pow(x, 2.0)

    @kernel
    def _fused(a0: float, a1: float, b0: float, b1: float) -> float:
        return _c_fma(b0, b1, a0 * a1)

    @kernel
    def _plain(a0: float, a1: float, b0: float, b1: float) -> float:
        return a0 * a1 + b0 * b1

    #: a0·a1 + b0·b1 rounded as numpy's `np.dot` of two 2-vectors (and `np.linalg.norm` of
    #: one) rounds it, and as its matrix product `@` does.
    dot2 = _fused if BLAS_FUSED else _plain
    matmul2 = _fused if MATMUL_FUSED else _plain

else:  # pragma: no cover - exercised with TRUST_PURE_PYTHON=1
    hypot = math.hypot

    @kernel
    def square(x: float) -> float:
        """`x ** 2`, as CPython computes it."""
        return x**2

    @kernel
    def dot2(a0: float, a1: float, b0: float, b1: float) -> float:
        """a0·a1 + b0·b1 rounded as numpy's `np.dot` of two 2-vectors rounds it."""
        return float(np.dot((a0, b0), (a1, b1)))

    @kernel
    def matmul2(a0: float, a1: float, b0: float, b1: float) -> float:
        """a0·a1 + b0·b1 rounded as numpy's matrix product rounds it."""
        return float((np.array([[a0, b0]]) @ np.array([[a1], [b1]]))[0, 0])


_PCG_MULTIPLIER_HI = np.uint64(0x2360ED051FC65DA4)
_PCG_MULTIPLIER_LO = np.uint64(0x4385DF649FCCF645)
_LOW32 = np.uint64(0xFFFFFFFF)
_U32, _U11, _U58, _U63, _U64 = (np.uint64(k) for k in (32, 11, 58, 63, 64))
#: What a kernel gets when it may not draw (its draws are then Python's).
NO_STATE = np.zeros(0, dtype=np.uint64)


@kernel
def _high_product(a, b):
    """The high 64 bits of the 128-bit product of two uint64."""
    a_lo, a_hi = a & _LOW32, a >> _U32
    b_lo, b_hi = b & _LOW32, b >> _U32
    lolo, hilo, lohi = a_lo * b_lo, a_hi * b_lo, a_lo * b_hi
    cross = (lolo >> _U32) + (hilo & _LOW32) + lohi
    return a_hi * b_hi + (hilo >> _U32) + (cross >> _U32)


@kernel
def next_double(state):
    """numpy's `Generator.random()` for a PCG64 whose state (low, high, increment low, high)
    is `state`, which it advances in place."""
    lo, hi = state[0], state[1]
    new_lo = lo * _PCG_MULTIPLIER_LO
    new_hi = _high_product(lo, _PCG_MULTIPLIER_LO) + lo * _PCG_MULTIPLIER_HI
    new_hi += hi * _PCG_MULTIPLIER_LO
    stepped_lo = new_lo + state[2]
    carry = np.uint64(1) if stepped_lo < new_lo else np.uint64(0)
    stepped_hi = new_hi + state[3] + carry
    state[0], state[1] = stepped_lo, stepped_hi
    x = stepped_hi ^ stepped_lo
    turn = stepped_hi >> _U58
    out = (x >> turn) | (x << ((_U64 - turn) & _U63))
    return (out >> _U11) * (1.0 / 9007199254740992.0)


def generator_state(rng: np.random.Generator) -> np.ndarray:
    """A uint64 view of `rng`'s PCG64 state in numpy's memory (see the module docstring), or
    NO_STATE when kernels cannot draw from it (another bit generator, a numpy that keeps it
    otherwise, no numba)."""
    if not (COMPILED and _STREAM_OK and type(rng.bit_generator) is np.random.PCG64):
        return NO_STATE
    address = ctypes.c_void_p.from_address(rng.bit_generator.ctypes.state_address).value
    view = np.ctypeslib.as_array((ctypes.c_uint64 * 4).from_address(address))
    view.flags.writeable = True
    # The view does not keep the generator alive: the run holds both.
    return view


def _probe_stream() -> bool:
    """Whether `next_double` on `generator_state` continues numpy's own stream."""
    if not COMPILED:
        return False
    ours, theirs = np.random.default_rng(12345), np.random.default_rng(12345)
    address = ctypes.c_void_p.from_address(ours.bit_generator.ctypes.state_address).value
    view = np.ctypeslib.as_array((ctypes.c_uint64 * 4).from_address(address))
    for _ in range(8):
        if next_double(view) != theirs.random():
            return False
        if ours.random() != theirs.random():
            return False
    return True


_STREAM_OK = _probe_stream()
