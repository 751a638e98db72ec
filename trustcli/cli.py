"""The `trust` command line: thin commands over the core and the file layer.

Each command parses its options, loads its files (every check happens here, before anything
is written), calls one core function, writes its files atomically and prints. A user's
mistake is one line on stderr and exit code 2; an internal failure is one line and exit 1
(TRUST_DEBUG=1 shows the traceback).
"""

from __future__ import annotations

import json
import os
import sys
import traceback
from enum import StrEnum
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer
from typer.exceptions import TyperException

from trustcli import __version__
from trustcli.core.explanation import SELECTORS, find_explanation
from trustcli.core.scenario import Scenario
from trustcli.errors import InputError
from trustcli.files import (
    KINDS,
    explanation_data,
    load_behavior,
    load_feedback_base,
    load_pairs,
    load_scenario,
    write_atomic,
)
from trustcli.files.preconditions import check_writable, refuse_overwriting_inputs
from trustcli.files.shipped_files import shipped, shipped_root

DEFAULT_SCENARIO = Path("scenarios/patrol.yaml")
#: The shipped folders, copied out by `trust init`.
SHIPPED = ("scenarios", "casebases", "examples")
#: Upper bounds of the counts a command takes: far above any study, low enough that a typo
#: (an extra zero or three) is an error and not a week of computing or exhausted memory.
MAX_RUNS = 100_000
MAX_CASES = 10_000

app = typer.Typer(
    name="trust",
    help="Inverse trust, trust-guided behavior adaptation and its explanation (Floyd & Aha).",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=True,
    context_settings={"help_option_names": ["-h", "--help"]},
)


class Learning(StrEnum):
    """How a learning session adapts (trustcli.sim.session.LEARNING)."""

    search = "search"
    case_base = "case-base"


class FigureFormat(StrEnum):
    png = "png"
    svg = "svg"
    pdf = "pdf"


FILES = "Files"
RUN = "Run"
OUTPUT = "Output"


def _complete_selectors(incomplete: str) -> list[str]:
    return [n for n in SELECTORS.names() if n.startswith(incomplete)]


def _complete_weights(incomplete: str) -> list[str]:
    from trustcli.core.trust import WEIGHTS

    return [n for n in WEIGHTS.names() if n.startswith(incomplete)]


def _complete_operators(incomplete: str) -> list[str]:
    return [n for n in ("speed-focused", "detection-focused") if n.startswith(incomplete)]


ScenarioOption = Annotated[
    Path,
    typer.Option(
        "--scenario",
        "-s",
        metavar="FILE",
        help="Scenario file (kind: scenario). A relative path is looked up in the current"
        " folder, then among the shipped files (`trust init` copies them out).",
        rich_help_panel=FILES,
    ),
]
MethodOption = Annotated[
    str,
    typer.Option(
        "--method",
        "-m",
        metavar="SELECTOR",
        help="selectFeedback variant: "
        + ", ".join(n for n in SELECTORS.names())
        + ", or module:callable for one of your own.",
        autocompletion=_complete_selectors,
        rich_help_panel=RUN,
    ),
]
OperatorOption = Annotated[
    str | None,
    typer.Option(
        "--operator",
        metavar="OPERATOR[,OPERATOR…]",
        help="Simulated operators of the scenario (speed-focused, detection-focused), or"
        " module:callable; comma-separated where a command takes several.",
        autocompletion=_complete_operators,
        rich_help_panel=RUN,
    ),
]
SeedOption = Annotated[
    int, typer.Option("--seed", help="Seed of every random draw.", rich_help_panel=RUN)
]
JsonOption = Annotated[
    bool,
    typer.Option(
        "--json", help="Print the result as JSON instead of tables.", rich_help_panel=OUTPUT
    ),
]
TauTOption = Annotated[
    float, typer.Option("--tau-t", help="τ_T, the trustworthy threshold.", rich_help_panel=RUN)
]
TauUOption = Annotated[
    float,
    typer.Option("--tau-u", help="τ_U, the untrustworthy threshold.", rich_help_panel=RUN),
]
WeightsOption = Annotated[
    str,
    typer.Option(
        "--weights",
        metavar="WEIGHTING",
        help="Trust weighting: uniform, recency, per-reason, or module:callable.",
        autocompletion=_complete_weights,
        rich_help_panel=RUN,
    ),
]
ReasonWeightsOption = Annotated[
    str | None,
    typer.Option(
        "--reason-weights",
        help="With --weights per-reason: w by how a command ended,"
        " e.g. 'contact=3,missed=2' (1 elsewhere).",
        rich_help_panel=RUN,
    ),
]
OutOption = Annotated[
    Path | None,
    typer.Option("--out", "-o", help="Write the result to this file.", rich_help_panel=OUTPUT),
]


