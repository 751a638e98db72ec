"""Motion: the path the robot follows and the controller that drives it along.

While the robot manoeuvres (accelerates, brakes, turns) it is stepped at the scenario's time
step, with the controller and the camera updated every control period: away from every
shape the free body's motion is integrated here with Chipmunk's own arithmetic (`drift`), bit
for bit, and pymunk steps it only near something (`physics`). While it cruises straight at
its capped speed no force acts (actuation noise scales with the commanded force, so it is
zero too) and nothing can be hit (a sweep checks), so it is moved in closed form to the next
point where anything changes: an object coming into sensor range, braking for a bend, a
change of ground, the operator's time limit.
"""

from __future__ import annotations

import bisect
import itertools
import math

import numpy as np

from trustcli.sim.compiled import COMPILED, hypot, kernel, next_double, square
from trustcli.sim.physics import (
    _DISC_SLACK,
    FREE_MARGIN_M,
    FREE_QUERY_M,
    clear_disc,
    nearest_distance,
    sweep,
)

#: How near the robot must be to an approach point to scan from it, and how slowly moving.
ARRIVE_M, ARRIVE_MPS = 0.1, 0.15
#: Cruise is closed-form only when velocity error and cross-track error are below these.
CRUISE_MPS, CRUISE_M = 0.02, 0.03
#: Braking is planned at this share of the maximum acceleration, keeping margin for noise.
BRAKE_SHARE = 0.7
#: Nearer than this to an object it is about to scan, the robot locates it again [m].
REFINE_M = 2.0
#: A path bend smaller than this is driven through without slowing [rad].
STRAIGHT_RAD = math.radians(15)
#: Why the `advance` kernel stopped, when the path's end or a check is why.
ARRIVED, STUCK, CHECK = 1, 2, 3
#: `advance`'s `refine_at` when there is no target to locate again.
_NO_TARGET = np.zeros(3)
_NO_TARGET.flags.writeable = False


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
        #: Where the path ends.
        self.end = pts[-1]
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
        self._arrays = None

    @classmethod
    def from_points(
        cls, points: np.ndarray, cap: float, corner: float, kind: str, tolerance: float
    ) -> _Path:
        """The path through `points` (n, 2), its segments and speeds computed by the
        `path_arrays` kernel: the same numbers as `_Path(points, …)`, bit for bit."""
        return cls.from_arrays(*path_arrays(points, cap, corner, STRAIGHT_RAD), kind, tolerance)

    @classmethod
    def from_arrays(cls, points, segments, cumulative, end_speeds, kind, tolerance) -> _Path:
        """The path `path_arrays` describes."""
        path = cls.__new__(cls)
        path.kind, path.tolerance = kind, tolerance
        path.total = float(cumulative[-1])
        path.end = (float(points[-1, 0]), float(points[-1, 1]))
        path.segment = 0
        path._arrays = (segments, cumulative, end_speeds)
        path._points = points
        return path

    def __getattr__(self, name: str):
        """The lists a path made `from_points` has only as arrays, made when first asked for
        (most such paths are driven by the kernels alone)."""
        if name in ("points", "segments", "cumulative", "end_speeds"):
            segments, cumulative, end_speeds = self.__dict__["_arrays"]
            self.points = self.__dict__["_points"].tolist()
            self.segments, self.cumulative = segments.tolist(), cumulative.tolist()
            self.end_speeds = end_speeds.tolist()
            return self.__dict__[name]
        raise AttributeError(name)

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(segments, cumulative, end speeds) as arrays, for the kernels."""
        if self._arrays is None:
            self._arrays = (
                np.array(self.segments, dtype=float).reshape(-1, 5),
                np.array(self.cumulative, dtype=float),
                np.array(self.end_speeds, dtype=float),
            )
        return self._arrays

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


class Motion:
    """Driving (a mixin of `_Run`): follow a path, cruise, drift."""

    def ground_factor(self, x: float, y: float) -> float:
        factor = 1.0
        for g in self.patrol.world.ground:
            x0, y0, x1, y1 = g.rect
            if x0 <= x <= x1 and y0 <= y <= y1:
                factor = min(factor, g.speed_factor)
        return factor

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

    def follow(self, path: _Path, target: int | None = None) -> str:
        """Drive along `path`. Returns why it stopped: "arrived" at its end, "ended" (the run
        ended on the way), "detected" (an object found while on the route), or "refine" (on the
        way to the `target` object: close enough to locate it again, or another object found,
        so the rest of the way is planned again)."""
        if self.follow_constants is None:
            self.follow_constants = self._follow_constants()
        (control, substeps, dt, a_max, mass, tau, noise, stuck_after, brake, top, look_s,
         look_min) = self.follow_constants  # fmt: skip
        ex, ey = path.end
        last_progress_t, last_progress_s = self.t, -math.inf
        known = len(self.sensed)
        x, y, vx, vy = self.x, self.y, self.vx, self.vy
        # Looked up once: the loop runs every control period.
        locate, point_at, allowed_speed = path.locate, path.point_at, path.allowed_speed
        ground_factor, drift = self.ground_factor, self.drift
        normal = self.noise.normal
        tolerance, total = path.tolerance, path.total
        fast = COMPILED and not self.record_path
        if fast:
            # The run's constants, with this path's tolerance, end and length.
            constants = self.constants.copy()
            constants[13:17] = (tolerance, ex, ey, total)
            arrays = path.arrays()
            world = self.kernel_world
            if target is not None and target not in self.refined:
                refine_at = np.array([*self.objects[target].position, 1.0])
            else:
                refine_at = _NO_TARGET
        while True:
            if fast:
                x, y, vx, vy, last_progress_t, last_progress_s, resume, force, ending = (
                    self.advance(
                        path, arrays, constants, world, refine_at, last_progress_t, last_progress_s
                    )
                )
                if ending == ARRIVED:
                    self.vx, self.vy = 0.0, 0.0
                    return "arrived"
                if ending == STUCK:
                    self.fail("stuck")
                    return "ended"
                if ending == CHECK:
                    why = self.after_period(path, target, known)
                    if why is not None:
                        return why
                    continue
                if resume is not None:
                    # The kernel stopped inside a camera update: the rest is done here.
                    self.sense_from(*resume)
                    why = self.after_period(path, target, known)
                    if why is not None:
                        return why
                    x, y, vx, vy = self.x, self.y, self.vx, self.vy
                    continue
                if force is not None:
                    # The kernel's next period needs pymunk (the robot is near something or
                    # touching it): the force is the kernel's, the step pymunk's.
                    x, y, vx, vy = self.step_pymunk(x, y, vx, vy, force, dt, substeps)
                    if self.moved(x, y, vx, vy, control):
                        return "ended"
                    why = self.after_period(path, target, known)
                    if why is not None:
                        return why
                    continue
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
                    x, y, vx, vy = self.step_pymunk(x, y, vx, vy, force, dt, substeps)
                else:
                    x, y, vx, vy = moved
                if self.moved(x, y, vx, vy, control):
                    return "ended"
            why = self.after_period(path, target, known)
            if why is not None:
                return why

    def _follow_constants(self) -> tuple:
        """What `follow` reads of the run every time, looked up once a run; and the same
        packed for the `advance` kernel (`constants`)."""
        robot = self.robot
        control = self.timing.control_period_s
        substeps = max(1, round(control / self.timing.time_step_s))
        dt = control / substeps
        a_max, mass, tau = robot.max_acceleration_mps2, robot.mass_kg, robot.response_time_s
        noise = robot.actuation_noise
        stuck_after, brake, top = self.timing.stuck_after_s, self.brake, self.cap
        look_s, look_min = robot.lookahead_s, robot.lookahead_min_m
        self.constants = np.array(
            [
                a_max, mass, tau, look_s, look_min, brake, top, stuck_after, control,
                dt, substeps, self.inverse_mass, robot.radius_m, 0.0, 0.0, 0.0, 0.0,
                noise, self.sensor.range_m, self.operator.time_limit_s,
                self.timing.time_cap_s, self.sensor.detection_rate_per_s,
                self.sensor.blur_speed_mps,
            ],
            dtype=float,
        )  # fmt: skip
        self.kernel_world = (self.ground, self.rects, self.circles, self.walls)
        return (
            control, substeps, dt, a_max, mass, tau, noise, stuck_after, brake, top, look_s,
            look_min,
        )  # fmt: skip

    def moved(self, x: float, y: float, vx: float, vy: float, control: float) -> bool:
        """A stepped control period's end: the robot at (x, y) moving at (vx, vy), the
        contacts it made told, the camera updated. Whether the run ended."""
        self.x, self.y, self.vx, self.vy = x, y, vx, vy
        self.t += control
        self.stepped_s += control
        if self.pending_contacts:
            self.register_contacts()
            if self.end is not None:
                return True
        self.sense(x, y, math.hypot(vx, vy), control)
        return False

    def after_period(self, path: _Path, target: int | None, known: int) -> str | None:
        """What ends a control period of `follow`: why it stops now, or None to go on."""
        if self.record_path:
            self.path_log.append((self.t, self.x, self.y))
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
        return None

    def advance(self, path, arrays, constants, world, refine_at, last_t, last_s):
        """Run `advance` (the kernel) from the run's state, and take back what it did: the
        control periods that needed nothing but arithmetic, up to the next one that needs
        `follow` itself. Returns the robot's position, velocity and progress marks."""
        sensing = self.sensing
        drift_ok = not (self.touching or self.pymunk_steps - self.parted_at <= self.persistence)
        state = np.array(
            [
                self.x,
                self.y,
                self.vx,
                self.vy,
                self.t,
                self.stepped_s,
                last_t,
                last_s,
                path.segment,
                *self.free,
                *self.sense_slack,
                self.late_checked,
                drift_ok,
            ],
            dtype=float,
        )
        noise = self.noise
        stopped = advance(
            arrays,
            constants,
            world,
            state,
            noise.block,
            noise.used(),
            self.object_xy,
            sensing,
            refine_at,
            self.pcg,
        )
        done, used, first, drawn, slack, speed, dt = stopped[:7]
        pymunk, fx, fy, p_used, p_t, p_s, p_seg, ending = stopped[7:]
        if done:
            for i, seen in enumerate(sensing.tolist()):
                if seen == 1:
                    self.in_range[i] = True  # found in range by the kernel
            noise.skip(used - noise.used())
            x, y, vx, vy, t, stepped, last_t, last_s = state[:8].tolist()
            self.x, self.y, self.vx, self.vy, self.t, self.stepped_s = x, y, vx, vy, t, stepped
            path.segment = int(state[8])
            self.sense_slack = tuple(state[12:15].tolist())
        if done or pymunk:  # the clear disc it found stays the run's, as drift keeps it
            self.free = tuple(state[9:12].tolist())
        resume = None if first < 0 else (first, self.x, self.y, speed, dt, slack, drawn)
        force = None
        if pymunk:
            # The period it stopped at is pymunk's to step: its draws, segment and progress
            # marks are taken as the kernel made them.
            noise.skip(p_used - noise.used())
            path.segment = p_seg
            last_t, last_s = p_t, p_s
            force = (fx, fy)
        return self.x, self.y, self.vx, self.vy, last_t, last_s, resume, force, ending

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
        return 0.0 if self.sweep_hits(x, y, x + ux * room, y + uy * room) else room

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


