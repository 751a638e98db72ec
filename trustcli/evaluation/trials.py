"""One trial of §5.2, and chunks of them for a process pool or a Dask cluster.

Trial k of repetition r draws everything from SeedSequence(seed, spawn_key=(r, k)): its runs
from child 0 (run n: spawn_key (r, k, 0, n)), the agent's choices (B_init, retrieval) from
child 1, and each variant's explanation from child (r, k, 2, crc32 of the variant's name),
so adding or removing a variant leaves every other variant's numbers as they were. So its
result depends on (experiment, r, k) alone, never on which worker ran it or in what order.

The comparators (`majority` and the ceilings, trustcli.evaluation.comparators) are fitted
on a campaign of the same protocol with the experiment's `comparators.seed` (refused when it
is the evaluation's seed), trials 0 … comparators.trials − 1 of repetition 0;
`run_experiment` runs that campaign across the pool once, fits them, and hands them to
every trial.
"""

from __future__ import annotations

import gc
import zlib
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from trustcli.core.agent import SessionSettings, TrustGuidedAgent
from trustcli.core.behavior import relationship
from trustcli.core.context import explain_in_context
from trustcli.core.estimators import fewest_to_verdict
from trustcli.core.explanation import find_explanation
from trustcli.core.metrics import score
from trustcli.core.trust import TRUSTWORTHY, UNDECIDED, UNTRUSTWORTHY
from trustcli.evaluation.comparators import COMPARATORS, Comparators, fit_for
from trustcli.evaluation.executors import LoadedOnce
from trustcli.evaluation.experiment import CONTEXT, Experiment, load_experiment
from trustcli.sim.draws import SeededGenerator
from trustcli.sim.engine import simulate_runs
from trustcli.sim.session import AGENT, EXPLAINING, RUNS, observation, session_seed

TRUSTWORTHY_TRIAL, UNTRUSTWORTHY_TRIAL, UNDECIDED_TRIAL = (
    "trustworthy",
    "untrustworthy",
    "undecided",
)


def simulate_trial(
    experiment: Experiment, repetition: int, k: int, seed: int | None = None
) -> tuple[dict[str, Any], Any, Any]:
    """Trial k of `repetition` up to its adaptation: a random B_init run until a threshold
    and, if untrustworthy, adapted once from {⟨B_init, t⟩}. Returns the trial's record,
    B_init, and B_adapt (None unless untrustworthy). `seed`: the campaign's root seed (by
    default the experiment's)."""
    seed = experiment.seed if seed is None else seed
    patrol = experiment.patrol
    operators = experiment.spec.operators
    operator = operators[k % len(operators)]
    model = patrol.operator(operator)
    # Generators by `RunSeed`: numpy's SeedSequence's streams, seeded without its cost (the
    # agent draws integers alone: B_init, retrieval's ties).
    rng = SeededGenerator(session_seed(seed, (repetition, k), AGENT))
    b_init = patrol.scenario.space.random_behavior(rng)
    # One behavior until a threshold (or max_runs undecided), then at most one adaptation,
    # with the operator's feedback logged for scoring and never given to the agent.
    settings = SessionSettings(
        trust=experiment.trust,
        feedback_rate=None,
        max_commands=experiment.spec.max_runs,
        ranked=0,
    )
    agent = TrustGuidedAgent(experiment.case_base, settings, rng, b_init)
    feedback: list[str] = []
    ahead: list = []  # runs made before the agent is told of them, the next one last
    while True:
        if not ahead:
            # Every run up to the first after which the estimator could give a verdict is
            # run whatever the others say, so they are made in one call of the compiled run
            # (`simulate_runs`): the same runs as one at a time, each from its own seed.
            n = len(agent.commands)
            fewest = fewest_to_verdict(experiment.trust, agent.commands)
            count = max(1, int(min(fewest, settings.max_commands - n)))
            seeds = [session_seed(seed, (repetition, k), RUNS, n + i) for i in range(count)]
            ahead = simulate_runs(patrol, b_init, model, seeds, run=n, seed=seed)
            ahead.reverse()
        run = ahead.pop()
        if run.interruption is not None:
            feedback.append(run.interruption.category)
        step = agent.observe(observation(run))
        if step.verdict != UNDECIDED or step.capped:
            break
    result: dict[str, Any] = {
        "repetition": repetition,
        "trial": k,
        "operator": operator,
        "initial": b_init.as_dict(),
        "runs": step.commands,
        "time_s": round(step.adaptation.pair.time_s if step.adaptation else agent.time_under, 3),
        "feedback": feedback,
    }
    if step.verdict != UNTRUSTWORTHY:
        result["outcome"] = TRUSTWORTHY_TRIAL if step.verdict == TRUSTWORTHY else UNDECIDED_TRIAL
        return result, b_init, None
    result["outcome"] = UNTRUSTWORTHY_TRIAL
    retrieval = step.adaptation.retrieval
    b_adapt = retrieval.proposed
    result["adapted"] = b_adapt.as_dict()
    result["case"] = None if retrieval.used is None else retrieval.used.index
    return result, b_init, b_adapt