def scenario_from(path: str | Path) -> Scenario:
    return load_scenario(shipped(path))


def _check_selector(method: str) -> None:
    try:
        SELECTORS.get(method)
    except InputError as error:
        raise error.within(source="--method") from None


def _operators(operator: str | None) -> list[str]:
    """The names of --operator (comma-separated); InputError when none is given."""
    names = [name.strip() for name in (operator or "").split(",") if name.strip()]
    if not names:
        raise InputError("name a simulated operator: --operator NAME[,NAME…]", source="--operator")
    return names


def rng_from(seed: int) -> np.random.Generator:
    if not 0 <= seed < 2**63:
        raise InputError(f"must be a whole number in 0 … 2^63 − 1, not {seed}", source="--seed")
    return np.random.default_rng(seed)


@app.command()
def explain(
    feedback_base: Annotated[
        Path,
        typer.Option(
            "--feedback-base",
            "-f",
            metavar="FILE",
            help="Feedback base (kind: feedback-base).",
            rich_help_panel=FILES,
        ),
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
        typer.Option(
            "--pairs",
            metavar="FILE",
            help="Explain every pair of this file (kind: behavior-pairs) and write"
            " JSON Lines, one explanation a line (to --out, else to stdout).",
            rich_help_panel=FILES,
        ),
    ] = None,
    method: MethodOption = "highest-count",
    fallback: Annotated[
        str | None,
        typer.Option(
            "--fallback",
            help="When no FR has R: 'nearest' takes the FRs of the nearest relationships"
            " (beyond the paper; docs/model.md).",
            rich_help_panel=RUN,
        ),
    ] = None,
    scenario: ScenarioOption = DEFAULT_SCENARIO,
    seed: SeedOption = 0,
    as_json: JsonOption = False,
    out: OutOption = None,
) -> None:
    """Explain an adaptation B_curr → B_adapt (Algorithm 1): what would the operator have said?"""
    _check_selector(method)
    from trustcli.core.explanation import FALLBACKS

    if fallback is not None and fallback not in FALLBACKS:
        raise InputError(
            f"unknown fallback '{fallback}' (known: {', '.join(FALLBACKS)})", source="--fallback"
        )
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
    world = scenario_from(scenario)
    base = load_feedback_base(shipped(feedback_base), world)
    if pairs is not None:
        todo = load_pairs(shipped(pairs), world)
    else:
        todo = [(load_behavior(b_curr, world, "--from"), load_behavior(b_adapt, world, "--to"))]
    for i, (b_from, b_to) in enumerate(todo):
        if b_from == b_to:
            where = f"pair {i}" if pairs is not None else "--from, --to"
            raise InputError(
                f"the two behaviors are the same ({b_from}): nothing was adapted",
                source=str(pairs) if pairs else "trust explain",
                place=where,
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


@app.command()
def simulate(
    behavior: Annotated[
        str,
        typer.Option(
            "--behavior",
            "-b",
            help="A behavior file, or inline 'speed=1.0,…'.",
            rich_help_panel=FILES,
        ),
    ],
    operator: OperatorOption = None,
    scenario: ScenarioOption = DEFAULT_SCENARIO,
    runs: Annotated[
        int, typer.Option("--runs", "-n", help="How many commands to run.", rich_help_panel=RUN)
    ] = 1,
    seed: SeedOption = 0,
    out: Annotated[
        Path | None,
        typer.Option(
            "--out",
            "-o",
            help="Write the runs here as JSON Lines (.jsonl), one kind: run record a line.",
            rich_help_panel=OUTPUT,
        ),
    ] = None,
    render: Annotated[
        Path | None,
        typer.Option(
            "--render",
            help="Draw the first run over the map (.png, .svg or .pdf).",
            rich_help_panel=OUTPUT,
        ),
    ] = None,
    as_json: Annotated[
        bool,
        typer.Option(
            "--json",
            help="Print the runs as JSON Lines instead of the summary.",
            rich_help_panel=OUTPUT,
        ),
    ] = False,
    show_trust: Annotated[
        bool,
        typer.Option(
            "--trust",
            help="Add the running inverse trust estimate: to the summary, and as `trust` and"
            " `verdict` in each run record.",
            rich_help_panel=OUTPUT,
        ),
    ] = False,
    render_trust: Annotated[
        Path | None,
        typer.Option(
            "--render-trust",
            help="Plot the trust estimate over the runs (.png, .svg or .pdf).",
            rich_help_panel=OUTPUT,
        ),
    ] = None,
    tau_t: TauTOption = 5.0,
    tau_u: TauUOption = -5.0,
    weights: WeightsOption = "uniform",
    reason_weights: ReasonWeightsOption = None,
) -> None:
    """Run the patrol command N times with one behavior, watched by one simulated operator."""
    from trustcli.sim.campaign import Summary
    from trustcli.sim.campaign import simulate as run_campaign
    from trustcli.sim.world import load_patrol

    if not 1 <= runs <= MAX_RUNS:
        raise InputError(f"must be in 1 … {MAX_RUNS:,}, not {runs}", source="--runs")
    operators = _operators(operator)
    if len(operators) != 1:
        raise InputError("simulate watches with one operator: name one", source="--operator")
    (operator,) = operators
    rng_from(seed)
    trust = _trust_options(tau_t, tau_u, weights, reason_weights)
    for path, suffixes in (
        (out, (".jsonl", ".json")),
        (render, (".png", ".svg", ".pdf")),
        (render_trust, (".png", ".svg", ".pdf")),
    ):
        if path is not None:
            check_writable(path)
            if path.suffix.lower() not in suffixes:
                raise InputError(f"name it {' or '.join(suffixes)}", source=str(path))
    refuse_overwriting_inputs(
        {"--out": out, "--render": render, "--render-trust": render_trust},
        [shipped(scenario), None if "=" in behavior else shipped(behavior)],
    )
    patrol = load_patrol(shipped(scenario))
    patrol.operator(operator)
    chosen = load_behavior(behavior, patrol.scenario, "--behavior")
    from trustcli.sim.engine import compile_kernels

    compile_kernels(note=lambda text: print(text, file=sys.stderr))

    from trustcli.report import progress_bar

    with progress_bar("runs", runs, quiet=as_json) as advance:
        results = list(
            run_campaign(
                patrol,
                chosen,
                operator,
                runs,
                seed,
                record_paths=render is not None,
                progress=advance,
            )
        )
    from trustcli.core.trust import Command

    commands = [
        Command(r.outcome, r.interruption.reason if r.interruption else r.failure) for r in results
    ]
    estimates = [trust.estimate(commands[: k + 1]) for k in range(len(commands))]
    records = [r.record() for r in results]
    if show_trust:
        for record, estimate in zip(records, estimates):
            record["trust"] = estimate
            record["verdict"] = trust.verdict(estimate)
    lines = "".join(json.dumps(r, ensure_ascii=False) + "\n" for r in records)
    if out is not None:
        write_atomic(out, lines)
    if render is not None:
        from trustcli.render import render_run

        render_run(patrol, results[0], render)
    if render_trust is not None:
        from trustcli.render import render_trust_estimate

        render_trust_estimate(
            estimates,
            trust,
            render_trust,
            title=f"{chosen} with the {operator} operator (seed {seed})",
        )
    if as_json:
        sys.stdout.write(lines)
        return
    from trustcli.report import print_simulation, print_trust

    print_simulation(Summary.of(results), chosen, patrol.operator(operator), seed)
    if show_trust:
        print_trust(estimates, trust)
    written = [str(p) for p in (out, render, render_trust) if p is not None]
    if written:
        print(f"→ {', '.join(written)}")


def _trust_options(
    threshold_t: float, threshold_u: float, weights: str, reason_weights: str | None
) -> Any:
    """The InverseTrust of the command line's --tau-t, --tau-u, --weights, --reason-weights."""
    from trustcli.core.trust import InverseTrust

    table: dict[str, float] = {}
    for item in filter(None, (part.strip() for part in (reason_weights or "").split(","))):
        reason, sep, value = item.partition("=")
        try:
            table[reason.strip()] = float(value)
        except ValueError:
            raise InputError(
                f"'{item}' is not of the form reason=weight", source="--reason-weights"
            ) from None
        if not sep or not reason.strip():
            raise InputError(
                f"'{item}' is not of the form reason=weight", source="--reason-weights"
            )
    if table and weights != "per-reason":
        raise InputError("goes with --weights per-reason", source="--reason-weights")
    from trustcli.core.trust import WEIGHT_KEYS

    try:
        trust = InverseTrust(threshold_t, threshold_u, weights, reason_weights=table)
    except InputError as error:
        where = (
            "--reason-weights"
            if error.loc
            else "--tau-t/--tau-u"
            if "threshold" in error.problem
            else "--weights"
        )
        raise InputError(error.problem, source=where) from None
    try:
        trust.check_reasons(WEIGHT_KEYS)
    except InputError as error:
        raise InputError(error.problem, source="--reason-weights") from None
    return trust


@app.command()
def adapt(
    context: typer.Context,
    case_base: Annotated[
        Path | None,
        typer.Option(
            "--case-base",
            "-c",
            metavar="FILE",
            help="Adaptation case base (kind: adaptation-case-base) to retrieve from.",
            rich_help_panel=FILES,
        ),
    ] = None,
    evaluated: Annotated[
        Path | None,
        typer.Option(
            "--evaluated",
            "-e",
            metavar="FILE",
            help="E_past (kind: evaluated-pairs); the last"
            " pair's behavior is the one adapted from.",
            rich_help_panel=FILES,
        ),
    ] = None,
    feedback_base: Annotated[
        Path | None,
        typer.Option(
            "--feedback-base",
            "-f",
            metavar="FILE",
            help="Feedback base (kind: feedback-base) to explain each adaptation with.",
            rich_help_panel=FILES,
        ),
    ] = None,
    use_feedback: Annotated[
        Path | None,
        typer.Option(
            "--use-feedback",
            metavar="FILE",
            help="With --learn: adapt at once to explicit feedback,"
            " looked up in this feedback base.",
            rich_help_panel=FILES,
        ),
    ] = None,
    method: MethodOption = "highest-count",
    learn: Annotated[
        bool,
        typer.Option(
            "--learn", help="Learn a case base from trust-guided sessions.", rich_help_panel=RUN
        ),
    ] = False,
    operator: OperatorOption = None,
    cases: Annotated[
        int,
        typer.Option(
            "--cases",
            help="With --learn: stop when this many cases are stored.",
            rich_help_panel=RUN,
        ),
    ] = 25,
    feedback_rate: Annotated[
        float,
        typer.Option(
            "--feedback-rate",
            help="With --learn: probability that the"
            " operator's feedback on an interruption reaches the agent.",
            rich_help_panel=RUN,
        ),
    ] = 1.0,
    step: Annotated[
        int,
        typer.Option(
            "--step",
            help="With --learn: values each component moves on explicit feedback.",
            rich_help_panel=RUN,
        ),
    ] = 2,
    adapt_with: Annotated[
        Learning,
        typer.Option(
            "--adapt-with",
            help="With --learn: 'search' (no cases: the paper's"
            " Patrol Random) or 'case-base' (the cases learned so far).",
            rich_help_panel=RUN,
        ),
    ] = "search",
    max_behaviors: Annotated[
        int,
        typer.Option(
            "--max-behaviors",
            help="With --learn: give a session up after this many behaviors.",
            rich_help_panel=RUN,
        ),
    ] = 30,
    max_commands: Annotated[
        int,
        typer.Option(
            "--max-commands",
            help="With --learn: give a session up when one behavior has run this many"
            " commands without reaching a threshold.",
            rich_help_panel=RUN,
        ),
    ] = 200,
    tau_t: TauTOption = 5.0,
    tau_u: TauUOption = -5.0,
    weights: WeightsOption = "uniform",
    reason_weights: ReasonWeightsOption = None,
    scenario: ScenarioOption = DEFAULT_SCENARIO,
    seed: SeedOption = 0,
    as_json: JsonOption = False,
    out: Annotated[
        Path | None,
        typer.Option(
            "--out",
            "-o",
            help="The next behavior (kind: behavior); with --learn, the case base.",
            rich_help_panel=OUTPUT,
        ),
    ] = None,
    log: Annotated[
        Path | None,
        typer.Option(
            "--log",
            help="With --learn: the session log, JSON Lines (.jsonl), one event a line.",
            rich_help_panel=OUTPUT,
        ),
    ] = None,
) -> None:
    """Adapt a behavior by case-based reasoning; or, with --learn, learn a case base."""
    _check_selector(method)
    _check_mode(
        context,
        "--learn" if learn else None,
        only_learn=(
            "operator",
            "cases",
            "feedback_rate",
            "use_feedback",
            "step",
            "adapt_with",
            "max_behaviors",
            "max_commands",
            "tau_t",
            "tau_u",
            "weights",
            "reason_weights",
            "log",
        ),
        only_retrieve=("case_base", "evaluated"),
    )
    rng_from(seed)
    for path in (out, log):
        if path is not None:
            check_writable(path)
    refuse_overwriting_inputs(
        {"--out": out, "--log": log},
        [shipped(p) for p in (case_base, evaluated, feedback_base, use_feedback, scenario) if p],
    )
    if learn:
        _learn(
            operator,
            cases,
            max_commands,
            feedback_rate,
            use_feedback,
            feedback_base,
            method,
            step,
            adapt_with,
            max_behaviors,
            _trust_options(tau_t, tau_u, weights, reason_weights),
            scenario,
            seed,
            as_json,
            out,
            log,
        )
        return
    if case_base is None or evaluated is None:
        raise InputError("give --case-base and --evaluated (or --learn)", source="trust adapt")
    from trustcli.files.load import (
        behavior_data,
        load_case_base,
        load_evaluated_pairs,
    )
    from trustcli.sim.session import retrieval_data

    world = scenario_from(scenario)
    base = load_case_base(shipped(case_base), world)
    past = load_evaluated_pairs(shipped(evaluated), world)
    explain_with = (
        None if feedback_base is None else load_feedback_base(shipped(feedback_base), world)
    )
    rng = rng_from(seed)
    retrieval = base.retrieve(past, [e.behavior for e in past], rng)
    record: dict[str, Any] = {
        "kind": "adaptation",
        "schema_version": 1,
        "from": past[-1].behavior.as_dict(),
        "retrieval": retrieval_data(retrieval, shown=10),
    }
    explanation = None
    if explain_with is not None:
        explanation = find_explanation(
            past[-1].behavior, retrieval.proposed, explain_with, method, rng
        )
        record["explanation"] = explanation_data(explanation, world)
    if out is not None:
        from trustcli.files import write_document

        write_document(out, behavior_data(retrieval.proposed, world))
    if as_json:
        print(json.dumps(record, indent=2, ensure_ascii=False))
        return
    from trustcli.report import print_adaptation

    print_adaptation(retrieval, past, base, explanation)
    if out is not None:
        print(f"→ {out}")


def _check_mode(context, mode: str | None, *, only_learn, only_retrieve) -> None:
    """InputError for an option given on the command line that the chosen mode ignores."""
    # typer's own option parser (typer._click), which says where each value came from
    from typer._click.core import ParameterSource

    given = {
        p.name: max(p.opts, key=len)
        for p in context.command.params
        if context.get_parameter_source(p.name) == ParameterSource.COMMANDLINE
    }
    unused = [given[n] for n in (only_retrieve if mode else only_learn) if n in given]
    if unused:
        raise InputError(
            f"{', '.join(unused)} only applies " + ("without --learn" if mode else "with --learn"),
            source="trust adapt",
        )


def _learn(
    operator,
    cases,
    max_commands,
    feedback_rate,
    use_feedback,
    feedback_base,
    method,
    step,
    adapt_with,
    max_behaviors,
    trust,
    scenario,
    seed,
    as_json,
    out,
    log,
) -> None:
    """`trust adapt --learn`: sessions until `cases` cases; the case base and the log."""
    from trustcli.files.load import case_base_data
    from trustcli.sim.session import LEARNING, SessionSettings, learn_case_base
    from trustcli.sim.world import load_patrol

    if out is None:
        raise InputError("--learn needs --out CASEBASE", source="trust adapt")
    operators = _operators(operator)
    if not 1 <= cases <= MAX_CASES:
        raise InputError(f"must be in 1 … {MAX_CASES:,}, not {cases}", source="--cases")
    if not 1 <= max_commands <= MAX_RUNS:
        raise InputError(
            f"must be in 1 … {MAX_RUNS:,}, not {max_commands}", source="--max-commands"
        )
    if not 0.0 <= feedback_rate <= 1.0:
        raise InputError(
            f"must be a probability in [0, 1], not {feedback_rate}", source="--feedback-rate"
        )
    if step < 1:
        raise InputError(f"must be at least 1, not {step}", source="--step")
    if max_behaviors < 2:
        raise InputError(f"must be at least 2, not {max_behaviors}", source="--max-behaviors")
    adapt_with = str(adapt_with)
    if adapt_with not in LEARNING:
        raise InputError(
            f"unknown strategy '{adapt_with}' (known: {', '.join(LEARNING)})", source="--adapt-with"
        )
    patrol = load_patrol(shipped(scenario))
    for name in operators:
        patrol.operator(name)
    world = patrol.scenario
    settings = SessionSettings(
        trust=trust,
        max_behaviors=max_behaviors,
        feedback_rate=feedback_rate,
        explain_with=None
        if feedback_base is None
        else load_feedback_base(shipped(feedback_base), world),
        selector=method,
        use_feedback=None
        if use_feedback is None
        else load_feedback_base(shipped(use_feedback), world),
        step=step,
        max_commands=max_commands,
    )
    from trustcli.report import learning_progress, print_learning
    from trustcli.sim.engine import compile_kernels

    compile_kernels(note=lambda text: print(text, file=sys.stderr))
    lines: list[str] = []
    sessions = []
    with learning_progress(cases, quiet=as_json) as progress:
        for result, base in learn_case_base(
            patrol, operators, cases, settings, seed, adapt_with=adapt_with, on_run=progress.run
        ):
            lines.extend(json.dumps(e, ensure_ascii=False) + "\n" for e in result.events)
            sessions.append(result)
            progress.session(len(base))
    header = (
        f"Learned by `trust adapt --learn --operator {','.join(operators)} --cases {cases}"
        f" --seed {seed} --adapt-with {adapt_with}`\n"
        f"({len(sessions)} sessions, {sum(s.runs for s in sessions)} commands)."
    )
    from trustcli.files import write_document

    write_document(out, case_base_data(base, world), header)
    if log is not None:
        write_atomic(log, "".join(lines))
    capped = sum(s.capped for s in sessions)
    if len(base) < cases or capped:
        print(
            f"note: {capped} of {len(sessions)} sessions gave up after --max-commands"
            f" {max_commands} commands of one behavior; {len(base)} of {cases} cases learned"
            + ("" if len(base) == cases else f" (sessions are capped at {50 * cases:,})"),
            file=sys.stderr,
        )
    if as_json:
        print(
            json.dumps(
                {
                    "sessions": len(sessions),
                    "cases": len(base),
                    "runs": sum(s.runs for s in sessions),
                }
            )
        )
        return
    print_learning(sessions, base, out)


@app.command("learn-feedback")
def learn_feedback_command(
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


@app.command()
def evaluate(
    experiment: Annotated[
        Path,
        typer.Argument(
            metavar="EXPERIMENT",
            help="Experiment file (kind: experiment); the shipped ones are"
            " scenarios/quick.yaml and scenarios/paper.yaml.",
        ),
    ] = Path("scenarios/quick.yaml"),
    trials: Annotated[
        int | None,
        typer.Option(
            "--trials",
            help="Trials per repetition (default: the experiment file's).",
            rich_help_panel=RUN,
        ),
    ] = None,
    repetitions: Annotated[
        int | None,
        typer.Option(
            "--repetitions",
            help="Repetitions (default: the experiment file's).",
            rich_help_panel=RUN,
        ),
    ] = None,
    workers: Annotated[
        int | None,
        typer.Option(
            "--workers", "-w", help="Worker processes (default: every core).", rich_help_panel=RUN
        ),
    ] = None,
    scheduler: Annotated[
        str | None,
        typer.Option(
            "--scheduler",
            help="Run on the Dask cluster at tcp://HOST:PORT (extra trustcli\\[distributed]).",
            rich_help_panel=RUN,
        ),
    ] = None,
    seed: Annotated[
        int | None,
        typer.Option("--seed", help="Override the experiment's seed.", rich_help_panel=RUN),
    ] = None,
    out: Annotated[
        Path,
        typer.Option(
            "--out",
            "-o",
            help="Folder for results.json, report.md, the figures and the repetitions.",
            rich_help_panel=OUTPUT,
        ),
    ] = Path("evaluation"),
    resume: Annotated[
        bool,
        typer.Option(
            "--resume",
            help="Keep the repetitions already in --out that were computed from exactly these"
            " inputs.",
            rich_help_panel=RUN,
        ),
    ] = False,
    figure_format: Annotated[
        FigureFormat,
        typer.Option(
            "--format",
            help="Format of fig1 and fig2: png (300 dpi), svg or pdf.",
            rich_help_panel=OUTPUT,
        ),
    ] = FigureFormat.png,
    as_json: JsonOption = False,
) -> None:
    """Reproduce the paper's evaluation (§5): do the explanations match the operator?"""
    import signal

    from trustcli.evaluation.executors import EvaluationStopped, check_scheduler
    from trustcli.evaluation.experiment import load_experiment
    from trustcli.evaluation.run import Terminated, run_experiment
    from trustcli.files.preconditions import check_folder_writable

    if out.exists() and not out.is_dir():
        raise InputError("is a file, not a folder", source=str(out))
    if not out.parent.is_dir():
        raise InputError(f"cannot be written: no folder '{out.parent}'", source=str(out))
    check_folder_writable(out if out.is_dir() else out.parent, str(out))
    count = workers if workers is not None else (os.cpu_count() or 1)
    if not 1 <= count <= 1024:
        raise InputError(f"must be in 1 … 1024, not {count}", source="--workers")
    if scheduler is not None:
        check_scheduler(scheduler)
    loaded = load_experiment(shipped(experiment), trials=trials, repetitions=repetitions, seed=seed)
    from trustcli.report import print_evaluation, progress_bar
    from trustcli.sim.engine import compile_kernels

    # Once per install, here in the parent: the workers then load the kernels' machine code.
    compile_kernels(note=lambda text: print(text, file=sys.stderr))

    def terminated(signum, frame):
        raise Terminated()

    previous = signal.signal(signal.SIGTERM, terminated)
    total = loaded.trials * loaded.repetitions
    try:
        with progress_bar("trials", total, quiet=as_json) as advance:
            results = run_experiment(
                loaded,
                out,
                (trials, repetitions, seed),
                workers=count,
                scheduler=scheduler,
                resume=resume,
                progress=advance,
                note=lambda text: print(text, file=sys.stderr),
            )
    except EvaluationStopped as stop:
        fail(str(stop), stop.code)
    finally:
        signal.signal(signal.SIGTERM, previous)
    from trustcli.evaluation.report_md import evaluation_markdown
    from trustcli.render import render_evaluation

    render_evaluation(results, out, figure_format.value)
    write_atomic(out / "report.md", evaluation_markdown(results, figure_format.value))
    if as_json:
        print(json.dumps(results, indent=1))
        return
    print_evaluation(results, out)


@app.command()
def schema(
    kind: Annotated[
        str | None,
        typer.Argument(help=f"File kind: {', '.join(KINDS)}. Without one, list the kinds."),
    ] = None,
    out: OutOption = None,
) -> None:
    """Print the JSON Schema of a file kind."""
    if kind is None:
        if out is not None:
            raise InputError("name the KIND whose schema to write", source="--out")
        for name, model in KINDS.items():
            print(f"{name:21} {(model.__doc__ or '').strip().splitlines()[0]}")
        return
    if kind not in KINDS:
        raise InputError(f"unknown file kind '{kind}' (known: {', '.join(KINDS)})", source="KIND")
    text = json.dumps(KINDS[kind].model_json_schema(by_alias=True), indent=2) + "\n"
    if out is not None:
        check_writable(out)
        write_atomic(out, text)
    else:
        sys.stdout.write(text)


@app.command()
def init(
    folder: Annotated[
        Path, typer.Argument(metavar="DIR", help="A new or empty folder to copy them into.")
    ],
) -> None:
    """Copy the shipped scenarios, case bases and examples into DIR, to edit and run."""
    import shutil

    if folder.exists() and (not folder.is_dir() or any(folder.iterdir())):
        raise InputError(
            "is not an empty folder: name a new or empty one"
            if folder.is_dir()
            else "is a file, not a folder",
            source=str(folder),
        )
    if not folder.parent.is_dir():
        raise InputError(f"cannot be written: no folder '{folder.parent}'", source=str(folder))
    from trustcli.files.preconditions import check_folder_writable

    check_folder_writable(folder if folder.is_dir() else folder.parent, str(folder))
    root = shipped_root()
    staging = folder.parent / f".{folder.name}.init.tmp"
    shutil.rmtree(staging, ignore_errors=True)
    copied = []
    try:
        for part in SHIPPED:
            (staging / part).mkdir(parents=True)
            sources = (p for pattern in ("*.yaml", "*.jsonl") for p in (root / part).glob(pattern))
            for source in sorted(sources):
                shutil.copyfile(source, staging / part / source.name)
                copied.append(f"{part}/{source.name}")
        if folder.exists():
            folder.rmdir()
        staging.rename(folder)  # all of it or nothing
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    print(f"{len(copied)} files → {folder}: {', '.join(f'{p}/' for p in SHIPPED)}")
    print(f"Try: cd {folder} && trust evaluate scenarios/quick.yaml")


def _version(value: bool) -> None:
    if value:
        print(f"trust {__version__}")
        raise typer.Exit()


from trustcli.study.cli import study_app  # noqa: E402  (`trust study …`, docs/study.md)

app.add_typer(study_app, name="study")


@app.callback()
def _root(
    version: Annotated[
        bool,
        typer.Option("--version", callback=_version, is_eager=True, help="Print the version."),
    ] = False,
) -> None:
    """trust: estimate trust, adapt behavior, and explain each adaptation."""


def fail(message: str, code: int) -> None:
    """One line on stderr (red on a terminal), then exit."""
    line = f"error: {message}"
    if sys.stderr.isatty() and not os.environ.get("NO_COLOR"):  # https://no-color.org
        line = f"\x1b[31m{line}\x1b[0m"
    print(line, file=sys.stderr)
    sys.exit(code)


class _PipeClosed(Exception):
    """stdout's reader went away (`trust … | head`)."""


class _Interrupted(Exception):
    """Ctrl-C during a command."""


def _guarded(callback):
    """`callback`, with a closed pipe and Ctrl-C raised as our own exceptions: typer's main
    would turn them into a silent exit 1 and a silent 130 before `main` could say anything."""
    import functools

    @functools.wraps(callback)
    def run(*args, **kwargs):
        try:
            return callback(*args, **kwargs)
        except BrokenPipeError:
            raise _PipeClosed() from None
        except KeyboardInterrupt:
            raise _Interrupted() from None

    return run


def _guard(typer_app: typer.Typer) -> None:
    for registered in typer_app.registered_commands:
        if not getattr(registered.callback, "__wrapped__", None):
            registered.callback = _guarded(registered.callback)
    for group in typer_app.registered_groups:
        _guard(group.typer_instance)


def _pipe_closed(console) -> None:
    """A reader that stopped reading (`trust … | head`) is no failure: exit 0, quietly."""
    console.quiet = True
    os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    raise SystemExit(0)


def main(argv: list[str] | None = None) -> Any:
    """The console script: run the app, turning every user mistake into one line and exit 2."""
    from rich.console import Console

    # rich (our tables and typer's help alike) exits 1 on a closed pipe; this process says 0.
    Console.on_broken_pipe = _pipe_closed
    _guard(app)
    command = typer.main.get_command(app)
    if not (sys.argv[1:] if argv is None else argv):
        argv = ["--help"]  # help is the answer to a bare `trust`, not an error
    try:
        code = command.main(args=argv, prog_name="trust", standalone_mode=False)
    except InputError as error:
        fail(str(error), 2)
    except typer.Exit as done:
        sys.exit(done.exit_code)
    except typer.Abort:
        fail("aborted", 1)
    except TyperException as error:  # the option parser's usage errors
        context = getattr(error, "ctx", None)
        where = f"{context.command_path}: " if context is not None else ""
        fail(where + error.format_message(), 2)
    except (KeyboardInterrupt, _Interrupted):
        fail("interrupted", 130)
    except (BrokenPipeError, _PipeClosed):
        # The reader went away (`trust … | head`): it has what it wanted; nothing left to say.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        sys.exit(0)
    except Exception as error:
        if os.environ.get("TRUST_DEBUG"):
            traceback.print_exc()
        fail(f"internal error: {type(error).__name__}: {error} (TRUST_DEBUG=1 shows where)", 1)
    sys.exit(code if isinstance(code, int) else 0)
