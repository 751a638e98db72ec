"""`trust learn-feedback`: the feedback base ⟨f, R, cnt⟩ learned from session logs."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from trustcli.cli.options import (
    DEFAULT_SCENARIO,
    FILES,
    OUTPUT,
    JsonOption,
    ScenarioOption,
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
        typer.Option(
            "--merge",
            metavar="FILE",
            help="Add these counts to those of an existing feedback base.",
            rich_help_panel=FILES,
        ),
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
) -> None:
    """Learn ⟨f, R, cnt⟩ from session logs: what the agent did after each piece of feedback."""
    if out is None:
        raise InputError(
            "name the feedback base to write: --out FILE", source="trust learn-feedback"
        )
    from trustcli.core.feedback import FeedbackBase, learn_feedback
    from trustcli.files.load import read_session_logs, write_feedback_base

    check_writable(out)
    refuse_overwriting_inputs(
        {"--out": out}, [*(shipped(p) for p in logs), merge and shipped(merge), shipped(scenario)]
    )
    world = scenario_from(scenario)
    observations = read_session_logs([shipped(p) for p in logs], world)
    learned = FeedbackBase.from_counts(
        world.space.names, world.vocabulary, learn_feedback(observations)
    )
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

    print_feedback_base(learned, out, len(observations))