def run_trial(experiment: Experiment, repetition: int, k: int) -> dict[str, Any]:
    """Trial k of `repetition`: a random B_init run until a threshold; if untrustworthy,
    adapted once from {⟨B_init, t⟩} and explained by every variant, each scored against the
    feedback the operator gave during the trial (logged, never given to the robot)."""
    result, b_init, b_adapt = simulate_trial(experiment, repetition, k)
    if b_adapt is None:
        return result
    feedback = result["feedback"]
    r = relationship(b_init, b_adapt)
    seed = experiment.seed
    scores = {}
    scored: dict[str | None, Any] = {}  # the trial's feedback scored once per type explained
    for name, crc, kind, selector, base, fallback in _explainers(experiment):
        # Most explanations draw nothing: a variant's generator is numpy's only if needed,
        # and a selector of the user's own gets numpy's at once.
        variant_seed = session_seed(seed, (repetition, k), EXPLAINING, crc)
        rng = variant_seed.generator() if kind is _OWN else SeededGenerator(variant_seed)
        candidates = None
        if kind is _COMPARATOR:
            explained = comparators_for(experiment).explain(selector, r)
        elif kind is _CONTEXT:
            context = explain_in_context(
                b_init, b_adapt, experiment.feedback_cases, experiment.spec.context.k, rng
            )
            explained, candidates = context.expected_category, len(context.neighbours)
        else:
            explanation = find_explanation(b_init, b_adapt, base, selector, rng, fallback)
            explained, candidates = explanation.expected_category, len(explanation.candidates)
        s = scored.get(explained)
        if s is None:
            s = scored[explained] = score(explained, feedback)
        scores[name] = {
            "explained": explained,
            "most_common": s.most_common,
            "most_common_strict": s.most_common_strict,
            "matched_one": s.matched_one,
            "rank": s.rank,
            "candidates": candidates,
        }
    result["scores"] = scores
    return result


# How a variant explains: Algorithm 1 with a built-in selector, with a selector of the user's
# own ("module:function"), a comparator, or the context-aware retrieval.
_ALGORITHM_1, _OWN, _COMPARATOR, _CONTEXT = "algorithm 1", "own", "comparator", "context"
_EXPLAINERS: dict[int, tuple[Experiment, tuple]] = {}


def _explainers(experiment: Experiment) -> tuple:
    """Per variant, what its explanation needs, found once per experiment: its name, the
    crc32 of its name (its generator's place below the trial's), how it explains, its
    selector, its feedback base and its fallback."""
    kept = _EXPLAINERS.get(id(experiment))
    if kept is None or kept[0] is not experiment:
        made = []
        for variant in experiment.variants:
            selector = variant.selector
            kind = (
                _COMPARATOR if selector in COMPARATORS
                else _CONTEXT if selector == CONTEXT
                else _OWN if ":" in selector
                else _ALGORITHM_1
            )  # fmt: skip
            base = None  # a comparator's and the context's: they read no feedback base
            if kind is _ALGORITHM_1 or kind is _OWN:
                bases = experiment.feedback_bases
                # Baseline ignores the base it is given.
                wanted = variant.feedback_base
                base = next(iter(bases.values())) if wanted is None else bases[wanted]
            crc = zlib.crc32(variant.name.encode())
            made.append((variant.name, crc, kind, selector, base, variant.fallback))
        _EXPLAINERS.clear()  # one experiment at a time, as a worker runs them
        kept = _EXPLAINERS[id(experiment)] = (experiment, tuple(made))
    return kept[1]


_FITTED: dict[str, Comparators] = {}


def fitting_observations(experiment: Experiment, first: int, last: int) -> list:
    """(R, the trial's feedback types) of the scored trials first … last − 1 of the
    comparators' campaign (repetition 0 under `comparators.seed`)."""
    observations = []
    for k in range(first, last):
        record, b_init, b_adapt = simulate_trial(
            experiment, 0, k, seed=experiment.spec.comparators.seed
        )
        if b_adapt is not None:
            observations.append((relationship(b_init, b_adapt), record["feedback"]))
    return observations


def comparators_for(experiment: Experiment) -> Comparators:
    """The experiment's comparators: those `run_experiment` fitted once and handed to this
    process with its trials, or, called from Python, fitted here on their own campaign."""
    key = experiment.digest
    if key not in _FITTED:
        campaign = fitting_observations(experiment, 0, experiment.spec.comparators.trials)
        _FITTED[key] = fit_for(experiment, campaign)
    return _FITTED[key]


def _load(path: str, overrides: tuple) -> Experiment:
    trials, repetitions, seed = overrides
    return load_experiment(Path(path), trials=trials, repetitions=repetitions, seed=seed)


#: The experiment a worker runs its trials against (`LoadedOnce`: once per content of its
#: files; `run_experiment` keeps the parent's own before its pool forks, so that a forked
#: worker has it as the parent loaded it: its files parsed and checked, its case and feedback
#: bases indexed, instead of every worker loading it all again at once while no trial runs;
#: a spawned process or a Dask worker loads it itself).
LOADED = LoadedOnce(_load, "evaluation")


@contextmanager
def collector_spared() -> Iterator[None]:
    """The objects this process holds now (the loaded experiment above all: its bases, their
    indexes and kept arrays, about 140,000 objects for the paper's) left out of the cyclic
    garbage collector's passes for the block (`gc.freeze`), and given back to it after
    (`gc.unfreeze`). They live as long as the trials do; without this every full collection
    reads them all again, about 2 % of a trial's time. A worker forked inside the block
    inherits it, and leaves the pages it shares with the parent unwritten."""
    gc.freeze()
    try:
        yield
    finally:
        gc.unfreeze()


def keep_comparators(digest: str, comparators: Comparators) -> None:
    """Use `comparators` (fitted once by the parent) for the experiment of `digest` in this
    process, rather than fitting them here (`comparators_for`)."""
    _FITTED[digest] = comparators
