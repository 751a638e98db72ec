"""The figures an evaluation draws (which variants, how wide, how told apart), the trust
figures (runs numbered from 1), and report.md's links to exactly the figures drawn."""

from __future__ import annotations

import pytest

from tests.conftest import ROOT, refused
from trustcli.core.trust import InverseTrust
from trustcli.errors import InputError
from trustcli.evaluation.figures import (
    PAPER_PRESET,
    FigureOptions,
    figure_width,
    select_variants,
)


def metric(values: list[float]) -> dict:
    return {
        "mean": sum(values) / len(values),
        "ci_low": min(values),
        "ci_high": max(values),
        "per_repetition": values,
    }


def variant(name: str, base: str | None, selector: str, shift: float, pieces=None) -> dict:
    row = {"name": name, "feedback_base": base, "selector": selector}
    for m in ("most_common", "most_common_strict", "matched_one", "no_candidates"):
        row[m] = metric([40.0 + shift, 42.0 + shift, 41.0 + shift])
    row["mean_rank"] = metric([1.5, 1.6, 1.55])
    if pieces is not None:
        row["feedback_pieces"] = pieces
    return row


def results(*extra: dict) -> dict:
    rows = [
        variant("expert/highest-count", "expert", "highest-count", 30),
        variant("expert/random", "expert", "random", 30),
        *(
            variant(f"learned/{s}", "learned", s, k, 700)
            for k, s in enumerate(
                ("highest-count", "highest-group-count", "mean-group-count", "random")
            )
        ),
        *extra,
        variant("baseline", None, "baseline", -20),
    ]
    return {
        "experiment": {"name": "hand-made", "reference": {}},
        "seed": 1,
        "repetitions": [{"scored": 9, "trustworthy": 1, "undecided": 0, "trials": 10}] * 3,
        "trials_per_repetition": 10,
        "variants": rows,
    }


NAMES = [r["name"] for r in results()["variants"]]


@pytest.fixture
def captured(monkeypatch):
    """The figures the renderer would save, by file name, instead of saving them."""
    import trustcli.render.common as render

    figures = {}
    monkeypatch.setattr(
        render,
        "save_figure",
        lambda figure, out, dpi=110: figures.update({str(out).rsplit("/", 1)[-1]: figure}),
    )
    return figures


def test_variants_by_name_pattern_and_preset_in_the_order_given():
    chosen, preset = select_variants("baseline,expert/*", NAMES)
    assert chosen == ("baseline", "expert/highest-count", "expert/random") and preset is None
    chosen, preset = select_variants(PAPER_PRESET, NAMES)
    assert preset == PAPER_PRESET and chosen[-1] == "baseline" and len(chosen) == 7
    assert select_variants(None, NAMES) == (None, None)
    with pytest.raises(InputError, match="no variant 'learned/nope'; the variants are expert/"):
        select_variants("expert/*,learned/nope", NAMES)
    with pytest.raises(InputError, match="the preset 'paper' needs 'learned/highest-count'"):
        select_variants(PAPER_PRESET, ["expert/random", "baseline"])


def test_widths_a_column_a_page_or_inches():
    assert figure_width("column") == 3.5 and figure_width("two-column") == 7.16
    assert figure_width("4.8") == 4.8
    for bad in ("wide", "0.5", "nan"):
        with pytest.raises(InputError):
            figure_width(bad)


def test_the_paper_preset_draws_the_papers_figure_with_its_labels(captured, tmp_path):
    from trustcli.render import render_evaluation

    chosen, preset = select_variants(PAPER_PRESET, NAMES)
    drawn = render_evaluation(results(), tmp_path, "png", FigureOptions(chosen, 3.5, preset))
    assert [p.name for p in drawn] == ["fig1.png", "fig2.png"]  # one learned size: no fig3
    ax = captured["fig1.png"].axes[0]
    labels = [t.get_text() for t in ax.get_xticklabels()]
    assert labels == [
        "Expert",
        "Highest Count",
        "Highest Group Count",
        "Mean Group Count",
        "Random",
        "Baseline",
    ]
    assert captured["fig1.png"].get_size_inches()[0] == pytest.approx(3.5)
    # Most Common and Matched One told apart by a hatch as well as a colour
    from matplotlib.container import BarContainer

    hatches = {
        c.get_label(): {bar.get_hatch() for bar in c.patches}
        for c in ax.containers
        if isinstance(c, BarContainer)
    }
    assert set(hatches) == {"Most Common", "Matched One"}
    assert hatches["Most Common"] != hatches["Matched One"]


