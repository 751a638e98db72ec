"""Trust-guided sessions (paper §2–3) on the simulator, and learning a case base from them.

A session gives the robot one operator and a behavior, then repeats: run a command, update
Trust_B; at τ_U record E = ⟨B, t⟩ and adapt by case-based reasoning (explaining the change
with Algorithm 1 when given a feedback base); at τ_T stop, with B_final. A session that
finds a trustworthy behavior after at least one untrustworthy one yields the case
⟨E_past, B_final⟩. Every step is an event in the session log (JSON lines, `kind:
session-event`), from which `trust learn-feedback` learns the feedback base.

With explicit feedback (`use_feedback`, the paper's ref. [2]) the operator's feedback, when
given (probability `feedback_rate`), is looked up in a feedback base at once: the
relationship with the highest count for it says which way to move each component, and the
agent moves `step` values that way, before the trust estimate reaches a threshold.

Random streams: session s of a campaign seeded S runs command r with the generator of
SeedSequence(S, spawn_key=(s, 0, r)) and makes its own decisions (initial behavior,
retrieval ties, the fallback search, whether feedback is given, explanation ties) with
SeedSequence(S, spawn_key=(s, 1)). Each session is a function of S, s and the case base it
is given.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from trustcli.core.behavior import Behavior
from trustcli.core.cases import Case, CaseBase, EvaluatedPair, Retrieval
from trustcli.core.explanation import find_explanation
from trustcli.core.feedback import FeedbackBase
from trustcli.core.trust import TRUSTWORTHY, UNTRUSTWORTHY, Command, InverseTrust
from trustcli.errors import InputError
from trustcli.sim.engine import simulate_run
from trustcli.sim.world import Patrol

SCHEMA_VERSION = 1
TRUSTWORTHY_END, GAVE_UP = "trustworthy", "gave-up"


def session_generators(
    seed: int, session: int
) -> tuple[Callable[[int], np.random.Generator], np.random.Generator]:
    """(command r → its generator, the agent's generator) for session `session`."""

    def run(r: int) -> np.random.Generator:
        return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(session, 0, r)))

    agent = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(session, 1)))
    return run, agent


@dataclass
class SessionResult:
    """What one session did. `events` is its log; `case` what it adds to a case base."""

    session: int
    operator: str
    initial: Behavior
    outcome: str
    final: Behavior | None
    past: tuple[EvaluatedPair, ...]
    runs: int
    events: list[dict[str, Any]] = field(default_factory=list)
    #: Whether it gave up because one behavior reached `max_commands` undecided.
    capped: bool = False

    @property
    def case(self) -> Case | None:
        if self.final is None or not self.past:
            return None
        return Case(self.past, self.final, self.operator)


@dataclass(frozen=True)
class SessionSettings:
    """How the agent runs a session.

    Attributes:
        trust: the inverse trust estimate and its thresholds.
        max_behaviors: give up after evaluating this many behaviors without a trustworthy one.
        time_weight: the weight of the time term in the similarity of evaluated pairs.
        fallback: the search used when no case is usable.
        feedback_rate: the probability that the operator's feedback on an interruption is
            given to the agent (logged as given), else only logged as not given.
        explain_with: a feedback base to explain each adaptation with, or None.
        selector: the selectFeedback variant for those explanations.
        use_feedback: a feedback base to adapt to explicit feedback with, or None.
        step: how many values each component moves on explicit feedback.
        max_commands: give the session up when one behavior has run this many commands
            without reaching either threshold (thresholds it cannot reach would otherwise
            run it forever).
    """

    trust: InverseTrust = field(default_factory=InverseTrust)
    max_behaviors: int = 30
    time_weight: float = 1.0
    fallback: str = "random-unevaluated"
    feedback_rate: float = 1.0
    explain_with: FeedbackBase | None = None
    selector: str = "highest-count"
    use_feedback: FeedbackBase | None = None
    step: int = 2
    max_commands: int = 200


def _event(session: int, event: str, **data: Any) -> dict[str, Any]:
    return {
        "kind": "session-event",
        "schema_version": SCHEMA_VERSION,
        "session": session,
        "event": event,
        **data,
    }


