"""One participant's session, step by step: propose run → outcome → trust → adapt → explain.

The driver is the study: routes and bots only call its steps and show what `view` returns.
Each step loads the session's state from the store, checks the step is the one the session
is waiting for, does it, and saves the new state with what it logged in one transaction;
nothing lives only in memory but a cache of precomputed runs, which are functions of the
study seed. The agent's decisions draw from one generator whose state is saved with the
session, in the order `trust adapt --learn` draws them (trustcli.sim.session), so a bot
participant's session is that of `run_session` with the same operator and seed.

Phases: consent → instructions → practice (runs that do not count) → run ⇄ questionnaire /
adaptation → final → done; or declined.
"""

from __future__ import annotations

import functools
import math
import secrets
import threading
import time
from collections import OrderedDict
from typing import Any

import numpy as np

from trustcli.core.agent import Observation, SessionSettings, TrustGuidedAgent
from trustcli.core.behavior import Behavior
from trustcli.core.cases import EvaluatedPair
from trustcli.core.trust import TRUSTWORTHY, Command
from trustcli.errors import InputError
from trustcli.files.events import event, session_end_data, step_events
from trustcli.files.records import ordered
from trustcli.provenance import code_version
from trustcli.sim.session import session_generators
from trustcli.study.live import MAIN, PRACTICE, LiveRun, cut_record, precompute, watched_record
from trustcli.study.spec import Item, Study, silent
from trustcli.study.store import ANSWER, EVENT, STUDY, Store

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
#: How a session's main part ended (the session-end event's outcome).
TRUSTWORTHY_END, GAVE_UP, LENGTH = "trustworthy", "gave-up", "length"


class StepError(Exception):
    """A step the session is not waiting for, or one with bad content (HTTP 409 / 422)."""

    def __init__(self, message: str, status: int = 409):
        super().__init__(message)
        self.status = status


def _one_at_a_time(step):
    """Run a session's steps one at a time: a double click, or the stream saving where it is
    while a click is recorded, must not interleave one step's load and save with another's."""

    @functools.wraps(step)
    def locked(self, token, *args, **kwargs):
        with self._guard:
            lock = self._locks.setdefault(token, threading.Lock())
        with lock:
            return step(self, token, *args, **kwargs)

    return locked


