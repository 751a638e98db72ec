"""The trust-guided agent of paper §2–3: after each command, Trust_B; at τ_U, adapt.

`TrustGuidedAgent.observe` is the one trust-guided step, taken by every loop the project
has: sessions on the simulator (`trustcli.sim.session`), the study's live sessions with
people (`trustcli.study.driver`) and the evaluation's trials (`trustcli.evaluation.trials`).
Each of those runs a command its own way (a simulated run, a watched patrol) and hands the
agent how it ended; the agent keeps everything else:

1. the command joins the commands run with the current behavior B, and its time t;
2. Trust_B is estimated (`InverseTrust`, or another estimator of trustcli.core.estimators)
   and given its verdict (for inverse trust: compared with τ_T and τ_U);
3. when an interruption's feedback could reach the agent, whether it does is drawn
   (probability `feedback_rate`);
4. at τ_U, E = ⟨B, t⟩ joins E_past, B_adapt is retrieved from the case base (paper §3) and,
   given a feedback base, explained by Algorithm 1 (`find_explanation`); with explicit
   feedback (`use_feedback`, the paper's ref. [2]) given feedback moves B at once instead;
5. B_adapt becomes the current behavior, unless `max_behaviors` have been evaluated (the
   agent gives up).

What each loop logs of a step is built in one place, `trustcli.files.events`.

Random streams: the agent draws from its own generator, in this order and only when
needed: the feedback-given draw (when `feedback_rate` is not None and the command was
interrupted), then retrieval's ties and fallback search, then the explanation's ties.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from trustcli.core.behavior import Behavior
from trustcli.core.cases import SEARCHES, CaseBase, EvaluatedPair, Retrieval
from trustcli.core.estimators import TrustEstimator
from trustcli.core.explanation import SELECTORS, Explanation, find_explanation
from trustcli.core.feedback import FeedbackBase, FeedbackRelationship
from trustcli.core.trust import (
    OUTCOMES,
    TRUSTWORTHY,
    UNTRUSTWORTHY,
    Assessment,
    Command,
    InverseTrust,
)
from trustcli.errors import InputError, check_count

__all__ = [
    "Adaptation",
    "ExplicitAdaptation",
    "Observation",
    "SessionSettings",
    "Step",
    "TrustGuidedAgent",
    "adapt",
    "explicit_step",
]


@dataclass(frozen=True)
class SessionSettings:
    """How the agent runs a session.

    Attributes:
        trust: the trust estimator: the inverse trust estimate and its thresholds (the
            paper's, the default), or another of trustcli.core.estimators.ESTIMATORS.
        max_behaviors: give up after evaluating this many behaviors without a trustworthy one.
        time_weight: the weight of the time term in the similarity of evaluated pairs.
        fallback: the search used when no case is usable.
        feedback_rate: the probability that the operator's feedback on an interruption is
            given to the agent (logged as given), else only logged as not given; None when
            feedback never reaches the agent and nothing is drawn for it (the evaluation's
            trials: the feedback is logged for scoring only).
        explain_with: a feedback base to explain each adaptation with, or None.
        selector: the selectFeedback variant for those explanations.
        use_feedback: a feedback base to adapt to explicit feedback with, or None.
        step: how many values each component moves on explicit feedback.
        max_commands: give the session up when one behavior has run this many commands
            without reaching either threshold (thresholds it cannot reach would otherwise
            run it forever); None for no such limit.
        ranked: how many of the most similar cases each retrieval's record ranks (0 for
            none: the evaluation's trials read only the case used).
    """

    trust: InverseTrust | TrustEstimator = field(default_factory=InverseTrust)
    max_behaviors: int = 30
    time_weight: float = 1.0
    fallback: str = "random-unevaluated"
    feedback_rate: float | None = 1.0
    explain_with: FeedbackBase | None = None
    selector: str = "highest-count"
    use_feedback: FeedbackBase | None = None
    step: int = 2
    max_commands: int | None = 200
    ranked: int = 10

    def __post_init__(self):
        # Checked when the settings are made, not at the first adaptation, which may come
        # many commands into a session.
        for name in ("max_behaviors", "step"):
            check_count(name, getattr(self, name), 1)
        check_count("ranked", self.ranked, 0)
        if self.max_commands is not None:
            check_count("max_commands", self.max_commands, 1)
        if not (math.isfinite(self.time_weight) and self.time_weight >= 0):
            raise InputError(f"must be a number ≥ 0, not {self.time_weight!r}", place="time_weight")
        rate = self.feedback_rate
        if rate is not None and not 0.0 <= rate <= 1.0:  # NaN fails too
            raise InputError(
                f"must be a probability in [0, 1], not {rate!r}", place="feedback_rate"
            )
        SELECTORS.get(self.selector)  # InputError naming the known ones
        SEARCHES.get(self.fallback)


@dataclass(frozen=True)
class Observation:
    """How one command ended, as the agent is told it.

    Attributes:
        outcome: "completed", "interrupted" or "failed".
        reason: why it ended early (the interruption's reason or the failure), or None.
        duration_s: the command's time [s] (simulated or watched).
        feedback: the interruption's feedback, (category, phrase), or None when the command
            was not interrupted.
    """

    outcome: str
    reason: str | None
    duration_s: float
    feedback: tuple[str, str] | None = None

    def __post_init__(self):
        if self.outcome not in OUTCOMES:
            raise InputError(
                f"an observation's outcome is one of {', '.join(OUTCOMES)}, not {self.outcome!r}"
            )
        if not (math.isfinite(self.duration_s) and self.duration_s >= 0):
            raise InputError(f"duration_s must be a time ≥ 0 [s], not {self.duration_s!r}")
        feedback = self.feedback
        if feedback is not None and not (
            isinstance(feedback, tuple)
            and len(feedback) == 2
            and all(isinstance(part, str) for part in feedback)
        ):
            raise InputError(f"feedback must be (category, phrase) or None, not {feedback!r}")

    @property
    def command(self) -> Command:
        """The command's implicit feedback, as Trust_B counts it."""
        return Command(self.outcome, self.reason)


@dataclass(frozen=True)
class Adaptation:
    """At τ_U: E = ⟨B, t⟩ recorded, B_adapt retrieved, and (given a base) explained."""

    pair: EvaluatedPair
    retrieval: Retrieval
    explanation: Explanation | None

    @property
    def to(self) -> Behavior:
        """B_adapt, the behavior the agent moves to (unless it gave up: `Step.gave_up`)."""
        return self.retrieval.proposed


@dataclass(frozen=True)
class ExplicitAdaptation:
    """Explicit feedback acted on: B moved `step` values the way the matched relationship
    says (`fr`), before Trust_B reached a threshold."""

    pair: EvaluatedPair
    feedback: tuple[str, str]
    fr: FeedbackRelationship
    step: int
    to: Behavior


@dataclass(frozen=True)
class Step:
    """What the agent did after one command.

    Attributes:
        behavior: B, the behavior the command ran with.
        behavior_number: B's place among the behaviors evaluated (1 for the first).
        estimate: Trust_B after the command (another estimator's estimate, with one).
        verdict: "trustworthy", "untrustworthy" or "undecided".
        commands: the commands run with B so far, this one included.
        feedback_given: whether the interruption's feedback reached the agent (None when
            the command was not interrupted or feedback is not modelled).
        adaptation: the adaptation made, or None.
        gave_up: an adaptation was made but `max_behaviors` were already evaluated, so the
            agent stays with B and gives up.
        capped: B ran `max_commands` commands without a verdict.
    """

    behavior: Behavior
    behavior_number: int
    estimate: float
    verdict: str
    commands: int
    feedback_given: bool | None
    adaptation: Adaptation | ExplicitAdaptation | None = None
    gave_up: bool = False
    capped: bool = False

    @property
    def ends(self) -> bool:
        """Whether a session ends here: B trustworthy, the agent giving up, or B capped."""
        return self.verdict == TRUSTWORTHY or self.gave_up or self.capped


class TrustGuidedAgent:
    """An agent adapting its behavior to how much its operator seems to trust it.

    Attributes (its state, which a caller may save and restore between commands):
        current: B, the behavior in use.
        past: E_past, the evaluated pairs of the behaviors found untrustworthy so far.
        evaluated: every behavior tried, B included (retrieval never proposes one again).
        commands: the commands run with B.
        time_under: the time [s] those commands took.
    """

    def __init__(
        self,
        case_base: CaseBase,
        settings: SessionSettings,
        rng: np.random.Generator,
        current: Behavior,
        *,
        past: Sequence[EvaluatedPair] = (),
        evaluated: Sequence[Behavior] | None = None,
        commands: Sequence[Command] = (),
        time_under: float = 0.0,
    ):
        self.case_base, self.settings, self.rng = case_base, settings, rng
        self.current = current
        self.past = list(past)
        self.evaluated = list(evaluated) if evaluated is not None else [current]
        self.commands = list(commands)
        self.time_under = time_under
        # Trust_B one command at a time (the estimator's `assessing`: the same numbers as
        # `assess` of all B's commands, without weighing them all again after each), and
        # the list of commands it has been given.
        self._assessing, self._assessed, self._fed = None, None, 0

    def _assess(self, command: Command) -> Assessment:
        """Trust_B and its verdict after `command` joins B's commands. A caller that gave
        the agent other commands (restored its state) has them all weighed again."""
        commands = self.commands
        if self._assessed is not commands or self._fed != len(commands):
            self._assessing, self._assessed = self.settings.trust.assessing(), commands
            self._fed = 0
            for earlier in commands:
                self._assessing(earlier)
        commands.append(command)
        self._fed = len(commands)
        return self._assessing(command)

    def observe(self, observation: Observation) -> Step:
        """The trust-guided step after one command: the command joins B's commands, Trust_B
        is estimated and given its verdict, and at τ_U the agent adapts (explaining the
        adaptation, given `settings.explain_with`) and moves to B_adapt, unless it gives up.
        The module's docstring has each step and the draws it makes.

        Args:
            observation: how the command ended. Its feedback's category must be one of the
                vocabulary's when the settings hold a feedback base (`explain_with` or
                `use_feedback`); an unknown phrase of a known category is allowed (explicit
                feedback then falls back to the category).

        Returns:
            The step: Trust_B, its verdict and the adaptation made, if any. When
            `step.gave_up`, `step.adaptation` is the adaptation the agent would have made;
            it stays with B.
        """
        settings = self.settings
        if observation.feedback is not None:
            base = settings.use_feedback
            if base is None:
                base = settings.explain_with
            if base is not None:
                base.vocabulary.category(observation.feedback[0])  # InputError when unknown
        behavior = self.current
        assessment = self._assess(observation.command)
        self.time_under += observation.duration_s
        estimate, verdict = assessment.estimate, assessment.verdict
        given = None
        if observation.feedback is not None and settings.feedback_rate is not None:
            given = bool(self.rng.random() < settings.feedback_rate)
        number, commands = len(self.evaluated), len(self.commands)
        adaptation: Adaptation | ExplicitAdaptation | None = None
        if verdict == UNTRUSTWORTHY:
            self._leave()
            adaptation = adapt(self.case_base, self.past, self.evaluated, self.rng, settings)
        elif given and settings.use_feedback is not None:
            explicit = self._explicit(observation.feedback)
            if explicit is not None:
                fr, target = explicit
                adaptation = ExplicitAdaptation(
                    self._leave(), observation.feedback, fr, settings.step, target
                )
        gave_up = capped = False
        if adaptation is not None:
            if len(self.evaluated) >= settings.max_behaviors:
                gave_up = True
            else:
                self.current = adaptation.to
                self.evaluated.append(self.current)
                self.restart()
        elif (
            verdict != TRUSTWORTHY
            and settings.max_commands is not None
            and commands >= settings.max_commands
        ):
            capped = True
        return Step(
            behavior, number, estimate, verdict, commands, given, adaptation, gave_up, capped
        )

    def saved(self) -> dict[str, Any]:
        """The agent's state between two commands, as plain data: B, the behaviors tried,
        E_past as [B, t [s], commands], B's commands as [outcome, reason], the time [s] they
        took, and the generator's state (`bit_generator.state`). `restored` makes the same
        agent again, whose next steps and draws are those this one would have made: what a
        server keeps between a person's commands (`trust study` keeps it in its session
        state).

        With numpy's default generator (PCG64, `np.random.default_rng`) or the simulator's,
        all of it is JSON (its 128-bit integers need a JSON that keeps big integers, as
        Python's does); MT19937's, Philox's and SFC64's states hold numpy arrays."""
        return {
            "behavior": self.current.as_dict(),
            "evaluated": [b.as_dict() for b in self.evaluated],
            "past": [[e.behavior.as_dict(), e.time_s, e.commands] for e in self.past],
            "commands": [[c.outcome, c.reason] for c in self.commands],
            "time_under": self.time_under,
            "rng": self.rng.bit_generator.state,
        }

    @classmethod
    def restored(
        cls, case_base: CaseBase, settings: SessionSettings, saved: dict[str, Any]
    ) -> TrustGuidedAgent:
        """The agent `saved` describes (`TrustGuidedAgent.saved`), adapting with `case_base`
        and `settings`; its behaviors are read in the case base's behavior space. Its
        generator is numpy's, of the bit generator the state names (PCG64, MT19937, …);
        InputError for a state that is not an agent's or a bit generator numpy lacks."""
        try:
            state = saved["rng"]
            kind = getattr(np.random, state["bit_generator"], None)
            if not (isinstance(kind, type) and issubclass(kind, np.random.BitGenerator)):
                raise InputError(
                    f"unknown bit generator {state['bit_generator']!r} (numpy's are PCG64,"
                    " PCG64DXSM, MT19937, Philox, SFC64)",
                    loc=("rng", "bit_generator"),
                )
            rng = np.random.Generator(kind())
            rng.bit_generator.state = state
            space = case_base.space
            return cls(
                case_base,
                settings,
                rng,
                space.behavior(saved["behavior"]),
                past=[EvaluatedPair(space.behavior(b), t, c) for b, t, c in saved["past"]],
                evaluated=[space.behavior(b) for b in saved["evaluated"]],
                commands=[Command(o, r) for o, r in saved["commands"]],
                time_under=saved["time_under"],
            )
        except InputError:
            raise
        except (KeyError, TypeError, ValueError) as error:
            problem = f"not an agent's saved state ({type(error).__name__}: {error})"
            raise InputError(problem) from None

    def restart(self) -> None:
        """Count B's commands afresh (after an adaptation, or to go on once B is trusted)."""
        self.commands, self.time_under = [], 0.0

    def _leave(self) -> EvaluatedPair:
        """E = ⟨B, t⟩ for the behavior being left, added to E_past."""
        pair = EvaluatedPair(self.current, self.time_under, len(self.commands))
        self.past.append(pair)
        return pair

    def _explicit(self, feedback: tuple[str, str]) -> tuple[FeedbackRelationship, Behavior] | None:
        """(FR, behavior) for explicit feedback, or None when the base has nothing to say or
        the step would not change the behavior."""
        category, phrase = feedback
        base = self.settings.use_feedback
        matches = [fr for fr in base if fr.feedback == phrase]
        if not matches:  # a phrase the base never heard: fall back to its type
            matches = [fr for fr in base if fr.category == category]
        if not matches:
            return None
        best = max(fr.count for fr in matches)
        tied = [fr for fr in matches if fr.count == best]
        fr = tied[0] if len(tied) == 1 else tied[int(self.rng.integers(len(tied)))]
        target = explicit_step(self.current, fr.relationship, self.settings.step)
        if target == self.current:
            return None
        return fr, target


def adapt(
    case_base: CaseBase,
    past: Sequence[EvaluatedPair],
    evaluated: Sequence[Behavior],
    rng: np.random.Generator,
    settings: SessionSettings,
) -> Adaptation:
    """Case-based adaptation (paper §3) from E_past, whose last pair is the behavior left:
    B_adapt retrieved (never one of `evaluated`) and, given `settings.explain_with`,
    explained by Algorithm 1 with `settings.selector`."""
    if not past:
        raise InputError("E_past is empty: adapt needs at least the pair of the behavior left")
    left = past[-1]
    retrieval = case_base.retrieve(
        past,
        evaluated,
        rng,
        time_weight=settings.time_weight,
        fallback=settings.fallback,
        top=settings.ranked,
    )
    explanation = None
    if settings.explain_with is not None:
        explanation = find_explanation(
            left.behavior, retrieval.proposed, settings.explain_with, settings.selector, rng
        )
    return Adaptation(left, retrieval, explanation)


def explicit_step(behavior: Behavior, r: str, step: int) -> Behavior:
    """`behavior` moved `step` values up each component R says rose and down each it says
    fell, within each value set."""
    space = behavior.space
    moved = []
    for index, symbol, component in zip(behavior.indices, r, space.components):
        delta = step if symbol == "<" else -step if symbol == ">" else 0
        moved.append(min(max(index + delta, 0), len(component.values) - 1))
    return space.from_indices(moved)
