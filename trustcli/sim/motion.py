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
        robot = self.robot
        control = self.timing.control_period_s
        substeps = max(1, round(control / self.timing.time_step_s))
        dt = control / substeps
        a_max, mass, tau = robot.max_acceleration_mps2, robot.mass_kg, robot.response_time_s
        noise = robot.actuation_noise
        ex, ey = path.end
        last_progress_t, last_progress_s = self.t, -math.inf
        known = len(self.sensed)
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
                    x, y, vx, vy = self.step_pymunk(x, y, vx, vy, force, dt, substeps)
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
