"""The run's physical world: pymunk for stepping near contacts, and the geometry that decides
when pymunk is needed at all.

pymunk steps the robot only near something (`Physics.step_pymunk`); its space is built the
first time a run needs it, since most runs never come near enough. Two questions were asked
of pymunk before and are now answered by kernels over the world's shapes:

- `clear_disc`: how far the robot may drift before it could touch anything. Only whether
  the robot drifts or pymunk steps hangs on the answer, and both move it the same bits, so
  the kernel answers conservatively (a hair nearer than the truth).
- `sweep`: whether cruising straight could run into something. A distance within
  `_SWEEP_BAND` of touching counts as a hit: the robot is then stepped, and pymunk decides
  what it touches.

pymunk's Chipmunk calls (`pymunk._chipmunk.lib`, below the public API, for a step's cost)
are made here alone, and `tests/sim/test_physics.py` fails loudly when the pinned pymunk's
calls change.
"""

from __future__ import annotations

import math
import threading

import numpy as np
import pymunk
from pymunk._chipmunk import ffi as _ffi
from pymunk._chipmunk import lib as _cp

from trustcli.sim import state as st
from trustcli.sim.compiled import PURE_PYTHON, kernel
from trustcli.sim.operator import E_CONTACT, REASON_CONTACT, log, watch
from trustcli.sim.world import WALL_RADIUS_M

ROBOT, OBSTACLE, OBJECT = 1, 2, 3
#: The robot's shape category.
_ROBOT_CATEGORY = 0b10
#: How many steps pymunk keeps a parted contact cached (a new space's default).
PERSISTENCE = pymunk.Space().collision_persistence
#: Free motion is integrated here, not by pymunk, only this far from every shape [m]...
FREE_MARGIN_M = 0.01
#: ... within discs no larger than this [m].
FREE_QUERY_M = 4.0
#: A sweep nearer than this to deciding [m] counts as a hit.
_SWEEP_BAND = 1e-6
#: What `clear_disc` leaves off the true distance, so its disc never reaches a shape [m].
_DISC_SLACK = 1e-9

# Chipmunk, below pymunk's API (docs/simulator.md, "pymunk"): the compiled run calls these
# four functions itself, by name, and reads the robot's position and velocity from its
# cpBody, as float64 numbers 8–9 (p) and 10–11 (v) of the struct (Chipmunk 7's layout, as
# pymunk 7.x builds it; pinned in pyproject.toml, and tests/sim/test_physics.py fails when
# it changes). A cpVect argument is two doubles, passed as two double arguments are on
# x86-64 and AArch64.
BODY_P, BODY_V = 8, 10
_BODY_DOUBLES = 12
_CALLS = ("cpSpaceStep", "cpBodySetPosition", "cpBodySetVelocity", "cpBodySetForce")


def address(pointer) -> int:
    """A cffi pointer as the integer the kernels take."""
    return int(_ffi.cast("uintptr_t", pointer))


def body_view(body: pymunk.Body) -> np.ndarray:
    """The first numbers of the robot's cpBody, in Chipmunk's own memory (read-only)."""
    raw = _ffi.buffer(_ffi.cast("char *", body._body), 8 * _BODY_DOUBLES)
    view = np.frombuffer(raw, dtype=np.float64)
    view.flags.writeable = False
    return view


if PURE_PYTHON:  # pragma: no cover - exercised with TRUST_PURE_PYTHON=1

    def space_step(space, dt):
        _cp.cpSpaceStep(_ffi.cast("cpSpace *", space), dt)

    def body_set_position(body, x, y):
        _cp.cpBodySetPosition(_ffi.cast("cpBody *", body), (x, y))

    def body_set_velocity(body, x, y):
        _cp.cpBodySetVelocity(_ffi.cast("cpBody *", body), (x, y))

    def body_set_force(body, x, y):
        _cp.cpBodySetForce(_ffi.cast("cpBody *", body), (x, y))

