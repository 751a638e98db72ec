"""Perception: the camera that finds the objects, and where it places them.

The camera updates every control period (and over a cruise or a scan as a whole): each
unnoticed object within range is detected with a hazard that falls with speed (motion blur);
one that leaves the range unnoticed was missed, and the operator saw it. A detected object is
placed with an error that grows with its distance.
"""

from __future__ import annotations

import math

from trustcli.sim import state as st
from trustcli.sim.arith import exp, hypot, normal_pair
from trustcli.sim.compiled import kernel
from trustcli.sim.draws import drawn
from trustcli.sim.operator import E_DETECTED, E_MISSED, REASON_MISSED, draw, log, watch
from trustcli.sim.world import detection_rate

#: What a camera update stops at an object for (`camera`).
DETECTED, PASSED = 1, 2


@kernel
def camera(objects, sensing, slack, x, y, speed, dt, first, range_m, rate_per_s, blur, u, at):
    """One camera update over the last `dt` [s] at (x, y) [m], moving at `speed` [m/s], from
    object `first` on (the objects before it done by an update that stopped at one).

    `objects` rows are (x, y, visibility); `sensing` per object: 0 unnoticed out of range,
    1 unnoticed in range, 2 detected or missed (read and written). Each unnoticed object in
    range takes one uniform from `u` at `at` (at most one per object: the caller leaves that
    many). `slack` is (x, y, slack, running slack): where the last full update was and how
    far the robot may move from there before an unnoticed object can come into range (so an
    update that cannot change anything returns at once: draws are only for objects in
    range), and the slack of the update under way.

    Returns (the object it stopped at, DETECTED or PASSED, its distance [m]), or (-1, 0, 0)
    when the update is done.
    """
    if first == 0:
        if hypot(x - slack[0], y - slack[1]) < slack[2]:
            return -1, 0, 0.0
        running = math.inf
    else:
        running = slack[3]
    for i in range(first, objects.shape[0]):
        if sensing[i] == 2:
            continue
        distance = hypot(objects[i, 0] - x, objects[i, 1] - y)
        if distance <= range_m:
            running = -math.inf
            sensing[i] = 1
            rate = detection_rate(rate_per_s, objects[i, 2], speed, blur)
            draw = u[at[0]]
            at[0] += 1
            if draw < 1.0 - exp(-rate * dt):
                sensing[i] = 2
                slack[3] = running
                return i, DETECTED, distance
        elif sensing[i] == 1:
            # Out of range, never detected: the operator watched the robot pass it by.
            sensing[i] = 2
            slack[3] = running
            return i, PASSED, distance
        elif distance - range_m - 1e-9 < running:
            running = distance - range_m - 1e-9
    slack[0], slack[1], slack[2], slack[3] = x, y, running, running
    return -1, 0, 0.0


@kernel
def locate(i, run, mut, u, at):
    """The camera's estimate of object i's position: off by a normal error whose size grows
    with the distance, the sensor's localisation noise at its full range [m]."""
    M, objects = run.constants, run.objects
    S, N, marks, sensed, order = mut.floats, mut.ints, mut.marks, mut.sensed, mut.order
    ox, oy = objects[i, st.OBJ_X], objects[i, st.OBJ_Y]
    sigma = M[st.LOCATE_NOISE] * hypot(S[st.X] - ox, S[st.Y] - oy) / M[st.RANGE]
    zx, zy = normal_pair(draw(u, at, N), draw(u, at, N))
    if marks[i, st.LOCATED] == 0:
        marks[i, st.LOCATED] = 1
        order[N[st.NUM_LOCATED]] = i
        N[st.NUM_LOCATED] += 1
    sensed[i, 0], sensed[i, 1] = ox + sigma * zx, oy + sigma * zy


@kernel
def seen(i, kind, distance, run, mut, u, at):
    """What follows the camera's finding object i (`kind`, at `distance` [m]): a detected
    one is located and queued to scan; one passed by was missed, and the operator may
    interrupt. Whether the run ended."""
    operator = run.operator
    S, N, marks, queue, log_i, log_f = (
        mut.floats, mut.ints, mut.marks, mut.queue, mut.log_ints, mut.log_floats
    )
    if kind == DETECTED:
        queue[N[st.NUM_QUEUED]] = i
        N[st.NUM_QUEUED] += 1
        locate(i, run, mut, u, at)
        log(S, N, log_i, log_f, E_DETECTED, i, 0, 0, distance)
        return False
    marks[i, st.MISSED] = 1
    log(S, N, log_i, log_f, E_MISSED, i, 0, 0, 0.0)
    return watch(REASON_MISSED, operator, u, at, S, N, log_i, log_f)


@kernel
def sense_from(first, x, y, speed, dt, run, mut, u, at):
    """A camera update over the last `dt` [s] at (x, y) [m] moving at `speed` [m/s], from
    object `first` on (`camera`), what it found told (`seen`)."""
    M, objects = run.constants, run.objects
    S, N, marks = mut.floats, mut.ints, mut.marks
    sensing = marks[:, st.SENSING]
    while N[st.END] == 0:
        if not drawn(u, at, at[0] + objects.shape[0]):
            N[st.NEEDS] = st.NEEDS_DRAWS
            return
        slack = S[st.SLACK_X : st.SLACK_RUNNING + 1]
        stop, kind, distance = camera(
            objects, sensing, slack, x, y, speed, dt, first, M[st.RANGE],
            M[st.DETECTION_RATE], M[st.BLUR_SPEED], u, at,
        )  # fmt: skip
        if stop < 0 or seen(stop, kind, distance, run, mut, u, at):
            return
        first = stop + 1
