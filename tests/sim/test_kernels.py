"""The compiled kernels against what they replace, bit for bit.

Two kinds of check: each kernel against the Python or numpy code it stands in for (and its
own plain-Python twin, `.py_func`), and whole runs with numba against whole runs without it
(`TRUST_PURE_PYTHON=1` in a subprocess). The arithmetic the compiled code could get wrong
(CPython's `hypot` and `x ** 2`, numpy's fused BLAS products, numpy's PCG64 stream) has its
own tests, with inputs where the naive alternative gives other bits, so each can fail.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from trustcli.sim import compiled, mission, motion, planner
from trustcli.sim.compiled import dot2, hypot, matmul2, next_double, square
from trustcli.sim.engine import run_generator, simulate_run

needs_numba = pytest.mark.skipif(not compiled.COMPILED, reason="numba is not installed")
ROOT = Path(__file__).resolve().parents[2]


def awkward_floats(rng: np.random.Generator, n: int) -> list[float]:
    """Floats of every magnitude and sign, with zeros, tiny and huge ones among them (normal
    floats: below 2**-1022 CPython 3.11 rescales otherwise, and no simulated length is so
    small)."""
    values = rng.uniform(-10, 10, n) * 10.0 ** rng.integers(-12, 12, n)
    values[::17] = 0.0
    values[1::23] = rng.uniform(-1, 1, len(values[1::23])) * 1e-300
    values[2::29] = rng.uniform(-1, 1, len(values[2::29])) * 1e300
    return values.tolist()


@needs_numba
def test_hypot_is_cpythons_not_libms():
    rng = np.random.default_rng(1)
    xs, ys = awkward_floats(rng, 200_000), awkward_floats(rng, 200_000)
    differ_from_libm = 0
    for x, y in zip(xs, ys):
        assert hypot(x, y) == math.hypot(x, y), (x, y)
        differ_from_libm += float(np.hypot(x, y)) != math.hypot(x, y)
    assert differ_from_libm > 100  # libm's hypot would have failed this test
    for x, y in ((math.inf, 1.0), (1.0, -math.inf), (0.0, -0.0), (3e-308, -3e-308)):
        assert hypot(x, y) == math.hypot(x, y)
    assert math.isnan(hypot(math.nan, 1.0))


@needs_numba
def test_square_is_cpythons_pow_not_a_product():
    rng = np.random.default_rng(2)
    not_a_product = 0
    for x in awkward_floats(rng, 300_000):
        if abs(x) > 1e150:
            continue  # CPython raises OverflowError there
        assert square(x) == x**2, x
        not_a_product += x**2 != x * x
    assert not_a_product > 50  # x * x would have failed this test


@needs_numba
def test_dot2_rounds_as_numpys_blas():
    rng = np.random.default_rng(3)
    pairs = rng.uniform(-5, 5, (20_000, 2)).tolist()
    for x, y in pairs:
        assert math.sqrt(dot2(x, x, y, y)) == float(np.linalg.norm((x, y)))
    a, b = rng.uniform(-5, 5, (64, 2)), rng.uniform(-1, 1, (64, 2))
    product = a @ b.T
    for i in range(64):
        for j in range(64):
            assert matmul2(a[i, 0], b[j, 0], a[i, 1], b[j, 1]) == product[i, j]


@needs_numba
def test_kernel_draws_continue_numpys_own_stream():
    """Uniforms drawn in a kernel, then by numpy, then normals in a block, in turn: the same
    numbers as numpy alone, and numpy carries on from where the kernel stopped."""
    ours, numpys = run_generator(7, 3), run_generator(7, 3)
    state = compiled.generator_state(ours)
    assert len(state) == 4
    for k in range(300):
        for _ in range(k % 5):
            assert next_double(state) == numpys.random()
        assert ours.random() == numpys.random()
        if k % 7 == 0:
            np.testing.assert_array_equal(ours.standard_normal(256), numpys.standard_normal(256))


def test_no_state_for_another_bit_generator():
    rng = np.random.Generator(np.random.MT19937(1))
    assert len(compiled.generator_state(rng)) == 0


@needs_numba
@pytest.mark.parametrize("padding", [0.1, 0.5, 2.0, mission.DETOUR_MARGIN_M])
def test_plan_kernel_is_the_numpy_planner(world, padding, monkeypatch):
    graph = world.planner_for(padding)
    rng = np.random.default_rng(int(padding * 100))
    w, h = world.world.size
    queries = []
    for k in range(400):
        start = tuple(graph.nodes[rng.integers(len(graph.nodes))]) if k % 3 == 0 else None
        start = start or tuple(rng.uniform(0, w, 2))
        goal = world.world.goal if k % 2 else tuple(rng.uniform(0, h, 2))
        queries.append((start, goal))
    compiled_paths = [graph.plan(s, g) for s, g in queries]
    monkeypatch.setattr(planner, "COMPILED", False)
    numpy_paths = [graph.plan(s, g) for s, g in queries]
    assert sum(p is None for p in numpy_paths) < len(queries)
    for ours, theirs in zip(compiled_paths, numpy_paths):
        if theirs is None:
            assert ours is None
        else:
            assert ours == [tuple(map(float, q)) for q in theirs]
    # The kernel's plain-Python twin, on a few of them.
    for s, g in queries[:20]:
        packed = graph.obstacles.packed, graph.cores.packed
        args = (*s, *g, graph._bounds, graph.nodes, graph._to_before, graph._to_after)
        twin = planner.plan_corners.py_func(*args, graph.dist, graph._hop64, *packed)
        np.testing.assert_array_equal(
            twin, planner.plan_corners(*args, graph.dist, graph._hop64, *packed)
        )
    # With the goal's costs remembered (as for the route, whose goal every run shares), the
    # same corners; a remembered goal is used only for that goal.
    remembered = []
    for s, g in queries:
        args = (*s, *g, *graph.kernel_args())
        remembered.append(planner.plan_corners_to(*args, True))
        np.testing.assert_array_equal(remembered[-1], graph.corners(s, g))
    goal_at, known, _ = graph._goal_memo
    assert known.any() and tuple(goal_at) in {tuple(map(float, g)) for _, g in queries}


@needs_numba
def test_the_corner_graph_kernel_is_numpys(world):
    graph = world.planner_for(0.3)
    ii, jj = np.triu_indices(len(graph.nodes), k=1)
    want = graph.obstacles.blocks(graph.nodes[ii], graph.nodes[jj]).any(axis=1)
    assert want.any() and not want.all()
    np.testing.assert_array_equal(
        planner.pairs_blocked(graph.nodes, ii, jj, graph.obstacles.packed), want
    )


@needs_numba
def test_the_scenario_check_grid_is_the_python_one(world, monkeypatch):
    from trustcli.sim import world as world_module

    ours = world_module.free_region_points(world, 0.25)
    monkeypatch.setattr(world_module, "COMPILED", False)
    np.testing.assert_array_equal(ours, world_module.free_region_points(world, 0.25))


class _Detours(mission.Mission):
    """Just enough of a run for `Mission.around_objects`."""

    def __init__(self, world, sensed, objects):
        self.patrol, self.robot, self.sensed, self.objects = world, world.robot, sensed, objects


@needs_numba
def test_detour_kernel_is_the_numpy_detour(world, monkeypatch):
    """Paths past found objects, from inside their octagons too (as after a scan): the kernel
    gives the numpy detour's points, bit for bit."""
    rng = np.random.default_rng(5)
    appearances = world.world.appearances
    cases = []
    for _ in range(300):
        n = int(rng.integers(1, 4))
        objects = [
            mission.SuspiciousObject(i, (0.0, 0.0), appearances[i % len(appearances)], False)
            for i in range(n)
        ]
        path = [tuple(rng.uniform(2, 88, 2))]
        for _ in range(int(rng.integers(1, 4))):
            path.append(tuple(np.add(path[-1], rng.uniform(-8, 8, 2))))
        sensed = {}
        for i in range(n):  # objects on or near the path's legs
            k = int(rng.integers(len(path) - 1))
            u = rng.uniform()
            sensed[i] = tuple(np.add(np.multiply(path[k], 1 - u), np.multiply(path[k + 1], u)))
            sensed[i] = tuple(np.add(sensed[i], rng.normal(0, 0.4, 2)).tolist())
        if rng.uniform() < 0.3:
            path[0] = tuple(np.add(sensed[0], rng.normal(0, 0.2, 2)).tolist())
        cases.append((_Detours(world, sensed, objects), path, list(range(n))))
    ours = [run.around_objects(path, known) for run, path, known in cases]
    monkeypatch.setattr(mission, "COMPILED", False)
    theirs = [run.around_objects(path, known) for run, path, known in cases]
    assert sum(len(a) > len(c[1]) for a, c in zip(theirs, cases)) > 50  # detours made
    assert ours == theirs


