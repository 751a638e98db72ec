"""Tables for people (rich), printed from the core's records. Only the command line imports this.

The evaluation's table is made cell by cell in trustcli.evaluation.table, which report.md
(trustcli.evaluation.report_md) is written from too."""

from __future__ import annotations

import sys
from collections import Counter
from collections.abc import Callable, Collection, Iterable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

from rich.console import Console
from rich.table import Table
from rich.text import Text

from trustcli.core.behavior import FELL, ROSE
from trustcli.core.explanation import Explanation
from trustcli.evaluation.table import (
    above_ceilings,
    evaluation_headers,
    evaluation_rows,
    has_reference,
    interval_note,
    legend,
)


class _Console(Console):
    """A console on which a sentence (a `Text` of one style) longer than the terminal (80
    columns when piped) wraps between words, never inside one, and leaves no spaces at the
    ends of its lines; a word longer than a line (a behavior, a path) stays whole."""

    def print(self, *objects, **kwargs) -> None:
        if len(objects) == 1 and isinstance(objects[0], Text) and not kwargs:
            import textwrap

            text = objects[0]
            lines = [
                wrapped
                for line in text.plain.split("\n")
                for wrapped in textwrap.wrap(
                    line, self.width, break_long_words=False, break_on_hyphens=False
                )
                or [""]
            ]
            objects, kwargs = (Text("\n".join(lines), style=text.style),), {"soft_wrap": True}
        super().print(*objects, **kwargs)


def make_console() -> Console:
    return _Console(highlight=False)


def _print_table(
    console: Console,
    title: str,
    headings: Sequence[str],
    rows: Iterable[Sequence[str | Text]],
    *,
    right: Collection[str] = (),
) -> None:
    """Print a table titled at its left: a column per heading, right-justified for those in
    `right` (the numbers), a row per item of `rows`. A cell that quotes the user (a piece of
    feedback) is a `Text`, so that rich does not read it as markup."""
    table = Table(title=title, title_justify="left")
    for heading in headings:
        table.add_column(heading, justify="right" if heading in right else "left")
    for row in rows:
        table.add_row(*row)
    console.print(table)


def _mark(chosen: bool) -> str:
    """The last column of a table of the options a selector weighed: the one it chose."""
    return "◀ chosen" if chosen else ""


def describe_changes(explanation: Explanation) -> str:
    """R in words: "speed rose, scan_time fell" (components left alone are not named)."""
    names = explanation.b_curr.space.names
    words = {ROSE: "rose", FELL: "fell"}
    changed = [f"{n} {words[s]}" for n, s in zip(names, explanation.relationship) if s in words]
    return ", ".join(changed)


def print_explanation(explanation: Explanation, base_name: str) -> None:
    """The sentence, R, and the candidates Algorithm 1 weighed."""
    console = make_console()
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
        chosen = None if selection is None else selection.chosen
        _print_table(
            console,
            f"Candidates F: {len(explanation.candidates)} feedback"
            f" relationship{'s' * (len(explanation.candidates) != 1)} with this R",
            ("feedback f", "type", "cnt", ""),
            [
                (Text(fr.feedback), fr.category, str(fr.count), _mark(fr is chosen))
                for fr in explanation.candidates
            ],
            right={"cnt"},
        )
    if selection is not None and selection.groups:
        _print_table(
            console,
            "Groups of F by feedback type",
            ("type", "|P|", "sum", "mean", ""),
            [
                (
                    g.category,
                    str(g.size),
                    str(g.total),
                    f"{g.mean:.2f}",
                    _mark(g.category == selection.category),
                )
                for g in selection.groups
            ],
            right={"|P|", "sum", "mean"},
        )
    if selection is not None and selection.tied > 1:
        console.print(
            Text(f"{selection.tied} options tied; one was drawn uniformly at random.", style="dim")
        )


def print_kinds(kinds: dict[str, str]) -> None:
    """The file kinds, each with its one-line description, wrapped between words under
    itself at the terminal's width (80 columns when piped)."""
    import textwrap

    console = make_console()
    indent = " " * (max(map(len, kinds)) + 2)
    for name, description in kinds.items():
        text = textwrap.fill(
            description,
            width=max(console.width, 2 * len(indent)),
            initial_indent=name.ljust(len(indent)),
            subsequent_indent=indent,
            break_long_words=False,
            break_on_hyphens=False,
        )
        console.print(Text(text), soft_wrap=True)  # wrapped here, under its name


