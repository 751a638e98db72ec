"""One run of the patrol command on pymunk: the robot drives, scans and classifies; the
operator watches.

A run (paper §5.2) starts with the robot at the start and six suspicious objects placed at
random; it ends when the robot reaches the goal, when the operator interrupts, or when the
run cannot finish (no path, stuck, past the time cap). docs/simulator.md describes the model.

Time is stepped only when something can happen that needs it:

- while the robot manoeuvres (accelerates, brakes, turns), pymunk steps it at the scenario's
  time step, with the controller and sensor updated every control period;
- while it cruises straight at its capped speed, no force acts (actuation noise scales with
  the commanded force, so it is zero too) and nothing can be hit (the planned path keeps
  `padding` from obstacles), so it is moved in closed form to the next point where anything
  changes: an object coming into sensor range, braking for a bend, a change of ground, the
  operator's time limit;
- while it stands and scans, time jumps by the scan time.

And while it manoeuvres clear of every shape, the free body's motion is integrated here with
Chipmunk's own arithmetic (`_Run.drift`), bit for bit, so pymunk steps it only near something.

Every random draw comes from the run's generator, in a fixed order, so a run is a function of
(scenario, behavior, operator, seed).
"""

from __future__ import annotations

import bisect
import functools
import itertools
import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pymunk

from trustcli.core.behavior import Behavior
from trustcli.sim.planner import Polygons, circle_polygon
from trustcli.sim.world import Appearance, OperatorModel, Patrol

ROBOT, OBSTACLE, OBJECT = 1, 2, 3
#: The robot's query category, so sweeps ahead of it never find the robot itself.
_ROBOT_CATEGORY = 0b10
_NOT_ROBOT = pymunk.ShapeFilter(mask=pymunk.ShapeFilter.ALL_MASKS() ^ _ROBOT_CATEGORY)

COMPLETED, INTERRUPTED, FAILED = "completed", "interrupted", "failed"

#: How near the robot must be to an approach point to scan from it, and how slowly moving.
ARRIVE_M, ARRIVE_MPS = 0.1, 0.15
#: Cruise is closed-form only when velocity error and cross-track error are below these.
CRUISE_MPS, CRUISE_M = 0.02, 0.03
#: Braking is planned at this share of the maximum acceleration, keeping margin for noise.
BRAKE_SHARE = 0.7
#: Nearer than this to an object it is about to scan, the robot locates it again [m].
REFINE_M = 2.0
#: The least room a detour round a found object keeps, beyond the robot's radius [m].
DETOUR_MARGIN_M = 0.15
#: The sides of an object tried in turn to scan it from, relative to the robot's side [rad].
APPROACH_TURNS = tuple(
    sign * k * math.pi / 8 for k in range(9) for sign in ((1,) if k in (0, 8) else (1, -1))
)
#: Free motion is integrated here, not by pymunk, only this far from every shape [m]...
FREE_MARGIN_M = 0.01
#: ... within discs found by asking pymunk for the nearest shape up to this far [m].
FREE_QUERY_M = 4.0
#: A path bend smaller than this is driven through without slowing [rad].
STRAIGHT_RAD = math.radians(15)


@dataclass(frozen=True, slots=True)
class SuspiciousObject:
    """One of the run's objects: where it is, what it looks like, what it really is."""

    index: int
    position: tuple[float, float]
    appearance: Appearance
    dangerous: bool


@dataclass(frozen=True, slots=True)
class Interruption:
    reason: str  # late | contact | false_positive | false_negative | missed
    at_s: float
    category: str
    phrase: str


