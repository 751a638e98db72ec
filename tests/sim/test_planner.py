"""The planner's kernels against plain, one-pair-at-a-time references and the numpy oracle
(tests/sim/oracle.py)."""

from __future__ import annotations

import heapq
import itertools
import math

import numpy as np
import pytest

from tests.sim import oracle
from trustcli.sim import planner
from trustcli.sim.planner import (
    _EPS,
    Polygons,
    VisibilityGraph,
    circle_polygon,
    path_length,
    rect_polygon,
)

pytestmark = pytest.mark.usefixtures("kernels")


def kernel_blocks(polygons: Polygons, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(S, P) bool from the `segment_blocks` kernel, one pair at a time."""
    axes, below_at, above_at, vertices, _ = polygons.packed
    return np.array(
        [
            [planner.segment_blocks(*p, *q, k, axes, below_at, above_at, vertices)
             for k in range(len(polygons.polygons))]
            for p, q in zip(a.tolist(), b.tolist())
        ],
        dtype=bool,
    ).reshape(len(a), len(polygons.polygons))  # fmt: skip


def kernel_inside(polygons: Polygons, points: np.ndarray) -> np.ndarray:
    axes, below_at, above_at, _, _ = polygons.packed
    return np.array(
        [[planner.point_inside(*p, k, axes, below_at, above_at)
          for k in range(len(polygons.polygons))] for p in points.tolist()],
        dtype=bool,
    )  # fmt: skip


def reference_blocks(a, b, polygon) -> bool:
    """Segment a→b passes through the interior of the convex polygon: no separating axis
    among the polygon's edge normals and the segment's normal (touching is not blocking)."""
    k = len(polygon)
    axes = []
    for i in range(k):
        ex, ey = polygon[(i + 1) % k] - polygon[i]
        norm = math.hypot(ex, ey)
        axes.append((ey / norm, -ex / norm))
    dx, dy = b[0] - a[0], b[1] - a[1]
    length = math.hypot(dx, dy)
    if length > 0:
        axes.append((-dy / length, dx / length))
    for ux, uy in axes:
        proj = [v[0] * ux + v[1] * uy for v in polygon]
        pa, pb = a[0] * ux + a[1] * uy, b[0] * ux + b[1] * uy
        if max(pa, pb) <= min(proj) + _EPS or min(pa, pb) >= max(proj) - _EPS:
            return False
    return True


@pytest.fixture(scope="module")
def shapes():
    return [
        rect_polygon([2, 2, 5, 4], 0.5),
        rect_polygon([7, 1, 8, 9]),
        circle_polygon(4, 7, 1.0, 0.3),
        circle_polygon(9.5, 5, 0.4),
    ]


def test_blocks_agrees_with_the_one_pair_reference(shapes):
    rng = np.random.default_rng(7)
    corners = np.vstack(shapes)
    a = np.vstack([rng.uniform(0, 11, (300, 2)), corners, corners])
    b = np.vstack([rng.uniform(0, 11, (300, 2)), np.roll(corners, 3, axis=0), corners[::-1]])
    got = kernel_blocks(Polygons(shapes), a, b)
    want = np.array([[reference_blocks(p, q, s) for s in shapes] for p, q in zip(a, b)])
    assert got.any() and not got.all()
    np.testing.assert_array_equal(got, want)
    np.testing.assert_array_equal(oracle.blocks(Polygons(shapes), a, b), want)


def test_running_along_an_edge_or_through_a_corner_is_not_blocked(shapes):
    square = Polygons([rect_polygon([0, 0, 1, 1])])
    a = np.array([[-1.0, 0.0], [-1.0, 1.0], [0.5, -1.0]])
    b = np.array([[2.0, 0.0], [1.0, -1.0], [0.5, 2.0]])
    assert kernel_blocks(square, a, b).ravel().tolist() == [False, False, True]


def test_point_inside_is_the_oracles(shapes):
    polygons = Polygons(shapes)
    rng = np.random.default_rng(9)
    points = np.vstack([rng.uniform(0, 11, (400, 2)), np.vstack(shapes)])
    inside = kernel_inside(polygons, points)
    np.testing.assert_array_equal(inside, oracle.inside(oracle.sides(polygons, points)))
    assert inside.any() and not inside.all()


def reference_shortest(graph: VisibilityGraph, start, goal) -> float:
    """Dijkstra over the full visibility graph of {start, corners, goal}, every edge tested
    with the one-pair reference."""
    points = [np.asarray(start, float), *graph.nodes, np.asarray(goal, float)]
    n = len(points)
    dist = [math.inf] * n
    dist[0] = 0.0
    queue = [(0.0, 0)]
    while queue:
        d, u = heapq.heappop(queue)
        if d > dist[u]:
            continue
        for v in range(n):
            if v == u:
                continue
            if any(reference_blocks(points[u], points[v], s) for s in graph.obstacles.polygons):
                continue
            through = d + math.hypot(*(points[v] - points[u]))
            if through < dist[v] - 1e-12:
                dist[v] = through
                heapq.heappush(queue, (through, v))
    return dist[-1]


def assert_plans_are_clear_and_shortest(shapes, size: float, seed: int, count: int) -> None:
    """`count` plans between random free points of [0, size]² avoid every obstacle and are as
    short as the reference finds; where it finds no path, neither does the planner."""
    graph = VisibilityGraph(shapes, (0, 0, size, size))
    rng = np.random.default_rng(seed)
    polygons = Polygons(shapes)
    checked = 0
    while checked < count:
        start, goal = rng.uniform(0, size, 2), rng.uniform(0, size, 2)
        if kernel_inside(polygons, np.stack([start, goal])).any():
            continue
        path = graph.plan(start, goal)
        want = reference_shortest(graph, start, goal)
        assert (path is None) == (want == math.inf)
        if path is not None:
            points = np.asarray(path)
            assert not kernel_blocks(polygons, points[:-1], points[1:]).any()
            assert path_length(path) == pytest.approx(want, abs=1e-9)
            checked += 1


def test_plans_are_clear_and_shortest(shapes):
    assert_plans_are_clear_and_shortest(shapes, 11, seed=10, count=12)


def test_touching_obstacles_still_give_shortest_paths():
    """Inflated obstacles that touch (here along an edge) put corners of one on the other;
    plans among them are still the shortest over the corner graph."""
    shapes = [rect_polygon([2, 2, 4, 6], 0.5), rect_polygon([5, 2, 7, 6], 0.5)]  # they touch
    shapes.append(rect_polygon([2, 7.5, 7, 8], 0.5))
    assert_plans_are_clear_and_shortest(shapes, 10, seed=12, count=10)


def test_passing_over_non_tangent_corners_changes_no_plan(world):
    """On the shipped map, from points anywhere (margins and the map's edge included) to the
    goal and to each other: the same paths as when every corner is tried."""
    rng = np.random.default_rng(13)
    w, h = world.world.size
    points = [p for p in rng.uniform((0, 0), (w, h), (800, 2)) if world.clearance(p) > 0.36]
    goal = world.world.goal
    for padding in (0.1, 1.0, 2.0):
        graph = world.planner_for(padding)
        queries = [(p, goal) for p in points] + list(itertools.pairwise(points))
        fast = [graph.plan(s, g) for s, g in queries]
        assert [oracle.plan(graph, s, g, every=True) for s, g in queries] == fast
        assert sum(len(p or []) > 2 for p in fast) > 100


@pytest.mark.parametrize("padding", [0.1, 0.5, 2.0, 0.15])
def test_the_plan_kernel_is_the_numpy_oracle(world, padding):
    """Random queries over the shipped map (a third from corners, half to the goal): the
    kernel's paths are the oracle's, point for point; a remembered goal (the route's, which
    every run shares) gives the same corners."""
    graph = world.planner_for(padding)
    rng = np.random.default_rng(int(padding * 100))
    w, h = world.world.size
    queries = []
    for k in range(300):
        start = tuple(graph.nodes[rng.integers(len(graph.nodes))]) if k % 3 == 0 else None
        start = start or tuple(rng.uniform(0, w, 2))
        goal = world.world.goal if k % 2 else tuple(rng.uniform(0, h, 2))
        queries.append((start, goal))
    ours = [graph.plan(s, g) for s, g in queries]
    assert sum(p is None for p in ours) < len(queries)
    assert ours == [oracle.plan(graph, s, g) for s, g in queries]
    for s, g in queries:
        remembered = planner.plan_corners_to(*s, *g, *graph.kernel_args(), True)
        np.testing.assert_array_equal(remembered, graph.corners(s, g))


def test_the_corner_graph_is_the_oracles(world):
    graph = world.planner_for(0.3)
    ii, jj = np.triu_indices(len(graph.nodes), k=1)
    want = oracle.blocks(graph.obstacles, graph.nodes[ii], graph.nodes[jj]).any(axis=1)
    assert want.any() and not want.all()
    np.testing.assert_array_equal(
        planner.pairs_blocked(graph.nodes, ii, jj, graph.obstacles.packed), want
    )


def test_nearer_than_is_the_clearance_compared(world):
    rng = np.random.default_rng(14)
    w, h = world.world.size
    for point in rng.uniform((0, 0), (w, h), (300, 2)):
        clearance = world.clearance(point)
        for margin in (0.3, 1.0, 2.5, clearance):
            assert world.nearer_than(point, margin) == (clearance < margin)
            assert world.nearer_than(point, margin, inclusive=True) == (clearance <= margin)
