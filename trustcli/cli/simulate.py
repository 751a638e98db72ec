"""`trust simulate`: the patrol command N times with one behavior and one operator."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated

import typer

from trustcli.cli.options import (
    DEFAULT_SCENARIO,
    FILES,
    MAX_RUNS,
    OUTPUT,
    RUN,
    EstimatorOption,
    EstimatorParamsOption,
    FigureWidthOption,
    OperatorOption,
    ReasonWeightsOption,
    ScenarioOption,
    SeedOption,
    TauTOption,
    TauUOption,
    WeightsOption,
    check_json_lines,
    check_operators,
    estimator_options,
    operator_names,
    rng_from,
    trust_options,
)
from trustcli.errors import InputError, Stopped
from trustcli.files import load_behavior, shipped
from trustcli.files.preconditions import (
    PICTURE_NAMES,
    check_picture,
    check_writable,
    refuse_overwriting_inputs,
)
from trustcli.files.write import LineStream
from trustcli.stopping import Terminated, exit_code, signal_name, sigterm_raises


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
            help="Write the runs here as JSON Lines, one kind: run record a line, as each is"
            " made (name it .jsonl).",
            rich_help_panel=OUTPUT,
        ),
    ] = None,
    render: Annotated[
        Path | None,
        typer.Option(
            "--render",
            help=f"Draw the first run over the map ({PICTURE_NAMES}).",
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
            help=f"Plot the trust estimate over the runs ({PICTURE_NAMES}).",
            rich_help_panel=OUTPUT,
        ),
    ] = None,
    figure_width: FigureWidthOption = "column",
    tau_t: TauTOption = 5.0,
    tau_u: TauUOption = -5.0,
    weights: WeightsOption = "uniform",
    reason_weights: ReasonWeightsOption = None,
    estimator: EstimatorOption = "inverse-trust",
    estimator_params: EstimatorParamsOption = None,
) -> None:
    """Run the patrol command N times with one behavior, watched by one simulated operator."""
    from trustcli.report import print_simulation, print_trust
    from trustcli.report.estimators import print_estimates
    from trustcli.sim.campaign import Summary
    from trustcli.sim.precompile import compile_kernels
    from trustcli.sim.world import load_patrol

    if not 1 <= runs <= MAX_RUNS:
        raise InputError(f"must be in 1 … {MAX_RUNS:,}, not {runs}", source="--runs")
    operators = operator_names(operator)
    if len(operators) != 1:
        raise InputError("simulate watches with one operator: name one", source="--operator")
    (operator,) = operators
    rng_from(seed)
    trust = trust_options(tau_t, tau_u, weights, reason_weights)
    trust = estimator_options(estimator, estimator_params, trust)
    from trustcli.evaluation.figures import figure_width as width_in

    width = width_in(figure_width)
    check_json_lines(out, "the runs")
    for path in (render, render_trust):
        if path is not None:
            check_picture(check_writable(path))
    refuse_overwriting_inputs(
        {"--out": out, "--render": render, "--render-trust": render_trust},
        [shipped(scenario), None if "=" in behavior else shipped(behavior)],
    )
    patrol = load_patrol(shipped(scenario))
    check_operators(patrol, [operator])
    chosen = load_behavior(behavior, patrol.scenario, "--behavior")
    compile_kernels(note=lambda text: print(text, file=sys.stderr))

    results, assessments = _stream_runs(
        patrol, chosen, operator, runs, seed, trust, out, as_json, show_trust,
        record_paths=render is not None, band=render_trust is not None,
    )  # fmt: skip
    estimates = [a.estimate for a in assessments]
    _draw(patrol, results, assessments, trust, render, render_trust, width,
          f"Trust of one behavior over {runs} run{'s' if runs != 1 else ''}"
          f" ({operator} operator, seed {seed})")  # fmt: skip
    if as_json:
        return
    print_simulation(Summary.of(results), chosen, patrol.operator(operator), seed)
    if show_trust and trust.name == "inverse-trust":
        print_trust(estimates, trust)
    elif show_trust:
        print_estimates(assessments, trust)
    written = [str(p) for p in (out, render, render_trust) if p is not None]
    if written:
        print(f"→ {', '.join(written)}")


def _stream_runs(patrol, chosen, operator, runs, seed, trust, out, as_json, show_trust, *,
                 record_paths, band):  # fmt: skip
    """The campaign's runs and each one's trust assessment. Each run's record is written
    (and printed, with --json) as it is made; SIGTERM or Ctrl-C keeps the complete records
    so far and says how many."""
    from trustcli.files.records import run_record
    from trustcli.report import progress_bar
    from trustcli.sim.campaign import assessed

    results, assessments = [], []
    stream = LineStream(out) if out is not None else None
    try:
        with sigterm_raises(), progress_bar("runs", runs, quiet=as_json) as advance:
            campaign = assessed(patrol, chosen, operator, runs, seed, trust,
                                record_paths=record_paths, band=band)  # fmt: skip
            for result, assessment in campaign:
                results.append(result)
                assessments.append(assessment)
                extra = {"trust": assessment.estimate, "verdict": assessment.verdict}
                record = run_record(result, **extra) if show_trust else run_record(result)
                line = json.dumps(record, ensure_ascii=False) + "\n"
                if stream is not None:
                    stream.write(line)
                if as_json:
                    sys.stdout.write(line)
                advance(1)
    except (KeyboardInterrupt, Terminated) as stop:
        kept = f"{len(results):,} of {runs:,} runs done"
        if stream is not None:
            stream.close()
            kept = f"{stream.lines:,} of {runs:,} runs written to {out}"
        raise Stopped(f"stopped by {signal_name(stop)}: {kept}", exit_code(stop)) from None
    except BaseException:
        if stream is not None:
            stream.discard()
        raise
    if stream is not None:
        stream.close()
    return results, assessments


def _draw(patrol, results, assessments, trust, render, render_trust, width, title) -> None:
    """The first run over the map (--render) and the trust estimate over the runs
    (--render-trust)."""
    if render is not None:
        from trustcli.render import render_run

        render_run(patrol, results[0], render, width)
    if render_trust is not None and trust.name == "inverse-trust":
        from trustcli.render import render_trust_estimate

        estimates = [a.estimate for a in assessments]
        render_trust_estimate(estimates, trust, render_trust, title=title, width_in=width)
    elif render_trust is not None:
        from trustcli.render.estimators import render_estimates

        render_estimates({trust.name: (trust, assessments)}, render_trust, title=title)
