"""An experiment's figures: per repetition (each variant's metrics, overall and per operator),
then across repetitions the means, 95% intervals and paired t-tests of results.json."""

from __future__ import annotations

from typing import Any

from trustcli.evaluation.experiment import BASELINE, Experiment
from trustcli.evaluation.stats import interval, paired_p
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


def repetition_metrics(trials: list[dict[str, Any]], variants) -> dict[str, Any]:
    """One repetition's figures: per variant, overall and per operator."""
    scored = [t for t in trials if t["outcome"] == UNTRUSTWORTHY_TRIAL]
    operators = sorted({t["operator"] for t in trials})

    def figures(subset):
        out = {}
        for v in variants:
            s = [t["scores"][v.name] for t in subset]
            n = len(s)
            out[v.name] = {
                "most_common": 100.0 * sum(x["most_common"] for x in s) / n if n else None,
                "most_common_strict": 100.0 * sum(x["most_common_strict"] for x in s) / n
                if n
                else None,
                "matched_one": 100.0 * sum(x["matched_one"] for x in s) / n if n else None,
                "mean_rank": sum(x["rank"] for x in s) / n if n else None,
                "no_candidates": 100.0 * sum(x["explained"] is None for x in s) / n if n else None,
            }
        return out

    return {
        "trials": len(trials),
        "scored": len(scored),
        "trustworthy": sum(t["outcome"] == "trustworthy" for t in trials),
        "undecided": sum(t["outcome"] == "undecided" for t in trials),
        "overall": figures(scored),
        "by_operator": {
            op: figures([t for t in scored if t["operator"] == op]) for op in operators
        },
    }


def summarise(experiment: Experiment, repetitions: list[dict[str, Any]]) -> dict[str, Any]:
    """Means, intervals and p-values across repetitions: the content of results.json."""
    variants = experiment.variants
    rows = []

    def series(name, metric, scope=None):
        values = []
        for rep in repetitions:
            figures = rep["overall"] if scope is None else rep["by_operator"].get(scope, {})
            value = figures.get(name, {}).get(metric)
            if value is not None:
                values.append(value)
        return values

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
        categories = len(experiment.patrol.scenario.vocabulary.categories)
        ranges = {**RANGES, "mean_rank": (1.0, categories + 1.0)}
        for metric in (*METRICS, "no_candidates"):
            values = series(v.name, metric)
            i = interval(values) if values else None
            low, high = ranges[metric]
            entry = {
                "mean": None if i is None else round(i.mean, 6),
                # the t interval of a few repetitions can pass the metric's bounds
                "ci_low": None if i is None else round(max(i.low, low), 6),
                "ci_high": None if i is None else round(min(i.high, high), 6),
                "per_repetition": [round(x, 6) for x in values],
            }
            if metric in METRICS:
                baseline = series(BASELINE, metric)
                p = (
                    None
                    if v.name == BASELINE or len(baseline) != len(values)
                    else paired_p(values, baseline)
                )
                entry["p_vs_baseline"] = None if p is None else float(f"{p:.6g}")
            row[metric] = entry
        row["by_operator"] = {
            op: {
                metric: _mean(series(v.name, metric, op)) for metric in (*METRICS, "no_candidates")
            }
            for op in experiment.spec.operators
        }
        rows.append(row)
    comparisons = []
    for base in experiment.feedback_bases:
        names = [v.name for v in variants if v.feedback_base == base]
        for i, a in enumerate(names):
            for b in names[i + 1 :]:
                for metric in METRICS:
                    p = paired_p(series(a, metric), series(b, metric))
                    comparisons.append(
                        {
                            "a": a,
                            "b": b,
                            "metric": metric,
                            "p": None if p is None else float(f"{p:.6g}"),
                        }
                    )
    return {"variants": rows, "selector_comparisons": comparisons}


def feedback_pieces(base) -> int:
    """The pieces of feedback a base holds, Σ cnt (for a learned base: what it learned from)."""
    return sum(fr.count for fr in base)


def _mean(values):
    return None if not values else round(sum(values) / len(values), 6)
