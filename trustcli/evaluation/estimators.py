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
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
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
from trustcli.evaluation.report_md import FIGURE_FORMATS
from trustcli.evaluation.stats import interval
from trustcli.evaluation.summary import repetition_metrics
from trustcli.evaluation.trials import UNTRUSTWORTHY_TRIAL, run_trial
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
    from trustcli.study.spec import silent

    model = protocol.patrol.operator(operator)
    quiet = silent(model)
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


# ---- figures -----------------------------------------------------------------------------


def _share(part: int, whole: int) -> float | None:
    return 100.0 * part / whole if whole else None


def decision_figures(trials: list[dict[str, Any]], name: str) -> dict[str, Any]:
    """How estimator `name` decided on `trials` (docs/estimators.md): runs until it left a
    behavior the operator will not trust, the shares of those left and kept, the share of
    trusted behaviors left, runs until it kept a trusted one, and the share never decided."""
    not_trusted = [t for t in trials if t["truth"]["class"] == NOT_TRUSTED]
    trusted = [t for t in trials if t["truth"]["class"] == TRUSTED]

    def outcome(t):
        return t["estimators"][name]["outcome"]

    left = [t for t in not_trusted if outcome(t) == UNTRUSTWORTHY_TRIAL]
    kept = [t for t in trusted if outcome(t) == "trustworthy"]
    return {
        "trials": len(trials),
        "not_trusted": len(not_trusted),
        "trusted": len(trusted),
        "borderline": len(trials) - len(not_trusted) - len(trusted),
        "runs_to_leave": (
            sum(t["estimators"][name]["runs"] for t in left) / len(left) if left else None
        ),
        "left_not_trusted": _share(len(left), len(not_trusted)),
        "kept_not_trusted": _share(
            sum(outcome(t) == "trustworthy" for t in not_trusted), len(not_trusted)
        ),
        "left_trusted": _share(
            sum(outcome(t) == UNTRUSTWORTHY_TRIAL for t in trusted), len(trusted)
        ),
        "runs_to_keep": (
            sum(t["estimators"][name]["runs"] for t in kept) / len(kept) if kept else None
        ),
        "undecided": _share(sum(outcome(t) == "undecided" for t in trials), len(trials)),
    }


def repetition_figures(comparison: Comparison, trials: list[dict[str, Any]]) -> dict[str, Any]:
    """One repetition's figures, per estimator: overall and per operator, the decisions and
    the explanation metrics of every variant."""
    operators = sorted({t["operator"] for t in trials})
    variants = comparison.protocol.variants
    out = {}
    for name, _ in comparison.estimators:
        own = [t["estimators"][name] for t in trials]
        explained = repetition_metrics(own, variants)
        out[name] = {
            "overall": {
                **decision_figures(trials, name),
                "explanations": explained["overall"],
            },
            "by_operator": {
                op: {
                    **decision_figures([t for t in trials if t["operator"] == op], name),
                    "explanations": explained["by_operator"].get(op, {}),
                }
                for op in operators
            },
        }
    return out


#: The range of each figure, to which its interval is clipped (a t interval of a few
#: repetitions can pass it): shares in %, runs from 1, Mean Rank from 1.
BOUNDS = {
    "runs_to_leave": (1.0, math.inf),
    "runs_to_keep": (1.0, math.inf),
    "mean_rank": (1.0, math.inf),
    **{
        m: (0.0, 100.0)
        for m in ("left_not_trusted", "kept_not_trusted", "left_trusted", "undecided")
    },
    **{m: (0.0, 100.0) for m in EXPLANATION_METRICS[:3]},
}


def _summary(values: list[float | None], metric: str | None = None) -> dict[str, Any]:
    """Mean, 95% t interval (clipped to `metric`'s range) and the values themselves."""
    kept = [v for v in values if v is not None]
    if not kept:
        return {"mean": None, "ci_low": None, "ci_high": None, "per_repetition": []}
    i = interval(kept)
    low, high = BOUNDS.get((metric or "").rpartition(".")[2], (-math.inf, math.inf))
    return {
        "mean": round(i.mean, 6),
        "ci_low": round(max(i.low, low), 6),
        "ci_high": round(min(i.high, high), 6),
        "per_repetition": [round(v, 6) for v in kept],
    }


def summarise(comparison: Comparison, repetitions: list[dict[str, Any]]) -> list[dict]:
    """Rows of the comparison's table: per estimator and scope (all operators, then each),
    every figure's mean across repetitions with its 95% interval, and beside each the
    paired difference from inverse-trust (same trials), with its interval."""
    names = [n for n, _ in comparison.estimators]
    scopes = ["all", *sorted(repetitions[0][names[0]]["by_operator"])] if repetitions else []
    variants = [v.name for v in comparison.protocol.variants]

    def figures(rep, name, scope):
        block = rep[name]["overall"] if scope == "all" else rep[name]["by_operator"][scope]
        flat = {m: block[m] for m in DECISION_METRICS}
        for v in variants:
            for m in EXPLANATION_METRICS:
                flat[f"{v}.{m}"] = block["explanations"].get(v, {}).get(m)
        return flat

    rows = []
    for name in names:
        for scope in scopes:
            series = [figures(rep, name, scope) for rep in repetitions]
            row: dict[str, Any] = {"estimator": name, "operator": scope}
            counts = [
                rep[name]["overall" if scope == "all" else "by_operator"] for rep in repetitions
            ]
            blocks = [c if scope == "all" else c[scope] for c in counts]
            for key in ("trials", "not_trusted", "trusted", "borderline"):
                row[key] = sum(b[key] for b in blocks)
            for metric in series[0]:
                entry = _summary([s[metric] for s in series], metric)
                if name != DEFAULT_ESTIMATOR and DEFAULT_ESTIMATOR in names:
                    base = [figures(rep, DEFAULT_ESTIMATOR, scope)[metric] for rep in repetitions]
                    pairs = [
                        (x - b) for x, b in zip((s[metric] for s in series), base)
                        if x is not None and b is not None
                    ]  # fmt: skip
                    diff = _summary(pairs)
                    entry["vs_inverse_trust"] = {k: diff[k] for k in ("mean", "ci_low", "ci_high")}
                row[metric] = entry
            rows.append(row)
    return rows