else:
    import llvmlite.binding
    from numba import types

    # Named symbols, unlike addresses held in the code, can be cached: they are registered
    # again in every process before a cached kernel is loaded.
    for _name in _CALLS:
        llvmlite.binding.add_symbol(f"trust_{_name}", address(_ffi.addressof(_cp, _name)))
    _vector = types.void(types.uint64, types.float64, types.float64)
    space_step = types.ExternalFunction(
        "trust_cpSpaceStep", types.void(types.uint64, types.float64)
    )
    body_set_position = types.ExternalFunction("trust_cpBodySetPosition", _vector)
    body_set_velocity = types.ExternalFunction("trust_cpBodySetVelocity", _vector)
    body_set_force = types.ExternalFunction("trust_cpBodySetForce", _vector)


@kernel
def step_pymunk(handles, view, contacts, fx, fy, dt, substeps, S, N):
    """`substeps` pymunk steps of `dt` [s] under the force (fx, fy) [N] from the robot's
    position and velocity in `S`, contacts and all: Chipmunk's own calls, as `Body.position
    = …` and `Space.step` make them (`handles`: the space, the robot's body). Returns the new
    position and velocity; `contacts` holds what the collision callbacks saw (`Physics`)."""
    space, body = handles[1], handles[2]
    body_set_position(body, S[st.X], S[st.Y])
    body_set_velocity(body, S[st.VX], S[st.VY])
    for _ in range(substeps):
        body_set_force(body, fx, fy)
        space_step(space, dt)
        if contacts[1] != 0:  # a contact parted in this step
            N[st.PARTED_AT] = N[st.STEPS]
            contacts[1] = 0
        N[st.STEPS] += 1
    return view[BODY_P], view[BODY_P + 1], view[BODY_V], view[BODY_V + 1]


@kernel
def _point_segment(px, py, ax, ay, bx, by):
    """Distance from (px, py) to the segment a–b [m]."""
    dx, dy = bx - ax, by - ay
    length2 = dx * dx + dy * dy
    u = 0.0
    if length2 > 0.0:
        u = ((px - ax) * dx + (py - ay) * dy) / length2
        u = 0.0 if u < 0.0 else (1.0 if u > 1.0 else u)
    ex, ey = px - (ax + u * dx), py - (ay + u * dy)
    return math.sqrt(ex * ex + ey * ey)


@kernel
def _point_rect(px, py, x0, y0, x1, y1):
    """Distance from (px, py) to the rectangle, 0 inside [m]."""
    dx = max(x0 - px, 0.0, px - x1)
    dy = max(y0 - py, 0.0, py - y1)
    return math.sqrt(dx * dx + dy * dy)


@kernel
def _segments_cross(ax, ay, bx, by, cx, cy, dx, dy):
    """Whether segments a–b and c–d properly cross (a touch does not count)."""
    d1 = (dx - cx) * (ay - cy) - (dy - cy) * (ax - cx)
    d2 = (dx - cx) * (by - cy) - (dy - cy) * (bx - cx)
    d3 = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    d4 = (bx - ax) * (dy - ay) - (by - ay) * (dx - ax)
    return ((d1 > 0.0 and d2 < 0.0) or (d1 < 0.0 and d2 > 0.0)) and (
        (d3 > 0.0 and d4 < 0.0) or (d3 < 0.0 and d4 > 0.0)
    )


@kernel
def _segment_segment(ax, ay, bx, by, cx, cy, dx, dy):
    """Distance between segments a–b and c–d [m]."""
    if _segments_cross(ax, ay, bx, by, cx, cy, dx, dy):
        return 0.0
    return min(
        _point_segment(ax, ay, cx, cy, dx, dy),
        _point_segment(bx, by, cx, cy, dx, dy),
        _point_segment(cx, cy, ax, ay, bx, by),
        _point_segment(dx, dy, ax, ay, bx, by),
    )


