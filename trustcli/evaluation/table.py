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