def retrieval_data(retrieval: Retrieval, shown: int = 3) -> dict[str, Any]:
    """The retrieval record as logged (the best few cases with their similarities)."""

    def ranked(r):
        return {
            "case": r.index,
            "similarity": round(r.similarity, 6),
            "per_pair": [round(v, 6) for v in r.per_pair],
            "per_component": list(r.per_component),
            "usable": r.usable,
        }

    return {
        "considered": retrieval.considered,
        "fallback": retrieval.fallback,
        "used": None if retrieval.used is None else ranked(retrieval.used),
        "tied": retrieval.tied,
        "ranked": [ranked(r) for r in retrieval.ranked[:shown]],
        "proposed": retrieval.proposed.as_dict(),
    }


def explicit_step(behavior: Behavior, r: str, step: int) -> Behavior:
    """`behavior` moved `step` values up each component R says rose and down each it says
    fell, within each value set."""
    space = behavior.space
    moved = []
    for index, symbol, component in zip(behavior.indices, r, space.components):
        delta = step if symbol == "<" else -step if symbol == ">" else 0
        moved.append(min(max(index + delta, 0), len(component.values) - 1))
    return space.from_indices(moved)


def run_session(
    patrol: Patrol,
    operator: str,
    case_base: CaseBase,
    settings: SessionSettings,
    seed: int,
    session: int,
    *,
    initial: Behavior | None = None,
    on_run: Callable[[], None] | None = None,
) -> SessionResult:
    """One trust-guided session: from `initial` (random if None) until a trustworthy
    behavior is found or `settings.max_behaviors` have been evaluated."""
    model = patrol.operator(operator)
    run_rng, agent = session_generators(seed, session)
    space = patrol.scenario.space
    current = initial if initial is not None else space.random_behavior(agent)
    trust = settings.trust
    result = SessionResult(session, operator, current, GAVE_UP, None, (), 0)
    log = result.events
    log.append(
        _event(session, "session-start", operator=operator, seed=seed, initial=current.as_dict())
    )
    past: list[EvaluatedPair] = []
    evaluated: list[Behavior] = [current]
    commands: list[Command] = []
    time_under = 0.0

    def leave() -> EvaluatedPair:
        pair = EvaluatedPair(current, time_under, len(commands))
        past.append(pair)
        return pair

    while True:
        run = simulate_run(patrol, current, model, run_rng(result.runs), run=result.runs, seed=seed)
        result.runs += 1
        if on_run is not None:
            on_run()
        time_under += run.duration_s
        commands.append(
            Command(run.outcome, run.interruption.reason if run.interruption else run.failure)
        )
        estimate = trust.estimate(commands)
        verdict = trust.verdict(estimate)
        record = run.record()
        del record["kind"], record["schema_version"]
        given = None
        if run.interruption is not None:
            given = bool(agent.random() < settings.feedback_rate)
        log.append(
            _event(
                session,
                "run",
                behavior_number=len(evaluated),
                record=record,
                trust=estimate,
                verdict=verdict,
                feedback_given=given,
            )
        )

        if verdict == TRUSTWORTHY:
            result.outcome, result.final = TRUSTWORTHY_END, current
            log.append(
                _event(
                    session,
                    "trustworthy",
                    behavior=current.as_dict(),
                    trust=estimate,
                    commands=len(commands),
                )
            )
            break
        adapted_to = None
        if verdict == UNTRUSTWORTHY:
            pair = leave()
            retrieval = case_base.retrieve(
                past, evaluated, agent, time_weight=settings.time_weight, fallback=settings.fallback
            )
            adapted_to = retrieval.proposed
            entry = {
                "from": current.as_dict(),
                "to": adapted_to.as_dict(),
                "evaluated_pair": {
                    "behavior": current.as_dict(),
                    "time_s": round(pair.time_s, 3),
                    "commands": pair.commands,
                },
                "retrieval": retrieval_data(retrieval),
            }
            if settings.explain_with is not None:
                from trustcli.files.load import explanation_data

                explanation = find_explanation(
                    current, adapted_to, settings.explain_with, settings.selector, agent
                )
                entry["explanation"] = explanation_data(explanation, patrol.scenario)
            log.append(_event(session, "adapted", **entry))
        elif given and settings.use_feedback is not None:
            adapted_to = _explicit(current, run.interruption, settings, agent, evaluated)
            if adapted_to is not None:
                pair = leave()
                target, fr = adapted_to
                log.append(
                    _event(
                        session,
                        "explicit-adaptation",
                        feedback={
                            "category": run.interruption.category,
                            "phrase": run.interruption.phrase,
                        },
                        relationship=fr.relationship,
                        count=fr.count,
                        matched=fr.feedback,
                        step=settings.step,
                        **{"from": current.as_dict(), "to": target.as_dict()},
                        evaluated_pair={
                            "behavior": current.as_dict(),
                            "time_s": round(pair.time_s, 3),
                            "commands": pair.commands,
                        },
                    )
                )
                adapted_to = target
        if adapted_to is None and len(commands) >= settings.max_commands:
            result.capped = True
            break
        if adapted_to is not None:
            if len(evaluated) >= settings.max_behaviors:
                break
            current = adapted_to
            evaluated.append(current)
            commands, time_under = [], 0.0

    result.past = tuple(past)
    case = result.case
    log.append(
        _event(
            session,
            "session-end",
            outcome=result.outcome,
            runs=result.runs,
            behaviors=len(evaluated),
            final=None if result.final is None else result.final.as_dict(),
            past=[
                {
                    "behavior": e.behavior.as_dict(),
                    "time_s": round(e.time_s, 3),
                    "commands": e.commands,
                }
                for e in result.past
            ],
            case=case is not None,
            **({"capped_at_commands": settings.max_commands} if result.capped else {}),
        )
    )
    return result