@kernel
def _segment_rect(ax, ay, bx, by, x0, y0, x1, y1):
    """Distance from the segment a–b to the rectangle, 0 when they meet [m]."""
    if (x0 <= ax <= x1 and y0 <= ay <= y1) or (x0 <= bx <= x1 and y0 <= by <= y1):
        return 0.0
    best = min(_point_rect(ax, ay, x0, y0, x1, y1), _point_rect(bx, by, x0, y0, x1, y1))
    corners = ((x0, y0), (x1, y0), (x1, y1), (x0, y1))
    for k in range(4):
        cx, cy = corners[k]
        ex, ey = corners[(k + 1) % 4]
        d = _segment_segment(ax, ay, bx, by, cx, cy, ex, ey)
        if d < best:
            best = d
    return best


@kernel
def nearest_distance(x, y, rects, circles, walls, reach):
    """Distance from (x, y) to the nearest shape's surface (negative inside a circle, 0 inside
    a rectangle), at most `reach` [m]. Shapes whose bounding box is further than the best so
    far are passed over: they cannot be nearer."""
    best = reach
    for k in range(rects.shape[0]):
        x0, y0, x1, y1 = rects[k, 0], rects[k, 1], rects[k, 2], rects[k, 3]
        if x < x0 - best or x > x1 + best or y < y0 - best or y > y1 + best:
            continue
        d = _point_rect(x, y, x0, y0, x1, y1)
        if d < best:
            best = d
    for k in range(circles.shape[0]):
        dx, dy = x - circles[k, 0], y - circles[k, 1]
        r = circles[k, 2]
        if abs(dx) > best + r or abs(dy) > best + r:
            continue
        d = math.sqrt(dx * dx + dy * dy) - r
        if d < best:
            best = d
    for k in range(walls.shape[0]):
        d = _point_segment(x, y, walls[k, 0], walls[k, 1], walls[k, 2], walls[k, 3])
        d -= walls[k, 4]
        if d < best:
            best = d
    return best


@kernel
def clear_disc(x, y, radius, rects, circles, walls):
    """(x, y, r): a disc of centres about (x, y) at which the robot (of `radius`) is at least
    FREE_MARGIN_M from every shape (r = 0 when there is no such room) [m]."""
    reach = nearest_distance(x, y, rects, circles, walls, FREE_QUERY_M) - _DISC_SLACK
    return x, y, max(0.0, reach - radius - FREE_MARGIN_M)


@kernel
def sweep(ax, ay, bx, by, radius, rects, circles, walls):
    """Whether the robot's disc (of `radius`) moved from a to b comes within _SWEEP_BAND of
    a shape (touching one it starts against counts too: the robot is then stepped)."""
    grow = radius + 2 * _SWEEP_BAND
    lox, hix = min(ax, bx) - grow, max(ax, bx) + grow
    loy, hiy = min(ay, by) - grow, max(ay, by) + grow
    for kind in range(3):
        if kind == 0:
            count = rects.shape[0]
        elif kind == 1:
            count = circles.shape[0]
        else:
            count = walls.shape[0]
        for k in range(count):
            # Shapes whose bounding box is clear of the swept box by more than the band
            # cannot be touched: passed over.
            if kind == 0:
                bx0, by0, bx1, by1 = rects[k, 0], rects[k, 1], rects[k, 2], rects[k, 3]
            elif kind == 1:
                r = circles[k, 2]
                bx0, by0 = circles[k, 0] - r, circles[k, 1] - r
                bx1, by1 = circles[k, 0] + r, circles[k, 1] + r
            else:
                r = walls[k, 4]
                bx0, bx1 = min(walls[k, 0], walls[k, 2]) - r, max(walls[k, 0], walls[k, 2]) + r
                by0, by1 = min(walls[k, 1], walls[k, 3]) - r, max(walls[k, 1], walls[k, 3]) + r
            if bx0 > hix or bx1 < lox or by0 > hiy or by1 < loy:
                continue
            if kind == 0:
                x0, y0, x1, y1 = rects[k, 0], rects[k, 1], rects[k, 2], rects[k, 3]
                closest = _segment_rect(ax, ay, bx, by, x0, y0, x1, y1) - radius
            elif kind == 1:
                cx, cy, r = circles[k, 0], circles[k, 1], circles[k, 2]
                closest = _point_segment(cx, cy, ax, ay, bx, by) - r - radius
            else:
                cx, cy, ex, ey = walls[k, 0], walls[k, 1], walls[k, 2], walls[k, 3]
                closest = _segment_segment(ax, ay, bx, by, cx, cy, ex, ey) - walls[k, 4] - radius
            if closest <= _SWEEP_BAND:
                return True
    return False


