"""The one trust-guided step (`TrustGuidedAgent.observe`), without a simulator."""

from __future__ import annotations

import numpy as np
import pytest

from tests.conftest import ROOT
from trustcli.core.agent import (
    Adaptation,
    ExplicitAdaptation,
    Observation,
    SessionSettings,
    TrustGuidedAgent,
)
from trustcli.core.trust import Command, InverseTrust
from trustcli.errors import InputError
from trustcli.files.events import step_events
from trustcli.files.load import load_case_base, load_feedback_base

DONE = Observation("completed", None, 30.0)
HALT = Observation("interrupted", "too-slow", 12.5, ("speed", "speed up"))
START = "speed=1.0,padding=0.5,scan_time=2.0,scan_distance=1.0"


def agent(patrol, settings: SessionSettings, seed: int = 1) -> TrustGuidedAgent:
    base = load_case_base(ROOT / "casebases" / "patrol-random.yaml", patrol)
    current = patrol.space.parse_inline(START)
    return TrustGuidedAgent(base, settings, np.random.default_rng(seed), current)


def test_tau_u_leaves_e_past_retrieves_and_explains(patrol, expert):
    a = agent(patrol, SessionSettings(explain_with=expert))
    start = a.current
    steps = [a.observe(HALT) for _ in range(5)]
    assert [s.verdict for s in steps] == ["undecided"] * 4 + ["untrustworthy"]
    assert [s.estimate for s in steps] == [-1.0, -2.0, -3.0, -4.0, -5.0]
    last = steps[-1]
    assert isinstance(last.adaptation, Adaptation) and not last.ends
    # E = ⟨B, t⟩: the behavior left, the time its five commands took, and how many.
    pair = last.adaptation.pair
    assert (pair.behavior, pair.time_s, pair.commands) == (start, 62.5, 5)
    assert a.past == [pair] and a.evaluated == [start, last.adaptation.to]
    assert a.current == last.adaptation.to != start
    assert a.commands == [] and a.time_under == 0.0
    assert last.adaptation.explanation.sentence.startswith("I adapted")
    names = [name for name, _ in step_events(last, {}, patrol)]
    assert names == ["run", "adapted"]


def test_tau_t_ends_the_session_on_b(patrol):
    a = agent(patrol, SessionSettings())
    steps = [a.observe(DONE) for _ in range(5)]
    assert steps[-1].verdict == "trustworthy" and steps[-1].ends
    assert all(s.adaptation is None for s in steps) and a.past == []
    assert [name for name, _ in step_events(steps[-1], {}, patrol)] == ["run", "trustworthy"]


def test_the_agent_gives_up_after_max_behaviors_and_stays_with_b(patrol):
    a = agent(patrol, SessionSettings(max_behaviors=1))
    start = a.current
    step = [a.observe(HALT) for _ in range(5)][-1]
    assert step.adaptation is not None and step.gave_up and step.ends
    assert a.current == start and a.evaluated == [start]


def test_a_behavior_that_never_decides_is_capped(patrol):
    a = agent(patrol, SessionSettings(max_commands=6))
    steps = [a.observe(o) for o in (DONE, HALT) * 3]
    assert [s.capped for s in steps] == [False] * 5 + [True]
    assert steps[-1].verdict == "undecided" and steps[-1].ends


def test_feedback_rate_none_draws_nothing_and_gives_nothing(patrol):
    a = agent(patrol, SessionSettings(feedback_rate=None))
    before = a.rng.bit_generator.state
    step = a.observe(HALT)
    assert step.feedback_given is None and a.rng.bit_generator.state == before
    b = agent(patrol, SessionSettings(feedback_rate=1.0))
    assert b.observe(HALT).feedback_given is True
    assert b.rng.bit_generator.state != before


def test_explicit_feedback_moves_b_at_once(patrol):
    learned = load_feedback_base(ROOT / "casebases" / "learned-feedback.yaml", patrol)
    a = agent(patrol, SessionSettings(use_feedback=learned, step=2))
    start = a.current
    step = a.observe(HALT)
    assert step.verdict == "undecided" and isinstance(step.adaptation, ExplicitAdaptation)
    assert step.adaptation.fr.category == "speed" and a.current != start
    assert a.past[0].behavior == start and a.past[0].commands == 1
    names = [name for name, _ in step_events(step, {}, patrol)]
    assert names == ["run", "explicit-adaptation"]


def test_the_weights_are_the_estimates(patrol):
    trust = InverseTrust(weights="per-reason", reason_weights={"too-slow": 2.0})
    a = agent(patrol, SessionSettings(trust=trust))
    assert a.observe(HALT).estimate == -2.0 and a.observe(DONE).estimate == -1.0