def print_pairs_summary(explanations: Sequence[Explanation], out: Path) -> None:
    """How many pairs were explained, and with which feedback types."""
    console = make_console()
    counts = Counter(e.expected_category or "(no explanation)" for e in explanations)
    _print_table(
        console,
        f"{len(explanations)} adaptations explained → {out}",
        ("expected feedback type", "pairs"),
        [(category, str(n)) for category, n in counts.most_common()],
        right={"pairs"},
    )


def _progress(*more_columns):
    """A rich progress display on stderr, gone when it ends: a line a task, its name in bold,
    a bar, M/N and the time elapsed, then `more_columns`."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

    return Progress(
        "[bold]{task.description}",
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        *more_columns,
        console=Console(stderr=True),
        transient=True,
    )


@contextmanager
def progress_bar(what: str, total: int, quiet: bool = False) -> Iterator[Callable[[int], None]]:
    """A rich progress bar (M/N, elapsed, ETA) on stderr when it is a terminal; a no-op when
    piped or asked to be quiet. Yields `advance(n)`."""
    if quiet or not sys.stderr.isatty() or total < 2:
        yield lambda n=1: None
        return
    from rich.progress import TimeRemainingColumn

    with _progress(TimeRemainingColumn()) as progress:
        task = progress.add_task(what, total=total)
        yield lambda n=1: progress.advance(task, n)


def print_simulation(summary, behavior, operator, seed: int) -> None:
    """The campaign's outcomes, the feedback the operator gave, and the means per run.

    `operator` is the operator model, whose feedback map names each reason's category."""
    console = make_console()
    console.print(
        Text(
            f"{summary.runs} run{'s' * (summary.runs != 1)} of {behavior} with the"
            f" {operator.name} operator (seed {seed})",
            style="bold",
        )
    )
    _print_table(
        console,
        "Outcomes",
        ("outcome", "runs", "share"),
        [(outcome, str(n), f"{n / summary.runs:.0%}") for outcome, n in summary.outcomes.items()],
        right={"runs", "share"},
    )
    if summary.reasons or summary.failures:
        interrupted = sorted(summary.reasons.items(), key=lambda item: -item[1])
        failed = sorted(summary.failures.items(), key=lambda item: -item[1])
        _print_table(
            console,
            "Why runs ended early: interruptions, with the feedback given",
            ("reason", "feedback category", "runs"),
            [(reason, operator.feedback.get(reason, ""), str(n)) for reason, n in interrupted]
            + [(f"failed: {failure}", "", str(n)) for failure, n in failed],
            right={"runs"},
        )
    means = ("duration s", "contacts", "missed", "false pos.", "false neg.")
    _print_table(
        console,
        "Per run (mean)",
        means,
        [
            (
                f"{summary.mean_duration_s:.1f}",
                f"{summary.mean_contacts:.2f}",
                f"{summary.mean_missed:.2f}",
                f"{summary.mean_false_positives:.2f}",
                f"{summary.mean_false_negatives:.2f}",
            )
        ],
        right=means,
    )


def print_adaptation(retrieval, past, base, explanation) -> None:
    """The proposed behavior, the cases weighed, and the explanation if one was asked for."""
    console = make_console()
    console.print(Text(f"Adapt {past[-1].behavior}  →  {retrieval.proposed}", style="bold"))
    if retrieval.fallback is not None:
        why = (
            "the case base is empty"
            if len(base) == 0
            else "every case's B_final was evaluated already"
        )
        console.print(
            Text(
                f"No usable case ({why}): fell back to the '{retrieval.fallback}' search.",
                style="yellow",
            )
        )
    else:
        used = retrieval.used
        console.print(
            Text(
                f"Case {used.index} used, similarity {used.similarity:.3f}"
                + (f" ({retrieval.tied} tied)" if retrieval.tied > 1 else ""),
                style="dim",
            )
        )
    if retrieval.ranked:
        names = base.space.names
        table = Table(
            title=f"Most similar cases (of {retrieval.considered}): similarity, per component"
            " that of each one's best-matching evaluated pair; B_final in the order"
            f" {', '.join(names)}; tried = evaluated already",
            title_justify="left",
        )
        table.add_column("case", justify="right", no_wrap=True)
        table.add_column("sim.", justify="right", no_wrap=True)
        for name in names:
            # a long component name wraps at its underscores; the numbers under it never do
            table.add_column(name.replace("_", "_\n"), justify="right", no_wrap=True)
        table.add_column("B_final")  # wraps between values, never inside one
        table.add_column("", no_wrap=True)
        for r in retrieval.ranked:
            first = r.per_component[-1]  # the pair adapted from
            mark = (
                "used"
                if retrieval.used is not None and r.index == retrieval.used.index
                else ("tried" if not r.usable else "")
            )
            table.add_row(
                str(r.index),
                f"{r.similarity:.3f}",
                *(f"{first[n]:.2f}" for n in names),
                " ".join(str(v) for v in base.cases[r.index].final.values),
                mark,
            )
        console.print(table)
    if explanation is not None:
        console.print(
            Text(
                explanation.sentence
                or f"No explanation: no feedback relationship has R = {explanation.relationship}.",
                style="bold",
            )
        )


