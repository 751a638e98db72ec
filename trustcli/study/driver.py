"""One participant's session, step by step: propose run → outcome → trust → adapt → explain.

The driver is the study: routes and bots only call its steps and show what `view` returns.
Each step loads the session's state from the store, checks the step is the one the session
is waiting for, does it, and saves the new state with what it logged in one transaction;
nothing lives only in memory but a cache of precomputed runs, which are functions of the
study seed. The agent's decisions draw from one generator whose state is saved with the
session, in the order `trust adapt --learn` draws them (trustcli.sim.session), so a bot
participant's session is that of `run_session` with the same operator and seed.

This module holds `Driver` and its steps (join, consent, begin, interrupt, watched, watching,
time up, answer); the rest lives beside it: the phases and StepError in
trustcli.study.phases; two parts the driver holds, the runs and their streams
(trustcli.study.stream, `driver.streams`, which owns the run cache and the stream marks) and
what the session's agent does (trustcli.study.step, `driver.steps`); and what the page shows
(trustcli.study.pages, `Pages`, the driver's one base: a page shown past the time limit is
itself a step, `time_up`).
"""

from __future__ import annotations

import secrets
import threading
import time
from typing import Any

from trustcli.errors import InputError
from trustcli.files.events import LENGTH
from trustcli.files.records import ordered
from trustcli.provenance import code_version
from trustcli.study.live import LiveRun, cut_record, watched_record
from trustcli.study.pages import Pages, button_phrase, check_answers
from trustcli.study.phases import (
    ADAPTATION,
    CONSENT,
    DECLINED,
    DONE,
    FINAL,
    INSTRUCTIONS,
    PRACTICE_RUN,
    QUESTIONNAIRE,
    RUN,
    StepError,
    one_at_a_time,
)
from trustcli.study.spec import Study
from trustcli.study.step import Steps
from trustcli.study.store import ANSWER, EVENT, STUDY, Store
from trustcli.study.stream import Streams


def session_state(phase: str, number: int, participant: str, condition: str, by: str,
                  operator: str) -> dict[str, Any]:  # fmt: skip
    """A new session's state: the page it is on, its number, who takes it (the participant,
    a person or a bot, with which operator model) and its condition."""
    return {
        "phase": phase,
        "number": number,
        "participant": participant,
        "condition": condition,
        "by": by,
        "operator": operator,
    }


