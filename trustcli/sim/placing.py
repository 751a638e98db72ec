"""The run's objects: six suspicious objects placed at random at the start of every run.

Each object gets an appearance drawn uniformly and a hidden label (dangerous with the
world's probability), then a place in one of the world's regions, chosen in proportion to
its area, uniformly within it, clear of the obstacles and of the objects placed before it
(rejection sampling). All of it from the run's draws, inside the compiled run
(`mission.execute` calls `place_objects`); Python reads the objects back as
`SuspiciousObject`s when a result's objects are asked for (`objects_of`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from trustcli.sim import state as st
from trustcli.sim.arith import hypot
from trustcli.sim.compiled import kernel
from trustcli.sim.draws import choose, drawn
from trustcli.sim.world import Appearance, Patrol, nearer_than_kernel

#: Tries of the rejection sampling of one object's place, at most.
_PLACE_TRIES = 10_000


@dataclass(frozen=True, slots=True)
class SuspiciousObject:
    """One of the run's objects: where it is, what it looks like, what it really is."""

    index: int
    position: tuple[float, float]
    appearance: Appearance
    dangerous: bool


def placing_arrays(patrol: Patrol) -> tuple[np.ndarray, ...]:
    """What `place_objects` reads of the world, made once: the appearances' radii [m] and
    their rows (visibility, radius [m], trace, clutter), the regions' cumulative share of
    the area and their rectangles, and (count, p_dangerous, clearance [m], separation [m])."""
    if "placing" not in patrol._arrays:
        world = patrol.world
        rects = np.array([r for _, r in world.regions], dtype=float)
        areas = (rects[:, 2] - rects[:, 0]) * (rects[:, 3] - rects[:, 1])
        cdf = np.cumsum(areas) / float(np.cumsum(areas)[-1])
        looks = np.array(
            [(a.visibility, a.radius_m, a.trace, a.clutter) for a in world.appearances],
            dtype=float,
        )
        rules = np.array(
            [world.object_count, world.p_dangerous, world.clearance_m, world.separation_m]
        )
        patrol._arrays["placing"] = (looks[:, 1].copy(), looks, cdf, rects, rules)
    return patrol._arrays["placing"]


def objects_of(patrol: Patrol, objects: np.ndarray) -> tuple[SuspiciousObject, ...]:
    """The run's objects from their kernel rows (`state.OBJ_*`)."""
    appearances = patrol.world.appearances
    return tuple(
        SuspiciousObject(i, (row[st.OBJ_X], row[st.OBJ_Y]), appearances[int(row[st.OBJ_LOOK])],
                         row[st.OBJ_DANGEROUS] != 0.0)
        for i, row in enumerate(objects.tolist())
    )  # fmt: skip


@kernel(inline=True)
def place_objects(placing, obstacles, u, at):
    """The run's objects as the kernels read them (rows of `state.OBJ_*`), from the uniforms
    `u` at `at`: each with an appearance drawn uniformly and a hidden label, in a region
    chosen in proportion to its area, uniformly within it, clear of obstacles and of the
    others (rejection sampling, by `_place`). Returns (status, rows): status as `_place`'s."""
    radii, looks, cdf, rects, rules = placing
    shapes, boxes = obstacles
    count = int(rules[0])
    status, kinds, dangerous, placed = _place(
        u, at, count, radii, rules[1], rules[2], rules[3], cdf, rects, shapes, boxes
    )
    rows = np.zeros((count, st.OBJ_COLUMNS))
    for i in range(count):
        k = kinds[i]
        rows[i, st.OBJ_X], rows[i, st.OBJ_Y] = placed[i, 0], placed[i, 1]
        rows[i, st.OBJ_VISIBILITY], rows[i, st.OBJ_RADIUS] = looks[k, 0], looks[k, 1]
        rows[i, st.OBJ_DANGEROUS] = 1.0 if dangerous[i] else 0.0
        rows[i, st.OBJ_TRACE], rows[i, st.OBJ_CLUTTER] = looks[k, 2], looks[k, 3]
        rows[i, st.OBJ_LOOK] = k
    return status, rows


@kernel(inline=True)
def _place(u, at, count, radii, p_dangerous, clearance, separation, cdf, rects, shapes, boxes):
    """The run's `count` objects, from the uniforms `u` at `at`: for each, its appearance (an
    index into `radii`, their radii [m]), whether it is dangerous, then its place by
    rejection sampling, three uniforms a try: a region by `cdf` (the regions' cumulative
    share of the area), a point uniformly in it, kept when it is clearance plus its radius
    clear of every obstacle and `separation` from every one placed before [m]. Returns
    (status, appearances, dangerous, places): status 0 placed; 1 the draws ran out (none
    used: call again with more); 2 _PLACE_TRIES tries found no room."""
    kinds = np.zeros(count, dtype=np.int64)
    dangerous = np.zeros(count, dtype=np.bool_)
    placed = np.zeros((count, 2))
    k = at[0]
    for index in range(count):
        if not drawn(u, at, k + 2):
            return 1, kinds, dangerous, placed
        kinds[index] = choose(u[k], radii.shape[0])
        dangerous[index] = u[k + 1] < p_dangerous
        k += 2
        margin = clearance + radii[kinds[index]]
        done = False
        for _ in range(_PLACE_TRIES):
            if not drawn(u, at, k + 3):
                return 1, kinds, dangerous, placed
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
            for j in range(index):
                if hypot(x - placed[j, 0], y - placed[j, 1]) < separation:
                    clear = False
                    break
            if clear:
                placed[index, 0], placed[index, 1] = x, y
                done = True
                break
        if not done:
            return 2, kinds, dangerous, placed
    at[0] = k
    return 0, kinds, dangerous, placed
