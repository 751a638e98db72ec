"""`trust` through its real entry point: output, files, and every kind of bad input.

`trustcli.cli.main`, which is all the console script calls, runs in this process (`cli`);
the console script itself runs once for its output and once for a bad input (`trust`)."""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

import pytest

from tests.conftest import EXPERT, NOISY, PATROL, ROOT

FROM = "speed=8.0,padding=0.3,scan_time=1.0,scan_distance=1.0"
TO = "speed=4.0,padding=0.3,scan_time=3.0,scan_distance=0.5"
PAIRS = ROOT / "examples" / "adaptations.yaml"


def test_explain_prints_the_sentence_and_the_candidates(trust):
    done = trust("explain", "-f", NOISY, "--from", FROM, "--to", TO, "-m", "highest-group-count")
    assert done.code == 0, done.stderr
    first = " ".join(done.stdout.split("\n\n")[0].splitlines()[:2])  # wrapped at 80 columns
    assert first == (
        "I adapted my behavior because I think you were going to tell me to"
        " watch for the objects you pass"
    )
    assert "R = >=<> (speed fell, scan_time rose, scan_distance fell)" in done.stdout
    assert "there was another object back there" in done.stdout
    assert "Groups of F by feedback type" in done.stdout


def test_explain_json_is_the_record(cli):
    done = cli("explain", "-f", NOISY, "--from", FROM, "--to", TO, "--json")
    record = json.loads(done.stdout)
    assert record["kind"] == "explanation"
    assert record["relationship"] == ">=<>"
    assert record["expected_feedback"] == {
        "category": "false-negative",
        "feedback": "that was a threat!",
    }
    assert [c["count"] for c in record["candidates"]] == [4, 3, 2, 1]


def test_behaviors_may_be_files(cli, tmp_path):
    for name, text in (("a.yaml", FROM), ("b.json", TO)):
        values = dict(item.split("=") for item in text.split(","))
        body = {
            "kind": "behavior",
            "schema_version": 1,
            "values": {k: float(v) for k, v in values.items()},
        }
        (tmp_path / name).write_text(json.dumps(body))
    done = cli(
        "explain", "-f", NOISY, "--from", tmp_path / "a.yaml", "--to", tmp_path / "b.json", "--json"
    )
    assert done.code == 0, done.stderr
    assert json.loads(done.stdout)["relationship"] == ">=<>"


def test_no_explanation_is_said_not_failed(cli):
    unmatched = FROM.replace("scan_distance=1.0", "scan_distance=0.5")  # R = '===>'
    done = cli("explain", "-f", NOISY, "--from", FROM, "--to", unmatched)
    assert done.code == 0
    assert done.stdout.startswith("No explanation: no feedback relationship")
    record = json.loads(
        cli("explain", "-f", NOISY, "--from", FROM, "--to", unmatched, "--json").stdout
    )
    assert record["expected_feedback"] is None and record["sentence"] is None


def test_pairs_write_json_lines_deterministically(trust, cli, tmp_path):
    outs = []
    for i, run in enumerate((trust, cli)):  # another process, and this one
        out = tmp_path / f"e{i}.jsonl"
        done = run(
            "explain", "-f", NOISY, "--pairs", PAIRS, "-m", "random", "--seed", "3", "-o", out
        )
        assert done.code == 0, done.stderr
        outs.append(out.read_bytes())
    assert outs[0] == outs[1]
    lines = [json.loads(line) for line in outs[0].splitlines()]
    assert len(lines) == 6 and all(r["kind"] == "explanation" for r in lines)
    stdout = cli("explain", "-f", NOISY, "--pairs", PAIRS, "-m", "random", "--seed", "3").stdout
    assert stdout.encode() == outs[0]


def test_the_default_scenario_is_found_from_any_folder(cli, tmp_path):
    done = cli("explain", "-f", EXPERT, "--from", FROM, "--to", TO, cwd=tmp_path)
    assert done.code == 0, done.stderr


def test_schema_prints_each_kind(cli):
    listing = cli("schema")
    assert "feedback-base" in listing.stdout
    schema = json.loads(cli("schema", "feedback-base").stdout)
    assert schema["properties"]["kind"]["const"] == "feedback-base"


def test_python_dash_m_is_the_same_command():
    import subprocess
    import sys

    done = subprocess.run(
        [sys.executable, "-m", "trustcli", "--version"], capture_output=True, text=True, cwd=ROOT
    )
    assert done.returncode == 0 and done.stdout.startswith("trust ")


# ---- bad input: one line naming the file and the place, exit 2, nothing touched ----------

