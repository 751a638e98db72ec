"""The runs of a study's sessions as the participants see them: which run a session is at,
its precomputed `LiveRun` (cached), how far its stream of frames has got, the frame a click
snaps to, and the `length.minutes` deadline. `Streams` is a part of
`trustcli.study.driver.Driver` (`driver.streams`) and owns what it keeps: the run cache and,
in memory, how far each session's stream has got, both read and changed under a lock of its
own (the routes run in several threads).
"""

from __future__ import annotations

import threading
from collections import OrderedDict

from trustcli.core.behavior import Behavior
from trustcli.sim.session import PRACTICE, session_generators
from trustcli.study.live import MAIN, LiveRun, precompute
from trustcli.study.phases import PRACTICE_RUN, RUN, StepError
from trustcli.study.spec import Study


class Streams:
    """The runs and streams of one study's sessions, read from a session's state (the dict
    the driver loads from its store); nothing here writes the store."""

    def __init__(self, study: Study, clock, cache: int = 256):
        """`clock()` is the server's wall clock [s]; `cache` how many precomputed runs are
        kept (the least recently asked for goes first)."""
        self.study, self.clock = study, clock
        self._runs: OrderedDict[tuple, LiveRun] = OrderedDict()
        self._cache = cache
        self._guard = threading.Lock()
        #: How far each session's stream has got: token → (run, the last frame's time [s],
        #: wall time of its end's frame). The state keeps it too, every SAVE_EVERY_S.
        self._streamed: dict[str, tuple[str, float, float | None]] = {}

    @staticmethod
    def run_id(state: dict) -> str | None:
        """The current run's name ("p0" a practice run, "m3" the fourth main run), or None
        between runs."""
        if state["phase"] == PRACTICE_RUN:
            return f"p{state['practice']}"
        if state["phase"] == RUN:
            return f"m{state['runs']}"
        return None

    def live(self, state: dict) -> LiveRun:
        """The current run of the session in `state` (a practice or a main run),
        precomputed with the session's silent operator (cached)."""
        behavior = self.run_behavior(state)
        stream, index = (
            (PRACTICE, state["practice"])
            if state["phase"] == PRACTICE_RUN
            else (MAIN, state["runs"])
        )
        key = (state["number"], stream, index, behavior.indices, state["operator"])
        # The routes ask from several threads at once: the cache is read and changed under
        # the lock, and the run (a simulation) is made outside it. Two threads may both make a
        # run not yet there; they make the same one, and the second's replaces the first's.
        with self._guard:
            if key in self._runs:
                self._runs.move_to_end(key)
                return self._runs[key]
        patrol = self.study.patrol
        operator = (
            self.study.human()
            if state["operator"] == "human"
            else patrol.operator(state["operator"]).silent()
        )
        live = precompute(
            patrol, behavior, operator, self.study.spec.seed, state["number"], stream, index
        )
        with self._guard:
            self._runs[key] = live
            while len(self._runs) > self._cache:
                self._runs.popitem(last=False)
        return live

    def run_behavior(self, state: dict) -> Behavior:
        """The behavior of the current run; a practice run's is the study's or, by default,
        the session's initial behavior."""
        if state["phase"] == RUN:
            return self.study.behavior(state["behavior"])
        if self.study.practice_behavior is not None:
            return self.study.practice_behavior
        _, agent = session_generators(self.study.spec.seed, state["number"])
        return self.study.patrol.scenario.space.random_behavior(agent)

    @property
    def step_s(self) -> float:
        """Simulated time between two frames [s]."""
        playback = self.study.spec.playback
        return playback.speed / playback.frame_rate

    def streaming(self, token: str, run: str, t_s: float, end: bool) -> None:
        """The stream of run `run` is sending its frame at `t_s` (before the page has it):
        from now on a click there is one the page can have seen."""
        with self._guard:
            was = self._streamed.get(token)
            ended = was[2] if was is not None and was[0] == run else None
            if end and ended is None:
                ended = self.clock()
            far = max(t_s, was[1]) if was is not None and was[0] == run else t_s
            self._streamed[token] = (run, far, ended)

    def streamed(self, token: str, state: dict) -> tuple[float, float | None]:
        """(the furthest frame streamed of the current run [s], the wall time its end was
        streamed or None): what the server, not the page, says was shown."""
        run = self.run_id(state)
        with self._guard:
            was = self._streamed.get(token)
        far, ended = state.get("watched_s", 0.0), state.get("ended_at")
        if was is not None and was[0] == run:
            far = max(far, was[1])
            ended = ended if was[2] is None else was[2]
        return far, ended

    def deadline(self, state: dict) -> float | None:
        """When the main part's `length.minutes` are up [wall time, s], in a main run."""
        if state["phase"] != RUN:
            return None
        return state["main_started"] + 60 * self.study.spec.length.minutes

    def shown(self, token: str, state: dict, live: LiveRun, t_s: float) -> float:
        """A person's click time snapped to the frame streamed there; StepError (409) when
        no frame is there or it has not been streamed. (A bot, created with the researcher's
        token, clicks at its operator model's exact time, as `run_session` does.)"""
        far, _ = self.streamed(token, state)
        if t_s > far + 5e-4:
            raise StepError(f"{t_s} s of the run was never streamed (the stream is at {far} s)")
        frame = live.frame_at(t_s, self.step_s)
        if frame is None:
            raise StepError(
                f"no frame was streamed at {t_s} s (frames are {self.step_s:g} s of the run apart)"
            )
        return frame

    def watched_to_end(self, token: str, state: dict, live: LiveRun) -> None:
        """StepError (409) unless the run's end has been streamed and the review window at
        the goal has passed on the server's clock."""
        far, ended = self.streamed(token, state)
        if ended is None:
            raise StepError(
                f"the run has not been streamed to its end ({far:.1f} of {live.duration_s:.1f} s)"
            )
        left = self.study.spec.playback.review_s - (self.clock() - ended)
        if left > 0:
            raise StepError(f"the review at the goal is still open ({left:.1f} s left)")

    def same_run(self, state: dict, run: str) -> None:
        """StepError (409) unless `run` is the session's current run."""
        if self.run_id(state) != run:
            raise StepError(f"run '{run}' is over; the session is at '{self.run_id(state)}'")