def _explicit(current, interruption, settings, agent, evaluated):
    """(behavior, FR) for explicit feedback, or None when the base has nothing to say or the
    step would not change the behavior."""
    base = settings.use_feedback
    matches = [fr for fr in base if fr.feedback == interruption.phrase]
    if not matches:  # a phrase the base never heard: fall back to its type
        matches = [fr for fr in base if fr.category == interruption.category]
    if not matches:
        return None
    best = max(fr.count for fr in matches)
    tied = [fr for fr in matches if fr.count == best]
    fr = tied[0] if len(tied) == 1 else tied[int(agent.integers(len(tied)))]
    target = explicit_step(current, fr.relationship, settings.step)
    if target == current:
        return None
    return target, fr


#: How a learning session adapts: by the fallback search alone (the paper's "Patrol Random":
#: the cases of a search that knows no cases yet) or with the cases learned so far.
LEARNING = ("search", "case-base")


def learn_case_base(
    patrol: Patrol,
    operators: list[str],
    cases: int,
    settings: SessionSettings,
    seed: int,
    *,
    adapt_with: str = "search",
    start: CaseBase | None = None,
    max_sessions: int | None = None,
    on_run: Callable[[], None] | None = None,
    on_session: Callable[[SessionResult, CaseBase], None] | None = None,
) -> Iterator[tuple[SessionResult, CaseBase]]:
    """Sessions from random initial behaviors, alternating `operators`, until the base holds
    `cases` cases or `max_sessions` (default 50 × cases) have run. Yields each session with
    the base after it.

    With `adapt_with="search"` each session adapts by `settings.fallback` alone, as an agent
    without cases would; with "case-base" it retrieves from the cases learned so far (which
    soon makes every session end where the first one did: see docs/model.md).
    """
    if adapt_with not in LEARNING:
        raise InputError(f"unknown learning strategy '{adapt_with}' (known: {', '.join(LEARNING)})")
    empty = CaseBase(patrol.scenario.space, ())
    base = start if start is not None else empty
    limit = max_sessions if max_sessions is not None else 50 * cases
    session = 0
    # At most `limit` sessions: a campaign whose sessions cannot find cases (thresholds out
    # of reach, say) stops there with what it learned, and the caller says so.
    while len(base) < cases and session < limit:
        operator = operators[session % len(operators)]
        result = run_session(
            patrol,
            operator,
            base if adapt_with == "case-base" else empty,
            settings,
            seed,
            session,
            on_run=on_run,
        )
        if result.case is not None:
            base = base.add(result.case)
        if on_session is not None:
            on_session(result, base)
        yield result, base
        session += 1
