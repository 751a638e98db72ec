"""Terminal and Markdown output of the trust estimators: a running estimate (`trust simulate
--trust --estimator …`) and the estimator comparison's table (`trust evaluate` of a file of
kind estimator-comparison)."""

from __future__ import annotations

from typing import Any

from rich.table import Table
from rich.text import Text

from trustcli.evaluation.table import MIN_REPETITIONS_FOR_INTERVALS
from trustcli.report import _console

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


def print_estimates(assessments, estimator) -> None:
    """The running estimate of any estimator: the first runs, where it first reached each
    verdict, and the last run, each with its band where it has one."""
    console = _console()
    parameters = ", ".join(f"{k} = {v:g}" for k, v in estimator.describe().items() if k != "name")
    table = Table(title=f"{estimator.name} ({parameters})", title_justify="left")
    table.add_column("after run", justify="right")
    table.add_column("estimate", justify="right")
    table.add_column("band", justify="right")
    table.add_column("verdict")
    first: dict[str, int] = {}
    for k, a in enumerate(assessments):
        if a.verdict != "undecided" and a.verdict not in first:
            first[a.verdict] = k
    shown = {*first.values(), *range(min(5, len(assessments))), len(assessments) - 1}
    previous = -1
    for k in sorted(shown):
        if k > previous + 1:
            table.add_row("…", "", "", "")
        a = assessments[k]
        band = "" if a.band is None else f"[{a.band[0]:.3f}, {a.band[1]:.3f}]"
        note = " (first)" if first.get(a.verdict) == k else ""
        table.add_row(str(k), f"{a.estimate:.4g}", band, a.verdict + note)
        previous = k
    console.print(table)
    if "untrustworthy" in first:
        said = f"A trust-guided agent would have adapted after run {first['untrustworthy']}."
    elif "trustworthy" in first:
        said = (
            "A trust-guided agent would have judged this behavior trustworthy after run"
            f" {first['trustworthy']}."
        )
    else:
        return
    console.print(Text(said, style="dim"))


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


def _cell(entry: dict | None, newline: str, intervals: bool = True) -> str:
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


def _intervals(results: dict[str, Any]) -> bool:
    """Whether the comparison has repetitions enough for its intervals to be shown (as an
    experiment's table decides: `MIN_REPETITIONS_FOR_INTERVALS`)."""
    return len(results["repetitions"]) >= MIN_REPETITIONS_FOR_INTERVALS


def _legend(results: dict[str, Any]) -> str:
    """LEGEND, its last sentence saying why there are no intervals when there are none."""
    if _intervals(results):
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
    intervals = _intervals(results)
    for row in results["rows"]:
        cells = [row["estimator"], row["operator"]]
        counts = f"{row['not_trusted']} / {row['trusted']} / {row['borderline']}"
        figures = (_cell(row[key], newline, intervals) for key, _, _ in DECISION_COLUMNS)
        decided.append([*cells, counts, *figures])
        metrics = []
        for v in variants:
            metrics += [
                _cell(row.get(f"{v}.most_common"), newline, intervals),
                _cell(row.get(f"{v}.matched_one"), newline, intervals),
            ]
        explained.append([*cells, *metrics])
    return (decisions, decided), (explanations, explained)


def _command(results: dict[str, Any]) -> str:
    spec = results["comparison"]
    return (
        f"{spec['name']}: {results['trials_per_repetition']} trials × {len(results['repetitions'])}"
        f" repetitions, seed {results['seed']}, truth seed {results['truth_seed']}"
        f" ({spec['truth']['runs']} silent runs per behavior)"
    )


def print_comparison(results: dict[str, Any], out, figure: bool = True) -> None:
    """The comparison's table (one line per estimator and operator), its legend, and where
    the files are (`figure`: whether estimates.* was drawn)."""
    console = _console()
    for n, (headings, rows) in enumerate(table_rows(results)):
        table = Table(title=_command(results) if n == 0 else None, title_justify="left")
        for h in headings:
            table.add_column(h, overflow="fold")
        for cells in rows:
            table.add_row(*cells)
        console.print(table)
    console.print(Text(_legend(results), style="dim"))
    drawn = ", estimates.*" if figure else ""
    console.print(f"→ {out}/results.json, trials.jsonl, report.md{drawn}")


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
        _command(results) + ".",
        "",
        "Estimators: "
        + "; ".join(
            f"`{n}` ({', '.join(f'{k} = {v}' for k, v in d.items() if k != 'name')})"
            for n, d in results["estimators"].items()
        )
        + ".",
        "",
        *tables,
        _legend(results),
        "",
        *([f"![each estimate over one behavior's runs]({figure})", ""] if figure else []),
    ]
    return "\n".join(lines)
