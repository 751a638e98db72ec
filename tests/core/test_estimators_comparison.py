"""The estimator comparison (`kind: estimator-comparison`) on the simulator: its truth held to
the real operator, its trials held to the evaluation's, the small shipped file run through
the real command line, its bad input, and `trust simulate --trust --estimator`."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from tests.conftest import ROOT
from trustcli.core.estimators import BayesInterruption
from trustcli.core.trust import Command
from trustcli.evaluation.comparators import COMPARATORS
from trustcli.evaluation.estimators import (
    BORDERLINE,
    NOT_TRUSTED,
    TRUSTED,
    completion_probability,
    load_comparison,
)

pytestmark = pytest.mark.usefixtures("kernels")
SMALL = ROOT / "scenarios" / "estimators-small.yaml"


@pytest.mark.parametrize("operator", ["speed-focused", "detection-focused"])
@pytest.mark.parametrize(
    "values",
    [
        {"speed": 4.0, "padding": 0.8, "scan_time": 2.0, "scan_distance": 0.25},
        {"speed": 2.0, "padding": 1.0, "scan_time": 3.0, "scan_distance": 0.5},
        {"speed": 1.0, "padding": 2.0, "scan_time": 5.0, "scan_distance": 0.25},
    ],
    ids=["middling", "careful", "slow"],
)
def test_the_truth_is_the_real_operators_rate_of_runs_not_completed(world, operator, values):
    """On the same generators the silent run is the real one up to the interruption: a run
    the real operator lets complete completes silent, a silent run that fails is not
    completed under the real operator; and the probability computed from the operator's own
    probabilities, averaged, is the real operator's rate of runs not completed."""
    from trustcli.sim.engine import simulate_run

    behavior = world.scenario.space.behavior(values)
    model = world.operator(operator)
    quiet = model.silent()
    runs = 300
    q, real = [], []
    for n in range(runs):
        heard = simulate_run(world, behavior, quiet, np.random.default_rng([41, n]))
        watched = simulate_run(world, behavior, model, np.random.default_rng([41, n]))
        p = completion_probability(heard, model)
        if watched.completed:
            assert heard.completed and p > 0.0
        if heard.outcome == "failed":
            assert not watched.completed and p == 0.0
        q.append(1.0 - p)
        real.append(0.0 if watched.completed else 1.0)
    # Both estimate the same probability from the same runs: the difference of the paired
    # values has mean 0; 4.5 standard errors leave the test far from flaky.
    diff = np.asarray(q) - np.asarray(real)
    error = max(float(diff.std(ddof=1)) / np.sqrt(runs), 1e-3)
    assert abs(float(diff.mean())) < 4.5 * error


def test_each_estimators_trials_are_the_evaluations_trials(tmp_path):
    """The comparison's inverse-trust trials are the trials `trust evaluate` of its protocol,
    with the comparison's seed, would run: the same B_init, runs, verdict and B_adapt."""
    from trustcli.evaluation.experiment import load_experiment
    from trustcli.evaluation.trials import simulate_trial

    comparison = load_comparison(SMALL)
    spec = comparison.spec
    experiment = load_experiment(
        ROOT / "scenarios" / "paper.yaml", trials=spec.trials, seed=spec.seed
    )
    (name, _), mine = comparison.estimators[0], comparison.experiments[0]
    assert name == "inverse-trust"
    for k in range(3):
        theirs, _, _ = simulate_trial(experiment, 1, k)
        ours, _, _ = simulate_trial(mine, 1, k)
        assert ours == theirs


@pytest.fixture(scope="session")
def small_run(tmp_path_factory):
    """The small comparison, run once per test run through the real command line (by the
    worker's served process: it may fork a pool, and what is checked is the comparison, not
    a process's start), by whichever pytest-xdist worker asks first: its output folder and
    what it printed."""
    from tests.conftest import once, run_served

    def make(folder):
        # wide enough that the table's column headings stay on one line each
        result = run_served(
            "evaluate", str(SMALL), "--out", str(folder / "out"), "--workers", "1",
            env={"COLUMNS": "200"},
        )  # fmt: skip
        assert result.code == 0, result.stderr
        (folder / "stdout.txt").write_text(result.stdout)

    folder = once(tmp_path_factory, "estimators-small", make)
    return folder / "out", (folder / "stdout.txt").read_text()


