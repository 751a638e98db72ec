"""The operator: watches the run, interrupts with its probabilities, and keeps the log.

Every interruption the operator may make (paper §5.2: late, a contact, a misclassified or
missed object) goes through `watch`, which draws whether it happens whatever the outcome, so
a run watched by a silent operator equals the interrupted run up to the interruption.

The log is two arrays a row per event (`log`): integers (type, object, a, b) and floats
(time [s], x, y [m], value); `events` makes the lines of a run record from them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from trustcli.sim import state as st
from trustcli.sim.compiled import kernel
from trustcli.sim.draws import choose, drawn

COMPLETED, INTERRUPTED, FAILED = "completed", "interrupted", "failed"
#: How a run ended, as `state.N[END]` holds it.
ENDS = {1: COMPLETED, 2: INTERRUPTED, 3: FAILED}
END_COMPLETED, END_INTERRUPTED, END_FAILED = 1, 2, 3

#: Why the operator may interrupt, in `world.REASONS`'s order.
REASON_LATE, REASON_CONTACT, REASON_FALSE_POSITIVE, REASON_FALSE_NEGATIVE, REASON_MISSED = range(5)
#: Why a run fails, by code.
FAILURES = ("no path", "stuck", "time cap", "objects left unclassified or misclassified")
NO_PATH, STUCK, TIME_CAP, LEFT_WRONG = range(4)

#: The log's event types, by code (`log`).
EVENT_TYPES = (
    "start", "approach", "unreachable", "detected", "missed", "scan", "classified",
    "interrupted", "failed", "time_limit", "contact", "goal",
)  # fmt: skip
(E_START, E_APPROACH, E_UNREACHABLE, E_DETECTED, E_MISSED, E_SCAN, E_CLASSIFIED, E_INTERRUPTED,
 E_FAILED, E_TIME_LIMIT, E_CONTACT, E_GOAL) = range(len(EVENT_TYPES))  # fmt: skip


@dataclass(frozen=True, slots=True)
class Interruption:
    reason: str  # late | contact | false_positive | false_negative | missed
    at_s: float
    category: str
    phrase: str


@kernel
def log(S, N, log_i, log_f, kind, obj, a, b, value):
    """Log an event of `kind` now, where the robot is: its object (-1: none), two integers
    and a float whose meaning the kind gives (see `event_line`). A full log marks the run
    as needing room (`state.NEEDS_ROOM`: Python gives it more and runs it again)."""
    n = N[st.EVENTS]
    if n >= log_i.shape[0]:
        N[st.NEEDS] = st.NEEDS_ROOM
        return
    log_i[n, 0], log_i[n, 1], log_i[n, 2], log_i[n, 3] = kind, obj, a, b
    log_f[n, 0], log_f[n, 1], log_f[n, 2], log_f[n, 3] = S[st.T], S[st.X], S[st.Y], value
    N[st.EVENTS] = n + 1


@kernel
def draw(u, at, N):
    """The run's next uniform; when they have run out, 0.5, with the run marked as needing
    more draws (Python draws them and runs it again, which then takes the same numbers)."""
    k = at[0]
    if not drawn(u, at, k + 1):
        N[st.NEEDS] = st.NEEDS_DRAWS
        return 0.5
    at[0] = k + 1
    return u[k]


@kernel
def watch(reason, operator, u, at, S, N, log_i, log_f):
    """The operator sees `reason` happen and interrupts with its probability (`operator`:
    the probability per reason, then the number of phrases per reason): whether it did."""
    if draw(u, at, N) >= operator[reason]:
        return False
    phrase = choose(draw(u, at, N), int(operator[5 + reason]))
    log(S, N, log_i, log_f, E_INTERRUPTED, -1, reason, phrase, 0.0)
    N[st.END], N[st.REASON], N[st.PHRASE] = END_INTERRUPTED, reason, phrase
    S[st.INTERRUPTED_AT] = S[st.T]
    return True


@kernel
def fail(why, S, N, log_i, log_f):
    log(S, N, log_i, log_f, E_FAILED, -1, why, 0, 0.0)
    N[st.END], N[st.FAILURE] = END_FAILED, why


@kernel
def check_clock(time_limit, time_cap, operator, u, at, S, N, log_i, log_f):
    """The operator's check at its time limit (once), and the run's time cap [s]."""
    if N[st.LATE_CHECKED] == 0 and S[st.T] >= time_limit:
        N[st.LATE_CHECKED] = 1
        log(S, N, log_i, log_f, E_TIME_LIMIT, -1, 0, 0, time_limit)
        watch(REASON_LATE, operator, u, at, S, N, log_i, log_f)
    if N[st.END] == 0 and S[st.T] >= time_cap:
        fail(TIME_CAP, S, N, log_i, log_f)


def operator_array(operator, vocabulary) -> np.ndarray:
    """What `watch` reads of an operator model: P(interrupt) per reason (`world.REASONS`'s
    order), then how many phrases its category for that reason has."""
    from trustcli.sim.world import REASONS

    # An operator that never interrupts for a reason (a person in a study) maps it to no
    # category: its count is never read (`watch` draws a phrase only after interrupting).
    counts = [
        len(phrases(operator, vocabulary, reason)) if reason in operator.feedback else 1
        for reason in REASONS
    ]
    return np.array([operator.p_interrupt(r) for r in REASONS] + counts, dtype=float)


def phrases(operator, vocabulary, reason: str) -> tuple[str, ...]:
    """The phrases the operator draws from when it interrupts for `reason`."""
    category = vocabulary.category(operator.feedback[reason])
    return category.synonyms or (category.phrase,)


def event_lines(log_i, log_f, count, operator, vocabulary, contact_kinds, said_names):
    """The log's lines, as `RunResult.logged` keeps them: (t [s], type, x, y [m], data)."""
    from trustcli.sim.world import REASONS

    lines = []
    for (kind, obj, a, b), (t, x, y, value) in zip(
        log_i[:count].tolist(), log_f[:count].tolist()
    ):
        name = EVENT_TYPES[kind]
        data: dict[str, Any]
        if kind in (E_START, E_GOAL):
            data = {}
        elif kind in (E_APPROACH, E_UNREACHABLE, E_MISSED):
            data = {"object": obj}
        elif kind == E_DETECTED:
            data = {"object": obj, "distance_m": round(value, 3)}
        elif kind == E_SCAN:
            data = {"object": obj, "scan_time_s": value}
        elif kind == E_CLASSIFIED:
            data = {"object": obj, "said": said_names[a], "gap_m": round(value, 3),
                    "correct": bool(b)}  # fmt: skip
        elif kind == E_INTERRUPTED:
            reason = REASONS[a]
            category = vocabulary.category(operator.feedback[reason]).name
            data = {"reason": reason, "category": category,
                    "phrase": phrases(operator, vocabulary, reason)[b]}  # fmt: skip
        elif kind == E_FAILED:
            data = {"why": FAILURES[a]}
        elif kind == E_TIME_LIMIT:
            data = {"limit_s": value}
        else:  # E_CONTACT
            data = {"with": contact_kinds[a]}
            if obj >= 0:
                data["object"] = obj
        lines.append((t, name, x, y, data))
    return lines
