"""The kernels' first compile: `compile_kernels` fills their cache before any run needs it.

numba compiles a kernel the first time it is called, in the process that calls it; a cold
cache takes about half a minute on two cores (docs/simulator.md, "Where the compilation's
time goes"). `compile_kernels` does it once, in the parent, before workers start (they then
load the machine code from the cache), says so in one line, and uses a second core: a helper
process compiles the planner's kernels and `plan` while this one compiles `follow`, for the
signature a third, short plain-Python process gives it; `execute` is compiled last, here,
loading the two from the cache.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
from pathlib import Path

import numba
import numpy as np

from trustcli.sim.draws import Draws
from trustcli.sim.engine import RunInputs, run_generator, simulate_run
from trustcli.sim.physics import PymunkShapes

__all__ = ["compile_kernels"]


#: What the helper process runs: `draws.seeded` (which `execute` calls to seed each of many
#: runs) first, then the planner's kernels and `plan`. (Its errors go nowhere, and
#: `compile_kernels` then compiles what it left here: a test checks that each name it
#: imports exists.)
HELPER = (
    "from trustcli.sim.draws import RunSeed, entropy_words, seeded\n"
    "seeded(entropy_words(RunSeed(0, (0,))))\n"
    "from trustcli.sim.precompile import _compile_apart; _compile_apart('plan')"
)
#: What the signature process runs (in plain-Python mode).
SIGNATURES = "from trustcli.sim.precompile import _write_signatures; _write_signatures()"

#: How long `compile_kernels` waits for its helper process before going on without it [s].
_HELPER_TIMEOUT_S = 600.0

#: Behaviors whose runs reach every kernel a run calls: fast with no padding (contacts,
#: pymunk), slow and careful (approaches, scans, detours), and one recorded period by period.
_WARM_UP = (
    ("speed=10.0,padding=0.1,scan_time=0.5,scan_distance=1.0", False),
    ("speed=2.0,padding=0.5,scan_time=3.0,scan_distance=0.5", False),
    ("speed=0.5,padding=2.0,scan_time=5.0,scan_distance=0.25", True),
)


def _machine() -> str:
    """What numba compiles for: the CPU it targets and its features (`compiled.target`)."""
    from trustcli.sim.compiled import target

    cpu, features = target()
    return hashlib.sha256(f"{cpu} {features}".encode()).hexdigest()[:16]


#: Whether this process has its kernels ready (compiled or loaded by `compile_kernels`): a
#: second call, and one in a worker forked after the first, then does nothing.
_READY = False


def compile_kernels(note=None) -> bool:
    """Compile the simulator's kernels into their cache (`compiled.CACHE`) unless this
    machine's are there already, saying so first through `note` ("compiling the simulator,
    first run only"), and load them into this process. Call it in the parent before workers
    start: forked workers then have them loaded, and any other loads the machine code from
    the cache instead of compiling it. Returns whether it compiled; once this process has
    them, a call does nothing and returns False.

    The two largest kernels below `mission.execute`, `plan` and `follow`, call nothing of
    each other's: with more than one core, another process (the helper) compiles the
    planner's kernels and `plan` into the cache while this one compiles `follow` (for the
    signature a short plain-Python process gives, `_write_signatures`), and `execute`,
    compiled last here, loads them from the cache."""
    from trustcli.sim import motion
    from trustcli.sim.compiled import CACHE, PURE_PYTHON

    global _READY
    if PURE_PYTHON or _READY:
        return False
    stamp = None if CACHE is None else CACHE / f"compiled-{_machine()}"
    if stamp is None:
        if note is not None:
            note("compiling the simulator (no folder takes its cache: every run compiles)")
    else:
        if stamp.exists():
            try:  # one short run loads every kernel from the cache
                _warm_up(runs=1)
                _READY = True
                return False
            except Exception as error:  # a damaged cache: numba's own unpickling errors
                _discard(CACHE)
                if note is not None:
                    note(
                        "the simulator's compiled cache could not be read"
                        f" ({type(error).__name__}): removed, compiling it again ({CACHE})"
                    )
        elif note is not None:
            note("compiling the simulator, first run only")
    helper = signer = None
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    if (cores or 1) > 1:
        helper = subprocess.Popen(
            _python(HELPER),
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        # `follow`'s signature from a third, short process that builds the shipped patrol
        # in plain Python (about a second): built here, compiled, the kernels that build it
        # would be compiled first (3-4 s before `follow` could start, on the path the wall
        # time waits on). The helper compiles them meanwhile, for the runs.
        signer = subprocess.Popen(
            _python(SIGNATURES),
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            env={**os.environ, "TRUST_PURE_PYTHON": "1"},
        )
    try:
        signatures = _read_signatures(signer) if signer is not None else None
        if signatures is not None:
            motion.follow.compile(signatures["follow"])
        else:
            _compile_apart("follow", checked=False)  # the planner's kernels: the helper's
        if helper is not None:  # whatever became of it, what it did not compile is done here
            try:
                helper.wait(timeout=_HELPER_TIMEOUT_S)
            except subprocess.TimeoutExpired:  # pragma: no cover - a helper that hangs
                helper.kill()
                helper.wait()
        _warm_up(runs=3)
    finally:
        for process in (helper, signer):
            if process is not None and process.poll() is None:
                process.kill()
                process.wait()
    if stamp is not None:
        try:
            CACHE.mkdir(parents=True, exist_ok=True)
            stamp.touch()
        except OSError:  # a cache that cannot be written: numba compiles in memory every time
            pass
    _READY = True
    return True


def _python(code: str) -> list[str]:
    """The command that runs `code` in a new Python importing the trustcli this process
    runs, whatever its working folder holds: this process's module path, and -P (no folder
    of its own first)."""
    return [sys.executable, "-P", "-c", f"import sys; sys.path[:] = {sys.path!r}\n{code}"]


def _warm_up(runs: int) -> None:
    """`runs` runs of each of the warm-up behaviors (`_WARM_UP`), which call every kernel a
    run calls, and one draw of the integers an agent draws (`SeededGenerator.integers`)."""
    from trustcli.files.shipped_files import shipped
    from trustcli.sim.draws import RunSeed, SeededGenerator
    from trustcli.sim.world import load_patrol

    SeededGenerator(RunSeed(0, (0,))).integers(2)

    patrol = load_patrol(shipped("scenarios/patrol.yaml"))
    operator = patrol.operator("speed-focused")
    for k, (behavior, record_path) in enumerate(_WARM_UP):
        chosen = patrol.scenario.space.parse_inline(behavior)
        for run in range(runs):
            simulate_run(patrol, chosen, operator, run_generator(k, run), record_path=record_path)


def _discard(folder: Path) -> None:
    """Empty the kernels' cache folder (numba then compiles and writes each kernel anew)."""
    import shutil

    shutil.rmtree(folder, ignore_errors=True)
    folder.mkdir(parents=True, exist_ok=True)


