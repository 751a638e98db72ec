"""Tables for people (rich), printed from the core's records. Only the command line imports this."""

from __future__ import annotations

import sys
from collections import Counter
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

from rich.console import Console
from rich.table import Table
from rich.text import Text

from trustcli.core.behavior import FELL, ROSE
from trustcli.core.explanation import Explanation


def _console() -> Console:
    return Console(highlight=False, soft_wrap=True)


def describe_changes(explanation: Explanation) -> str:
    """R in words: "speed rose, scan_time fell" (components left alone are not named)."""
    names = explanation.b_curr.space.names
    words = {ROSE: "rose", FELL: "fell"}
    changed = [f"{n} {words[s]}" for n, s in zip(names, explanation.relationship) if s in words]
    return ", ".join(changed)


def print_explanation(explanation: Explanation, base_name: str) -> None:
    """The sentence, R, and the candidates Algorithm 1 weighed."""
    console = _console()
    selection = explanation.selection
    if explanation.sentence is None:
        console.print(
            Text(
                f"No explanation: no feedback relationship in {base_name} has"
                f" R = {explanation.relationship}.",
                style="bold yellow",
            )
        )
    else:
        console.print(Text(explanation.sentence, style="bold"))
    console.print(
        Text(
            f"{explanation.b_curr}  →  {explanation.b_adapt}\n"
            f"R = {explanation.relationship} ({describe_changes(explanation)});"
            f" selector {explanation.selector}",
            style="dim",
        )
    )
    if explanation.candidates:
        table = Table(
            title=f"Candidates F: {len(explanation.candidates)} feedback relationships with this R",
            title_justify="left",
        )
        table.add_column("feedback f")
        table.add_column("type")
        table.add_column("cnt", justify="right")
        table.add_column("")
        chosen = None if selection is None else selection.chosen
        for fr in explanation.candidates:
            mark = "◀ chosen" if fr is chosen else ""
            table.add_row(Text(fr.feedback), fr.category, str(fr.count), mark)
        console.print(table)
    if selection is not None and selection.groups:
        table = Table(title="Groups of F by feedback type", title_justify="left")
        for column in ("type", "|P|", "sum", "mean"):
            table.add_column(column, justify="left" if column == "type" else "right")
        table.add_column("")
        for g in selection.groups:
            mark = "◀ chosen" if g.category == selection.category else ""
            table.add_row(g.category, str(g.size), str(g.total), f"{g.mean:.2f}", mark)
        console.print(table)
    if selection is not None and selection.tied > 1:
        console.print(
            Text(f"{selection.tied} options tied; one was drawn uniformly at random.", style="dim")
        )


def print_pairs_summary(explanations: Sequence[Explanation], out: Path) -> None:
    """How many pairs were explained, and with which feedback types."""
    console = _console()
    counts = Counter(e.expected_category or "(no explanation)" for e in explanations)
    table = Table(title=f"{len(explanations)} adaptations explained → {out}", title_justify="left")
    table.add_column("expected feedback type")
    table.add_column("pairs", justify="right")
    for category, n in counts.most_common():
        table.add_row(category, str(n))
    console.print(table)


@contextmanager
def progress_bar(what: str, total: int, quiet: bool = False) -> Iterator[Callable[[int], None]]:
    """A rich progress bar (M/N, elapsed, ETA) on stderr when it is a terminal; a no-op when
    piped or asked to be quiet. Yields `advance(n)`."""
    if quiet or not sys.stderr.isatty() or total < 2:
        yield lambda n=1: None
        return
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    with Progress(
        f"[bold]{what}",
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
        console=Console(stderr=True),
        transient=True,
    ) as progress:
        task = progress.add_task(what, total=total)
        yield lambda n=1: progress.advance(task, n)


def print_simulation(summary, behavior, operator, seed: int) -> None:
    """The campaign's outcomes, the feedback the operator gave, and the means per run.

    `operator` is the operator model, whose feedback map names each reason's category."""
    console = _console()
    console.print(
        Text(
            f"{summary.runs} runs of {behavior} with the {operator.name} operator (seed {seed})",
            style="bold",
        )
    )
    table = Table(title="Outcomes", title_justify="left")
    table.add_column("outcome")
    table.add_column("runs", justify="right")
    table.add_column("share", justify="right")
    for outcome, n in summary.outcomes.items():
        table.add_row(outcome, str(n), f"{n / summary.runs:.0%}")
    console.print(table)
    if summary.reasons or summary.failures:
        table = Table(
            title="Why runs ended early: interruptions, with the feedback given",
            title_justify="left",
        )
        table.add_column("reason")
        table.add_column("feedback category")
        table.add_column("runs", justify="right")
        for reason, n in sorted(summary.reasons.items(), key=lambda item: -item[1]):
            table.add_row(reason, operator.feedback.get(reason, ""), str(n))
        for failure, n in sorted(summary.failures.items(), key=lambda item: -item[1]):
            table.add_row(f"failed: {failure}", "", str(n))
        console.print(table)
    table = Table(title="Per run (mean)", title_justify="left")
    for column in ("duration s", "contacts", "missed", "false pos.", "false neg."):
        table.add_column(column, justify="right")
    table.add_row(
        f"{summary.mean_duration_s:.1f}",
        f"{summary.mean_contacts:.2f}",
        f"{summary.mean_missed:.2f}",
        f"{summary.mean_false_positives:.2f}",
        f"{summary.mean_false_negatives:.2f}",
    )
    console.print(table)
