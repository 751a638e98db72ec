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

from trustcli.sim import physics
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


def test_the_adapter_steps_as_pymunks_api_does_contacts_and_all():
    """The kernel's Chipmunk calls (`step_pymunk`) and its reading of the cpBody (`BODY_P`,
    `BODY_V`) against pymunk's own `Body.position = …`, `Body.force`, `Space.step` and
    `Body.position`: the same numbers, bit for bit, through a collision with a wall."""
    ours, body = _space()
    contacts = np.zeros(3 + 2 * physics.CONTACT_ROOM, dtype=np.int64)
    begun = []
    ours.on_collision(
        physics.ROBOT, physics.OBSTACLE, begin=lambda a, s, d: begun.append(1) or None
    )
    handles = np.array(
        [1, physics.address(ours._space), physics.address(body._body)], dtype=np.int64
    )
    view = physics.body_view(body)
    S, N, *_ = st.fresh(0)
    theirs, their_body = _space()
    rng = np.random.default_rng(3)
    S[st.VX] = their_body_vx = 2.0
    their_body.velocity = (their_body_vx, 0.0)
    for _ in range(60):
        fx, fy = rng.normal(0, 40, 2)
        x, y, vx, vy = physics.step_pymunk(handles, view, contacts, fx, fy, 0.02, 5, S, N)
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
    view = physics.body_view(body)
    assert tuple(view[physics.BODY_P : physics.BODY_P + 2]) == (1.25, -3.5)
    assert tuple(view[physics.BODY_V : physics.BODY_V + 2]) == (0.75, 2.0)
