"""The simulator's kernels: one source, the same bits compiled and in plain Python, and on
every machine.

A kernel is written once (`trustcli.sim.compiled.kernel`); plain-Python mode
(`TRUST_PURE_PYTHON=1`) runs that same source uncompiled, and whole runs must come out byte
for byte the same. The geometry kernels are held to the numpy oracles of tests/sim/oracle.py
and to pymunk; the run's draws to numpy's own stream; and the rule that nothing in a run's
path is the machine's own arithmetic (libm, BLAS, SIMD ufuncs) is checked in the source.
"""

from __future__ import annotations

import ast
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from trustcli.sim import compiled, draws, mission
from trustcli.sim.engine import run_generator, simulate_run

pytestmark = pytest.mark.usefixtures("kernels")

ROOT = Path(__file__).resolve().parents[2]
SIM = ROOT / "trustcli" / "sim"


def _runs_script(cases, record_path=False) -> str:
    return (
        "import json, sys\n"
        "from trustcli.sim.world import load_patrol\n"
        "from trustcli.sim.engine import run_generator, simulate_run\n"
        "from trustcli.sim import compiled\n"
        f"patrol = load_patrol({str(ROOT / 'scenarios' / 'patrol.yaml')!r})\n"
        f"for b, op, seed, run in {cases!r}:\n"
        "    r = simulate_run(patrol, patrol.scenario.space.parse_inline(b),\n"
        "                     patrol.operator(op), run_generator(seed, run),\n"
        f"                     record_path={record_path})\n"
        "    print(json.dumps(r.record()))\n"
        "print(json.dumps({'pure': compiled.PURE_PYTHON}))\n"
    )


def _cases(world, count: int, runs: int, seed: int = 11):
    rng = np.random.default_rng(seed)
    space = world.scenario.space
    behaviors = [
        "speed=10.0,padding=0.1,scan_time=0.5,scan_distance=1.0",
        "speed=8.0,padding=0.1,scan_time=2.0,scan_distance=0.25",
        "speed=0.5,padding=2.0,scan_time=5.0,scan_distance=0.25",
    ]
    behaviors += [
        ",".join(f"{k}={v}" for k, v in space.random_behavior(rng).as_dict().items())
        for _ in range(count)
    ]
    return [
        (b, ("speed-focused", "detection-focused")[k % 2], 30 + k, run)
        for k, b in enumerate(behaviors)
        for run in range(runs)
    ]


def _records(world, cases, record_path=False) -> list[str]:
    space = world.scenario.space
    return [
        json.dumps(
            simulate_run(
                world, space.parse_inline(b), world.operator(op), run_generator(seed, run),
                record_path=record_path,
            ).record()
        )
        for b, op, seed, run in cases
    ]  # fmt: skip


@pytest.mark.skipif(compiled.PURE_PYTHON, reason="the suite itself runs in plain Python")
def test_runs_compiled_are_runs_in_plain_python(world):
    """Whole runs, compiled here and in plain Python in a subprocess: the same records, byte
    for byte, over behaviors that touch things (fast, no padding), crawl past them, detour
    and scan."""
    cases = _cases(world, 9, 4)
    env = {**os.environ, "TRUST_PURE_PYTHON": "1"}
    done = subprocess.run(
        [sys.executable, "-c", _runs_script(cases)],
        capture_output=True, text=True, env=env, cwd=ROOT, timeout=900, check=True,
    )  # fmt: skip
    *pure, flag = done.stdout.splitlines()
    assert json.loads(flag) == {"pure": True}
    ours = _records(world, cases)
    assert any('"contact"' in r for r in ours) and any('"detected"' in r for r in ours)
    assert ours == pure