@needs_numba
def test_geometry_kernels_answer_as_pymunk_does(world):
    """`sweep` agrees with pymunk's segment query wherever it answers itself, and
    `clear_disc` never claims more room than pymunk's nearest-shape query gives."""
    from trustcli.sim import physics
    from trustcli.sim.engine import _Run

    b = world.scenario.space.behavior(
        {"speed": 2.0, "padding": 0.5, "scan_time": 3.0, "scan_distance": 0.5}
    )
    run = _Run(world, b, world.operator("speed-focused"), run_generator(1, 1), 0, 0, False)
    run._build_space()
    rng = np.random.default_rng(9)
    radius = world.robot.radius_m
    w, h = world.world.size
    decided = 0
    for _ in range(20_000):
        a = rng.uniform(0, [w, h])
        q = a + rng.normal(0, 3, 2)
        verdict = physics.sweep(*a, *q, radius, run.rects, run.circles, run.walls)
        hit = run.space.segment_query_first(tuple(a), tuple(q), radius, physics._NOT_ROBOT)
        if verdict != 2:
            decided += 1
            assert verdict == (hit is not None), (a, q)
        assert verdict == physics.sweep.py_func(*a, *q, radius, run.rects, run.circles, run.walls)
        _, _, r = run.clear_disc(*a)
        nearest = run.space.point_query_nearest(tuple(a), physics.FREE_QUERY_M, physics._NOT_ROBOT)
        reach = physics.FREE_QUERY_M if nearest is None else nearest.distance
        assert r <= max(0.0, reach - radius - physics.FREE_MARGIN_M)
    assert decided > 8_000  # the rest start inside a shape (the buildings are large)
    run.release_space()  # this thread's shapes go back, for the tests after


