"""trust: inverse trust, trust-guided behavior adaptation and its explanation (Floyd & Aha).

The names a user embeds, importable from here (`from trustcli import InverseTrust`); the
modules they live in may move, these names stay. docs/api.md says what each is for.

- Behaviors: `Behavior`, `BehaviorSpace`, `ModifiableComponent`, `relationship`.
- Trust (paper §2): `InverseTrust`, `Command`, `Assessment`, `WEIGHTS`; other estimators:
  `TrustEstimator`, `BetaReputation`, `BayesInterruption`, `make_estimator`, `ESTIMATORS`.
- The trust-guided agent (§2–3): `TrustGuidedAgent`, `SessionSettings`, `Observation`,
  `Step`, `Adaptation`, `ExplicitAdaptation`, `adapt`.
- Case-based adaptation (§3): `CaseBase`, `Case`, `EvaluatedPair`, `Retrieval`.
- Feedback and explanation (§4, Algorithm 1): `FeedbackBase`, `FeedbackRelationship`,
  `FeedbackCategory`, `FeedbackVocabulary`, `learn_feedback`, `find_explanation`,
  `Explanation`, `Selection`, `SELECTORS`; the scenario tying them together: `Scenario`.
- Files: `shipped`, `load_scenario`, `load_behavior`, `load_case_base`,
  `load_evaluated_pairs`, `load_feedback_base`, `load_pairs`, `read_session_logs`,
  `write_document`, `write_feedback_base`, `behavior_data`, `case_base_data`,
  `explanation_data`, `session_event`, `step_events`, `session_end_data`; bad input:
  `InputError`.
- The simulator (§5.1; imports numba and pymunk when first used): `load_patrol`, `Patrol`,
  `OperatorModel`, `simulate_run`, `RunResult`, `simulate_runs`, `RunOutcome`, `RunSeed`,
  `run_generator`, `compile_kernels`, `run_session`, `SessionResult`, `learn_case_base`.
- The evaluation (§5.2): `load_experiment`, `run_experiment`, `write_report`.
"""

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
    "WEIGHTS": "trustcli.core.trust",
    "TrustEstimator": "trustcli.core.estimators",
    "BetaReputation": "trustcli.core.estimators",
    "BayesInterruption": "trustcli.core.estimators",
    "make_estimator": "trustcli.core.estimators",
    "ESTIMATORS": "trustcli.core.estimators",
    "TrustGuidedAgent": "trustcli.core.agent",
    "SessionSettings": "trustcli.core.agent",
    "Observation": "trustcli.core.agent",
    "Step": "trustcli.core.agent",
    "Adaptation": "trustcli.core.agent",
    "ExplicitAdaptation": "trustcli.core.agent",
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
    "Selection": "trustcli.core.explanation",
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
    "shipped": "trustcli.files.shipped_files",
    "session_event": "trustcli.files.events",
    "step_events": "trustcli.files.events",
    "session_end_data": "trustcli.files.events",
    "InputError": "trustcli.errors",
    "load_patrol": "trustcli.sim.world",
    "Patrol": "trustcli.sim.world",
    "OperatorModel": "trustcli.sim.world",
    "simulate_run": "trustcli.sim.engine",
    "RunResult": "trustcli.sim.engine",
    "simulate_runs": "trustcli.sim.engine",
    "RunOutcome": "trustcli.sim.engine",
    "RunSeed": "trustcli.sim.draws",
    "run_generator": "trustcli.sim.engine",
    "compile_kernels": "trustcli.sim.precompile",
    "run_session": "trustcli.sim.session",
    "learn_case_base": "trustcli.sim.session",
    "SessionResult": "trustcli.sim.session",
    "load_experiment": "trustcli.evaluation.experiment",
    "run_experiment": "trustcli.evaluation.run",
    "write_report": "trustcli.evaluation.report_md",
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


