"""An estimator comparison's figures (`evaluation.estimators`): each estimator's decisions
and explanations per repetition, and their means with 95% intervals across repetitions, as
`evaluation.summary` is for an experiment; `comparison_results` is its results.json."""

from __future__ import annotations

import json
import math
from typing import Any

from trustcli.core.estimators import DEFAULT_ESTIMATOR
from trustcli.evaluation.estimators import (
    DECISION_METRICS,
    EXPLANATION_METRICS,
    NOT_TRUSTED,
    TRUSTED,
    Comparison,
)
from trustcli.evaluation.stats import interval
from trustcli.evaluation.summary import repetition_metrics
from trustcli.evaluation.trials import UNTRUSTWORTHY_TRIAL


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
