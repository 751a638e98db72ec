"""Compiled kernels: one source, run by numba or, in plain-Python mode, by CPython itself.

A kernel is a plain function over floats, tuples and numpy arrays, written once in the module
of the part it computes. `kernel` compiles it with numba (`@njit`, no fastmath, so no
reassociation and no FMA contraction; `cache=True`, so a fresh process loads the machine code
from the cache folder, `_cache_folder`, instead of compiling it) and keeps the plain function
as `.py_func`. With `TRUST_PURE_PYTHON=1` in the environment `kernel` returns the function
itself, and the same source runs uncompiled: there is no second implementation to drift.

Both modes give the same bits, on every machine, because a kernel's arithmetic is IEEE-754
double arithmetic whose results the standard fixes (+ − × ÷ and sqrt, in the written order)
and the functions of `trustcli.sim.arith`, which the project computes itself from those
operations: no libm, no SIMD ufunc, no BLAS in a result's path (docs/simulator.md, "Portable
arithmetic"). The run's random numbers are a stream the kernels draw from explicitly
(`trustcli.sim.draws`: an array of uniforms and, beside it, the state of the PCG64 they are
drawn from), never hidden state. The machine code is the same on every machine of an
architecture too: the kernels are compiled for numba's generic target, not the host's CPU
(`_pin_target`).
"""

from __future__ import annotations

import functools
import hashlib
import os
import sys
import tempfile
from pathlib import Path

import numba
import numpy as np

#: Plain-Python mode: every kernel runs uncompiled (the same source).
PURE_PYTHON = bool(os.environ.get("TRUST_PURE_PYTHON"))

#: The LLVM optimisation level the kernels are compiled at (see `kernel`).
OPT_LEVEL = 1


def _pin_target() -> None:
    """Compile for numba's generic target (the architecture's baseline instructions, no
    feature of this CPU's), not for this machine's CPU: the kernels' machine code is then
    the same on every machine of an architecture, so it cannot follow the CPU, and their
    cache entries are the same on all of them. Measured with `make bench`, by turns on this
    machine kind, the generic kernels run as fast as the host's (docs/simulator.md).

    numba has one target per process: this pins it for the process, so a user's own numba
    functions compiled in it are generic too. `NUMBA_CPU_NAME` (or `NUMBA_CPU_FEATURES`)
    in the environment wins, as does a target numba set up before trustcli was imported
    (it compiled something already); the results are the same bits either way
    (tests/test_portable.py), only the cache entries differ."""
    if "NUMBA_CPU_NAME" in os.environ or "NUMBA_CPU_FEATURES" in os.environ:
        return
    from numba.core.registry import cpu_target

    if "_toplevel_target_context" in vars(cpu_target):  # set up: its target is fixed
        return
    config = numba.config
    saved = config.CPU_NAME, config.CPU_FEATURES, config.OPT
    config.CPU_NAME, config.CPU_FEATURES = "generic", ""
    # Its machine-code generator at LLVM's level 1 too (numba's default is 3; `kernel` sets
    # the optimisation passes' level the same way): about 3 s less of a cold compile's 30 in
    # the pairs measured, none beyond the noise in a noisier hour, and the kernels run as fast
    # (docs/simulator.md, "The machine-code generator at level 1"). It changes no result:
    # the generator may not fuse or reorder floating-point operations at any level without
    # fastmath, and the generic target has no FMA.
    config.OPT = type(config.OPT)(OPT_LEVEL)
    try:
        # The target machine is made now, for the generic CPU, and stays for the process.
        codegen = cpu_target.target_context.codegen()
    finally:
        config.CPU_NAME, config.CPU_FEATURES, config.OPT = saved
    # The cache's key names the CPU by reading numba's config at each look-up, and numba
    # reloads its config from the environment whenever a NUMBA_ variable changes (a user's
    # NUMBA_CACHE_DIR set later): the key would then name this host while the code is still
    # the generic one, and every kernel would be compiled again under it. The name is the
    # target machine's, fixed with it. (numba's private names: checked, so that another
    # numba's codegen made for the host is never named generic; tests/sim/test_kernels.py
    # fails when the pin does not hold.)
    if getattr(codegen, "_tm_features", None) == "" and hasattr(codegen, "_get_host_cpu_name"):
        codegen._get_host_cpu_name = lambda: "generic"


def target() -> tuple[str, str]:
    """The CPU name and features numba compiles this process's kernels for (see
    `_pin_target`): ("generic", "") unless the environment said otherwise."""
    from numba.core.registry import cpu_target

    _, name, features = cpu_target.target_context.codegen().magic_tuple()
    return name, features


if not PURE_PYTHON:
    _pin_target()

#: Cache folders not touched for this long are another version's, and removed [s].
_STALE_CACHE_S = 7 * 24 * 3600


