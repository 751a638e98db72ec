"""The run's physical world: pymunk for stepping near contacts, and the geometry that decides
when pymunk is needed at all.

pymunk steps the robot only near something (`step_pymunk`); the compiled run builds its space
the first time it needs one (`open_space`), since most runs never come near enough, and takes
it down at its end (`close_space`). Two questions were asked of pymunk before and are now
answered by kernels over the world's shapes:

- `clear_disc`: how far the robot may drift before it could touch anything. Only whether
  the robot drifts or pymunk steps hangs on the answer, and both move it the same bits, so
  the kernel answers conservatively (a hair nearer than the truth).
- `sweep`: whether cruising straight could run into something. A distance within
  `_SWEEP_BAND` of touching counts as a hit: the robot is then stepped, and pymunk decides
  what it touches.

What a run knows of pymunk is one int64 array, its record (`PymunkShapes.record`): what the
collision callbacks saw, the space and the robot's body while there is one, and the shapes a
space is made of. Chipmunk's calls are the adapter's (`trustcli.sim.chipmunk`).
"""

from __future__ import annotations

import math
import threading

import numba
import numpy as np
import pymunk

from trustcli.sim import state as st
from trustcli.sim.chipmunk import (
    BODY_DOUBLES,
    BODY_P,
    BODY_V,
    HANDLER_BEGIN,
    HANDLER_DATA,
    HANDLER_SEPARATE,
    HANDLER_WORDS,
    address,
    arbiter_shapes,
    body_free,
    body_new,
    body_set_force,
    body_set_position,
    body_set_velocity,
    callback,
    circle_set_offset,
    circle_set_radius,
    float64s_at,
    int64s_at,
    shape_set_body,
    space_add_body,
    space_add_collision_handler,
    space_add_shape,
    space_free,
    space_new,
    space_remove_body,
    space_remove_shape,
    space_set_damping,
    space_step,
)
from trustcli.sim.compiled import kernel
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

#: Room for contacts begun within one control period (they are told after it).
CONTACT_ROOM = 64
# The record, int64 (`PymunkShapes.record`). What the callbacks write: shapes touching the
# robot, whether a contact parted in the last step, contacts begun since last told and
# (kind, object) for each (`contact_kinds`' number, the object's index or -1).
TOUCHING, PARTED, BEGUN, BEGUN_AT = 0, 1, 2, 3
#: The record's length; the space and the robot's cpBody while there is one (0: none).
LENGTH = BEGUN_AT + 2 * CONTACT_ROOM
SPACE, BODY = LENGTH + 1, LENGTH + 2
#: What a space is made of: the robot's shape, the static body, the callbacks' addresses,
#: then, from TABLE, (cpShape, kind, object) for each of the SHAPES others, in the order
#: they are added (obstacles, walls, the objects' circles).
ROBOT_SHAPE, STATIC_BODY, ON_BEGIN, ON_SEPARATE, SHAPES = range(LENGTH + 3, LENGTH + 8)
TABLE = LENGTH + 8


@kernel(inline=True)
def step_pymunk(pym, fx, fy, dt, substeps, S, N):
    """`substeps` pymunk steps of `dt` [s] under the force (fx, fy) [N] from the robot's
    position and velocity in `S`, contacts and all: Chipmunk's own calls, as `Body.position
    = …` and `Space.step` make them, on the record's space. Returns the new position and
    velocity; the record holds what the collision callbacks saw."""
    space, body = pym[SPACE], pym[BODY]
    body_set_position(body, S[st.X], S[st.Y])
    body_set_velocity(body, S[st.VX], S[st.VY])
    for _ in range(substeps):
        body_set_force(body, fx, fy)
        space_step(space, dt)
        if pym[PARTED] != 0:  # a contact parted in this step
            N[st.PARTED_AT] = N[st.STEPS]
            pym[PARTED] = 0
        N[st.STEPS] += 1
    view = float64s_at(body, BODY_DOUBLES)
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


