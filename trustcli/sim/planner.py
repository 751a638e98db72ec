"""Path planning around obstacles inflated by the robot's radius plus the behavior's padding.

The default planner, ``visibility-graph``, gives the shortest path among convex obstacles:
the path bends only at corners of the inflated obstacles, so a visibility graph over those
corners plus the start and goal holds it. The corner graph depends only on the inflation, so
its all-pairs shortest paths are computed once per padding (Floyd–Warshall, vectorised); a
query then only needs which corners the start and the goal see (of those a shortest path
can bend at first or last: the ones met tangentially), and one minimum over those pairs.
Robots replan after every scan, so queries are many and the graph is built rarely.

Inflating a rectangle by δ gives the rectangle grown by δ on every side with its corners cut
at 45°, and a circle of radius r gives the regular octagon circumscribing radius r + δ: both
contain the true Minkowski sum, so a path that keeps out of them keeps the robot's centre at
least δ from every obstacle.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from trustcli.core.registry import Registry
from trustcli.sim.compiled import COMPILED, kernel

#: Planners by name: each takes (obstacle polygons, map size) and returns an object with
#: `plan(start, goal) -> list of (x, y) | None`.
PLANNERS: Registry[Callable[..., VisibilityGraph]] = Registry("planner")

_EPS = 1e-7
#: Bounding boxes further apart than this cannot hold overlapping shapes (≫ _EPS).
_BOX = 1e-6


#: Per point and polygon, bit sets of the edges it is below / above (`Polygons.sides`).
_Sides = tuple[np.ndarray, np.ndarray]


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


def _unit(vectors: np.ndarray) -> np.ndarray:
    """Each row scaled to length 1."""
    return vectors / np.linalg.norm(vectors, axis=1, keepdims=True)


def _axes(polygon: np.ndarray) -> np.ndarray:
    """Unit outward normals of a counter-clockwise polygon's edges."""
    edges = np.roll(polygon, -1, axis=0) - polygon
    normals = np.column_stack((edges[:, 1], -edges[:, 0]))
    return normals / np.linalg.norm(normals, axis=1, keepdims=True)