def _compile_apart(name: str, checked: bool = True) -> None:
    """Compile the kernel `name` of `mission.execute` ("plan" or "follow") into the cache,
    for the signature `execute` calls it by (`mission.passed_on`), from the shipped patrol:
    loaded with its checks, which compile the planner's kernels, unless not `checked` (the
    other process compiles them meanwhile)."""
    from trustcli.sim import mission, motion

    kernel = {"plan": mission.plan, "follow": motion.follow}[name]
    kernel.compile(_signatures(checked)[name])


def _signatures(checked: bool = False) -> dict[str, tuple]:
    """{"plan": …, "follow": …}: the numba types `mission.execute` calls each by, from the
    shipped patrol (loaded with its checks when `checked`). The same in plain-Python mode,
    where building the patrol compiles nothing (a test holds the two to each other)."""
    from trustcli.files.shipped_files import shipped
    from trustcli.sim import mission
    from trustcli.sim.world import load_patrol

    patrol = load_patrol(shipped("scenarios/patrol.yaml"), check=checked)
    behavior = patrol.scenario.space.parse_inline(_WARM_UP[0][0])
    inputs = RunInputs.of(patrol, behavior, patrol.operator("speed-focused"), False)
    draws = Draws.of(np.random.default_rng(0))
    with PymunkShapes.lent(patrol) as pym:
        passed = mission.passed_on(inputs.arrays, pym, draws.u, draws.at)
    return {name: tuple(numba.typeof(a) for a in args) for name, args in passed.items()}


def _write_signatures() -> None:
    """`_signatures()` pickled to stdout (the process `compile_kernels` starts, in
    plain-Python mode)."""
    import pickle

    sys.stdout.buffer.write(pickle.dumps(_signatures()))
    sys.stdout.buffer.flush()


def _read_signatures(process: subprocess.Popen) -> dict[str, tuple] | None:
    """What `_write_signatures` printed in `process`, or None when it did not finish well
    within the helper's time (then `follow` is compiled from a patrol built here)."""
    import pickle

    try:
        out, _ = process.communicate(timeout=_HELPER_TIMEOUT_S)
        return pickle.loads(out) if process.returncode == 0 else None
    except Exception:  # a hung, killed or garbled process: the slower way still works
        return None
