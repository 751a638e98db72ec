"""`trust adapt`: case-based adaptation from E_past; with --learn, a case base learned."""

from __future__ import annotations

import json
import sys
from dataclasses import replace
from pathlib import Path
from typing import Annotated

import typer

from trustcli.cli.options import (
    DEFAULT_SCENARIO,
    MAX_CASES,
    MAX_RUNS,
    OUTPUT,
    RUN,
    EstimatorOption,
    EstimatorParamsOption,
    FigureWidthOption,
    JsonOption,
    Learning,
    MethodOption,
    OperatorOption,
    ReasonWeightsOption,
    ScenarioOption,
    SeedOption,
    TauTOption,
    TauUOption,
    WeightsOption,
    check_json_lines,
    check_mode,
    check_operators,
    check_selector,
    estimator_options,
    file_option,
    operator_names,
    rng_from,
    scenario_from,
    trust_options,
)
from trustcli.core.agent import SessionSettings
from trustcli.errors import InputError
from trustcli.files import load_feedback_base, shipped, write_atomic, write_document
from trustcli.files.preconditions import (
    PICTURE_NAMES,
    check_picture,
    check_writable,
    refuse_overwriting_inputs,
)

#: The options that only `--learn` reads, and those only plain retrieval reads.
ONLY_LEARN = (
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
    "estimator",
    "estimator_params",
    "log",
    "render_trust",
    "figure_width",
)
ONLY_RETRIEVE = ("case_base", "evaluated")


CaseBaseOption = Annotated[
    Path | None,
    file_option(
        "--case-base",
        "-c",
        help="Adaptation case base (kind: adaptation-case-base) to retrieve from.",
    ),
]
EvaluatedOption = Annotated[
    Path | None,
    file_option(
        "--evaluated",
        "-e",
        help="E_past (kind: evaluated-pairs); the last pair's behavior is the one adapted from.",
    ),
]
FeedbackBaseOption = Annotated[
    Path | None,
    file_option(
        "--feedback-base",
        "-f",
        help="Feedback base (kind: feedback-base) to explain each adaptation with.",
    ),
]
UseFeedbackOption = Annotated[
    Path | None,
    file_option(
        "--use-feedback",
        help="With --learn: adapt at once to explicit feedback, looked up in this feedback base.",
    ),
]
LearnOption = Annotated[
    bool,
    typer.Option(
        "--learn", help="Learn a case base from trust-guided sessions.", rich_help_panel=RUN
    ),
]
CasesOption = Annotated[
    int,
    typer.Option(
        "--cases",
        help="With --learn: stop when this many cases are stored.",
        rich_help_panel=RUN,
    ),
]
FeedbackRateOption = Annotated[
    float,
    typer.Option(
        "--feedback-rate",
        help="With --learn: probability that the"
        " operator's feedback on an interruption reaches the agent.",
        rich_help_panel=RUN,
    ),
]
StepOption = Annotated[
    int,
    typer.Option(
        "--step",
        help="With --learn: values each component moves on explicit feedback.",
        rich_help_panel=RUN,
    ),
]
AdaptWithOption = Annotated[
    Learning,
    typer.Option(
        "--adapt-with",
        help="With --learn: 'search' (no cases: the paper's"
        " Patrol Random) or 'case-base' (the cases learned so far).",
        rich_help_panel=RUN,
    ),
]
MaxBehaviorsOption = Annotated[
    int,
    typer.Option(
        "--max-behaviors",
        help="With --learn: give a session up after this many behaviors.",
        rich_help_panel=RUN,
    ),
]
MaxCommandsOption = Annotated[
    int,
    typer.Option(
        "--max-commands",
        help="With --learn: give a session up when one behavior has run this many"
        " commands without reaching a threshold.",
        rich_help_panel=RUN,
    ),
]
AdaptOutOption = Annotated[
    Path | None,
    typer.Option(
        "--out",
        "-o",
        help="The next behavior (kind: behavior); with --learn, the case base.",
        rich_help_panel=OUTPUT,
    ),
]
LogOption = Annotated[
    Path | None,
    typer.Option(
        "--log",
        help="With --learn: the session log, JSON Lines, one event a line (name it .jsonl).",
        rich_help_panel=OUTPUT,
    ),
]
RenderTrustOption = Annotated[
    Path | None,
    typer.Option(
        "--render-trust",
        help="With --learn: plot Trust_B over the first session, its adaptations and"
        f" explanations marked ({PICTURE_NAMES}).",
        rich_help_panel=OUTPUT,
    ),
]


