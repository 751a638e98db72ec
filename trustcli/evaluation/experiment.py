"""An experiment file, loaded: the scenario, the case base, the feedback bases, the variants."""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path

from trustcli.core.cases import CaseBase
from trustcli.core.context import FeedbackCase, FeedbackCaseBase
from trustcli.core.estimators import DEFAULT_ESTIMATOR, TrustEstimator, make_estimator
from trustcli.core.explanation import SELECTORS, check_fallback
from trustcli.core.feedback import FeedbackBase
from trustcli.core.registry import check_file_code
from trustcli.core.trust import WEIGHT_KEYS, InverseTrust
from trustcli.errors import InputError
from trustcli.files.load import load_case_base, load_feedback_base, read_session_logs
from trustcli.files.read import read_document
from trustcli.files.schemas import (
    MAX_REPETITIONS,
    MAX_TRIALS,
    ExperimentFile,
    estimator_parts,
)
from trustcli.sim.world import Patrol, load_patrol

BASELINE = "baseline"
#: The comparators (docs/evaluation.md, trustcli.evaluation.comparators): the overall most
#: common type, and the best single type per R for each metric (`ceiling`: lenient Most
#: Common, the name it had when it was the only one), all fitted on the experiment's
#: `comparators` campaign.
MAJORITY, CEILING = "majority", "ceiling"
CEILING_STRICT, CEILING_MATCHED_ONE = "ceiling-strict", "ceiling-matched-one"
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
    trust: InverseTrust | TrustEstimator
    variants: tuple[Variant, ...]
    digest: str
    #: The SHA-256 of every file the experiment reads, by role ("experiment", "scenario",
    #: "case_base", "feedback_bases.expert", …); `digest` covers them all.
    inputs: dict[str, str]
    feedback_cases: FeedbackCaseBase | None = None
    #: The same files' paths, by the same roles (resolved).
    files: dict[str, Path] = field(default_factory=dict)
    #: (trials, repetitions, seed) as `load_experiment` was given them (None: the file's):
    #: what each worker loads the experiment again with.
    overrides: tuple[int | None, int | None, int | None] = (None, None, None)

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
    bounds = {
        "trials": (1, MAX_TRIALS),
        "repetitions": (1, MAX_REPETITIONS),
        "seed": (0, 2**63 - 1),
    }
    for name, value in overrides.items():
        low, high = bounds[name]
        if name == "seed" and not low <= value <= high:
            raise InputError(f"must be a whole number in 0 … 2^63 − 1, not {value}", "--seed")
        if not low <= value <= high:
            raise InputError(f"must be in {low} … {high:,}, not {value}", source=f"--{name}")
    spec = spec.model_copy(update=overrides)
    here = path.parent

    # The SHA-256 of every file the experiment reads, by role ("scenario",
    # "feedback_bases.expert", "context.cases", …), recorded as each is named.
    inputs = {"experiment": file_hash(path)}
    files = {"experiment": path.resolve()}

    def file(field: str, relative: str, *loc) -> Path:
        target = (here / relative).resolve()
        if not target.is_file():
            raise document.error(f"no such file: {relative} (relative to {here})", (field, *loc))
        role = ".".join([field, *map(str, loc)])
        inputs[role], files[role] = file_hash(target), target
        return target

    for field_name, names in (
        ("operators", spec.operators),
        ("selectors", spec.selectors),
        ("weights", [spec.weights]),
    ):
        for i, name in enumerate(names):
            try:
                check_file_code(name)
            except InputError as error:
                loc = (field_name,) if field_name == "weights" else (field_name, i)
                raise document.error(error.problem, loc) from None
    patrol = load_patrol(file("scenario", spec.scenario))
    for i, name in enumerate(spec.operators):
        try:
            patrol.operator(name)
        except InputError as error:
            raise document.error(error.problem, ("operators", i)) from None
    for i, name in enumerate(spec.selectors):
        if name == BASELINE:
            raise document.error(
                "'baseline' is not a selector here: it is the `baseline: true` variant",
                ("selectors", i),
            )
        try:
            SELECTORS.get(name)
        except InputError as error:
            raise document.error(error.problem, ("selectors", i)) from None
    try:
        trust = InverseTrust(
            spec.trustworthy,
            spec.untrustworthy,
            spec.weights,
            reason_weights=dict(spec.reason_weights),
        )
        trust.check_reasons(WEIGHT_KEYS)  # the simulator's reasons and outcomes
    except InputError as error:  # its `loc` is the attribute at fault: the field's name
        raise document.error(error.problem, error.loc) from None
    trust = estimator_of(document, spec, trust)
    for name in spec.reference:
        if name not in spec.feedback_bases:
            raise document.error(
                f"reference figures for '{name}', which is not one of the feedback bases"
                f" ({', '.join(spec.feedback_bases)})",
                ("reference", name),
            )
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
        try:
            check_fallback(fallback)
        except InputError as error:
            raise document.error(error.problem, ("fallbacks", base)) from None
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
        variants += [
            Variant(name, None, name)
            for name in (MAJORITY, CEILING, CEILING_STRICT, CEILING_MATCHED_ONE)
        ]
    if spec.baseline:
        variants.append(Variant(BASELINE, None, BASELINE))
    digest = experiment_digest(spec, inputs)
    return Experiment(
        path,
        spec,
        patrol,
        case_base,
        bases,
        trust,
        tuple(variants),
        digest,
        inputs,
        feedback_cases,
        files,
        (trials, repetitions, seed),
    )


