"""One trial of §5.2, and chunks of them for a process pool or a Dask cluster.

Trial k of repetition r draws everything from SeedSequence(seed, spawn_key=(r, k)): its runs
from child 0 (run n: spawn_key (r, k, 0, n)), the agent's choices from child 1. So its result
depends on (experiment, r, k) alone, never on which worker ran it or in what order.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from trustcli.core.cases import EvaluatedPair
from trustcli.core.explanation import find_explanation
from trustcli.core.metrics import score
from trustcli.core.trust import TRUSTWORTHY, UNDECIDED, Command
from trustcli.errors import InputError
from trustcli.evaluation.experiment import Experiment, load_experiment
from trustcli.sim.engine import simulate_run

TRUSTWORTHY_TRIAL, UNTRUSTWORTHY_TRIAL, UNDECIDED_TRIAL = (
    "trustworthy",
    "untrustworthy",
    "undecided",
)


def run_trial(experiment: Experiment, repetition: int, k: int) -> dict[str, Any]:
    """Trial k of `repetition`: a random B_init run until a threshold; if untrustworthy,
    adapted once from {⟨B_init, t⟩} and explained by every variant, each scored against the
    feedback the operator gave during the trial (logged, never given to the robot)."""
    seed = experiment.seed
    patrol = experiment.patrol
    operators = experiment.spec.operators
    operator = operators[k % len(operators)]
    model = patrol.operator(operator)
    agent = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(repetition, k, 1)))
    b_init = patrol.scenario.space.random_behavior(agent)
    trust = experiment.trust
    commands: list[Command] = []
    feedback: list[str] = []
    time_s = 0.0
    verdict = UNDECIDED
    while verdict == UNDECIDED and len(commands) < experiment.spec.max_runs:
        rng = np.random.default_rng(
            np.random.SeedSequence(seed, spawn_key=(repetition, k, 0, len(commands)))
        )
        run = simulate_run(patrol, b_init, model, rng, run=len(commands), seed=seed)
        time_s += run.duration_s
        reason = run.interruption.reason if run.interruption else run.failure
        commands.append(Command(run.outcome, reason))
        if run.interruption is not None:
            feedback.append(run.interruption.category)
        verdict = trust.verdict(trust.estimate(commands))
    result: dict[str, Any] = {
        "repetition": repetition,
        "trial": k,
        "operator": operator,
        "initial": b_init.as_dict(),
        "runs": len(commands),
        "time_s": round(time_s, 3),
        "feedback": feedback,
    }
    if verdict != "untrustworthy":
        result["outcome"] = TRUSTWORTHY_TRIAL if verdict == TRUSTWORTHY else UNDECIDED_TRIAL
        return result
    result["outcome"] = UNTRUSTWORTHY_TRIAL
    past = [EvaluatedPair(b_init, time_s, len(commands))]
    retrieval = experiment.case_base.retrieve(past, [b_init], agent)
    b_adapt = retrieval.proposed
    result["adapted"] = b_adapt.as_dict()
    result["case"] = None if retrieval.used is None else retrieval.used.index
    scores = {}
    for variant in experiment.variants:
        if variant.feedback_base is None:
            base = next(iter(experiment.feedback_bases.values()))  # Baseline ignores its base
        else:
            base = experiment.feedback_bases[variant.feedback_base]
        explained = find_explanation(b_init, b_adapt, base, variant.selector, agent)
        s = score(explained.expected_category, feedback)
        scores[variant.name] = {
            "explained": explained.expected_category,
            "most_common": s.most_common,
            "matched_one": s.matched_one,
            "rank": s.rank,
            "candidates": len(explained.candidates),
        }
    result["scores"] = scores
    return result


_LOADED: dict[tuple, Experiment] = {}


def experiment_for(path: str, overrides: tuple, digest: str) -> Experiment:
    """The experiment, loaded once per worker process for each content of its files.

    The cache is keyed by `digest`, the hash of every input file the parent loaded, so a
    long-lived worker (a Dask cluster's) never answers from an experiment whose files have
    since been edited; a worker that finds other contents than the parent refuses to run.
    """
    key = (path, overrides, digest)
    if key not in _LOADED:
        trials, repetitions, seed = overrides
        loaded = load_experiment(Path(path), trials=trials, repetitions=repetitions, seed=seed)
        if loaded.digest != digest:
            raise InputError(
                "its files differ from those this evaluation started with (edited during the"
                " run, or a worker that sees other files); nothing from it was used",
                source=path,
            )
        _LOADED.clear()  # one experiment at a time: an edited one replaces its old self
        _LOADED[key] = loaded
    return _LOADED[key]


def run_chunk(task: tuple[str, tuple, str, int, int, int]) -> list[dict[str, Any]]:
    """Trials first … last − 1 of one repetition, on whichever worker gets them."""
    path, overrides, digest, repetition, first, last = task
    experiment = experiment_for(path, overrides, digest)
    return [run_trial(experiment, repetition, k) for k in range(first, last)]