def _cache_folder(here: Path | None = None, settings: str = "") -> Path | None:
    """Where numba keeps the compiled kernels: a folder named for the sources of every
    module in `trustcli.sim` and for `settings` (numba's, numpy's and Python's versions).

    numba checks a cached kernel against its own file only, yet a kernel's machine code
    holds the kernels it calls from other modules: after an edit of one module another's
    cache would run the old code (or fail). Keyed by all the sources, an edit anywhere
    starts a fresh cache. In the package's `__pycache__` when that can be written, else in
    the user's cache folder (`NUMBA_CACHE_DIR`, or XDG_CACHE_HOME, or ~/.cache), else in a
    folder of the user's own in the system's temporary folder; None when none can be
    written (the kernels are then compiled in memory, in every process). Sibling folders
    untouched for a week are removed.
    """
    here = Path(__file__).resolve().parent if here is None else here
    digest = hashlib.sha256(settings.encode())
    for source in sorted(here.glob("*.py")):
        digest.update(source.name.encode() + b"\0" + source.read_bytes())
    name = f"numba-{digest.hexdigest()[:16]}"
    user = os.environ.get("NUMBA_CACHE_DIR") or os.environ.get("XDG_CACHE_HOME")
    uid = os.getuid() if hasattr(os, "getuid") else "user"
    candidates = [
        here / "__pycache__" / name,
        (Path(user) if user else Path.home() / ".cache") / "trustcli" / name,
        # A shared install with HOME not writable: a folder of this user's own in /tmp.
        Path(tempfile.gettempdir()) / f"trustcli-{uid}" / name,
    ]
    for folder in candidates:
        if _writable(folder):
            _prune(folder)
            return folder
    return None


def _writable(folder: Path) -> bool:
    """Whether `folder` exists or can be made, and takes a new file (asked of the file
    system: permission bits do not tell about read-only mounts or what root may do)."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".probe-"):
            return True
    except OSError:
        return False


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


#: The kernels' cache folder (see `_cache_folder`).
CACHE = _cache_folder(
    settings=f"numba {numba.__version__} numpy {np.__version__} python {sys.version}"
)

#: Every kernel, by name (for `warm` and the tests that hold each to its oracle).
KERNELS: dict[str, object] = {}


def kernel(function=None, *, inline: bool = False, wrapping: bool = False):
    """`function` compiled in nopython mode (no fastmath, cached on disk in `CACHE`), or
    `function` itself in plain-Python mode. The plain function stays reachable as
    `.py_func` either way.

    numpy's error model: a division is compiled without a check for zero (Python's model
    adds one to every division, and the code to raise ZeroDivisionError, which makes the
    kernels slower to compile). No kernel divides by zero; plain-Python mode would raise if
    one did, and the tests hold the two modes to the same records.

    `inline=True` (`@kernel(inline=True)`), for a kernel with one caller: its body is
    compiled into its caller's (numba's `inline="always"`) instead of as a function of its
    own. numba links a called kernel's code into its caller and optimises and translates it
    there again, so each level of a deep call tree repeats the work of all below it; a
    kernel inlined into its only caller spares one level. Called from Python (a test) it is
    compiled on its own, as any kernel.

    `wrapping=True`, for a kernel whose uint64 arithmetic wraps modulo 2**64 on purpose (the
    generator of `draws`): compiled, it wraps as machine integers do; in plain-Python mode
    numpy's scalars wrap too, and it runs with numpy's overflow warning silenced."""
    if function is None:
        return lambda f: kernel(f, inline=inline, wrapping=wrapping)
    if PURE_PYTHON:
        plain = function
        if wrapping:

            @functools.wraps(function)
            def plain(*args):
                with np.errstate(over="ignore"):
                    return function(*args)

        plain.py_func = plain
        KERNELS[f"{function.__module__}.{function.__name__}"] = plain
        return plain
    # numba takes the cache folder when a function is decorated: set for ours alone, so
    # other libraries' cached functions (and a user's NUMBA_CACHE_DIR for them) are as
    # they were.
    saved, numba.config.CACHE_DIR = numba.config.CACHE_DIR, str(CACHE)
    try:
        compiled = numba.njit(
            cache=CACHE is not None,  # no folder takes a file: compiled in memory each time
            fastmath=False,
            error_model="numpy",
            # No C-callable wrapper: numba makes one per kernel by default (for first-class
            # function use, which no kernel has), and every caller links it in and translates
            # it again; without them a cold compile spends about a tenth less CPU.
            no_cfunc_wrapper=True,
            inline="always" if inline else "never",
        )(function)
    finally:
        numba.config.CACHE_DIR = saved
    # A kernel called from another with a constant (an event's type, a flag) would be
    # compiled once per constant's value (numba types a constant as its literal): typed by
    # the constants' types instead, it is compiled once.
    template = compiled.get_call_template

    def get_call_template(args, kws):
        return template(
            tuple(numba.core.types.unliteral(a) for a in args),
            {k: numba.core.types.unliteral(v) for k, v in kws.items()},
        )

    compiled.get_call_template = get_call_template
    # LLVM's optimisation passes at level 1 for our kernels (numba's default is 3): the
    # kernels run as fast (bench's run_ms_run_kernel, measured both ways) and compile in
    # less time. The level changes no result: without fastmath no pass may reorder or fuse
    # floating-point operations, and the tests hold compiled runs to plain-Python ones.
    # The machine-code generator keeps numba's own level.
    compile_ = compiled.compile

    def compile(sig):
        saved, numba.config.OPT = numba.config.OPT, type(numba.config.OPT)(OPT_LEVEL)
        try:
            return compile_(sig)
        finally:
            numba.config.OPT = saved

    compiled.compile = compile
    KERNELS[f"{function.__module__}.{function.__name__}"] = compiled
    return compiled
