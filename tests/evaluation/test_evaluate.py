"""`trust evaluate`: metrics with known answers, determinism across workers and Dask, bad input.

A whole evaluation runs in a process of its own or the worker's served one (its pool is
forked; see `tests.conftest.run_cli`), each of the shared ones once per test run
(`small_one`, `small_two`, `every_kind`); bad input, refused before any trial, in this
process."""

from __future__ import annotations

import contextlib
import json
import shutil
from pathlib import Path

import pytest

from tests.conftest import ROOT, once, run_served
from trustcli.evaluation.experiment import Variant
from trustcli.evaluation.summary import repetition_metrics

pytestmark = pytest.mark.usefixtures("kernels")

SMALL = f"""kind: experiment
schema_version: 1
name: small
scenario: {ROOT}/scenarios/patrol.yaml
operators: [speed-focused, detection-focused]
case_base: {ROOT}/casebases/patrol-random.yaml
feedback_bases:
  expert: {ROOT}/casebases/expert-feedback.yaml
  learned: {ROOT}/casebases/learned-feedback.yaml
selectors: [highest-count, random]
trials: 6
repetitions: 2
seed: 4
"""


FEEDBACK_CASES = ROOT / "casebases" / "patrol-random-feedback.jsonl"
EVERY_KIND = SMALL.replace(
    "  learned:",
    f"  rule-of-thumb: {ROOT}/casebases/rule-of-thumb-feedback.yaml\n  learned:",
).replace(
    "seed: 4\n",
    f"""seed: 4
fallbacks: {{learned: nearest}}
context: {{cases: {FEEDBACK_CASES}, k: 10}}
comparators: {{seed: 5, trials: 8}}
""",
)


def trial(operator, feedback, scores, outcome="untrustworthy"):
    return {"operator": operator, "outcome": outcome, "feedback": feedback, "scores": scores}


def test_repetition_metrics_on_hand_made_trials():
    variants = [Variant("a", "expert", "highest-count")]
    s = lambda mc, m1, rank, explained="x": {
        "a": {
            "most_common": mc,
            "most_common_strict": mc,
            "matched_one": m1,
            "rank": rank,
            "explained": explained,
        }
    }
    trials = [
        trial("op1", ["speed"], s(True, True, 1)),
        trial("op1", ["speed", "safety"], s(False, True, 2)),
        trial("op2", ["missed-object"], s(False, False, 2, None)),
        trial("op2", [], {}, outcome="trustworthy"),
    ]
    figures = repetition_metrics(trials, variants)
    assert figures["trials"] == 4 and figures["scored"] == 3 and figures["trustworthy"] == 1
    overall = figures["overall"]["a"]
    assert overall["most_common"] == pytest.approx(100 / 3)
    assert overall["matched_one"] == pytest.approx(200 / 3)
    assert overall["mean_rank"] == pytest.approx(5 / 3)
    assert overall["no_candidates"] == pytest.approx(100 / 3)
    assert figures["by_operator"]["op1"]["a"]["most_common"] == pytest.approx(50.0)


def test_results_of_an_experiment_without_a_baseline_have_no_p_against_it(tmp_path):
    """`baseline: false`: every variant's figures, with no p-value against a baseline that is
    not there (summarise once looked the baseline's series up and failed)."""
    from trustcli.evaluation.experiment import load_experiment
    from trustcli.evaluation.summary import METRICS, summarise

    path = tmp_path / "no-baseline.yaml"
    path.write_text(SMALL + "baseline: false\n")
    experiment = load_experiment(path)
    assert all(v.name != "baseline" for v in experiment.variants)
    repetitions = [
        {
            "overall": {
                v.name: {m: 10.0 * r + k for m in (*METRICS, "no_candidates")}
                for k, v in enumerate(experiment.variants)
            },
            "by_operator": {},
        }
        for r in range(3)
    ]
    rows = summarise(experiment, repetitions)["variants"]
    assert [row["name"] for row in rows] == [v.name for v in experiment.variants]
    assert all(row[m]["p_vs_baseline"] is None for row in rows for m in METRICS)
    assert all(
        row["most_common"]["per_repetition"] == [k, 10.0 + k, 20.0 + k]
        for k, row in enumerate(rows)
    )