def _runs_script(cases) -> str:
    return (
        "import json, sys\n"
        "from trustcli.sim.world import load_patrol\n"
        "from trustcli.sim.engine import run_generator, simulate_run\n"
        "from trustcli.sim import compiled\n"
        f"patrol = load_patrol({str(ROOT / 'scenarios' / 'patrol.yaml')!r})\n"
        f"for b, op, seed, run in {cases!r}:\n"
        "    r = simulate_run(patrol, patrol.scenario.space.parse_inline(b),\n"
        "                     patrol.operator(op), run_generator(seed, run))\n"
        "    print(json.dumps(r.record()))\n"
        "print(json.dumps({'compiled': compiled.COMPILED}))\n"
    )


@needs_numba
def test_runs_with_numba_are_runs_without_it(world):
    """Whole runs, compiled here and in plain Python in a subprocess: the same records, byte
    for byte, over behaviors that touch things (fast, no padding), crawl past them, detour
    and scan."""
    rng = np.random.default_rng(11)
    space = world.scenario.space
    behaviors = [
        "speed=10.0,padding=0.1,scan_time=0.5,scan_distance=1.0",
        "speed=8.0,padding=0.1,scan_time=2.0,scan_distance=0.25",
        "speed=0.5,padding=2.0,scan_time=5.0,scan_distance=0.25",
    ]
    behaviors += [
        ",".join(f"{k}={v}" for k, v in space.random_behavior(rng).as_dict().items())
        for _ in range(12)
    ]
    cases = [
        (b, ("speed-focused", "detection-focused")[k % 2], 30 + k, run)
        for k, b in enumerate(behaviors)
        for run in range(6)
    ]
    env = {**os.environ, "TRUST_PURE_PYTHON": "1"}
    done = subprocess.run(
        [sys.executable, "-c", _runs_script(cases)],
        capture_output=True,
        text=True,
        env=env,
        cwd=ROOT,
        timeout=600,
        check=True,
    )
    *pure, flag = done.stdout.splitlines()
    assert json.loads(flag) == {"compiled": False}
    ours = [
        json.dumps(
            simulate_run(
                world, space.parse_inline(b), world.operator(op), run_generator(seed, run)
            ).record()
        )
        for b, op, seed, run in cases
    ]
    assert any('"contact"' in r for r in ours) and any('"detected"' in r for r in ours)
    assert ours == pure


@needs_numba
def test_the_controller_kernel_does_most_periods(world, monkeypatch):
    """Not a timing: a check that the kernel is used (most periods are its own)."""
    done = [0, 0]
    kernel = motion.advance

    def counted(*args):
        result = kernel(*args)
        done[0] += result[0]
        done[1] += 1
        return result

    monkeypatch.setattr(motion, "advance", counted)
    b = world.scenario.space.parse_inline("speed=2.0,padding=0.5,scan_time=3.0,scan_distance=0.5")
    for run in range(5):
        simulate_run(world, b, world.operator("speed-focused"), run_generator(3, run))
    assert done[0] > 2 * done[1]


def test_the_kernel_cache_is_named_for_every_source_of_the_simulator(tmp_path, monkeypatch):
    """numba checks a cached kernel against its own file only, though its machine code holds
    the kernels it calls from other modules: the cache folder is named for all the sources,
    so an edit of any module starts a fresh one; without a writable package folder it is the
    user's cache folder."""
    from trustcli.sim import compiled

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
    monkeypatch.setattr(compiled.os, "access", lambda path, mode: False)
    assert compiled._cache_folder(sim) == tmp_path / "user" / "trustcli" / second.name