def test_a_recorded_path_changes_nothing_else(world):
    """`simulate --path` and the study's live runs record every control period's end: the
    controller then stops after each period, and the run is the same run."""
    cases = _cases(world, 6, 3, seed=12)
    assert _records(world, cases, record_path=True) == _records(world, cases)
    b, op, seed, run = cases[0]
    result = simulate_run(
        world, world.scenario.space.parse_inline(b), world.operator(op),
        run_generator(seed, run), record_path=True,
    )  # fmt: skip
    assert result.path.shape[1] == 3 and len(result.path) > 10
    assert np.all(np.diff(result.path[:, 0]) >= 0)  # time goes forward


def test_a_run_stopped_short_comes_out_as_it_would_have_at_once(world, monkeypatch):
    """A run that runs out of draws or of room in its log stops and is run again from its
    start, with more (and with a fresh pymunk space: one it stepped keeps contacts cached):
    with a few draws and log rows at a time, every run restarts many times, and each comes
    out byte for byte as with plenty, contacts included."""
    from trustcli.sim import draws as draws_module
    from trustcli.sim import engine

    cases = _cases(world, 6, 3, seed=13)
    plenty = _records(world, cases)
    monkeypatch.setattr(draws_module, "CHUNK", 8)
    monkeypatch.setattr(engine, "_LOG_ROWS", 2)
    assert _records(world, cases) == plenty
    assert any('"contact"' in r for r in plenty)


def test_the_draws_are_numpys_stream_whatever_the_chunks():
    """The run's uniforms are `Generator.random`'s doubles in order, however they are drawn:
    from a numpy generator (PCG64, continued in the kernels; another, drawn by numpy), or
    from the run's seed (PCG64 seeded in a kernel), which leaves a PCG64 generator where
    the run stopped drawing."""

    def seeded():
        return np.random.default_rng(np.random.SeedSequence(5, spawn_key=(1, 2)))

    def mersenne():
        return np.random.Generator(np.random.MT19937(5))

    for rng, again in (
        (np.random.default_rng(5), lambda: np.random.default_rng(5)),
        (mersenne(), mersenne),
        (draws.RunSeed(5, (1, 2)), seeded),
    ):
        ours = draws.Draws.of(rng)
        taken = [ours.uniform() for _ in range(300)]
        ours.reserve(3000)
        taken += [ours.uniform() for _ in range(2700)]
        assert taken == again().random(3000).tolist()
    generator = np.random.default_rng(7)
    ours = draws.Draws.of(generator)
    ours.reserve(10)
    ours.leave()
    assert generator.random() == np.random.default_rng(7).random(int(ours.at[draws.FILLED]) + 1)[-1]
    pairs = draws.Draws.of(np.random.default_rng(6))
    u = np.random.default_rng(6).random(4)
    assert pairs.normals() == draws.normal_pair(u[0], u[1])
    assert draws.choose(0.0, 6) == 0 and draws.choose(1 - 2**-53, 6) == 5


def test_detours_go_round_the_objects_and_clear_of_the_statics(world):
    """`around_objects` over random paths past found objects: detours are made, each point
    they add lies on an octagon about the object at least its radius plus the margin out,
    and the legs of a detour clear the object's own octagon."""
    from tests.sim import oracle
    from trustcli.sim.planner import Polygons, circle_polygon

    rng = np.random.default_rng(5)
    statics = world.planner_for(mission.DETOUR_MARGIN_M).obstacles.packed
    made = 0
    for _ in range(200):
        path = [rng.uniform(2, 88, 2)]
        for _ in range(int(rng.integers(1, 4))):
            path.append(path[-1] + rng.uniform(-8, 8, 2))
        path = np.array(path)
        k = int(rng.integers(len(path) - 1))
        centre = path[k] + (path[k + 1] - path[k]) * rng.uniform() + rng.normal(0, 0.4, 2)
        radius = 0.3 + world.robot.radius_m
        way = mission.around_objects(path, centre[None], np.array([radius]), statics)
        made += len(way) > len(path)
        if np.hypot(*(path[0] - centre)) < radius + 0.5:
            continue  # starting inside: it backs out first
        added = np.array([q for q in way.tolist() if q not in path.tolist()]).reshape(-1, 2)
        if len(added):
            reach = np.hypot(*(added - centre).T)
            assert (reach >= radius + mission.DETOUR_MARGIN_M - 1e-9).all()
            inner = Polygons([circle_polygon(*centre, radius)])
            legs = np.vstack([way[:-1], way[1:]]).reshape(2, -1, 2)
            on_detour = [k for k in range(len(way) - 1) if way[k].tolist() in added.tolist()]
            assert not oracle.blocks(inner, legs[0][on_detour], legs[1][on_detour]).any()
    assert made > 40