def evaluate(trust, small, out, *extra):
    done = trust("evaluate", small, "--out", out, *extra)
    assert done.code == 0, done.stderr
    return (out / "results.json").read_bytes()


def evaluated(tmp_path_factory, name: str, text: str, *extra: str) -> Path:
    """The output folder of `text` (an experiment) evaluated with `extra`, once per test
    run; the experiment file is `experiment.yaml` beside it."""

    def make(folder):
        (folder / "experiment.yaml").write_text(text)
        evaluate(run_served, folder / "experiment.yaml", folder / "out", *extra)

    return once(tmp_path_factory, name, make) / "out"


@pytest.fixture(scope="session")
def small_one(tmp_path_factory) -> Path:
    """SMALL evaluated on one worker."""
    return evaluated(tmp_path_factory, "small-one", SMALL, "--workers", "1")


@pytest.fixture(scope="session")
def small_two(tmp_path_factory) -> Path:
    """SMALL evaluated on two workers, without figures (small_one has them)."""
    return evaluated(tmp_path_factory, "small-two", SMALL, "--workers", "2", "--format", "none")


@pytest.fixture(scope="session")
def every_kind(tmp_path_factory) -> Path:
    """EVERY_KIND evaluated on one worker, without figures."""
    return evaluated(
        tmp_path_factory, "every-kind", EVERY_KIND, "--workers", "1", "--format", "none"
    )


def test_the_same_seed_gives_the_same_results_with_one_worker_or_two(small_one, small_two):
    one = (small_one / "results.json").read_bytes()
    two = (small_two / "results.json").read_bytes()
    assert one == two
    results = json.loads(one)
    names = [v["name"] for v in results["variants"]]
    assert names == [
        "expert/highest-count",
        "expert/random",
        "learned/highest-count",
        "learned/random",
        "baseline",
    ]
    for v in results["variants"]:
        for metric in ("most_common", "matched_one", "mean_rank"):
            entry = v[metric]
            assert set(entry) >= {"mean", "ci_low", "ci_high", "per_repetition", "p_vs_baseline"}
            assert len(entry["per_repetition"]) == 2
    for name in ("report.md", "fig1.png", "fig2.png", "timing.json"):
        assert (small_one / name).exists()
    assert "wall" not in one.decode()


@pytest.mark.slow
@pytest.mark.xdist_group("dask")
def test_the_same_results_on_a_dask_cluster(trust, small_two, dask_cluster, tmp_path):
    small = small_two.parent / "experiment.yaml"
    address = dask_cluster.scheduler_address
    dask = evaluate(trust, small, tmp_path / "dask", "--scheduler", address, "--format", "none")
    assert dask == (small_two / "results.json").read_bytes()


def test_resume_keeps_finished_repetitions(served, small_two, tmp_path):
    # small_two was run with --format none: no figure, and report.md links none. Resumed
    # with a format, every repetition is kept (no trial runs) and the figures are drawn.
    assert not list(small_two.glob("fig*")) and "![" not in (small_two / "report.md").read_text()
    out = tmp_path / "run"
    shutil.copytree(small_two, out)
    first = (out / "results.json").read_bytes()
    (out / "results.json").unlink()
    again = evaluate(
        served, small_two.parent / "experiment.yaml", out, "--workers", "2", "--resume"
    )
    assert again == first
    timing = json.loads((out / "timing.json").read_text())
    assert timing["resumed_repetitions"] == [0, 1] and timing["trials_run"] == 0
    assert sorted(p.name for p in out.glob("fig*")) == ["fig1.png", "fig2.png"]
    assert "![fig1](fig1.png) ![fig2](fig2.png)" in (out / "report.md").read_text()


