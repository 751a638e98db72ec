"""The mission: drive to the goal, go and scan every object found on the way, classify it.

A run (paper §5.2) starts with the robot at the start and six suspicious objects placed at
random; it ends when the robot reaches the goal, when the operator interrupts, or when the
run cannot finish (no path, stuck, past the time cap). Paths come from the planner (static
obstacles, shared by every run with the same padding), with detours round the objects the
robot has found added here.
"""

from __future__ import annotations

import bisect
import functools
import math
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from trustcli.sim.compiled import (
    COMPILED,
    dot2,
    generator_state,
    hypot,
    kernel,
    matmul2,
    next_double,
)
from trustcli.sim.motion import ARRIVE_M, STRAIGHT_RAD, _Path, path_arrays
from trustcli.sim.operator import COMPLETED
from trustcli.sim.planner import (
    _BOX,
    _EPS,
    Polygons,
    VisibilityGraph,
    boxes_apart,
    circle_polygon,
    plan_corners_to,
    point_inside,
    segment_blocks,
)
from trustcli.sim.world import Appearance, Patrol, nearer_than_kernel

#: The least room a detour round a found object keeps, beyond the robot's radius [m].
DETOUR_MARGIN_M = 0.15
#: The sides of an object tried in turn to scan it from, relative to the robot's side [rad].
APPROACH_TURNS = tuple(
    sign * k * math.pi / 8 for k in range(9) for sign in ((1,) if k in (0, 8) else (1, -1))
)


@dataclass(frozen=True, slots=True)
class SuspiciousObject:
    """One of the run's objects: where it is, what it looks like, what it really is."""

    index: int
    position: tuple[float, float]
    appearance: Appearance
    dangerous: bool


def place_objects(patrol: Patrol, rng: np.random.Generator) -> tuple[SuspiciousObject, ...]:
    """The run's objects: each in a region chosen in proportion to its area, uniformly within
    it, clear of obstacles and of the others (rejection sampling)."""
    world = patrol.world
    if "regions" not in patrol._arrays:
        rects = np.array([r for _, r in world.regions], dtype=float)
        areas = (rects[:, 2] - rects[:, 0]) * (rects[:, 3] - rects[:, 1])
        # A region by area is numpy's `rng.choice(len(rects), p=areas / areas.sum())`, done
        # as numpy does it (one uniform draw against the normalised cumulative sum; a test
        # holds the two equal) without its per-call checks.
        cdf = (areas / areas.sum()).cumsum()
        cdf = cdf / cdf[-1]
        patrol._arrays["regions"] = (rects, cdf, rects.tolist(), cdf.tolist())
    rects, cdf_array, corners, cdf = patrol._arrays["regions"]
    objects: list[SuspiciousObject] = []
    pcg = generator_state(rng)
    placed = np.empty((world.object_count, 2))
    shapes, boxes = patrol.obstacle_arrays()
    for index in range(world.object_count):
        appearance = world.appearances[int(rng.integers(len(world.appearances)))]
        dangerous = bool(rng.random() < world.p_dangerous)
        if pcg.shape[0]:  # the rejection sampling below, by a kernel drawing from `rng`
            found, x, y = _place(
                pcg, cdf_array, rects, world.clearance_m + appearance.radius_m,
                world.separation_m, placed[:index], shapes, boxes,
            )  # fmt: skip
            if not found:  # pragma: no cover - the scenario check guarantees room
                raise RuntimeError("no room for the objects")
            placed[index] = x, y
            objects.append(SuspiciousObject(index, (x, y), appearance, dangerous))
            continue
        for _ in range(10_000):
            x0, y0, x1, y1 = corners[bisect.bisect_right(cdf, rng.random())]
            point = (x0 + (x1 - x0) * rng.random(), y0 + (y1 - y0) * rng.random())
            if patrol.nearer_than(point, world.clearance_m + appearance.radius_m):
                continue
            if any(math.dist(point, o.position) < world.separation_m for o in objects):
                continue
            break
        else:  # pragma: no cover - the scenario check guarantees room
            raise RuntimeError("no room for the objects")
        objects.append(
            SuspiciousObject(index, (float(point[0]), float(point[1])), appearance, dangerous)
        )
    return tuple(objects)


