"""The agent's core: behaviors, feedback, explanation. Pure Python and numpy.

Nothing in this package imports the command line, rich, the simulator or matplotlib, so any
stage can be called, tested or replaced from Python on its own.
"""

from trustcli.core.agent import (
    Adaptation,
    Observation,
    SessionSettings,
    Step,
    TrustGuidedAgent,
    adapt,
)
from trustcli.core.behavior import (
    Behavior,
    BehaviorSpace,
    ModifiableComponent,
    mirror,
    relationship,
)
from trustcli.core.cases import Case, CaseBase, EvaluatedPair, Retrieval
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
from trustcli.core.trust import Command, InverseTrust

__all__ = [
    "SELECTORS",
    "SENTENCE",
    "Adaptation",
    "Behavior",
    "BehaviorSpace",
    "Case",
    "CaseBase",
    "Command",
    "EvaluatedPair",
    "Explanation",
    "FeedbackBase",
    "FeedbackCategory",
    "FeedbackRelationship",
    "FeedbackVocabulary",
    "GroupScore",
    "InverseTrust",
    "ModifiableComponent",
    "Observation",
    "Registry",
    "Retrieval",
    "Scenario",
    "Selection",
    "SessionSettings",
    "Step",
    "TrustGuidedAgent",
    "adapt",
    "find_explanation",
    "mirror",
    "relationship",
]
