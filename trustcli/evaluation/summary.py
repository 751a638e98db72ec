"""An experiment's figures: per repetition (each variant's metrics, overall and per operator),
then across repetitions the means, 95% intervals and paired t-tests of results.json."""

from __future__ import annotations

from collections import Counter
from typing import Any

from trustcli.evaluation.experiment import BASELINE, Experiment
from trustcli.evaluation.stats import intervals, paired_ps
from trustcli.evaluation.trials import UNTRUSTWORTHY_TRIAL

METRICS = ("most_common", "most_common_strict", "matched_one", "mean_rank")
#: The range of each metric, to which its intervals are clipped: Most Common and Matched One
#: in % of trials; Mean Rank from 1 to (number of feedback types + 1), set per experiment.
RANGES = {
    "most_common": (0.0, 100.0),
    "most_common_strict": (0.0, 100.0),
    "matched_one": (0.0, 100.0),
    "no_candidates": (0.0, 100.0),
}


#: The fields of a trial's score whose sums a tally keeps per variant (and "explained",
#: counted where it is None: no candidate).
_SUMMED = ("most_common", "most_common_strict", "matched_one", "rank")


def tally(trials: list[dict[str, Any]], variants) -> Counter:
    """Integer counts of some of one repetition's trials, from which `metrics` makes its
    figures: trials and their outcomes, trials per operator ("trials of", operator), scored
    trials overall and per operator ("scored of", None or operator), and per variant the sums
    of their scores ("sum", None or operator, variant, field). Integers, so that the
    tallies of a repetition's parts add up (`Counter.update`) to the whole's in any grouping,
    exactly: each worker tallies the trials it ran."""
    counts: Counter = Counter()
    names = [v.name for v in variants]
    for t in trials:
        operator = t["operator"]
        counts["trials"] += 1
        counts["trials of", operator] += 1
        outcome = t["outcome"]
        if outcome != UNTRUSTWORTHY_TRIAL:
            counts[outcome] += 1
            continue
        counts["scored"] += 1
        scores = t["scores"]
        for scope in (None, operator):
            counts["scored of", scope] += 1
            for name in names:
                x = scores[name]
                for field in _SUMMED:
                    counts["sum", scope, name, field] += x[field]
                counts["sum", scope, name, "explained"] += x["explained"] is None
    return counts


def metrics(counts: Counter, variants) -> dict[str, Any]:
    """One repetition's figures from its tally: per variant, overall and per operator."""

    def figures(scope):
        n = counts["scored of", scope]
        out = {}
        for v in variants:

            def share(field, name=v.name):
                return 100.0 * counts["sum", scope, name, field] / n if n else None

            out[v.name] = {
                "most_common": share("most_common"),
                "most_common_strict": share("most_common_strict"),
                "matched_one": share("matched_one"),
                "mean_rank": counts["sum", scope, v.name, "rank"] / n if n else None,
                "no_candidates": share("explained"),
            }
        return out

    operators = sorted(k[1] for k in counts if isinstance(k, tuple) and k[0] == "trials of")
    return {
        "trials": counts["trials"],
        "scored": counts["scored"],
        "trustworthy": counts["trustworthy"],
        "undecided": counts["undecided"],
        "overall": figures(None),
        "by_operator": {op: figures(op) for op in operators},
    }


def repetition_metrics(trials: list[dict[str, Any]], variants) -> dict[str, Any]:
    """One repetition's figures: per variant, overall and per operator."""
    return metrics(tally(trials, variants), variants)


def summarise(experiment: Experiment, repetitions: list[dict[str, Any]]) -> dict[str, Any]:
    """Means, intervals and p-values across repetitions: the content of results.json.

    Every series is gathered first and its statistics made in two calls (`stats.intervals`,
    `stats.paired_ps`), the same numbers as one call each, in a hundredth of the time."""
    variants = experiment.variants
    summarised = (*METRICS, "no_candidates")

    def series(name, metric, scope=None):
        values = []
        for rep in repetitions:
            figures = rep["overall"] if scope is None else rep["by_operator"].get(scope, {})
            value = figures.get(name, {}).get(metric)
            if value is not None:
                values.append(value)
        return values

    overall = {(v.name, metric): series(v.name, metric) for v in variants for metric in summarised}
    with_values = [key for key, values in overall.items() if values]
    found = dict(zip(with_values, intervals([overall[key] for key in with_values]), strict=True))
    # p against the baseline (an experiment may have none: `baseline: false`), per variant
    # and metric; then between a base's selectors
    baseline = {metric: series(BASELINE, metric) for metric in METRICS}
    tests = [
        (v.name, metric)
        for v in variants
        for metric in METRICS
        if v.name != BASELINE and len(baseline[metric]) == len(overall[v.name, metric])
    ]
    pairs = []
    for base in experiment.feedback_bases:
        names = [v.name for v in variants if v.feedback_base == base]
        for i, a in enumerate(names):
            pairs += [(a, b, metric) for b in names[i + 1 :] for metric in METRICS]
    ps = paired_ps(
        [(overall[name, metric], baseline[metric]) for name, metric in tests]
        + [(overall[a, metric], overall[b, metric]) for a, b, metric in pairs]
    )
    against_baseline = dict(zip(tests, ps[: len(tests)], strict=True))

    categories = len(experiment.patrol.scenario.vocabulary.categories)
    ranges = {**RANGES, "mean_rank": (1.0, categories + 1.0)}
    rows = []
    for v in variants:
        row: dict[str, Any] = {
            "name": v.name,
            "feedback_base": v.feedback_base,
            "selector": v.selector,
        }
        if v.fallback is not None:
            row["fallback"] = v.fallback
        if v.feedback_base in experiment.feedback_bases:
            row["feedback_pieces"] = feedback_pieces(experiment.feedback_bases[v.feedback_base])
        for metric in summarised:
            i = found.get((v.name, metric))
            low, high = ranges[metric]
            entry = {
                "mean": None if i is None else round(i.mean, 6),
                # the t interval of a few repetitions can pass the metric's bounds
                "ci_low": None if i is None else round(max(i.low, low), 6),
                "ci_high": None if i is None else round(min(i.high, high), 6),
                "per_repetition": [round(x, 6) for x in overall[v.name, metric]],
            }
            if metric in METRICS:
                p = against_baseline.get((v.name, metric))
                entry["p_vs_baseline"] = None if p is None else float(f"{p:.6g}")
            row[metric] = entry
        row["by_operator"] = {
            op: {metric: _mean(series(v.name, metric, op)) for metric in summarised}
            for op in experiment.spec.operators
        }
        rows.append(row)
    comparisons = [
        {"a": a, "b": b, "metric": metric, "p": None if p is None else float(f"{p:.6g}")}
        for (a, b, metric), p in zip(pairs, ps[len(tests) :], strict=True)
    ]
    return {"variants": rows, "selector_comparisons": comparisons}


def feedback_pieces(base) -> int:
    """The pieces of feedback a base holds, Σ cnt (for a learned base: what it learned from)."""
    return sum(fr.count for fr in base)


def _mean(values):
    return None if not values else round(sum(values) / len(values), 6)
