"""Perception: the camera that finds the objects, and where it places them.

The camera updates every control period (and over a cruise or a scan as a whole): each
unnoticed object within range is detected with a hazard that falls with speed (motion blur);
one that leaves the range unnoticed was missed, and the operator saw it. A detected object is
placed with an error that grows with its distance.
"""

from __future__ import annotations

import math

import numpy as np

from trustcli.sim.arith import exp, hypot
from trustcli.sim.compiled import kernel

#: What a camera update stops at an object for (`camera`).
DETECTED, PASSED = 1, 2


@kernel
def detection_rate(rate_per_s, visibility, speed, blur_speed):
    """λ [1/s]: the hazard of detecting an object of `visibility` in range while moving at
    `speed` [m/s]. Motion blur halves the rate every blur_speed·ln 2 m/s, so a fast robot
    both spends less time near each object and sees it less well while it does."""
    return rate_per_s * visibility * exp(-speed / blur_speed)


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


class Perception:
    """Sensing (a mixin of `_Run`)."""

    def sense(self, x: float, y: float, speed: float, dt: float) -> None:
        """One camera update over the last `dt` seconds, at (x, y) moving at `speed`."""
        self.sense_from(0, x, y, speed, dt)

    def sense_from(self, first: int, x: float, y: float, speed: float, dt: float) -> None:
        """A camera update from object `first` on (`camera`), its events logged."""
        sensor = self.sensor
        while self.end is None:
            self.draws.reserve(len(self.objects))
            slack = np.array(self.sense_slack)
            stop, kind, distance = camera(
                self.object_xy, self.sensing, slack, x, y, speed, dt, first, sensor.range_m,
                sensor.detection_rate_per_s, sensor.blur_speed_mps, self.draws.u, self.draws.at,
            )  # fmt: skip
            self.sense_slack = tuple(slack.tolist())
            if stop < 0 or self.seen(stop, kind, distance):
                return
            first = stop + 1

    def seen(self, i: int, kind: int, distance: float) -> bool:
        """What follows the camera's finding object i (`kind`, at `distance` [m]): a detected
        one is located and queued to scan; one passed by was missed, and the operator may
        interrupt. Whether the run ended."""
        if kind == DETECTED:
            self.detected.add(i)
            self.queue.append(i)
            self.locate(i)
            self.event("detected", object=i, distance_m=round(distance, 3))
            return False
        self.missed.add(i)
        self.event("missed", object=i)
        return self.watch("missed")

    def locate(self, i: int) -> None:
        """The camera's estimate of object i's position: off by a normal error whose size
        grows with the distance, localisation_noise_m at the sensor's full range."""
        ox, oy = self.objects[i].position
        sensor = self.sensor
        sigma = sensor.localisation_noise_m * hypot(self.x - ox, self.y - oy) / sensor.range_m
        zx, zy = self.draws.normals()
        self.sensed[i] = (ox + sigma * zx, oy + sigma * zy)
