"""An experiment file, loaded: the scenario, the case base, the feedback bases, the variants."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

from trustcli.core.cases import CaseBase
from trustcli.core.context import FeedbackCase, FeedbackCaseBase
from trustcli.core.explanation import FALLBACKS, SELECTORS
from trustcli.core.feedback import FeedbackBase
from trustcli.core.trust import InverseTrust
from trustcli.errors import InputError
from trustcli.files.io import read_document
from trustcli.files.load import load_case_base, load_feedback_base, read_session_logs
from trustcli.files.schemas import ExperimentFile
from trustcli.sim.world import Patrol, load_patrol

BASELINE = "baseline"
#: The comparators (docs/evaluation.md): the overall most common type, and the best single
#: type per R, both fitted on the experiment's `comparators` campaign.
MAJORITY, CEILING = "majority", "ceiling"
#: The selector name of the context-aware variant.
CONTEXT = "context-knn"


@dataclass(frozen=True, slots=True)
class Variant:
    """One way of explaining: a feedback base with a selector (and perhaps a fallback), the
    Baseline, a comparator, or the context-aware retrieval of feedback cases."""

    name: str
    feedback_base: str | None
    selector: str
    fallback: str | None = None


@dataclass(frozen=True)
class Experiment:
    """Everything a trial needs, loaded and checked once."""

    path: Path
    spec: ExperimentFile
    patrol: Patrol
    case_base: CaseBase
    feedback_bases: dict[str, FeedbackBase]
    trust: InverseTrust
    variants: tuple[Variant, ...]
    digest: str
    feedback_cases: FeedbackCaseBase | None = None

    @property
    def trials(self) -> int:
        return self.spec.trials

    @property
    def repetitions(self) -> int:
        return self.spec.repetitions

    @property
    def seed(self) -> int:
        return self.spec.seed


def load_experiment(
    path: str | Path,
    *,
    trials: int | None = None,
    repetitions: int | None = None,
    seed: int | None = None,
) -> Experiment:
    """The experiment in `path` (kind: experiment), with the command line's overrides."""
    path = Path(path)
    document = read_document(path, "experiment")
    spec = document.validate(ExperimentFile)
    overrides = {
        k: v
        for k, v in (("trials", trials), ("repetitions", repetitions), ("seed", seed))
        if v is not None
    }
    for name, value in overrides.items():
        if value < (0 if name == "seed" else 1):
            raise InputError(
                f"must be at least {0 if name == 'seed' else 1}, not {value}", source=f"--{name}"
            )
    spec = spec.model_copy(update=overrides)
    here = path.parent

    def file(field: str, relative: str, *loc) -> Path:
        target = (here / relative).resolve()
        if not target.is_file():
            raise document.error(f"no such file: {relative} (relative to {here})", (field, *loc))
        return target

    patrol = load_patrol(file("scenario", spec.scenario))
    for i, name in enumerate(spec.operators):
        if name not in patrol.operators:
            raise document.error(
                f"unknown operator '{name}' (the scenario's operators are"
                f" {', '.join(patrol.operators)})",
                ("operators", i),
            )
    for i, name in enumerate(spec.selectors):
        if name not in SELECTORS or name == BASELINE:
            known = ", ".join(n for n in SELECTORS.names() if n != BASELINE)
            raise document.error(f"unknown selector '{name}' (known: {known})", ("selectors", i))
    try:
        trust = InverseTrust(
            spec.trustworthy,
            spec.untrustworthy,
            spec.weights,
            reason_weights=dict(spec.reason_weights),
        )
    except InputError as error:
        raise document.error(error.problem, ("weights",)) from None
    scenario = patrol.scenario
    case_base = load_case_base(file("case_base", spec.case_base), scenario)
    bases = {
        name: load_feedback_base(file("feedback_bases", relative, name), scenario)
        for name, relative in spec.feedback_bases.items()
    }
    variants = [
        Variant(f"{base}/{selector}", base, selector)
        for base in bases
        for selector in spec.selectors
    ]
    for base, fallback in spec.fallbacks.items():
        if base not in bases:
            raise document.error(
                f"no feedback base '{base}' (the bases are {', '.join(bases)})", ("fallbacks", base)
            )
        if fallback not in FALLBACKS:
            raise document.error(
                f"unknown fallback '{fallback}' (known: {', '.join(FALLBACKS)})",
                ("fallbacks", base),
            )
        variants += [
            Variant(f"{base}/{selector}/{fallback}", base, selector, fallback)
            for selector in spec.selectors
        ]
    feedback_cases = None
    if spec.context is not None:
        if spec.context.k < 1:
            raise document.error(f"k must be at least 1, not {spec.context.k}", ("context", "k"))
        log = file("context", spec.context.cases, "cases")
        feedback_cases = FeedbackCaseBase(
            scenario.vocabulary,
            (FeedbackCase(*observation) for observation in read_session_logs([log], scenario)),
        )
        variants.append(Variant(f"context/knn-{spec.context.k}", log.stem, CONTEXT))
    if spec.comparators is not None:
        if spec.comparators.seed == spec.seed:
            raise document.error(
                f"the comparators' fitting campaign has the evaluation's seed ({spec.seed}):"
                " it must be an independent campaign, with a seed of its own",
                ("comparators", "seed"),
            )
        variants += [Variant(MAJORITY, None, MAJORITY), Variant(CEILING, None, CEILING)]
    if spec.baseline:
        variants.append(Variant(BASELINE, None, BASELINE))
    digest = hashlib.sha256(spec.model_dump_json().encode()).hexdigest()[:16]
    return Experiment(
        path, spec, patrol, case_base, bases, trust, tuple(variants), digest, feedback_cases
    )