@kernel
def path_arrays(points, cap, corner, straight):
    """`_Path`'s numbers for the polyline `points` (n, 2): (its points without repeats,
    segments (m, 5) as (ax, ay, ux, uy, length), cumulative (m + 1,), end speeds (m,))."""
    kept = np.empty((max(2, points.shape[0]), 2))
    kept[0] = points[0]
    n = 1
    for q in range(1, points.shape[0]):
        # math.dist(q, last) > 1e-9: CPython's dist is its hypot of the differences.
        if hypot(points[q, 0] - kept[n - 1, 0], points[q, 1] - kept[n - 1, 1]) > 1e-9:
            kept[n] = points[q]
            n += 1
    if n == 1:
        kept[1] = kept[0]
        n = 2
    kept = kept[:n].copy()
    segments = np.empty((n - 1, 5))
    cumulative = np.empty(n)
    cumulative[0] = 0.0
    for k in range(n - 1):
        ax, ay, bx, by = kept[k, 0], kept[k, 1], kept[k + 1, 0], kept[k + 1, 1]
        length = hypot(bx - ax, by - ay)
        if length > 0:
            ux, uy = (bx - ax) / length, (by - ay) / length
        else:
            ux, uy = 1.0, 0.0
        segments[k, 0], segments[k, 1], segments[k, 2], segments[k, 3] = ax, ay, ux, uy
        segments[k, 4] = length
        cumulative[k + 1] = cumulative[k] + length
    end_speeds = np.empty(n - 1)
    for k in range(1, n - 1):
        cos = segments[k - 1, 2] * segments[k, 2] + segments[k - 1, 3] * segments[k, 3]
        # max(-1.0, min(1.0, cos)), as Python's min and max pick.
        clamped = _max2(-1.0, _min2(1.0, cos))
        end_speeds[k - 1] = cap if math.acos(clamped) < straight else _min2(cap, corner)
    end_speeds[n - 2] = 0.0
    return kept, segments, cumulative, end_speeds


