"""The mission: drive to the goal, go and scan every object found on the way, classify it.

A run (paper §5.2) starts with the robot at the start and six suspicious objects placed at
random; it ends when the robot reaches the goal, when the operator interrupts, or when the
run cannot finish (no path, stuck, past the time cap). Paths come from the planner (static
obstacles, shared by every run with the same padding), with detours round the objects the
robot has found added here.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from trustcli.sim.arith import atan2, cos, hypot, normal_pair, sin
from trustcli.sim.compiled import kernel
from trustcli.sim.draws import Draws
from trustcli.sim.motion import ARRIVE_M, _Path, path_arrays
from trustcli.sim.operator import COMPLETED
from trustcli.sim.physics import _point_segment
from trustcli.sim.planner import (
    _BOX,
    _EPS,
    COS_PI_8,
    OCTAGON_DIRECTIONS,
    VisibilityGraph,
    boxes_apart,
    plan_corners_to,
    point_inside,
    segment_blocks,
)
from trustcli.sim.world import Appearance, Patrol, nearer_than_kernel

#: The least room a detour round a found object keeps, beyond the robot's radius [m].
DETOUR_MARGIN_M = 0.15
#: The sides of an object tried in turn to scan it from, relative to the robot's side, in
#: eighths of a half turn: 0, +1, −1, +2, −2, …, +8 (π/8 each) [rad].
APPROACH_TURNS = tuple(
    sign * k * math.pi / 8 for k in range(9) for sign in ((1,) if k in (0, 8) else (1, -1))
)
#: Tries of the rejection sampling of one object's place, at most.
_PLACE_TRIES = 10_000


@dataclass(frozen=True, slots=True)
class SuspiciousObject:
    """One of the run's objects: where it is, what it looks like, what it really is."""

    index: int
    position: tuple[float, float]
    appearance: Appearance
    dangerous: bool


def place_objects(patrol: Patrol, draws: Draws) -> tuple[SuspiciousObject, ...]:
    """The run's objects: each with an appearance drawn uniformly and a hidden label, in a
    region chosen in proportion to its area, uniformly within it, clear of obstacles and of
    the others (rejection sampling, by `_place`)."""
    world = patrol.world
    if "regions" not in patrol._arrays:
        rects = np.array([r for _, r in world.regions], dtype=float)
        areas = (rects[:, 2] - rects[:, 0]) * (rects[:, 3] - rects[:, 1])
        cdf = np.cumsum(areas) / float(np.cumsum(areas)[-1])
        patrol._arrays["regions"] = (rects, cdf)
    rects, cdf = patrol._arrays["regions"]
    objects: list[SuspiciousObject] = []
    placed = np.empty((world.object_count, 2))
    shapes, boxes = patrol.obstacle_arrays()
    for index in range(world.object_count):
        appearance = world.appearances[draws.index(len(world.appearances))]
        dangerous = draws.uniform() < world.p_dangerous
        margin = world.clearance_m + appearance.radius_m
        while True:
            status, x, y = _place(
                draws.u, draws.at, cdf, rects, margin, world.separation_m, placed[:index],
                shapes, boxes,
            )  # fmt: skip
            if status != 1:
                break
            draws.more()
        if status == 2:  # pragma: no cover - the scenario check guarantees room
            raise RuntimeError("no room for the objects")
        placed[index] = x, y
        objects.append(SuspiciousObject(index, (x, y), appearance, dangerous))
    return tuple(objects)


@kernel
def _place(u, at, cdf, rects, margin, separation, placed, shapes, boxes):
    """One object's place by rejection sampling, three uniforms from `u` at `at` a try: a
    region by `cdf` (the regions' cumulative share of the area), a point uniformly in it,
    kept when it is `margin` clear of every obstacle and `separation` from every `placed`
    one [m]. Returns (0, x, y) when placed; (1, 0, 0) when the draws ran out (nothing used:
    call again with more); (2, 0, 0) when _PLACE_TRIES tries found no room."""
    k = at[0]
    for _ in range(_PLACE_TRIES):
        if k + 3 > u.shape[0]:
            return 1, 0.0, 0.0
        r = 0
        while r < cdf.shape[0] - 1 and cdf[r] <= u[k]:
            r += 1
        x0, y0, x1, y1 = rects[r, 0], rects[r, 1], rects[r, 2], rects[r, 3]
        x = x0 + (x1 - x0) * u[k + 1]
        y = y0 + (y1 - y0) * u[k + 2]
        k += 3
        if nearer_than_kernel(x, y, margin, False, shapes, boxes):
            continue
        clear = True
        for j in range(placed.shape[0]):
            if hypot(x - placed[j, 0], y - placed[j, 1]) < separation:
                clear = False
                break
        if clear:
            at[0] = k
            return 0, x, y
    at[0] = k
    return 2, 0.0, 0.0


