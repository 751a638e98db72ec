"""The estimator comparison's tables as text cells, for the terminal (`report_estimators`)
and report.md (`report_md.comparison_markdown`): as `table` is for an experiment's."""

from __future__ import annotations

from typing import Any

from trustcli.evaluation.table import MIN_REPETITIONS_FOR_INTERVALS

#: The legend's last sentence, on the intervals.
INTERVALS = (
    "[low, high]: 95% t interval across repetitions; Δ: the paired difference from"
    " inverse-trust on the same trials."
)

#: The comparison's columns: (key in a row, heading, unit).
DECISION_COLUMNS = (
    ("runs_to_leave", "runs to leave", ""),
    ("left_not_trusted", "not-trusted left", "%"),
    ("kept_not_trusted", "not-trusted kept", "%"),
    ("left_trusted", "trusted left", "%"),
    ("runs_to_keep", "runs to keep", ""),
    ("undecided", "undecided", "%"),
)
LEGEND = (
    "B: a trial's random initial behavior. not-trusted / trusted: the operator's own"
    " probability q_B that a command with B is interrupted or fails is above / below 1/2 (its"
    " 95% interval wholly so; borderline behaviors are in neither). runs to leave: runs until"
    " the estimator said untrustworthy, over the not-trusted B it left. not-trusted left /"
    " kept: the share of those B it judged untrustworthy / trustworthy. trusted left: of"
    " the trusted B, the share it judged untrustworthy (an adaptation the operator did not"
    " need). runs to keep: runs until it said trustworthy, over the trusted B it kept."
    " undecided: trials still undecided at max_runs. MC / MO: Most Common (lenient) and"
    " Matched One of the explanation of the adaptation, % of the adapted trials."
    " " + INTERVALS
)


#: The feedback bases whose highest-count variant the tables show (all of them when the
#: protocol has neither); every variant is in results.json.
SHOWN_BASES = ("expert", "learned")


def shown_variants(results: dict[str, Any]) -> list[str]:
    """The explanation variants a table shows: the highest-count variant of the expert and
    learned bases (of every base, when it has neither), and the baseline."""
    names = results["variants"]
    bases: dict[str, list[str]] = {}
    for name in names:
        if "/" in name:
            bases.setdefault(name.split("/")[0], []).append(name)
    picked = [b for b in SHOWN_BASES if b in bases] or list(bases)
    chosen = [
        next((v for v in bases[b] if v.endswith("/highest-count")), bases[b][0]) for b in picked
    ]
    return chosen + [n for n in names if n == "baseline"]


def cell(entry: dict | None, newline: str, intervals: bool = True) -> str:
    """mean [low, high], and on a line of its own the paired Δ from inverse-trust; the means
    alone when there are too few repetitions for an interval to say anything."""
    if not entry or entry.get("mean") is None:
        return "–"
    text = f"{entry['mean']:.1f}"
    if intervals:
        text += f" [{entry['ci_low']:.1f}, {entry['ci_high']:.1f}]"
    d = entry.get("vs_inverse_trust")
    if d and d.get("mean") is not None:
        text += f"{newline}Δ {d['mean']:+.1f}"
        if intervals:
            text += f" [{d['ci_low']:+.1f}, {d['ci_high']:+.1f}]"
    return text


def intervals_shown(results: dict[str, Any]) -> bool:
    """Whether the comparison has repetitions enough for its intervals to be shown (as an
    experiment's table decides: `MIN_REPETITIONS_FOR_INTERVALS`)."""
    return len(results["repetitions"]) >= MIN_REPETITIONS_FOR_INTERVALS


def legend_text(results: dict[str, Any]) -> str:
    """LEGEND, its last sentence saying why there are no intervals when there are none."""
    if intervals_shown(results):
        return LEGEND
    n = len(results["repetitions"])
    return LEGEND.replace(
        INTERVALS,
        f"Means of {n} repetition{'s' if n != 1 else ''}: intervals are not meaningful with"
        f" fewer than {MIN_REPETITIONS_FOR_INTERVALS}; Δ: the paired difference from"
        " inverse-trust on the same trials.",
    )


def table_rows(
    results: dict[str, Any], newline: str = "\n"
) -> tuple[tuple[list[str], list[list[str]]], tuple[list[str], list[list[str]]]]:
    """The comparison's two tables as text cells, (headings, rows) each, a row per
    (estimator, operator): the decisions, then the explanation metrics."""
    variants = shown_variants(results)
    first = ["estimator", "operator"]
    decisions = [*first, "B not-trusted / trusted / borderline"]
    decisions += [h + (f" ({u})" if u else "") for _, h, u in DECISION_COLUMNS]
    explanations = list(first)
    for v in variants:
        explanations += [f"{v} MC (%)", f"{v} MO (%)"]
    decided, explained = [], []
    intervals = intervals_shown(results)
    for row in results["rows"]:
        cells = [row["estimator"], row["operator"]]
        counts = f"{row['not_trusted']} / {row['trusted']} / {row['borderline']}"
        figures = (cell(row[key], newline, intervals) for key, _, _ in DECISION_COLUMNS)
        decided.append([*cells, counts, *figures])
        metrics = []
        for v in variants:
            metrics += [
                cell(row.get(f"{v}.most_common"), newline, intervals),
                cell(row.get(f"{v}.matched_one"), newline, intervals),
            ]
        explained.append([*cells, *metrics])
    return (decisions, decided), (explanations, explained)


def heading(results: dict[str, Any]) -> str:
    """What was run, in one line: the comparison, its trials and repetitions, its seeds."""
    spec = results["comparison"]
    return (
        f"{spec['name']}: {results['trials_per_repetition']} trials × {len(results['repetitions'])}"
        f" repetitions, seed {results['seed']}, truth seed {results['truth_seed']}"
        f" ({spec['truth']['runs']} silent runs per behavior)"
    )
