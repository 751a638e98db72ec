"""Live runs: precomputed with a silent operator, played out frame by frame, cut at a click.

A run is a function of (scenario, behavior, seed, run index), and the operator's draws
happen whether or not it interrupts; so the run a silent operator watches equals, event for
event, the run an interrupting operator ends, up to the interruption. A participant's run is
therefore the silent run cut at the time of the frame they saw when they clicked
(`cut_record`); tests hold this prefix property against the simulated operators.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

from trustcli.core.behavior import Behavior
from trustcli.errors import InputError
from trustcli.files.records import run_record
from trustcli.sim.engine import RunResult, simulate_run
from trustcli.sim.operator import Interruption
from trustcli.sim.placing import SuspiciousObject
from trustcli.sim.session import RUNS, session_seed
from trustcli.sim.world import OperatorModel, Patrol

#: Which stream of its session a live run draws from (`session_seed`): main-session run r
#: draws as command r of a `trust adapt --learn` session does; practice run k its own.
MAIN = RUNS


@dataclass(frozen=True)
class LiveRun:
    """A silent run and what is needed to play it: `times`/`xy` sample the robot's path."""

    result: RunResult
    times: tuple[float, ...]
    xy: tuple[tuple[float, float], ...]

    @property
    def duration_s(self) -> float:
        return self.result.duration_s

    @property
    def events(self) -> list[dict[str, Any]]:
        return self.result.events

    def position(self, t: float) -> tuple[float, float]:
        """The robot at simulated time t [s], linear between the path's samples [m]."""
        k = bisect.bisect_right(self.times, t)
        if k <= 0:
            return self.xy[0]
        if k >= len(self.times):
            return self.xy[-1]
        t0, t1 = self.times[k - 1], self.times[k]
        (x0, y0), (x1, y1) = self.xy[k - 1], self.xy[k]
        u = 0.0 if t1 <= t0 else (t - t0) / (t1 - t0)
        return x0 + u * (x1 - x0), y0 + u * (y1 - y0)

    def seen_by(self, t: float) -> int:
        """How many events a page has shown by its frame at simulated time t: all with t_s ≤ t
        (events carry their time rounded to the millisecond, so t is compared so rounded)."""
        return bisect.bisect_right([e["t_s"] for e in self.events], round(t, 3))

    def frame_time(self, k: int, step_s: float) -> float:
        """Frame k's simulated time [s]: frames sit on one grid, every `step_s` from 0, the
        last at the run's end, so every stream of a run (a resume, a reconnect) sends the
        same frames and a click can be checked against them."""
        return min(k * step_s, self.duration_s)

    def frame_at(self, t_s: float, step_s: float) -> float | None:
        """The time of the frame a page shows as `t_s` (frames carry their time rounded to
        the millisecond), or None when no frame is there."""
        if not math.isfinite(t_s) or t_s < -5e-4:
            return None
        last = self.last_frame(step_s)
        # The frames either side (the end's frame is nearer than one step to the one before).
        for k in {min(math.floor(t_s / step_s), last), min(math.ceil(t_s / step_s), last)}:
            t = round(self.frame_time(k, step_s), 3)
            if abs(t - t_s) <= 5e-4:
                return t
        return None

    def last_frame(self, step_s: float) -> int:
        """The index of the end's frame."""
        return math.ceil(self.duration_s / step_s - 1e-9)

    def first_frame(self, start_s: float, step_s: float) -> int:
        """The index of the frame a stream from `start_s` starts with: the last at or before."""
        last = self.last_frame(step_s)
        if start_s >= round(self.duration_s, 3):
            return last
        # A page's frame time is rounded to the millisecond: half of one is still that frame.
        return min(math.floor((max(start_s, 0.0) + 5e-4) / step_s), last)

    def frames(self, start_s: float, step_s: float) -> Iterator[dict[str, Any]]:
        """The frames from the one at or before `start_s` to the end: the robot's position
        and the events that came since the previous frame (the first carries every event up
        to it, so a resumed page redraws what it had shown)."""
        sent = 0
        last = self.last_frame(step_s)
        for k in range(self.first_frame(start_s, step_s), last + 1):
            t = self.frame_time(k, step_s)
            upto = self.seen_by(t)
            x, y = self.position(t)
            yield {
                "t": round(t, 3),
                "x": round(x, 3),
                "y": round(y, 3),
                "events": self.events[sent:upto],
                "seen": upto,
                "end": k == last,
            }
            sent = upto

    def trail(self, upto_s: float, step_s: float) -> list[list[float]]:
        """The robot's positions at the frames before `upto_s` [m]: a resumed page's trail."""
        return [
            [round(v, 2) for v in self.position(self.frame_time(k, step_s))]
            for k in range(self.first_frame(upto_s, step_s))
        ]