if TYPE_CHECKING:  # what a type checker and an editor see: the same names, eagerly (each
    # as `name as name`: a re-export a strict checker accepts, `--no-implicit-reexport`)
    from trustcli.core.agent import Adaptation as Adaptation
    from trustcli.core.agent import ExplicitAdaptation as ExplicitAdaptation
    from trustcli.core.agent import Observation as Observation
    from trustcli.core.agent import SessionSettings as SessionSettings
    from trustcli.core.agent import Step as Step
    from trustcli.core.agent import TrustGuidedAgent as TrustGuidedAgent
    from trustcli.core.agent import adapt as adapt
    from trustcli.core.behavior import Behavior as Behavior
    from trustcli.core.behavior import BehaviorSpace as BehaviorSpace
    from trustcli.core.behavior import ModifiableComponent as ModifiableComponent
    from trustcli.core.behavior import relationship as relationship
    from trustcli.core.cases import Case as Case
    from trustcli.core.cases import CaseBase as CaseBase
    from trustcli.core.cases import EvaluatedPair as EvaluatedPair
    from trustcli.core.cases import Retrieval as Retrieval
    from trustcli.core.estimators import ESTIMATORS as ESTIMATORS
    from trustcli.core.estimators import BayesInterruption as BayesInterruption
    from trustcli.core.estimators import BetaReputation as BetaReputation
    from trustcli.core.estimators import TrustEstimator as TrustEstimator
    from trustcli.core.estimators import make_estimator as make_estimator
    from trustcli.core.explanation import SELECTORS as SELECTORS
    from trustcli.core.explanation import Explanation as Explanation
    from trustcli.core.explanation import Selection as Selection
    from trustcli.core.explanation import find_explanation as find_explanation
    from trustcli.core.feedback import FeedbackBase as FeedbackBase
    from trustcli.core.feedback import FeedbackCategory as FeedbackCategory
    from trustcli.core.feedback import FeedbackRelationship as FeedbackRelationship
    from trustcli.core.feedback import FeedbackVocabulary as FeedbackVocabulary
    from trustcli.core.feedback import learn_feedback as learn_feedback
    from trustcli.core.scenario import (
        Scenario as Scenario,
    )
    from trustcli.core.trust import WEIGHTS as WEIGHTS
    from trustcli.core.trust import Assessment as Assessment
    from trustcli.core.trust import Command as Command
    from trustcli.core.trust import InverseTrust as InverseTrust
    from trustcli.errors import (
        InputError as InputError,
    )
    from trustcli.evaluation.experiment import (
        load_experiment as load_experiment,
    )
    from trustcli.evaluation.report_md import write_report as write_report
    from trustcli.evaluation.run import (
        run_experiment as run_experiment,
    )
    from trustcli.files import (
        write_document as write_document,
    )
    from trustcli.files.events import session_end_data as session_end_data
    from trustcli.files.events import session_event as session_event
    from trustcli.files.events import step_events as step_events
    from trustcli.files.load import behavior_data as behavior_data
    from trustcli.files.load import case_base_data as case_base_data
    from trustcli.files.load import explanation_data as explanation_data
    from trustcli.files.load import load_behavior as load_behavior
    from trustcli.files.load import load_case_base as load_case_base
    from trustcli.files.load import load_evaluated_pairs as load_evaluated_pairs
    from trustcli.files.load import load_feedback_base as load_feedback_base
    from trustcli.files.load import load_pairs as load_pairs
    from trustcli.files.load import load_scenario as load_scenario
    from trustcli.files.load import read_session_logs as read_session_logs
    from trustcli.files.load import write_feedback_base as write_feedback_base
    from trustcli.files.shipped_files import (
        shipped as shipped,
    )
    from trustcli.sim.draws import (
        RunSeed as RunSeed,
    )
    from trustcli.sim.engine import RunOutcome as RunOutcome
    from trustcli.sim.engine import RunResult as RunResult
    from trustcli.sim.engine import run_generator as run_generator
    from trustcli.sim.engine import simulate_run as simulate_run
    from trustcli.sim.engine import simulate_runs as simulate_runs
    from trustcli.sim.precompile import compile_kernels as compile_kernels
    from trustcli.sim.session import SessionResult as SessionResult
    from trustcli.sim.session import learn_case_base as learn_case_base
    from trustcli.sim.session import run_session as run_session
    from trustcli.sim.world import OperatorModel as OperatorModel
    from trustcli.sim.world import Patrol as Patrol
    from trustcli.sim.world import load_patrol as load_patrol