def comparison_results(comparison: Comparison, trials: list[dict[str, Any]]) -> dict[str, Any]:
    """results.json of a comparison: its file, seeds, per-repetition figures and the rows."""
    spec = comparison.spec
    repetitions = [
        repetition_figures(comparison, [t for t in trials if t["repetition"] == r])
        for r in range(spec.repetitions)
    ]
    return {
        "kind": "estimator-comparison-results",
        "schema_version": 1,
        "comparison": json.loads(spec.model_dump_json()),
        "protocol": str(comparison.protocol.path),
        "protocol_digest": comparison.protocol.digest,
        "seed": spec.seed,
        "truth_seed": spec.truth.seed,
        "estimators": {n: e.describe() for n, e in comparison.estimators},
        "variants": [v.name for v in comparison.protocol.variants],
        "trials_per_repetition": spec.trials,
        "repetitions": repetitions,
        "rows": summarise(comparison, repetitions),
    }


#: Every name the figure of each estimate may have in OUT (`write_comparison`).
ESTIMATES = tuple(f"estimates.{fmt}" for fmt in FIGURE_FORMATS)


def write_comparison(
    comparison: Comparison,
    trials: list[dict[str, Any]],
    out: Path,
    figure_format: str = "png",
) -> dict[str, Any]:
    """results.json, trials.jsonl (every trial under every estimator, with its truth),
    report.md (the tables) and the figure of each estimate (`draw_sessions`; none for
    `figure_format` "none"), written atomically into `out`."""
    from trustcli.evaluation.report_md import comparison_markdown
    from trustcli.files.write import write_atomic, write_atomic_replacing

    out.mkdir(parents=True, exist_ok=True)
    results = comparison_results(comparison, trials)
    # An earlier comparison's figure (any format) goes when the results change.
    estimates = [out / name for name in ESTIMATES]
    write_atomic_replacing(out / "results.json", json.dumps(results, indent=1) + "\n", estimates)
    lines = "".join(json.dumps(t) + "\n" for t in trials)
    write_atomic(out / "trials.jsonl", lines)
    figure = None if figure_format == "none" else out / f"estimates.{figure_format}"
    if figure is not None:
        draw_sessions(comparison, trials, figure)
    write_atomic(out / "report.md", comparison_markdown(results, figure and figure.name))
    return results


#: Runs drawn in the figure of each estimate: enough for every estimator's decision on most
#: behaviors, few enough that each run is a visible step.
FIGURE_RUNS = 60


def session_assessments(comparison: Comparison, trial: dict[str, Any], runs: int) -> dict:
    """{estimator: (estimator, [its Assessment, with band, after each run])} over the first
    `runs` runs of `trial`'s behavior: the runs each estimator's own trial saw (run n of
    trial k of repetition r from SeedSequence(seed, spawn_key=(r, k, 0, n)), `trials`)."""
    from trustcli.sim.engine import simulate_run
    from trustcli.sim.session import RUNS, observation, session_seed

    protocol, seed = comparison.protocol, comparison.spec.seed
    behavior = protocol.patrol.scenario.space.behavior(trial["initial"])
    model = protocol.patrol.operator(trial["operator"])
    commands = []
    for n in range(runs):
        run_seed = session_seed(seed, (trial["repetition"], trial["trial"]), RUNS, n)
        run = simulate_run(protocol.patrol, behavior, model, run_seed, run=n, seed=seed)
        commands.append(observation(run).command)
    series = {}
    for name, estimator in comparison.estimators:
        after = estimator.assessing(band=True)
        series[name] = (estimator, [after(c) for c in commands])
    return series


def draw_sessions(comparison: Comparison, trials: list[dict[str, Any]], out: Path) -> None:
    """The figure of each estimate with its band over the first `FIGURE_RUNS` runs of the
    first trial of repetition 0 of each truth (a behavior the operator would trust, a
    borderline one, one it will not trust; those the repetition has), the truth beside the
    probability estimates."""
    from trustcli.render_estimators import render_sessions

    first = [t for t in trials if t["repetition"] == 0]
    panels = []
    for kind in (TRUSTED, BORDERLINE, NOT_TRUSTED):
        trial = next((t for t in first if t["truth"]["class"] == kind), None)
        if trial is not None:
            series = session_assessments(comparison, trial, FIGURE_RUNS)
            decided = {n: trial["estimators"][n]["runs"] for n in series}
            panels.append((trial, series, decided))
    render_sessions(
        panels,
        out,
        title=f"{comparison.spec.name}: each estimate over one behavior's runs, the first"
        f" trial of each truth in repetition 0 (seed {comparison.spec.seed})",
    )