@dataclass
class Polygons:
    """Convex polygons packed for vectorised separating-axis tests.

    A segment and a convex polygon are apart when one of the polygon's edge normals separates
    them, or the segment's own normal does. Whether an edge normal separates a segment depends
    on its two ends alone (both project below the polygon, or both above), so each point's
    side of every edge is computed once, as bits (`sides`), and a segment's test is a bitwise
    AND of its ends' bits. The robot plans from many points to the same corners: their bits
    are kept, and only the few (segment, polygon) pairs that no edge normal separates need
    the segment's normal.
    """

    polygons: list[np.ndarray]
    vertices: np.ndarray = field(init=False)  # (P, K, 2), padded by repeating a vertex
    axes: np.ndarray = field(init=False)  # (P, K, 2), padded by repeating an axis
    low: np.ndarray = field(init=False)  # (P, K) projection minima of each polygon
    high: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        k = max((len(p) for p in self.polygons), default=1)
        count = len(self.polygons)
        vertices, axes = np.zeros((count, k, 2)), np.zeros((count, k, 2))
        low, high = np.zeros((count, k)), np.zeros((count, k))
        for i, polygon in enumerate(self.polygons):
            a = _axes(polygon)
            size = len(a)
            axes[i, :size], axes[i, size:] = a, a[0]
            vertices[i, :size], vertices[i, size:] = polygon, polygon[0]
            projections = polygon @ axes[i].T
            low[i], high[i] = projections.min(axis=0), projections.max(axis=0)
        self.vertices, self.axes, self.low, self.high = vertices, axes, low, high
        # Thresholds of the sides, flattened to (P·K,) for one comparison per point set.
        self._below_at = (low + _EPS).reshape(-1)
        self._above_at = (high - _EPS).reshape(-1)
        self._flat_axes = axes.reshape(-1, 2)
        self._plain_rows: list[tuple] | None = None
        #: The same, packed for the kernels: (axes, below_at, above_at, vertices, boxes).
        boxes = np.array(
            [(*q.min(axis=0), *q.max(axis=0)) for q in self.polygons], dtype=float
        ).reshape(-1, 4)
        self.packed = (axes, low + _EPS, high - _EPS, vertices, boxes)

    @property
    def _plain(self) -> list[tuple]:
        """The same, as plain floats per polygon, for one segment or point at a time: made
        when first asked for (an octagon packed for one detour never is)."""
        if self._plain_rows is None:
            low, high, axes = self.low, self.high, self.axes
            self._plain_rows = [
                (
                    i,
                    tuple(float(v) for v in (*polygon.min(axis=0), *polygon.max(axis=0))),
                    tuple(zip(*(a.tolist() for a in axes[i, : len(polygon)].T))),
                    tuple((low[i, : len(polygon)] + _EPS).tolist()),
                    tuple((high[i, : len(polygon)] - _EPS).tolist()),
                    tuple(map(tuple, polygon.tolist())),
                )
                for i, polygon in enumerate(self.polygons)
            ]
        return self._plain_rows

    def sides(self, points: np.ndarray) -> _Sides:
        """For each point and polygon, two (M, P, B) uint8 bit sets over the polygon's edge
        normals: those along which the point projects at or below the polygon's least
        projection (within _EPS), and those at or above its greatest. B = ceil(K / 8)."""
        count, k = self.axes.shape[:2]
        proj = points[:, 0, None] * self._flat_axes[None, :, 0] + (
            points[:, 1, None] * self._flat_axes[None, :, 1]
        )
        below = (proj <= self._below_at).reshape(len(points), count, k)
        above = (proj >= self._above_at).reshape(len(points), count, k)
        return (
            np.packbits(below, axis=2, bitorder="little"),
            np.packbits(above, axis=2, bitorder="little"),
        )

    def blocks(
        self,
        a: np.ndarray,
        b: np.ndarray,
        sides_a: _Sides | None = None,
        sides_b: _Sides | None = None,
    ) -> np.ndarray:
        """(S, P) bool: segment a[s]→b[s] passes through the interior of polygon p.

        A segment and a convex polygon overlap exactly when no separating axis exists among
        the polygon's edge normals and the segment's normal; touching an edge or a corner is
        not overlapping, so paths may run along inflated edges and bend at their corners.
        `sides_a` / `sides_b`, when given, are `sides(a)` / `sides(b)` computed before.
        """
        result = np.zeros((len(a), len(self.polygons)), dtype=bool)
        if not self.polygons or not len(a):
            return result
        below_a, above_a = self.sides(a) if sides_a is None else sides_a
        below_b, above_b = self.sides(b) if sides_b is None else sides_b
        separated = ((below_a & below_b) | (above_a & above_b)).any(axis=2)
        s, p = np.nonzero(~separated)
        if not len(s):
            return result
        # The segment's own normal, for the pairs no edge normal separates.
        sa, sb = a[s], b[s]
        d = sb - sa
        n = np.column_stack((-d[:, 1], d[:, 0]))
        length = np.sqrt(n[:, 0] * n[:, 0] + n[:, 1] * n[:, 1])[:, None]
        n = np.divide(n, length, out=np.zeros_like(n), where=length > 0)
        offset = sa[:, 0] * n[:, 0] + sa[:, 1] * n[:, 1]
        vertices = self.vertices[p]
        proj = vertices[:, :, 0] * n[:, 0, None] + vertices[:, :, 1] * n[:, 1, None]
        beside = (proj.max(axis=1) <= offset + _EPS) | (proj.min(axis=1) >= offset - _EPS)
        result[s, p] = ~beside
        return result

    def blocking(self, a: tuple[float, float], b: tuple[float, float]) -> list[int]:
        """The polygons segment a→b passes through the interior of: `blocks` for a single
        segment, in plain floats (the same arithmetic, so the same answers), since for one
        segment numpy's per-call cost is more than the test. Polygons whose bounding boxes
        are apart from the segment's are passed over: they cannot overlap it."""
        ax, ay = a
        bx, by = b
        lox, hix = (ax, bx) if ax <= bx else (bx, ax)
        loy, hiy = (ay, by) if ay <= by else (by, ay)
        normal = None
        hits = []
        for i, (x0, y0, x1, y1), axes, below, above, vertices in self._plain:
            if lox > x1 + _BOX or hix < x0 - _BOX or loy > y1 + _BOX or hiy < y0 - _BOX:
                continue
            for (ux, uy), under, over in zip(axes, below, above):
                pa, pb = ax * ux + ay * uy, bx * ux + by * uy
                if (pa <= under and pb <= under) or (pa >= over and pb >= over):
                    break  # an edge normal separates them
            else:
                if normal is None:
                    nx, ny = -(by - ay), bx - ax
                    length = math.sqrt(nx * nx + ny * ny)
                    if length > 0:
                        nx, ny = nx / length, ny / length
                    else:
                        nx, ny = 0.0, 0.0
                    normal = (nx, ny, ax * nx + ay * ny)
                nx, ny, offset = normal
                proj = [vx * nx + vy * ny for vx, vy in vertices]
                if not (max(proj) <= offset + _EPS or min(proj) >= offset - _EPS):
                    hits.append(i)
        return hits

    def holding(self, point: tuple[float, float]) -> set[int]:
        """The polygons `point` lies strictly inside: `inside` for a single point, in plain
        floats."""
        x, y = point
        held = set()
        for i, (x0, y0, x1, y1), axes, below, above, _ in self._plain:
            if (
                x0 <= x <= x1
                and y0 <= y <= y1
                and all(
                    under < x * ux + y * uy < over
                    for (ux, uy), under, over in zip(axes, below, above)
                )
            ):
                held.add(i)
        return held

    @staticmethod
    def inside(sides: _Sides) -> np.ndarray:
        """(M, P) bool from `sides` of M points: the point lies strictly inside polygon p (on
        the inner side of every edge, by more than _EPS)."""
        below, above = sides
        return ~(below | above).any(axis=2)

    def contains(self, point: np.ndarray) -> np.ndarray:
        """(P,) bool: the point lies strictly inside polygon p."""
        if not self.polygons:
            return np.zeros(0, dtype=bool)
        proj = np.einsum("d,pkd->pk", point, self.axes)
        return ((proj > self.low + _EPS) & (proj < self.high - _EPS)).all(axis=1)


