"""Shared fixtures: the shipped scenario and bases, small hand-made spaces, the simulator's
compiled kernels, work done once per test run, and the real CLI (in this process and as a
subprocess)."""

from __future__ import annotations

import contextlib
import fcntl
import io
import os
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pytest
from hypothesis import settings

from trustcli.core import (
    BehaviorSpace,
    FeedbackCategory,
    FeedbackVocabulary,
    ModifiableComponent,
    Scenario,
)
from trustcli.files import load_feedback_base, load_scenario

# No per-example deadline: on a loaded 2-core machine a 200 ms deadline fails examples that
# are merely slow, which says nothing about the law being tested.
settings.register_profile("trust", deadline=None)
settings.load_profile("trust")

ROOT = Path(__file__).resolve().parent.parent
PATROL = ROOT / "scenarios" / "patrol.yaml"
EXPERT = ROOT / "casebases" / "expert-feedback.yaml"
NOISY = ROOT / "examples" / "noisy-feedback.yaml"


# ---- the simulator's kernels -------------------------------------------------------------
#
# On a fresh clone the kernels take about a minute to compile (one core). They are compiled
# once, by a process the controlling pytest starts before its pytest-xdist workers, while
# the workers run the tests that need no simulator (pytest_collection_modifyitems puts those
# first). A test that simulates, in this process or in a `trust` it starts, asks for the
# `kernels` fixture, which waits for that process to end: it holds a lock on a file for its
# whole life, so the wait is on the lock, not on the clock. The workers then load the machine
# code from the cache instead of each compiling it.

_KERNELS = "TRUST_TESTS_KERNELS"  # the lock file's path, for the workers

_COMPILE = """
import sys
from pathlib import Path
outcome = Path(sys.argv[1])
try:
    from trustcli.sim.engine import compile_kernels
    compile_kernels()
except BaseException:
    import traceback
    outcome.write_text(traceback.format_exc())
    raise
outcome.write_text("ok")
"""


def pytest_configure(config):
    if hasattr(config, "workerinput") or _KERNELS in os.environ:
        return  # a pytest-xdist worker: its controller compiles
    folder = Path(tempfile.mkdtemp(prefix="trust-tests-kernels-"))
    lock = folder / "lock"
    with open(lock, "w") as held:
        fcntl.flock(held, fcntl.LOCK_EX)  # the child inherits the lock with the descriptor
        with open(folder / "log", "w") as log:
            process = subprocess.Popen(
                [sys.executable, "-c", _COMPILE, str(folder / "outcome")],
                stdin=subprocess.DEVNULL,
                stdout=log,
                stderr=subprocess.STDOUT,
                pass_fds=(held.fileno(),),
                cwd=ROOT,
            )
    os.environ[_KERNELS] = str(lock)
    config.stash[_compiling] = (process, folder)


_compiling = pytest.StashKey[tuple[subprocess.Popen, Path]]()


def pytest_unconfigure(config):
    started = config.stash.get(_compiling, None)
    if started is None:
        return
    process, folder = started
    if process.poll() is None:
        # No test waited for it (none needed the simulator): not worth waiting for here.
        # numba writes each cache entry whole (a temporary file, then a rename).
        process.terminate()
    process.wait()
    os.environ.pop(_KERNELS, None)
    shutil.rmtree(folder, ignore_errors=True)


@pytest.fixture(scope="session")
def kernels() -> None:
    """The simulator's kernels, compiled into their cache (waits for the compiling process)."""
    lock = os.environ.get(_KERNELS)
    if lock is None:  # this conftest's pytest_configure did not run: compile here
        from trustcli.sim.engine import compile_kernels

        compile_kernels()
        return
    with open(lock) as held:
        fcntl.flock(held, fcntl.LOCK_SH)  # granted once the compiling process has ended
    folder = Path(lock).parent
    outcome = folder / "outcome"
    said = outcome.read_text() if outcome.exists() else "it ended without saying how"
    if said != "ok":
        log = (folder / "log").read_text() if (folder / "log").exists() else ""
        pytest.fail(f"compiling the simulator's kernels failed: {said}\n{log}", pytrace=False)


def pytest_collection_modifyitems(config, items):
    """The tests that need no simulator first: pytest-xdist's workers run them while the
    kernels compile. Then the slow ones, the longest first (`SLOW_FIRST`), so that no worker is
    left running a long test alone at the end; then the rest, in file order.

    A parameter of a test can be marked `simulated` (pytest.param's marks cannot name a
    fixture): its test then asks for the kernels too."""
    for item in items:
        if item.get_closest_marker("simulated") and "kernels" not in item.fixturenames:
            item.fixturenames.append("kernels")

    def rank(item) -> tuple[int, int]:
        if "kernels" not in item.fixturenames:
            return (0, 0)
        if item.get_closest_marker("slow") is None:
            return (2, 0)
        path = item.nodeid.split("::")[0]
        return (1, SLOW_FIRST.index(path) if path in SLOW_FIRST else len(SLOW_FIRST))

    items.sort(key=rank)  # stable: file order within each rank


