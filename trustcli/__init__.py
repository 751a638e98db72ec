"""trust: inverse trust, trust-guided behavior adaptation and its explanation (Floyd & Aha).

The names a user embeds, importable from here (`from trustcli import InverseTrust`); the
modules they live in may move, these names stay. docs/api.md says what each is for.

- Behaviors: `Behavior`, `BehaviorSpace`, `ModifiableComponent`, `relationship`.
- Trust (paper §2): `InverseTrust`, `Command`.
- The trust-guided agent (§2–3): `TrustGuidedAgent`, `SessionSettings`, `Observation`,
  `Step`, `Adaptation`, `adapt`.
- Case-based adaptation (§3): `CaseBase`, `Case`, `EvaluatedPair`, `Retrieval`.
- Feedback and explanation (§4, Algorithm 1): `FeedbackBase`, `FeedbackRelationship`,
  `FeedbackCategory`, `FeedbackVocabulary`, `learn_feedback`, `find_explanation`,
  `Explanation`, `SELECTORS`; the scenario tying them together: `Scenario`.
- Files: `load_scenario`, `load_behavior`, `load_case_base`, `load_evaluated_pairs`,
  `load_feedback_base`, `load_pairs`, `read_session_logs`, `write_document`,
  `write_feedback_base`, `behavior_data`, `case_base_data`, `explanation_data`.
- The simulator (§5.1; imports numba and pymunk when first used): `load_patrol`, `Patrol`,
  `simulate_run`, `RunResult`, `simulate_runs`, `RunOutcome`, `run_session`,
  `learn_case_base`.
- The evaluation (§5.2): `load_experiment`, `run_experiment`.
"""

# ruff: noqa: F401 (the TYPE_CHECKING imports below are there to be seen, not used)

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.2.0"

#: Each public name → the module it is defined in. The simulator's and the evaluation's are
#: imported on first use, so `import trustcli` (and `trust explain`) loads neither numba nor
#: pymunk.
_HOMES = {
    "Behavior": "trustcli.core.behavior",
    "BehaviorSpace": "trustcli.core.behavior",
    "ModifiableComponent": "trustcli.core.behavior",
    "relationship": "trustcli.core.behavior",
    "InverseTrust": "trustcli.core.trust",
    "Command": "trustcli.core.trust",
    "Assessment": "trustcli.core.trust",
    "TrustEstimator": "trustcli.core.estimators",
    "BetaReputation": "trustcli.core.estimators",
    "BayesInterruption": "trustcli.core.estimators",
    "make_estimator": "trustcli.core.estimators",
    "TrustGuidedAgent": "trustcli.core.agent",
    "SessionSettings": "trustcli.core.agent",
    "Observation": "trustcli.core.agent",
    "Step": "trustcli.core.agent",
    "Adaptation": "trustcli.core.agent",
    "adapt": "trustcli.core.agent",
    "CaseBase": "trustcli.core.cases",
    "Case": "trustcli.core.cases",
    "EvaluatedPair": "trustcli.core.cases",
    "Retrieval": "trustcli.core.cases",
    "FeedbackBase": "trustcli.core.feedback",
    "FeedbackRelationship": "trustcli.core.feedback",
    "FeedbackCategory": "trustcli.core.feedback",
    "FeedbackVocabulary": "trustcli.core.feedback",
    "learn_feedback": "trustcli.core.feedback",
    "find_explanation": "trustcli.core.explanation",
    "Explanation": "trustcli.core.explanation",
    "SELECTORS": "trustcli.core.explanation",
    "Scenario": "trustcli.core.scenario",
    "load_scenario": "trustcli.files.load",
    "load_behavior": "trustcli.files.load",
    "load_case_base": "trustcli.files.load",
    "load_evaluated_pairs": "trustcli.files.load",
    "load_feedback_base": "trustcli.files.load",
    "load_pairs": "trustcli.files.load",
    "read_session_logs": "trustcli.files.load",
    "write_feedback_base": "trustcli.files.load",
    "behavior_data": "trustcli.files.load",
    "case_base_data": "trustcli.files.load",
    "explanation_data": "trustcli.files.load",
    "write_document": "trustcli.files",
    "load_patrol": "trustcli.sim.world",
    "Patrol": "trustcli.sim.world",
    "simulate_run": "trustcli.sim.engine",
    "RunResult": "trustcli.sim.engine",
    "simulate_runs": "trustcli.sim.engine",
    "RunOutcome": "trustcli.sim.engine",
    "run_session": "trustcli.sim.session",
    "learn_case_base": "trustcli.sim.session",
    "load_experiment": "trustcli.evaluation.experiment",
    "run_experiment": "trustcli.evaluation.run",
}

__all__ = ["__version__", *_HOMES]


def __getattr__(name: str) -> Any:
    """A public name, imported from its module the first time it is asked for."""
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module 'trustcli' has no attribute '{name}'")
    value = getattr(importlib.import_module(home), name)
    globals()[name] = value  # asked once: later lookups find it here
    return value


def __dir__() -> list[str]:
    return sorted(__all__)


if TYPE_CHECKING:  # what a type checker and an editor see: the same names, eagerly
    from trustcli.core import (
        SELECTORS,
        Adaptation,
        Behavior,
        BehaviorSpace,
        Case,
        CaseBase,
        Command,
        EvaluatedPair,
        Explanation,
        FeedbackBase,
        FeedbackCategory,
        FeedbackRelationship,
        FeedbackVocabulary,
        InverseTrust,
        ModifiableComponent,
        Observation,
        Retrieval,
        Scenario,
        SessionSettings,
        Step,
        TrustGuidedAgent,
        adapt,
        find_explanation,
        relationship,
    )
    from trustcli.core.estimators import (
        BayesInterruption,
        BetaReputation,
        TrustEstimator,
        make_estimator,
    )
    from trustcli.core.feedback import learn_feedback
    from trustcli.core.trust import Assessment
    from trustcli.evaluation.experiment import load_experiment
    from trustcli.evaluation.run import run_experiment
    from trustcli.files import write_document
    from trustcli.files.load import (
        behavior_data,
        case_base_data,
        explanation_data,
        load_behavior,
        load_case_base,
        load_evaluated_pairs,
        load_feedback_base,
        load_pairs,
        load_scenario,
        read_session_logs,
        write_feedback_base,
    )
    from trustcli.sim.engine import RunOutcome, RunResult, simulate_run, simulate_runs
    from trustcli.sim.session import learn_case_base, run_session
    from trustcli.sim.world import Patrol, load_patrol