@dataclass
class RunResult:
    """What happened in one run. `record()` is its JSON line; `path` is kept for pictures."""

    run: int
    seed: int
    behavior: Behavior
    operator: str
    outcome: str
    duration_s: float
    contacts: int
    missed: int
    false_positives: int
    false_negatives: int
    classified: int
    interruption: Interruption | None
    failure: str | None
    events: list[dict[str, Any]]
    objects: tuple[SuspiciousObject, ...]
    said: dict[int, str]
    path: np.ndarray
    stepped_s: float

    @property
    def completed(self) -> bool:
        return self.outcome == COMPLETED

    def record(self) -> dict[str, Any]:
        record: dict[str, Any] = {
            "kind": "run",
            "schema_version": 1,
            "run": self.run,
            "seed": self.seed,
            "behavior": self.behavior.as_dict(),
            "operator": self.operator,
            "outcome": self.outcome,
            "duration_s": round(self.duration_s, 3),
            "contacts": self.contacts,
            "missed": self.missed,
            "false_positives": self.false_positives,
            "false_negatives": self.false_negatives,
            "classified": self.classified,
        }
        if self.interruption is not None:
            i = self.interruption
            record["interruption"] = {
                "reason": i.reason,
                "at_s": round(i.at_s, 3),
                "feedback": {"category": i.category, "phrase": i.phrase},
            }
        if self.failure is not None:
            record["failure"] = self.failure
        record["objects"] = [
            {
                "position": [round(o.position[0], 3), round(o.position[1], 3)],
                "appearance": o.appearance.name,
                "dangerous": o.dangerous,
                "said": self.said.get(o.index),
            }
            for o in self.objects
        ]
        record["events"] = self.events
        return record


def place_objects(patrol: Patrol, rng: np.random.Generator) -> tuple[SuspiciousObject, ...]:
    """The run's objects: each in a region chosen in proportion to its area, uniformly within
    it, clear of obstacles and of the others (rejection sampling)."""
    world = patrol.world
    rects = np.array([r for _, r in world.regions], dtype=float)
    areas = (rects[:, 2] - rects[:, 0]) * (rects[:, 3] - rects[:, 1])
    # A region by area is numpy's `rng.choice(len(rects), p=areas / areas.sum())`, done as
    # numpy does it (one uniform draw against the normalised cumulative sum; a test holds
    # the two equal) without its per-call checks.
    cdf = (areas / areas.sum()).cumsum()
    cdf = (cdf / cdf[-1]).tolist()
    corners = rects.tolist()
    objects: list[SuspiciousObject] = []
    for index in range(world.object_count):
        appearance = world.appearances[int(rng.integers(len(world.appearances)))]
        dangerous = bool(rng.random() < world.p_dangerous)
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