FEEDBACK_HEAD = (
    "kind: feedback-base\nschema_version: 1\n"
    "components: [speed, padding, scan_time, scan_distance]\nrelationships:\n"
)


def bad_files(tmp: Path) -> dict[str, tuple[list[str], str, str]]:
    """name → (arguments, text the one line must contain, place it must contain)."""

    def write(name: str, content: str | bytes) -> Path:
        path = tmp / name
        path.write_bytes(content if isinstance(content, bytes) else content.encode())
        return path

    base = ["explain", "--from", FROM, "--to", TO, "-f"]
    fb = lambda line: FEEDBACK_HEAD + line + "\n"
    return {
        "empty file": (base + [write("empty.yaml", "")], "the file is empty", "empty.yaml"),
        "unparsable YAML": (
            base + [write("bad.yaml", "kind: [feedback-base\n")],
            "not valid YAML",
            "line 2",
        ),
        "unparsable JSON": (base + [write("bad.json", '{"kind": ')], "not valid JSON", "line 1"),
        "binary garbage": (
            base + [write("junk.yaml", bytes(range(256)) * 4)],
            "not a text file",
            "junk.yaml",
        ),
        "not UTF-8": (
            base + [write("latin.yaml", "kind: caf\xe9\n".encode("latin-1"))],
            "not a UTF-8 text file",
            "latin.yaml",
        ),
        "plain text": (
            base + [write("text.yaml", "hello there\n")],
            "not a trust file",
            "text.yaml",
        ),
        "wrong kind": (
            base + [PATROL],
            "this is a 'scenario' file, expected a 'feedback-base'",
            "patrol.yaml",
        ),
        "missing file": (base + [tmp / "nowhere.yaml"], "no such file", "nowhere.yaml"),
        "unknown suffix": (
            base + [write("fb.txt", "kind: feedback-base")],
            "unknown file type '.txt'",
            "fb.txt",
        ),
        "unknown component": (
            ["explain", "-f", EXPERT, "--from", FROM + ",colour=1", "--to", TO],
            "unknown component 'colour'",
            "--from",
        ),
        "value outside its set": (
            ["explain", "-f", EXPERT, "--from", FROM, "--to", TO.replace("3.0", "3.3")],
            "3.3 is not one of its values",
            "--to: scan_time",
        ),
        "value outside its set in a file": (
            [
                "explain",
                "-f",
                EXPERT,
                "--from",
                FROM,
                "--to",
                write(
                    "b.yaml",
                    "kind: behavior\nschema_version: 1\nvalues: {speed: 4.0, padding: 9.9,"
                    " scan_time: 1.0, scan_distance: 0.5}\n",
                ),
            ],
            "9.9 is not one of its values",
            "line 3, column 31 (values.padding)",
        ),
        "unknown feedback category": (
            base + [write("cat.yaml", fb("- {category: speeed, relationship: '<===', count: 1}"))],
            "unknown feedback category 'speeed'",
            "line 5",
        ),
        "negative count": (
            base + [write("neg.yaml", fb("- {category: speed, relationship: '<===', count: -2}"))],
            "greater than or equal to 1",
            "relationships[0].count",
        ),
        "malformed relationship": (
            base + [write("rel.yaml", fb("- {category: speed, relationship: '<=', count: 1}"))],
            "is not a relationship",
            "relationships[0].relationship",
        ),
        "unknown field": (
            base + [write("field.yaml", fb("- {category: speed, relationship: '<===', cnt: 1}"))],
            "unknown field 'cnt'",
            "relationships[0].cnt",
        ),
        "other components": (
            base
            + [write("comp.yaml", FEEDBACK_HEAD.replace("scan_distance", "colour") + "  []\n")],
            "written over components",
            "components",
        ),
        "unknown method": (
            ["explain", "-f", EXPERT, "--from", FROM, "--to", TO, "-m", "best"],
            "unknown selector 'best'",
            "--method",
        ),
        "unknown option": (["explain", "--fast"], "no such option --fast", "trust explain"),
        "missing option": (
            ["explain", "--from", FROM, "--to", TO],
            "missing option --feedback-base",
            "trust explain",
        ),
        "negative seed": (
            ["explain", "-f", EXPERT, "--from", FROM, "--to", TO, "--seed", "-1"],
            "must be a whole number in 0 … 2^63 − 1",
            "--seed",
        ),
        "no adaptation": (
            ["explain", "-f", EXPERT, "--from", FROM, "--to", FROM],
            "nothing was adapted",
            "--from",
        ),
        "a pair of one behavior twice": (
            [
                "explain",
                "-f",
                EXPERT,
                "--pairs",
                write(
                    "same.yaml",
                    "kind: behavior-pairs\nschema_version: 1\npairs:\n"
                    f"- {{from: '{FROM}', to: '{TO}'}}\n- {{from: '{FROM}', to: '{FROM}'}}\n",
                ),
            ],
            "nothing was adapted",
            "line 5, column 3 (pairs[1])",
        ),
        "bad pairs": (
            [
                "explain",
                "-f",
                EXPERT,
                "--pairs",
                write(
                    "p.yaml",
                    "kind: behavior-pairs\nschema_version: 1\npairs:\n"
                    f"- {{from: '{FROM}', to: 'speed=4.0'}}\n",
                ),
            ],
            "missing components padding, scan_time, scan_distance",
            "line 4, column 71 (pairs[0].to)",
        ),
        "unknown schema kind": (["schema", "case"], "unknown file kind 'case'", "KIND"),
        "bad scenario": (
            [
                "explain",
                "-f",
                EXPERT,
                "--from",
                FROM,
                "--to",
                TO,
                "-s",
                write(
                    "s.yaml", PATROL.read_text().replace("values: [0.25, 0.5", "values: [0.5, 0.25")
                ),
            ],
            "must increase strictly",
            "components[3].values",
        ),
    }


