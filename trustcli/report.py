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
            f"{summary.runs} run{'s' * (summary.runs != 1)} of {behavior} with the"
            f" {operator.name} operator (seed {seed})",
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


def print_adaptation(retrieval, past, base, explanation) -> None:
    """The proposed behavior, the cases weighed, and the explanation if one was asked for."""
    console = _console()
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
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

    with Progress(
        "[bold]{task.description}",
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        console=Console(stderr=True),
        transient=True,
    ) as bar:
        yield _LearningProgress(
            bar,
            bar.add_task("sessions", total=None),
            bar.add_task("cases", total=cases),
            bar.add_task("runs", total=None),
        )


def print_learning(sessions, base, out) -> None:
    console = _console()
    runs = sum(s.runs for s in sessions)
    found = sum(s.case is not None for s in sessions)
    console.print(
        Text(
            f"{len(base)} cases → {out} ({len(sessions)} sessions, {runs} commands;"
            f" {found} sessions made a case)",
            style="bold",
        )
    )
    table = Table(title="Cases by operator", title_justify="left")
    table.add_column("operator")
    table.add_column("cases", justify="right")
    table.add_column("mean |E_past|", justify="right")
    by: dict[str, list] = {}
    for case in base:
        by.setdefault(case.operator or "?", []).append(case)
    for operator, group in by.items():
        table.add_row(
            operator, str(len(group)), f"{sum(len(c.past) for c in group) / len(group):.1f}"
        )
    console.print(table)


def print_feedback_base(base, out, observations: int) -> None:
    """A feedback base as a table, most counted first."""
    console = _console()
    console.print(
        Text(
            f"{len(base)} feedback relationships from {observations} pieces of feedback → {out}",
            style="bold",
        )
    )
    table = Table(title=f"R over {', '.join(base.components)}", title_justify="left")
    table.add_column("feedback f")
    table.add_column("type")
    table.add_column("R")
    table.add_column("cnt", justify="right")
    for fr in sorted(base, key=lambda fr: (-fr.count, fr.category, fr.feedback, fr.relationship)):
        table.add_row(Text(fr.feedback), fr.category, fr.relationship, str(fr.count))
    console.print(table)


def print_trust(estimates, trust) -> None:
    """The running inverse trust estimate: where it first reached each threshold."""
    console = _console()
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
        table.add_row(str(k), f"{estimates[k]:g}", verdict + note)
        previous = k
    console.print(table)
    if "untrustworthy" in first:
        console.print(
            Text(
                f"A trust-guided agent would have adapted after run {first['untrustworthy']}.",
                style="dim",
            )
        )
    elif "trustworthy" in first:
        console.print(
            Text(
                f"A trust-guided agent would have judged this behavior trustworthy"
                f" after run {first['trustworthy']}.",
                style="dim",
            )
        )


#: Below this many repetitions a t interval says nothing (two give t = 12.7 × the SEM).
MIN_REPETITIONS_FOR_INTERVALS = 3
#: Console width from which the evaluation is one table with [low–high] intervals.
WIDE = 160


def _fmt(entry, percent=True, style="range", intervals=True) -> str:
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
            _fmt(r["most_common"], style=style, intervals=intervals),
            _fmt(r["most_common_strict"], style=style, intervals=intervals)
            if "most_common_strict" in r
            else "—",
            _fmt(r["matched_one"], style=style, intervals=intervals),
            _fmt(r["mean_rank"], percent=False, style=style, intervals=intervals),
            _p(r["most_common"]),
            f"{r['no_candidates']['mean']:.1f}%" if r["no_candidates"]["mean"] is not None else "—",
        ]
        if _has_reference(results):
            row.append(_reference(results, r))
        rows.append(row)
    return rows


def _has_reference(results: dict) -> bool:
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
    if _has_reference(results):
        headers.append("reference %\nMC / M1")
    return headers


def _interval_note(results: dict, style: str) -> str:
    n = len(results["repetitions"])
    if n < MIN_REPETITIONS_FOR_INTERVALS:
        return (
            f"Means of {n} repetition{'s' if n != 1 else ''}: intervals are not meaningful"
            f" with fewer than {MIN_REPETITIONS_FOR_INTERVALS}"
        )
    return "Means across repetitions " + (
        "[95% interval]" if style == "range" else "± half the 95% interval (+/− where clipped)"
    )


def print_evaluation(results: dict, out) -> None:
    """The evaluation: one table on a wide terminal; on a narrow one (or piped, where rich
    assumes 80 columns) two, intervals as ±, labels wrapped and numbers never cut."""
    console = _console()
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
        title = _interval_note(results, style) if k == 0 else "Against Baseline, and coverage"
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
    if _has_reference(results):
        declared = results["experiment"]["reference"]
        sources = "; ".join(
            f"{base}: {f.get('source') or 'as declared'}" for base, f in declared.items()
        )
        console.print(
            Text(f"reference: the figures the experiment file declares ({sources})", style="dim")
        )


def _label(name: str, room: int) -> str:
    """A variant's name, broken after its '/' when the column has no room for it whole."""
    if len(name) <= room or "/" not in name:
        return name
    base, _, rest = name.partition("/")
    return f"{base}/\n{rest}"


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
        _interval_note(results, "range") + ".",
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
            _fmt(r["most_common"]),
            _fmt(r["most_common_strict"]) if "most_common_strict" in r else "—",
            _fmt(r["matched_one"]),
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
