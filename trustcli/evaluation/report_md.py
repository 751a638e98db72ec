"""report.md, an evaluation's summary for people: its tables in Markdown, from results.json
(an experiment's, `evaluation_markdown`; an estimator comparison's, `comparison_markdown`)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from trustcli.evaluation.comparison_table import heading, legend_text, table_rows
from trustcli.evaluation.table import (
    above_ceilings,
    evaluation_headers,
    evaluation_rows,
    format_metric,
    interval_note,
    legend,
)
from trustcli.files.preconditions import PICTURE_FORMATS
from trustcli.files.write import write_atomic

#: Every name an evaluation's figures may have in OUT (fig3 only with a budget curve), in
#: every picture format.
FIGURES = tuple(f"fig{n}.{fmt}" for n in (1, 2, 3) for fmt in PICTURE_FORMATS)


def write_report(results: dict, out: Path, fmt: str = "png", options=None) -> list[Path]:
    """The evaluation's pictures (fig1, fig2 and, when there is a budget curve, fig3, in
    `fmt`, drawn as `options` say: trustcli.evaluation.figures.FigureOptions) and report.md,
    which links exactly those, into `out`, from `results` (what `run_experiment` returned, or
    results.json read back). Returns the pictures written: none for `fmt` "none"
    (matplotlib is then not even imported)."""
    if fmt == "none":
        drawn = []
    else:
        from trustcli.render import render_evaluation

        drawn = render_evaluation(results, out, fmt, options)
    write_atomic(out / "report.md", evaluation_markdown(results, [p.name for p in drawn]))
    return drawn


def evaluation_markdown(results: dict, figures: list[str] = ()) -> str:
    """report.md: the table, what its columns mean, and what was run; `figures`: the file
    names of the pictures drawn beside it (fig3.* goes with the second table)."""
    budget = [f for f in figures if f.startswith("fig3.")]
    main = [f for f in figures if f not in budget]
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
    ]
    above = above_ceilings(results)
    if above:
        lines += ["**Above a ceiling.**", "", *(f"- {line}" for line in above[:-1]), ""]
        lines += [above[-1], ""]
    lines += legend_markdown(results)
    if main:
        lines += [" ".join(f"![{Path(f).stem}]({f})" for f in main), ""]
    lines += strict_markdown(results, budget)
    return "\n".join(lines)


def legend_markdown(results: dict) -> list[str]:
    """What each column and each comparator means, as a definition list in Markdown."""
    return [
        "**What the columns mean.**",
        "",
        *(f"- **{term}**: {meaning}" for term, meaning in legend(results)),
        "",
    ]


def strict_markdown(results: dict, budget: list[str] = ()) -> list[str]:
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
            f"`majority` and the ceilings are fitted on {fit['trials']} trials of their own"
            f" campaign (seed {fit['seed']}), not on the evaluation's.",
        ]
    lines += [f"\n![{Path(f).stem}]({f})" for f in budget]
    return [*lines, ""]


def comparison_markdown(results: dict[str, Any], figure: str | None) -> str:
    """report.md of a comparison: what was run, the table, its legend and the figure (None:
    none was drawn)."""
    tables = []
    for headings, rows in table_rows(results, newline="<br>"):
        tables += [
            "| " + " | ".join(headings) + " |",
            "|" + "---|" * len(headings),
            *("| " + " | ".join(cells) + " |" for cells in rows),
            "",
        ]
    lines = [
        f"# Trust estimators compared: {results['comparison']['name']}",
        "",
        heading(results) + ".",
        "",
        "Estimators: "
        + "; ".join(
            f"`{n}` ({', '.join(f'{k} = {v}' for k, v in d.items() if k != 'name')})"
            for n, d in results["estimators"].items()
        )
        + ".",
        "",
        *tables,
        legend_text(results),
        "",
        *([f"![each estimate over one behavior's runs]({figure})", ""] if figure else []),
    ]
    return "\n".join(lines)
