"""`trust simulate` through the real entry point (`trustcli.cli.main`, in this process; once
as the console script)."""

from __future__ import annotations

import json
import re

import pytest

from tests.conftest import PATROL

pytestmark = pytest.mark.usefixtures("kernels")

BEHAVIOR = "speed=2.0,padding=0.5,scan_time=3.0,scan_distance=0.5"


def test_simulate_writes_runs_prints_a_summary_and_renders(cli, tmp_path):
    out, png = tmp_path / "runs.jsonl", tmp_path / "run.png"
    done = cli(
        "simulate",
        "-b",
        BEHAVIOR,
        "--operator",
        "speed-focused",
        "--runs",
        "8",
        "--seed",
        "4",
        "-o",
        out,
        "--render",
        png,
    )
    assert done.code == 0, done.stderr
    assert "8 runs of" in done.stdout and "Outcomes" in done.stdout
    lines = [json.loads(line) for line in out.read_text().splitlines()]
    assert [r["run"] for r in lines] == list(range(8))
    assert all(r["kind"] == "run" and r["seed"] == 4 for r in lines)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_simulate_is_deterministic_per_seed(trust, cli, tmp_path):
    """The same bytes from another process, from this one again, and on stdout."""
    command = ("simulate", "-b", BEHAVIOR, "--operator", "detection-focused", "-n", "3")
    command += ("--seed", "12")
    texts = []
    for name, run in (("a", trust), ("b", cli), ("c", cli)):
        path = tmp_path / f"{name}.jsonl"
        assert run(*command, "-o", path).code == 0
        texts.append(path.read_bytes())
    assert texts[0] == texts[1] == texts[2]
    assert len(texts[0].splitlines()) == 3
    done = cli(*command, "--json")
    assert done.code == 0 and done.stdout.encode() == texts[0]


def scenario_with(tmp_path, old: str, new: str, name="s.yaml"):
    text = PATROL.read_text()
    assert old in text, old
    path = tmp_path / name
    path.write_text(text.replace(old, new, 1))
    return path


_TEXT = PATROL.read_text()
#: The scenario's whole object_regions list, as written.
REGIONS = _TEXT[
    _TEXT.index("  object_regions:\n") + len("  object_regions:\n") : _TEXT.index("  objects:\n")
]

BAD_SCENARIOS = {
    "missing field": ("  radius_m: 0.35\n", "", "missing field 'radius_m'", "robot"),
    "negative radius": (
        "  radius_m: 0.35\n",
        "  radius_m: -0.35\n",
        "greater than 0",
        "robot.radius_m",
    ),
    "goal inside an obstacle": (
        "  goal: [40, 56]",
        "  goal: [30, 30]",
        "inside an obstacle",
        "world.goal",
    ),
    "unreachable goal": (
        "    - {kind: building, rect: [78, 0, 90, 20]}",
        "    - {kind: building, rect: [78, 0, 90, 20]}\n"
        "    - {kind: wall, rect: [0, 53, 90, 53.3]}",
        "cannot be reached",
        "world.goal",
    ),
    "unknown field": (
        "  object_regions:\n",
        "  object_regions:\n    - {name: roof, rect: [20, 20, 30, 30]}\n  unused_regions:\n",
        "unknown field 'unused_regions'",
        "world",
    ),
    "regions inside buildings": (
        REGIONS,
        "    - {name: roof, rect: [20, 20, 30, 30]}\n",
        "leave room for 0 of the 6 objects",
        "world.object_regions",
    ),
    "overlapping regions too small": (
        REGIONS,
        "    - {name: a, rect: [4, 4, 7, 7]}\n    - {name: b, rect: [5, 5, 8, 8]}\n",
        "leave room for",
        "world.object_regions",
    ),
    "operator feedback of an unknown category": (
        "    p_contact: 0.05\n",
        "    p_contact: 0.05\n    feedback: {late: speedy, contact: safety, false_positive:"
        " false-positive, false_negative: false-negative, missed: missed-object}\n",
        "unknown feedback category 'speedy'",
        "operators[0].feedback.late",
    ),
}


@pytest.mark.parametrize("case", list(BAD_SCENARIOS))
def test_a_bad_scenario_is_one_line_and_nothing_written(cli, tmp_path, case):
    old, new, problem, place = BAD_SCENARIOS[case]
    scenario = scenario_with(tmp_path, old, new)
    out, png = tmp_path / "runs.jsonl", tmp_path / "run.png"
    done = cli(
        "simulate",
        "-s",
        scenario,
        "-b",
        BEHAVIOR,
        "--operator",
        "speed-focused",
        "-o",
        out,
        "--render",
        png,
    )
    assert done.code == 2, (done.stdout, done.stderr)
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in done.stderr, done.stderr
    assert problem in lines[0] and place in lines[0] and "s.yaml" in lines[0], lines[0]
    assert not out.exists() and not png.exists()


@pytest.mark.parametrize(
    ("args", "problem"),
    [
        (["--operator", "lazy"], "unknown operator 'lazy'"),
        (["--operator", "speed-focused", "--runs", "0"], "--runs: must be in 1 … 100,000, not 0"),
        (["--operator", "speed-focused", "--render", "run.jpg"], "name it .png"),
        (["--operator", "speed-focused", "-o", "nowhere/runs.jsonl"], "no folder"),
    ],
)
def test_bad_simulate_options_are_one_line(cli, tmp_path, args, problem):
    done = cli("simulate", "-b", BEHAVIOR, *args, cwd=tmp_path)
    assert done.code == 2, done.stderr
    assert len(done.stderr.strip().splitlines()) == 1
    assert re.search(re.escape(problem), done.stderr), done.stderr
    assert list(tmp_path.iterdir()) == []


def test_a_scenario_without_a_world_cannot_be_simulated(cli, tmp_path):
    text = PATROL.read_text()
    path = tmp_path / "core.yaml"
    path.write_text(text[: text.index("# ---- The simulated world")])
    done = cli("simulate", "-s", path, "-b", BEHAVIOR, "--operator", "speed-focused")
    assert done.code == 2
    assert "no 'world' section" in done.stderr


def test_every_run_record_matches_its_schema(tmp_path, cli):
    from trustcli.files.schemas import RunRecord

    out = tmp_path / "runs.jsonl"
    done = cli(
        "simulate",
        "-b",
        "speed=6.0,padding=0.1,scan_time=1.0,scan_distance=1.0",
        "--operator",
        "speed-focused",
        "-n",
        "10",
        "-o",
        out,
    )
    assert done.code == 0, done.stderr
    lines = out.read_text().splitlines()
    assert len(lines) == 10
    for line in lines:
        RunRecord.model_validate_json(line)


def test_per_reason_weights_from_the_command_line(cli):
    args = [
        "simulate",
        "-b",
        "speed=6.0,padding=0.5,scan_time=3.0,scan_distance=0.5",
        "--operator",
        "speed-focused",
        "-n",
        "6",
        "--trust",
    ]
    plain = cli(*args)
    heavy = cli(*args, "--weights", "per-reason", "--reason-weights", "missed=2,contact=3")
    assert plain.code == 0 and heavy.code == 0, heavy.stderr
    assert plain.stdout != heavy.stdout  # missed objects weigh double: a different estimate
    bad = cli(*args, "--reason-weights", "missed=2")
    assert bad.code == 2
    assert "--reason-weights: goes with the per-reason weighting, not uniform" in bad.stderr