class Mission:
    """What the robot sets out to do (a mixin of `_Run`)."""

    def execute(self):
        """The command, start to end; the run's result."""
        goal = self.patrol.world.goal
        self.event("start")
        if self.record_path:
            self.path_log.append((0.0, *self.patrol.world.start))
        while self.end is None:
            if self.queue:
                i = min(self.queue, key=self.distance_to)
                self.queue.remove(i)
                self.event("approach", object=i)
                if self.approach(i) == "arrived":
                    self.scan(i)
                continue
            path = self.plan(goal, "route")
            if path is None:
                self.fail("no path")
                break
            if self.follow(path) == "arrived":
                self.event("goal")
                self.at_goal()
        return self.result()

    def distance_to(self, i: int) -> float:
        """How far object i is from the robot, as the robot believes [m]."""
        sx, sy = self.sensed[i]
        return hypot(self.x - sx, self.y - sy)

    def plan(self, goal, kind: str, target: int | None = None) -> _Path | None:
        """A path from here to `goal`: to the route's end ("route") or to an object ("object"),
        around the objects the robot has found (all but the `target` it is going to scan).

        The robot's estimate of where it is on the map is off, the more so the faster it
        goes; it drives the planned path displaced by that error, while what it sees
        (objects, and the spot to scan one from) it places relative to itself (`route`)."""
        x, y = self.position()
        gx, gy = float(goal[0]), float(goal[1])
        robot = self.robot
        sigma = robot.position_error_m + robot.position_error_s * self.cap
        known = [i for i in self.sensed if i != target]
        found = np.array([self.sensed[i] for i in known], dtype=float).reshape(-1, 2)
        radii = np.array([self.objects[i].appearance.radius_m + robot.radius_m for i in known])
        statics = self.patrol.planner_for(DETOUR_MARGIN_M).obstacles.packed
        tolerance = robot.goal_tolerance_m if kind == "route" else ARRIVE_M
        draws = self.draws
        draws.reserve(2)
        to_object = kind == "object"
        if type(self.planner) is VisibilityGraph:
            planned, *path = plan_path(
                x, y, gx, gy, self.planner.kernel_args(), draws.u, draws.at, sigma, to_object,
                found, radii, statics, self.cap, robot.corner_speed_mps,
            )  # fmt: skip
            if not planned:
                return None
        else:  # a planner of the user's own (`PLANNERS`): its points, then the same kernels
            points = self.planner.plan((x, y), (gx, gy))
            if points is None:
                return None
            path = route(
                np.array(points, dtype=float).reshape(-1, 2), draws.u, draws.at, sigma,
                to_object, found, radii, statics, self.cap, robot.corner_speed_mps,
            )  # fmt: skip
        return _Path(*path, kind, tolerance)

    def approach_points(self, i: int) -> Iterator[tuple[float, float]]:
        """Where the robot may stand to scan object i: scan_distance from its surface as the
        camera places it; first on the side the robot comes from, then ever further round,
        skipping spots too close to an obstacle for the robot to stand on."""
        sx, sy = self.sensed[i]
        x, y = self.position()
        facing = atan2(y - sy, x - sx)
        reach = self.objects[i].appearance.radius_m + self.scan_distance + self.robot.radius_m
        for turn in APPROACH_TURNS:
            angle = facing + turn
            point = (sx + reach * cos(angle), sy + reach * sin(angle))
            if not self.patrol.nearer_than(
                point, self.robot.radius_m + DETOUR_MARGIN_M, inclusive=True
            ):
                yield point

    def approach(self, i: int) -> str:
        """Drive to a spot to scan object i from; why it stopped, as `follow` says, or
        "unreachable"."""
        why = "refine"
        while why == "refine":
            path = next(
                filter(
                    None,
                    (self.plan(point, "object", target=i) for point in self.approach_points(i)),
                ),
                None,
            )
            if path is None:
                self.event("unreachable", object=i)
                return "unreachable"
            why = self.follow(path, target=i)
        return why

    def scan(self, i: int) -> None:
        """Stand at object i for the scan time, classify it, and let the operator judge."""
        o = self.objects[i]
        self.event("scan", object=i, scan_time_s=self.scan_time)
        finish = self.t + self.scan_time
        if not self.late_checked and self.operator.time_limit_s < finish:
            self.t = self.operator.time_limit_s
            self.check_clock()
            if self.end is not None:
                return
        x, y = self.position()
        # The camera keeps looking while the robot stands.
        self.sense(x, y, 0.0, finish - self.t)
        self.t = finish
        if self.end is not None:
            return
        ox, oy = o.position
        gap = max(0.0, hypot(x - ox, y - oy) - self.robot.radius_m - o.appearance.radius_m)
        classifier = self.patrol.classifier
        if o.dangerous:
            p_wrong = classifier.p_false_negative(self.scan_time, gap, o.appearance.trace)
        else:
            p_wrong = classifier.p_false_positive(self.scan_time, gap, o.appearance.clutter)
        wrong = self.draws.uniform() < p_wrong
        said = "harmless" if o.dangerous == wrong else "dangerous"
        self.classified[i] = said
        self.event("classified", object=i, said=said, gap_m=round(gap, 3), correct=not wrong)
        self.locate(i)  # standing at it, the camera locates it again, for the way round it
        if wrong:
            if o.dangerous:
                self.false_negatives += 1
            else:
                self.false_positives += 1
            if self.watch("false_negative" if o.dangerous else "false_positive"):
                return
        self.check_clock()

    def at_goal(self) -> None:
        """At the goal the operator checks every object: one never scanned was missed."""
        for i in range(len(self.objects)):
            if i not in self.classified and i not in self.missed:
                self.missed.add(i)
                self.sensing[i] = 2
                self.event("missed", object=i)
                if self.watch("missed"):
                    return
        correct = all(
            self.classified.get(o.index) == ("dangerous" if o.dangerous else "harmless")
            for o in self.objects
        )
        if correct:
            self.end = (COMPLETED, None, None)
        else:
            self.fail("objects left unclassified or misclassified")