class _LearningProgress:
    def __init__(self, bar, task_sessions, task_cases, task_runs):
        self.bar, self.tasks = bar, (task_sessions, task_cases, task_runs)

    def run(self) -> None:
        if self.bar is not None:
            self.bar.advance(self.tasks[2])

    def session(self, cases: int) -> None:
        if self.bar is not None:
            self.bar.advance(self.tasks[0])
            self.bar.update(self.tasks[1], completed=cases)


@contextmanager
def learning_progress(cases: int, quiet: bool = False):
    """Progress of `adapt --learn`: sessions and runs so far, cases out of the target."""
    if quiet or not sys.stderr.isatty():
        yield _LearningProgress(None, None, None, None)
        return
    with _progress() as bar:
        yield _LearningProgress(
            bar,
            bar.add_task("sessions", total=None),
            bar.add_task("cases", total=cases),
            bar.add_task("runs", total=None),
        )


def print_learning(sessions, base, out) -> None:
    console = make_console()
    runs = sum(s.runs for s in sessions)
    found = sum(s.case is not None for s in sessions)
    console.print(
        Text(
            f"{len(base)} cases → {out} ({len(sessions)} sessions, {runs} commands;"
            f" {found} sessions made a case)",
            style="bold",
        )
    )
    by: dict[str, list] = {}
    for case in base:
        by.setdefault(case.operator or "?", []).append(case)
    _print_table(
        console,
        "Cases by operator",
        ("operator", "cases", "mean |E_past|"),
        [
            (operator, str(len(group)), f"{sum(len(c.past) for c in group) / len(group):.1f}")
            for operator, group in by.items()
        ],
        right={"cases", "mean |E_past|"},
    )


def print_feedback_base(base, out, observations: int, top: int | None = None) -> None:
    """A feedback base: its relationships and counts by feedback type, then the `top` most
    counted relationships (all of them when None), and how many more the file holds."""
    console = make_console()
    console.print(
        Text(
            f"{len(base)} feedback relationships from {observations} pieces of feedback → {out}",
            style="bold",
        )
    )
    types: dict[str, list[int]] = {}
    for fr in base:
        types.setdefault(fr.category, []).append(fr.count)
    _print_table(
        console,
        "By feedback type",
        ("type", "relationships", "cnt"),
        [
            (category, str(len(counts)), str(sum(counts)))
            for category, counts in sorted(types.items(), key=lambda item: -sum(item[1]))
        ],
        right={"relationships", "cnt"},
    )
    ranked = sorted(base, key=lambda fr: (-fr.count, fr.category, fr.feedback, fr.relationship))
    shown = ranked if top is None else ranked[:top]
    title = f"R over {', '.join(base.components)}"
    if len(shown) < len(ranked):
        title = f"The {len(shown)} most counted; {title}"
    _print_table(
        console,
        title,
        ("feedback f", "type", "R", "cnt"),
        [(Text(fr.feedback), fr.category, fr.relationship, str(fr.count)) for fr in shown],
        right={"cnt"},
    )
    if len(shown) < len(ranked):
        console.print(
            Text(f"{len(ranked) - len(shown)} more in {out}; --all lists them here.", style="dim")
        )


def print_trust(estimates, trust) -> None:
    """The running inverse trust estimate: where it first reached each threshold."""
    console = make_console()
    table = Table(
        title=f"Inverse trust Trust_B ({trust.weights} weights,"
        f" τ_T = {trust.trustworthy:g}, τ_U = {trust.untrustworthy:g})",
        title_justify="left",
    )
    table.add_column("after run", justify="right")
    table.add_column("Trust_B", justify="right")
    table.add_column("verdict")
    shown = set()
    first = {}
    for k, value in enumerate(estimates):
        verdict = trust.verdict(value)
        if verdict != "undecided" and verdict not in first:
            first[verdict] = k
    shown.update(first.values())
    shown.update(range(min(5, len(estimates))))
    shown.add(len(estimates) - 1)
    previous = -1
    for k in sorted(shown):
        if k > previous + 1:
            table.add_row("…", "", "")
        verdict = trust.verdict(estimates[k])
        note = " (first)" if first.get(verdict) == k else ""
        table.add_row(str(k + 1), f"{estimates[k]:g}", verdict + note)  # runs from 1
        previous = k
    console.print(table)
    if "untrustworthy" in first:
        console.print(
            Text(
                f"A trust-guided agent would have adapted after run {first['untrustworthy'] + 1}.",
                style="dim",
            )
        )
    elif "trustworthy" in first:
        console.print(
            Text(
                f"A trust-guided agent would have judged this behavior trustworthy"
                f" after run {first['trustworthy'] + 1}.",
                style="dim",
            )
        )