class _Path:
    """A polyline with what the controller asks of it: progress, lookahead, braking.

    Plain floats, not numpy: the controller asks these questions every control period about
    a path of a handful of points, where numpy's per-call cost would dominate.
    """

    def __init__(self, points, cap: float, corner: float, kind: str, tolerance: float):
        pts = [(float(points[0][0]), float(points[0][1]))]
        for q in points[1:]:
            q = (float(q[0]), float(q[1]))
            if math.dist(q, pts[-1]) > 1e-9:
                pts.append(q)
        if len(pts) == 1:
            pts.append(pts[0])
        self.points = pts
        self.kind, self.tolerance = kind, tolerance
        #: Per segment k: start (ax, ay), unit direction (ux, uy), length.
        self.segments = []
        self.cumulative = [0.0]
        for (ax, ay), (bx, by) in itertools.pairwise(pts):
            length = math.hypot(bx - ax, by - ay)
            ux, uy = ((bx - ax) / length, (by - ay) / length) if length > 0 else (1.0, 0.0)
            self.segments.append((ax, ay, ux, uy, length))
            self.cumulative.append(self.cumulative[-1] + length)
        self.total = self.cumulative[-1]
        # The speed allowed through each later point: full speed for a slight bend, the
        # corner speed for a real one; a stop at the end.
        self.end_speeds = []
        for k in range(1, len(self.segments)):
            cos = (
                self.segments[k - 1][2] * self.segments[k][2]
                + self.segments[k - 1][3] * self.segments[k][3]
            )
            straight = math.acos(max(-1.0, min(1.0, cos))) < STRAIGHT_RAD
            self.end_speeds.append(cap if straight else min(cap, corner))
        self.end_speeds.append(0.0)
        self.segment = 0

    @property
    def end(self) -> tuple[float, float]:
        return self.points[-1]

    def locate(self, x: float, y: float) -> tuple[float, float]:
        """Arc length of the point of the path nearest (x, y), searching from the current
        segment forward (never back), and the distance to it."""
        # Clamps are written out, not min(max(…)): this runs every control period.
        best_s, best_d, best_k = 0.0, math.inf, self.segment
        segments = self.segments
        for k in range(self.segment, min(self.segment + 3, len(segments))):
            ax, ay, ux, uy, length = segments[k]
            u = (x - ax) * ux + (y - ay) * uy
            if u < 0.0:
                u = 0.0
            elif u > length:
                u = length
            d = math.hypot(x - ax - u * ux, y - ay - u * uy)
            if d < best_d - 1e-9:
                best_s, best_d, best_k = self.cumulative[k] + u, d, k
        self.segment = best_k
        return best_s, best_d

    def point_at(self, s: float) -> tuple[float, float]:
        if s < 0.0:
            s = 0.0
        elif s > self.total:
            s = self.total
        k = min(bisect.bisect_right(self.cumulative, s) - 1, len(self.segments) - 1)
        ax, ay, ux, uy, _ = self.segments[k]
        u = s - self.cumulative[k]
        return ax + u * ux, ay + u * uy

    def allowed_speed(self, s: float, brake: float) -> float:
        """The fastest speed at arc length s from which every later bend and the end can still
        be taken at its speed, braking at `brake` [m/s²]."""
        best = math.inf
        cumulative, end_speeds = self.cumulative, self.end_speeds
        for k in range(self.segment, len(self.segments)):
            ahead = cumulative[k + 1] - s
            if ahead >= -1e-9:
                speed = math.sqrt(end_speeds[k] ** 2 + 2 * brake * (ahead if ahead > 0.0 else 0.0))
                if speed < best:
                    best = speed
                if best * best < 2 * brake * ahead:
                    break  # every later point is further than `best` needs to stop from
        return best

    def cruise_room(self, s: float, cap: float, brake: float) -> float:
        """How far past s the allowed speed stays at least `cap` [m]."""
        best = math.inf
        for k in range(self.segment, len(self.segments)):
            ahead = self.cumulative[k + 1] - s
            if ahead > 0:
                end = min(self.end_speeds[k], cap)
                best = min(best, ahead - (cap * cap - end * end) / (2 * brake))
        return best if best < math.inf else 0.0


@dataclass
class _Noise:
    """Standard normals from the run's generator, drawn 256 at a time: a draw costs a list pop."""

    rng: np.random.Generator
    _normal: list = field(default_factory=list)

    def normal(self) -> float:
        if not self._normal:
            self._normal = self.rng.standard_normal(256).tolist()[::-1]
        return self._normal.pop()