@kernel
def segment_blocks(ax, ay, bx, by, p, axes, below_at, above_at, vertices):
    """Whether segment a→b passes through the interior of polygon p: `Polygons.blocks` for one
    segment and one polygon, the same arithmetic in the same order."""
    for k in range(axes.shape[1]):
        ux, uy = axes[p, k, 0], axes[p, k, 1]
        pa, pb = ax * ux + ay * uy, bx * ux + by * uy
        under, over = below_at[p, k], above_at[p, k]
        if (pa <= under and pb <= under) or (pa >= over and pb >= over):
            return False  # an edge normal separates them
    nx, ny = -(by - ay), bx - ax
    length = math.sqrt(nx * nx + ny * ny)
    if length > 0:
        nx, ny = nx / length, ny / length
    else:
        nx, ny = 0.0, 0.0
    offset = ax * nx + ay * ny
    high, low = -math.inf, math.inf
    for k in range(vertices.shape[1]):
        proj = vertices[p, k, 0] * nx + vertices[p, k, 1] * ny
        high = max(high, proj)
        low = min(low, proj)
    return not (high <= offset + _EPS or low >= offset - _EPS)


@kernel
def boxes_apart(lox, hix, loy, hiy, boxes, p):
    """Whether the box [lox, hix] × [loy, hiy] is more than _BOX from polygon p's box: then
    nothing inside the one can meet the other (`blocking`'s first question)."""
    return (
        lox > boxes[p, 2] + _BOX
        or hix < boxes[p, 0] - _BOX
        or loy > boxes[p, 3] + _BOX
        or hiy < boxes[p, 1] - _BOX
    )


@kernel
def point_inside(x, y, p, axes, below_at, above_at):
    """Whether (x, y) lies strictly inside polygon p (`Polygons.inside` of its sides)."""
    for k in range(axes.shape[1]):
        proj = x * axes[p, k, 0] + y * axes[p, k, 1]
        if proj <= below_at[p, k] or proj >= above_at[p, k]:
            return False
    return True