def adapt(
    context: typer.Context,
    case_base: CaseBaseOption = None,
    evaluated: EvaluatedOption = None,
    feedback_base: FeedbackBaseOption = None,
    use_feedback: UseFeedbackOption = None,
    method: MethodOption = "highest-count",
    learn: LearnOption = False,
    operator: OperatorOption = None,
    cases: CasesOption = 25,
    feedback_rate: FeedbackRateOption = 1.0,
    step: StepOption = 2,
    adapt_with: AdaptWithOption = "search",
    max_behaviors: MaxBehaviorsOption = 30,
    max_commands: MaxCommandsOption = 200,
    tau_t: TauTOption = 5.0,
    tau_u: TauUOption = -5.0,
    weights: WeightsOption = "uniform",
    reason_weights: ReasonWeightsOption = None,
    estimator: EstimatorOption = "inverse-trust",
    estimator_params: EstimatorParamsOption = None,
    scenario: ScenarioOption = DEFAULT_SCENARIO,
    seed: SeedOption = 0,
    as_json: JsonOption = False,
    out: AdaptOutOption = None,
    log: LogOption = None,
    render_trust: RenderTrustOption = None,
    figure_width: FigureWidthOption = "column",
) -> None:
    """Adapt a behavior by case-based reasoning; or, with --learn, learn a case base."""
    check_selector(method)
    check_mode(
        context,
        "--learn" if learn else None,
        only_learn=ONLY_LEARN,
        only_retrieve=ONLY_RETRIEVE,
    )
    rng = rng_from(seed)
    for path in (out, log, render_trust):
        if path is not None:
            check_writable(path)
    if render_trust is not None:
        check_picture(render_trust)
    from trustcli.evaluation.figures import figure_width as width_in

    width = width_in(figure_width)
    refuse_overwriting_inputs(
        {"--out": out, "--log": log, "--render-trust": render_trust},
        [shipped(p) for p in (case_base, evaluated, feedback_base, use_feedback, scenario) if p],
    )
    check_json_lines(log, "the session events")
    if not learn:
        _retrieve(case_base, evaluated, feedback_base, method, scenario, rng, as_json, out)
        return
    trust = trust_options(tau_t, tau_u, weights, reason_weights)
    if out is None:
        raise InputError("--learn needs --out CASEBASE", source="trust adapt")
    operators = operator_names(operator)
    for value, high, option in (
        (cases, MAX_CASES, "--cases"),
        (max_commands, MAX_RUNS, "--max-commands"),
    ):
        if not 1 <= value <= high:
            raise InputError(f"must be in 1 … {high:,}, not {value}", source=option)
    from trustcli.sim.session import check_learning

    try:  # learning's checks and the settings' own, before the world is loaded
        check_learning(cases, max_behaviors, str(adapt_with))
        settings = SessionSettings(
            trust=trust,
            max_behaviors=max_behaviors,
            feedback_rate=feedback_rate,
            selector=method,
            step=step,
            max_commands=max_commands,
        )
    except InputError as error:  # its place is the setting's name: name the option instead
        option = "--" + error.place.replace("_", "-") if error.place else "trust adapt"
        raise InputError(error.problem, source=option) from None
    try:
        trust.check_reachable(max_commands)
    except InputError as error:
        raise error.within(source="--tau-t/--tau-u") from None
    trust = estimator_options(estimator, estimator_params, trust, max_commands=max_commands)
    from trustcli.sim.world import load_patrol

    patrol = load_patrol(shipped(scenario))
    check_operators(patrol, operators)
    world = patrol.scenario
    settings = replace(
        settings,
        trust=trust,
        explain_with=None
        if feedback_base is None
        else load_feedback_base(shipped(feedback_base), world),
        use_feedback=None
        if use_feedback is None
        else load_feedback_base(shipped(use_feedback), world),
    )
    sessions = _learn(patrol, operators, cases, settings, str(adapt_with), seed, out, log, as_json)
    if render_trust is not None and sessions:
        from trustcli.render import render_session_trust

        render_session_trust(sessions[0].events, trust, render_trust, width)
        if not as_json:
            print(f"→ {render_trust} (session 1)")