#: Console width from which the evaluation is one table with [low–high] intervals.
WIDE = 160


def print_evaluation(results: dict, out) -> None:
    """The evaluation: one table on a wide terminal; on a narrow one (or piped, where rich
    assumes 80 columns) two, intervals as ±, labels wrapped and numbers never cut."""
    console = make_console()
    reps = results["repetitions"]
    scored = sum(r["scored"] for r in reps)
    trials = sum(r["trials"] for r in reps)
    console.print(
        Text(
            f"{len(reps)} repetitions × {results['trials_per_repetition']} trials:"
            f" {scored} of {trials} trials untrustworthy and scored → {out}",
            style="bold",
        )
    )
    wide = console.width >= WIDE
    style = "range" if wide else "pm"
    headers = evaluation_headers(results)
    rows = evaluation_rows(results, style)
    groups = (
        [list(range(len(headers)))] if wide else [[0, 1, 2, 3, 4], [0, *range(5, len(headers))]]
    )
    for k, columns in enumerate(groups):
        title = interval_note(results, style) if k == 0 else "Against Baseline, and coverage"
        table = Table(title=title, title_justify="left")
        for c in columns:
            if c == 0:
                table.add_column(headers[c], overflow="fold")
            else:
                table.add_column(headers[c], justify="right", no_wrap=True)
        numbers = sum(
            max(len(line) for row in [headers, *rows] for line in row[c].split("\n")) + 3
            for c in columns[1:]
        )
        room = console.width - numbers - 4
        for row in rows:
            table.add_row(_label(row[0], room), *(row[c] for c in columns[1:]))
        console.print(table)
    if has_reference(results):
        declared = results["experiment"]["reference"]
        sources = "; ".join(
            f"{base}: {f.get('source') or 'as declared'}" for base, f in declared.items()
        )
        console.print(
            Text(f"reference: the figures the experiment file declares ({sources})", style="dim")
        )
    for line in above_ceilings(results):
        console.print(Text(line, style="yellow"))
    console.print(Text("What the columns mean", style="bold"))
    for term, meaning in legend(results):
        if term != "reference":  # said above, with the figures' sources
            console.print(Text.assemble((term, "bold"), f": {meaning}"))


def _label(name: str, room: int) -> str:
    """A variant's name, broken after its '/' when the column has no room for it whole."""
    if len(name) <= room or "/" not in name:
        return name
    base, _, rest = name.partition("/")
    return f"{base}/\n{rest}"


def print_pilot(rows: list[dict], title: str) -> None:
    """`trust study pilot`'s table: a row per bot participant (`study.bots.pilot`)."""
    table = Table(title=title)
    for column in ("participant", "operator", "condition", "runs", "behaviors", "end"):
        table.add_column(column)
    for row in rows:
        table.add_row(*(str(value) for value in row.values()))
    Console(width=max(Console().width, 100)).print(table)


def print_score(results: Sequence, title: str) -> None:
    """`trust study score`'s table: a row per condition (`study.export.score`'s
    `ConditionScore`s), the paper's three figures of its explanations; a condition with no
    adaptation yet is listed, unscored."""
    table = Table(title=title)
    for column in ("condition", "people", "explanations", "none found", "Most Common",
                   "Matched One", "Mean Rank", "agreed"):  # fmt: skip
        table.add_column(column, justify="left" if column == "condition" else "right")
    for r in results:
        scored = r.explanations > 0
        table.add_row(
            r.condition,
            str(r.participants),
            str(r.explanations),
            str(r.unexplained),
            f"{r.most_common:.0%}" if scored else "—",
            f"{r.matched_one:.0%}" if scored else "—",
            f"{r.mean_rank:.2f}" if scored else "—",
            "—" if r.agreed is None else f"{r.agreed:.0%}",
        )
    Console(width=max(Console().width, 110)).print(table)