@kernel
def _min2(a, b):
    """Python's `min(a, b)`: the first unless the second is smaller."""
    return b if b < a else a


@kernel
def _max2(a, b):
    """Python's `max(a, b)`: the first unless the second is larger."""
    return b if b > a else a


@kernel
def _locate(segments, cumulative, segment, x, y):
    """`_Path.locate`: (arc length, distance, segment) of the path point nearest (x, y)."""
    best_s, best_d, best_k = 0.0, math.inf, segment
    for k in range(segment, min(segment + 3, segments.shape[0])):
        ax, ay, ux, uy, length = (
            segments[k, 0],
            segments[k, 1],
            segments[k, 2],
            segments[k, 3],
            segments[k, 4],
        )
        u = (x - ax) * ux + (y - ay) * uy
        if u < 0.0:
            u = 0.0
        elif u > length:
            u = length
        ex, ey = x - ax - u * ux, y - ay - u * uy
        # A segment whose nearer offset alone is beyond the best so far cannot be nearer:
        # hypot is never below the larger offset (by more than its rounding, which the
        # 1e-12 m covers), so the answer is the same without its hypot.
        if max(abs(ex), abs(ey)) >= best_d - 1e-9 + 1e-12:
            continue
        d = hypot(ex, ey)
        if d < best_d - 1e-9:
            best_s, best_d, best_k = cumulative[k] + u, d, k
    return best_s, best_d, best_k


