"""The estimator comparison (`kind: estimator-comparison`, run by `trust evaluate`).

Every estimator runs the same trials, those of the protocol of §5.2 as its experiment file
sets it (`trials.run_trial`): trial k of repetition r draws B_init and every run from the
comparison's seed exactly as an evaluation's trial does, so the estimators see the same
behaviors and the same runs and differ only in when they decide (and so in the time t of
E = ⟨B_init, t⟩, the case retrieved, and the feedback logged before the decision).

The truth (docs/estimators.md, "Whether the operator would trust B"): for each trial's
B_init, `truth.runs` runs watched by the trial's operator made silent (every interruption
probability 0: the same draws, never an interruption), run n with the generator of
SeedSequence(truth.seed, spawn_key=(r, k, n)). In a silent run the operator's draws are
independent of everything else that happens, so the probability that the operator, not
silent, would have let that run complete is Π(1 − p_e) over the moments e it would have
judged (its time limit passing, each contact, each missed object, each wrong
classification), times 1 if the silent run completed and 0 if it failed. One minus that,
averaged over the runs, is q_B: the probability that a command with B ends interrupted or
failed, the event Trust_B counts −1. The operator would trust B when q_B < 1/2 (Trust_B's
expected step 1 − 2·q_B is positive), will not when q_B > 1/2; a B whose 95% interval
for q_B holds 1/2 is borderline and counted in neither rate.

Here: the comparison's file and its trials. Its figures across repetitions are
`comparison_summary`'s, its table's cells `comparison_table`'s, and what it writes
(results.json, trials.jsonl, report.md, the figure of each estimate) `comparison_output`'s.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from trustcli.core.estimators import DEFAULT_ESTIMATOR, TrustEstimator, make_estimator
from trustcli.core.registry import check_file_code
from trustcli.core.trust import InverseTrust
from trustcli.errors import InputError
from trustcli.evaluation.comparators import COMPARATORS
from trustcli.evaluation.executors import LoadedOnce
from trustcli.evaluation.experiment import (
    CONTEXT,
    Experiment,
    file_hash,
    load_experiment,
)
from trustcli.evaluation.stats import interval
from trustcli.evaluation.trials import run_trial
from trustcli.files.comparison_schema import EstimatorComparisonFile
from trustcli.files.read import parse, read_document, read_text
from trustcli.files.schemas import estimator_parts

KIND = "estimator-comparison"
#: What the operator would do with B, by q_B's 95% interval against 1/2.
TRUSTED, NOT_TRUSTED, BORDERLINE = "would-trust", "will-not-trust", "borderline"
#: The operator's judging moments in a silent run's log, by the log's event type.
_JUDGED = {"time_limit": "late", "contact": "contact", "missed": "missed"}
#: The figures of each (estimator, operator) per repetition, in the order tables show them.
DECISION_METRICS = (
    "runs_to_leave",
    "left_not_trusted",
    "kept_not_trusted",
    "left_trusted",
    "runs_to_keep",
    "undecided",
)
EXPLANATION_METRICS = ("most_common", "most_common_strict", "matched_one", "mean_rank")


def is_comparison(path: str | Path) -> bool:
    """Whether `path` reads as a file of kind estimator-comparison (anything unreadable is
    not: the experiment loader then says what is wrong with it)."""
    try:
        data = parse(Path(path), read_text(Path(path))).data
    except (InputError, OSError):
        return False
    return isinstance(data, dict) and data.get("kind") == KIND


@dataclass(frozen=True)
class Comparison:
    """A loaded estimator comparison: the protocol, and one experiment per estimator."""

    path: Path
    spec: EstimatorComparisonFile
    #: The protocol with the comparison's trials, repetitions and seed, its variants those
    #: that need no fitting campaign (the comparators and the context variant left out).
    protocol: Experiment
    #: (name, estimator) in the file's order; each name once.
    estimators: tuple[tuple[str, Any], ...]
    digest: str

    @property
    def experiments(self) -> tuple[Experiment, ...]:
        """The protocol with each estimator in turn as its trust estimator."""
        return tuple(
            dataclasses.replace(self.protocol, trust=estimator, digest=f"{self.digest}/{name}")
            for name, estimator in self.estimators
        )


def load_comparison(path: str | Path, overrides: tuple = (None, None, None)) -> Comparison:
    """The comparison in `path`, with the command line's overrides: (trials, repetitions,
    seed), None where the comparison's own holds."""
    path = Path(path)
    document = read_document(path, KIND)
    spec = document.validate(EstimatorComparisonFile)
    target = (path.parent / spec.experiment).resolve()
    if not target.is_file():
        raise document.error(
            f"no such file: {spec.experiment} (relative to {path.parent})", ("experiment",)
        )
    # The protocol checks the command line's overrides, and runs with the comparison's own.
    trials, repetitions, seed = overrides
    loaded = load_experiment(
        target,
        trials=spec.trials if trials is None else trials,
        repetitions=spec.repetitions if repetitions is None else repetitions,
        seed=spec.seed if seed is None else seed,
    )
    spec = spec.model_copy(
        update={"trials": loaded.trials, "repetitions": loaded.repetitions, "seed": loaded.seed}
    )
    if spec.truth.seed == spec.seed:
        raise document.error(
            f"the truth's runs have the trials' seed ({spec.seed}): give them a seed of their own",
            ("truth", "seed"),
        )
    # Every comparator (majority and each metric's ceiling) and the context variant are fitted
    # on a campaign of their own (4,000 trials in paper.yaml, per estimator): left out.
    variants = tuple(v for v in loaded.variants if v.selector not in (*COMPARATORS, CONTEXT))
    protocol = dataclasses.replace(loaded, variants=variants)
    es = loaded.spec
    inverse = InverseTrust(
        es.trustworthy, es.untrustworthy, es.weights, reason_weights=dict(es.reason_weights)
    )
    estimators: list[tuple[str, TrustEstimator]] = []
    for i, ref in enumerate(spec.estimators):
        name, parameters = estimator_parts(ref)
        where = ("estimators", i) if isinstance(ref, str) else ("estimators", i, "name")
        if name in (seen := [n for n, _ in estimators]):
            raise document.error(
                f"'{name}' is compared already (estimators[{seen.index(name)}])", where
            )
        try:
            check_file_code(name)
            made = make_estimator(
                name,
                parameters,
                inverse,
                max_commands=None if name == DEFAULT_ESTIMATOR else es.max_runs,
            )
        except InputError as error:
            loc = ("estimators", i, "parameters", *error.loc) if error.loc else where
            raise document.error(error.problem, loc) from None
        estimators.append((name, made))
    text = json.dumps(
        [spec.model_dump(mode="json"), loaded.digest, file_hash(path)], sort_keys=True
    )
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    return Comparison(path, spec, protocol, tuple(estimators), digest)


