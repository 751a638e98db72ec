"""One run of the patrol command on pymunk: the robot drives, scans, classifies; the operator watches.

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

Every random draw comes from the run's generator, in a fixed order, so a run is a function of
(scenario, behavior, operator, seed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pymunk

from trustcli.core.behavior import Behavior
from trustcli.sim.planner import circle_polygon
from trustcli.sim.world import Appearance, OperatorModel, Patrol

ROBOT, OBSTACLE, OBJECT = 1, 2, 3
#: The robot's query category, so sweeps ahead of it never find the robot itself.
_ROBOT_CATEGORY = 0b10
_NOT_ROBOT = pymunk.ShapeFilter(mask=pymunk.ShapeFilter.ALL_MASKS() ^ _ROBOT_CATEGORY)

COMPLETED, INTERRUPTED, FAILED = "completed", "interrupted", "failed"

#: How near the robot must be to an approach point to scan from it, and how slowly moving.
ARRIVE_M, ARRIVE_MPS = 0.1, 0.15
#: Cruise is closed-form only when velocity error and cross-track error are below these.
CRUISE_MPS, CRUISE_M = 1e-3, 1e-2
#: Braking is planned at this share of the maximum acceleration, keeping margin for noise.
BRAKE_SHARE = 0.7
#: Nearer than this to an object it is about to scan, the robot locates it again [m].
REFINE_M = 2.0
#: The least room a detour round a found object keeps, beyond the robot's radius [m].
DETOUR_MARGIN_M = 0.15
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
    objects: list[SuspiciousObject] = []
    for index in range(world.object_count):
        appearance = world.appearances[int(rng.integers(len(world.appearances)))]
        dangerous = bool(rng.random() < world.p_dangerous)
        for _ in range(10_000):
            x0, y0, x1, y1 = rects[int(rng.choice(len(rects), p=areas / areas.sum()))]
            point = np.array([x0 + (x1 - x0) * rng.random(), y0 + (y1 - y0) * rng.random()])
            if patrol.clearance(point) < world.clearance_m + appearance.radius_m:
                continue
            if any(math.dist(point, o.position) < world.separation_m for o in objects):
                continue
            break
        else:  # pragma: no cover - the scenario check guarantees room
            raise RuntimeError("no room for the objects")
        objects.append(SuspiciousObject(index, (float(point[0]), float(point[1])), appearance,
                                        dangerous))
    return tuple(objects)


class _Path:
    """A polyline with what the controller asks of it: progress, lookahead, braking."""

    def __init__(self, points, final_speed: float, cap: float, corner: float):
        self.points = np.asarray(points, dtype=float)
        seg = np.diff(self.points, axis=0)
        self.lengths = np.linalg.norm(seg, axis=1)
        keep = self.lengths > 1e-9
        if not keep.all():
            self.points = np.vstack([self.points[0], self.points[1:][keep]])
            seg = np.diff(self.points, axis=0)
            self.lengths = np.linalg.norm(seg, axis=1)
        self.directions = seg / np.maximum(self.lengths, 1e-12)[:, None]
        self.cumulative = np.concatenate([[0.0], np.cumsum(self.lengths)])
        self.total = float(self.cumulative[-1])
        # The speed allowed through each interior point: full speed for a slight bend, the
        # corner speed for a real one; the last point is a stop (or the goal's final speed).
        ends = []
        for k in range(1, len(self.points) - 1):
            cos = float(np.clip(self.directions[k - 1] @ self.directions[k], -1, 1))
            ends.append(cap if math.acos(cos) < STRAIGHT_RAD else min(cap, corner))
        ends.append(final_speed)
        self.end_speeds = np.array(ends)
        self.segment = 0

    def locate(self, p: np.ndarray) -> tuple[float, float]:
        """Arc length of the point of the path nearest `p` (searching from the current segment
        forward, never back), and the distance to it."""
        best_s, best_d = None, math.inf
        for k in range(self.segment, min(self.segment + 3, len(self.lengths))):
            a = self.points[k]
            u = float(np.clip((p - a) @ self.directions[k], 0.0, self.lengths[k]))
            d = float(np.linalg.norm(p - (a + u * self.directions[k])))
            if d < best_d - 1e-9:
                best_s, best_d, best_k = self.cumulative[k] + u, d, k
        self.segment = best_k
        return best_s, best_d

    def point_at(self, s: float) -> np.ndarray:
        s = min(max(s, 0.0), self.total)
        k = int(np.searchsorted(self.cumulative, s, side="right") - 1)
        k = min(k, len(self.lengths) - 1)
        return self.points[k] + (s - self.cumulative[k]) * self.directions[k]

    def allowed_speed(self, s: float, brake: float) -> float:
        """The fastest speed at arc length s from which every later bend and the end can still
        be taken at its speed, braking at `brake` [m/s²]."""
        ahead = self.cumulative[1:] - s
        mask = ahead >= -1e-9
        ahead = np.maximum(ahead[mask], 0.0)
        return float(np.sqrt(self.end_speeds[mask] ** 2 + 2 * brake * ahead).min())

    def cruise_room(self, s: float, cap: float, brake: float) -> float:
        """How far past s the allowed speed stays at least `cap` [m]."""
        ahead = self.cumulative[1:] - s
        mask = ahead > 0
        need = (cap**2 - np.minimum(self.end_speeds[mask], cap) ** 2) / (2 * brake)
        return float((ahead[mask] - need).min()) if mask.any() else 0.0


@dataclass
class _Noise:
    """Standard normals and uniforms drawn from the run's generator in blocks."""

    rng: np.random.Generator
    _normal: list = field(default_factory=list)

    def normal(self) -> float:
        if not self._normal:
            self._normal = self.rng.standard_normal(256).tolist()[::-1]
        return self._normal.pop()