def _calls(tree: ast.AST) -> set[str]:
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name):
            names.add(f"{node.value.id}.{node.attr}")
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Pow | ast.MatMult):
            names.add(type(node.op).__name__)
    return names


#: What may not appear in trustcli/sim: the machine's own arithmetic, whose last bit (and so
#: a run) can change from one CPU to another (docs/simulator.md, "Portable arithmetic").
FORBIDDEN = {
    *(f"math.{f}" for f in ("exp", "log", "sin", "cos", "tan", "atan", "atan2", "acos",
                             "asin", "hypot", "dist", "pow", "expm1", "log1p")),
    *(f"np.{f}" for f in ("exp", "log", "sin", "cos", "tan", "arctan2", "hypot", "dot",
                           "einsum", "matmul", "power")),
    "np.linalg", "Pow", "MatMult",
}  # fmt: skip


@pytest.mark.parametrize("source", sorted(SIM.glob("*.py")), ids=lambda p: p.name)
def test_no_machine_dependent_arithmetic_in_the_simulator(source):
    """The source of every simulator module: no libm function, no BLAS product, no numpy
    ufunc that has CPU-specific variants, no `**` (CPython's calls libm's pow), no second
    implementation switched by a flag, no rounding probe."""
    text = source.read_text()
    used = _calls(ast.parse(text)) & FORBIDDEN
    assert not used, f"{source.name} uses {sorted(used)}"
    assert "COMPILED" not in text and "FUSED" not in text


def test_every_kernel_runs_as_plain_python_too():
    """Each kernel's plain function is there, and is the very source numba compiles."""
    assert len(compiled.KERNELS) > 30
    for name, function in compiled.KERNELS.items():
        assert callable(function.py_func), name


_TARGET = (
    "import os, sys\n"
    "import numba\n"
    "if sys.argv[1] == 'numba-first':\n"
    "    numba.njit(lambda x: x)(1)\n"
    "from trustcli.sim import compiled\n"
    "if sys.argv[1] == 'then-a-numba-variable':\n"
    "    os.environ['NUMBA_CACHE_DIR'] = sys.argv[2]  # numba reloads its config at a compile\n"
    "    numba.njit(lambda x: x)(1)\n"
    "print(*compiled.target())\n"
)


