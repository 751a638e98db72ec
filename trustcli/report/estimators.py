"""Terminal output of the trust estimators: a running estimate (`trust simulate --trust
--estimator …`) and the estimator comparison's table (`trust evaluate` of a file of kind
estimator-comparison; its cells are `evaluation.comparison_table`'s, as report.md's are)."""

from __future__ import annotations

from typing import Any

from rich.table import Table
from rich.text import Text

from trustcli.evaluation.comparison_table import heading, legend_text, table_rows
from trustcli.report import make_console


def print_estimates(assessments, estimator) -> None:
    """The running estimate of any estimator: the first runs, where it first reached each
    verdict, and the last run, each with its band where it has one."""
    console = make_console()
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


def print_comparison(results: dict[str, Any], out, figure: bool = True) -> None:
    """The comparison's table (one line per estimator and operator), its legend, and where
    the files are (`figure`: whether estimates.* was drawn)."""
    console = make_console()
    for n, (headings, rows) in enumerate(table_rows(results)):
        table = Table(title=heading(results) if n == 0 else None, title_justify="left")
        for h in headings:
            table.add_column(h, overflow="fold")
        for cells in rows:
            table.add_row(*cells)
        console.print(table)
    console.print(Text(legend_text(results), style="dim"))
    drawn = ", estimates.*" if figure else ""
    console.print(f"→ {out}/results.json, trials.jsonl, report.md{drawn}")
