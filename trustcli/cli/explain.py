"""`trust explain`: Algorithm 1 on one adaptation, or on every pair of a file."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated

import typer

from trustcli.cli.options import (
    DEFAULT_SCENARIO,
    FILES,
    RUN,
    JsonOption,
    MethodOption,
    OutOption,
    ScenarioOption,
    SeedOption,
    check_json_lines,
    check_selector,
    file_option,
    rng_from,
    scenario_from,
)
from trustcli.core.explanation import check_fallback, find_explanation
from trustcli.errors import InputError
from trustcli.files import (
    explanation_data,
    load_behavior,
    load_feedback_base,
    load_pairs,
    shipped,
    write_atomic,
)
from trustcli.files.preconditions import check_writable, refuse_overwriting_inputs


def explain(
    feedback_base: Annotated[
        Path, file_option("--feedback-base", "-f", help="Feedback base (kind: feedback-base).")
    ],
    b_curr: Annotated[
        str | None,
        typer.Option(
            "--from",
            help="B_curr: a behavior file, or inline 'speed=1.0,padding=0.5,…'.",
            rich_help_panel=FILES,
        ),
    ] = None,
    b_adapt: Annotated[
        str | None,
        typer.Option("--to", help="B_adapt, as --from.", rich_help_panel=FILES),
    ] = None,
    pairs: Annotated[
        Path | None,
        file_option(
            "--pairs",
            help="Explain every pair of this file (kind: behavior-pairs) and write"
            " JSON Lines, one explanation a line (to --out, named .jsonl; else to stdout).",
        ),
    ] = None,
    method: MethodOption = "highest-count",
    fallback: Annotated[
        str | None,
        typer.Option(
            "--fallback",
            help="When no FR has R: 'nearest' takes the FRs of the nearest relationships"
            " (beyond the paper).",
            rich_help_panel=RUN,
        ),
    ] = None,
    scenario: ScenarioOption = DEFAULT_SCENARIO,
    seed: SeedOption = 0,
    as_json: JsonOption = False,
    out: OutOption = None,
) -> None:
    """Explain an adaptation B_curr → B_adapt (Algorithm 1): what would the operator have said?"""
    check_selector(method)
    try:
        check_fallback(fallback)
    except InputError as error:
        raise error.within(source="--fallback") from None
    if pairs is None and (b_curr is None or b_adapt is None):
        raise InputError("give --from and --to, or --pairs", source="trust explain")
    if pairs is not None and (b_curr is not None or b_adapt is not None):
        raise InputError(
            "give either --from and --to, or --pairs, not both", source="trust explain"
        )
    rng = rng_from(seed)
    if out is not None:
        check_writable(out)
    refuse_overwriting_inputs(
        {"--out": out},
        [
            shipped(p)
            for p in (feedback_base, pairs, scenario, b_curr, b_adapt)
            if p and "=" not in str(p)
        ],
    )
    if pairs is not None:
        check_json_lines(out, "the explanations of --pairs")
    world = scenario_from(scenario)
    base = load_feedback_base(shipped(feedback_base), world)
    if pairs is not None:
        todo = load_pairs(shipped(pairs), world)  # refuses a pair of one behavior twice
    else:
        todo = [(load_behavior(b_curr, world, "--from"), load_behavior(b_adapt, world, "--to"))]
        if todo[0][0] == todo[0][1]:
            raise InputError(
                f"the two behaviors are the same ({todo[0][0]}): nothing was adapted",
                source="trust explain",
                place="--from, --to",
            )

    explanations = [
        find_explanation(b_from, b_to, base, method, rng, fallback) for b_from, b_to in todo
    ]
    records = [explanation_data(e, world) for e in explanations]

    if pairs is not None:
        text = "".join(json.dumps(r, ensure_ascii=False) + "\n" for r in records)
        if out is None:
            sys.stdout.write(text)
            return
        write_atomic(out, text)
        if not as_json:
            from trustcli.report import print_pairs_summary

            print_pairs_summary(explanations, out)
        return
    if out is not None:
        write_atomic(out, json.dumps(records[0], indent=2, ensure_ascii=False) + "\n")
    if as_json:
        print(json.dumps(records[0], indent=2, ensure_ascii=False))
        return
    from trustcli.report import print_explanation

    print_explanation(explanations[0], base_name=str(feedback_base))