@kernel
def _place(pcg, cdf, rects, margin, separation, placed, shapes, boxes):
    """`place_objects`' rejection sampling of one object's position, its draws from the PCG64
    state `pcg` (as `rng.random()` makes them): (found, x, y)."""
    for _ in range(10_000):
        u = next_double(pcg)
        k = 0  # bisect_right(cdf, u)
        while k < cdf.shape[0] and cdf[k] <= u:
            k += 1
        x0, y0, x1, y1 = rects[k, 0], rects[k, 1], rects[k, 2], rects[k, 3]
        x = x0 + (x1 - x0) * next_double(pcg)
        y = y0 + (y1 - y0) * next_double(pcg)
        if nearer_than_kernel(x, y, margin, False, shapes, boxes):
            continue
        clear = True
        for j in range(placed.shape[0]):
            if hypot(x - placed[j, 0], y - placed[j, 1]) < separation:
                clear = False
                break
        if clear:
            return True, x, y
    return False, 0.0, 0.0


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
                here = self.position()
                i = min(self.queue, key=lambda j: math.dist(here, self.sensed[j]))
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

    def plan(self, goal, kind: str, target: int | None = None) -> _Path | None:
        """A path from here to `goal`: to the route's end ("route") or to an object ("object"),
        around the objects the robot has found (all but the `target` it is going to scan)."""
        if COMPILED and type(self.planner) is VisibilityGraph:
            return self._plan_compiled(goal, kind, target)
        points = self.planner.plan(self.position(), tuple(goal))
        if points is None:
            return None
        # The robot's estimate of where it is on the map is off, the more so the faster it
        # goes; it drives the planned path displaced by that error, while what it sees
        # (objects, and the spot to scan one from) it places relative to itself.
        sigma = self.robot.position_error_m + self.robot.position_error_s * self.cap
        dx, dy = sigma * self.noise.normal(), sigma * self.noise.normal()
        last = len(points) - 1 if kind == "object" else len(points)
        points = [points[0]] + [
            (x - dx, y - dy) if k < last else (x, y) for k, (x, y) in enumerate(points) if k > 0
        ]
        known = [i for i in self.sensed if i != target]
        if known:
            points = self.around_objects(points, known)
        tolerance = self.robot.goal_tolerance_m if kind == "route" else ARRIVE_M
        return _Path(points, self.cap, self.robot.corner_speed_mps, kind, tolerance)

    def _plan_compiled(self, goal, kind: str, target: int | None) -> _Path | None:
        """`plan` with the planner's corners, the displacement, the detours and the path's
        numbers each computed by a kernel: the same path, bit for bit."""
        x, y = self.position()
        gx, gy = float(goal[0]), float(goal[1])
        robot, noise = self.robot, self.noise
        sigma = robot.position_error_m + robot.position_error_s * self.cap
        known = [i for i in self.sensed if i != target]
        found = np.array([self.sensed[i] for i in known], dtype=float).reshape(-1, 2)
        radii = np.array([self.objects[i].appearance.radius_m + robot.radius_m for i in known])
        statics = self.patrol.planner_for(DETOUR_MARGIN_M).obstacles.packed
        tolerance = robot.goal_tolerance_m if kind == "route" else ARRIVE_M
        # One kernel call: the corners, then (with the two normals drawn next) the path.
        status, kept, segments, cumulative, end_speeds = plan_path(
            x, y, gx, gy, self.planner.kernel_args(), noise.block, noise.used(), sigma,
            kind == "object", found, radii, statics, self.cap, robot.corner_speed_mps,
        )  # fmt: skip
        if status == 2:
            return None
        if status == 0:
            noise.skip(2)
            return _Path.from_arrays(kept, segments, cumulative, end_speeds, kind, tolerance)
        # The drawn normals ran out: the same steps, one call each, with new draws.
        corners = self.planner.corners((x, y), (gx, gy))
        dx, dy = sigma * noise.normal(), sigma * noise.normal()
        points = route_points(
            x, y, gx, gy, self.planner.nodes, corners, dx, dy, kind == "object", found, radii,
            statics,
        )  # fmt: skip
        return _Path.from_points(points, self.cap, robot.corner_speed_mps, kind, tolerance)

    def around_objects(self, points: list, known: list[int]) -> list:
        """The planned path with a detour round each found object it would run into.

        The planner's corner graph holds only the static obstacles (it is shared by every run
        with this padding); the few objects found in a run are skirted here instead, along
        the shorter way round each one's octagon. Padding is how far the robot keeps from
        obstacles; a suspicious object is something it drives up to on purpose, so the room
        kept round one is a fixed margin, and a detour is checked against the static
        obstacles grown by the robot's radius and that margin alone.
        """
        margins = (2 * DETOUR_MARGIN_M, DETOUR_MARGIN_M)
        statics = self.patrol.planner_for(DETOUR_MARGIN_M).obstacles
        if COMPILED:
            found = np.array([self.sensed[i] for i in known], dtype=float)
            radii = np.array(
                [self.objects[i].appearance.radius_m + self.robot.radius_m for i in known]
            )
            way = around_objects(np.array(points, dtype=float), found, radii, statics.packed)
            return list(map(tuple, way.tolist()))
        result = [(float(points[0][0]), float(points[0][1]))]
        for q in points[1:]:
            b = (float(q[0]), float(q[1]))
            for i in known:
                centre = self.sensed[i]
                radius = self.objects[i].appearance.radius_m + self.robot.radius_m
                widest = (radius + margins[0]) / math.cos(math.pi / 8)
                if _segment_distance(result[-1], b, centre) >= widest:
                    continue  # far from this leg: nothing to go round
                for margin in margins:
                    clearance = radius + margin
                    octagon = Polygons([circle_polygon(*centre, clearance)])
                    detour = _detour(result[-1], b, octagon, statics, centre, clearance)
                    if detour is not None:
                        result.extend(detour)
                        break
            result.append(b)
        return result

    def approach_points(self, i: int) -> Iterator[tuple[float, float]]:
        """Where the robot may stand to scan object i: scan_distance from its surface as the
        camera places it; first on the side the robot comes from, then ever further round,
        skipping spots too close to an obstacle for the robot to stand on."""
        sx, sy = self.sensed[i]
        x, y = self.position()
        facing = math.atan2(y - sy, x - sx)
        reach = self.objects[i].appearance.radius_m + self.scan_distance + self.robot.radius_m
        for turn in APPROACH_TURNS:
            angle = facing + turn
            point = (sx + reach * math.cos(angle), sy + reach * math.sin(angle))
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
        gap = max(0.0, math.dist((x, y), o.position) - self.robot.radius_m - o.appearance.radius_m)
        classifier = self.patrol.classifier
        if o.dangerous:
            p_wrong = classifier.p_false_negative(self.scan_time, gap, o.appearance.trace)
        else:
            p_wrong = classifier.p_false_positive(self.scan_time, gap, o.appearance.clutter)
        wrong = self.rng.random() < p_wrong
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
            if i not in self.classified and not self.missed_flags[i]:
                self.missed_flags[i] = True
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