@kernel
def segment_clear(ax, ay, bx, by, obstacles, cores):
    """`VisibilityGraph._clear`: whether segment a→b is free, an obstacle whose margin holds
    an end blocking only with its core, one whose core holds an end not at all."""
    axes, below_at, above_at, vertices, boxes = obstacles
    c_axes, c_below, c_above, c_vertices, _ = cores
    lox, hix = (ax, bx) if ax <= bx else (bx, ax)
    loy, hiy = (ay, by) if ay <= by else (by, ay)
    for p in range(axes.shape[0]):
        if boxes_apart(lox, hix, loy, hiy, boxes, p):
            continue
        if not segment_blocks(ax, ay, bx, by, p, axes, below_at, above_at, vertices):
            continue
        in_core = point_inside(ax, ay, p, c_axes, c_below, c_above) or point_inside(
            bx, by, p, c_axes, c_below, c_above
        )
        if in_core:
            continue
        in_margin = point_inside(ax, ay, p, axes, below_at, above_at) or point_inside(
            bx, by, p, axes, below_at, above_at
        )
        if not in_margin:
            return False
        if segment_blocks(ax, ay, bx, by, p, c_axes, c_below, c_above, c_vertices):
            return False
    return True


@kernel
def _cost_from(x, y, every, nodes, to_before, to_after, obstacles, cores):
    """`VisibilityGraph._cost_from` for the point (x, y) [m]."""
    axes, below_at, above_at, vertices, boxes = obstacles
    c_axes, c_below, c_above, c_vertices, _ = cores
    count = axes.shape[0]
    in_margin = np.zeros(count, dtype=np.bool_)
    in_core = np.zeros(count, dtype=np.bool_)
    for p in range(count):
        if point_inside(x, y, p, axes, below_at, above_at):
            in_margin[p] = True
            in_core[p] = point_inside(x, y, p, c_axes, c_below, c_above)
    cost = np.full(nodes.shape[0], np.inf)
    for i in range(nodes.shape[0]):
        awayx, awayy = nodes[i, 0] - x, nodes[i, 1] - y
        distance = math.sqrt(awayx * awayx + awayy * awayy)
        if not every:
            sin_before = awayx * to_before[i, 1] - awayy * to_before[i, 0]
            sin_after = awayx * to_after[i, 1] - awayy * to_after[i, 0]
            tolerance = _EPS * distance
            if (sin_before > tolerance and sin_after < -tolerance) or (
                sin_before < -tolerance and sin_after > tolerance
            ):
                continue
        nx, ny = nodes[i, 0], nodes[i, 1]
        lox, hix = (x, nx) if x <= nx else (nx, x)
        loy, hiy = (y, ny) if y <= ny else (ny, y)
        seen = True
        for p in range(count):
            if in_core[p]:
                continue
            # A polygon whose box is apart from the segment's cannot block it (`blocking`).
            if boxes_apart(lox, hix, loy, hiy, boxes, p):
                continue
            if in_margin[p]:
                blocked = segment_blocks(x, y, nx, ny, p, c_axes, c_below, c_above, c_vertices)
            else:
                blocked = segment_blocks(x, y, nx, ny, p, axes, below_at, above_at, vertices)
            if blocked:
                seen = False
                break
        if seen:
            cost[i] = distance
    return cost


@kernel
def pairs_blocked(nodes, ii, jj, obstacles):
    """`Polygons.blocks(nodes[ii], nodes[jj]).any(axis=1)`: whether each corner pair's segment
    passes through an obstacle (polygons whose box is apart from it passed over)."""
    axes, below_at, above_at, vertices, boxes = obstacles
    blocked = np.zeros(ii.shape[0], dtype=np.bool_)
    for k in range(ii.shape[0]):
        ax, ay, bx, by = nodes[ii[k], 0], nodes[ii[k], 1], nodes[jj[k], 0], nodes[jj[k], 1]
        lox, hix = (ax, bx) if ax <= bx else (bx, ax)
        loy, hiy = (ay, by) if ay <= by else (by, ay)
        for p in range(axes.shape[0]):
            if boxes_apart(lox, hix, loy, hiy, boxes, p):
                continue
            if segment_blocks(ax, ay, bx, by, p, axes, below_at, above_at, vertices):
                blocked[k] = True
                break
    return blocked