def test_figures_of_other_results_go_and_those_of_the_same_stay(served, small_two, tmp_path):
    # A figure in OUT shows the results beside it. Resumed, no trial runs and results.json is
    # the same bytes: figures drawn from it earlier, in any format, still show it and stay.
    # Run afresh with other trials, the results change: every earlier figure goes, whatever
    # its format (fig3 too, which a later run may not draw), and what is not a figure stays.
    out = tmp_path / "run"
    shutil.copytree(small_two, out)
    first = (out / "results.json").read_bytes()
    earlier = ("fig1.svg", "fig2.png", "fig3.pdf")
    for name in (*earlier, "notes.txt"):
        (out / name).write_text("drawn from the results beside it")
    experiment = small_two.parent / "experiment.yaml"
    again = evaluate(served, experiment, out, "-w", "1", "--resume", "--format", "none")
    assert again == first and all((out / name).exists() for name in earlier)
    other = evaluate(served, experiment, out, "-w", "1", "--trials", "4", "--format", "none")
    assert other != first
    assert not list(out.glob("fig*")) and (out / "notes.txt").exists()


@pytest.mark.parametrize(
    ("change", "args", "problem"),
    [
        (("casebases/patrol-random.yaml", "casebases/missing.yaml"), [], "no such file"),
        (("[highest-count, random]", "[highest-count, loudest]"), [], "unknown selector 'loudest'"),
        (
            ("[speed-focused, detection-focused]", "[speed-focused, lazy]"),
            [],
            "unknown operator 'lazy'",
        ),
        (None, ["--trials", "0"], "--trials: must be in 1 … 1,000,000, not 0"),
        pytest.param(
            None,
            ["--scheduler", "tcp://127.0.0.1:9"],  # nothing listens: refused, said at once
            "cannot reach the scheduler at tcp://127.0.0.1:9 (ConnectionRefusedError",
            id="unreachable-scheduler",
        ),
        (("seed: 4\n", "seed: 4\ncomparators: {seed: 4, trials: 5}\n"), [], "evaluation's seed"),
        (("seed: 4\n", "seed: 4\ncomparators: {seed: 9, trials: 5}\n"), ["--seed", "9"], "(9)"),
        (("seed: 4\n", "seed: 4\nfallbacks: {learned: closest}\n"), [], "unknown fallback"),
        (("seed: 4\n", "seed: 4\nfallbacks: {mine: nearest}\n"), [], "no feedback base 'mine'"),
        (
            ("seed: 4\n", f"seed: 4\ncontext: {{cases: {FEEDBACK_CASES}, k: 0}}\n"),
            [],
            "k must be at least 1",
        ),
    ],
)
def test_bad_experiments_are_one_line(trust, cli, tmp_path, change, args, problem, monkeypatch):
    """Refused before any trial: in this process, before the kernels are even asked for (a
    call of `compile_kernels` or `run_experiment` fails the test); a Dask client in a
    subprocess (it would leave its threads in this one), once its wait for the scheduler
    (`Client(timeout=5)`) is over."""
    text = SMALL if change is None else SMALL.replace(*change)
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    out = tmp_path / "out"
    if "--scheduler" in args:
        done = trust("evaluate", path, "--out", out, *args)
    else:
        from trustcli.evaluation import run
        from trustcli.sim import precompile

        def reached(name):
            def fail(*args, **kwargs):
                raise AssertionError(f"{name} was called: the input was not refused first")

            return fail

        monkeypatch.setattr(precompile, "compile_kernels", reached("compile_kernels"))
        monkeypatch.setattr(run, "run_experiment", reached("run_experiment"))
        done = cli("evaluate", path, "--out", out, *args)
    assert done.code == 2, (done.stdout, done.stderr)
    assert len(done.stderr.strip().splitlines()) == 1 and "Traceback" not in done.stderr
    assert problem in done.stderr, done.stderr
    assert not out.exists()  # nothing half-written: not even the folder