with tempfile.TemporaryDirectory() as scratch:
    CASES = list(bad_files(Path(scratch)))


@pytest.mark.parametrize("case", CASES)
def test_bad_input_is_one_line_and_exit_2(cli, tmp_path, case):
    assert_bad_input_is_one_line_and_exit_2(cli, tmp_path, case)


@pytest.mark.parametrize("case", ["unknown option", "unparsable YAML"])
def test_bad_input_through_the_console_script(trust, tmp_path, case):
    """A usage error of the option parser and one of a file, as a shell sees them."""
    assert_bad_input_is_one_line_and_exit_2(trust, tmp_path, case)


def assert_bad_input_is_one_line_and_exit_2(trust, tmp_path, case):
    args, problem, place = bad_files(tmp_path)[case]
    out = tmp_path / ("out.jsonl" if "--pairs" in args else "out.json")
    out.write_text("precious\n")
    before = sorted(p.name for p in tmp_path.iterdir())
    done = (
        trust(*args, "-o", out)
        if args[0] == "explain" and case != "unknown option"
        else trust(*args)
    )
    assert done.code == 2, (done.stdout, done.stderr)
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    assert "Traceback" not in done.stderr
    assert problem in lines[0] and place in lines[0], lines[0]
    assert out.read_text() == "precious\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_out_that_is_a_folder_is_refused(cli, tmp_path):
    done = cli("explain", "-f", EXPERT, "--from", FROM, "--to", TO, "-o", tmp_path)
    assert done.code == 2
    assert "is a folder" in done.stderr


def test_a_scenario_of_seven_components_works_the_same(cli, tmp_path):
    components = [{"name": f"m{i}", "values": [0.0, 1.0, 2.0]} for i in range(7)]
    scenario = {
        "kind": "scenario",
        "schema_version": 1,
        "name": "seven",
        "components": components,
        "feedback": [
            {"name": "up", "phrase": "turn it up", "synonyms": ["more"]},
            {"name": "down", "phrase": "turn it down"},
        ],
    }
    base = {
        "kind": "feedback-base",
        "schema_version": 1,
        "components": [c["name"] for c in components],
        "relationships": [
            {"feedback": "more", "category": "up", "relationship": "<=====>", "count": 2},
            {"category": "down", "relationship": "<=====>", "count": 1},
        ],
    }
    (tmp_path / "seven.json").write_text(json.dumps(scenario))
    (tmp_path / "fb.json").write_text(json.dumps(base))
    done = cli(
        "explain",
        "-s",
        tmp_path / "seven.json",
        "-f",
        tmp_path / "fb.json",
        "--json",
        "--from",
        ",".join(
            f"m{i}={1.0 if i in (1, 2, 3, 4, 5) else v}" for i, v in enumerate([0.0] * 6 + [2.0])
        ),
        "--to",
        ",".join(f"m{i}={v}" for i, v in enumerate([2.0] + [1.0] * 5 + [0.0])),
    )
    assert done.code == 0, done.stderr
    record = json.loads(done.stdout)
    assert record["relationship"] == "<=====>"
    assert record["expected_feedback"] == {"category": "up", "feedback": "more"}


def test_the_core_imports_no_cli_rich_pymunk_or_matplotlib():
    import subprocess
    import sys

    code = (
        "import sys, trustcli.core, trustcli.files; "
        "print(sorted(m for m in ('typer', 'rich', 'pymunk', 'matplotlib') if m in sys.modules))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert done.stdout.strip() == "[]", done.stderr