# ---- the truth ---------------------------------------------------------------------------


def completion_probability(run, operator) -> float:
    """The probability that `operator` would have let `run`, watched by it made silent,
    complete: Π(1 − p_e) over the moments e it judges, or 0 for a run that failed."""
    if run.outcome != "completed":
        return 0.0
    from trustcli.sim.operator import EVENT_TYPES

    log_i, _, count = run.log[:3]
    kept = 1.0
    for kind, _, _, correct in log_i[:count].tolist():
        name = EVENT_TYPES[kind]
        if name in _JUDGED:
            kept *= 1.0 - operator.p_interrupt(_JUDGED[name])
        elif name == "classified" and not correct:
            kept *= 1.0 - operator.p_interrupt("false_positive")
    return kept


def truth(protocol: Experiment, spec, repetition: int, k: int, behavior, operator: str) -> dict:
    """q_B of trial k's behavior under its operator, its 95% interval, and the verdict it
    gives (module docstring)."""
    from trustcli.sim.engine import simulate_run

    model = protocol.patrol.operator(operator)
    quiet = model.silent()
    q = []
    for n in range(spec.truth.runs):
        rng = np.random.default_rng(
            np.random.SeedSequence(spec.truth.seed, spawn_key=(repetition, k, n))
        )
        run = simulate_run(protocol.patrol, behavior, quiet, rng, run=n, seed=spec.truth.seed)
        q.append(1.0 - completion_probability(run, model))
    i = interval(q)
    verdict = TRUSTED if i.high < 0.5 else NOT_TRUSTED if i.low > 0.5 else BORDERLINE
    return {
        "q": round(i.mean, 6),
        # the t interval of a probability near 0 or 1 can pass its bounds
        "ci_low": round(max(i.low, 0.0), 6),
        "ci_high": round(min(i.high, 1.0), 6),
        "class": verdict,
    }


# ---- trials ------------------------------------------------------------------------------


def compare_trial(comparison: Comparison, repetition: int, k: int) -> dict[str, Any]:
    """Trial k of `repetition` under every estimator, and its behavior's truth."""
    by_estimator = {}
    for (name, _), experiment in zip(comparison.estimators, comparison.experiments):
        by_estimator[name] = run_trial(experiment, repetition, k)
    first = next(iter(by_estimator.values()))
    protocol = comparison.protocol
    behavior = protocol.patrol.scenario.space.behavior(first["initial"])
    return {
        "repetition": repetition,
        "trial": k,
        "operator": first["operator"],
        "initial": first["initial"],
        "truth": truth(protocol, comparison.spec, repetition, k, behavior, first["operator"]),
        "estimators": by_estimator,
    }


#: The comparison a worker runs its trials against, loaded once per content of its files.
LOADED = LoadedOnce(lambda path, overrides: load_comparison(path, overrides), "comparison")


def compare_chunk(task: tuple) -> list[dict[str, Any]]:
    """Trials first … last − 1 of one repetition, on whichever worker gets them."""
    path, overrides, digest, repetition, first, last = task
    comparison = LOADED.get(path, overrides, digest)
    return [compare_trial(comparison, repetition, k) for k in range(first, last)]


TRIALS_PER_TASK = 5


def run_comparison(
    comparison: Comparison,
    overrides: tuple,
    *,
    workers: int = 1,
    progress: Callable[[int], None] = lambda n: None,
) -> list[dict[str, Any]]:
    """Every trial of the comparison, ordered by (repetition, trial): the same list with one
    worker or many."""
    spec = comparison.spec
    tasks = [
        (str(comparison.path), overrides, comparison.digest, r, first,
         min(first + TRIALS_PER_TASK, spec.trials))
        for r in range(spec.repetitions)
        for first in range(0, spec.trials, TRIALS_PER_TASK)
    ]  # fmt: skip
    done: list[dict[str, Any]] = []
    if workers == 1:
        LOADED.keep(str(comparison.path), overrides, comparison)
        for task in tasks:
            done += compare_chunk(task)
            progress(task[5] - task[4])
    else:
        from trustcli.evaluation.executors import executor_for

        with executor_for(workers, None) as (pool, _):
            for task, chunk in zip(tasks, pool.map(compare_chunk, tasks)):
                done += chunk
                progress(task[5] - task[4])
    return sorted(done, key=lambda t: (t["repetition"], t["trial"]))
