"""Path planning around obstacles inflated by the robot's radius plus the behavior's padding.

The default planner, ``visibility-graph``, gives the shortest path among convex obstacles:
the path bends only at corners of the inflated obstacles, so a visibility graph over those
corners plus the start and goal holds it. The corner graph depends only on the inflation, so
its all-pairs shortest paths are computed once per padding (Floyd–Warshall, vectorised); a
query then only needs which corners the start and the goal see, and one (n × n) minimum.
Robots replan after every scan, so queries are many and the graph is built rarely.

Inflating a rectangle by δ gives the rectangle grown by δ on every side with its corners cut
at 45°, and a circle of radius r gives the regular octagon circumscribing radius r + δ: both
contain the true Minkowski sum, so a path that keeps out of them keeps the robot's centre at
least δ from every obstacle.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from trustcli.core.registry import Registry

#: Planners by name: each takes (obstacle polygons, map size) and returns an object with
#: `plan(start, goal) -> list of (x, y) | None`.
PLANNERS: Registry[Callable[..., VisibilityGraph]] = Registry("planner")

_EPS = 1e-7
#: Bounding boxes further apart than this cannot hold overlapping shapes (≫ _EPS).
_BOX = 1e-6


def rect_polygon(rect: Sequence[float], inflate: float = 0.0) -> np.ndarray:
    """[x0, y0, x1, y1] grown by `inflate`, counter-clockwise.

    The grown rectangle's corners are cut at 45°, tangent to the rounded corners of the
    true Minkowski sum: square corners would reach δ·√2 out and close diagonal gaps that
    the robot fits through.
    """
    x0, y0, x1, y1 = rect
    d = inflate
    if d <= 0:
        return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)
    t = d * math.tan(math.pi / 8)
    return np.array(
        [
            [x0 - t, y0 - d],
            [x1 + t, y0 - d],
            [x1 + d, y0 - t],
            [x1 + d, y1 + t],
            [x1 + t, y1 + d],
            [x0 - t, y1 + d],
            [x0 - d, y1 + t],
            [x0 - d, y0 - t],
        ],
        dtype=float,
    )


def circle_polygon(x: float, y: float, r: float, inflate: float = 0.0) -> np.ndarray:
    """The regular octagon circumscribing the circle of radius r + inflate, counter-clockwise."""
    big = (r + inflate) / math.cos(math.pi / 8)
    angles = np.arange(8) * (math.pi / 4) + math.pi / 8
    return np.column_stack((x + big * np.cos(angles), y + big * np.sin(angles)))


def _axes(polygon: np.ndarray) -> np.ndarray:
    """Unit outward normals of a counter-clockwise polygon's edges."""
    edges = np.roll(polygon, -1, axis=0) - polygon
    normals = np.column_stack((edges[:, 1], -edges[:, 0]))
    return normals / np.linalg.norm(normals, axis=1, keepdims=True)


