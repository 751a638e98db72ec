"""The study session's phases, how its main part ends, the error a step raises, and the lock
that runs one session's steps one at a time (trustcli.study.driver's vocabulary).

Phases: consent → instructions → practice (runs that do not count) → run ⇄ questionnaire /
adaptation → final → done; or declined.
"""

from __future__ import annotations

import functools
import threading

CONSENT, INSTRUCTIONS, PRACTICE_RUN, RUN = "consent", "instructions", "practice", "run"
QUESTIONNAIRE, ADAPTATION, FINAL, DONE, DECLINED = (
    "questionnaire",
    "adaptation",
    "final",
    "done",
    "declined",
)
PHASES = (
    CONSENT,
    INSTRUCTIONS,
    PRACTICE_RUN,
    RUN,
    QUESTIONNAIRE,
    ADAPTATION,
    FINAL,
    DONE,
    DECLINED,
)


class StepError(Exception):
    """A step the session is not waiting for, or one with bad content (HTTP 409 / 422)."""

    def __init__(self, message: str, status: int = 409):
        super().__init__(message)
        self.status = status


def one_at_a_time(step):
    """Run a session's steps one at a time: a double click, or the stream saving where it is
    while a click is recorded, must not interleave one step's load and save with another's."""

    @functools.wraps(step)
    def locked(self, token, *args, **kwargs):
        with self._guard:
            lock = self._locks.setdefault(token, threading.Lock())
        with lock:
            return step(self, token, *args, **kwargs)

    return locked