#: Peers of another kind at a --scheduler address, by what they do once a client connects.
PEERS = {
    "silent": lambda connection: None,  # accepts and never speaks (a server of another kind)
    "ssh-banner": lambda connection: connection.sendall(b"SSH-2.0-OpenSSH_9.6\r\n"),
    "one-byte": lambda connection: connection.sendall(b"\x3a"),  # a start, then nothing
}


@pytest.mark.slow
@pytest.mark.parametrize("peer", sorted(PEERS))
def test_a_peer_that_is_no_scheduler_is_one_line(trust, tmp_path, peer):
    # distributed's client would wait forever for a silent peer's handshake (its timeout
    # bounds the connection only), and read an SSH banner as a message 2.8 EiB long ("out of
    # memory"). The probe before it says what the peer is, within the timeout (1 s here).
    import socket
    import threading

    path = tmp_path / "small.yaml"
    path.write_text(SMALL)
    held = []

    def serve(server):
        with contextlib.suppress(OSError):
            connection, _ = server.accept()
            held.append(connection)  # kept open until the test ends
            PEERS[peer](connection)

    with socket.create_server(("127.0.0.1", 0)) as server:
        threading.Thread(target=serve, args=(server,), daemon=True).start()
        address = f"tcp://127.0.0.1:{server.getsockname()[1]}"
        done = trust(
            "evaluate", path, "--out", tmp_path / "out", "--scheduler", address,
            env={"TRUST_SCHEDULER_TIMEOUT_S": "1"},
        )  # fmt: skip
    for connection in held:
        connection.close()
    assert done.code == 2, (done.stdout, done.stderr)
    assert len(done.stderr.strip().splitlines()) == 1 and "Traceback" not in done.stderr
    assert f"{address} is not a Dask scheduler" in done.stderr, done.stderr
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("value", ["abc", "-1", "0", "inf", "nan"])
@pytest.mark.parametrize("name", ["TRUST_SCHEDULER_TIMEOUT_S", "TRUST_NO_WORKERS_TIMEOUT_S"])
def test_a_time_to_wait_that_is_no_number_of_seconds_is_refused_first(cli, tmp_path, name, value):
    path = tmp_path / "small.yaml"
    path.write_text(SMALL)
    done = cli(
        "evaluate", path, "--out", tmp_path / "out", "--scheduler", "tcp://127.0.0.1:9",
        env={name: value},
    )  # fmt: skip
    assert done.code == 2, (done.stdout, done.stderr)
    assert done.stderr == f"error: {name}: must be a number of seconds above 0, not '{value}'\n"
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_sigterm_while_the_scheduler_is_awaited_is_one_line(tmp_path):
    # Stopped before any trial ran (here: waiting for the scheduler to answer): one line and
    # 143, not an internal error. The stop is sent once trust's connection is accepted.
    import os
    import signal
    import socket
    import subprocess

    from tests.conftest import trust_executable

    path = tmp_path / "small.yaml"
    path.write_text(SMALL)
    with socket.create_server(("127.0.0.1", 0)) as silent:
        silent.settimeout(120)  # bounds a failure; a pass never waits on it
        address = f"tcp://127.0.0.1:{silent.getsockname()[1]}"
        process = subprocess.Popen(
            [*trust_executable(), "evaluate", str(path), "--out", str(tmp_path / "out"),
             "--scheduler", address],
            stderr=subprocess.PIPE, text=True,
            env={**os.environ, "TRUST_SCHEDULER_TIMEOUT_S": "600"},
        )  # fmt: skip
        try:
            connection, _ = silent.accept()  # trust is now waiting for a first byte
            process.send_signal(signal.SIGTERM)
            _, err = process.communicate(timeout=120)
            connection.close()
        finally:
            process.kill()
    assert process.returncode == 143, err
    assert err.strip() == "error: terminated", err