def _segment_distance(
    a: tuple[float, float], b: tuple[float, float], p: tuple[float, float]
) -> float:
    """Distance from point p to the segment a–b [m]."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    length2 = dx * dx + dy * dy
    u = 0.0
    if length2 > 0:
        u = min(max(((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length2, 0.0), 1.0)
    return math.hypot(p[0] - (a[0] + u * dx), p[1] - (a[1] + u * dy))


@functools.cache
def _legs(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Index pairs (i < j) over {0: a, 1 … n-2: a polygon's corners in order, n-1: b} of the
    legs a detour may take: a or b with anything, and each polygon edge."""
    pairs = [(0, j) for j in range(1, n)] + [(i, n - 1) for i in range(1, n - 1)]
    pairs += [(i, i + 1) for i in range(1, n - 2)] + [(1, n - 2)]
    ii, jj = np.array(pairs).T
    return ii, jj


def _detour(
    a: tuple[float, float],
    b: tuple[float, float],
    octagon: Polygons,
    statics: Polygons,
    centre: tuple[float, float],
    clearance: float,
) -> list[tuple[float, float]] | None:
    """Points to pass through on the way a → b round the `octagon` (circumscribing
    `clearance` about `centre`): [] when the segment a → b is clear of it; else the shortest
    way round it that is clear of the static obstacles, after first backing straight out when
    a is inside it (as after a scan, standing at the object); None when there is none.

    The way round is a shortest path over {a, the octagon's corners, b}: ten points, so the
    visibility test is one vectorised call and the search a few steps of Dijkstra's.
    """
    out = []
    ax, ay = a[0] - centre[0], a[1] - centre[1]
    # np.linalg.norm, not math.hypot: they differ in the last bit, and a run follows its bits.
    reach = float(np.linalg.norm((ax, ay)))
    corner = clearance / math.cos(math.pi / 8)  # the octagon's corners are this far out
    if reach < corner:
        ux, uy = (ax / reach, ay / reach) if reach > 1e-9 else (1.0, 0.0)
        a = (centre[0] + ux * corner * 1.01, centre[1] + uy * corner * 1.01)
        out.append(a)
    if not octagon.blocking(a, b):
        return out
    points = np.vstack([a, octagon.polygons[0], b])
    n = len(points)
    # The legs worth testing: from a or to b, a → b, and along the octagon's edges; a chord
    # between corners that are not neighbours crosses the octagon.
    ii, jj = _legs(n)
    lengths = np.linalg.norm(points[ii] - points[jj], axis=1)
    below, above = octagon.sides(points)
    open_ = ~octagon.blocks(points[ii], points[jj], (below[ii], above[ii]), (below[jj], above[jj]))[
        :, 0
    ]
    ii, jj, lengths = ii[open_], jj[open_], lengths[open_]
    # Legs may start at a or end at b inside a static margin, as the planner's own legs do.
    below, above = statics.sides(points)
    in_statics = statics.blocks(
        points[ii], points[jj], (below[ii], above[ii]), (below[jj], above[jj])
    )
    inside = Polygons.inside((below, above))
    in_statics[ii == 0] &= ~inside[0]
    in_statics[jj == n - 1] &= ~inside[-1]
    clear = ~in_statics.any(axis=1)
    weights = [[math.inf] * n for _ in range(n)]
    for i, j, length in zip(ii[clear].tolist(), jj[clear].tolist(), lengths[clear].tolist()):
        weights[i][j] = weights[j][i] = length
    # Dijkstra's over ten points: nearest unsettled point first, the lowest index on a tie.
    dist = [math.inf] * n
    dist[0] = 0.0
    previous = [-1] * n
    done = [False] * n
    for _ in range(n):
        u, nearest = -1, math.inf
        for v in range(n):
            if not done[v] and (u < 0 or dist[v] < nearest):
                u, nearest = v, dist[v]
        if not math.isfinite(nearest):
            break
        done[u] = True
        for v in range(n):
            through = dist[u] + weights[u][v]
            if through < dist[v]:
                dist[v], previous[v] = through, u
    if not math.isfinite(dist[-1]):
        return None
    via, node = [], previous[-1]
    while node > 0:
        via.append((float(points[node][0]), float(points[node][1])))
        node = previous[node]
    return out + via[::-1]


