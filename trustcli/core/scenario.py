"""A scenario: what the agent may change (the behavior space) and what operators say."""

from __future__ import annotations

from dataclasses import dataclass

from trustcli.core.behavior import BehaviorSpace
from trustcli.core.feedback import FeedbackVocabulary


@dataclass(frozen=True, slots=True)
class Scenario:
    """The parts of a scenario file the agent's core needs.

    Attributes:
        name: the scenario's name ("patrol"); files made for it record it.
        space: the modifiable components and their value sets.
        vocabulary: the feedback categories with their phrases.
        description: one paragraph for people.
    """

    name: str
    space: BehaviorSpace
    vocabulary: FeedbackVocabulary
    description: str = ""