def test_an_out_that_is_a_file_is_refused(cli, tmp_path):
    small = tmp_path / "small.yaml"
    small.write_text(SMALL)
    out = tmp_path / "results"
    out.write_text("not a folder")
    done = cli("evaluate", small, "--out", out)
    assert done.code == 2 and "is a file, not a folder" in done.stderr
    assert out.read_text() == "not a folder"


def test_every_kind_of_variant_is_in_the_results(every_kind):
    results = json.loads((every_kind / "results.json").read_text())
    rows = {v["name"]: v for v in results["variants"]}
    assert list(rows) == [
        "expert/highest-count",
        "expert/random",
        "rule-of-thumb/highest-count",
        "rule-of-thumb/random",
        "learned/highest-count",
        "learned/random",
        "learned/highest-count/nearest",
        "learned/random/nearest",
        "context/knn-10",
        "majority",
        "ceiling",
        "ceiling-strict",
        "ceiling-matched-one",
        "baseline",
    ]
    assert rows["rule-of-thumb/random"]["feedback_base"] == "rule-of-thumb"
    assert rows["learned/random/nearest"]["fallback"] == "nearest"
    assert "fallback" not in rows["learned/random"]
    for row in rows.values():
        assert {"name", "feedback_base", "selector"} <= set(row)
        for metric in ("most_common", "most_common_strict", "matched_one", "mean_rank"):
            assert set(row[metric]) >= {"mean", "ci_low", "ci_high", "per_repetition"}
            assert "p_vs_baseline" in row[metric]
        strict, lenient = row["most_common_strict"], row["most_common"]
        assert all(s <= m for s, m in zip(strict["per_repetition"], lenient["per_repetition"]))
    assert results["experiment"]["comparators"] == {"seed": 5, "trials": 8}
    assert rows["learned/highest-count/nearest"]["no_candidates"]["mean"] == 0.0


def test_adding_variants_leaves_the_others_numbers_as_they_were(small_one, every_kind):
    plain = json.loads((small_one / "results.json").read_text())
    more = json.loads((every_kind / "results.json").read_text())
    rows = {v["name"]: v for v in more["variants"]}
    for v in plain["variants"]:
        assert rows[v["name"]]["most_common"] == v["most_common"], v["name"]
        assert rows[v["name"]]["mean_rank"]["mean"] == v["mean_rank"]["mean"], v["name"]


def test_the_comparators_fit_on_hand_made_trials():
    from trustcli.evaluation.comparators import fit_comparators

    names = ("speed", "safety", "missed-object")
    observations = [
        ("<==", ["speed", "speed", "safety"]),
        ("<==", ["safety", "speed"]),  # a tie: both count (lenient), neither strictly
        ("<==", ["safety", "safety"]),
        ("<==", ["safety"]),
        (">==", ["missed-object"]),
        (">==", ["missed-object", "safety", "missed-object"]),
    ]
    fitted = fit_comparators(names, observations, seed=1, trials=9)
    # "<==": safety tops 3 trials (one a tie), speed 2.
    assert fitted.per_relationship == {"<==": "safety", ">==": "missed-object"}
    assert fitted.majority == "safety"  # 3 trials, against 2 each for the others
    assert fitted.ceiling("=<=") == "safety"  # an R never seen: the majority
    assert (fitted.scored, fitted.seed, fitted.trials) == (6, 1, 9)
    # Equal lenient counts go to the strict ones (safety 1 unique top, speed none).
    trials = [["speed", "safety"], ["safety"], ["speed", "missed-object"]]  # 2 each, leniently
    tie = fit_comparators(names, [("<==", t) for t in trials], 1, 3)
    assert tie.per_relationship["<=="] == "safety"
    order = fit_comparators(names, [("<==", ["safety", "speed"])], 1, 1)
    assert order.per_relationship["<=="] == "speed"  # then the scenario's order