class _Run:
    def __init__(self, patrol: Patrol, behavior: Behavior, operator: OperatorModel,
                 rng: np.random.Generator, run: int, seed: int, record_path: bool):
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
        self.object_xy = np.array([o.position for o in self.objects])
        self.detected = [False] * n
        self.in_range = [False] * n
        self.missed_flags = [False] * n
        self.classified: dict[int, str] = {}
        self.queue: list[int] = []
        #: Where the robot believes each detected object is (its sensor's estimate).
        self.sensed: dict[int, np.ndarray] = {}
        self.refined: set[int] = set()

        self.t = 0.0
        self.stepped_s = 0.0
        self.events: list[dict[str, Any]] = []
        self.path_log: list[tuple[float, float, float]] = []
        self.contacts = 0
        self.false_positives = 0
        self.false_negatives = 0
        self.late_checked = False
        self.end: tuple[str, Interruption | None, str | None] | None = None
        self.pending_contacts: list[str] = []
        self._build_space()

    # ---- the world --------------------------------------------------------------------------
    def _build_space(self) -> None:
        space = pymunk.Space()
        space.damping = 1.0
        static = space.static_body
        for obstacle in self.patrol.world.obstacles:
            if obstacle.rect is not None:
                x0, y0, x1, y1 = obstacle.rect
                shape = pymunk.Poly(static, [(x0, y0), (x1, y0), (x1, y1), (x0, y1)])
            else:
                x, y, r = obstacle.circle
                shape = pymunk.Circle(static, r, (x, y))
            shape.collision_type = OBSTACLE
            shape.friction = 0.6
            shape.kind = obstacle.kind
            space.add(shape)
        w, h = self.patrol.world.size
        for a, b in (((0, 0), (w, 0)), ((w, 0), (w, h)), ((w, h), (0, h)), ((0, h), (0, 0))):
            wall = pymunk.Segment(static, a, b, 0.05)
            wall.collision_type, wall.friction, wall.kind = OBSTACLE, 0.6, "wall"
            space.add(wall)
        for o in self.objects:
            shape = pymunk.Circle(static, o.appearance.radius_m, o.position)
            shape.collision_type, shape.friction, shape.kind = OBJECT, 0.6, "object"
            shape.index = o.index
            space.add(shape)
        body = pymunk.Body(self.robot.mass_kg, math.inf)
        body.position = self.patrol.world.start
        shape = pymunk.Circle(body, self.robot.radius_m)
        shape.collision_type, shape.friction = ROBOT, 0.6
        shape.filter = pymunk.ShapeFilter(categories=_ROBOT_CATEGORY)
        space.add(body, shape)

        def contact(arbiter, space, data):
            other = arbiter.shapes[1] if arbiter.shapes[0].collision_type == ROBOT else arbiter.shapes[0]
            self.pending_contacts.append((other.kind, getattr(other, "index", None)))

        space.on_collision(ROBOT, OBSTACLE, begin=contact)
        space.on_collision(ROBOT, OBJECT, begin=contact)
        self.space, self.body = space, body

    def position(self) -> np.ndarray:
        p = self.body.position
        return np.array([p.x, p.y])

    def velocity(self) -> np.ndarray:
        v = self.body.velocity
        return np.array([v.x, v.y])

    def ground_factor(self, p: np.ndarray) -> float:
        factor = 1.0
        for g in self.patrol.world.ground:
            x0, y0, x1, y1 = g.rect
            if x0 <= p[0] <= x1 and y0 <= p[1] <= y1:
                factor = min(factor, g.speed_factor)
        return factor

    # ---- events and the operator ------------------------------------------------------------
    def event(self, kind: str, **data: Any) -> None:
        self.events.append({"t_s": round(self.t, 3), "type": kind, **data})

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
        times = [self.timing.time_cap_s]
        if not self.late_checked:
            times.append(self.operator.time_limit_s)
        return min(times)

    # ---- sensing ----------------------------------------------------------------------------
    def sense(self, p: np.ndarray, speed: float, dt: float) -> None:
        """One sensor update over the last `dt` seconds at position p and speed."""
        offsets = self.object_xy - p
        distances = np.hypot(offsets[:, 0], offsets[:, 1])
        for i, o in enumerate(self.objects):
            if self.detected[i] or self.missed_flags[i]:
                continue
            if distances[i] <= self.sensor.range_m:
                self.in_range[i] = True
                rate = self.sensor.detection_rate(speed, o.appearance.visibility)
                if self.rng.random() < 1.0 - math.exp(-rate * dt):
                    self.detected[i] = True
                    self.queue.append(i)
                    self.locate(i)
                    self.event("detected", object=i, distance_m=round(float(distances[i]), 3))
            elif self.in_range[i]:
                # The operator watched the robot pass it by.
                self.missed_flags[i] = True
                self.event("missed", object=i)
                if self.watch("missed"):
                    return

    def locate(self, i: int) -> None:
        """The camera's estimate of object i's position: off by a normal error whose size
        grows with the distance, localisation_noise_m at the sensor's full range."""
        distance = math.dist(self.position(), self.objects[i].position)
        sigma = self.sensor.localisation_noise_m * distance / self.sensor.range_m
        self.sensed[i] = np.asarray(self.objects[i].position) + sigma * np.array(
            [self.noise.normal(), self.noise.normal()]
        )

    def refine(self, i: int) -> None:
        """Close to object i on the way to scan it: locate it again, once."""
        self.refined.add(i)
        self.locate(i)

    def any_undetected_in_range(self, p: np.ndarray) -> bool:
        for i in range(len(self.objects)):
            if not (self.detected[i] or self.missed_flags[i]) and self.in_range[i]:
                return True
        return False

    def distance_to_range(self, p: np.ndarray, u: np.ndarray) -> float:
        """How far along direction u until an unnoticed object comes into sensor range [m]."""
        best = math.inf
        r = self.sensor.range_m
        for i in range(len(self.objects)):
            if self.detected[i] or self.missed_flags[i] or self.in_range[i]:
                continue
            d = self.object_xy[i] - p
            along = float(d @ u)
            cross2 = float(d @ d) - along * along
            if cross2 >= r * r:
                continue
            s = along - math.sqrt(r * r - cross2)
            if s > 0:
                best = min(best, s)
            elif along + math.sqrt(r * r - cross2) > 0:
                return 0.0
        return best

    def distance_to_ground_edge(self, p: np.ndarray, u: np.ndarray) -> float:
        best = math.inf
        for g in self.patrol.world.ground:
            x0, y0, x1, y1 = g.rect
            for axis, lo, hi in ((0, x0, x1), (1, y0, y1)):
                if abs(u[axis]) < 1e-12:
                    continue
                for edge in (lo, hi):
                    s = (edge - p[axis]) / u[axis]
                    if s > 1e-9:
                        best = min(best, s)
        return best

    # ---- motion -----------------------------------------------------------------------------
    def follow(self, path: _Path, target: int | None = None) -> str:
        """Drive along `path`. Returns why it stopped: "arrived" at its end, "ended" (the run
        ended on the way), "detected" (an object found while on the route), or "refine" (close
        enough to the `target` object to locate it again, and so to replan the last metres)."""
        control = self.timing.control_period_s
        substeps = max(1, round(control / self.timing.time_step_s))
        dt = control / substeps
        a_max = self.robot.max_acceleration_mps2
        mass = self.robot.mass_kg
        last_progress_t, last_progress_s = self.t, -math.inf
        while True:
            p = self.position()
            v = self.velocity()
            s, cross = path.locate(p)
            to_end = float(np.linalg.norm(path.points[-1] - p))
            if to_end < path.tolerance and np.linalg.norm(v) < ARRIVE_MPS:
                self.body.velocity = (0.0, 0.0)
                return "arrived"
            if s > last_progress_s + 0.5:
                last_progress_t, last_progress_s = self.t, s
            elif self.t - last_progress_t > self.timing.stuck_after_s:
                self.fail("stuck")
                return "ended"
            speed = float(np.linalg.norm(v))
            ground = self.ground_factor(p)
            cap = self.cap * ground
            lookahead = max(self.robot.lookahead_min_m, self.robot.lookahead_s * speed)
            # Braking is planned for where the robot will be one response time from now: the
            # velocity controller lags by that much, and braking later overshoots.
            lag = speed * self.robot.response_time_s
            if s + lookahead >= path.total:
                # Closing on the end: aim at it, at the braking speed for the straight distance,
                # which also brings the robot back if it overshot.
                aim = path.points[-1]
                wanted_speed = min(cap, math.sqrt(2 * self.brake * max(0.0, to_end - lag)))
            else:
                aim = path.point_at(s + lookahead)
                wanted_speed = min(cap, path.allowed_speed(s + lag, self.brake))
            heading = aim - p
            norm = float(np.linalg.norm(heading))
            wanted = heading / norm * wanted_speed if norm > 1e-9 else np.zeros(2)
            error = wanted - v

            k = path.segment
            room = (
                self.cruise_room(path, p, s, cap, lookahead)
                if float(np.linalg.norm(error)) < CRUISE_MPS
                and cross < CRUISE_M
                and wanted_speed >= cap - 1e-9
                and s + lookahead < path.cumulative[k + 1]
                else 0.0
            )
            if room > 0.0:
                self.cruise(path, p, cap, room)
            else:
                accel = error / self.robot.response_time_s
                magnitude = float(np.linalg.norm(accel))
                if magnitude > a_max:
                    accel *= a_max / magnitude
                    magnitude = a_max
                if magnitude > 0:
                    # Slip: the applied force errs in size and direction, in proportion to it.
                    noise = self.robot.actuation_noise
                    angle = noise * self.noise.normal()
                    scale = 1.0 + noise * self.noise.normal()
                    c, s_ = math.cos(angle), math.sin(angle)
                    accel = scale * np.array([c * accel[0] - s_ * accel[1],
                                              s_ * accel[0] + c * accel[1]])
                force = (float(accel[0] * mass), float(accel[1] * mass))
                for _ in range(substeps):
                    self.body.force = force
                    self.space.step(dt)
                self.t += control
                self.stepped_s += control
                for kind, index in self.pending_contacts:
                    self.contacts += 1
                    if index is None:
                        self.event("contact", **{"with": kind})
                    else:
                        self.event("contact", **{"with": kind, "object": index})
                    if self.end is None:
                        self.watch("contact")
                self.pending_contacts.clear()
                if self.end is not None:
                    return "ended"
                p = self.position()
                self.sense(p, float(np.linalg.norm(self.velocity())), control)
            if self.record_path:
                q = self.position()
                self.path_log.append((self.t, float(q[0]), float(q[1])))
            if self.end is None:
                self.check_clock()
            if self.end is not None:
                return "ended"
            if self.queue and path.final_kind == "route":
                return "detected"
            if target is not None and target not in self.refined and (
                math.dist(self.position(), self.objects[target].position) < REFINE_M
            ):
                self.refine(target)
                return "refine"

    def cruise_room(self, path: _Path, p: np.ndarray, s: float, cap: float,
                    lookahead: float) -> float:
        """How far the robot may cruise straight in closed form from p [m]; 0 to step instead.

        To the first of: the lookahead reaching the next bend, the braking point for a later
        bend or the end, an object coming into sensor range, a change of ground, the next clock
        event. While an unnoticed object is in range, one control period, so the sensor still
        updates at its rate. Never into anything: a sweep of the robot's circle checks.
        """
        k = path.segment
        u = path.directions[k]
        tick = cap * self.timing.control_period_s
        if self.any_undetected_in_range(p):
            room = tick
        else:
            room = min(
                path.cumulative[k + 1] - lookahead - s,
                path.cruise_room(s, cap, self.brake),
                self.distance_to_range(p, u),
                self.distance_to_ground_edge(p, u),
                (self.next_clock_event() - self.t) * cap,
            )
            room = max(room, tick)
        hit = self.space.segment_query_first(
            tuple(p), tuple(p + u * room), self.robot.radius_m, _NOT_ROBOT
        )
        if hit is not None:
            return 0.0
        return room

    def cruise(self, path: _Path, p: np.ndarray, cap: float, room: float) -> None:
        """Move `room` metres straight at `cap` along the current segment, in closed form."""
        u = path.directions[path.segment]
        duration = room / cap
        q = p + u * room
        self.body.position = (float(q[0]), float(q[1]))
        self.body.velocity = (float(u[0] * cap), float(u[1] * cap))
        self.space.reindex_shapes_for_body(self.body)
        self.t += duration
        self.sense(q, cap, duration)

    # ---- the command ------------------------------------------------------------------------
    def plan(self, goal, kind: str, target: int | None = None) -> _Path | None:
        """A path from here to `goal`: to the route's end ("route") or to an object ("object"),
        around the objects the robot has found (all but the `target` it is going to scan)."""
        points = self.planner.plan(tuple(self.position()), tuple(goal))
        if points is None:
            return None
        known = [i for i in self.sensed if i != target]
        if known:
            points = self.around_objects(points, known)
        path = _Path(points, 0.0, self.cap, self.robot.corner_speed_mps)
        path.final_kind = kind
        path.tolerance = self.robot.goal_tolerance_m if kind == "route" else ARRIVE_M
        return path

    def around_objects(self, points: list, known: list[int]) -> list:
        """The planned path with a detour round each found object it would run into.

        The planner's corner graph holds only the static obstacles (it is shared by every run
        with this padding); the few objects found in a run are skirted here instead, along
        the shorter side of each one's octagon. Padding is how far the robot keeps from
        obstacles; a suspicious object is something it drives up to on purpose, so the room
        kept round one is a fixed margin, and a detour is checked against the static
        obstacles grown by the robot's radius and that margin alone.
        """
        margins = (2 * DETOUR_MARGIN_M, DETOUR_MARGIN_M)
        statics = self.patrol.planner_for(DETOUR_MARGIN_M).obstacles
        result = [np.asarray(points[0], float)]
        for b in (np.asarray(q, float) for q in points[1:]):
            for i in known:
                o = self.objects[i]
                for margin in margins:
                    clearance = o.appearance.radius_m + self.robot.radius_m + margin
                    polygon = circle_polygon(*self.sensed[i], clearance)
                    detour = _detour(result[-1], b, polygon, statics, self.sensed[i], clearance)
                    if detour is not None:
                        result.extend(detour)
                        break
            result.append(b)
        return result

    def scan(self, i: int) -> None:
        """Stand at object i for the scan time, classify it, and let the operator judge."""
        o = self.objects[i]
        start = self.t
        self.event("scan", object=i, scan_time_s=self.scan_time)
        finish = start + self.scan_time
        if not self.late_checked and self.operator.time_limit_s < finish:
            self.t = self.operator.time_limit_s
            self.check_clock()
            if self.end is not None:
                return
        self.t = finish
        gap = max(0.0, math.dist(self.position(), o.position)
                  - self.robot.radius_m - o.appearance.radius_m)
        # Standing at it, the camera locates the object again, for the way round it.
        self.locate(i)
        classifier = self.patrol.classifier
        if o.dangerous:
            wrong = self.rng.random() < classifier.p_false_negative(self.scan_time, gap,
                                                                    o.appearance.trace)
            said = "harmless" if wrong else "dangerous"
        else:
            wrong = self.rng.random() < classifier.p_false_positive(self.scan_time, gap,
                                                                    o.appearance.clutter)
            said = "dangerous" if wrong else "harmless"
        self.classified[i] = said
        self.event("classified", object=i, said=said, gap_m=round(gap, 3),
                   correct=not wrong)
        # The camera keeps looking while the robot stands.
        self.sense(self.position(), 0.0, self.scan_time)
        if self.end is not None:
            return
        if wrong:
            reason = "false_negative" if o.dangerous else "false_positive"
            if o.dangerous:
                self.false_negatives += 1
            else:
                self.false_positives += 1
            if self.watch(reason):
                return
        self.check_clock()

    def approach_point(self, i: int) -> np.ndarray:
        """Where to stand to scan object i: scan_distance from its (noisily sensed) surface,
        on the side the robot comes from."""
        o = self.objects[i]
        sensed = self.sensed[i]
        away = self.position() - sensed
        norm = float(np.linalg.norm(away))
        away = away / norm if norm > 1e-9 else np.array([1.0, 0.0])
        return sensed + away * (o.appearance.radius_m + self.scan_distance + self.robot.radius_m)

    def execute(self) -> RunResult:
        goal = np.asarray(self.patrol.world.goal)
        self.event("start", position=list(self.patrol.world.start))
        if self.record_path:
            self.path_log.append((0.0, *self.patrol.world.start))
        while self.end is None:
            if self.queue:
                i = min(self.queue, key=lambda j: math.dist(self.position(), self.objects[j].position))
                self.queue.remove(i)
                self.event("approach", object=i)
                why = "refine"
                while why == "refine":
                    path = self.plan(self.approach_point(i), "object", target=i)
                    if path is None:
                        self.event("unreachable", object=i)
                        break
                    why = self.follow(path, target=i)
                if why == "arrived":
                    self.scan(i)
                continue
            path = self.plan(goal, "route")
            if path is None:
                self.fail("no path")
                break
            why = self.follow(path)
            if why != "arrived":
                continue
            self.event("goal")
            self.at_goal()
        return self.result()

    def at_goal(self) -> None:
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