@kernel
def _point_at(segments, cumulative, total, s):
    """`_Path.point_at`."""
    if s < 0.0:
        s = 0.0
    elif s > total:
        s = total
    k = -1
    for j in range(cumulative.shape[0]):  # bisect_right(cumulative, s) - 1
        if cumulative[j] <= s:
            k = j
        else:
            break
    k = min(k, segments.shape[0] - 1)
    u = s - cumulative[k]
    return segments[k, 0] + u * segments[k, 2], segments[k, 1] + u * segments[k, 3]


@kernel
def _allowed_speed(cumulative, end_speeds, segment, s, brake):
    """`_Path.allowed_speed`."""
    best = math.inf
    for k in range(segment, end_speeds.shape[0]):
        ahead = cumulative[k + 1] - s
        if ahead >= -1e-9:
            speed = math.sqrt(square(end_speeds[k]) + 2 * brake * (ahead if ahead > 0.0 else 0.0))
            if speed < best:
                best = speed
            if best * best < 2 * brake * ahead:
                break
    return best


@kernel
def _path_cruise_room(cumulative, end_speeds, segment, s, cap, brake):
    """`_Path.cruise_room`."""
    best = math.inf
    for k in range(segment, end_speeds.shape[0]):
        ahead = cumulative[k + 1] - s
        if ahead > 0:
            end = _min2(end_speeds[k], cap)
            best = _min2(best, ahead - (cap * cap - end * end) / (2 * brake))
    return best if best < math.inf else 0.0


@kernel
def _ground_factor(ground, x, y):
    """`Motion.ground_factor`: ground rows are (x0, y0, x1, y1, speed factor)."""
    factor = 1.0
    for g in range(ground.shape[0]):
        if ground[g, 0] <= x <= ground[g, 2] and ground[g, 1] <= y <= ground[g, 3]:
            factor = _min2(factor, ground[g, 4])
    return factor