#: The octagon's corner directions, as `circle_polygon` computes them (numpy's cos and sin).
_OCTAGON_COS, _OCTAGON_SIN = (
    (f(np.arange(8) * (math.pi / 4) + math.pi / 8)) for f in (np.cos, np.sin)
)
_COS_PI_8 = math.cos(math.pi / 8)


@kernel
def _octagon(cx, cy, clearance, cos8, sin8):
    """`Polygons([circle_polygon(cx, cy, clearance)])` packed, as (vertices, axes, below_at,
    above_at, box): the same numbers, bit for bit."""
    big = clearance / _COS_PI_8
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
            proj = matmul2(vertices[v, 0], axes[k, 0], vertices[v, 1], axes[k, 1])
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
def _detour_kernel(ax, ay, bx, by, cx, cy, clearance, statics):
    """`_detour` round the octagon circumscribing `clearance` about (cx, cy): (found, the
    points to pass through)."""
    vertices, axes, below_at, above_at, box = _octagon(
        cx, cy, clearance, _OCTAGON_COS, _OCTAGON_SIN
    )
    out = np.empty((0, 2))
    rx, ry = ax - cx, ay - cy
    reach = math.sqrt(dot2(rx, rx, ry, ry))
    corner = clearance / _COS_PI_8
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
        # The legs `_legs(10)` lists, in its order: a → anything, anything → b, the edges.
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
                continue  # apart: cannot block it (`Polygons.blocking`)
            if segment_blocks(pix, piy, pjx, pjy, p, s_axes, s_below, s_above, s_vertices):
                clear = False
                break
        if clear:
            dx, dy = points[i, 0] - points[j, 0], points[i, 1] - points[j, 1]
            weights[i, j] = weights[j, i] = math.sqrt(dx * dx + dy * dy)
    # Dijkstra's over ten points: nearest unsettled point first, the lowest index on a tie.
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
def _segment_distance_kernel(ax, ay, bx, by, px, py):
    """`_segment_distance` in plain floats."""
    dx, dy = bx - ax, by - ay
    length2 = dx * dx + dy * dy
    u = 0.0
    if length2 > 0:
        u = min(max(((px - ax) * dx + (py - ay) * dy) / length2, 0.0), 1.0)
    return hypot(px - (ax + u * dx), py - (ay + u * dy))