class _Run:
    """The state of one run. Positions are (x, y) tuples of floats [m]."""

    def __init__(
        self,
        patrol: Patrol,
        behavior: Behavior,
        operator: OperatorModel,
        rng: np.random.Generator,
        run: int,
        seed: int,
        record_path: bool,
    ):
        self.patrol, self.behavior, self.operator, self.rng = patrol, behavior, operator, rng
        self.run_index, self.seed, self.record_path = run, seed, record_path
        values = patrol.behavior_values(behavior)
        self.cap = values["speed"]
        self.padding = values["padding"]
        self.scan_time = values["scan_time"]
        self.scan_distance = values["scan_distance"]
        self.robot, self.sensor, self.timing = patrol.robot, patrol.sensor, patrol.timing
        self.planner = patrol.planner_for(self.padding)
        self.brake = BRAKE_SHARE * self.robot.max_acceleration_mps2
        self.noise = _Noise(rng)

        self.objects = place_objects(patrol, rng)
        n = len(self.objects)
        self.detected = [False] * n
        self.in_range = [False] * n
        self.missed_flags = [False] * n
        self.classified: dict[int, str] = {}
        self.queue: list[int] = []
        #: Where the robot believes each detected object is (its camera's estimate).
        self.sensed: dict[int, tuple[float, float]] = {}
        self.refined: set[int] = set()
        #: Where the camera last looked at every object, and how far the robot may move from
        #: there before any unnoticed object can come into range [m] (see `sense`).
        self.sense_slack = (0.0, 0.0, -math.inf)

        self.t = 0.0
        self.stepped_s = 0.0
        self.events: list[dict[str, Any]] = []
        self.path_log: list[tuple[float, float, float]] = []
        self.contacts = 0
        self.false_positives = 0
        self.false_negatives = 0
        self.late_checked = False
        self.end: tuple[str, Interruption | None, str | None] | None = None
        self.pending_contacts: list[tuple[str, int | None]] = []
        self._build_space()

    # ---- the world --------------------------------------------------------------------------
    def _build_space(self) -> None:
        """A fresh pymunk space, shapes added in a fixed order (pymunk caches contact state,
        so a reused space would not replay)."""
        space = pymunk.Space()
        space.damping = 1.0
        static = space.static_body
        #: What each shape the robot may touch is: (kind, object index or None), by id.
        self.touchable: dict[int, tuple[str, int | None]] = {}
        shapes = []

        def add(shape, collision_type, kind, index=None):
            shape.collision_type, shape.friction = collision_type, 0.6
            self.touchable[id(shape)] = (kind, index)
            shapes.append(shape)

        for obstacle in self.patrol.world.obstacles:
            if obstacle.rect is not None:
                x0, y0, x1, y1 = obstacle.rect
                add(
                    pymunk.Poly(static, [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]),
                    OBSTACLE,
                    obstacle.kind,
                )
            else:
                x, y, r = obstacle.circle
                add(pymunk.Circle(static, r, (x, y)), OBSTACLE, obstacle.kind)
        w, h = self.patrol.world.size
        for a, b in (((0, 0), (w, 0)), ((w, 0), (w, h)), ((w, h), (0, h)), ((0, h), (0, 0))):
            add(pymunk.Segment(static, a, b, 0.05), OBSTACLE, "wall")
        for o in self.objects:
            add(pymunk.Circle(static, o.appearance.radius_m, o.position), OBJECT, "object", o.index)
        body = pymunk.Body(self.robot.mass_kg, math.inf)  # a disc that slides, never spins
        body.position = self.patrol.world.start
        shape = pymunk.Circle(body, self.robot.radius_m)
        shape.collision_type, shape.friction = ROBOT, 0.6
        shape.filter = pymunk.ShapeFilter(categories=_ROBOT_CATEGORY)
        # One add, shapes in a fixed order: pymunk numbers shapes as they come.
        space.add(*shapes, body, shape)

        def contact(arbiter, space, data):
            first, second = arbiter.shapes
            other = second if first.collision_type == ROBOT else first
            self.pending_contacts.append(self.touchable[id(other)])

        def parted(arbiter, space, data):
            self.touching -= 1
            self.parted_at = self.pymunk_steps

        def touched(arbiter, space, data):
            self.touching += 1
            contact(arbiter, space, data)

        space.on_collision(ROBOT, OBSTACLE, begin=touched, separate=parted)
        space.on_collision(ROBOT, OBJECT, begin=touched, separate=parted)
        self.space, self.body = space, body
        #: The robot's position and velocity [m, m/s]. The pymunk body is brought up to them
        #: only before pymunk steps it: nothing else asks pymunk where the robot is.
        self.x, self.y = body.position
        self.vx, self.vy = 0.0, 0.0
        self.inverse_mass = 1.0 / self.robot.mass_kg  # as Chipmunk keeps it
        self.persistence = space.collision_persistence
        #: Pymunk steps taken, how many shapes touch the robot, the step they last parted.
        self.pymunk_steps, self.touching, self.parted_at = 0, 0, -(10**9)
        self.free = (0.0, 0.0, 0.0)  # no clear disc yet

    def position(self) -> tuple[float, float]:
        return self.x, self.y

    def ground_factor(self, x: float, y: float) -> float:
        factor = 1.0
        for g in self.patrol.world.ground:
            x0, y0, x1, y1 = g.rect
            if x0 <= x <= x1 and y0 <= y <= y1:
                factor = min(factor, g.speed_factor)
        return factor

    # ---- events and the operator ------------------------------------------------------------
    def event(self, kind: str, **data: Any) -> None:
        """Log what happened now, and where the robot was [m]."""
        x, y = self.position()
        self.events.append(
            {"t_s": round(self.t, 3), "type": kind, "at": [round(x, 2), round(y, 2)], **data}
        )

    def watch(self, reason: str) -> bool:
        """The operator sees `reason` happen and interrupts with its probability."""
        if self.rng.random() >= self.operator.p_interrupt(reason):
            return False
        category = self.patrol.scenario.vocabulary.category(self.operator.feedback[reason])
        phrases = category.synonyms or (category.phrase,)
        phrase = phrases[int(self.rng.integers(len(phrases)))]
        interruption = Interruption(reason, self.t, category.name, phrase)
        self.event("interrupted", reason=reason, category=category.name, phrase=phrase)
        self.end = (INTERRUPTED, interruption, None)
        return True

    def fail(self, why: str) -> None:
        self.event("failed", why=why)
        self.end = (FAILED, None, why)

    def check_clock(self) -> None:
        if not self.late_checked and self.t >= self.operator.time_limit_s:
            self.late_checked = True
            self.event("time_limit", limit_s=self.operator.time_limit_s)
            self.watch("late")
        if self.end is None and self.t >= self.timing.time_cap_s:
            self.fail("time cap")

    def next_clock_event(self) -> float:
        """Simulated time of the next clock event (the operator's limit, the cap) [s]."""
        if self.late_checked:
            return self.timing.time_cap_s
        return min(self.timing.time_cap_s, self.operator.time_limit_s)

    # ---- sensing ----------------------------------------------------------------------------
    def sense(self, x: float, y: float, speed: float, dt: float) -> None:
        """One camera update over the last `dt` seconds, at (x, y) moving at `speed`.

        Nothing can happen while no unnoticed object is in range and the robot has not
        moved, since the last full update at (ax, ay), by the `slack` that every unnoticed
        object then lay beyond the range: that case returns at once (no draw is skipped:
        draws are only for objects in range)."""
        ax, ay, slack = self.sense_slack
        if math.hypot(x - ax, y - ay) < slack:
            return
        reach = self.sensor.range_m
        slack = math.inf
        for i, o in enumerate(self.objects):
            if self.detected[i] or self.missed_flags[i]:
                continue
            distance = math.hypot(o.position[0] - x, o.position[1] - y)
            if distance <= reach:
                slack = -math.inf
                self.in_range[i] = True
                rate = self.sensor.detection_rate(speed, o.appearance.visibility)
                if self.rng.random() < 1.0 - math.exp(-rate * dt):
                    self.detected[i] = True
                    self.queue.append(i)
                    self.locate(i)
                    self.event("detected", object=i, distance_m=round(distance, 3))
            elif self.in_range[i]:
                # The operator watched the robot pass it by.
                self.missed_flags[i] = True
                self.event("missed", object=i)
                if self.watch("missed"):
                    return
            elif distance - reach - 1e-9 < slack:
                slack = distance - reach - 1e-9
        self.sense_slack = (x, y, slack)

    def locate(self, i: int) -> None:
        """The camera's estimate of object i's position: off by a normal error whose size
        grows with the distance, localisation_noise_m at the sensor's full range."""
        ox, oy = self.objects[i].position
        sigma = (
            self.sensor.localisation_noise_m
            * math.dist(self.position(), (ox, oy))
            / self.sensor.range_m
        )
        self.sensed[i] = (ox + sigma * self.noise.normal(), oy + sigma * self.noise.normal())

    def any_unnoticed_in_range(self) -> bool:
        return any(
            self.in_range[i] and not (self.detected[i] or self.missed_flags[i])
            for i in range(len(self.objects))
        )

    def distance_to_range(self, x: float, y: float, ux: float, uy: float) -> float:
        """How far along (ux, uy) until an unnoticed object comes into camera range [m]."""
        best = math.inf
        r2 = self.sensor.range_m**2
        for i, o in enumerate(self.objects):
            if self.detected[i] or self.missed_flags[i] or self.in_range[i]:
                continue
            dx, dy = o.position[0] - x, o.position[1] - y
            along = dx * ux + dy * uy
            cross2 = dx * dx + dy * dy - along * along
            if cross2 >= r2:
                continue
            half = math.sqrt(r2 - cross2)
            if along - half > 0:
                best = min(best, along - half)
            elif along + half > 0:
                return 0.0
        return best

    def distance_to_ground_edge(self, x: float, y: float, ux: float, uy: float) -> float:
        best = math.inf
        for g in self.patrol.world.ground:
            x0, y0, x1, y1 = g.rect
            for p, u, edges in ((x, ux, (x0, x1)), (y, uy, (y0, y1))):
                if abs(u) > 1e-12:
                    for edge in edges:
                        s = (edge - p) / u
                        if s > 1e-9:
                            best = min(best, s)
        return best

    # ---- motion -----------------------------------------------------------------------------
    def follow(self, path: _Path, target: int | None = None) -> str:
        """Drive along `path`. Returns why it stopped: "arrived" at its end, "ended" (the run
        ended on the way), "detected" (an object found while on the route), or "refine" (on the
        way to the `target` object: close enough to locate it again, or another object found,
        so the rest of the way is planned again)."""
        robot = self.robot
        control = self.timing.control_period_s
        substeps = max(1, round(control / self.timing.time_step_s))
        dt = control / substeps
        a_max, mass, tau = robot.max_acceleration_mps2, robot.mass_kg, robot.response_time_s
        noise = robot.actuation_noise
        ex, ey = path.end
        last_progress_t, last_progress_s = self.t, -math.inf
        known = len(self.sensed)
        body = self.body
        x, y, vx, vy = self.x, self.y, self.vx, self.vy
        # Looked up once: the loop runs every control period.
        locate, point_at, allowed_speed = path.locate, path.point_at, path.allowed_speed
        ground_factor, drift, sense = self.ground_factor, self.drift, self.sense
        normal = self.noise.normal
        stuck_after, brake, top = self.timing.stuck_after_s, self.brake, self.cap
        look_s, look_min = robot.lookahead_s, robot.lookahead_min_m
        tolerance, total = path.tolerance, path.total
        while True:
            speed = math.hypot(vx, vy)
            s, cross = locate(x, y)
            to_end = math.hypot(ex - x, ey - y)
            if to_end < tolerance and speed < ARRIVE_MPS:
                self.vx, self.vy = 0.0, 0.0
                return "arrived"
            if s > last_progress_s + 0.5:
                last_progress_t, last_progress_s = self.t, s
            elif self.t - last_progress_t > stuck_after:
                self.fail("stuck")
                return "ended"
            cap = top * ground_factor(x, y)
            lookahead = look_s * speed
            if lookahead < look_min:
                lookahead = look_min
            # Braking is planned for where the robot will be one response time from now: the
            # velocity controller lags by that much, and braking later overshoots.
            lag = speed * tau
            if s + lookahead >= total:
                # Closing on the end: aim at it, at the braking speed for the straight distance,
                # which also brings the robot back if it overshot.
                ax, ay = ex, ey
                wanted = min(cap, math.sqrt(2 * brake * max(0.0, to_end - lag)))
            else:
                ax, ay = point_at(s + lookahead)
                wanted = min(cap, allowed_speed(s + lag, brake))
            hx, hy = ax - x, ay - y
            norm = math.hypot(hx, hy)
            wx, wy = (hx / norm * wanted, hy / norm * wanted) if norm > 1e-9 else (0.0, 0.0)
            errx, erry = wx - vx, wy - vy

            room = 0.0
            k = path.segment
            if (
                math.hypot(errx, erry) < CRUISE_MPS
                and cross < CRUISE_M
                and wanted >= cap - 1e-9
                and s + lookahead < path.cumulative[k + 1]
            ):
                room = self.cruise_room(path, x, y, s, cap, lookahead)
            if room > 0.0:
                x, y, vx, vy = self.cruise(path, x, y, cap, room)
            else:
                accx, accy = errx / tau, erry / tau
                magnitude = math.hypot(accx, accy)
                if magnitude > a_max:
                    accx, accy = accx * a_max / magnitude, accy * a_max / magnitude
                if magnitude > 0:
                    # Slip: the applied force errs in size and direction, in proportion to it.
                    angle = noise * normal()
                    scale = 1.0 + noise * normal()
                    c, s_ = math.cos(angle), math.sin(angle)
                    accx, accy = scale * (c * accx - s_ * accy), scale * (s_ * accx + c * accy)
                force = (accx * mass, accy * mass)
                moved = drift(x, y, vx, vy, force, dt, substeps)
                if moved is None:
                    # Near something: pymunk steps it, contacts and all.
                    body.position, body.velocity = (x, y), (vx, vy)
                    for _ in range(substeps):
                        body.force = force
                        self.space.step(dt)
                        self.pymunk_steps += 1
                    position, velocity = body.position, body.velocity
                    x, y, vx, vy = position.x, position.y, velocity.x, velocity.y
                else:
                    x, y, vx, vy = moved
                self.x, self.y, self.vx, self.vy = x, y, vx, vy
                self.t += control
                self.stepped_s += control
                if self.pending_contacts:
                    self.register_contacts()
                    if self.end is not None:
                        return "ended"
                sense(x, y, math.hypot(vx, vy), control)
            if self.record_path:
                self.path_log.append((self.t, x, y))
            if self.end is None:
                self.check_clock()
            if self.end is not None:
                return "ended"
            if self.queue and path.kind == "route":
                return "detected"
            if len(self.sensed) > known:
                return "refine"  # another object found on the way to this one: plan round it
            if (
                target is not None
                and target not in self.refined
                and (math.dist(self.position(), self.objects[target].position) < REFINE_M)
            ):
                self.refined.add(target)
                self.locate(target)
                return "refine"

    def register_contacts(self) -> None:
        for kind, index in self.pending_contacts:
            self.contacts += 1
            extra = {} if index is None else {"object": index}
            self.event("contact", **{"with": kind}, **extra)
            if self.end is None:
                self.watch("contact")
        self.pending_contacts.clear()

    def cruise_room(
        self, path: _Path, x: float, y: float, s: float, cap: float, lookahead: float
    ) -> float:
        """How far the robot may cruise straight in closed form from (x, y) [m]; 0 to step.

        To the first of: the lookahead reaching the next bend, the braking point for a later
        bend or the end, an object coming into camera range, a change of ground, the next
        clock event. While an unnoticed object is in range, one control period, so the camera
        still updates at its rate. Never into anything: a sweep of the robot's circle checks.
        """
        k = path.segment
        _, _, ux, uy, _ = path.segments[k]
        tick = cap * self.timing.control_period_s
        if self.any_unnoticed_in_range():
            room = tick
        else:
            room = max(
                tick,
                min(
                    path.cumulative[k + 1] - lookahead - s,
                    path.cruise_room(s, cap, self.brake),
                    self.distance_to_range(x, y, ux, uy),
                    self.distance_to_ground_edge(x, y, ux, uy),
                    (self.next_clock_event() - self.t) * cap,
                ),
            )
        hit = self.space.segment_query_first(
            (x, y), (x + ux * room, y + uy * room), self.robot.radius_m, _NOT_ROBOT
        )
        return 0.0 if hit is not None else room

    def cruise(
        self, path: _Path, x: float, y: float, cap: float, room: float
    ) -> tuple[float, float, float, float]:
        """Move `room` metres straight at `cap` along the current segment, in closed form.
        Returns the new position and velocity."""
        _, _, ux, uy, _ = path.segments[path.segment]
        qx, qy = x + ux * room, y + uy * room
        self.x, self.y, self.vx, self.vy = qx, qy, ux * cap, uy * cap
        self.t += room / cap
        self.sense(qx, qy, cap, room / cap)
        return qx, qy, ux * cap, uy * cap

    def drift(
        self,
        x: float,
        y: float,
        vx: float,
        vy: float,
        force: tuple[float, float],
        dt: float,
        substeps: int,
    ) -> tuple[float, float, float, float] | None:
        """Position and velocity after `substeps` pymunk steps of `dt` [s] under `force` [N]
        when nothing can touch the robot meanwhile; None when something might (pymunk steps
        it then).

        With nothing touching, a pymunk step is Chipmunk's semi-implicit Euler on a free body
        (no gravity, damping 1): the position moves by the old velocity, then the velocity by
        force / mass. Computed here in the same order with the same doubles it is the same
        motion bit for bit (a test holds it to pymunk), without pymunk's per-step cost. It is
        taken only while the robot has touched nothing for longer than pymunk keeps contacts
        cached (a cached contact would change the next collision), and while every position
        it passes stays inside a disc known to be clear of every shape by FREE_MARGIN_M.
        """
        if self.touching or self.pymunk_steps - self.parted_at <= self.persistence:
            return None
        gx, gy = force[0] * self.inverse_mass * dt, force[1] * self.inverse_mass * dt
        # No step takes the robot further from (x, y) than this: k steps move it by
        # Σ_{m<k} |v + m·g|·dt ≤ k·dt·(|v| + (k-1)/2·|g|) [m].
        reach = substeps * dt * (math.hypot(vx, vy) + (substeps - 1) / 2 * math.hypot(gx, gy))
        cx, cy, r = self.free
        if math.hypot(x - cx, y - cy) + reach >= r:
            # It could leave the last clear disc: a new one about where it starts from.
            cx, cy, r = self.free = self.clear_disc(x, y)
            if reach >= r:
                return None
        for _ in range(substeps):
            x += vx * dt
            y += vy * dt
            vx += gx
            vy += gy
        return x, y, vx, vy

    def clear_disc(self, x: float, y: float) -> tuple[float, float, float]:
        """(x, y, r): a disc of centres about (x, y) at which the robot is at least
        FREE_MARGIN_M from every shape (r = 0 when there is no such room) [m]."""
        hit = self.space.point_query_nearest((x, y), FREE_QUERY_M, _NOT_ROBOT)
        reach = FREE_QUERY_M if hit is None else hit.distance
        return x, y, max(0.0, reach - self.robot.radius_m - FREE_MARGIN_M)

    # ---- the command ------------------------------------------------------------------------
    def plan(self, goal, kind: str, target: int | None = None) -> _Path | None:
        """A path from here to `goal`: to the route's end ("route") or to an object ("object"),
        around the objects the robot has found (all but the `target` it is going to scan)."""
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

    def execute(self) -> RunResult:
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

    def at_goal(self) -> None:
        """At the goal the operator checks every object: one never scanned was missed."""
        for i in range(len(self.objects)):
            if i not in self.classified and not self.missed_flags[i]:
                self.missed_flags[i] = True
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

    def result(self) -> RunResult:
        outcome, interruption, failure = self.end
        path = np.array(self.path_log) if self.record_path else np.zeros((0, 3))
        return RunResult(
            run=self.run_index,
            seed=self.seed,
            behavior=self.behavior,
            operator=self.operator.name,
            outcome=outcome,
            duration_s=self.t,
            contacts=self.contacts,
            missed=sum(self.missed_flags),
            false_positives=self.false_positives,
            false_negatives=self.false_negatives,
            classified=len(self.classified),
            interruption=interruption,
            failure=failure,
            events=self.events,
            objects=self.objects,
            said=dict(self.classified),
            path=path,
            stepped_s=self.stepped_s,
        )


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


def simulate_run(
    patrol: Patrol,
    behavior: Behavior,
    operator: OperatorModel,
    rng: np.random.Generator,
    *,
    run: int = 0,
    seed: int = 0,
    record_path: bool = False,
) -> RunResult:
    """One command: drive from start to goal, scanning the objects on the way, until done or
    interrupted. `run` and `seed` are recorded so the run can be found again."""
    return _Run(patrol, behavior, operator, rng, run, seed, record_path).execute()


def run_generator(seed: int, run: int) -> np.random.Generator:
    """The generator of run number `run` of a campaign seeded `seed`: independent of every
    other run and of how many workers share the campaign."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(run,)))