@kernel
def _distance_to_ground_edge(ground, x, y, ux, uy):
    """`Motion.distance_to_ground_edge`."""
    best = math.inf
    for g in range(ground.shape[0]):
        for axis in range(2):
            p, u = (x, ux) if axis == 0 else (y, uy)
            if abs(u) > 1e-12:
                for side in range(2):
                    edge = ground[g, axis + 2 * side]
                    s = (edge - p) / u
                    if s > 1e-9:
                        best = _min2(best, s)
    return best


@kernel
def _distance_to_range(objects, state, range_m, x, y, ux, uy):
    """`Perception.distance_to_range`; `state` per object: 0 unnoticed and out of range,
    1 unnoticed in range, 2 detected or missed."""
    best = math.inf
    r2 = square(range_m)
    for i in range(objects.shape[0]):
        if state[i] != 0:
            continue
        dx, dy = objects[i, 0] - x, objects[i, 1] - y
        along = dx * ux + dy * uy
        cross2 = dx * dx + dy * dy - along * along
        if cross2 >= r2:
            continue
        half = math.sqrt(r2 - cross2)
        if along - half > 0:
            best = _min2(best, along - half)
        elif along + half > 0:
            return 0.0
    return best


@kernel
def _free_steps(x, y, vx, vy, gx, gy, dt, substeps, radius, rects, circles, walls):
    """Whether every position the free body takes over `substeps` steps keeps the robot
    FREE_MARGIN_M clear of every shape, as `Motion.drift`'s disc does for all at once."""
    for _ in range(substeps):
        x += vx * dt
        y += vy * dt
        vx += gx
        vy += gy
        d = nearest_distance(x, y, rects, circles, walls, FREE_QUERY_M)
        if d - _DISC_SLACK - radius - FREE_MARGIN_M <= 0.0:
            return False
    return True