def test_many_variants_lie_down_on_a_page_width(captured, tmp_path):
    from trustcli.render import render_evaluation

    many = results(*(variant(f"extra-{k}/random", f"extra-{k}", "random", k) for k in range(6)))
    render_evaluation(many, tmp_path, "svg", FigureOptions(None, 7.16))
    ax = captured["fig1.svg"].axes[0]
    assert captured["fig1.svg"].get_size_inches()[0] == pytest.approx(7.16)
    labels = [t.get_text() for t in ax.get_yticklabels()]  # lying bars: names on the y axis
    assert labels[0] == "expert (all 2 selectors)" and labels[-1] == "baseline"


def test_report_md_links_only_the_figures_drawn_in_the_format_chosen(tmp_path):
    from trustcli.evaluation.report_md import write_report

    drawn = write_report(results(), tmp_path, "svg")
    text = (tmp_path / "report.md").read_text()
    assert sorted(p.name for p in drawn) == ["fig1.svg", "fig2.svg"]
    assert "![fig1](fig1.svg) ![fig2](fig2.svg)" in text
    assert "fig3" not in text and ".png" not in text
    assert not (tmp_path / "fig3.svg").exists()
    assert "**What the columns mean.**" in text and "- **no candidate**:" in text
    # a learning-budget curve: fig3, linked, in the format
    bigger = variant("learned-400/highest-count", "learned-400", "highest-count", 20, 16000)
    out = tmp_path / "budget"
    out.mkdir()
    drawn = write_report(results(bigger), out, "pdf")
    assert "fig3.pdf" in [p.name for p in drawn] and (out / "fig3.pdf").exists()
    assert "![fig3](fig3.pdf)" in (out / "report.md").read_text()


def test_the_budget_curve_tells_its_selectors_apart_by_marker(captured, tmp_path):
    from trustcli.render import render_budget

    bigger = [
        variant(f"learned-400/{s}", "learned-400", s, 20, 16000)
        for s in ("highest-count", "random")
    ]
    render_budget(results(*bigger), tmp_path)
    ax = captured["fig3.png"].axes[0]
    from matplotlib.container import ErrorbarContainer

    markers = {
        c.get_label(): c.lines[0].get_marker()
        for c in ax.containers
        if isinstance(c, ErrorbarContainer)
    }
    # learned has four selectors (one of them, learned-400, with two): each its own marker
    assert len(markers) == 4 and len(set(markers.values())) == 4


def test_trust_of_one_behavior_is_numbered_from_run_1(captured, tmp_path):
    from trustcli.render import render_trust_estimate

    trust = InverseTrust(5.0, -5.0)
    render_trust_estimate([-1.0, -2.0, -3.0, -4.0, -5.0], trust, tmp_path / "t.png", "a title")
    ax = captured["t.png"].axes[0]
    estimate = ax.get_lines()[0]
    assert list(estimate.get_xdata()) == [1, 2, 3, 4, 5]
    assert any("after run 5" in text for text in ax.get_legend_handles_labels()[1])
    assert ax.get_title() == "a title"


def session_events() -> list[dict]:
    def run(n, trust):
        return {"event": "run", "session": 0, "behavior_number": n, "trust": trust}

    explanation = {"expected_feedback": {"category": "speed", "feedback": "go faster"}}
    return [
        {"event": "session-start", "session": 0, "operator": "speed-focused", "seed": 3},
        *(run(1, -float(k)) for k in range(1, 6)),
        {"event": "adapted", "session": 0, "explanation": explanation},
        *(run(2, float(k)) for k in range(1, 6)),
        {"event": "trustworthy", "session": 0},
        {"event": "session-end", "session": 0, "outcome": "trustworthy"},
    ]


def test_a_sessions_figure_marks_its_adaptations_with_their_explanation(captured, tmp_path):
    from trustcli.render import render_session_trust, session_trust

    drawn = session_trust(session_events())
    assert drawn["adaptations"] == [(5, "speed")]  # after run 5, counted from 1
    assert drawn["estimates"][:2] == [-1.0, -2.0] and drawn["outcome"] == "trustworthy"
    render_session_trust(session_events(), InverseTrust(5.0, -5.0), tmp_path / "s.svg")
    ax = captured["s.svg"].axes[0]
    assert ax.get_title().startswith("Trust over a session: 1 adaptation, trustworthy after run 10")
    assert "seed 3" in ax.get_title()
    assert any(t.get_text() == "speed" for t in ax.texts)
    # the estimate's line is broken at the adaptation: one line per behavior, from run 1
    segments = [line for line in ax.get_lines() if line.get_drawstyle() == "steps-mid"]
    assert [list(s.get_xdata()) for s in segments] == [[1, 2, 3, 4, 5], [6, 7, 8, 9, 10]]


