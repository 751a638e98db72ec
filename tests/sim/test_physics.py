"""The pymunk adapter (`trustcli.sim.physics`): the compiled run calls Chipmunk itself and
reads the robot's cpBody in Chipmunk's memory. Both lean on pymunk's private layer, so these
tests fail loudly when a pymunk release changes it: bump the pin in pyproject.toml only after
they pass."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pymunk
import pytest
from pymunk._chipmunk import ffi as _ffi
from pymunk._chipmunk import lib as _cp

from trustcli.sim import chipmunk, physics
from trustcli.sim import state as st

pytestmark = pytest.mark.usefixtures("kernels")

ROOT = Path(__file__).resolve().parents[2]


def test_the_pymunk_in_use_is_the_pinned_range():
    pin = re.search(r'"pymunk(>=[^"]+)"', (ROOT / "pyproject.toml").read_text()).group(1)
    low, high = re.fullmatch(r">=([\d.]+),<([\d.]+)", pin).groups()
    version = tuple(int(p) for p in pymunk.version.split(".")[:2])
    assert tuple(int(p) for p in low.split(".")[:2]) <= version
    assert version < tuple(int(p) for p in high.split(".")[:2])


def _space():
    space = pymunk.Space()
    space.damping = 1.0
    body = pymunk.Body(20.0, math.inf)
    shape = pymunk.Circle(body, 0.35)
    shape.collision_type = physics.ROBOT
    wall = pymunk.Segment(space.static_body, (3.0, -5.0), (3.0, 5.0), 0.05)
    wall.collision_type = physics.OBSTACLE
    wall.friction = shape.friction = 0.6
    space.add(body, shape, wall)
    return space, body


def _record(space, body):
    """A run's pymunk record holding `space` and the robot's `body` (built elsewhere)."""
    pym = np.zeros(physics.TABLE, dtype=np.int64)
    pym[physics.LENGTH] = physics.TABLE
    pym[physics.SPACE] = chipmunk.address(space._space)
    pym[physics.BODY] = chipmunk.address(body._body)
    return pym


def test_the_adapter_steps_as_pymunks_api_does_contacts_and_all():
    """The kernel's Chipmunk calls (`step_pymunk`) and its reading of the cpBody (`BODY_P`,
    `BODY_V`) against pymunk's own `Body.position = …`, `Body.force`, `Space.step` and
    `Body.position`: the same numbers, bit for bit, through a collision with a wall."""
    ours, body = _space()
    begun = []
    ours.on_collision(
        physics.ROBOT, physics.OBSTACLE, begin=lambda a, s, d: begun.append(1) or None
    )
    pym = _record(ours, body)
    S, N, *_ = st.fresh(0)
    theirs, their_body = _space()
    rng = np.random.default_rng(3)
    S[st.VX] = their_body_vx = 2.0
    their_body.velocity = (their_body_vx, 0.0)
    for _ in range(60):
        fx, fy = rng.normal(0, 40, 2)
        x, y, vx, vy = physics.step_pymunk(pym, fx, fy, 0.02, 5, S, N)
        S[st.X], S[st.Y], S[st.VX], S[st.VY] = x, y, vx, vy
        for _ in range(5):
            their_body.force = (fx, fy)
            theirs.step(0.02)
        assert (x, y) == tuple(their_body.position)
        assert (vx, vy) == tuple(their_body.velocity)
    assert begun  # it hit the wall
    assert N[st.STEPS] == 300


def test_the_cpbody_layout_is_chipmunk_7s():
    """Position and velocity at float64 numbers 8–9 and 10–11 of the cpBody (`BODY_P`,
    `BODY_V`), and what pymunk's setters write there."""
    _, body = _space()
    body.position, body.velocity = (1.25, -3.5), (0.75, 2.0)
    view = chipmunk.float64s_at(chipmunk.address(body._body), chipmunk.BODY_DOUBLES)
    assert tuple(view[chipmunk.BODY_P : chipmunk.BODY_P + 2]) == (1.25, -3.5)
    assert tuple(view[chipmunk.BODY_V : chipmunk.BODY_V + 2]) == (0.75, 2.0)