#: Room for contacts begun within one control period (they are told after it).
CONTACT_ROOM = 64


class Physics:
    """The pymunk side of a run (a mixin of `_Run`): its space, built only when the run first
    needs it, and the collision callbacks, which tell the compiled run through `contacts`:
    [shapes touching, a contact parted in the last step, contacts begun, then (kind, object)
    per contact begun]."""

    def _init_physics(self) -> None:
        self.rects, static_circles, self.walls, self.ground = self.patrol.shape_arrays()
        rows = self.object_rows
        self.circles = np.concatenate(
            (static_circles, rows[:, [st.OBJ_X, st.OBJ_Y, st.OBJ_RADIUS]])
        )
        self.space = None
        self.lent = None
        #: [has a space, its cpSpace, the robot's cpBody], for the kernels.
        self.handles = np.zeros(3, dtype=np.int64)
        self.view = np.zeros(_BODY_DOUBLES)
        self.view.flags.writeable = False  # as `body_view`'s: one type for the kernels
        self.contacts = np.zeros(3 + 2 * CONTACT_ROOM, dtype=np.int64)

    def _build_space(self) -> None:
        """A fresh pymunk space, shapes added in a fixed order (pymunk caches contact state,
        so a reused space would not replay).

        The static world's shapes and the objects' circles are made once per thread and lent
        to the run that builds a space (`_StaticShapes`), the circles moved to this run's
        objects; what Chipmunk keeps of a shape between spaces it recomputes when the shape
        is added (its bounding box, its number in the space), so a lent shape steps as a new
        one would. Everything is added by Chipmunk's own calls, in the order `Space.add`
        would make them (bodies, then shapes), without pymunk's bookkeeping, which nothing
        here reads."""
        space = pymunk.Space()
        space.damping = 1.0
        self.lent = lent = _StaticShapes.lend(self.patrol, len(self.objects))
        touchable = lent.touchable
        for circle, o in zip(lent.objects, self.objects):
            circle.unsafe_set_radius(o.appearance.radius_m)
            circle.unsafe_set_offset(o.position)
        body = pymunk.Body(self.robot.mass_kg, math.inf)  # a disc that slides, never spins
        body.position = self.patrol.world.start
        shape = pymunk.Circle(body, self.robot.radius_m)
        shape.collision_type, shape.friction = ROBOT, 0.6
        shape.filter = pymunk.ShapeFilter(categories=_ROBOT_CATEGORY)
        cp_space = space._space
        _cp.cpSpaceAddBody(cp_space, lent.body._body)
        _cp.cpSpaceAddBody(cp_space, body._body)
        # Shapes in a fixed order: Chipmunk numbers shapes as they come.
        for lent_shape in lent.shapes:
            _cp.cpSpaceAddShape(cp_space, lent_shape._shape)
        _cp.cpSpaceAddShape(cp_space, shape._shape)
        # Kept: added by Chipmunk's call, the space holds no Python reference to it.
        self.robot_shape = shape
        contacts = self.contacts

        def touched(arbiter, space, data):
            first, second = arbiter.shapes
            other = second if first.collision_type == ROBOT else first
            contacts[0] += 1
            n = contacts[2]
            if n < CONTACT_ROOM:
                contacts[3 + 2 * n], contacts[4 + 2 * n] = touchable[id(other)]
                contacts[2] = n + 1

        def parted(arbiter, space, data):
            contacts[0] -= 1
            contacts[1] = 1

        space.on_collision(ROBOT, OBSTACLE, begin=touched, separate=parted)
        space.on_collision(ROBOT, OBJECT, begin=touched, separate=parted)
        self.space, self.body = space, body
        self.handles[:] = (1, address(cp_space), address(body._body))
        self.view = body_view(body)

    def release_space(self) -> None:
        """Give back the lent shapes at the end of the run (the space goes with the run; it
        takes the robot's body and shape with it)."""
        if self.space is not None and self.lent is not None:
            cp_space = self.space._space
            for shape in self.lent.shapes:
                _cp.cpSpaceRemoveShape(cp_space, shape._shape)
            _cp.cpSpaceRemoveBody(cp_space, self.lent.body._body)
            self.lent.lent = False
            self.lent = None
            self.space = None  # a step after this would build a space of its own
            self.handles[:] = 0


