"""The evaluation's table as text, cell by cell, from results.json: the rows and headers that
the terminal (trustcli.report, rich) and report.md (trustcli.evaluation.report_md) both show."""

from __future__ import annotations

#: Below this many repetitions a t interval says nothing (two give t = 12.7 × the SEM).
MIN_REPETITIONS_FOR_INTERVALS = 3


def format_metric(entry, percent=True, style="range", intervals=True) -> str:
    """A metric: mean, and its interval as [low–high] or ± half-width (when meaningful)."""
    if entry["mean"] is None:
        return "—"
    unit = "%" if percent else ""
    mean = f"{entry['mean']:.1f}{unit}"
    if not intervals:
        return mean
    if style == "pm":
        below, above = entry["mean"] - entry["ci_low"], entry["ci_high"] - entry["mean"]
        if abs(below - above) < 0.05:
            return f"{mean} ±{above:.1f}"
        return f"{mean} +{above:.1f}/−{below:.1f}"  # clipped at the metric's bound
    return f"{mean} [{entry['ci_low']:.1f}–{entry['ci_high']:.1f}]"


def _p(entry) -> str:
    p = entry.get("p_vs_baseline")
    return "—" if p is None else ("<0.001" if p < 0.001 else f"{p:.3f}")


def _reference(results: dict, row: dict) -> str:
    """The reference figures the experiment file declares for this variant's base, or —.

    The paper reports its best selectors, so Random (which it ranks below them) gets none,
    nor do the variants beyond the paper (a fallback).
    """
    figures = (results["experiment"].get("reference") or {}).get(row["feedback_base"] or "")
    if not figures or row["selector"] == "random" or row.get("fallback"):
        return "—"
    return f"{figures['most_common']:.0f} / {figures['matched_one']:.0f}"


def evaluation_rows(results: dict, style: str = "range") -> list[list[str]]:
    """Rows of the evaluation table: variant, the three metrics, p vs Baseline, no candidate,
    and the reference figures when the experiment declares them."""
    intervals = len(results["repetitions"]) >= MIN_REPETITIONS_FOR_INTERVALS
    rows = []
    for r in results["variants"]:
        row = [
            r["name"],
            format_metric(r["most_common"], style=style, intervals=intervals),
            format_metric(r["most_common_strict"], style=style, intervals=intervals)
            if "most_common_strict" in r
            else "—",
            format_metric(r["matched_one"], style=style, intervals=intervals),
            format_metric(r["mean_rank"], percent=False, style=style, intervals=intervals),
            _p(r["most_common"]),
            f"{r['no_candidates']['mean']:.1f}%" if r["no_candidates"]["mean"] is not None else "—",
        ]
        if has_reference(results):
            row.append(_reference(results, r))
        rows.append(row)
    return rows


def has_reference(results: dict) -> bool:
    return bool(results["experiment"].get("reference"))


def evaluation_headers(results: dict) -> list[str]:
    headers = [
        "variant",
        "Most Common",
        "Most Common\nstrict",
        "Matched One",
        "Mean Rank",
        "p vs Baseline\n(Most Common)",
        "no\ncandidate",
    ]
    if has_reference(results):
        headers.append("reference %\nMC / M1")
    return headers


def interval_note(results: dict, style: str) -> str:
    n = len(results["repetitions"])
    if n < MIN_REPETITIONS_FOR_INTERVALS:
        return (
            f"Means of {n} repetition{'s' if n != 1 else ''}: intervals are not meaningful"
            f" with fewer than {MIN_REPETITIONS_FOR_INTERVALS}"
        )
    return "Means across repetitions " + (
        "[95% interval]" if style == "range" else "± half the 95% interval (+/− where clipped)"
    )


#: The paper's definition of Most Common (Floyd & Aha, §5.2), word for word.
PAPER_MOST_COMMON = (
    "“The percentage of trials where the robot’s explanation matched with the most common"
    " piece of feedback provided by the operator.” (Floyd & Aha, §5.2)"
)


