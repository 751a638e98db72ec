"""`trust simulate` through the real entry point."""

from __future__ import annotations

import json
import re

import pytest

from tests.conftest import PATROL

BEHAVIOR = "speed=2.0,padding=0.5,scan_time=3.0,scan_distance=0.5"


def test_simulate_writes_runs_prints_a_summary_and_renders(trust, tmp_path):
    out, png = tmp_path / "runs.jsonl", tmp_path / "run.png"
    done = trust(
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


def test_simulate_is_deterministic_per_seed(trust, tmp_path):
    texts = []
    for name in ("a", "b"):
        path = tmp_path / f"{name}.jsonl"
        trust(
            "simulate",
            "-b",
            BEHAVIOR,
            "--operator",
            "detection-focused",
            "-n",
            "3",
            "--seed",
            "12",
            "-o",
            path,
        )
        texts.append(path.read_bytes())
    assert texts[0] == texts[1]
    json_lines = trust(
        "simulate",
        "-b",
        BEHAVIOR,
        "--operator",
        "detection-focused",
        "-n",
        "3",
        "--seed",
        "12",
        "--json",
    ).stdout
    assert json_lines.encode() == texts[0]


def scenario_with(tmp_path, old: str, new: str, name="s.yaml"):
    text = PATROL.read_text()
    assert old in text, old
    path = tmp_path / name
    path.write_text(text.replace(old, new, 1))
    return path


BAD_SCENARIOS = {
    "missing field": ("  radius_m: 0.35\n", "", "missing field 'radius_m'", "robot"),
    "negative radius": (
        "  radius_m: 0.35\n",
        "  radius_m: -0.35\n",
        "greater than 0",
        "robot.radius_m",
    ),
    "goal inside an obstacle": (
        "  goal: [70, 47.5]",
        "  goal: [30, 30]",
        "inside an obstacle",
        "world.goal",
    ),
    "unreachable goal": (
        "    - {kind: building, rect: [78, 0, 90, 20]}",
        "    - {kind: building, rect: [78, 0, 90, 20]}\n"
        "    - {kind: wall, rect: [64, 44, 90, 44.3]}",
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
        "    - {name: south-street-west, rect: [4, 3.5, 15, 8.5]}\n"
        "    - {name: south-street-middle, rect: [24, 4.5, 36, 9.5]}\n"
        "    - {name: south-street-east, rect: [46, 3.5, 58, 8]}\n"
        "    - {name: east-street-south, rect: [67, 12, 73, 22]}\n"
        "    - {name: east-street-north, rect: [67, 26, 73, 46]}\n",
        "    - {name: roof, rect: [20, 20, 30, 30]}\n",
        "leave room for 0 of the 6 objects",
        "world.object_regions",
    ),
    "overlapping regions too small": (
        "    - {name: south-street-west, rect: [4, 3.5, 15, 8.5]}\n"
        "    - {name: south-street-middle, rect: [24, 4.5, 36, 9.5]}\n"
        "    - {name: south-street-east, rect: [46, 3.5, 58, 8]}\n"
        "    - {name: east-street-south, rect: [67, 12, 73, 22]}\n"
        "    - {name: east-street-north, rect: [67, 26, 73, 46]}\n",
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
def test_a_bad_scenario_is_one_line_and_nothing_written(trust, tmp_path, case):
    old, new, problem, place = BAD_SCENARIOS[case]
    scenario = scenario_with(tmp_path, old, new)
    out, png = tmp_path / "runs.jsonl", tmp_path / "run.png"
    done = trust(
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
        (["--operator", "speed-focused", "--runs", "0"], "--runs: must be at least 1"),
        (["--operator", "speed-focused", "--render", "run.jpg"], "name it .png"),
        (["--operator", "speed-focused", "-o", "nowhere/runs.jsonl"], "no folder"),
    ],
)
def test_bad_simulate_options_are_one_line(trust, tmp_path, args, problem):
    done = trust("simulate", "-b", BEHAVIOR, *args, cwd=tmp_path)
    assert done.code == 2, done.stderr
    assert len(done.stderr.strip().splitlines()) == 1
    assert re.search(re.escape(problem), done.stderr), done.stderr
    assert list(tmp_path.iterdir()) == []


def test_a_scenario_without_a_world_cannot_be_simulated(trust, tmp_path):
    text = PATROL.read_text()
    path = tmp_path / "core.yaml"
    path.write_text(text[: text.index("# ---- The simulated world")])
    done = trust("simulate", "-s", path, "-b", BEHAVIOR, "--operator", "speed-focused")
    assert done.code == 2
    assert "no 'world' section" in done.stderr
