"""Many runs of one behavior with one operator: `trust simulate`.

Run r of a campaign seeded S draws from its own generator (SeedSequence(S, spawn_key=(r,))),
so a run's numbers depend only on (scenario, behavior, operator, S, r): the same whether it
runs alone, in a campaign of a thousand, or on another worker.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np

from trustcli.core.behavior import Behavior
from trustcli.core.estimators import Assessment, TrustEstimator
from trustcli.sim.engine import (
    COMPLETED,
    FAILED,
    INTERRUPTED,
    RunResult,
    run_generator,
    simulate_run,
)
from trustcli.sim.world import Patrol


def simulate(
    patrol: Patrol,
    behavior: Behavior,
    operator: str,
    runs: int,
    seed: int,
    *,
    record_paths: bool = False,
    first: int = 0,
    progress: Callable[[int], None] | None = None,
) -> Iterator[RunResult]:
    """Runs first … first + runs − 1 of the campaign `seed`, in order."""
    model = patrol.operator(operator)
    for run in range(first, first + runs):
        yield simulate_run(
            patrol,
            behavior,
            model,
            run_generator(seed, run),
            run=run,
            seed=seed,
            record_path=record_paths,
        )
        if progress is not None:
            progress(1)


def assessed(
    patrol: Patrol,
    behavior: Behavior,
    operator: str,
    runs: int,
    seed: int,
    estimator: TrustEstimator,
    *,
    record_paths: bool = False,
    band: bool = False,
) -> Iterator[tuple[RunResult, Assessment]]:
    """The campaign's runs (`simulate`), each with `estimator`'s assessment after it: what
    the agent would estimate of the behavior, run by run (`trust simulate --trust`; `band`:
    with the estimator's band where it has one)."""
    from trustcli.sim.session import observation

    after = estimator.assessing(band=band)
    for result in simulate(patrol, behavior, operator, runs, seed, record_paths=record_paths):
        yield result, after(observation(result).command)


@dataclass(frozen=True, slots=True)
class Summary:
    """What a campaign's runs add up to."""

    runs: int
    outcomes: dict[str, int]
    feedback: dict[str, int]  # feedback category → interruptions
    reasons: dict[str, int]  # interruption reason → count
    failures: dict[str, int]
    mean_duration_s: float
    mean_contacts: float
    mean_missed: float
    mean_false_positives: float
    mean_false_negatives: float

    @classmethod
    def of(cls, results: list[RunResult]) -> Summary:
        n = len(results)
        mean = (lambda f: float(np.mean([f(r) for r in results]))) if n else (lambda f: 0.0)
        outcomes = Counter({COMPLETED: 0, INTERRUPTED: 0, FAILED: 0})
        outcomes.update(r.outcome for r in results)
        return cls(
            runs=n,
            outcomes=dict(outcomes),
            feedback=dict(Counter(r.interruption.category for r in results if r.interruption)),
            reasons=dict(Counter(r.interruption.reason for r in results if r.interruption)),
            failures=dict(Counter(r.failure for r in results if r.failure)),
            mean_duration_s=mean(lambda r: r.duration_s),
            mean_contacts=mean(lambda r: r.contacts),
            mean_missed=mean(lambda r: r.missed),
            mean_false_positives=mean(lambda r: r.false_positives),
            mean_false_negatives=mean(lambda r: r.false_negatives),
        )