def _target(*how: str, **env: str) -> list[str]:
    clean = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_CPU", "TRUST_PURE"))}
    done = subprocess.run(
        [sys.executable, "-c", _TARGET, *(how or ["plain"])],
        capture_output=True, text=True, env={**clean, **env}, timeout=120,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    return done.stdout.split()


def test_the_kernels_are_compiled_for_the_generic_target_unless_told_otherwise(tmp_path):
    """The same machine code on every machine of an architecture (`compiled._pin_target`):
    numba's generic CPU with no feature of this one's, whatever this CPU is. A CPU named in
    NUMBA_CPU_NAME wins, and so does a target numba set up before trustcli was imported (it
    cannot be changed then: the process keeps the host's)."""
    import llvmlite.binding as ll

    host = ll.get_host_cpu_name()
    assert _target() == ["generic"]  # the name, and no features
    # A NUMBA_ variable set later changes neither the code nor the cache's key for it (the
    # key once named the host then, and every kernel was compiled again under it).
    assert _target("then-a-numba-variable", str(tmp_path)) == ["generic"]
    assert _target(NUMBA_CPU_NAME=host)[0] == host
    assert _target("numba-first")[0] == host
    if not compiled.PURE_PYTHON:
        assert compiled.target() == ("generic", "")


def test_the_kernel_cache_is_named_for_every_source_of_the_simulator(tmp_path, monkeypatch):
    """numba checks a cached kernel against its own file only, though its machine code holds
    the kernels it calls from other modules: the cache folder is named for all the sources,
    so an edit of any module starts a fresh one; without a writable package folder it is the
    user's cache folder, then a temporary one, then none."""
    sim = tmp_path / "sim"
    sim.mkdir()
    (sim / "a.py").write_text("x = 1\n")
    (sim / "b.py").write_text("y = 2\n")
    first = compiled._cache_folder(sim)
    assert first.parent == sim / "__pycache__" and first.name.startswith("numba-")
    assert compiled._cache_folder(sim) == first
    (sim / "b.py").write_text("y = 3\n")  # an edit of another module than a kernel's own
    second = compiled._cache_folder(sim)
    assert second != first
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "user"))
    writable = compiled._writable
    refused: set = {sim / "__pycache__" / second.name}
    monkeypatch.setattr(compiled, "_writable", lambda f: f not in refused and writable(f))
    assert compiled._cache_folder(sim) == tmp_path / "user" / "trustcli" / second.name
    # Neither the package's folder nor the user's (a shared install, HOME read-only): a
    # folder of the user's own in the temporary folder; and with none at all, no cache.
    refused.add(tmp_path / "user" / "trustcli" / second.name)
    third = compiled._cache_folder(sim)
    assert third.parent.parent == Path(compiled.tempfile.gettempdir()) and third.name == second.name
    monkeypatch.setattr(compiled, "_writable", lambda f: False)
    assert compiled._cache_folder(sim) is None


@pytest.mark.skipif(compiled.PURE_PYTHON, reason="nothing is compiled in plain Python")
def test_plan_and_follow_are_compiled_apart_for_the_signatures_execute_calls(world):
    """`compile_kernels` compiles `plan` in another process, and `follow` before `execute`,
    for the signatures `mission.passed_on` gives: `execute` must call them by those very
    signatures, or it would compile each a second time (the cache then holds two)."""
    import numba

    from trustcli.sim import motion
    from trustcli.sim.engine import RunInputs
    from trustcli.sim.physics import PymunkShapes
    from trustcli.sim.precompile import compile_kernels

    compile_kernels()
    b = world.scenario.space.parse_inline("speed=10.0,padding=0.1,scan_time=0.5,scan_distance=1.0")
    inputs = RunInputs.of(world, b, world.operator("speed-focused"), False)
    u, at = np.zeros(8), np.zeros(1, dtype=np.int64)
    with PymunkShapes.lent(world) as pym:
        passed = mission.passed_on(inputs.arrays, pym, u, at)
    for name, function in (("plan", mission.plan), ("follow", motion.follow)):
        machine = function.targetctx.codegen().magic_tuple()
        cached = [sig for sig, target, _ in function._cache._cache_file._load_index()
                  if target == machine]  # fmt: skip
        assert cached == [tuple(numba.typeof(a) for a in passed[name])], name


