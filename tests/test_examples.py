"""examples/ and notebooks/: each script runs as a user runs it, and does what it says."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
import yaml

import trustcli as t
from tests.conftest import ROOT, run_trust

EXAMPLES = ROOT / "examples"
DELIVERY = EXAMPLES / "delivery-robot.yaml"
NOTEBOOK = ROOT / "notebooks" / "paper_figures.py"


def run_script(path, *args, cwd, env=None):
    """`python path args…` from `cwd`, as the tutorial runs it."""
    return subprocess.run(
        [sys.executable, str(path), *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        env={**os.environ, **(env or {})},
        timeout=600,  # a bound for a hang, not a measure
    )


def test_every_script_of_examples_is_run_here():
    tested = {"own_robot_loop", "own_operator", "logs_to_feedback", "explain_adaptations"}
    assert {p.stem for p in EXAMPLES.glob("*.py")} == tested


@pytest.mark.parametrize("script", sorted(p.name for p in EXAMPLES.glob("*.py")))
def test_each_script_uses_the_public_names_only(script):
    """docs/api.md: the examples use the names `import trustcli` exports, nothing inside it
    (a module of trustcli may move; those names stay)."""
    import ast

    tree = ast.parse((EXAMPLES / script).read_text())
    inside = [
        ast.unparse(node) for node in ast.walk(tree)
        if (isinstance(node, ast.ImportFrom) and (node.module or "").startswith("trustcli"))
        or (isinstance(node, ast.Import)
            and any(a.name.startswith("trustcli.") for a in node.names))
    ]  # fmt: skip
    assert inside == []


def test_the_loop_with_your_own_components_adapts_explains_and_learns_cases(tmp_path):
    done = run_script(EXAMPLES / "own_robot_loop.py", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert sum(line.startswith("session ") for line in lines) == 5
    assert any("(no usable case: random-unevaluated)" in line for line in lines)  # empty base
    assert any("(case 0)" in line for line in lines)  # a later session retrieves a learned case
    assert any("tell me to keep further away from people" in line for line in lines)
    learned = int(lines[-1].split()[0])
    trusted = sum("trustworthy after" in line for line in lines)
    assert 1 <= learned <= trusted


@pytest.mark.usefixtures("kernels")
def test_your_own_operator_model_interrupts_as_it_is_written(tmp_path):
    done = run_script(EXAMPLES / "own_operator.py", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    officer = next(line for line in done.stdout.splitlines() if "safety-officer" in line)
    # The officer speaks from `safety` for contacts, misses and false negatives: it leads.
    assert officer.split("feedback: ")[1].startswith("safety ")
    assert "A session with the safety officer" in done.stdout
    assert "after" in done.stdout.splitlines()[-1]


def test_your_own_operator_is_named_module_callable_on_the_command_line(kernels):
    done = run_trust(
        "simulate", "-b", "speed=3.0,padding=0.2,scan_time=2.0,scan_distance=0.5",
        "--operator", "own_operator:safety_officer", "--runs", "20", "--json",
        cwd=EXAMPLES,
    )  # fmt: skip
    assert done.code == 0, done.stderr
    records = [json.loads(line) for line in done.stdout.splitlines() if line.startswith("{")]
    assert len(records) == 20


def test_robot_logs_become_session_events_learn_feedback_reads(tmp_path):
    done = run_script(EXAMPLES / "logs_to_feedback.py", EXAMPLES / "robot-log.csv",
                      tmp_path / "sessions.jsonl", cwd=tmp_path)  # fmt: skip
    assert done.returncode == 0, done.stderr
    events = [json.loads(line) for line in (tmp_path / "sessions.jsonl").read_text().splitlines()]
    assert {e["kind"] for e in events} == {"session-event"}
    assert sum(e["event"] == "session-start" for e in events) == 8
    # Each session's end as docs/formats.md lists it (`session_end_data`): E_past holds
    # every behavior left, so one per behavior but a trusted B_final.
    ends = [e for e in events if e["event"] == "session-end"]
    assert len(ends) == 8
    for end in ends:
        trusted = end["outcome"] == "trustworthy"
        assert len(end["past"]) == end["behaviors"] - trusted
        assert end["case"] == (trusted and bool(end["past"]))
        assert sum(p["commands"] for p in end["past"]) <= end["runs"]
    # The command learns what the script learned through the library, count for count.
    learned = run_trust("learn-feedback", tmp_path / "sessions.jsonl", "--scenario", DELIVERY,
                        "--out", tmp_path / "learned.yaml")  # fmt: skip
    assert learned.code == 0, learned.stderr
    scenario = t.load_scenario(DELIVERY)
    from_cli = t.load_feedback_base(tmp_path / "learned.yaml", scenario)
    from_library = t.learn_feedback(t.read_session_logs([tmp_path / "sessions.jsonl"], scenario))
    assert from_cli.counts() == t.FeedbackBase.from_counts(
        scenario.space.names, scenario.vocabulary, from_library
    ).counts()
    assert f"{len(from_cli)} feedback relationships" in done.stdout
    # Every piece of feedback in the log is learned from but those whose R is all '='.
    given = sum(bool(row.split(",")[4]) for row in _rows())
    assert sum(from_cli.counts().values()) <= given


def _rows():
    lines = (EXAMPLES / "robot-log.csv").read_text().splitlines()
    return [line for line in lines if not line.startswith("#")][1:]


def test_a_log_row_that_does_not_fit_is_one_line_naming_it(tmp_path):
    log = tmp_path / "log.csv"
    text = (EXAMPLES / "robot-log.csv").read_text()
    log.write_text(text.replace("hurry up", "go go go", 1))
    done = run_script(EXAMPLES / "logs_to_feedback.py", log, tmp_path / "s.jsonl", cwd=tmp_path)
    assert done.returncode == 2
    line = next(i for i, row in enumerate(text.splitlines(), 1) if "hurry up" in row)
    assert done.stderr == (
        f"error: {log}: line {line}, phrase: 'go go go' is not a phrase of any feedback category\n"
    )
    assert not (tmp_path / "s.jsonl").exists()


def test_your_agents_adaptations_are_explained_and_the_pairs_file_is_trusts(tmp_path):
    done = run_script(EXAMPLES / "explain_adaptations.py", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.count("I adapted my behavior because") >= 12
    assert "no feedback relationship has it" in done.stdout  # an R the base never saw
    pairs = yaml.safe_load((tmp_path / "delivery-pairs.yaml").read_text())
    assert pairs["kind"] == "behavior-pairs" and len(pairs["pairs"]) == 4
    explained = run_trust(
        "explain", "--scenario", DELIVERY, "-f", tmp_path / "delivery-feedback.yaml",
        "--pairs", tmp_path / "delivery-pairs.yaml", "--json", cwd=tmp_path,
    )  # fmt: skip
    assert explained.code == 0, explained.stderr
    records = [json.loads(line) for line in explained.stdout.splitlines()]
    assert len(records) == 4


def test_a_behavior_shows_its_values_not_its_indices():
    space = t.load_scenario(DELIVERY).space
    b = space.parse_inline("speed=0.9,clearance=0.2,route=quiet-corridors")
    assert repr(b) == "Behavior(speed=0.9, clearance=0.2, route='quiet-corridors')"
    assert "indices" not in repr(b)


def test_the_paper_figures_notebook_runs_as_a_script(tmp_path):
    done = run_script(NOTEBOOK, cwd=tmp_path, env={"TRUST_FIGURES": str(tmp_path)})
    assert done.returncode == 0, done.stderr
    _check_notebook_output(done.stdout, tmp_path)


def test_the_paper_figures_notebook_runs_as_a_notebook(tmp_path, monkeypatch):
    jupytext = pytest.importorskip("jupytext", reason="the docs extra is not installed")
    nbclient = pytest.importorskip("nbclient")
    notebook = jupytext.read(NOTEBOOK)
    monkeypatch.setenv("TRUST_FIGURES", str(tmp_path))  # the kernel inherits it
    nbclient.NotebookClient(
        notebook, timeout=600, kernel_name="python3",
        resources={"metadata": {"path": str(NOTEBOOK.parent)}},
    ).execute()  # fmt: skip
    printed = "".join(
        output.get("text", "")
        for cell in notebook.cells if cell.cell_type == "code"
        for output in cell.get("outputs", [])
    )  # fmt: skip
    _check_notebook_output(printed, tmp_path)


def _check_notebook_output(printed: str, folder):
    """Both figures drawn, and the paper's stated numbers printed beside ours."""
    from PIL import Image

    for name in ("paper-fig1.png", "paper-fig2.png"):
        with Image.open(folder / name) as image:
            assert image.size[0] > 600 and image.size[1] > 300
    results = json.loads((ROOT / "docs" / "paper-results.json").read_text())
    expert = next(v for v in results["variants"] if v["name"] == "expert/highest-count")
    assert f"{expert['most_common']['mean']:5.1f}" in printed
    paper = [line for line in printed.splitlines() if line.strip().startswith("the paper")]
    assert [line.split()[-2:] for line in paper] == [["75", "91"], ["61", "81"]]