def test_the_small_comparison_writes_its_table_figure_and_trials(small_run):
    out, stdout = small_run
    results = json.loads((out / "results.json").read_text())
    assert results["kind"] == "estimator-comparison-results"
    assert (results["seed"], results["truth_seed"]) == (3311, 3312)
    names = ["inverse-trust", "beta-reputation", "bayes-interruption"]
    assert list(results["estimators"]) == names
    # the variants fitted on a campaign of their own (every comparator, the context-aware
    # explanation: paper.yaml has both) are left out (docs/estimators.md)
    assert results["variants"] and not set(results["variants"]) & set(COMPARATORS)
    assert not [v for v in results["variants"] if v.startswith("context/")]
    scopes = ["all", "detection-focused", "speed-focused"]
    assert [(r["estimator"], r["operator"]) for r in results["rows"]] == [
        (n, s) for n in names for s in scopes
    ]
    trials = [json.loads(line) for line in (out / "trials.jsonl").read_text().splitlines()]
    assert len(trials) == 8 * 2
    for trial in trials:
        truth = trial["truth"]
        assert 0.0 <= truth["ci_low"] <= truth["q"] <= truth["ci_high"] <= 1.0
        assert truth["class"] in (TRUSTED, NOT_TRUSTED, BORDERLINE)
        assert list(trial["estimators"]) == names
        # every estimator saw the same behavior
        assert len({json.dumps(t["initial"]) for t in trial["estimators"].values()}) == 1
    # the figures recomputed from the trials: runs to leave a not-trusted behavior
    for rep in range(2):
        own = [t for t in trials if t["repetition"] == rep]
        for name in names:
            left = [
                t["estimators"][name]["runs"]
                for t in own
                if t["truth"]["class"] == NOT_TRUSTED
                and t["estimators"][name]["outcome"] == "untrustworthy"
            ]
            got = results["repetitions"][rep][name]["overall"]["runs_to_leave"]
            assert got == (sum(left) / len(left) if left else None)
    row = next(r for r in results["rows"] if r["estimator"] == "bayes-interruption")
    assert "vs_inverse_trust" in row["runs_to_leave"]
    report = (out / "report.md").read_text()
    assert "| inverse-trust | all |" in report and "estimates.png" in report
    assert (out / "estimates.png").read_bytes()[:4] == b"\x89PNG"
    assert "runs to leave" in stdout and "trusted left" in stdout


def test_a_comparison_without_a_figure_links_none(small_run):
    # `trust evaluate --format none` of a comparison: report.md without the figure's link.
    from trustcli.evaluation.report_md import comparison_markdown

    results = json.loads((small_run[0] / "results.json").read_text())
    assert "![" in comparison_markdown(results, "estimates.png")
    without = comparison_markdown(results, None)
    assert "![" not in without and "| inverse-trust | all |" in without


@pytest.mark.slow
def test_the_same_seed_gives_the_same_bytes_with_one_worker_or_two(small_run, tmp_path):
    """Two workers (a pool forked by the worker's served process) against the fixture's one:
    the bytes depend on the seed alone, not on how the trials were spread."""
    from tests.conftest import run_served

    out, _ = small_run
    again = tmp_path / "again"
    result = run_served("evaluate", str(SMALL), "--out", str(again), "--workers", "2")
    assert result.code == 0, result.stderr
    for name in ("results.json", "trials.jsonl", "report.md", "estimates.png"):
        assert (again / name).read_bytes() == (out / name).read_bytes(), name


def comparison_file(tmp_path, **changes):
    """The small comparison with `changes`, in `tmp_path`, its protocol named by its path."""
    data = yaml.safe_load(SMALL.read_text())
    data["experiment"] = str(ROOT / "scenarios" / "paper.yaml")
    data.update(changes)
    path = tmp_path / "comparison.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