class Driver:
    """The sessions of one study, kept in `store`."""

    def __init__(self, study: Study, store: Store, *, cache: int = 256):
        self.study, self.store = study, store
        self.version = code_version()
        self._runs: OrderedDict[tuple, LiveRun] = OrderedDict()
        self._cache = cache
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
        None when that participant already has a session."""
        if operator != "human":
            self.study.patrol.operator(operator)
        token = secrets.token_urlsafe(24)
        order = [c.name for c in self.study.conditions]

        def choose(counts: dict[str, int]) -> str:
            return min(order, key=lambda name: (counts.get(name, 0), order.index(name)))

        def state_of(number: int, condition: str) -> dict[str, Any]:
            return {
                "phase": CONSENT,
                "number": number,
                "participant": participant,
                "condition": condition,
                "by": by,
                "operator": operator,
            }

        created = self.store.create(token, participant, choose, state_of)
        return None if created is None else token

    def state(self, token: str) -> dict[str, Any]:
        state = self.store.load(token)
        if state is None:
            raise StepError("no such session", 404)
        return state

    def _expect(self, state: dict, *phases: str) -> None:
        if state["phase"] not in phases:
            raise StepError(f"the session is at '{state['phase']}', not {' or '.join(phases)}")

    # ---- consent and instructions ----------------------------------------------------------
    @_one_at_a_time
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
            token, state, [(STUDY, {"event": "consent", "agree": True, "wall": time.time()})]
        )

    @_one_at_a_time
    def begin(self, token: str) -> None:
        """The participant has read the instructions: the practice, or the session, starts."""
        state = self.state(token)
        self._expect(state, INSTRUCTIONS)
        logged: list = []
        if self.study.spec.practice.runs > 0:
            state.update(phase=PRACTICE_RUN, practice=0, watched_s=0.0)
        else:
            self._start_main(state, logged)
        self.store.save(token, state, logged)

    def _start_main(self, state: dict, logged: list) -> None:
        _, agent = session_generators(self.study.spec.seed, state["number"])
        space = self.study.patrol.scenario.space
        initial = space.random_behavior(agent)
        state.update(
            phase=RUN,
            behavior=initial.as_dict(),
            evaluated=[initial.as_dict()],
            past=[],
            commands=[],
            time_under=0.0,
            runs=0,
            watched_s=0.0,
            main_started=time.time(),
            agent=agent.bit_generator.state,
            queue=[],
            pending=None,
            trust=0.0,
            end=None,
            final=None,
        )
        logged.append(
            (
                EVENT,
                self._event(
                    state,
                    "session-start",
                    operator=state["operator"],
                    seed=self.study.spec.seed,
                    initial=initial.as_dict(),
                    by=state["by"],
                    participant=state["participant"],
                    condition=state["condition"],
                    study=self.study.name,
                    code=self.version,
                    inputs=self.study.hashes,
                ),
            )
        )

    def _event(self, state: dict, name: str, **data: Any) -> dict[str, Any]:
        return event(state["number"], name, **data)

    # ---- runs ------------------------------------------------------------------------------
    def run_id(self, state: dict) -> str | None:
        if state["phase"] == PRACTICE_RUN:
            return f"p{state['practice']}"
        if state["phase"] == RUN:
            return f"m{state['runs']}"
        return None

    def _behavior(self, values: dict) -> Behavior:
        return self.study.patrol.scenario.space.behavior(values)

    def live(self, token: str, state: dict | None = None) -> LiveRun:
        """The current run, precomputed with the session's silent operator (cached)."""
        state = state or self.state(token)
        self._expect(state, PRACTICE_RUN, RUN)
        behavior = self.run_behavior(state)
        stream, index = (
            (PRACTICE, state["practice"])
            if state["phase"] == PRACTICE_RUN
            else (MAIN, state["runs"])
        )
        key = (state["number"], stream, index, behavior.indices, state["operator"])
        if key in self._runs:
            self._runs.move_to_end(key)
            return self._runs[key]
        patrol = self.study.patrol
        operator = (
            self.study.human()
            if state["operator"] == "human"
            else silent(patrol.operator(state["operator"]))
        )
        live = precompute(
            patrol, behavior, operator, self.study.spec.seed, state["number"], stream, index
        )
        self._runs[key] = live
        while len(self._runs) > self._cache:
            self._runs.popitem(last=False)
        return live

    def run_behavior(self, state: dict) -> Behavior:
        """The behavior of the current run; a practice run's is the study's or, by default,
        the session's initial behavior."""
        if state["phase"] == RUN:
            return self._behavior(state["behavior"])
        if self.study.practice_behavior is not None:
            return self.study.practice_behavior
        _, agent = session_generators(self.study.spec.seed, state["number"])
        return self.study.patrol.scenario.space.random_behavior(agent)

    @_one_at_a_time
    def watching(self, token: str, run: str, t_s: float) -> None:
        """Where the stream of run `run` has got to, so a reload resumes there."""
        state = self.state(token)
        if self.run_id(state) != run:
            return
        state["watched_s"] = float(t_s)
        self.store.save(token, state)

    @_one_at_a_time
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
        self._same_run(state, run)
        vocabulary = self.study.patrol.scenario.vocabulary
        try:
            kind = vocabulary.category(category)
        except InputError as error:
            raise StepError(error.problem, 422) from None
        phrase = phrase or button_phrase(kind)
        if phrase not in kind.phrases:
            raise StepError(f"'{phrase}' is not a phrase of feedback type '{category}'", 422)
        live = self.live(token, state)
        try:
            record = cut_record(
                live, t_s, events_seen, category, phrase, operator=state["operator"], text=text
            )
        except InputError as error:
            raise StepError(error.problem, 422) from None
        return self._outcome(token, state, ordered(record, by=state["by"]), t_s)

    @_one_at_a_time
    def watched(self, token: str, run: str) -> dict[str, Any]:
        """Run `run` played to its end and the review window passed without an interruption."""
        state = self.state(token)
        self._expect(state, PRACTICE_RUN, RUN)
        self._same_run(state, run)
        live = self.live(token, state)
        record = ordered(watched_record(live, operator=state["operator"]), by=state["by"])
        return self._outcome(token, state, record, live.duration_s)

    def _same_run(self, state: dict, run: str) -> None:
        if self.run_id(state) != run:
            raise StepError(f"run '{run}' is over; the session is at '{self.run_id(state)}'")

    def _outcome(self, token: str, state: dict, record: dict, duration_s: float) -> dict:
        logged: list = []
        if state["phase"] == PRACTICE_RUN:
            logged.append((STUDY, {"event": "practice", "record": record}))
            state["practice"] += 1
            state["watched_s"] = 0.0
            if state["practice"] >= self.study.spec.practice.runs:
                self._start_main(state, logged)
            self.store.save(token, state, logged)
            return record
        self._step(state, record, duration_s, logged)
        self.store.save(token, state, logged)
        return record

    def _step(self, state: dict, record: dict, duration_s: float, logged: list) -> None:
        """After a main run: the agent's trust-guided step (`TrustGuidedAgent.observe`, as
        in `run_session`), restored from the session's state and saved back into it."""
        study = self.study
        condition = study.condition(state["condition"])
        rng = np.random.default_rng()
        rng.bit_generator.state = state["agent"]
        settings = SessionSettings(
            trust=study.trust,
            max_behaviors=study.spec.length.max_behaviors,
            # A person's feedback always reaches the log (the rate `trust adapt --learn`
            # draws against, here 1).
            feedback_rate=1.0,
            explain_with=condition.feedback_base,
            selector=condition.selector,
            max_commands=None,
        )
        agent = TrustGuidedAgent(
            condition.case_base,
            settings,
            rng,
            self._behavior(state["behavior"]),
            past=[EvaluatedPair(self._behavior(b), t, c) for b, t, c in state["past"]],
            evaluated=[self._behavior(b) for b in state["evaluated"]],
            commands=[Command(o, r) for o, r in state["commands"]],
            time_under=state["time_under"],
        )
        interruption = record.get("interruption")
        step = agent.observe(
            Observation(
                record["outcome"],
                interruption["reason"] if interruption else record.get("failure"),
                duration_s,
                None
                if interruption is None
                else (interruption["feedback"]["category"], interruption["feedback"]["phrase"]),
            )
        )
        state["runs"] += 1
        state["watched_s"] = 0.0
        state["trust"] = step.estimate
        body = {k: v for k, v in record.items() if k not in ("kind", "schema_version")}
        queue: list[str] = []
        if study.questionnaires["per_run"]:
            queue.append("per_run")
        for name, data in step_events(step, body, study.patrol.scenario):
            if name == "adapted":
                data["shown"] = condition.explanations
            logged.append((EVENT, self._event(state, name, **data)))
        if step.verdict == TRUSTWORTHY:
            if study.spec.length.end_when_trustworthy:
                state["end"] = TRUSTWORTHY_END
                state["final"] = step.behavior.as_dict()
            else:
                agent.restart()
        elif step.adaptation is not None:
            explanation = step.adaptation.explanation
            if step.gave_up:
                state["end"] = GAVE_UP
            state["pending"] = {
                "from": step.behavior.as_dict(),
                "to": step.adaptation.to.as_dict(),
                "sentence": explanation.sentence if condition.explanations else None,
                "expected": explanation.expected_category,
                "run": state["runs"] - 1,
            }
            queue.append(ADAPTATION)
        state.update(
            behavior=agent.current.as_dict(),
            evaluated=[b.as_dict() for b in agent.evaluated],
            past=[[e.behavior.as_dict(), e.time_s, e.commands] for e in agent.past],
            commands=[[c.outcome, c.reason] for c in agent.commands],
            time_under=agent.time_under,
            agent=rng.bit_generator.state,
        )
        if state["end"] is None:
            length = study.spec.length
            minutes = (time.time() - state["main_started"]) / 60
            if state["runs"] >= length.commands or minutes >= length.minutes:
                state["end"] = LENGTH
        if state["end"] is not None:
            logged.append((EVENT, self._end_event(state)))
        state["queue"] = queue
        self._advance(state)

    def _end_event(self, state: dict) -> dict[str, Any]:
        past = [{"behavior": b, "time_s": round(t, 3), "commands": c} for b, t, c in state["past"]]
        end = session_end_data(
            state["end"], state["runs"], len(state["evaluated"]), state.get("final"), past
        )
        return self._event(state, "session-end", **end)

    def _advance(self, state: dict) -> None:
        """To the next page: the queued forms, then the next run or the final questionnaire."""
        if state["queue"]:
            head = state["queue"][0]
            state["phase"] = ADAPTATION if head == ADAPTATION else QUESTIONNAIRE
            state["form"] = head
            return
        state["form"] = None
        if state["end"] is None:
            state["phase"] = RUN
        elif self.study.questionnaires["final"]:
            state["phase"], state["form"] = FINAL, "final"
        else:
            state["phase"] = DONE

    # ---- answers ---------------------------------------------------------------------------
    def items(self, state: dict) -> tuple[Item, ...]:
        form = state.get("form")
        if state["phase"] == ADAPTATION:
            return self.study.questionnaires["per_adaptation"]
        return self.study.questionnaires[form] if form else ()

    @_one_at_a_time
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
        record: dict[str, Any] = {"form": form, "answers": checked, "wall": time.time()}
        if state["phase"] == QUESTIONNAIRE:
            record["run"] = state["runs"] - 1
        if state["phase"] == ADAPTATION:
            pending = state["pending"]
            record.update(
                run=pending["run"],
                expected=pending["expected"],
                shown=pending["sentence"] is not None,
            )
            if pending["sentence"] is not None:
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
            self._advance(state)
        self.store.save(token, state, [(ANSWER, record)])

    # ---- what the page shows ---------------------------------------------------------------
    def view(self, token: str) -> dict[str, Any]:
        """What the participant's page shows now: never the condition or the agent's state."""
        state = self.state(token)
        spec, phase = self.study.spec, state["phase"]
        page: dict[str, Any] = {"phase": phase, "title": spec.title or spec.name}
        if phase == CONSENT:
            page["text"] = spec.texts.consent
        elif phase == INSTRUCTIONS:
            page["text"] = spec.texts.instructions
            page["buttons"] = feedback_buttons(self.study)
        elif phase in (PRACTICE_RUN, RUN):
            practice = phase == PRACTICE_RUN
            page.update(
                run=self.run_id(state),
                practice=practice,
                number=(state["practice"] if practice else state["runs"]) + 1,
                of=spec.practice.runs if practice else spec.length.commands,
                resume_s=state.get("watched_s", 0.0),
                playback=spec.playback.model_dump(),
                buttons=feedback_buttons(self.study),
            )
            if state["by"] == "bot":
                page["bot"] = {
                    "behavior": self.run_behavior(state).as_dict(),
                    "number": state["number"],
                }
        elif phase in (QUESTIONNAIRE, FINAL):
            page.update(form=state["form"], items=[i.as_dict() for i in self.items(state)])
        elif phase == ADAPTATION:
            pending = state["pending"]
            page.update(
                form=ADAPTATION,
                sentence=pending["sentence"],
                items=[i.as_dict() for i in self.items(state)],
                categories=[
                    {"name": c.name, "label": button_phrase(c)}
                    for c in self.study.patrol.scenario.vocabulary.categories
                ],
            )
        elif phase == DONE:
            page.update(text=spec.texts.thanks, code=spec.completion_code)
        return page