#: The octagon's corner directions, as `circle_polygon` computes them.
_OCTAGON_COS, _OCTAGON_SIN = OCTAGON_DIRECTIONS[:, 0].copy(), OCTAGON_DIRECTIONS[:, 1].copy()


@kernel
def _octagon(cx, cy, clearance, cos8, sin8):
    """The octagon circumscribing `clearance` about (cx, cy), packed as `Polygons` packs
    `circle_polygon(cx, cy, clearance)`: (vertices, axes, below_at, above_at, box)."""
    big = clearance / COS_PI_8
    vertices = np.empty((8, 2))
    for k in range(8):
        vertices[k, 0] = cx + big * cos8[k]
        vertices[k, 1] = cy + big * sin8[k]
    axes = np.empty((8, 2))
    for k in range(8):
        nx = vertices[(k + 1) % 8, 1] - vertices[k, 1]
        ny = -(vertices[(k + 1) % 8, 0] - vertices[k, 0])
        length = math.sqrt(nx * nx + ny * ny)
        axes[k, 0], axes[k, 1] = nx / length, ny / length
    below_at, above_at = np.empty((1, 8)), np.empty((1, 8))
    for k in range(8):
        low, high = math.inf, -math.inf
        for v in range(8):
            proj = vertices[v, 0] * axes[k, 0] + vertices[v, 1] * axes[k, 1]
            low, high = min(low, proj), max(high, proj)
        below_at[0, k], above_at[0, k] = low + _EPS, high - _EPS
    box = (
        vertices[:, 0].min(),
        vertices[:, 1].min(),
        vertices[:, 0].max(),
        vertices[:, 1].max(),
    )
    return vertices.reshape(1, 8, 2), axes.reshape(1, 8, 2), below_at, above_at, box