@pytest.mark.parametrize(
    ("changes", "place", "problem"),
    [
        ({"truth": {"seed": 3311, "runs": 20}}, "truth.seed", "the trials' seed"),
        ({"estimators": ["inverse-trust", "beta"]}, "estimators[1]", "unknown trust estimator"),
        (
            {"estimators": ["bayes-interruption", "bayes-interruption"]},
            "estimators[1]",
            "compared already",
        ),
        (
            {"estimators": [{"name": "inverse-trust", "parameters": {"forgetting": 0.5}}]},
            "estimators[0].parameters.forgetting",
            "takes no parameters",
        ),
        ({"experiment": "nowhere.yaml"}, "experiment", "no such file"),
        ({"estimators": []}, "estimators", "at least 1"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(cli, tmp_path, changes, place, problem):
    path = comparison_file(tmp_path, **changes)
    result = cli("evaluate", str(path), "--out", str(tmp_path / "out"))
    assert result.code == 2, result.stderr
    line = result.stderr.strip()
    assert "\n" not in line and "comparison.yaml" in line, line
    assert place in line and problem in line, line
    assert not (tmp_path / "out").exists()


def test_resume_is_refused(cli, tmp_path):
    result = cli("evaluate", str(SMALL), "--out", str(tmp_path / "out"), "--resume")
    assert result.code == 2 and "--resume" in result.stderr


# ---- `trust simulate --trust --estimator` -------------------------------------------------


def test_simulate_prints_and_draws_another_estimators_estimate(cli, tmp_path):
    figure, log = tmp_path / "trust.png", tmp_path / "runs.jsonl"
    args = ["simulate", "-b", "speed=8.0,padding=0.5,scan_time=1.0,scan_distance=1.0"]
    args += ["--operator", "speed-focused", "--runs", "12", "--seed", "5", "--trust"]
    result = cli(*args, "--estimator", "bayes-interruption", "--render-trust", str(figure),
                 "--out", str(log))  # fmt: skip
    assert result.code == 0, result.stderr
    assert "bayes-interruption" in result.stdout and "band" in result.stdout
    assert figure.read_bytes()[:4] == b"\x89PNG"
    # each record's estimate and verdict are the estimator's after the runs so far
    records = [json.loads(line) for line in log.read_text().splitlines()]
    commands = []
    for record in records:
        commands.append(Command(record["outcome"]))
        a = BayesInterruption().assess(commands)
        assert (record["trust"], record["verdict"]) == (a.estimate, a.verdict)


def test_simulate_with_inverse_trust_is_as_it_was(cli):
    args = ["simulate", "-b", "speed=8.0,padding=0.5,scan_time=1.0,scan_distance=1.0"]
    args += ["--operator", "speed-focused", "--runs", "8", "--seed", "5", "--trust", "--json"]
    plain = cli(*args)
    named = cli(*args, "--estimator", "inverse-trust")
    assert plain.code == named.code == 0
    assert plain.stdout == named.stdout
    assert '"trust": -1' in plain.stdout


@pytest.mark.parametrize(
    ("extra", "source", "problem"),
    [
        (["--estimator", "beta"], "--estimator", "unknown trust estimator 'beta'"),
        (
            ["--estimator", "beta-reputation", "--estimator-params", "lambda=0.5"],
            "--estimator-params",
            "unknown parameter 'lambda'",
        ),
        (["--estimator-params", "forgetting"], "--estimator-params", "not of the form"),
        (
            ["--estimator", "beta-reputation", "--tau-t", "3"],
            "--estimator",
            "go with --estimator inverse-trust",
        ),
    ],
)
def test_bad_estimator_options_are_one_line_and_exit_2(cli, extra, source, problem):
    args = ["simulate", "-b", "speed=8.0,padding=0.5,scan_time=1.0,scan_distance=1.0"]
    result = cli(*args, "--operator", "speed-focused", "--runs", "3", *extra)
    assert result.code == 2
    line = result.stderr.strip()
    assert "\n" not in line and source in line and problem in line, line


def test_adapt_learn_refuses_an_estimator_that_cannot_decide(cli, tmp_path):
    result = cli(
        "adapt", "--learn", "--operator", "speed-focused", "--cases", "1",
        "--out", str(tmp_path / "cases.yaml"), "--estimator", "beta-reputation",
        "--estimator-params", "forgetting=0.5",
    )  # fmt: skip
    assert result.code == 2 and "cannot reach trustworthy" in result.stderr
    assert not (tmp_path / "cases.yaml").exists()


def test_adapt_learn_with_another_estimator_says_so_in_the_case_base(cli, tmp_path):
    out, log = tmp_path / "cases.yaml", tmp_path / "sessions.jsonl"
    result = cli(
        "adapt", "--learn", "--operator", "speed-focused,detection-focused", "--cases", "2",
        "--seed", "3321", "--out", str(out), "--log", str(log),
        "--estimator", "bayes-interruption", "--estimator-params", "credibility=0.9",
    )  # fmt: skip
    assert result.code == 0, result.stderr
    text = out.read_text()
    assert "--estimator bayes-interruption --estimator-params" in text
    assert "credibility=0.9" in text
    # every session's runs were judged by the Bayesian estimate: a probability, not Trust_B
    runs = [json.loads(line) for line in log.read_text().splitlines()]
    estimates = [e["trust"] for e in runs if e["event"] == "run"]
    assert estimates and all(0.0 < x < 1.0 for x in estimates)


def test_too_few_repetitions_show_means_without_intervals(small_run):
    # An experiment's table shows no interval below MIN_REPETITIONS_FOR_INTERVALS (two give
    # t = 12.7 × the SEM, one none at all); nor does the comparison's, and its legend says why.
    from trustcli.evaluation.comparison_table import table_rows
    from trustcli.evaluation.report_md import comparison_markdown
    from trustcli.evaluation.table import MIN_REPETITIONS_FOR_INTERVALS

    results = json.loads((small_run[0] / "results.json").read_text())
    assert len(results["repetitions"]) < MIN_REPETITIONS_FOR_INTERVALS
    (_, decided), (_, explained) = table_rows(results)
    cells = [c for row in decided + explained for c in row[3:]]
    assert any(c != "–" for c in cells) and not any("[" in c for c in cells)
    report = comparison_markdown(results, None)
    assert "intervals are not meaningful with fewer than 3" in report
    assert "95% t interval" not in report

    enough = {**results, "repetitions": [results["repetitions"][0]] * 3}
    (_, decided), _ = table_rows(enough)
    assert any("[" in c for row in decided for c in row[3:])
    assert "95% t interval" in comparison_markdown(enough, None)
