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
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from trustcli.core.registry import Registry
from trustcli.sim.arith import sincos_turn
from trustcli.sim.compiled import kernel

PLANNERS: Registry[Callable[..., VisibilityGraph]] = Registry(
    "planner",
    """Planners by name: each takes (obstacle polygons, map size) and returns an object with
    `plan(start, goal) -> list of (x, y) | None`.""",
)

_EPS = 1e-7
#: Bounding boxes further apart than this cannot hold overlapping shapes (≫ _EPS).
_BOX = 1e-6


#: tan(π/8) and cos(π/8), written with sqrt alone so that they are the same doubles
#: everywhere (libm's tan and cos may differ in the last bit from one machine to another).
TAN_PI_8 = math.sqrt(2.0) - 1.0
COS_PI_8 = math.sqrt(2.0 + math.sqrt(2.0)) / 2.0
#: The directions (cos, sin) of a regular octagon's corners, at (2k + 1)·π/8 (k = 0 … 7).
OCTAGON_DIRECTIONS = np.array([sincos_turn((2 * k + 1) / 16) for k in range(8)], dtype=float)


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
    t = d * TAN_PI_8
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
    big = (r + inflate) / COS_PI_8
    return np.column_stack(
        (x + big * OCTAGON_DIRECTIONS[:, 0], y + big * OCTAGON_DIRECTIONS[:, 1])
    )


def _lengths(vectors: np.ndarray) -> np.ndarray:
    """Each row's length, as sqrt(x·x + y·y) (elementwise, so the same bits everywhere;
    np.linalg.norm goes through BLAS, whose rounding depends on the CPU)."""
    return np.sqrt(vectors[:, 0] * vectors[:, 0] + vectors[:, 1] * vectors[:, 1])


def _unit(vectors: np.ndarray) -> np.ndarray:
    """Each row scaled to length 1."""
    return vectors / _lengths(vectors)[:, None]


def _axes(polygon: np.ndarray) -> np.ndarray:
    """Unit outward normals of a counter-clockwise polygon's edges."""
    edges = np.roll(polygon, -1, axis=0) - polygon
    return _unit(np.column_stack((edges[:, 1], -edges[:, 0])))


@dataclass
class Polygons:
    """Convex polygons packed for the separating-axis tests of the kernels.

    A segment and a convex polygon are apart when one of the polygon's edge normals separates
    them (both ends project below the polygon's least projection, or both above its
    greatest), or the segment's own normal does (`segment_blocks`). `packed` holds, per
    polygon, its edge normals (padded by repeating one), the thresholds below and above
    which a point is on the outer side of an edge (within _EPS), its vertices (padded by
    repeating one) and its bounding box.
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
            # Each vertex projected on each axis, elementwise (a matrix product is BLAS's).
            ax, ay = axes[i, None, :, 0], axes[i, None, :, 1]
            projections = polygon[:, 0, None] * ax + polygon[:, 1, None] * ay
            low[i], high[i] = projections.min(axis=0), projections.max(axis=0)
        self.vertices, self.axes, self.low, self.high = vertices, axes, low, high
        #: (axes, below_at, above_at, vertices, boxes), as the kernels read them.
        boxes = np.array(
            [(*q.min(axis=0), *q.max(axis=0)) for q in self.polygons], dtype=float
        ).reshape(-1, 4)
        self.packed = (axes, low + _EPS, high - _EPS, vertices, boxes)


@kernel
def segment_blocks(ax, ay, bx, by, p, axes, below_at, above_at, vertices):
    """Whether segment a→b passes through the interior of polygon p: no separating axis
    among the polygon's edge normals and the segment's own normal. Touching an edge or a
    corner is not overlapping, so paths may run along inflated edges and bend at corners."""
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
    nothing inside the one can meet the other."""
    return (
        lox > boxes[p, 2] + _BOX
        or hix < boxes[p, 0] - _BOX
        or loy > boxes[p, 3] + _BOX
        or hiy < boxes[p, 1] - _BOX
    )


@kernel
def point_inside(x, y, p, axes, below_at, above_at):
    """Whether (x, y) lies strictly inside polygon p (on the inner side of every edge, by
    more than _EPS)."""
    for k in range(axes.shape[1]):
        proj = x * axes[p, k, 0] + y * axes[p, k, 1]
        if proj <= below_at[p, k] or proj >= above_at[p, k]:
            return False
    return True