def precompute(
    patrol: Patrol,
    behavior: Behavior,
    operator: OperatorModel,
    seed: int,
    session: int,
    stream: int,
    index: int,
) -> LiveRun:
    """The run `index` of `stream` of session `session`, watched by the silent `operator`."""
    result = simulate_run(
        patrol,
        behavior,
        operator,
        session_seed(seed, session, stream, index),
        run=index,
        seed=seed,
        record_path=True,
    )
    path = result.path
    times = tuple(float(v) for v in path[:, 0])
    xy = tuple((float(a), float(b)) for a, b in path[:, 1:3])
    end = result.events[-1]["at"] if result.events else list(patrol.world.start)
    if not times or times[-1] < result.duration_s:
        times += (result.duration_s,)
        xy += ((float(end[0]), float(end[1])),)
    return LiveRun(result, times, xy)


def cut_record(
    live: LiveRun,
    t_s: float,
    events_seen: int | None,
    category: str,
    phrase: str,
    *,
    operator: str,
    text: str | None = None,
) -> dict[str, Any]:
    """The run record of `live` interrupted at the frame of simulated time `t_s`, after the
    page had shown `events_seen` events (default: all with t_s ≤ t_s), with the feedback
    (category, phrase) and the participant's optional free text.

    Raises:
        InputError: t_s outside the run, or events_seen not what a frame at t_s shows.
    """
    result = live.result
    if not (math.isfinite(t_s) and 0.0 <= t_s <= result.duration_s):
        raise InputError(f"t_s {t_s} is outside the run (0 … {result.duration_s:.3f} s)")
    times = [e["t_s"] for e in result.events]
    shown = round(t_s, 3)
    least, most = bisect.bisect_left(times, shown), bisect.bisect_right(times, shown)
    seen = most if events_seen is None else events_seen
    if not least <= seen <= most:
        raise InputError(f"a frame at {t_s} s shows {least} … {most} events, not {seen}")
    events = [dict(e) for e in result.events[:seen]]
    x, y = live.position(t_s)
    interrupted = {
        "t_s": round(t_s, 3),
        "type": "interrupted",
        "at": [round(x, 2), round(y, 2)],
        "reason": "human",
        "category": category,
        "phrase": phrase,
        "click_s": t_s,
    }  # the click's time exactly, for `trust study replay`
    if text:
        interrupted["text"] = text
    events.append(interrupted)
    return run_record(CutRun(result, events, t_s, category, phrase, operator))


class CutRun:
    """A silent run as a participant cut it at `t_s` [s], read as `run_record` reads a
    `RunResult`: its run, seed, behavior and objects; `events`, its log up to the cut (the
    interruption last), and the counts they make; the outcome "interrupted", with the
    participant's feedback (category, phrase), for `operator`."""

    def __init__(self, result: RunResult, events: list[dict[str, Any]], t_s: float,
                 category: str, phrase: str, operator: str):  # fmt: skip
        self.run, self.seed, self.behavior = result.run, result.seed, result.behavior
        self.objects: tuple[SuspiciousObject, ...] = result.objects
        self.operator, self.duration_s, self.events = operator, t_s, events
        self.outcome, self.failure = "interrupted", None
        self.interruption = Interruption("human", t_s, category, phrase)
        classified = [e for e in events if e["type"] == "classified"]
        self.said: dict[int, str] = {e["object"]: e["said"] for e in classified}
        dangerous = {o.index: o.dangerous for o in self.objects}
        wrong = [dangerous[e["object"]] for e in classified if not e["correct"]]
        self.contacts = sum(e["type"] == "contact" for e in events)
        self.missed = sum(e["type"] == "missed" for e in events)
        self.false_positives = wrong.count(False)
        self.false_negatives = wrong.count(True)
        self.classified = len(self.said)


def watched_record(live: LiveRun, *, operator: str) -> dict[str, Any]:
    """The record of a run nobody interrupted: the silent run as it ended."""
    return run_record(live.result, operator=operator)
