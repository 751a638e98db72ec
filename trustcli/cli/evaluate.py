"""`trust evaluate`: the paper's evaluation (§5) of an experiment file."""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import Annotated

import typer

from trustcli.cli.options import OUTPUT, RUN, FigureFormat, FigureWidthOption, JsonOption
from trustcli.errors import InputError
from trustcli.files import shipped


def evaluate(
    experiment: Annotated[
        Path,
        typer.Argument(
            metavar="EXPERIMENT",
            help="Experiment file (kind: experiment); the shipped ones are"
            " scenarios/quick.yaml and scenarios/paper.yaml. Or a comparison of trust"
            " estimators (kind: estimator-comparison: scenarios/estimators.yaml).",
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
            help="Format of the figures (fig1, fig2, fig3): png (300 dpi), svg or pdf; or"
            " none: no figures (drawing them is most of a small evaluation's time; for an"
            " experiment, --resume with a format draws them later, running no trial again).",
            rich_help_panel=OUTPUT,
        ),
    ] = FigureFormat.png,
    variants: Annotated[
        str | None,
        typer.Option(
            "--variants",
            metavar="NAMES",
            help="The variants the figures draw, in this order: names or patterns, comma"
            " separated ('expert/*,learned/highest-count,baseline'), or the preset 'paper'"
            " (the paper's Figures 1 and 2: Expert, the learned base's four selectors,"
            " Baseline, with the paper's labels). Default: every variant.",
            rich_help_panel=OUTPUT,
        ),
    ] = None,
    figure_width: FigureWidthOption = "column",
    as_json: JsonOption = False,
) -> None:
    """Reproduce the paper's evaluation (§5): do the explanations match the operator?"""
    from trustcli.evaluation.executors import check_scheduler
    from trustcli.evaluation.experiment import load_experiment
    from trustcli.evaluation.report_md import write_report
    from trustcli.evaluation.run import check_outputs, run_experiment
    from trustcli.files.preconditions import check_output_folder
    from trustcli.stopping import sigterm_raises

    check_output_folder(out)
    count = workers if workers is not None else (os.cpu_count() or 1)
    if not 1 <= count <= 1024:
        raise InputError(f"must be in 1 … 1024, not {count}", source="--workers")
    if scheduler is not None:
        check_scheduler(scheduler)
    from trustcli.evaluation.estimators import is_comparison

    if is_comparison(shipped(experiment)):
        if scheduler is not None or resume:
            raise InputError(
                "an estimator comparison runs on this machine, from the start",
                source="--scheduler" if scheduler is not None else "--resume",
            )
        _compare(
            shipped(experiment), (trials, repetitions, seed), count, out, figure_format, as_json
        )
        return
    loaded = load_experiment(shipped(experiment), trials=trials, repetitions=repetitions, seed=seed)
    check_outputs(loaded, out)  # run_experiment checks too: here, before the kernels compile
    from trustcli.evaluation.figures import FigureOptions, select_variants
    from trustcli.evaluation.figures import figure_width as width_in

    chosen, preset = select_variants(variants, [v.name for v in loaded.variants])
    figures = FigureOptions(chosen, width_in(figure_width), preset)
    from trustcli.report import progress_bar
    from trustcli.sim.precompile import compile_kernels

    # Once per install, here in the parent: the workers then load the kernels' machine code.
    compile_kernels(note=lambda text: print(text, file=sys.stderr))

    from trustcli.evaluation.run import fitting_trials

    # the comparators' fitting trials come first, and the bar moves while they run
    total = fitting_trials(loaded) + loaded.trials * loaded.repetitions
    with sigterm_raises(), progress_bar("trials", total, quiet=as_json) as advance:
        results = run_experiment(
            loaded,
            out,
            workers=count,
            scheduler=scheduler,
            resume=resume,
            progress=advance,
            note=lambda text: print(text, file=sys.stderr),
        )
    write_report(results, out, figure_format.value, figures)
    if as_json:
        print(json.dumps(results, indent=1))
        return
    from trustcli.report import print_evaluation

    print_evaluation(results, out)


def _compare(path: Path, overrides: tuple, workers: int, out: Path, figure_format, as_json):
    """`trust evaluate` of a file of kind estimator-comparison (docs/estimators.md)."""
    from trustcli.evaluation.comparison_output import ESTIMATES, write_comparison
    from trustcli.evaluation.estimators import load_comparison, run_comparison
    from trustcli.files.preconditions import check_outputs_writable, refuse_overwriting_inputs
    from trustcli.report import progress_bar
    from trustcli.sim.precompile import compile_kernels
    from trustcli.stopping import sigterm_raises

    comparison = load_comparison(path, overrides)
    # estimates.* in every format: one of another format is removed when the results change
    written = ["results.json", "trials.jsonl", "report.md"]
    refuse_overwriting_inputs(
        {str(out / name): out / name for name in (*written, *ESTIMATES)},
        [path, *comparison.protocol.files.values()],
    )
    check_outputs_writable(out, written)
    compile_kernels(note=lambda text: print(text, file=sys.stderr))
    spec = comparison.spec
    with (
        sigterm_raises(),
        progress_bar("trials", spec.trials * spec.repetitions, as_json) as advance,
    ):
        done = run_comparison(comparison, overrides, workers=workers, progress=advance)
    results = write_comparison(comparison, done, out, figure_format.value)
    if as_json:
        print(json.dumps(results, indent=1))
        return
    from trustcli.report.estimators import print_comparison

    print_comparison(results, out, figure=figure_format is not figure_format.none)