@pytest.mark.skipif(compiled.PURE_PYTHON, reason="nothing is compiled in plain Python")
def test_the_signatures_from_plain_python_are_those_of_the_compiled_world(world):
    """`compile_kernels` compiles `follow` for the signature a plain-Python process gives
    (`precompile._write_signatures`: the patrol built without compiling what builds it): it must
    be the one this process's compiled world gives, for `plan` too."""
    import pickle

    from trustcli.sim import precompile

    done = subprocess.run(
        precompile._python(
            "from trustcli.sim.precompile import _write_signatures; _write_signatures()"
        ),
        capture_output=True, env={**os.environ, "TRUST_PURE_PYTHON": "1"}, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr.decode()[-2000:]
    assert pickle.loads(done.stdout) == precompile._signatures()


def test_a_lost_signature_process_falls_back_to_the_world_built_here(monkeypatch):
    """A signature process that fails (or prints what does not unpickle) is no signature:
    `follow` is then compiled from a patrol built in this process, as before."""
    from trustcli.sim import precompile

    for code in ("raise SystemExit(3)", "print('no pickle')"):
        process = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE)
        assert precompile._read_signatures(process) is None, code


def test_a_damaged_kernel_cache_is_removed_and_compiled_again(tmp_path, monkeypatch):
    """numba's own loading of a cache entry emptied, truncated or with flipped bytes fails
    with EOFError or UnpicklingError (seen by hand: `trust simulate` then repaired each and
    gave the same records); compile_kernels tries the cache with one short run and, when it
    fails, empties the folder, says so in one line, and compiles afresh."""
    from trustcli.sim import precompile

    cache = tmp_path / "numba-cache"
    cache.mkdir()
    (cache / f"compiled-{precompile._machine()}").touch()
    (cache / "mission.execute-1.py311.nbi").write_bytes(b"")
    monkeypatch.setattr(compiled, "CACHE", cache)
    monkeypatch.setattr(compiled, "PURE_PYTHON", False)
    monkeypatch.setattr(precompile, "_READY", False)  # as in a process that has none loaded
    tried = []

    def warm_up(runs):
        tried.append(runs)
        if len(tried) == 1:
            raise EOFError("Ran out of input")

    monkeypatch.setattr(precompile, "_warm_up", warm_up)
    monkeypatch.setattr(precompile, "_compile_apart", lambda name, checked=True: None)
    monkeypatch.setattr(precompile.os, "sched_getaffinity", lambda pid: {0}, raising=False)
    notes = []
    assert precompile.compile_kernels(note=notes.append) is True
    assert notes == [
        "the simulator's compiled cache could not be read (EOFError): removed, compiling it"
        f" again ({cache})"
    ]
    assert tried == [1, 3] and not (cache / "mission.execute-1.py311.nbi").exists()
    assert (cache / f"compiled-{precompile._machine()}").exists()  # compiled, stamped again


def test_kernels_made_ready_once_are_not_made_ready_again(tmp_path, monkeypatch):
    """A process calls `compile_kernels` once per pool it starts (`executor_for`) besides the
    command line's own call: after the first, a call neither runs nor compiles anything."""
    from trustcli.sim import precompile

    def reached(*args, **kwargs):
        raise AssertionError("the kernels were made ready a second time")

    monkeypatch.setattr(compiled, "PURE_PYTHON", False)
    # Were the memo lost, the failed warm-up would read as a damaged cache: this one's.
    monkeypatch.setattr(compiled, "CACHE", tmp_path)
    monkeypatch.setattr(precompile, "_discard", reached)
    monkeypatch.setattr(precompile, "_READY", True)
    monkeypatch.setattr(precompile, "_warm_up", reached)
    monkeypatch.setattr(precompile, "_compile_apart", reached)
    assert precompile.compile_kernels(note=reached) is False


@pytest.mark.parametrize("code", ["HELPER", "SIGNATURES"])
def test_what_the_compile_processes_import_is_there(code):
    """The helper's and the signature process's errors go nowhere (`compile_kernels` then
    compiles what they left, more slowly): each name their code imports must exist, or a
    moved function would only make the first compile slower, silently."""
    import ast
    import importlib

    from trustcli.sim import precompile

    for node in ast.walk(ast.parse(getattr(precompile, code))):
        if isinstance(node, ast.ImportFrom):
            module = importlib.import_module(node.module)
            for alias in node.names:
                assert hasattr(module, alias.name), f"{node.module}.{alias.name}"
