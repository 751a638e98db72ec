"""What an estimator comparison writes (`evaluation.estimators`): results.json,
trials.jsonl, report.md and the figure of each estimate over one behavior's runs."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from trustcli.evaluation.comparison_summary import comparison_results
from trustcli.evaluation.estimators import BORDERLINE, NOT_TRUSTED, TRUSTED, Comparison
from trustcli.files.preconditions import PICTURE_FORMATS

#: Every name the figure of each estimate may have in OUT (`write_comparison`).
ESTIMATES = tuple(f"estimates.{fmt}" for fmt in PICTURE_FORMATS)


def write_comparison(
    comparison: Comparison,
    trials: list[dict[str, Any]],
    out: Path,
    figure_format: str = "png",
) -> dict[str, Any]:
    """results.json, trials.jsonl (every trial under every estimator, with its truth),
    report.md (the tables) and the figure of each estimate (`draw_sessions`; none for
    `figure_format` "none"), written atomically into `out`."""
    from trustcli.evaluation.report_md import comparison_markdown
    from trustcli.files.write import write_atomic, write_atomic_replacing

    out.mkdir(parents=True, exist_ok=True)
    results = comparison_results(comparison, trials)
    # An earlier comparison's figure (any format) goes when the results change.
    estimates = [out / name for name in ESTIMATES]
    write_atomic_replacing(out / "results.json", json.dumps(results, indent=1) + "\n", estimates)
    lines = "".join(json.dumps(t) + "\n" for t in trials)
    write_atomic(out / "trials.jsonl", lines)
    figure = None if figure_format == "none" else out / f"estimates.{figure_format}"
    if figure is not None:
        draw_sessions(comparison, trials, figure)
    write_atomic(out / "report.md", comparison_markdown(results, figure and figure.name))
    return results


#: Runs drawn in the figure of each estimate: enough for every estimator's decision on most
#: behaviors, few enough that each run is a visible step.
FIGURE_RUNS = 60


def session_assessments(comparison: Comparison, trial: dict[str, Any], runs: int) -> dict:
    """{estimator: (estimator, [its Assessment, with band, after each run])} over the first
    `runs` runs of `trial`'s behavior: the runs each estimator's own trial saw (run n of
    trial k of repetition r from SeedSequence(seed, spawn_key=(r, k, 0, n)), `trials`)."""
    from trustcli.sim.engine import simulate_run
    from trustcli.sim.session import RUNS, observation, session_seed

    protocol, seed = comparison.protocol, comparison.spec.seed
    behavior = protocol.patrol.scenario.space.behavior(trial["initial"])
    model = protocol.patrol.operator(trial["operator"])
    commands = []
    for n in range(runs):
        run_seed = session_seed(seed, (trial["repetition"], trial["trial"]), RUNS, n)
        run = simulate_run(protocol.patrol, behavior, model, run_seed, run=n, seed=seed)
        commands.append(observation(run).command)
    series = {}
    for name, estimator in comparison.estimators:
        after = estimator.assessing(band=True)
        series[name] = (estimator, [after(c) for c in commands])
    return series


def draw_sessions(comparison: Comparison, trials: list[dict[str, Any]], out: Path) -> None:
    """The figure of each estimate with its band over the first `FIGURE_RUNS` runs of the
    first trial of repetition 0 of each truth (a behavior the operator would trust, a
    borderline one, one it will not trust; those the repetition has), the truth beside the
    probability estimates."""
    from trustcli.render.estimators import render_sessions

    first = [t for t in trials if t["repetition"] == 0]
    panels = []
    for kind in (TRUSTED, BORDERLINE, NOT_TRUSTED):
        trial = next((t for t in first if t["truth"]["class"] == kind), None)
        if trial is not None:
            series = session_assessments(comparison, trial, FIGURE_RUNS)
            decided = {n: trial["estimators"][n]["runs"] for n in series}
            panels.append((trial, series, decided))
    render_sessions(
        panels,
        out,
        title=f"{comparison.spec.name}: each estimate over one behavior's runs, the first"
        f" trial of each truth in repetition 0 (seed {comparison.spec.seed})",
    )