def button_phrase(category) -> str:
    """What a feedback button says: the first thing the scenario's operators say for it."""
    return category.synonyms[0] if category.synonyms else category.phrase


def feedback_buttons(study: Study) -> list[dict[str, str]]:
    return [
        {"category": c.name, "phrase": button_phrase(c)}
        for c in study.patrol.scenario.vocabulary.categories
    ]


def check_answers(items: tuple[Item, ...], answers: dict[str, Any]) -> dict[str, Any]:
    """The answers to `items`, each checked against its item; StepError (422) otherwise."""
    known = {i.id: i for i in items}
    unknown = sorted(set(answers) - set(known))
    if unknown:
        raise StepError(f"unknown item '{unknown[0]}'", 422)
    checked: dict[str, Any] = {}
    for item in items:
        value = answers.get(item.id)
        if value is None or value == "":
            if item.required:
                raise StepError(f"item '{item.id}' needs an answer", 422)
            checked[item.id] = None
            continue
        if item.type in ("scale", "percent"):
            low, high = (item.min, item.max) if item.type == "scale" else (0, 100)
            if (
                isinstance(value, bool)
                or not isinstance(value, int | float)
                or not (math.isfinite(value) and value == int(value) and low <= value <= high)
            ):
                raise StepError(f"item '{item.id}' takes a whole number {low} … {high}", 422)
            checked[item.id] = int(value)
        elif item.type == "choice":
            if value not in item.options:
                raise StepError(f"item '{item.id}' takes one of its options", 422)
            checked[item.id] = value
        else:
            if not isinstance(value, str) or len(value) > item.max_length:
                raise StepError(
                    f"item '{item.id}' takes text up to {item.max_length} characters", 422
                )
            checked[item.id] = value
    return checked
