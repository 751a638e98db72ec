"""The agent's core: behaviors, feedback, explanation. Pure Python and numpy.

Nothing in this package imports the command line, rich, the simulator or matplotlib, so any
stage can be called, tested or replaced from Python on its own.
"""

from trustcli.core.behavior import (
    Behavior,
    BehaviorSpace,
    ModifiableComponent,
    mirror,
    relationship,
)
from trustcli.core.explanation import (
    SELECTORS,
    SENTENCE,
    Explanation,
    GroupScore,
    Selection,
    find_explanation,
)
from trustcli.core.feedback import (
    FeedbackBase,
    FeedbackCategory,
    FeedbackRelationship,
    FeedbackVocabulary,
)
from trustcli.core.registry import Registry
from trustcli.core.scenario import Scenario

__all__ = [
    "SELECTORS",
    "SENTENCE",
    "Behavior",
    "BehaviorSpace",
    "Explanation",
    "FeedbackBase",
    "FeedbackCategory",
    "FeedbackRelationship",
    "FeedbackVocabulary",
    "GroupScore",
    "ModifiableComponent",
    "Registry",
    "Scenario",
    "Selection",
    "find_explanation",
    "mirror",
    "relationship",
]