#: Files of slow tests, the longest (on a fresh clone) first.
SLOW_FIRST = [
    "tests/test_portable.py",  # on a fresh clone it compiles numba's generic target too
    "tests/test_terminal.py",
    "tests/evaluation/test_integrity.py",
    "tests/evaluation/test_evaluate.py",
]


# ---- work done once per test run ---------------------------------------------------------


def once(tmp_path_factory, name: str, make: Callable[[Path], None]) -> Path:
    """A folder that `make(folder)` fills once per test run, whichever pytest-xdist worker
    asks first; the others wait on a lock for it and get the same folder (a session fixture
    alone is made once per worker). Its users must not change it."""
    base = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        base = base.parent  # the run's folder, shared by its workers
    folder = base / f"once-{name}"
    with open(base / f"once-{name}.lock", "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not (folder / ".made").exists():
            shutil.rmtree(folder, ignore_errors=True)
            folder.mkdir()
            make(folder)
            (folder / ".made").touch()
    return folder


@pytest.fixture(scope="session")
def dask_cluster():
    """A local Dask cluster of two single-threaded worker processes, shared by the tests
    that only run evaluations on it (one that kills a worker makes its own)."""
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    )
    yield cluster
    cluster.close()


# ---- the scenario and bases --------------------------------------------------------------


@pytest.fixture(scope="session")
def patrol() -> Scenario:
    return load_scenario(PATROL)


@pytest.fixture(scope="session")
def world(kernels):
    """The patrol scenario with its simulated world."""
    from trustcli.sim.world import load_patrol

    return load_patrol(PATROL)


@pytest.fixture(scope="session")
def expert(patrol):
    return load_feedback_base(EXPERT, patrol)


@pytest.fixture(scope="session")
def noisy(patrol):
    return load_feedback_base(NOISY, patrol)


def make_scenario(sizes: list[int], categories: int = 3) -> Scenario:
    """A scenario with components c0, c1, … of the given sizes and categories k0, k1, …"""
    space = BehaviorSpace(
        tuple(
            ModifiableComponent(f"c{i}", tuple(float(v) for v in range(size)))
            for i, size in enumerate(sizes)
        )
    )
    vocabulary = FeedbackVocabulary(
        tuple(FeedbackCategory(f"k{j}", f"do k{j}", (f"k{j} please",)) for j in range(categories))
    )
    return Scenario("test", space, vocabulary)


# ---- the command line --------------------------------------------------------------------


@dataclass
class Result:
    code: int
    stdout: str
    stderr: str


def trust_executable() -> list[str]:
    """The installed `trust` console script beside this interpreter, else `python -m trustcli`."""
    script = Path(sys.executable).parent / "trust"
    return [str(script)] if script.exists() else [sys.executable, "-m", "trustcli"]


def run_trust(*args: str, cwd: Path | None = None, env: dict | None = None) -> Result:
    """Run the real `trust` entry point in a subprocess."""
    done = subprocess.run(
        [*trust_executable(), *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd or ROOT,
        env=None if env is None else {**os.environ, **env},
        timeout=600,  # a bound for a hung process, not a measure: a loaded machine is slow
    )
    return Result(done.returncode, done.stdout, done.stderr)


@contextlib.contextmanager
def _environment(changes: dict[str, str | None]):
    saved = {k: os.environ.get(k) for k in changes}
    try:
        for k, v in changes.items():
            os.environ.pop(k, None) if v is None else os.environ.__setitem__(k, v)
        yield
    finally:
        for k, v in saved.items():
            os.environ.pop(k, None) if v is None else os.environ.__setitem__(k, v)


def run_cli(*args, cwd: Path | None = None, env: dict | None = None) -> Result:
    """`trust ARGS` in this process: `trustcli.cli.main`, which is all the console script
    calls, with stdout and stderr captured, in `cwd` (default: the clone) with `env`'s
    variables set (None removes one).

    Not for a full `trust evaluate`: it forks a process pool, and a pytest-xdist worker runs
    threads, which a fork does not take along (one holding a lock would leave it held in the
    child). Such runs, and every test of the process itself (signals, exit codes seen by a
    shell, a terminal, the console script), use `run_trust`."""
    from trustcli.cli import main

    out, err = io.StringIO(), io.StringIO()
    with (
        contextlib.chdir(cwd or ROOT),
        _environment(env or {}),
        contextlib.redirect_stdout(out),
        contextlib.redirect_stderr(err),
    ):
        try:
            main([str(a) for a in args])
            code = 0
        except SystemExit as done:
            code = done.code if isinstance(done.code, int) else (0 if done.code is None else 1)
    return Result(code, out.getvalue(), err.getvalue())


@pytest.fixture
def trust():
    """`trust` as a subprocess."""
    return run_trust


@pytest.fixture
def cli():
    """`trust` in this process."""
    return run_cli