def _retrieve(case_base, evaluated, feedback_base, method, scenario, rng, as_json, out) -> None:
    """`trust adapt`: B_adapt from E_past (the last pair's behavior is the one left)."""
    if case_base is None or evaluated is None:
        raise InputError("give --case-base and --evaluated (or --learn)", source="trust adapt")
    from trustcli.core.agent import adapt as adapt_from
    from trustcli.files.events import adaptation_record
    from trustcli.files.load import behavior_data, load_case_base, load_evaluated_pairs

    world = scenario_from(scenario)
    base = load_case_base(shipped(case_base), world)
    past = load_evaluated_pairs(shipped(evaluated), world)
    explain_with = (
        None if feedback_base is None else load_feedback_base(shipped(feedback_base), world)
    )
    settings = SessionSettings(explain_with=explain_with, selector=method)
    adaptation = adapt_from(base, past, [e.behavior for e in past], rng, settings)
    if out is not None:
        write_document(out, behavior_data(adaptation.to, world))
    if as_json:
        print(json.dumps(adaptation_record(adaptation, world), indent=2, ensure_ascii=False))
        return
    from trustcli.report import print_adaptation

    print_adaptation(adaptation.retrieval, past, base, adaptation.explanation)
    if out is not None:
        print(f"→ {out}")


def _learn(patrol, operators, cases, settings, adapt_with, seed, out, log, as_json) -> list:
    """`trust adapt --learn`: sessions until `cases` cases; the case base and the log.
    Returns the sessions run."""
    from trustcli.files.load import case_base_data
    from trustcli.report import learning_progress
    from trustcli.sim.precompile import compile_kernels
    from trustcli.sim.session import SESSIONS_PER_CASE, learn_case_base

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
    estimator = ""  # the paper's inverse trust goes unsaid, as it always went
    if settings.trust.name != "inverse-trust":
        described = settings.trust.describe()
        parameters = ",".join(f"{k}={v:g}" for k, v in described.items() if k != "name")
        estimator = f" --estimator {described['name']} --estimator-params {parameters}"
    header = (
        f"Learned by `trust adapt --learn --operator {','.join(operators)} --cases {cases}"
        f" --seed {seed} --adapt-with {adapt_with}{estimator}`\n"
        f"({len(sessions)} sessions, {sum(s.runs for s in sessions)} commands)."
    )
    write_document(out, case_base_data(base, patrol.scenario), header)
    if log is not None:
        write_atomic(log, "".join(lines))
    capped = sum(s.capped for s in sessions)
    if len(base) < cases or capped:
        print(
            f"note: {capped} of {len(sessions)} sessions gave up after --max-commands"
            f" {settings.max_commands} commands of one behavior;"
            f" {len(base)} of {cases} cases learned"
            + (
                ""
                if len(base) == cases
                else f" (sessions are capped at {SESSIONS_PER_CASE * cases:,})"
            ),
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
        return sessions
    from trustcli.report import print_learning

    print_learning(sessions, base, out)
    return sessions