def test_the_terminals_trust_table_counts_runs_from_1(capsys):
    from trustcli.report import print_trust

    print_trust([-1.0, -2.0, -3.0, -4.0, -5.0, -6.0], InverseTrust(5.0, -5.0))
    out = capsys.readouterr().out
    assert "adapted after run 5." in out
    assert "│         1 │" in out and "│         0 │" not in out


def test_an_unknown_variant_or_width_is_refused_before_anything_runs(capsys, tmp_path):
    quick = ROOT / "scenarios" / "quick.yaml"
    out = tmp_path / "out"
    err = refused(capsys, "evaluate", quick, "--out", out, "--variants", "expert/*,nope")
    assert "--variants" in err and "no variant 'nope'" in err and "ceiling-matched-one" in err
    err = refused(capsys, "evaluate", quick, "--out", out, "--figure-width", "huge")
    assert "--figure-width" in err
    assert not out.exists()


def tiny_experiment(path, rest: str):
    """A small experiment file at `path`: one base, one selector, then `rest` (its counts)."""
    path.write_text(
        f"""kind: experiment
schema_version: 1
name: tiny
scenario: {ROOT}/scenarios/patrol.yaml
operators: [speed-focused, detection-focused]
case_base: {ROOT}/casebases/patrol-random.yaml
feedback_bases:
  expert: {ROOT}/casebases/expert-feedback.yaml
selectors: [highest-count]
{rest}"""
    )
    return path


@pytest.mark.usefixtures("kernels")
def test_the_progress_counts_the_comparators_fitting_trials_first(tmp_path):
    from trustcli.evaluation.experiment import load_experiment
    from trustcli.evaluation.run import fitting_trials, run_experiment

    path = tiny_experiment(
        tmp_path / "experiment.yaml",
        "comparators: {seed: 5, trials: 12}\ntrials: 4\nrepetitions: 1\nseed: 4\n",
    )
    experiment = load_experiment(path)
    steps: list[int] = []
    run_experiment(experiment, tmp_path / "out", workers=1, progress=steps.append)
    assert fitting_trials(experiment) == 12
    # nothing resumed, then the 12 fitting trials (one chunk), then the evaluation's 4
    assert steps == [0, 12, 4]
    # resumed with every repetition saved: nothing is fitted, and the bar is filled at once
    steps.clear()
    run_experiment(
        experiment,
        tmp_path / "out",
        workers=1,
        resume=True,
        progress=steps.append,
    )
    assert sum(steps) == 16


@pytest.mark.usefixtures("kernels")
def test_the_overrides_load_experiment_was_given_reach_the_workers(tmp_path):
    """From Python as from the command line: the experiment keeps its overrides, with which
    each worker process loads it again (it used to need them passed once more, and other
    ones were refused as if the files had been edited), and the folder is checked first."""
    import trustcli as t

    path = tiny_experiment(tmp_path / "experiment.yaml", "trials: 40\nrepetitions: 3\nseed: 4\n")
    experiment = t.load_experiment(path, trials=3, repetitions=2, seed=9)
    results = t.run_experiment(experiment, tmp_path / "out", workers=2)
    assert (results["trials_per_repetition"], len(results["repetitions"]), results["seed"]) == (
        3,
        2,
        9,
    )
    assert t.write_report(results, tmp_path / "out", "none") == []
    assert (tmp_path / "out" / "report.md").read_text().startswith("# Evaluation: tiny")
    # An experiment saved as OUT/results.json: refused before anything is written.
    clash = tmp_path / "clash"
    clash.mkdir()
    import json

    import yaml

    (clash / "results.json").write_text(json.dumps(yaml.safe_load(path.read_text())))
    before = (clash / "results.json").read_text()
    saved = t.load_experiment(clash / "results.json")
    with pytest.raises(t.InputError, match=r"results\.json"):
        t.run_experiment(saved, clash, workers=1)
    assert sorted(p.name for p in clash.iterdir()) == ["results.json"]
    assert (clash / "results.json").read_text() == before