@kernel
def plan_corners(sx, sy, gx, gy, bounds, nodes, to_before, to_after, dist, hop, obstacles, cores):
    """`VisibilityGraph.plan` from (sx, sy) to (gx, gy): [0] when the straight segment is
    free, [1, the corners to pass in order…] for a path round obstacles, [2] when none."""
    memo = (np.full(2, np.nan), np.zeros(2, dtype=np.bool_), np.empty((2, nodes.shape[0])))
    return plan_corners_to(
        sx, sy, gx, gy, bounds, nodes, to_before, to_after, dist, hop, obstacles, cores, memo,
        False,
    )  # fmt: skip


@kernel
def plan_corners_to(
    sx, sy, gx, gy, bounds, nodes, to_before, to_after, dist, hop, obstacles, cores, memo,
    remember,
):  # fmt: skip
    """`plan_corners`, with the goal's costs to the corners kept in `memo` (the goal (2,),
    whether each row is known (2,), the rows for `every` false and true (2, nodes)) when
    `remember`: the route's goal is the same for every run, so its half of the work is done
    once per graph and goal (the same numbers, looked up)."""
    if segment_clear(sx, sy, gx, gy, obstacles, cores):
        return np.zeros(1, dtype=np.int64)
    none = np.full(1, 2, dtype=np.int64)
    if nodes.shape[0] == 0:
        return none
    axes, below_at, above_at, _, _ = obstacles
    x0, y0, x1, y1 = bounds[0], bounds[1], bounds[2], bounds[3]
    every = not (x0 <= sx <= x1 and y0 <= sy <= y1 and x0 <= gx <= x1 and y0 <= gy <= y1)
    for p in range(axes.shape[0]):
        if every:
            break
        every = point_inside(sx, sy, p, axes, below_at, above_at) or point_inside(
            gx, gy, p, axes, below_at, above_at
        )
    start_cost = _cost_from(sx, sy, every, nodes, to_before, to_after, obstacles, cores)
    goal_at, known, costs = memo
    row = 1 if every else 0
    if remember and goal_at[0] == gx and goal_at[1] == gy and known[row]:
        goal_cost = costs[row]
    else:
        goal_cost = _cost_from(gx, gy, every, nodes, to_before, to_after, obstacles, cores)
        if remember:
            if not (goal_at[0] == gx and goal_at[1] == gy):
                goal_at[0], goal_at[1] = gx, gy
                known[0], known[1] = False, False
            costs[row] = goal_cost
            known[row] = True
    # The first of equal totals in row-major order over (first, last), as np.argmin gives.
    best, bi, bj = math.inf, -1, -1
    for i in range(nodes.shape[0]):
        if start_cost[i] == math.inf:
            continue
        for j in range(nodes.shape[0]):
            if goal_cost[j] == math.inf:
                continue
            total = start_cost[i] + dist[i, j] + goal_cost[j]
            if bi < 0 or total < best:
                best, bi, bj = total, i, j
    if bi < 0 or not math.isfinite(best):
        return none
    corners = [1, bi]
    i = bi
    while i != bj:
        i = hop[i, bj]
        corners.append(i)
    return np.array(corners, dtype=np.int64)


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
        # Each corner's neighbours on its polygon, for the unit directions to them.
        before = np.vstack([np.roll(q, 1, axis=0) for q in polygons]) if polygons else corners
        after = np.vstack([np.roll(q, -1, axis=0) for q in polygons]) if polygons else corners
        inside_map = (
            (corners[:, 0] >= bounds[0])
            & (corners[:, 0] <= bounds[2])
            & (corners[:, 1] >= bounds[1])
            & (corners[:, 1] <= bounds[3])
        )
        corners = corners[inside_map]
        free = np.array([not self.obstacles.contains(c).any() for c in corners], dtype=bool)
        self.nodes = corners[free] if len(corners) else corners
        keep = np.flatnonzero(inside_map)[free] if len(corners) else np.zeros(0, dtype=int)
        self._to_before = _unit(before[keep] - self.nodes)
        self._to_after = _unit(after[keep] - self.nodes)
        n = len(self.nodes)
        ii, jj = np.triu_indices(n, k=1)
        if COMPILED:
            blocked = pairs_blocked(self.nodes, ii, jj, self.obstacles.packed)
        else:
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
        self._hop64 = hop.astype(np.int64)
        self._bounds = np.array(self.bounds, dtype=float)
        #: The route's goal's costs to the corners, once computed (`plan_corners_to`).
        self._goal_memo = (
            np.full(2, np.nan),
            np.zeros(2, dtype=np.bool_),
            np.empty((2, len(self.nodes))),
        )
        self._kernel_args = (
            self._bounds,
            self.nodes,
            self._to_before,
            self._to_after,
            self.dist,
            self._hop64,
            self.obstacles.packed,
            self.cores.packed,
            self._goal_memo,
        )
        #: The corners' sides of every obstacle edge: every query tests segments to them.
        self._sides_of_nodes: _Sides | None = None
        # What a point sees, by point, the latest 128: every run plans to the same goal again,
        # and tries several goals from the same spot.
        self._seen_from: OrderedDict[tuple, np.ndarray] = OrderedDict()

    def in_bounds(self, point: np.ndarray) -> bool:
        x0, y0, x1, y1 = self.bounds
        return x0 <= point[0] <= x1 and y0 <= point[1] <= y1

    def _blocked(
        self,
        a: np.ndarray,
        b: np.ndarray,
        ends: list[tuple[np.ndarray, _Sides]],
        sides_a: _Sides,
        sides_b: _Sides,
    ) -> np.ndarray:
        """(S, P): segments a→b blocked by each obstacle. An obstacle whose margin holds one of
        the `ends` (a robot pushed there, an object by a wall) blocks only with its core; one
        whose core holds it (the robot pressed against it) does not block at all, so the
        robot can always leave where it is. `ends` are (point, its sides) pairs; `sides_a`,
        `sides_b` as for `Polygons.blocks`."""
        blocked = self.obstacles.blocks(a, b, sides_a, sides_b)
        in_margin = np.zeros(blocked.shape[1], dtype=bool)
        for _, sides in ends:
            in_margin |= Polygons.inside(sides)[0]
        if in_margin.any():
            in_core = np.zeros(blocked.shape[1], dtype=bool)
            for end, _ in ends:
                in_core |= self.cores.contains(end)
            blocked[:, in_margin] = self.cores.blocks(a, b)[:, in_margin]
            blocked[:, in_core] = False
        return blocked

    def _clear(self, a: tuple[float, float], b: tuple[float, float]) -> bool:
        """Whether the straight segment a→b is free (`_blocked` for one segment, with the
        same margin-and-core rule, in plain floats): the first thing every plan asks, and
        the usual answer for a short hop in open space."""
        blocked = self.obstacles.blocking(a, b)
        if not blocked:
            return True
        margin = self.obstacles.holding(a) | self.obstacles.holding(b)
        if not margin:
            return False
        core_blocked = set(self.cores.blocking(a, b))
        in_core = self.cores.holding(a) | self.cores.holding(b)
        return not any(
            (i in core_blocked if i in margin else True) and i not in in_core for i in blocked
        )

    def _cost_from(self, point: np.ndarray, sides: _Sides, every: bool) -> np.ndarray:
        """The straight-line distance from `point` to each corner it sees and meets
        tangentially, inf for the others; to each corner it sees when `every` [m].

        A corner whose two neighbours lie on opposite sides of the line of sight has its
        polygon straight ahead: a shortest path among convex obstacles never bends there
        (cutting the corner is shorter), so it is neither a path's first bend nor its last.
        That leaves two corners of each polygon to test instead of all of them. Where
        inflated obstacles overlap, the corner graph lacks the points where their edges
        cross and is not exact anyway; docs/simulator.md says what this rule changes there.
        """
        key = (float(point[0]), float(point[1]), every)
        cost = self._seen_from.get(key)
        if cost is not None:
            self._seen_from.move_to_end(key)
            return cost
        away = self.nodes - point
        distance = np.linalg.norm(away, axis=1)
        if every:
            candidate = np.arange(len(self.nodes))
        else:
            sin_before = away[:, 0] * self._to_before[:, 1] - away[:, 1] * self._to_before[:, 0]
            sin_after = away[:, 0] * self._to_after[:, 1] - away[:, 1] * self._to_after[:, 0]
            tolerance = _EPS * distance
            opposite = ((sin_before > tolerance) & (sin_after < -tolerance)) | (
                (sin_before < -tolerance) & (sin_after > tolerance)
            )
            candidate = np.flatnonzero(~opposite)
        if self._sides_of_nodes is None:  # made when the numpy path first needs it
            self._sides_of_nodes = self.obstacles.sides(self.nodes)
        below, above = self._sides_of_nodes
        blocked = self._blocked(
            np.broadcast_to(point, (len(candidate), 2)),
            self.nodes[candidate],
            [(point, sides)],
            sides,
            (below[candidate], above[candidate]),
        )
        cost = np.full(len(self.nodes), np.inf)
        seen = candidate[~blocked.any(axis=1)]
        cost[seen] = distance[seen]
        self._seen_from[key] = cost
        if len(self._seen_from) > 128:
            self._seen_from.popitem(last=False)
        return cost

    def plan(
        self, start: Sequence[float], goal: Sequence[float]
    ) -> list[tuple[float, float]] | None:
        """The shortest path start → goal as a list of points, or None when there is none."""
        if COMPILED:
            return self._plan_compiled(start, goal)
        s, g = np.asarray(start, float), np.asarray(goal, float)
        if self._clear(tuple(start), tuple(goal)):
            return [tuple(s), tuple(g)]
        if len(self.nodes) == 0:
            return None
        below, above = self.obstacles.sides(np.stack([s, g]))
        s_sides, g_sides = (below[:1], above[:1]), (below[1:], above[1:])
        # Legs from an end in a margin may cross it, and an end off the map's corner graph
        # (outside `bounds`) can need a corner the graph lacks: then every corner is tried.
        every = not (self.in_bounds(s) and self.in_bounds(g)) or bool(
            Polygons.inside((below, above)).any()
        )
        start_cost = self._cost_from(s, s_sides, every)
        goal_cost = self._cost_from(g, g_sides, every)
        # Over the corners each end sees (in order, so the first of equal totals is the one
        # the whole matrix would give).
        first = np.flatnonzero(start_cost < np.inf)
        last = np.flatnonzero(goal_cost < np.inf)
        if not len(first) or not len(last):
            return None
        total = start_cost[first, None] + self.dist[np.ix_(first, last)] + goal_cost[None, last]
        best = int(np.argmin(total))
        if not np.isfinite(total.flat[best]):
            return None
        i, j = int(first[best // len(last)]), int(last[best % len(last)])
        path = [tuple(s), tuple(self.nodes[i])]
        while i != j:
            i = int(self.hop[i, j])
            path.append(tuple(self.nodes[i]))
        path.append(tuple(g))
        return path

    def kernel_args(self) -> tuple:
        """What `plan_corners_to` reads of this graph after the two ends, in its order (the
        goal memo last; `plan_corners` reads the rest)."""
        return self._kernel_args

    def corners(self, start, goal) -> np.ndarray:
        """The `plan_corners` kernel's answer from `start` to `goal`: [0] straight, [1, the
        corners (indices into `nodes`) in order…], or [2] when there is no path."""
        ends = (float(start[0]), float(start[1]), float(goal[0]), float(goal[1]))
        return plan_corners(*ends, *self._kernel_args[:-1])

    def _plan_compiled(self, start, goal) -> list[tuple[float, float]] | None:
        """`plan` by the `plan_corners` kernel: the same path, bit for bit (a test holds it)."""
        s = (float(start[0]), float(start[1]))
        g = (float(goal[0]), float(goal[1]))
        corners = self.corners(s, g)
        status = corners[0]
        if status == 0:
            return [s, g]
        if status == 2:
            return None
        nodes = self.nodes
        return [s, *((float(nodes[i, 0]), float(nodes[i, 1])) for i in corners[1:].tolist()), g]


def path_length(path: Sequence[Sequence[float]]) -> float:
    """Length of a polyline [m]."""
    points = np.asarray(path, float)
    return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())
