"""Perception: the camera that finds the objects, and where it places them.

The camera updates every control period (and over a cruise or a scan as a whole): each
unnoticed object within range is detected with a hazard that falls with speed (motion blur);
one that leaves the range unnoticed was missed, and the operator saw it. A detected object is
placed with an error that grows with its distance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass
class _Noise:
    """Standard normals from the run's generator, drawn 256 at a time: a draw costs a list pop.
    The block drawn last stays as an array too, for kernels (`Motion.follow`) to read on from
    `used()` and report back how many they took (`skip`)."""

    rng: np.random.Generator
    _normal: list = field(default_factory=list)
    block: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def normal(self) -> float:
        if not self._normal:
            self.block = self.rng.standard_normal(256)
            self._normal = self.block.tolist()[::-1]
        return self._normal.pop()

    def used(self) -> int:
        """How many of `block` have been drawn."""
        return len(self.block) - len(self._normal)

    def skip(self, count: int) -> None:
        """Count `count` more of `block` as drawn."""
        if count:
            del self._normal[-count:]


class Perception:
    """Sensing (a mixin of `_Run`)."""

    def sense(self, x: float, y: float, speed: float, dt: float) -> None:
        """One camera update over the last `dt` seconds, at (x, y) moving at `speed`.

        Nothing can happen while no unnoticed object is in range and the robot has not
        moved, since the last full update at (ax, ay), by the `slack` that every unnoticed
        object then lay beyond the range: that case returns at once (no draw is skipped:
        draws are only for objects in range)."""
        ax, ay, slack = self.sense_slack
        if math.hypot(x - ax, y - ay) < slack:
            return
        self.sense_from(0, x, y, speed, dt, math.inf, False)

    def sense_from(
        self, first: int, x: float, y: float, speed: float, dt: float, slack: float, drawn: bool
    ) -> None:
        """A full camera update from object `first` on, the objects before it done (by the
        `advance` kernel, which stops at the first that needs more than arithmetic): `slack`
        is theirs, and `drawn` says object `first`'s draw was made and found it."""
        reach = self.sensor.range_m
        for i in range(first, len(self.objects)):
            if self.detected[i] or self.missed_flags[i]:
                continue
            o = self.objects[i]
            distance = math.hypot(o.position[0] - x, o.position[1] - y)
            if distance <= reach:
                slack = -math.inf
                self.in_range[i] = True
                self.sensing[i] = 1
                found = drawn and i == first
                if not found:
                    rate = self.sensor.detection_rate(speed, o.appearance.visibility)
                    found = self.rng.random() < 1.0 - math.exp(-rate * dt)
                if found:
                    self.detected[i] = True
                    self.sensing[i] = 2
                    self.queue.append(i)
                    self.locate(i)
                    self.event("detected", object=i, distance_m=round(distance, 3))
            elif self.in_range[i]:
                # The operator watched the robot pass it by.
                self.missed_flags[i] = True
                self.sensing[i] = 2
                self.event("missed", object=i)
                if self.watch("missed"):
                    return
            elif distance - reach - 1e-9 < slack:
                slack = distance - reach - 1e-9
        self.sense_slack = (x, y, slack)

    def locate(self, i: int) -> None:
        """The camera's estimate of object i's position: off by a normal error whose size
        grows with the distance, localisation_noise_m at the sensor's full range."""
        ox, oy = self.objects[i].position
        sigma = (
            self.sensor.localisation_noise_m
            * math.dist(self.position(), (ox, oy))
            / self.sensor.range_m
        )
        self.sensed[i] = (ox + sigma * self.noise.normal(), oy + sigma * self.noise.normal())

    def any_unnoticed_in_range(self) -> bool:
        return any(
            self.in_range[i] and not (self.detected[i] or self.missed_flags[i])
            for i in range(len(self.objects))
        )

    def distance_to_range(self, x: float, y: float, ux: float, uy: float) -> float:
        """How far along (ux, uy) until an unnoticed object comes into camera range [m]."""
        best = math.inf
        r2 = self.sensor.range_m**2
        for i, o in enumerate(self.objects):
            if self.detected[i] or self.missed_flags[i] or self.in_range[i]:
                continue
            dx, dy = o.position[0] - x, o.position[1] - y
            along = dx * ux + dy * uy
            cross2 = dx * dx + dy * dy - along * along
            if cross2 >= r2:
                continue
            half = math.sqrt(r2 - cross2)
            if along - half > 0:
                best = min(best, along - half)
            elif along + half > 0:
                return 0.0
        return best