def test_the_collision_handler_layout_is_chipmunk_7s():
    """The cpCollisionHandler's begin and separate functions and its data at the words the
    compiled run writes (`HANDLER_*`), and the calls it makes taking what it passes."""
    fields = {name: f for name, f in _ffi.typeof("struct cpCollisionHandler").fields}
    assert _ffi.sizeof("struct cpCollisionHandler") == 8 * chipmunk.HANDLER_WORDS
    assert fields["beginFunc"].offset == 8 * chipmunk.HANDLER_BEGIN
    assert fields["separateFunc"].offset == 8 * chipmunk.HANDLER_SEPARATE
    assert fields["userData"].offset == 8 * chipmunk.HANDLER_DATA
    for name, (out, takes) in chipmunk.CALLS.items():
        ctype = _ffi.typeof(getattr(_cp, name))
        kinds = ["v" if a.cname == "struct cpVect" else "p" if a.kind == "pointer" else
                 "d" if a.cname == "double" else "t" for a in ctype.args]  # fmt: skip
        assert "".join(kinds) == takes, name
        assert (ctype.result.kind == "pointer") == (out == "p"), name


def test_the_compiled_space_is_the_space_pymunks_api_builds(world):
    """A space the compiled run builds (`open_space`: Chipmunk's calls, its own collision
    callbacks) against one built by pymunk's API from the same shapes (`Space.add`,
    `on_collision` with Python callbacks): the robot driven into an obstacle and an object
    moves the same, bit for bit, and the contacts begun and parted are the same."""
    import dataclasses
    import math
    import threading

    world = dataclasses.replace(world)
    objects = np.zeros((world.world.object_count, st.OBJ_COLUMNS))
    objects[:, st.OBJ_RADIUS] = 0.3
    objects[:, st.OBJ_X] = np.linspace(10, 80, len(objects))
    objects[:, st.OBJ_Y] = 6.0
    start = world.world.start
    with physics.PymunkShapes.lent(world) as pym:
        physics.open_space(pym, objects, world.robot.mass_kg, *start)
        shapes = world._arrays[("pymunk shapes", threading.get_ident())]
        theirs = pymunk.Space()
        theirs.damping = 1.0
        copies = []
        for shape in shapes.shapes:
            if isinstance(shape, pymunk.Poly):
                copy = pymunk.Poly(theirs.static_body, shape.get_vertices())
            elif isinstance(shape, pymunk.Segment):
                copy = pymunk.Segment(theirs.static_body, shape.a, shape.b, shape.radius)
            else:
                copy = pymunk.Circle(theirs.static_body, shape.radius, shape.offset)
            copy.collision_type, copy.friction = shape.collision_type, shape.friction
            copies.append(copy)
        for k, copy in enumerate(copies[-len(objects) :]):
            copy.unsafe_set_radius(0.3)
            copy.unsafe_set_offset((objects[k, st.OBJ_X], objects[k, st.OBJ_Y]))
        body = pymunk.Body(world.robot.mass_kg, math.inf)
        body.position = start
        robot = pymunk.Circle(body, world.robot.radius_m)
        robot.collision_type, robot.friction = physics.ROBOT, 0.6
        robot.filter = pymunk.ShapeFilter(categories=0b10)
        theirs.add(body, *copies, robot)
        told = []
        for other in (physics.OBSTACLE, physics.OBJECT):
            theirs.on_collision(physics.ROBOT, other, begin=lambda a, s, d: told.append(1))
        S, N, *_ = st.fresh(0)
        S[st.X], S[st.Y] = start
        rng = np.random.default_rng(8)
        begun = 0
        for _ in range(400):
            fx, fy = 60.0 + rng.normal(0, 20), rng.normal(0, 40)
            x, y, vx, vy = physics.step_pymunk(pym, fx, fy, 0.02, 5, S, N)
            begun += int(pym[physics.BEGUN])
            pym[physics.BEGUN] = 0
            S[st.X], S[st.Y], S[st.VX], S[st.VY] = x, y, vx, vy
            for _ in range(5):
                body.force = (fx, fy)
                theirs.step(0.02)
            assert (x, y, vx, vy) == (*body.position, *body.velocity)
        assert begun == len(told) > 0
        physics.close_space(pym)
        assert pym[physics.SPACE] == 0