@kernel
def plan_path(
    sx, sy, gx, gy, graph, normals, used, sigma, to_object, found, radii, statics, cap, corner
):
    """`Mission.plan` from (sx, sy) to (gx, gy) over the planner's `graph` (its
    `kernel_args`), with the displacement drawn as sigma × the two normals after `used` in
    `normals`: (status, then the path's points, segments, cumulative and end speeds as
    `path_arrays` gives them). Status 0: a path, the two normals used; 2: no path, none
    drawn; 1: a path, but the normals ran out (nothing else is returned)."""
    bounds, nodes, to_before, to_after, dist, hop, obstacles, cores, memo = graph
    corners = plan_corners_to(
        sx, sy, gx, gy, bounds, nodes, to_before, to_after, dist, hop, obstacles, cores, memo,
        not to_object,
    )  # fmt: skip
    none = np.empty((0, 2)), np.empty((0, 5)), np.empty(0), np.empty(0)
    if corners[0] == 2:
        return 2, none[0], none[1], none[2], none[3]
    if used + 2 > normals.shape[0]:
        return 1, none[0], none[1], none[2], none[3]
    dx, dy = sigma * normals[used], sigma * normals[used + 1]
    points = route_points(sx, sy, gx, gy, nodes, corners, dx, dy, to_object, found, radii, statics)
    kept, segments, cumulative, end_speeds = path_arrays(points, cap, corner, STRAIGHT_RAD)
    return 0, kept, segments, cumulative, end_speeds


@kernel
def route_points(sx, sy, gx, gy, nodes, corners, dx, dy, to_object, found, radii, statics):
    """The points `Mission.plan` drives through, from the planner's `corners` (see
    `VisibilityGraph.corners`, never "no path") between (sx, sy) and (gx, gy): each after the
    start displaced by (−dx, −dy), the last too unless `to_object`; round the `found` objects
    (k, 2) of `radii` (k,) when there are any."""
    inner = corners.shape[0] - 1 if corners[0] == 1 else 0
    points = np.empty((inner + 2, 2))
    points[0, 0], points[0, 1] = sx, sy
    for k in range(inner):
        node = corners[k + 1]
        points[k + 1, 0], points[k + 1, 1] = nodes[node, 0] - dx, nodes[node, 1] - dy
    if to_object:
        points[inner + 1, 0], points[inner + 1, 1] = gx, gy
    else:
        points[inner + 1, 0], points[inner + 1, 1] = gx - dx, gy - dy
    if found.shape[0] == 0:
        return points
    return around_objects(points, found, radii, statics)


@kernel
def around_objects(points, found, radii, statics):
    """`Mission.around_objects` over the path `points` (n, 2), round the objects found at
    `found` (k, 2) with their radii plus the robot's (k,): the path with its detours."""
    margins = (2 * DETOUR_MARGIN_M, DETOUR_MARGIN_M)
    result = [(points[0, 0], points[0, 1])]
    for q in range(1, points.shape[0]):
        bx, by = points[q, 0], points[q, 1]
        for i in range(found.shape[0]):
            cx, cy = found[i, 0], found[i, 1]
            widest = (radii[i] + margins[0]) / _COS_PI_8
            ax, ay = result[-1]
            if _segment_distance_kernel(ax, ay, bx, by, cx, cy) >= widest:
                continue  # far from this leg: nothing to go round
            for margin in margins:
                ok, way = _detour_kernel(ax, ay, bx, by, cx, cy, radii[i] + margin, statics)
                if ok:
                    for k in range(way.shape[0]):
                        result.append((way[k, 0], way[k, 1]))
                    break
        result.append((bx, by))
    out = np.empty((len(result), 2))
    for k in range(len(result)):
        out[k, 0], out[k, 1] = result[k]
    return out