def estimator_of(document, spec, inverse: InverseTrust):
    """The experiment's trust estimator (`estimator`, docs/estimators.md): `inverse`, built
    from trustworthy, untrustworthy and weights, unless another is named, which then must
    reach both verdicts within max_runs runs and leaves those fields at their defaults."""
    name, parameters = estimator_parts(spec.estimator)
    where = ("estimator",) if isinstance(spec.estimator, str) else ("estimator", "name")
    try:
        check_file_code(name)
    except InputError as error:
        raise document.error(error.problem, where) from None
    if name != DEFAULT_ESTIMATOR:
        for field_name in ("trustworthy", "untrustworthy", "weights", "reason_weights"):
            if getattr(spec, field_name) != ExperimentFile.model_fields[field_name].get_default(
                call_default_factory=True
            ):
                raise document.error(
                    f"belongs to the inverse-trust estimator, not to {name}", (field_name,)
                )
    try:
        return make_estimator(
            name,
            parameters,
            inverse,
            max_commands=None if name == DEFAULT_ESTIMATOR else spec.max_runs,
        )
    except InputError as error:
        loc = ("estimator", "parameters", *error.loc) if error.loc else where
        raise document.error(error.problem, loc) from None


def file_hash(path: Path) -> str:
    """The SHA-256 of a file's bytes, in hex (read as every input is: `read_bytes`)."""
    from trustcli.files.opener import read_bytes

    return hashlib.sha256(read_bytes(path)).hexdigest()


#: Fields of an experiment file that no trial depends on: a repetition computed before one of
#: these changed (more repetitions, a corrected reference figure, a new description) is
#: still a repetition of this experiment.
NOT_IN_TRIALS = frozenset({"name", "description", "repetitions", "reference"})


def experiment_digest(spec: ExperimentFile, inputs: dict[str, str]) -> str:
    """What a trial's result depends on: the experiment's fields as run (overrides applied)
    but those in NOT_IN_TRIALS, the content of every file it names, and this package's
    version. The experiment file's own bytes are not part of it (a comment changes nothing);
    its fields are."""
    from trustcli import __version__

    fields = spec.model_dump(mode="json", exclude=set(NOT_IN_TRIALS))
    named = sorted((k, v) for k, v in inputs.items() if k != "experiment")
    text = "\n".join(
        [json.dumps(fields, sort_keys=True), __version__, *(f"{k}={v}" for k, v in named)]
    )
    return hashlib.sha256(text.encode()).hexdigest()[:16]
