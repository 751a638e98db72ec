"""report.md, an evaluation's summary for people: its tables in Markdown, from results.json."""

from __future__ import annotations

from pathlib import Path

from trustcli.evaluation.table import (
    evaluation_headers,
    evaluation_rows,
    format_metric,
    interval_note,
)
from trustcli.files.write import write_atomic


def write_report(results: dict, out: Path, fmt: str = "png") -> None:
    """The evaluation's pictures (fig1, fig2, fig3 in `fmt`) and report.md, into `out`."""
    from trustcli.render import render_evaluation

    render_evaluation(results, out, fmt)
    write_atomic(out / "report.md", evaluation_markdown(results, fmt))


def evaluation_markdown(results: dict, fmt: str = "png") -> str:
    """report.md: the table, and what was run."""
    reps = results["repetitions"]
    lines = [
        f"# Evaluation: {results['experiment']['name']}",
        "",
        f"{len(reps)} repetitions × {results['trials_per_repetition']} trials started"
        f" (seed {results['seed']}); {sum(r['scored'] for r in reps)} untrustworthy"
        f" trials scored, {sum(r['trustworthy'] for r in reps)} trustworthy and"
        f" {sum(r['undecided'] for r in reps)} undecided set aside.",
        "",
        interval_note(results, "range") + ".",
        "",
        "| " + " | ".join(h.replace("\n", " ") for h in evaluation_headers(results)) + " |",
        "|" + "---|" * len(evaluation_headers(results)),
    ]
    lines += ["| " + " | ".join(row) + " |" for row in evaluation_rows(results)]
    lines += [
        "",
        "Most Common and Matched One in % of scored trials; p from a paired t-test"
        " over repetitions.",
        "",
        f"![fig1](fig1.{fmt}) ![fig2](fig2.{fmt})",
        "",
    ]
    lines += strict_markdown(results)
    return "\n".join(lines)


def strict_markdown(results: dict) -> list[str]:
    """report.md's second table: Most Common lenient and strict side by side, every variant,
    with what it is (base, selector, fallback) and, for the comparators, how they were fitted."""
    headers = ["variant", "base", "selector", "Most Common", "Most Common, strict", "Matched One"]
    lines = [
        "## Most Common, lenient and strict",
        "",
        "Lenient: the explanation is one of the trial's most common types (a tie for most"
        " counts); strict: it is the unique most common one.",
        "",
        "| " + " | ".join(headers) + " |",
        "|" + "---|" * len(headers),
    ]
    for r in results["variants"]:
        selector = r["selector"] + (f" + {r['fallback']}" if r.get("fallback") else "")
        cells = [
            r["name"],
            r["feedback_base"] or "—",
            selector,
            format_metric(r["most_common"]),
            format_metric(r["most_common_strict"]) if "most_common_strict" in r else "—",
            format_metric(r["matched_one"]),
        ]
        lines.append("| " + " | ".join(cells) + " |")
    fit = results["experiment"].get("comparators")
    if fit:
        lines += [
            "",
            f"`majority` and `ceiling` are fitted on {fit['trials']} trials of their own"
            f" campaign (seed {fit['seed']}), not on the evaluation's.",
        ]
    if any(r.get("feedback_pieces") for r in results["variants"]):
        lines += ["", "![fig3](fig3.png)"]
    return [*lines, ""]
