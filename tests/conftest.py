"""Shared fixtures: the shipped scenario and bases, small hand-made spaces, the simulator's
compiled kernels, work done once per test run, and the real CLI (in this process and as a
subprocess)."""

from __future__ import annotations

import contextlib
import fcntl
import io
import json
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

from tests.commands import build_commands_once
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
# the workers run the tests that need no simulator (pytest_collection_modifyitems hands
# those out first). A test that simulates, in this process or in a `trust` it starts, asks
# for the `kernels` fixture (a module: `pytestmark = pytest.mark.usefixtures("kernels")`; a
# parameter: the `simulated` mark), which waits for that process to end: it holds a lock on
# a file for its whole life, so the wait is on the lock, not on the clock. The workers then
# load the machine code from the cache instead of each compiling it. A test that forgets to
# ask is not wrong, only slow on a fresh clone: it compiles what it runs itself.

_KERNELS = "TRUST_TESTS_KERNELS"  # the lock file's path, for the workers

_COMPILE = """
import sys
from pathlib import Path
outcome = Path(sys.argv[1])
try:
    from trustcli.sim.precompile import compile_kernels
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
        from trustcli.sim.precompile import compile_kernels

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
    """The order the tests are handed out in (pytest-xdist follows it):

    1. The tests that need no simulator: the workers run them while the kernels compile.
    2. The slow ones, longest first (`SLOW_FIRST`), so that no worker is left running a long
       test alone at the end.
    3. The rest, in file order.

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


#: Files of slow tests, the longest first (CPU on a fresh clone, docs/development.md:
#: README.md's console blocks about 30 s of one core; the portable run in plain Python 24 s;
#: the Dask tests up to 12 s each; the regular install 13 s).
SLOW_FIRST = [
    "tests/test_docs_console.py",
    "tests/test_portable.py",
    "tests/evaluation/test_integrity.py",
    "tests/test_terminal.py",
    "tests/core/test_estimators_comparison.py",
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
def dask_cluster(request):
    """A local Dask cluster of two single-threaded worker processes, shared by the tests
    that run evaluations on it, and by the one that kills a worker mid-run (the worker's
    nanny starts it again: the cluster still runs evaluations, which is all the others ask
    of it). Its users are marked `xdist_group("dask")`, so that they run on one
    pytest-xdist worker and it is made once; it is closed after the last of them
    (`pytest_runtest_teardown`)."""
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
    )
    _dask["users"] = {
        item.nodeid for item in request.session.items if "dask_cluster" in item.fixturenames
    }
    _dask["cluster"] = cluster
    yield cluster
    _close_dask_cluster()


#: The shared cluster, while it is open, and the tests of this process yet to use it.
_dask: dict = {}


def _close_dask_cluster() -> None:
    cluster = _dask.pop("cluster", None)
    if cluster is not None:
        cluster.close()


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_teardown(item, nextitem):
    """Close the shared Dask cluster once the last of its users in this process is done,
    rather than at the end of the session: idle, its scheduler and two workers with their
    nannies still spend some 6 s of CPU a minute on heartbeats, minutes of which would be
    taken from the tests that run after them. (Its users are one xdist group, so all of them
    run in the process that made it; one sent elsewhere would only keep it open to the end.)"""
    yield
    users = _dask.get("users")
    if users is not None and "cluster" in _dask:
        users.discard(item.nodeid)
        if not users:
            _close_dask_cluster()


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

build_commands_once()  # typer's click command built once per process (tests/commands.py)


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


def refused(capsys, *args) -> str:
    """`trust ARGS` in this process, which must refuse them: exit 2 and one line on stderr,
    returned."""
    from trustcli.cli import main

    with pytest.raises(SystemExit) as done:
        main([str(a) for a in args])
    err = capsys.readouterr().err
    assert done.value.code == 2 and err.count("\n") == 1, err
    return err


def run_cli(*args, cwd: Path | None = None, env: dict | None = None) -> Result:
    """`trust ARGS` in this process: `trustcli.cli.main`, which is all the console script
    calls, with stdout and stderr captured, in `cwd` (default: the clone) with `env`'s
    variables set (None removes one).

    Not for a full `trust evaluate`: it forks a process pool, and a pytest-xdist worker runs
    threads, which a fork does not take along (one holding a lock would leave it held in the
    child). Such runs use `run_served`; every test of the process itself (signals, exit codes
    seen by a shell, a terminal, the console script) `run_trust`."""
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


_SERVE = """
import contextlib, io, json, os, sys, threading
replies = os.fdopen(os.dup(1), "w")
os.dup2(os.open(os.devnull, os.O_WRONLY), 1)  # whatever else writes to fd 1 goes nowhere
from tests.commands import build_commands_once
build_commands_once()
from trustcli.cli import main
import trustcli.evaluation.run, trustcli.render, trustcli.report  # what evaluate imports
for line in sys.stdin:
    args, cwd, env = json.loads(line)
    saved = dict(os.environ)
    for k, v in env.items():
        os.environ.pop(k, None) if v is None else os.environ.__setitem__(k, v)
    out, err = io.StringIO(), io.StringIO()
    with contextlib.chdir(cwd), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            main(args)
            code = 0
        except SystemExit as done:
            code = done.code if isinstance(done.code, int) else (0 if done.code is None else 1)
    os.environ.clear()
    os.environ.update(saved)
    reply = [code, out.getvalue(), err.getvalue(), threading.active_count()]
    replies.write(json.dumps(reply) + "\\n")
    replies.flush()
"""


class Served:
    """`trust` commands run one after another by one Python process (`trustcli.cli.main`),
    kept for a pytest-xdist worker's whole run: a full `trust evaluate` without a process's
    start (its imports, two seconds of CPU) each time, and forked, as from the console
    script, from a process with no other thread (a process left with one after a command is
    replaced before the next). For what a fresh process is tested for (signals, exit codes
    seen by a shell, an environment of its own at start, a Dask client), use `run_trust`."""

    def __init__(self):
        self.process: subprocess.Popen | None = None

    def __call__(self, *args, cwd: Path | None = None, env: dict | None = None) -> Result:
        if self.process is None or self.process.poll() is not None:
            self.process = subprocess.Popen(
                [sys.executable, "-c", _SERVE],
                stdin=subprocess.PIPE,
                stdout=subprocess.PIPE,
                text=True,
                cwd=ROOT,
            )
        request = [[str(a) for a in args], str(cwd or ROOT), env or {}]
        self.process.stdin.write(json.dumps(request) + "\n")
        self.process.stdin.flush()
        line = self.process.stdout.readline()
        if not line:
            self.process.wait()
            raise RuntimeError(f"the served trust process ended (exit {self.process.returncode})")
        code, out, err, threads = json.loads(line)
        if threads > 1:
            self.close()
        return Result(code, out, err)

    def close(self) -> None:
        if self.process is not None:
            self.process.stdin.close()
            self.process.wait()
            self.process = None


_served = Served()


def run_served(*args, cwd: Path | None = None, env: dict | None = None) -> Result:
    """`trust ARGS` by this worker's served process (`Served`)."""
    return _served(*args, cwd=cwd, env=env)


def pytest_sessionfinish(session):
    _served.close()


@pytest.fixture
def trust():
    """`trust` as a subprocess."""
    return run_trust


@pytest.fixture
def served():
    """`trust` by this worker's served process."""
    return run_served


@pytest.fixture
def cli():
    """`trust` in this process."""
    return run_cli
