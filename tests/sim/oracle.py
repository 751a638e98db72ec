"""numpy re-statements of the planner's kernels, kept as test oracles (not used by trustcli).

They vectorise what the kernels do one pair at a time: each point's side of every polygon
edge as bit sets, a segment's test as the bitwise AND of its ends' bits, then the segment's
own normal for the pairs no edge separates; and the visibility-graph query over those.
Lengths are elementwise sqrt(x·x + y·y) as in the kernels (never np.linalg.norm, whose BLAS
rounding depends on the CPU).
"""

from __future__ import annotations

import numpy as np

from trustcli.sim.planner import _EPS, Polygons, VisibilityGraph

Sides = tuple[np.ndarray, np.ndarray]


def sides(polygons: Polygons, points: np.ndarray) -> Sides:
    """For each point and polygon, two (M, P, B) uint8 bit sets over the polygon's edge
    normals: those along which the point projects at or below the polygon's least projection
    (within _EPS), and those at or above its greatest."""
    axes, below_at, above_at, _, _ = polygons.packed
    count, k = axes.shape[:2]
    flat = axes.reshape(-1, 2)
    proj = points[:, 0, None] * flat[None, :, 0] + points[:, 1, None] * flat[None, :, 1]
    below = (proj <= below_at.reshape(-1)).reshape(len(points), count, k)
    above = (proj >= above_at.reshape(-1)).reshape(len(points), count, k)
    return (
        np.packbits(below, axis=2, bitorder="little"),
        np.packbits(above, axis=2, bitorder="little"),
    )


def inside(side_bits: Sides) -> np.ndarray:
    """(M, P) bool: the point lies strictly inside polygon p."""
    below, above = side_bits
    return ~(below | above).any(axis=2)


def blocks(polygons: Polygons, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(S, P) bool: segment a[s]→b[s] passes through the interior of polygon p."""
    result = np.zeros((len(a), len(polygons.polygons)), dtype=bool)
    if not polygons.polygons or not len(a):
        return result
    below_a, above_a = sides(polygons, a)
    below_b, above_b = sides(polygons, b)
    separated = ((below_a & below_b) | (above_a & above_b)).any(axis=2)
    s, p = np.nonzero(~separated)
    if not len(s):
        return result
    sa, sb = a[s], b[s]
    d = sb - sa
    n = np.column_stack((-d[:, 1], d[:, 0]))
    length = np.sqrt(n[:, 0] * n[:, 0] + n[:, 1] * n[:, 1])[:, None]
    n = np.divide(n, length, out=np.zeros_like(n), where=length > 0)
    offset = sa[:, 0] * n[:, 0] + sa[:, 1] * n[:, 1]
    vertices = polygons.vertices[p]
    proj = vertices[:, :, 0] * n[:, 0, None] + vertices[:, :, 1] * n[:, 1, None]
    beside = (proj.max(axis=1) <= offset + _EPS) | (proj.min(axis=1) >= offset - _EPS)
    result[s, p] = ~beside
    return result


def _blocked(graph: VisibilityGraph, a, b, ends) -> np.ndarray:
    """(S, P): segments a→b blocked by each obstacle, with the margin-and-core rule for
    obstacles that hold one of the `ends`."""
    blocked = blocks(graph.obstacles, a, b)
    in_margin = np.zeros(blocked.shape[1], dtype=bool)
    in_core = np.zeros(blocked.shape[1], dtype=bool)
    for end in ends:
        in_margin |= inside(sides(graph.obstacles, end[None]))[0]
        in_core |= inside(sides(graph.cores, end[None]))[0]
    if in_margin.any():
        blocked[:, in_margin] = blocks(graph.cores, a, b)[:, in_margin]
        blocked[:, in_core] = False
    return blocked


def _cost_from(graph: VisibilityGraph, point: np.ndarray, every: bool) -> np.ndarray:
    nodes = graph.nodes
    away = nodes - point
    distance = np.sqrt(away[:, 0] * away[:, 0] + away[:, 1] * away[:, 1])
    if every:
        candidate = np.arange(len(nodes))
    else:
        before, after = graph._to_before, graph._to_after
        sin_before = away[:, 0] * before[:, 1] - away[:, 1] * before[:, 0]
        sin_after = away[:, 0] * after[:, 1] - away[:, 1] * after[:, 0]
        tolerance = _EPS * distance
        opposite = ((sin_before > tolerance) & (sin_after < -tolerance)) | (
            (sin_before < -tolerance) & (sin_after > tolerance)
        )
        candidate = np.flatnonzero(~opposite)
    blocked = _blocked(
        graph, np.broadcast_to(point, (len(candidate), 2)), nodes[candidate], [point]
    )
    cost = np.full(len(nodes), np.inf)
    seen = candidate[~blocked.any(axis=1)]
    cost[seen] = distance[seen]
    return cost


def plan(
    graph: VisibilityGraph, start, goal, every: bool | None = None
) -> list[tuple[float, float]] | None:
    """The shortest path start → goal over `graph`, as `VisibilityGraph.plan` gives it; with
    `every`, trying every corner seen from the ends (not only those met tangentially)."""
    s, g = np.asarray(start, float), np.asarray(goal, float)
    if not _blocked(graph, s[None], g[None], [s, g]).any():
        return [tuple(map(float, s)), tuple(map(float, g))]
    if len(graph.nodes) == 0:
        return None
    x0, y0, x1, y1 = graph.bounds
    in_bounds = all(x0 <= p[0] <= x1 and y0 <= p[1] <= y1 for p in (s, g))
    if every is None:
        every = not in_bounds or bool(inside(sides(graph.obstacles, np.stack([s, g]))).any())
    start_cost, goal_cost = _cost_from(graph, s, every), _cost_from(graph, g, every)
    first, last = np.flatnonzero(start_cost < np.inf), np.flatnonzero(goal_cost < np.inf)
    if not len(first) or not len(last):
        return None
    total = start_cost[first, None] + graph.dist[np.ix_(first, last)] + goal_cost[None, last]
    best = int(np.argmin(total))
    if not np.isfinite(total.flat[best]):
        return None
    i, j = int(first[best // len(last)]), int(last[best % len(last)])
    path = [tuple(map(float, s)), tuple(map(float, graph.nodes[i]))]
    while i != j:
        i = int(graph.hop[i, j])
        path.append(tuple(map(float, graph.nodes[i])))
    path.append(tuple(map(float, g)))
    return path
