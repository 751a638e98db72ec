"""Every class of bad input through the real entry point: exit 2, exactly one `error:` line on
stderr, no traceback, every file that was there before unchanged, within a few seconds of
this process's CPU time (not of the clock, which a loaded machine stretches).

The cases run `trustcli.cli.main` in this process (the console script calls nothing else),
so the corpus stays fast; tests/test_cli.py and tests/evaluation run it as a subprocess too.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import time
from pathlib import Path

import pytest

from tests.conftest import EXPERT, NOISY, PATROL, ROOT
from trustcli.cli import main

FROM = "speed=8.0,padding=0.3,scan_time=1.0,scan_distance=1.0"
TO = "speed=4.0,padding=0.3,scan_time=3.0,scan_distance=0.5"
CASES = ROOT / "casebases" / "patrol-random.yaml"
EVALUATED = ROOT / "examples" / "evaluated.yaml"
PAIRS = ROOT / "examples" / "adaptations.yaml"

BEHAVIOR = "kind: behavior\nschema_version: 1\nvalues: {speed: 1.0, padding: 0.5, scan_time: 2.0, scan_distance: 0.5}\n"  # noqa: E501
GOOD_PAIRS = "kind: evaluated-pairs\nschema_version: 1\npairs:\n  - {behavior: {speed: 9.0, padding: 0.1, scan_time: 0.5, scan_distance: 1.0}, time_s: 41.2, commands: 5}\n"  # noqa: E501


def checksums(folder: Path) -> dict[str, str]:
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file() and not p.is_symlink()
    }


def run(capsys, *args) -> tuple[int, str, str]:
    with pytest.raises(SystemExit) as done:
        main([str(a) for a in args])
    out, err = capsys.readouterr()
    return done.value.code, out, err


def assert_one_line(code, err, expected: str | None = None):
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    assert "Traceback" not in err
    if expected is not None:
        assert expected in lines[0], lines[0]


def adapt_evaluated(evaluated) -> list:
    return ["adapt", "-c", CASES, "-e", evaluated]


def explain(base) -> list:
    return ["explain", "-f", base, "--from", FROM, "--to", TO]


# (file name, text, command using {f} for the file, what the line must say)
FILES = [
    (
        "fb.yaml",
        "kind: feedback-base\nschema_version: 1\nrelationships: [\n",
        explain,
        "not valid YAML",
    ),
    ("fb.json", '{"kind": "feedback-base",', explain, "not valid JSON"),
    ("fb.yaml", BEHAVIOR, explain, "this is a 'behavior' file, expected a 'feedback-base' file"),
    ("fb.yaml", "- just\n- a list\n", explain, "not a trust file"),
    ("fb.txt", "kind: feedback-base\n", explain, "unknown file type"),
    (
        "fb.yaml",
        "kind: feedback-base\nschema_version: 1\ncomponents: [speed, padding, scan_time, scan_distance]\n"  # noqa: E501
        "relationships:\n  - {category: speeed, relationship: '<===', count: 1}\n",
        explain,
        "unknown feedback category 'speeed'",
    ),
    (
        "fb.yaml",
        "kind: feedback-base\nschema_version: 1\ncomponents: [speed, padding, scan_time, scan_distance]\n"  # noqa: E501
        "relationships:\n  - {category: speed, relationship: '<===', count: -3}\n",
        explain,
        "relationships[0].count",
    ),
    (
        "fb.yaml",
        "kind: feedback-base\nschema_version: 1\ncomponents: [speed, padding, scan_time, scan_distance]\n"  # noqa: E501
        "relationships:\n  - {category: speed, relationship: '<===', count: !!int 1.5}\n",
        explain,
        "line 5, column 52",
    ),
    (
        "fb.yaml",
        "kind: feedback-base\nschema_version: 1\ncomponents: [speed, padding, scan_time, scan_distance]\n"  # noqa: E501
        "relationships:\n  - {category: speed, relationship: '<===', count: " + "9" * 5000 + "}\n",
        explain,
        "line 5, column 52",
    ),
    (
        "fb.json",
        '{"kind": "feedback-base", "schema_version": 1, "components": [], "relationships": [{"count": '  # noqa: E501
        + "9" * 5000
        + "}]}",
        explain,
        "not valid JSON",
    ),
    (
        "fb.json",
        "[" * 100_000 + "]" * 100_000,
        explain,
        "line 1, column 500: not accepted: nested too deep",
    ),
    (
        "fb.yaml",
        "kind: feedback-base\n" + "a:\n" + "".join(" " * i + "- \n" for i in range(1, 200)),
        explain,
        "nested more than",
    ),
    ("fb.yaml", "kind: feedback-base\nkind: behavior\n", explain, "the key 'kind' is given twice"),
    ("fb.json", '{"kind": "feedback-base", "kind": "x"}', explain, "given twice"),
    ("fb.yaml", "kind: feedback-base\nschema_version: 1\nx: &a [*a]\n", explain, "alias"),
    # issue 22: aliases bounded by what they build, not by a count under a cap
    (
        "fb.yaml",
        "kind: feedback-base\na0: &a0 [x, x, x, x, x, x, x, x, x, x]\n"
        + "".join(f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]\n" for i in range(1, 12)),
        explain,
        "line 13, column 12: its aliases expand 147 items to 1,234,567,901,247 (an alias bomb?)",
    ),
    (
        "cb.yaml",
        "kind: adaptation-case-base\nschema_version: 1\nc0: &c0 [{final: 'speed=1.0'}]\n"
        + "".join(f"c{i}: &c{i} [{', '.join([f'*c{i - 1}'] * 8)}]\n" for i in range(1, 9))
        + "cases: *c8\n",
        lambda f: ["adapt", "-c", f, "-e", EVALUATED],
        "an alias bomb?",
    ),
    (
        "fb.yaml",
        "kind: feedback-base\nschema_version: 1\nrelationships:\n"
        "  - &r {category: speed, relationship: '<===', count: 1}\n" + "  - *r\n" * 5000,
        explain,
        "line 5, column 5: its aliases expand",
    ),
    ("fb.yaml", "\x00binary", explain, "not a text file"),
    ("fb.yaml", "   \n", explain, "the file is empty"),
    ("e.yaml", GOOD_PAIRS.replace("41.2", ".inf"), adapt_evaluated, "pairs[0].time_s"),
    ("e.yaml", GOOD_PAIRS.replace("41.2", "1e999"), adapt_evaluated, "pairs[0].time_s"),
    ("e.yaml", GOOD_PAIRS.replace("41.2", ".nan"), adapt_evaluated, "pairs[0].time_s"),
    ("e.yaml", GOOD_PAIRS.replace("speed: 9.0", "speed: 9.25"), adapt_evaluated, "9.25"),
    ("e.yaml", GOOD_PAIRS.replace("speed: 9.0", "sped: 9.0"), adapt_evaluated, "sped"),
    (
        "cb.yaml",
        re.sub(r"time_s: [0-9.]+", "time_s: .inf", CASES.read_text(), count=1),
        lambda f: ["adapt", "-c", f, "-e", EVALUATED],
        "time_s",
    ),
    (
        "s.yaml",
        PATROL.read_text().replace("size: [90, 62]", "size: [.nan, 62]"),
        lambda f: ["simulate", "-s", f, "-b", FROM, "--operator", "speed-focused"],
        "world.size",
    ),
    (
        "s.yaml",
        PATROL.read_text().replace(
            "feedback:\n  - name: speed",
            "  - name: colour\n    values: [red, blue]\n\nfeedback:\n  - name: speed",
        ),
        lambda f: ["simulate", "-s", f, "-b", FROM + ",colour=red", "--operator", "speed-focused"],
        "does not interpret the component 'colour'",
    ),
]


@pytest.mark.parametrize(
    ("name", "text", "command", "expected"),
    [
        # a scenario's world is built (its planner runs compiled kernels) before it is refused
        pytest.param(*case, marks=pytest.mark.simulated) if case[0] == "s.yaml" else case
        for case in FILES
    ],
    ids=[f"{i}-{case[3][:30]}" for i, case in enumerate(FILES)],
)
def test_bad_files_are_one_line(capsys, tmp_path, name, text, command, expected):
    path = tmp_path / name
    path.write_text(text)
    before = checksums(tmp_path)
    started = time.process_time()
    output = ["-o", tmp_path / "out.json"] if command is explain else ["--json"]
    code, _, err = run(capsys, *command(path), *output)
    assert time.process_time() - started < 5
    assert_one_line(code, err, expected)
    assert str(path) in err
    assert checksums(tmp_path) == before


def test_the_patrol_scenario_itself_still_loads(world):
    assert "size: [90, 62]" in PATROL.read_text()  # the FILES cases above edit this line
    assert "feedback:\n  - name: speed" in PATROL.read_text()


def test_an_alias_bomb_is_refused_at_once_using_little_memory(capsys, tmp_path):
    import resource

    lines = ["kind: feedback-base", "a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]" for i in range(1, 12)]
    path = tmp_path / "bomb.yaml"
    path.write_text("\n".join(lines) + "\n")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    started = time.process_time()
    code, _, err = run(capsys, *explain(path))
    assert time.process_time() - started < 1.0
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - peak < 100_000  # KiB
    assert_one_line(code, err, "alias bomb")


@pytest.mark.parametrize("special", ["fifo", "dev-zero-symlink", "directory", "device"])
def test_only_regular_files_are_read(capsys, tmp_path, special):
    path = tmp_path / "fb.yaml"
    if special == "fifo":
        os.mkfifo(path)
        expected = "not a regular file (a FIFO)"
    elif special == "dev-zero-symlink":
        path.symlink_to("/dev/zero")
        expected = "not a regular file (a character device)"
    elif special == "directory":
        path.mkdir()
        expected = "is a folder, not a file"
    else:
        path = Path("/dev/null.yaml") if Path("/dev/null.yaml").exists() else tmp_path / "n.yaml"
        if not path.exists():
            path.symlink_to("/dev/null")
        expected = "not a regular file"
    started = time.process_time()
    code, _, err = run(capsys, *explain(path))
    assert time.process_time() - started < 5
    assert_one_line(code, err, expected)


def test_a_file_too_large_is_refused_before_reading(capsys, tmp_path, monkeypatch):
    import trustcli.files.opener as opener

    monkeypatch.setattr(opener, "MAX_FILE_BYTES", 1000)
    path = tmp_path / "fb.yaml"
    path.write_text("kind: feedback-base\n" + "#" * 2000 + "\n")
    code, _, err = run(capsys, *explain(path))
    assert_one_line(code, err, "too large")


SESSION_LINE = {
    "kind": "session-event",
    "schema_version": 1,
    "session": 0,
    "event": "session-start",
    "operator": "speed-focused",
}


@pytest.mark.parametrize(
    ("line", "expected"),
    [
        ('{"kind": "run"}', "not a session log"),
        (json.dumps({**SESSION_LINE, "schema_version": 7}), "line 2, schema_version"),
        (json.dumps({**SESSION_LINE, "session": -1}), "line 2, session"),
        (json.dumps({**SESSION_LINE, "event": "party"}), "line 2, event"),
        (json.dumps(SESSION_LINE)[:-1] + ', "session": 1}', "given twice"),
        (json.dumps(SESSION_LINE).replace('"speed-focused"', "NaN"), "NaN"),
        (json.dumps(SESSION_LINE)[:30], "truncated"),
        (
            json.dumps(
                {**SESSION_LINE, "event": "run", "feedback_given": True, "record": "nothing"}
            ),
            "line 2",
        ),
    ],
)
def test_bad_session_logs_are_one_line(capsys, tmp_path, line, expected):
    log = tmp_path / "log.jsonl"
    log.write_text(json.dumps(SESSION_LINE) + "\n" + line + "\n")
    before = checksums(tmp_path)
    code, _, err = run(capsys, "learn-feedback", log, "--out", tmp_path / "fb.yaml")
    assert_one_line(code, err, expected)
    assert str(log) in err
    assert checksums(tmp_path) == before


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["--weights", "per-reason", "--reason-weights", "contact=-1"], "finite number ≥ 0"),
        (["--weights", "per-reason", "--reason-weights", "contact=inf"], "finite number ≥ 0"),
        (["--weights", "per-reason", "--reason-weights", "contact=nan"], "finite number ≥ 0"),
        (["--weights", "per-reason", "--reason-weights", "coffee=2"], "unknown reason 'coffee'"),
        (["--tau-t", "inf"], "finite"),
        (["--tau-u", "1"], "τ_U < 0 < τ_T"),
        (["--tau-t", "nan"], "finite"),
        (["--weights", "loud"], "loud"),
        (["--runs", "1000000000"], "--runs: must be in 1 … 100,000"),
        (["--seed", "-1"], "--seed"),
    ],
)
def test_bad_numbers_on_the_command_line(capsys, args, expected):
    code, _, err = run(capsys, "simulate", "-b", FROM, "--operator", "speed-focused", *args)
    assert_one_line(code, err, expected)


EXPERIMENT = f"""kind: experiment
schema_version: 1
name: small
scenario: {ROOT}/scenarios/patrol.yaml
operators: [speed-focused]
case_base: {ROOT}/casebases/patrol-random.yaml
feedback_bases: {{expert: {ROOT}/casebases/expert-feedback.yaml}}
selectors: [highest-count]
trials: 2
repetitions: 1
"""


@pytest.mark.parametrize(
    ("extra", "expected"),
    [
        ("weights: per-reason\nreason_weights: {contact: -2}\n", "reason_weights.contact"),
        ("weights: per-reason\nreason_weights: {coffee: 2}\n", "unknown reason 'coffee'"),
        ("reason_weights: {contact: 2}\n", "(reason_weights): goes with the per-reason weighting"),
        ("trustworthy: .inf\n", "trustworthy"),
        ("untrustworthy: 3\n", "τ_U < 0 < τ_T"),
        ("max_runs: 100000000\n", "max_runs"),
    ],
)
def test_bad_numbers_in_experiment_files(kernels, capsys, tmp_path, extra, expected):
    path = tmp_path / "x.yaml"
    path.write_text(EXPERIMENT + extra)
    code, _, err = run(capsys, "evaluate", path, "--out", tmp_path / "out")
    assert_one_line(code, err, expected)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["--trials", "10000000"], "--trials: must be in 1 … 1,000,000"),
        (["--repetitions", "0"], "--repetitions"),
        (["--workers", "0"], "--workers"),
        (["--scheduler", "not an address"], "--scheduler"),
        (["--scheduler", "tcp://host"], "--scheduler"),
        (["--scheduler", "tcp://127.0.0.1:99999"], "--scheduler: 'tcp://127.0.0.1:99999' is not"),
    ],
)
def test_bad_evaluate_options(capsys, tmp_path, args, expected):
    path = tmp_path / "x.yaml"
    path.write_text(EXPERIMENT)
    code, _, err = run(capsys, "evaluate", path, "--out", tmp_path / "out", *args)
    assert_one_line(code, err, expected)
    assert not (tmp_path / "out").exists()


def copies(tmp_path: Path, *paths: Path) -> list[Path]:
    out = []
    for p in paths:
        target = tmp_path / p.name
        target.write_bytes(p.read_bytes())
        out.append(target)
    return out


def test_an_output_equal_to_an_input_is_refused_before_any_work(capsys, tmp_path):
    cases, evaluated, pairs, expert = copies(tmp_path, CASES, EVALUATED, PAIRS, EXPERT)
    before = checksums(tmp_path)
    for args in (
        ["adapt", "-c", cases, "-e", evaluated, "-o", cases],
        ["adapt", "-c", cases, "-e", evaluated, "-o", evaluated],
        ["explain", "-f", expert, "--pairs", pairs, "-o", pairs],
        ["explain", "-f", expert, "--pairs", pairs, "-o", expert],
        [
            "adapt",
            "--learn",
            "--operator",
            "speed-focused",
            "--cases",
            "1",
            "--out",
            tmp_path / "x.yaml",
            "--log",
            tmp_path / "x.yaml",
        ],
        ["learn-feedback", tmp_path / "log.jsonl", "--merge", expert, "--out", expert],
    ):
        if args[0] == "learn-feedback":
            (tmp_path / "log.jsonl").write_text(json.dumps(SESSION_LINE) + "\n")
            before = checksums(tmp_path)
        code, _, err = run(capsys, *args)
        assert_one_line(code, err)
        assert "would replace the input" in err or "is the same file as" in err, err
        assert checksums(tmp_path) == before
    assert not (tmp_path / "x.yaml").exists()


def test_an_output_in_a_folder_that_takes_no_files_is_refused_first(capsys, tmp_path):
    # /proc takes no new files, not even from root (chmod would not stop root).
    for out in ("/proc/trust-explained.json", "/proc/trust-evaluation"):
        args = (
            explain(NOISY) + ["-o", out]
            if out.endswith(".json")
            else ["evaluate", ROOT / "scenarios" / "quick.yaml", "--out", out]
        )
        started = time.process_time()
        code, _, err = run(capsys, *args)
        assert time.process_time() - started < 5
        assert_one_line(code, err, "cannot be written")


def test_replacing_a_file_keeps_its_mode_and_clears_our_leftovers(capsys, tmp_path):
    from trustcli.files.write import write_atomic

    out = tmp_path / "explained.json"
    out.write_text("old")
    out.chmod(0o600)
    leftover = tmp_path / ".explained.json.abc123.tmp"
    leftover.write_text("half a write")
    old = time.time() - 3600
    os.utime(leftover, (old, old))
    unrelated = tmp_path / ".other.json.abc.tmp"
    unrelated.write_text("not ours to touch")
    os.utime(unrelated, (old, old))
    write_atomic(out, "new")
    assert out.read_text() == "new"
    assert (out.stat().st_mode & 0o777) == 0o600
    assert not leftover.exists() and unrelated.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == [".other.json.abc.tmp", "explained.json"]


def test_learning_with_thresholds_out_of_reach_is_refused_and_a_capped_session_said(
    kernels, capsys, tmp_path
):
    out, log = tmp_path / "cb.yaml", tmp_path / "log.jsonl"
    common = ["adapt", "--learn", "--operator", "speed-focused", "--cases", "1"]
    files = ["--max-behaviors", "2", "--out", out, "--log", log, "--json"]
    code, _, err = run(capsys, *common, "--tau-t", "1e9", "--tau-u", "-1e9", "--max-commands",
                       "3", *files)  # fmt: skip
    assert code == 2 and "τ_T = 1e+09 cannot be reached within 3 commands" in err
    assert not out.exists() and not log.exists()
    # Reachable, but only by three alike in a row: many sessions stop at the cap, and say so.
    code, _, err = run(capsys, *common, "--tau-t", "3", "--tau-u", "-3", "--max-commands", "3",
                       *files)  # fmt: skip
    assert code == 0, err
    assert "gave up after --max-commands 3" in err
    ends = [json.loads(line) for line in log.read_text().splitlines()]
    ends = [e for e in ends if e["event"] == "session-end"]
    capped = [e for e in ends if "capped_at_commands" in e]
    assert capped and all(e["capped_at_commands"] == 3 and not e["case"] for e in capped)


@pytest.mark.parametrize(
    ("option", "value", "says"),
    [
        ("--max-behaviors", "1", "--max-behaviors: must be at least 2 to learn cases, not 1"),
        ("--max-behaviors", "0", "--max-behaviors: must be at least 2 to learn cases, not 0"),
        ("--step", "0", "--step: must be a whole number ≥ 1, not 0"),
        ("--feedback-rate", "1.5", "--feedback-rate: must be a probability in [0, 1], not 1.5"),
        ("--feedback-rate", "nan", "--feedback-rate: must be a probability in [0, 1], not nan"),
        ("--cases", "0", "--cases: must be in 1 … 10,000, not 0"),
        ("--max-commands", "0", "--max-commands: must be in 1 … 100,000, not 0"),
    ],
)
def test_a_learning_setting_out_of_its_range_names_its_option(
    capsys, monkeypatch, tmp_path, option, value, says
):
    """The library's own checks (`SessionSettings`, `check_learning`: --max-behaviors,
    --step, --feedback-rate) and the command's bounds (--cases, --max-commands), each named
    by the option, all made before the scenario is loaded."""
    import trustcli.sim.world

    def loaded(*args):
        raise AssertionError("the scenario was loaded before the settings were checked")

    monkeypatch.setattr(trustcli.sim.world, "load_patrol", loaded)
    out, log = tmp_path / "cb.yaml", tmp_path / "log.jsonl"
    code, _, err = run(capsys, "adapt", "--learn", "--operator", "speed-focused", option, value,
                       "--out", out, "--log", log)  # fmt: skip
    assert_one_line(code, err, says)
    assert list(tmp_path.iterdir()) == []