def test_each_metric_has_its_own_ceiling_fitted_on_hand_made_trials():
    from trustcli.evaluation.comparators import CEILINGS, fit_comparators

    names = ("speed", "safety", "missed-object")
    observations = [
        *[("<==", ["speed", "missed-object"])] * 3,  # ties: both lenient, neither strict
        *[("<==", ["safety", "safety", "missed-object"])] * 2,  # safety the unique top
        ("<==", ["speed"]),
    ]
    fitted = fit_comparators(names, observations, seed=1, trials=6)
    # lenient: speed tops 4 trials, missed-object 3, safety 2
    assert fitted.explain("ceiling", "<==") == fitted.ceiling("<==") == "speed"
    # strict: safety is the unique most common twice, speed once, missed-object never
    assert fitted.explain("ceiling-strict", "<==") == "safety"
    # given at all: missed-object in 5 trials, speed in 4, safety in 2
    assert fitted.explain("ceiling-matched-one", "<==") == "missed-object"
    # an R never seen takes the overall best type of the ceiling's own metric
    assert fitted.explain("majority", ">>>") == fitted.majority == "speed"
    assert fitted.explain("ceiling-strict", ">>>") == fitted.majority_strict == "safety"
    assert fitted.explain("ceiling-matched-one", ">>>") == "missed-object"
    with pytest.raises(ValueError, match="not a comparator"):
        fitted.explain("baseline", "<==")
    assert set(CEILINGS.values()) == {"most_common", "most_common_strict", "matched_one"}


def test_fig3_and_the_strict_table_from_hand_made_results(tmp_path):
    from trustcli.evaluation.report_md import strict_markdown
    from trustcli.render import budget_series, render_budget

    def entry(mean):
        return {"mean": mean, "ci_low": mean - 1, "ci_high": mean + 1, "per_repetition": [mean]}

    def row(name, base, selector, pieces=None, **extra):
        r = {"name": name, "feedback_base": base, "selector": selector, **extra}
        for metric in ("most_common", "most_common_strict", "matched_one", "mean_rank"):
            r[metric] = entry(50.0)
        if pieces is not None:
            r["feedback_pieces"] = pieces
        return r

    results = {
        "experiment": {"comparators": {"seed": 7, "trials": 100}},
        "variants": [
            row("expert/highest-count", "expert", "highest-count", 80),
            row("learned/highest-count", "learned", "highest-count", 1000),
            row("learned-400/highest-count", "learned-400", "highest-count", 18000),
            row(
                "learned/highest-count/nearest",
                "learned",
                "highest-count",
                1000,
                fallback="nearest",
            ),
            row("ceiling", None, "ceiling"),
        ],
    }
    assert [p for p, _ in budget_series(results)["highest-count"]] == [1000, 18000]
    render_budget(results, tmp_path)
    assert (tmp_path / "fig3.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text = "\n".join(strict_markdown(results, ["fig3.png"]))
    assert "highest-count + nearest" in text and "seed 7" in text and "fig3" in text


def test_ceiling_convergence_refits_the_evaluations_own_comparators(every_kind):
    """tools/ceiling_convergence.py at the experiment's own fitting size gives back the
    ceilings results.json holds, scored on the same trials."""
    import subprocess
    import sys

    results = json.loads((every_kind / "results.json").read_text())
    rows = {v["name"]: v for v in results["variants"]}
    done = subprocess.run(
        [
            sys.executable,
            str(ROOT / "tools" / "ceiling_convergence.py"),
            str(every_kind.parent / "experiment.yaml"),
            str(every_kind),
            "--sizes",
            "4,8",
            "--workers",
            "1",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    for name, metric in (
        ("ceiling", "most_common"),
        ("ceiling-strict", "most_common_strict"),
        ("ceiling-matched-one", "matched_one"),
    ):
        want = f"{rows[name][metric]['mean']:.2f}"
        line = next(x for x in lines if x.startswith("     8 trials") and f" {name} " in x)
        assert line.endswith(f"{name} {metric} {want}"), (line, want)
    expert = next(x for x in lines if x.startswith("expert/highest-count matched_one"))
    assert expert.endswith(f"{rows['expert/highest-count']['matched_one']['mean']:.2f}")