def _began(arbiter, space, data):
    """Chipmunk's call when the robot begins to touch a shape (a cfunc, `chipmunk.callback`):
    counted, and what it touched told to the run (`register_contacts`). `data` is the
    record."""
    pym = numba.carray(data, int(numba.carray(data, LENGTH + 1)[LENGTH]))
    first, second = arbiter_shapes(arbiter)
    other = second if first == pym[ROBOT_SHAPE] else first
    pym[TOUCHING] += 1
    n = pym[BEGUN]
    if n < CONTACT_ROOM:
        for k in range(pym[SHAPES]):
            row = TABLE + 3 * k
            if pym[row] == other:
                pym[BEGUN_AT + 2 * n], pym[BEGUN_AT + 2 * n + 1] = pym[row + 1], pym[row + 2]
                break
        pym[BEGUN] = n + 1


def _parted(arbiter, space, data):
    """Chipmunk's call when the robot stops touching a shape (a cfunc): `data` is the
    record."""
    pym = numba.carray(data, LENGTH + 1)
    pym[TOUCHING] -= 1
    pym[PARTED] = 1


@kernel(inline=True)
def open_space(pym, objects, mass, x, y):
    """A fresh pymunk space for the run, as `pymunk.Space()` and `Space.add` make one, by
    Chipmunk's own calls: the record's shapes (the objects' circles moved to this run's
    `objects`), the robot's body of `mass` [kg] at (x, y) [m], at rest, and its shape,
    bodies then shapes in a fixed order (Chipmunk numbers shapes as they come, and caches
    contact state, so a reused space would not replay), and the collision callbacks, which
    write into the record."""
    space = space_new()
    space_set_damping(space, 1.0)
    for k in range(pym[SHAPES]):
        i = pym[TABLE + 3 * k + 2]
        if i >= 0:
            circle = pym[TABLE + 3 * k]
            circle_set_radius(circle, objects[i, st.OBJ_RADIUS])
            circle_set_offset(circle, objects[i, st.OBJ_X], objects[i, st.OBJ_Y])
    body = body_new(mass, math.inf)  # a disc that slides, never spins
    body_set_position(body, x, y)
    shape_set_body(pym[ROBOT_SHAPE], body)
    space_add_body(space, pym[STATIC_BODY])
    space_add_body(space, body)
    for k in range(pym[SHAPES]):
        space_add_shape(space, pym[TABLE + 3 * k])
    space_add_shape(space, pym[ROBOT_SHAPE])
    for other in (OBSTACLE, OBJECT):
        handler = int64s_at(space_add_collision_handler(space, ROBOT, other), HANDLER_WORDS)
        handler[HANDLER_BEGIN], handler[HANDLER_SEPARATE] = pym[ON_BEGIN], pym[ON_SEPARATE]
        handler[HANDLER_DATA] = pym.ctypes.data
    pym[TOUCHING], pym[PARTED], pym[BEGUN] = 0, 0, 0
    pym[SPACE], pym[BODY] = space, body


@kernel
def close_space(pym):
    """Take the run's space down, if it has one: every shape and body out of it (the
    shapes are the record's, for the next space), the space and the robot's body freed."""
    space, body = pym[SPACE], pym[BODY]
    if space == 0:
        return
    for k in range(pym[SHAPES]):
        space_remove_shape(space, pym[TABLE + 3 * k])
    space_remove_body(space, pym[STATIC_BODY])
    space_remove_shape(space, pym[ROBOT_SHAPE])
    space_remove_body(space, body)
    space_free(space)
    body_free(body)
    pym[SPACE], pym[BODY] = 0, 0


