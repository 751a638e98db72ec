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

Each step after a run is the agent's (`trustcli.core.agent.TrustGuidedAgent.observe`), and
each event is built by `trustcli.files.events`: the study's sessions with people take the
same step and log the same events.

Random streams (`session_seed`, the one layout a campaign's sessions, a study's sessions
and an evaluation's trials share): session s of a campaign seeded S runs command r with the
generator of SeedSequence(S, spawn_key=(s, 0, r)) and makes its own decisions (initial
behavior, retrieval ties, the fallback search, whether feedback is given, explanation ties)
with SeedSequence(S, spawn_key=(s, 1)). Each session is a function of S, s and the case base
it is given.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from trustcli.core.agent import Observation, SessionSettings, TrustGuidedAgent
from trustcli.core.behavior import Behavior
from trustcli.core.cases import LEARNING, Case, CaseBase, EvaluatedPair
from trustcli.core.trust import WEIGHT_KEYS, InverseTrust
from trustcli.errors import InputError, check_count
from trustcli.files.events import (
    GAVE_UP,
    SCHEMA_VERSION,
    TRUSTWORTHY_END,
    event,
    session_end_data,
    step_events,
)
from trustcli.sim.draws import RunSeed
from trustcli.sim.engine import RunOutcome, simulate_run
from trustcli.sim.world import OperatorModel, Patrol

__all__ = [
    "GAVE_UP",
    "LEARNING",
    "SCHEMA_VERSION",
    "SESSIONS_PER_CASE",
    "TRUSTWORTHY_END",
    "SessionResult",
    "SessionSettings",
    "check_learning",
    "check_trust",
    "learn_case_base",
    "numpy_generator",
    "observation",
    "run_session",
    "session_generators",
    "session_seed",
]


#: The streams below a session's key (`session_seed`): its commands' runs (index: the
#: command), its agent's decisions, and a third: a study's practice runs (index: the practice
#: run) or, in an evaluation's trial, each variant's explanation (index: crc32 of its name);
#: a study's bot participant decides with a stream of its own.
RUNS, AGENT, PRACTICE, EXPLAINING, BOT = 0, 1, 2, 2, 7


def session_seed(seed: int, key: int | tuple[int, ...], stream: int, *index: int) -> RunSeed:
    """The seed of one stream of a session: SeedSequence(seed, spawn_key=(*key, stream,
    *index)) as numbers. `seed` is the campaign's, the study's or the evaluation's; `key` the
    session's place below it: n for a campaign's or a study's session n, (r, k) for trial k of
    an evaluation's repetition r. `stream` is one of RUNS, AGENT, PRACTICE, EXPLAINING, BOT.
    The one place a session's layout is written: a study's session runs its commands as a
    campaign's session of the same seed and number does because both draw from here."""
    return RunSeed(seed, ((key,) if isinstance(key, int) else key) + (stream, *index))


def session_generators(
    seed: int, session: int
) -> tuple[Callable[[int], RunSeed], np.random.Generator]:
    """(command r → the seed of its run, the agent's generator) for session `session`."""

    def run(r: int) -> RunSeed:
        return session_seed(seed, session, RUNS, r)

    return run, numpy_generator(session_seed(seed, session, AGENT))


def numpy_generator(seed: RunSeed) -> np.random.Generator:
    """`seed`'s generator seeded by numpy itself (its SeedSequence, which `spawn` needs):
    for a session's long-lived generators; a run's is made from the numbers alone."""
    return np.random.default_rng(np.random.SeedSequence(seed.entropy, spawn_key=seed.spawn_key))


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
        """C = ⟨E_past, B_final⟩ for a case base, or None when the session found no
        trustworthy behavior or adapted nothing (`Case.of_session`)."""
        return Case.of_session(self.past, self.final, self.operator)


def observation(run: RunOutcome) -> Observation:
    """What the agent is told of a simulated run: how it ended, its time, the feedback."""
    i = run.interruption
    return Observation(
        run.outcome,
        i.reason if i is not None else run.failure,
        run.duration_s,
        None if i is None else (i.category, i.phrase),
    )


def run_session(
    patrol: Patrol,
    operator: str | OperatorModel,
    case_base: CaseBase,
    settings: SessionSettings,
    seed: int,
    session: int,
    *,
    initial: Behavior | None = None,
    on_run: Callable[[], None] | None = None,
) -> SessionResult:
    """One trust-guided session: from `initial` (random if None) until a trustworthy
    behavior is found or `settings.max_behaviors` have been evaluated.

    `operator` is the operator's name (the scenario's, or `module:callable`) or an
    OperatorModel of your own; the log and the result name it by that name."""
    check_trust(settings)
    model = patrol.operator(operator)
    operator = operator if isinstance(operator, str) else model.name
    run_seed, rng = session_generators(seed, session)
    scenario = patrol.scenario
    current = initial if initial is not None else scenario.space.random_behavior(rng)
    agent = TrustGuidedAgent(case_base, settings, rng, current)
    result = SessionResult(session, operator, current, GAVE_UP, None, (), 0)
    log = result.events
    log.append(
        event(session, "session-start", operator=operator, seed=seed, initial=current.as_dict())
    )
    while True:
        run = simulate_run(
            patrol, agent.current, model, run_seed(result.runs), run=result.runs, seed=seed
        )
        result.runs += 1
        if on_run is not None:
            on_run()
        step = agent.observe(observation(run))
        record = run.record()
        del record["kind"], record["schema_version"]
        for name, data in step_events(step, record, scenario):
            log.append(event(session, name, **data))
        if step.verdict == "trustworthy":
            result.outcome, result.final = TRUSTWORTHY_END, step.behavior
        result.capped = step.capped
        if step.ends:
            break

    result.past = tuple(agent.past)
    end = session_end_data(
        result.outcome,
        result.runs,
        len(agent.evaluated),
        result.final,
        result.past,
    )
    if result.capped:
        end["capped_at_commands"] = settings.max_commands
    log.append(event(session, "session-end", **end))
    return result


#: How many sessions `learn_case_base` runs at most for each case asked for (by default).
SESSIONS_PER_CASE = 50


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

    The arguments are checked when it is called (`check_learning`), before the first
    session runs.
    """
    check_learning(cases, settings.max_behaviors, adapt_with)
    check_trust(settings)
    if not operators:
        raise InputError("name at least one operator", place="operators")
    for name in operators:
        patrol.operator(name)  # InputError for one the scenario lacks, before any session
    if max_sessions is not None:
        check_count("max_sessions", max_sessions, 1)
    return _learning(patrol, operators, cases, settings, seed, adapt_with, start, max_sessions,
                     on_run, on_session)  # fmt: skip


def check_trust(settings: SessionSettings) -> None:
    """Refuse per-reason weights of a reason the simulator's commands never have (InputError
    at ("reason_weights", key)): such a weight would be left unread, without a word. The
    estimate itself takes any reasons (a robot of your own has its own)."""
    if isinstance(settings.trust, InverseTrust):
        settings.trust.check_reasons(WEIGHT_KEYS)


def check_learning(cases: int, max_behaviors: int, adapt_with: str = "search") -> None:
    """Refuse a campaign that could never learn what it is asked to (InputError, its place the
    argument's name): fewer than one case, an unknown strategy, or sessions of at most one
    behavior (`SessionSettings.max_behaviors`), which never adapt and so never make a case
    (`SessionResult.case`)."""
    check_count("cases", cases, 1)
    if adapt_with not in LEARNING:
        raise InputError(
            f"unknown learning strategy '{adapt_with}' (known: {', '.join(LEARNING)})",
            place="adapt_with",
        )
    if isinstance(max_behaviors, bool) or not isinstance(max_behaviors, int) or max_behaviors < 2:
        raise InputError(
            f"must be at least 2 to learn cases, not {max_behaviors!r}: a session of"
            " one behavior never adapts, so it never makes a case",
            place="max_behaviors",
        )


def _learning(patrol, operators, cases, settings, seed, adapt_with, start, max_sessions, on_run,
              on_session) -> Iterator[tuple[SessionResult, CaseBase]]:  # fmt: skip
    """`learn_case_base`'s sessions, its arguments checked."""
    empty = CaseBase(patrol.scenario.space, ())
    base = start if start is not None else empty
    limit = max_sessions if max_sessions is not None else SESSIONS_PER_CASE * cases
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