@kernel
def detour(ax, ay, bx, by, cx, cy, clearance, statics):
    """The way a → b round the octagon circumscribing `clearance` about (cx, cy):
    (found, the points to pass through). None to pass when the segment a → b is clear of
    it; else the shortest way round it that is clear of the `statics` (packed `Polygons`),
    after first backing straight out when a is inside it (as after a scan, standing at the
    object); not found when there is none.

    The way round is a shortest path over {a, the octagon's corners, b}: ten points, and
    only the legs a detour can take are tested (from a, to b, along the octagon's edges: a
    chord between corners that are not neighbours crosses the octagon); Dijkstra's over
    them, the nearest unsettled point first and the lowest index on a tie."""
    vertices, axes, below_at, above_at, box = _octagon(
        cx, cy, clearance, _OCTAGON_COS, _OCTAGON_SIN
    )
    out = np.empty((0, 2))
    rx, ry = ax - cx, ay - cy
    reach = hypot(rx, ry)
    corner = clearance / COS_PI_8
    if reach < corner:
        ux, uy = (rx / reach, ry / reach) if reach > 1e-9 else (1.0, 0.0)
        ax, ay = cx + ux * corner * 1.01, cy + uy * corner * 1.01
        out = np.empty((1, 2))
        out[0, 0], out[0, 1] = ax, ay
    lox, hix = (ax, bx) if ax <= bx else (bx, ax)
    loy, hiy = (ay, by) if ay <= by else (by, ay)
    apart = lox > box[2] + _BOX or hix < box[0] - _BOX or loy > box[3] + _BOX or hiy < box[1] - _BOX
    if apart or not segment_blocks(ax, ay, bx, by, 0, axes, below_at, above_at, vertices):
        return True, out
    n = 10
    points = np.empty((n, 2))
    points[0, 0], points[0, 1] = ax, ay
    points[1:9] = vertices[0]
    points[9, 0], points[9, 1] = bx, by
    s_axes, s_below, s_above, s_vertices, s_boxes = statics
    inside_a = np.zeros(s_axes.shape[0], dtype=np.bool_)
    inside_b = np.zeros(s_axes.shape[0], dtype=np.bool_)
    for p in range(s_axes.shape[0]):
        inside_a[p] = point_inside(ax, ay, p, s_axes, s_below, s_above)
        inside_b[p] = point_inside(bx, by, p, s_axes, s_below, s_above)
    weights = np.full((n, n), math.inf)
    for leg in range(25):
        # a → anything, anything → b, the edges.
        if leg < 9:
            i, j = 0, leg + 1
        elif leg < 17:
            i, j = leg - 8, 9
        elif leg < 24:
            i, j = leg - 16, leg - 15
        else:
            i, j = 1, 8
        pix, piy, pjx, pjy = points[i, 0], points[i, 1], points[j, 0], points[j, 1]
        if segment_blocks(pix, piy, pjx, pjy, 0, axes, below_at, above_at, vertices):
            continue
        clear = True
        lox, hix = (pix, pjx) if pix <= pjx else (pjx, pix)
        loy, hiy = (piy, pjy) if piy <= pjy else (pjy, piy)
        for p in range(s_axes.shape[0]):
            if (i == 0 and inside_a[p]) or (j == n - 1 and inside_b[p]):
                continue
            if boxes_apart(lox, hix, loy, hiy, s_boxes, p):
                continue  # apart: cannot block it
            if segment_blocks(pix, piy, pjx, pjy, p, s_axes, s_below, s_above, s_vertices):
                clear = False
                break
        if clear:
            dx, dy = points[i, 0] - points[j, 0], points[i, 1] - points[j, 1]
            weights[i, j] = weights[j, i] = math.sqrt(dx * dx + dy * dy)
    dist = np.full(n, math.inf)
    dist[0] = 0.0
    previous = np.full(n, -1, dtype=np.int64)
    done = np.zeros(n, dtype=np.bool_)
    for _ in range(n):
        u, nearest = -1, math.inf
        for v in range(n):
            if not done[v] and (u < 0 or dist[v] < nearest):
                u, nearest = v, dist[v]
        if not math.isfinite(nearest):
            break
        done[u] = True
        for v in range(n):
            through = dist[u] + weights[u, v]
            if through < dist[v]:
                dist[v], previous[v] = through, u
    if not math.isfinite(dist[n - 1]):
        return False, out
    via = []
    node = previous[n - 1]
    while node > 0:
        via.append(node)
        node = previous[node]
    way = np.empty((out.shape[0] + len(via), 2))
    way[: out.shape[0]] = out
    for k in range(len(via)):
        way[out.shape[0] + k] = points[via[len(via) - 1 - k]]
    return True, way