@pytest.mark.parametrize(
    ("make", "says"),
    [
        (lambda: Observation("interupted", "late", 3.0), "outcome is one of completed"),
        (lambda: Observation("completed", None, -1.0), "duration_s must be a time ≥ 0"),
        (lambda: Observation("completed", None, float("nan")), "duration_s must be"),
        (lambda: Observation("interrupted", "late", 3.0, ("speed",)), "(category, phrase)"),
        (lambda: Observation("interrupted", "late", 3.0, ["speed", "go"]), "(category, phrase)"),
        (lambda: Command("complete"), "a command's outcome is one of"),
        (lambda: SessionSettings(selector="nope"), "unknown selector 'nope'"),
        (lambda: SessionSettings(fallback="nope"), "unknown search 'nope'"),
        (lambda: SessionSettings(feedback_rate=1.5), "feedback_rate: must be a probability"),
        (lambda: SessionSettings(feedback_rate=float("nan")), "feedback_rate: must be"),
        (lambda: SessionSettings(max_behaviors=0), "max_behaviors: must be a whole number ≥ 1"),
        (lambda: SessionSettings(step=1.5), "step: must be a whole number ≥ 1"),
        (lambda: SessionSettings(max_commands=0), "max_commands: must be a whole number ≥ 1"),
        (lambda: SessionSettings(ranked=-1), "ranked: must be a whole number ≥ 0"),
        (lambda: SessionSettings(time_weight=-0.5), "time_weight: must be a number ≥ 0"),
    ],
)
def test_what_the_agent_is_given_is_checked_when_it_is_made(make, says):
    """An outcome that is none of the three would count as a failure without a word, and a
    bad setting would surface only at the first adaptation, many commands in."""
    with pytest.raises(InputError) as raised:
        make()
    assert says in str(raised.value)


@pytest.mark.parametrize("feedback", [("hurry up", "speed"), ("fast", "hurry up")])
def test_feedback_of_a_category_the_base_does_not_know_is_refused(patrol, expert, feedback):
    """Swapped or misspelt feedback would otherwise be logged as given and quietly never
    match (with `use_feedback`, no adaptation at all)."""
    for settings in (SessionSettings(explain_with=expert), SessionSettings(use_feedback=expert)):
        a = agent(patrol, settings)
        with pytest.raises(InputError, match="unknown feedback category"):
            a.observe(Observation("interrupted", "late", 3.0, feedback))
        assert a.commands == []  # refused before anything was counted


def test_a_phrase_the_base_never_heard_is_allowed_for_a_known_category(patrol, expert):
    a = agent(patrol, SessionSettings(use_feedback=expert))
    step = a.observe(Observation("interrupted", "late", 3.0, ("speed", "get a move on")))
    assert step.feedback_given is True


def test_adapting_from_no_evaluated_pair_says_so(patrol):
    from trustcli.core.agent import adapt

    base = load_case_base(ROOT / "casebases" / "patrol-random.yaml", patrol)
    with pytest.raises(InputError, match="E_past is empty"):
        adapt(base, [], [], np.random.default_rng(0), SessionSettings())


def test_an_agent_saved_and_restored_goes_on_as_it_would_have(patrol, expert):
    """`saved` is plain data (through JSON and back) from which `restored` makes the agent
    again: its next steps (verdicts, adaptations with their retrieval's random ties and the
    fallback search's draws) are those of the agent that went on."""
    import json

    settings = SessionSettings(explain_with=expert)
    ends = [HALT, HALT, DONE, HALT, HALT, HALT, HALT, HALT, HALT, DONE, HALT, HALT]
    going_on, saved_once = agent(patrol, settings), agent(patrol, settings)
    for observation in ends[:7]:  # past an adaptation: E_past and the tried behaviors grow
        going_on.observe(observation), saved_once.observe(observation)
    saved = json.loads(json.dumps(saved_once.saved()))
    assert saved["past"] and len(saved["evaluated"]) >= 2
    again = TrustGuidedAgent.restored(saved_once.case_base, settings, saved)
    for observation in ends[7:] * 3:
        a, b = going_on.observe(observation), again.observe(observation)
        assert (a.verdict, a.estimate, a.behavior) == (b.verdict, b.estimate, b.behavior)
        assert (a.adaptation is None) == (b.adaptation is None)
    assert again.saved() == going_on.saved()


@pytest.mark.parametrize("bit_generator", ["MT19937", "Philox", "SFC64", "PCG64DXSM"])
def test_an_agent_with_another_bit_generator_is_restored_too(patrol, expert, bit_generator):
    """Restored from the dict itself (their states hold numpy arrays, which JSON does not)."""
    settings = SessionSettings(explain_with=expert)
    base = load_case_base(ROOT / "casebases" / "patrol-random.yaml", patrol)
    current = patrol.space.parse_inline(START)

    def made():
        rng = np.random.Generator(getattr(np.random, bit_generator)(7))
        return TrustGuidedAgent(base, settings, rng, current)

    going_on, saved_once = made(), made()
    for observation in [HALT] * 5:
        going_on.observe(observation), saved_once.observe(observation)
    again = TrustGuidedAgent.restored(base, settings, saved_once.saved())
    for _ in range(10):
        a, b = going_on.observe(HALT), again.observe(HALT)
        assert (a.verdict, a.behavior) == (b.verdict, b.behavior)


@pytest.mark.parametrize(
    ("change", "says"),
    [
        (lambda s: s.pop("past"), "not an agent's saved state \\(KeyError"),
        (lambda s: s["rng"].update(bit_generator="Mine"), "unknown bit generator 'Mine'"),
        (lambda s: s["rng"].update(bit_generator="Generator"), "unknown bit generator"),
        (lambda s: s.update(commands=[["completed"]]), "not an agent's saved state"),
    ],
)
def test_a_state_that_is_not_an_agents_is_refused_in_one_line(patrol, change, says):
    a = agent(patrol, SessionSettings())
    saved = a.saved()
    change(saved)
    with pytest.raises(InputError, match=says):
        TrustGuidedAgent.restored(a.case_base, a.settings, saved)