@dataclass
class Polygons:
    """Convex polygons packed for vectorised separating-axis tests."""

    polygons: list[np.ndarray]
    vertices: np.ndarray = field(init=False)  # (P, K, 2), padded by repeating a vertex
    axes: np.ndarray = field(init=False)  # (P, K, 2), padded by repeating an axis
    low: np.ndarray = field(init=False)  # (P, K) projection minima of each polygon
    high: np.ndarray = field(init=False)
    box_low: np.ndarray = field(init=False)  # (P, 2) bounding boxes
    box_high: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        k = max((len(p) for p in self.polygons), default=1)
        count = len(self.polygons)
        vertices, axes = np.zeros((count, k, 2)), np.zeros((count, k, 2))
        low, high = np.zeros((count, k)), np.zeros((count, k))
        for i, polygon in enumerate(self.polygons):
            a = _axes(polygon)
            pad = k - len(a)
            axes[i] = np.vstack([a, np.repeat(a[:1], pad, axis=0)])
            vertices[i] = np.vstack([polygon, np.repeat(polygon[:1], pad, axis=0)])
            projections = polygon @ axes[i].T
            low[i], high[i] = projections.min(axis=0), projections.max(axis=0)
        self.vertices, self.axes, self.low, self.high = vertices, axes, low, high
        self.box_low = vertices.min(axis=1) if count else np.zeros((0, 2))
        self.box_high = vertices.max(axis=1) if count else np.zeros((0, 2))

    def blocks(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """(S, P) bool: segment a[s]→b[s] passes through the interior of polygon p.

        A segment and a convex polygon overlap exactly when no separating axis exists among
        the polygon's edge normals and the segment's normal; touching an edge or a corner is
        not overlapping, so paths may run along inflated edges and bend at their corners.
        Only the pairs whose bounding boxes meet are tested: the others cannot overlap, and
        they are most pairs.
        """
        result = np.zeros((len(a), len(self.polygons)), dtype=bool)
        if not self.polygons or not len(a):
            return result
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        near = (
            (lo[:, None, 0] <= self.box_high[None, :, 0] + _BOX)
            & (hi[:, None, 0] >= self.box_low[None, :, 0] - _BOX)
            & (lo[:, None, 1] <= self.box_high[None, :, 1] + _BOX)
            & (hi[:, None, 1] >= self.box_low[None, :, 1] - _BOX)
        )
        s, p = np.nonzero(near)
        if not len(s):
            return result
        sa, sb, axes = a[s], b[s], self.axes[p]
        pa = np.einsum("md,mkd->mk", sa, axes)
        pb = np.einsum("md,mkd->mk", sb, axes)
        separated = (np.maximum(pa, pb) <= self.low[p] + _EPS) | (
            np.minimum(pa, pb) >= self.high[p] - _EPS
        )
        overlap = ~separated.any(axis=1)
        # The segment's own normal as the last axis.
        d = sb - sa
        n = np.column_stack((-d[:, 1], d[:, 0]))
        length = np.linalg.norm(n, axis=1, keepdims=True)
        n = np.divide(n, length, out=np.zeros_like(n), where=length > 0)
        offset = np.einsum("md,md->m", sa, n)
        proj = np.einsum("mkd,md->mk", self.vertices[p], n)
        beside = (proj.max(axis=1) <= offset + _EPS) | (proj.min(axis=1) >= offset - _EPS)
        result[s, p] = overlap & ~beside
        return result

    def contains(self, point: np.ndarray) -> np.ndarray:
        """(P,) bool: the point lies strictly inside polygon p."""
        if not self.polygons:
            return np.zeros(0, dtype=bool)
        proj = np.einsum("d,pkd->pk", point, self.axes)
        return ((proj > self.low + _EPS) & (proj < self.high - _EPS)).all(axis=1)


@PLANNERS.register("visibility-graph")
class VisibilityGraph:
    """Shortest paths among convex polygons, inside the rectangle [lo, hi]².

    Args:
        polygons: the inflated obstacles, each a counter-clockwise (k, 2) array.
        bounds: (x_min, y_min, x_max, y_max) the robot's centre must stay within.
        cores: the same obstacles inflated by less (the robot's radius): a start or goal
            inside an obstacle's margin may cross that margin, never its core.
    """

    def __init__(
        self,
        polygons: Sequence[np.ndarray],
        bounds: Sequence[float],
        cores: Sequence[np.ndarray] | None = None,
    ):
        self.obstacles = Polygons(list(polygons))
        self.cores = Polygons(list(cores if cores is not None else polygons))
        self.bounds = tuple(bounds)
        corners = np.vstack(polygons) if polygons else np.zeros((0, 2))
        inside_map = (
            (corners[:, 0] >= bounds[0])
            & (corners[:, 0] <= bounds[2])
            & (corners[:, 1] >= bounds[1])
            & (corners[:, 1] <= bounds[3])
        )
        corners = corners[inside_map]
        free = np.array([not self.obstacles.contains(c).any() for c in corners], dtype=bool)
        self.nodes = corners[free] if len(corners) else corners
        n = len(self.nodes)
        ii, jj = np.triu_indices(n, k=1)
        blocked = self.obstacles.blocks(self.nodes[ii], self.nodes[jj]).any(axis=1)
        dist = np.full((n, n), np.inf)
        lengths = np.linalg.norm(self.nodes[ii] - self.nodes[jj], axis=1)
        dist[ii[~blocked], jj[~blocked]] = lengths[~blocked]
        dist[jj[~blocked], ii[~blocked]] = lengths[~blocked]
        np.fill_diagonal(dist, 0.0)
        # hop[i, j]: the corner after i on the shortest path i → j.
        hop = np.where(np.isfinite(dist), np.arange(n)[None, :], -1)
        for k in range(n):
            through = dist[:, k : k + 1] + dist[k : k + 1, :]
            better = through < dist
            dist = np.where(better, through, dist)
            hop = np.where(better, hop[:, k : k + 1], hop)
        self.dist, self.hop = dist, hop
        # Which corners see a point, by point: every run plans to the same goal again.
        self._seen_from: dict[tuple[float, float], np.ndarray] = {}

    def in_bounds(self, point: np.ndarray) -> bool:
        x0, y0, x1, y1 = self.bounds
        return x0 <= point[0] <= x1 and y0 <= point[1] <= y1

    def _blocked(self, a: np.ndarray, b: np.ndarray, ends: list[np.ndarray]) -> np.ndarray:
        """(S, P): segments a→b blocked by each obstacle. An obstacle whose margin holds one of
        the `ends` (a robot pushed there, an object by a wall) blocks only with its core; one
        whose core holds it (the robot pressed against it) does not block at all, so the
        robot can always leave where it is."""
        blocked = self.obstacles.blocks(a, b)
        in_margin = np.zeros(blocked.shape[1], dtype=bool)
        in_core = np.zeros(blocked.shape[1], dtype=bool)
        for end in ends:
            in_margin |= self.obstacles.contains(end)
            in_core |= self.cores.contains(end)
        if in_margin.any():
            blocked[:, in_margin] = self.cores.blocks(a, b)[:, in_margin]
            blocked[:, in_core] = False
        return blocked

    def _visible_from(self, point: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """Which targets a straight segment from `point` reaches (see `_blocked`)."""
        if len(targets) == 0:
            return np.zeros(0, dtype=bool)
        blocked = self._blocked(np.repeat(point[None], len(targets), 0), targets, [point])
        return ~blocked.any(axis=1)

    def _cost_from(self, point: np.ndarray, cache: bool) -> np.ndarray:
        """Straight-line distance from `point` to each corner it sees (inf where it does not)."""
        key = (float(point[0]), float(point[1]))
        cost = self._seen_from.get(key) if cache else None
        if cost is None:
            cost = np.where(
                self._visible_from(point, self.nodes),
                np.linalg.norm(self.nodes - point, axis=1),
                np.inf,
            )
            if cache and len(self._seen_from) < 64:
                self._seen_from[key] = cost
        return cost

    def plan(
        self, start: Sequence[float], goal: Sequence[float]
    ) -> list[tuple[float, float]] | None:
        """The shortest path start → goal as a list of points, or None when there is none."""
        s, g = np.asarray(start, float), np.asarray(goal, float)
        # Direct line first: the common case of a short hop in open space.
        if not self._blocked(s[None], g[None], [s, g]).any():
            return [tuple(s), tuple(g)]
        if len(self.nodes) == 0:
            return None
        start_cost = self._cost_from(s, cache=False)
        goal_cost = self._cost_from(g, cache=True)
        total = start_cost[:, None] + self.dist + goal_cost[None, :]
        best = int(np.argmin(total))
        i, j = divmod(best, len(self.nodes))
        if not np.isfinite(total[i, j]):
            return None
        path = [tuple(s), tuple(self.nodes[i])]
        while i != j:
            i = int(self.hop[i, j])
            path.append(tuple(self.nodes[i]))
        path.append(tuple(g))
        return path


def path_length(path: Sequence[Sequence[float]]) -> float:
    """Length of a polyline [m]."""
    points = np.asarray(path, float)
    return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())