@kernel
def segment_clear(ax, ay, bx, by, obstacles, cores):
    """Whether segment a→b is free: an obstacle whose margin holds an end (a robot pushed
    there, an object by a wall) blocks only with its core; one whose core holds an end (the
    robot pressed against it) not at all, so the robot can always leave where it is."""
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
    """The straight-line distance from (x, y) to each corner it sees and meets tangentially,
    inf for the others; to each corner it sees when `every` [m].

    A corner whose two neighbours lie on opposite sides of the line of sight has its
    polygon straight ahead: a shortest path among convex obstacles never bends there
    (cutting the corner is shorter), so it is neither a path's first bend nor its last.
    That leaves two corners of each polygon to test instead of all of them. Where inflated
    obstacles overlap, the corner graph lacks the points where their edges cross and is not
    exact anyway; docs/simulator.md says what this rule changes there."""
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
            # A polygon whose box is apart from the segment's cannot block it.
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
    """Whether each corner pair's segment nodes[ii[k]] → nodes[jj[k]] passes through an
    obstacle (polygons whose box is apart from it passed over)."""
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
    """The shortest path from (sx, sy) to (gx, gy): [0] when the straight segment is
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
            for j in range(nodes.shape[0]):
                costs[row, j] = goal_cost[j]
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
        axes, below_at, above_at, _, _ = self.obstacles.packed
        free = np.array(
            [
                not any(point_inside(c[0], c[1], p, axes, below_at, above_at)
                        for p in range(len(polygons)))
                for c in corners.tolist()
            ],
            dtype=bool,
        )  # fmt: skip
        keep = np.flatnonzero(inside_map & free) if len(corners) else np.zeros(0, dtype=int)
        self.nodes = corners[keep]
        self._to_before = _unit(before[keep] - self.nodes)
        self._to_after = _unit(after[keep] - self.nodes)
        n = len(self.nodes)
        ii, jj = np.triu_indices(n, k=1)
        blocked = pairs_blocked(self.nodes, ii, jj, self.obstacles.packed)
        dist = np.full((n, n), np.inf)
        lengths = _lengths(self.nodes[ii] - self.nodes[jj])
        dist[ii[~blocked], jj[~blocked]] = lengths[~blocked]
        dist[jj[~blocked], ii[~blocked]] = lengths[~blocked]
        np.fill_diagonal(dist, 0.0)
        # Floyd–Warshall, vectorised (elementwise sums and comparisons: exact everywhere).
        # hop[i, j]: the corner after i on the shortest path i → j.
        hop = np.where(np.isfinite(dist), np.arange(n)[None, :], -1)
        for k in range(n):
            through = dist[:, k : k + 1] + dist[k : k + 1, :]
            better = through < dist
            dist = np.where(better, through, dist)
            hop = np.where(better, hop[:, k : k + 1], hop)
        self.dist, self.hop = dist, hop.astype(np.int64)
        #: The route's goal's costs to the corners, once computed (`plan_corners_to`).
        self._goal_memo = (
            np.full(2, np.nan),
            np.zeros(2, dtype=np.bool_),
            np.empty((2, len(self.nodes))),
        )
        self._kernel_args = (
            np.array(self.bounds, dtype=float),
            self.nodes,
            self._to_before,
            self._to_after,
            self.dist,
            self.hop,
            self.obstacles.packed,
            self.cores.packed,
            self._goal_memo,
        )

    def kernel_args(self) -> tuple:
        """What `plan_corners_to` reads of this graph after the two ends, in its order (the
        goal memo last; `plan_corners` reads the rest)."""
        return self._kernel_args

    def corners(self, start, goal) -> np.ndarray:
        """The `plan_corners` kernel's answer from `start` to `goal`: [0] straight, [1, the
        corners (indices into `nodes`) in order…], or [2] when there is no path."""
        ends = (float(start[0]), float(start[1]), float(goal[0]), float(goal[1]))
        return plan_corners(*ends, *self._kernel_args[:-1])

    def plan(
        self, start: Sequence[float], goal: Sequence[float]
    ) -> list[tuple[float, float]] | None:
        """The shortest path start → goal as a list of points, or None when there is none."""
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
    return float(_lengths(np.diff(points, axis=0)).sum())