class PymunkShapes:
    """The pymunk shapes of a patrol's spaces, made once per thread: the static world's
    (obstacles and walls, in the order they are added), a circle for each of a run's
    objects on the same static body, and the robot's, with the record the compiled run
    builds its spaces from (`open_space`). One run holds them at a time (`lent`).

    What Chipmunk keeps of a shape between spaces it recomputes when the shape is added
    (its bounding box, its number in the space), so a shape used again steps as a new one
    would."""

    def __init__(self, patrol):
        self.body = pymunk.Body(body_type=pymunk.Body.STATIC)
        self.shapes, rows = [], []
        kinds = contact_kinds(patrol)

        def add(shape, collision_type, kind, index=-1):
            shape.collision_type, shape.friction = collision_type, 0.6
            self.shapes.append(shape)
            rows.append((address(shape._shape), kinds.index(kind), index))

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
        # Placeholders: each space gives them its run's objects' radii and places.
        for index in range(patrol.world.object_count):
            add(pymunk.Circle(self.body, 1.0), OBJECT, "object", index)
        # The robot's shape, moved to each space's own body (`open_space`).
        self.robot_body = pymunk.Body(patrol.robot.mass_kg, math.inf)
        self.robot = pymunk.Circle(self.robot_body, patrol.robot.radius_m)
        self.robot.collision_type, self.robot.friction = ROBOT, 0.6
        self.robot.filter = pymunk.ShapeFilter(categories=_ROBOT_CATEGORY)
        self.record = np.zeros(TABLE + 3 * len(rows), dtype=np.int64)
        self.record[LENGTH] = len(self.record)
        self.record[ROBOT_SHAPE] = address(self.robot._shape)
        self.record[STATIC_BODY] = address(self.body._body)
        self.record[ON_BEGIN], self.record[ON_SEPARATE] = _callbacks()
        self.record[SHAPES] = len(rows)
        self.record[TABLE:] = np.array(rows, dtype=np.int64).reshape(-1)
        self.busy = False

    @classmethod
    def lent(cls, patrol) -> PymunkShapes:
        """This thread's shapes of `patrol`'s world for one run (a set of its own when a run
        of this thread holds them), to use as `with PymunkShapes.lent(patrol) as record:`
        (the shapes' record, `record`), given back when the block ends, even by an
        exception, with any space it left taken down."""
        key = ("pymunk shapes", threading.get_ident())
        shapes = patrol._arrays.get(key)
        if shapes is None:
            shapes = patrol._arrays[key] = cls(patrol)
        elif shapes.busy:
            shapes = cls(patrol)
        shapes.busy = True  # from here, not from `with`: two lendings never share a set
        return shapes

    def __enter__(self) -> np.ndarray:
        return self.record

    def __exit__(self, *exc) -> None:
        close_space(self.record)
        self.busy = False


def _callbacks() -> tuple[int, int]:
    """The addresses of the collision callbacks (`_began`, `_parted`), made once."""
    if not _CALLBACK_ADDRESSES:
        _CALLBACK_ADDRESSES.extend((callback(_began), callback(_parted)))
    return _CALLBACK_ADDRESSES[0], _CALLBACK_ADDRESSES[1]


_CALLBACK_ADDRESSES: list[int] = []


def contact_kinds(patrol) -> tuple[str, ...]:
    """What the robot can touch, by number (as the log's contact events hold it)."""
    if "contact kinds" not in patrol._arrays:
        kinds = dict.fromkeys(o.kind for o in patrol.world.obstacles)
        patrol._arrays["contact kinds"] = (*kinds, "wall", "object")
    return patrol._arrays["contact kinds"]


@kernel(inline=True)
def register_contacts(pym, operator, u, at, S, N, log_i, log_f):
    """Tell the contacts the last steps began (the record's): each is counted and logged,
    and the operator may interrupt for it."""
    for k in range(pym[BEGUN]):
        kind, obj = pym[BEGUN_AT + 2 * k], pym[BEGUN_AT + 2 * k + 1]
        N[st.CONTACTS] += 1
        log(S, N, log_i, log_f, E_CONTACT, obj, kind, 0, 0.0)
        if N[st.END] == 0:
            watch(REASON_CONTACT, operator, u, at, S, N, log_i, log_f)
    pym[BEGUN] = 0


def _wall_ends(w: float, h: float):
    """The ends of the four walls round a w × h map, in the order they are added."""
    return (((0, 0), (w, 0)), ((w, 0), (w, h)), ((w, h), (0, h)), ((0, h), (0, 0)))