def _detour(a: np.ndarray, b: np.ndarray, polygon: np.ndarray, statics,
            centre: np.ndarray, clearance: float) -> list | None:
    """Points to pass through on the way a → b round the octagon `polygon` (circumscribing
    `clearance` about `centre`): [] when the segment is clear of it, else the corners of its
    shorter clear side, after first backing straight out when a is inside it (as after a
    scan, standing at the object); None when neither side is clear."""
    out = []
    away = a - centre
    reach = float(np.linalg.norm(away))
    if reach < clearance:
        a = centre + (away / reach if reach > 1e-9 else np.array([1.0, 0.0])) * clearance * 1.01
        out.append(a)
    d = b - a
    length = float(np.linalg.norm(d))
    if length < 1e-9:
        return []
    u = d / length
    rel = polygon - a
    along = rel @ u
    side = rel[:, 0] * u[1] - rel[:, 1] * u[0]
    ahead = (along > 1e-9) & (along < length - 1e-9)
    # The segment runs through the octagon when it has corners ahead on both sides of it.
    if not (ahead.any() and (side[ahead] > 0).any() and (side[ahead] < 0).any()):
        return out
    options = []
    for chain in ((side > 0) & ahead, (side < 0) & ahead):
        via = polygon[chain][np.argsort(along[chain])]
        legs = np.vstack([a, via, b])
        blocked = statics.blocks(legs[:-1], legs[1:])
        # The route's own corners sit in the planner's (wider) margins: a leg may start or end
        # inside a static margin, as the planner's own legs do.
        blocked[0, statics.contains(a)] = False
        blocked[-1, statics.contains(b)] = False
        if blocked.any():
            continue
        options.append((float(np.linalg.norm(np.diff(legs, axis=0), axis=1).sum()), list(via)))
    return out + min(options, key=lambda option: option[0])[1] if options else None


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