@kernel
def plan_path(sx, sy, gx, gy, graph, u, at, sigma, to_object, found, radii, statics, cap, corner):
    """`Mission.plan` from (sx, sy) to (gx, gy) over the planner's `graph` (its
    `kernel_args`), displaced by sigma × two normals from the uniforms `u` at `at` (two must
    be left): (found, then the path's points, segments, cumulative and end speeds as
    `path_arrays` gives them). No path takes no draws."""
    bounds, nodes, to_before, to_after, dist, hop, obstacles, cores, memo = graph
    corners = plan_corners_to(
        sx, sy, gx, gy, bounds, nodes, to_before, to_after, dist, hop, obstacles, cores, memo,
        not to_object,
    )  # fmt: skip
    none = np.empty((0, 2)), np.empty((0, 5)), np.empty(0), np.empty(0)
    if corners[0] == 2:
        return False, none[0], none[1], none[2], none[3]
    points = corner_points(sx, sy, gx, gy, nodes, corners)
    return True, *route(points, u, at, sigma, to_object, found, radii, statics, cap, corner)


@kernel
def corner_points(sx, sy, gx, gy, nodes, corners):
    """The points of a planned path from the planner's `corners` (see
    `VisibilityGraph.corners`, never "no path") between (sx, sy) and (gx, gy)."""
    inner = corners.shape[0] - 1 if corners[0] == 1 else 0
    points = np.empty((inner + 2, 2))
    points[0, 0], points[0, 1] = sx, sy
    for k in range(inner):
        node = corners[k + 1]
        points[k + 1, 0], points[k + 1, 1] = nodes[node, 0], nodes[node, 1]
    points[inner + 1, 0], points[inner + 1, 1] = gx, gy
    return points


@kernel
def route(points, u, at, sigma, to_object, found, radii, statics, cap, corner):
    """The path the robot drives for the planned `points` (n, 2): each after the start
    displaced by sigma × two normals from `u` at `at` (the robot's error about where it is on
    the map), the last too unless `to_object` (what it sees it places relative to itself);
    round the `found` objects (k, 2) of `radii` (k,); as `path_arrays` gives it."""
    k = at[0]
    zx, zy = normal_pair(u[k], u[k + 1])
    at[0] = k + 2
    dx, dy = sigma * zx, sigma * zy
    points = points.copy()
    last = points.shape[0] - 1 if to_object else points.shape[0]
    for q in range(1, last):
        points[q, 0], points[q, 1] = points[q, 0] - dx, points[q, 1] - dy
    if found.shape[0]:
        points = around_objects(points, found, radii, statics)
    return path_arrays(points, cap, corner)


@kernel
def around_objects(points, found, radii, statics):
    """The path `points` (n, 2) with a detour round each found object it would run into:
    `found` (k, 2) where the robot believes them, `radii` (k,) theirs plus the robot's.

    The planner's corner graph holds only the static obstacles (it is shared by every run
    with this padding); the few objects found in a run are skirted here instead, along
    the shorter way round each one's octagon. Padding is how far the robot keeps from
    obstacles; a suspicious object is something it drives up to on purpose, so the room
    kept round one is a fixed margin (twice DETOUR_MARGIN_M, else DETOUR_MARGIN_M), and a
    detour is checked against the static obstacles grown by the robot's radius and that
    margin alone (`statics`)."""
    margins = (2 * DETOUR_MARGIN_M, DETOUR_MARGIN_M)
    result = [(points[0, 0], points[0, 1])]
    for q in range(1, points.shape[0]):
        bx, by = points[q, 0], points[q, 1]
        for i in range(found.shape[0]):
            cx, cy = found[i, 0], found[i, 1]
            widest = (radii[i] + margins[0]) / COS_PI_8
            ax, ay = result[-1]
            if _point_segment(cx, cy, ax, ay, bx, by) >= widest:
                continue  # far from this leg: nothing to go round
            for margin in margins:
                ok, way = detour(ax, ay, bx, by, cx, cy, radii[i] + margin, statics)
                if ok:
                    for k in range(way.shape[0]):
                        result.append((way[k, 0], way[k, 1]))
                    break
        result.append((bx, by))
    out = np.empty((len(result), 2))
    for k in range(len(result)):
        out[k, 0], out[k, 1] = result[k]
    return out