@kernel
def advance(path, robot, world, state, normals, used, objects, sensing, refine_at, pcg):
    """As many control periods of `Motion.follow` as need nothing but arithmetic and the
    camera's draws: no pymunk step, no event, no normal beyond `normals`; the period that needs
    more is `follow`'s own. A camera update that finds an object or notices one passed by stops
    it mid-update, for `Perception.sense_from` to finish.

    Returns (periods done, normals used, the object the camera update stopped at or -1,
    whether its draw was made and found it, the update's slack so far, its speed and time
    step; then whether it stopped at a period for pymunk to step, and that period's force
    (x, y) [N], normals used, progress marks and segment; then how the path ends, if it
    stopped for that: ARRIVED, STUCK, or CHECK after a period whose end `after_period` must
    see); `state` then holds where it stopped, `sensing` the objects it saw come into range.

    Args (arrays, so the call stays cheap):
        path: (segments (m, 5), cumulative (m + 1,), end_speeds (m,)).
        robot: (a_max, mass, tau, look_s, look_min, brake, top speed, stuck_after, control
            period, substep, substeps, inverse mass, radius, tolerance, end x, end y, total,
            actuation noise, sensor range, time limit, time cap, detection rate, blur speed).
        world: (ground (g, 5), rects, circles, walls).
        state: float64 [x, y, vx, vy, t, stepped, last_t, last_s, segment, free cx, cy, r,
            slack x, y, slack, late_checked, drift allowed] — read and written.
        normals, used: the normals block `_Noise` drew and how many of it are used.
        objects, sensing: (x, y, visibility) per object, and its state (see
            `_distance_to_range`) — read and written.
        refine_at: (x, y, active): the target to locate again nearer than REFINE_M.
        pcg: the run's generator state (`compiled.generator_state`), for the camera's draws;
            empty, and the draws are `sense_from`'s.
    """
    segments, cumulative, end_speeds = path
    ground, rects, circles, walls = world
    a_max, mass, tau, look_s, look_min = robot[0], robot[1], robot[2], robot[3], robot[4]
    brake, top, stuck_after, control, dt = robot[5], robot[6], robot[7], robot[8], robot[9]
    substeps, inverse_mass, radius, tolerance = int(robot[10]), robot[11], robot[12], robot[13]
    ex, ey, total, noise_k, range_m = robot[14], robot[15], robot[16], robot[17], robot[18]
    time_limit, time_cap, detection_rate, blur_speed = robot[19], robot[20], robot[21], robot[22]
    x, y, vx, vy, t, stepped = state[0], state[1], state[2], state[3], state[4], state[5]
    last_t, last_s, segment = state[6], state[7], int(state[8])
    fcx, fcy, fr, sax, say, slack = state[9], state[10], state[11], state[12], state[13], state[14]
    late_checked, drift_ok = state[15] != 0.0, state[16] != 0.0
    done = 0
    # Where a camera update stopped for `follow` to finish (-1: none), and its figures.
    stop, drawn, new_slack, sense_speed, sense_dt = -1, False, 0.0, 0.0, 0.0
    # A period stopped at for pymunk to step: its force and what it drew and marked.
    pymunk, pfx, pfy, p_used, p_t, p_s, p_seg = False, 0.0, 0.0, used, last_t, last_s, segment
    ending = 0  # or ARRIVED, STUCK, CHECK
    known_speed = -1.0  # the speed hypot(vx, vy), when the last period computed it
    while True:
        # Each hypot below is computed only where its answer is read (they are a good part
        # of a period's cost), and the speed is the last period's when it stepped.
        speed = known_speed if known_speed >= 0.0 else hypot(vx, vy)
        s, cross, seg = _locate(segments, cumulative, segment, x, y)
        to_end = -1.0
        if speed < ARRIVE_MPS:
            to_end = hypot(ex - x, ey - y)
            if to_end < tolerance:
                ending = ARRIVED
                break
        lt, ls = last_t, last_s
        if s > ls + 0.5:
            lt, ls = t, s
        elif t - lt > stuck_after:
            ending = STUCK
            break
        cap = top * _ground_factor(ground, x, y)
        lookahead = look_s * speed
        if lookahead < look_min:
            lookahead = look_min
        lag = speed * tau
        if s + lookahead >= total:
            hx0, hy0 = ex, ey
            if to_end < 0.0:
                to_end = hypot(ex - x, ey - y)
            wanted = _min2(cap, math.sqrt(2 * brake * _max2(0.0, to_end - lag)))
        else:
            hx0, hy0 = _point_at(segments, cumulative, total, s + lookahead)
            wanted = _min2(cap, _allowed_speed(cumulative, end_speeds, seg, s + lag, brake))
        hx, hy = hx0 - x, hy0 - y
        norm = hypot(hx, hy)
        if norm > 1e-9:
            wx, wy = hx / norm * wanted, hy / norm * wanted
        else:
            wx, wy = 0.0, 0.0
        errx, erry = wx - vx, wy - vy
        room = 0.0
        if (
            cross < CRUISE_M
            and wanted >= cap - 1e-9
            and s + lookahead < cumulative[seg + 1]
            and hypot(errx, erry) < CRUISE_MPS
        ):
            ux, uy = segments[seg, 2], segments[seg, 3]
            tick = cap * control
            unnoticed = False
            for i in range(sensing.shape[0]):
                if sensing[i] == 1:
                    unnoticed = True
            if unnoticed:
                room = tick
            else:
                clock = time_cap if late_checked else _min2(time_cap, time_limit)
                room = _max2(
                    tick,
                    _min2(
                        _min2(
                            _min2(
                                _min2(
                                    cumulative[seg + 1] - lookahead - s,
                                    _path_cruise_room(cumulative, end_speeds, seg, s, cap, brake),
                                ),
                                _distance_to_range(objects, sensing, range_m, x, y, ux, uy),
                            ),
                            _distance_to_ground_edge(ground, x, y, ux, uy),
                        ),
                        (clock - t) * cap,
                    ),
                )
            verdict = sweep(x, y, x + ux * room, y + uy * room, radius, rects, circles, walls)
            if verdict == 2:
                break
            if verdict == 1:
                room = 0.0
        n_used = used
        ncx, ncy, nr = fcx, fcy, fr
        if room > 0.0:
            ux, uy = segments[seg, 2], segments[seg, 3]
            nx, ny = x + ux * room, y + uy * room
            nvx, nvy = ux * cap, uy * cap
            nt = t + room / cap
            nstepped = stepped
            sense_speed, sense_dt = cap, room / cap
            n_known = -1.0  # the next speed is hypot(ux·cap, uy·cap), not cap
        else:
            accx, accy = errx / tau, erry / tau
            magnitude = hypot(accx, accy)
            if magnitude > a_max:
                accx, accy = accx * a_max / magnitude, accy * a_max / magnitude
            if magnitude > 0:
                if n_used + 2 > normals.shape[0]:
                    break
                angle = noise_k * normals[n_used]
                scale = 1.0 + noise_k * normals[n_used + 1]
                n_used += 2
                c, s_ = math.cos(angle), math.sin(angle)
                accx, accy = scale * (c * accx - s_ * accy), scale * (s_ * accx + c * accy)
            fx, fy = accx * mass, accy * mass
            # Motion.drift, or the period is pymunk's
            gx, gy = fx * inverse_mass * dt, fy * inverse_mass * dt
            near = not drift_ok
            if drift_ok:
                reach = substeps * dt * (speed + (substeps - 1) / 2 * hypot(gx, gy))
                if hypot(x - ncx, y - ncy) + reach >= nr:
                    ncx, ncy, nr = clear_disc(x, y, radius, rects, circles, walls)
                    # Beyond the disc, the positions themselves: pymunk only if one is near.
                    near = reach >= nr and not _free_steps(
                        x, y, vx, vy, gx, gy, dt, substeps, radius, rects, circles, walls
                    )
            if near:
                pymunk, pfx, pfy, p_used, p_t, p_s, p_seg = True, fx, fy, n_used, lt, ls, seg
                fcx, fcy, fr = ncx, ncy, nr  # the disc it found stays the run's, as in drift
                break
            nx, ny, nvx, nvy = x, y, vx, vy
            for _ in range(substeps):
                nx += nvx * dt
                ny += nvy * dt
                nvx += gx
                nvy += gy
            nt = t + control
            nstepped = stepped + control
            sense_speed, sense_dt = hypot(nvx, nvy), control
            n_known = sense_speed
        # A clock event, or the target near enough to locate again: the period is done here,
        # and what it leads to is `Motion.after_period`'s.
        check = ((not late_checked and nt >= time_limit) or nt >= time_cap) or (
            refine_at[2] != 0.0 and hypot(nx - refine_at[0], ny - refine_at[1]) < REFINE_M
        )
        # The motion of the period is done: commit it, then the camera update.
        x, y, vx, vy, t, stepped = nx, ny, nvx, nvy, nt, nstepped
        last_t, last_s, segment = lt, ls, seg
        fcx, fcy, fr = ncx, ncy, nr
        used = n_used
        known_speed = n_known
        done += 1
        if hypot(x - sax, y - say) >= slack:
            # `Perception.sense_from`, up to the first object that needs more than arithmetic.
            new_slack = math.inf
            for i in range(objects.shape[0]):
                if sensing[i] == 2:
                    continue
                distance = hypot(objects[i, 0] - x, objects[i, 1] - y)
                if distance <= range_m:
                    new_slack = -math.inf
                    sensing[i] = 1
                    if pcg.shape[0] == 0:
                        stop, drawn = i, False  # no state to draw from: `sense_from` draws
                        break
                    rate = detection_rate * objects[i, 2] * math.exp(-sense_speed / blur_speed)
                    if next_double(pcg) < 1.0 - math.exp(-rate * sense_dt):
                        stop, drawn = i, True
                        break
                elif sensing[i] == 1:
                    stop, drawn = i, False
                    break
                elif distance - range_m - 1e-9 < new_slack:
                    new_slack = distance - range_m - 1e-9
            if stop >= 0:
                break
            sax, say, slack = x, y, new_slack
        if check:
            ending = CHECK
            break
    state[0], state[1], state[2], state[3] = x, y, vx, vy
    state[4], state[5], state[6], state[7] = t, stepped, last_t, last_s
    state[8] = segment
    state[9], state[10], state[11] = fcx, fcy, fr
    state[12], state[13], state[14] = sax, say, slack
    return (
        done, used, stop, drawn, new_slack, sense_speed, sense_dt,
        pymunk, pfx, pfy, p_used, p_t, p_s, p_seg, ending,
    )  # fmt: skip