class Driver(Pages):
    """The sessions of one study, kept in `store`. Its parts: `streams`, the sessions' runs and
    streams (`trustcli.study.stream.Streams`), and `steps`, what a session's agent does
    (`trustcli.study.step.Steps`)."""

    def __init__(self, study: Study, store: Store, *, cache: int = 256, clock=time.time):
        """`clock()` is the server's wall clock [s]: the review window and `length.minutes`
        are kept by it (a test passes one it moves by hand)."""
        self.study, self.store, self.clock = study, store, clock
        self.version = code_version()
        self.streams = Streams(study, clock, cache)
        self.steps = Steps(study, clock, self.version)
        # A lock per session (`one_at_a_time`), made under the guard.
        self._guard = threading.Lock()
        self._locks: dict[str, threading.Lock] = {}
        found = store.bind(study.name, study.hashes[str(study.path)])
        if found is not None:
            raise InputError(
                f"the data folder {store.folder} holds sessions of another version of study"
                f" '{study.name}' (sha256 {found[:12]}…): use a new --data folder",
                source=str(study.path),
            )

    # ---- arriving --------------------------------------------------------------------------
    def join(self, participant: str, *, by: str = "human", operator: str = "human") -> str | None:
        """A new session for `participant` (condition balanced on the server); its token, or
        None when that participant already has a session. Raises store.Full when the study
        has `limits.sessions` sessions (declined ones not counted; a bot's, made by the
        researcher, is never refused)."""
        if operator != "human":
            self.study.patrol.operator(operator)
        token = secrets.token_urlsafe(24)
        order = [c.name for c in self.study.conditions]

        def choose(counts: dict[str, int]) -> str:
            return min(order, key=lambda name: (counts.get(name, 0), order.index(name)))

        def state_of(number: int, condition: str) -> dict[str, Any]:
            return session_state(CONSENT, number, participant, condition, by, operator)

        cap = self.study.spec.limits.sessions if by == "human" else None
        created = self.store.create(token, participant, choose, state_of, cap)
        return None if created is None else token

    def state(self, token: str) -> dict[str, Any]:
        state = self.store.load(token)
        if state is None:
            raise StepError("no such session", 404)
        return state

    def _expect(self, state: dict, *phases: str) -> None:
        if state["phase"] not in phases:
            raise StepError(f"the session is at '{state['phase']}', not {' or '.join(phases)}")

    def live(self, token: str, state: dict | None = None) -> LiveRun:
        """The session's current run, precomputed (`Streams.live`); StepError between runs."""
        state = state or self.state(token)
        self._expect(state, PRACTICE_RUN, RUN)
        return self.streams.live(state)

    # ---- consent and instructions ----------------------------------------------------------
    @one_at_a_time
    def consent(self, token: str, agree: bool) -> None:
        state = self.state(token)
        self._expect(state, CONSENT)
        if not agree:
            # Nothing is kept but the refusal: the row says declined, no answers, no log.
            kept = {k: state[k] for k in ("number", "participant", "condition", "by", "operator")}
            self.store.forget(token)
            self.store.save(token, {**kept, "phase": DECLINED})
            return
        state["phase"] = INSTRUCTIONS
        self.store.save(
            token, state, [(STUDY, {"event": "consent", "agree": True, "wall": self.clock()})]
        )

    @one_at_a_time
    def begin(self, token: str) -> None:
        """The participant has read the instructions: the practice, or the session, starts."""
        state = self.state(token)
        self._expect(state, INSTRUCTIONS)
        logged: list = []
        if self.study.spec.practice.runs > 0:
            state.update(phase=PRACTICE_RUN, practice=0, watched_s=0.0)
        else:
            self.steps.start_main(state, logged)
        self.store.save(token, state, logged)

    @one_at_a_time
    def watching(self, token: str, run: str, t_s: float, end: bool = False) -> None:
        """Where the stream of run `run` has got to, so a reload resumes there."""
        state = self.state(token)
        if self.streams.run_id(state) != run:
            return
        state["watched_s"] = max(float(t_s), state.get("watched_s", 0.0))
        if end and state.get("ended_at") is None:
            state["ended_at"] = self.streams.streamed(token, state)[1] or self.clock()
        self.store.save(token, state)

    @one_at_a_time
    def time_up(self, token: str, run: str) -> bool:
        """End the session at `length.minutes`, within run `run`: the run is cut unrecorded
        (a cut the participant did not make says nothing about trust) and the final
        questionnaire follows. Whether it ended the session."""
        state = self.state(token)
        deadline = self.streams.deadline(state)
        if self.streams.run_id(state) != run or deadline is None or self.clock() < deadline:
            return False
        state["end"] = LENGTH
        streamed = self.streams.streamed(token, state)[0]
        logged = [
            (STUDY, {"event": "time-up", "run": state["runs"], "watched_s": streamed}),
            (EVENT, self.steps.end_event(state)),
        ]
        state["queue"] = []
        self.steps.advance(state)
        self.store.save(token, state, logged)
        return True

    @one_at_a_time
    def interrupt(
        self,
        token: str,
        run: str,
        t_s: float,
        category: str,
        phrase: str | None = None,
        *,
        events_seen: int | None = None,
        text: str | None = None,
    ) -> dict[str, Any]:
        """The participant interrupted run `run` at the frame of simulated time t_s with
        feedback of `category` (one of the buttons' phrases, default the first)."""
        state = self.state(token)
        self._expect(state, PRACTICE_RUN, RUN)
        self.streams.same_run(state, run)
        vocabulary = self.study.patrol.scenario.vocabulary
        try:
            kind = vocabulary.category(category)
        except InputError as error:
            raise StepError(error.problem, 422) from None
        phrase = phrase or button_phrase(kind)
        if phrase not in kind.phrases:
            raise StepError(f"'{phrase}' is not a phrase of feedback type '{category}'", 422)
        live = self.live(token, state)
        if state["by"] != "bot":
            t_s = self.streams.shown(token, state, live, t_s)
        try:
            record = cut_record(
                live, t_s, events_seen, category, phrase, operator=state["operator"], text=text
            )
        except InputError as error:
            raise StepError(error.problem, 422) from None
        return self._outcome(token, state, ordered(record, by=state["by"]), t_s)

    @one_at_a_time
    def watched(self, token: str, run: str) -> dict[str, Any]:
        """Run `run` played to its end and the review window passed without an interruption."""
        state = self.state(token)
        self._expect(state, PRACTICE_RUN, RUN)
        self.streams.same_run(state, run)
        live = self.live(token, state)
        if state["by"] != "bot":
            self.streams.watched_to_end(token, state, live)
        record = ordered(watched_record(live, operator=state["operator"]), by=state["by"])
        return self._outcome(token, state, record, live.duration_s)

    # ---- answers ---------------------------------------------------------------------------
    @one_at_a_time
    def answer(
        self,
        token: str,
        form: str,
        answers: dict[str, Any],
        agree: bool | None = None,
        would_say: str | None = None,
    ) -> None:
        """The answers to the page the session is at (`form`: per_run, adaptation, final)."""
        state = self.state(token)
        self._expect(state, QUESTIONNAIRE, ADAPTATION, FINAL)
        if state.get("form") != form:
            raise StepError(f"the session is at form '{state.get('form')}', not '{form}'")
        checked = check_answers(self.items(state), answers)
        record: dict[str, Any] = {"form": form, "answers": checked, "wall": self.clock()}
        if state["phase"] == QUESTIONNAIRE:
            record["run"] = state["runs"] - 1
        if state["phase"] == ADAPTATION:
            pending = state["pending"]
            record.update(
                run=pending["run"],
                expected=pending["expected"],
                shown=pending["sentence"] is not None,
            )
            if pending["sentence"] is not None and not pending.get("explicit"):
                categories = self.study.patrol.scenario.vocabulary.names
                if agree is None:
                    raise StepError("say whether this is what you would have told it", 422)
                if would_say is not None and would_say not in categories:
                    raise StepError(f"unknown feedback type '{would_say}'", 422)
                record.update(agree=agree, would_say=would_say)
            state["pending"] = None
        state["queue"] = state["queue"][1:] if state["phase"] != FINAL else []
        if state["phase"] == FINAL:
            state["phase"], state["form"] = DONE, None
        else:
            self.steps.advance(state)
        self.store.save(token, state, [(ANSWER, record)])

    def _outcome(self, token: str, state: dict, record: dict, duration_s: float) -> dict:
        """A run's outcome recorded: a practice run counted (the main part starts after the
        last), or the agent's step after a main run; the state saved with what was logged."""
        logged: list = []
        if state["phase"] == PRACTICE_RUN:
            logged.append((STUDY, {"event": "practice", "record": record}))
            state["practice"] += 1
            state["watched_s"], state["ended_at"] = 0.0, None
            if state["practice"] >= self.study.spec.practice.runs:
                self.steps.start_main(state, logged)
        else:
            self.steps.agent_step(state, record, duration_s, logged)
        self.store.save(token, state, logged)
        return record
