"""The operator: watches the run, interrupts with its probabilities, and keeps the log.

Every interruption the operator may make (paper §5.2: late, a contact, a misclassified or
missed object) goes through `watch`, which draws whether it happens whatever the outcome, so
a run watched by a silent operator equals the interrupted run up to the interruption.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

COMPLETED, INTERRUPTED, FAILED = "completed", "interrupted", "failed"


@dataclass(frozen=True, slots=True)
class Interruption:
    reason: str  # late | contact | false_positive | false_negative | missed
    at_s: float
    category: str
    phrase: str


class Watching:
    """The operator and the log (a mixin of `_Run`)."""

    def event(self, kind: str, **data: Any) -> None:
        """Log what happened now, and where the robot was [m] (made into the log's lines,
        `RunResult.events`, only when they are read: a trial of an evaluation never does)."""
        self.events.append((self.t, kind, self.x, self.y, data))

    def watch(self, reason: str) -> bool:
        """The operator sees `reason` happen and interrupts with its probability."""
        if self.rng.random() >= self.operator.p_interrupt(reason):
            return False
        category = self.patrol.scenario.vocabulary.category(self.operator.feedback[reason])
        phrases = category.synonyms or (category.phrase,)
        phrase = phrases[int(self.rng.integers(len(phrases)))]
        interruption = Interruption(reason, self.t, category.name, phrase)
        self.event("interrupted", reason=reason, category=category.name, phrase=phrase)
        self.end = (INTERRUPTED, interruption, None)
        return True

    def fail(self, why: str) -> None:
        self.event("failed", why=why)
        self.end = (FAILED, None, why)

    def check_clock(self) -> None:
        if not self.late_checked and self.t >= self.operator.time_limit_s:
            self.late_checked = True
            self.event("time_limit", limit_s=self.operator.time_limit_s)
            self.watch("late")
        if self.end is None and self.t >= self.timing.time_cap_s:
            self.fail("time cap")

    def next_clock_event(self) -> float:
        """Simulated time of the next clock event (the operator's limit, the cap) [s]."""
        if self.late_checked:
            return self.timing.time_cap_s
        return min(self.timing.time_cap_s, self.operator.time_limit_s)

    def register_contacts(self) -> None:
        for kind, index in self.pending_contacts:
            self.contacts += 1
            extra = {} if index is None else {"object": index}
            self.event("contact", **{"with": kind}, **extra)
            if self.end is None:
                self.watch("contact")
        self.pending_contacts.clear()
