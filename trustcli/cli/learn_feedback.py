"""`trust learn-feedback`: the feedback base ⟨f, R, cnt⟩ learned from session logs."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from trustcli.cli.options import (
    DEFAULT_SCENARIO,
    OUTPUT,
    JsonOption,
    ScenarioOption,
    file_option,
    scenario_from,
)
from trustcli.errors import InputError
from trustcli.files import load_feedback_base, shipped
from trustcli.files.preconditions import check_writable, refuse_overwriting_inputs


def learn_feedback(
    logs: Annotated[
        list[Path],
        typer.Argument(
            metavar="LOG…", help="Session logs (JSON Lines, kind: session-event) to learn from."
        ),
    ],
    merge: Annotated[
        Path | None,
        file_option("--merge", help="Add these counts to those of an existing feedback base."),
    ] = None,
    scenario: ScenarioOption = DEFAULT_SCENARIO,
    out: Annotated[
        Path | None,
        typer.Option(
            "--out",
            "-o",
            help="The learned feedback base (.yaml or .json).",
            rich_help_panel=OUTPUT,
        ),
    ] = None,
    as_json: JsonOption = False,
    show_all: Annotated[
        bool,
        typer.Option(
            "--all",
            help=f"List every relationship learned, not only the {TOP} most counted.",
            rich_help_panel=OUTPUT,
        ),
    ] = False,
) -> None:
    """Learn ⟨f, R, cnt⟩ from session logs: what the agent did after each piece of feedback.

    Nothing learned (no session ended trustworthy, or none was given feedback) is refused,
    exit code 2, with the counts that say why, and no file is written: an empty base would
    explain nothing. With --merge the merged base is written whatever was learned."""
    if out is None:
        raise InputError(
            "name the feedback base to write: --out FILE", source="trust learn-feedback"
        )
    from trustcli.core.feedback import FeedbackBase
    from trustcli.files.load import read_session_logs, write_feedback_base

    check_writable(out)
    refuse_overwriting_inputs(
        {"--out": out}, [*(shipped(p) for p in logs), merge and shipped(merge), shipped(scenario)]
    )
    world = scenario_from(scenario)
    tally: dict[str, int] = {}
    try:
        observations = read_session_logs([shipped(p) for p in logs], world, tally)
    except InputError as error:
        if scenario == DEFAULT_SCENARIO and error.problem.startswith("unknown component"):
            # A log of another robot read against the default patrol: say what to name.
            raise InputError(
                f"{error.problem}; a log of another scenario's sessions: name it with"
                " --scenario FILE",
                error.source,
                error.place,
                error.loc,
            ) from None
        raise
    learned = FeedbackBase.learned(observations, world)
    if len(learned) == 0 and merge is None:
        raise InputError(nothing_learned(tally, len(observations)), source=" ".join(map(str, logs)))
    if merge is not None:
        learned = load_feedback_base(shipped(merge), world).merge(learned)
    header = (
        f"Learned by `trust learn-feedback {' '.join(map(str, logs))}`"
        + (f" merged into {merge}" if merge else "")
        + f"\nfrom {len(observations)} pieces of feedback given to the agent."
    )
    write_feedback_base(out, learned, world, header)
    if as_json:
        from trustcli.files import feedback_base_data

        print(json.dumps(feedback_base_data(learned, world), ensure_ascii=False))
        return
    from trustcli.report import print_feedback_base

    print_feedback_base(learned, out, len(observations), top=None if show_all else TOP)


#: The relationships `learn-feedback` lists without --all.
TOP = 10


def nothing_learned(tally: dict[str, int], observations: int) -> str:
    """Why no feedback relationship was learned, from `read_session_logs`'s tally."""
    sessions = tally["sessions"] + tally["unended"]
    some = f"{sessions} session{'s' * (sessions != 1)}"
    if sessions == 0:
        return "nothing to learn from: the logs hold no session"
    if tally["given"] == 0:
        return (
            f"nothing to learn from: no feedback was given to the agent in the {some} of"
            " these logs (`feedback_given` is false on every run)"
        )
    if tally["trustworthy"] == 0:
        unended = f" ({tally['unended']} never ended)" if tally["unended"] else ""
        given = tally["given"]
        pieces = f"{given} piece{'s' * (given != 1)} of feedback given teach{'es' * (given == 1)}"
        return (
            f"nothing to learn from: none of the {some} in these logs ended trustworthy"
            f"{unended}; feedback is learned as the change from the behavior it was given at"
            f" to the one its session ended trustworthy with (B_final), so the {pieces}"
            " nothing"
        )
    return (
        f"nothing to learn from: the {observations} pieces of feedback given in trustworthy"
        " sessions were all given at the final behavior itself (no adaptation followed them)"
    )