def legend(results: dict) -> list[tuple[str, str]]:
    """(term, what it means) for every column of the table and every comparator and Baseline
    the results hold: the legend under the terminal's table and in report.md."""
    from trustcli.evaluation.comparators import CEILINGS
    from trustcli.evaluation.experiment import BASELINE, MAJORITY

    names = {r["name"] for r in results["variants"]}
    fit = results["experiment"].get("comparators")
    campaign = (
        f"fitted on the comparators' own campaign ({fit['trials']:,} trials, seed {fit['seed']};"
        " never the evaluation's trials)"
        if fit
        else ""
    )
    entries = [
        (
            "Most Common",
            "% of scored trials whose explanation is the type the operator gave most often;"
            " when types tie for most, any of them counts (lenient).",
        ),
        (
            "Most Common strict",
            "the same, but only a unique most common type counts: a tie for most is a miss.",
        ),
        (
            "lenient, strict",
            "both readings are this project's: the paper defines Most Common as "
            + PAPER_MOST_COMMON
            + " and does not say what a tie for most scores (docs/evaluation.md, Scoring).",
        ),
        ("Matched One", "% of scored trials whose explanation is among the types given at all."),
        (
            "Mean Rank",
            "mean rank of the explanation among the trial's types ranked by count (ties share"
            " a rank); not given, or no explanation: list size + 1. 1 is best.",
        ),
        ("p vs Baseline", "paired t-test over repetitions against Baseline, on Most Common."),
        (
            "no candidate",
            "% of scored trials in which Algorithm 1 found no feedback relationship with the"
            " adaptation's R: no explanation, scored a miss (rank list size + 1).",
        ),
    ]
    if MAJORITY in names:
        entries.append(
            (
                MAJORITY,
                "always the one type most often a trial's most common feedback, " + campaign,
            )
        )
    what = {
        "most_common": "Most Common (lenient)",
        "most_common_strict": "strict Most Common",
        "matched_one": "Matched One",
    }
    for name, metric in CEILINGS.items():
        if name in names:
            entries.append(
                (
                    name,
                    f"for each R, the type that scored best on {what[metric]} there, "
                    + campaign
                    + f": the best any explanation that sees only R can do on {what[metric]},"
                    " as estimated by that campaign (an R it never saw: its best single type).",
                )
            )
    if BASELINE in names:
        entries.append(
            (
                BASELINE,
                "a feedback type uniformly at random: the paper's Baseline (not the Random"
                " selector).",
            )
        )
    if has_reference(results):
        entries.append(
            (
                "reference",
                "the figures the experiment file declares (the paper's, on eBotworks), for"
                " comparison only.",
            )
        )
    return entries


def above_ceilings(results: dict) -> list[str]:
    """For each ceiling that an R-only variant's mean passes on the ceiling's own metric, one
    sentence naming them, each with the paired difference's 95% interval across repetitions
    and whether that is within the repetitions' chance; then one saying why a fitted ceiling
    can be passed at all. Empty when none is passed."""
    from trustcli.evaluation.comparators import CEILINGS
    from trustcli.evaluation.experiment import CONTEXT
    from trustcli.evaluation.stats import interval

    rows = {r["name"]: r for r in results["variants"]}
    enough = len(results["repetitions"]) >= MIN_REPETITIONS_FOR_INTERVALS
    labels = {
        "most_common": "Most Common",
        "most_common_strict": "Most Common strict",
        "matched_one": "Matched One",
    }
    lines = []
    for ceiling, metric in CEILINGS.items():
        bound = rows.get(ceiling, {}).get(metric)
        if bound is None or bound["mean"] is None:
            continue
        above: dict[tuple, list[str]] = {}  # identical figures (a base's selectors) together
        for row in results["variants"]:
            entry = row.get(metric)
            # the context-aware variant sees more than R: no R-only ceiling bounds it
            if row["name"] == ceiling or row["selector"] == CONTEXT or not entry:
                continue
            if entry["mean"] is not None and entry["mean"] > bound["mean"]:
                # a base's selectors alike are told once; a variant of no base (a
                # comparator, Baseline) only ever by its own name
                base = row["feedback_base"]
                key = (base, row["name"] if base is None else None, tuple(entry["per_repetition"]))
                above.setdefault(key, []).append(row["name"])
        if not above:
            continue
        parts, beyond = [], False
        for (base, _, values), names in above.items():
            name = f"{base}/* ({len(names)} selectors alike)" if len(names) > 1 else names[0]
            part = f"{name} +{sum(values) / len(values) - bound['mean']:.1f}"
            if enough and len(values) == len(bound["per_repetition"]):
                d = interval([a - b for a, b in zip(values, bound["per_repetition"], strict=True)])
                part += f" [{d.low:+.1f}, {d.high:+.1f}]"
                beyond = beyond or d.low > 0.0
            parts.append(part)
        line = (
            f"Above {ceiling} on {labels[metric]} ({format_metric(bound, intervals=enough)}):"
            f" {'; '.join(parts)} points"
        )
        if enough:
            line += " (paired difference, 95% interval): " + (
                "one or more beyond the repetitions' chance, so for some R the fitting"
                " campaign's best type is not the best on these trials"
                if beyond
                else "all within the repetitions' chance"
            )
        lines.append(line + ".")
    if lines:
        fit = results["experiment"].get("comparators") or {}
        lines.append(
            f"A ceiling is the best R-only choice on its own campaign ({fit.get('trials', '?')}"
            " trials): an estimate of the bound on these trials, which an R-only variant can"
            " pass by the chance differences between the two campaigns."
        )
    return lines