class _StaticShapes:
    """The static world's pymunk shapes (obstacles and walls, in the order they are added)
    and a circle for each of a run's objects, on a static body of their own, made once per
    thread and scenario and lent to one run's space at a time; a run that finds them lent
    (two runs interleaved in one thread) gets a set of its own.

    `shapes` lists them in the order they are added (obstacles, walls, objects); `touchable`
    says what each is, by id: (its kind's number in `contact_kinds(patrol)`, object index or
    -1)."""

    def __init__(self, patrol, objects: int):
        self.body = pymunk.Body(body_type=pymunk.Body.STATIC)
        self.shapes, self.touchable = [], {}
        kinds = contact_kinds(patrol)

        def add(shape, collision_type, kind, index=-1):
            shape.collision_type, shape.friction = collision_type, 0.6
            self.touchable[id(shape)] = (kinds.index(kind), index)
            self.shapes.append(shape)

        for obstacle in patrol.world.obstacles:
            if obstacle.rect is not None:
                x0, y0, x1, y1 = obstacle.rect
                corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
                add(pymunk.Poly(self.body, corners), OBSTACLE, obstacle.kind)
            else:
                x, y, r = obstacle.circle
                add(pymunk.Circle(self.body, r, (x, y)), OBSTACLE, obstacle.kind)
        w, h = patrol.world.size
        for a, b in _wall_ends(w, h):
            add(pymunk.Segment(self.body, a, b, WALL_RADIUS_M), OBSTACLE, "wall")
        # Placeholders: each run gives them its objects' radii and places.
        self.objects = []
        for index in range(objects):
            add(pymunk.Circle(self.body, 1.0), OBJECT, "object", index)
            self.objects.append(self.shapes[-1])
        self.lent = False

    @classmethod
    def lend(cls, patrol, objects: int) -> _StaticShapes:
        """This thread's shapes of `patrol`'s world, or a set of its own when they are lent."""
        key = ("pymunk shapes", threading.get_ident(), objects)
        shapes = patrol._arrays.get(key)
        if shapes is None:
            shapes = patrol._arrays[key] = cls(patrol, objects)
        elif shapes.lent:
            return cls(patrol, objects)
        shapes.lent = True
        return shapes


def contact_kinds(patrol) -> tuple[str, ...]:
    """What the robot can touch, by number (as the log's contact events hold it)."""
    if "contact kinds" not in patrol._arrays:
        kinds = dict.fromkeys(o.kind for o in patrol.world.obstacles)
        patrol._arrays["contact kinds"] = (*kinds, "wall", "object")
    return patrol._arrays["contact kinds"]


@kernel
def register_contacts(contacts, operator, u, at, S, N, log_i, log_f):
    """Tell the contacts the last steps began: each is counted and logged, and the operator
    may interrupt for it."""
    for k in range(contacts[2]):
        kind, obj = contacts[3 + 2 * k], contacts[4 + 2 * k]
        N[st.CONTACTS] += 1
        log(S, N, log_i, log_f, E_CONTACT, obj, kind, 0, 0.0)
        if N[st.END] == 0:
            watch(REASON_CONTACT, operator, u, at, S, N, log_i, log_f)
    contacts[2] = 0


def _wall_ends(w: float, h: float):
    """The ends of the four walls round a w × h map, in the order they are added."""
    return (((0, 0), (w, 0)), ((w, 0), (w, h)), ((w, h), (0, h)), ((0, h), (0, 0)))
