"""The command line in a researcher's terminal: tables whole at 80 columns, NO_COLOR, a closed
pipe, `--version`, help, and parts of the user's own named `module:callable`."""

from __future__ import annotations

import json
import os
import pty
import re
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from tests.conftest import EXPERT, ROOT, once, run_cli, run_served, run_trust, trust_executable

FROM = "speed=8.0,padding=0.3,scan_time=1.0,scan_distance=1.0"
TO = "speed=4.0,padding=0.3,scan_time=3.0,scan_distance=0.5"

EXPERIMENT = f"""kind: experiment
schema_version: 1
name: narrow
scenario: {ROOT}/scenarios/patrol.yaml
operators: [speed-focused, detection-focused]
case_base: {ROOT}/casebases/patrol-random.yaml
feedback_bases:
  expert: {ROOT}/casebases/expert-feedback.yaml
  learned: {ROOT}/casebases/learned-feedback.yaml
selectors: [highest-count, highest-group-count, mean-group-count, random]
trials: 8
repetitions: 3
seed: 9
"""


def narrow(*args, cwd=None, columns=80):
    """`trust ARGS` in a terminal `columns` wide: by the served process for `evaluate` (its
    pool is forked, see `run_cli`), else in this process."""
    run = run_served if args[0] == "evaluate" and "--help" not in args else run_cli
    return run(*args, cwd=cwd, env={"COLUMNS": str(columns)})


@pytest.fixture(scope="session")
def evaluated(kernels, tmp_path_factory):
    """The narrow experiment's printed tables and results.json (run once per test run)."""

    def make(folder):
        (folder / "narrow.yaml").write_text(EXPERIMENT)
        path, out = folder / "narrow.yaml", folder / "out"
        done = narrow("evaluate", path, "--out", out, "-w", "1", "--format", "none")
        assert done.code == 0, done.stderr
        (folder / "stdout.txt").write_text(done.stdout)

    folder = once(tmp_path_factory, "narrow", make)
    return (folder / "stdout.txt").read_text(), json.loads(
        (folder / "out" / "results.json").read_text()
    )


def test_the_evaluation_table_is_whole_at_80_columns(evaluated):
    out, results = evaluated
    tables = [line for line in out.splitlines() if line[:1] in "┏┃┡│└"]
    assert tables and max(len(line) for line in tables) <= 80
    assert "…" not in out
    for v in results["variants"]:
        for metric, unit in (("most_common", "%"), ("matched_one", "%"), ("mean_rank", "")):
            entry = v[metric]
            below, above = entry["mean"] - entry["ci_low"], entry["ci_high"] - entry["mean"]
            shown = (
                f"{entry['mean']:.1f}{unit} ±{above:.1f}"
                if abs(below - above) < 0.05
                else f"{entry['mean']:.1f}{unit} +{above:.1f}/−{below:.1f}"
            )
            assert shown in out, (v["name"], metric)
    # no reference column: this experiment declares no reference figures
    assert "reference" not in out


def test_intervals_stay_in_each_metrics_range(evaluated):
    _, results = evaluated
    for v in results["variants"]:
        for metric, (low, high) in (
            ("most_common", (0, 100)),
            ("matched_one", (0, 100)),
            ("mean_rank", (1, 6)),
        ):
            entry = v[metric]
            assert low <= entry["ci_low"] <= entry["mean"] <= entry["ci_high"] <= high


def test_fewer_than_three_repetitions_and_the_paper_reference(kernels, tmp_path):
    """Two repetitions: the intervals are said to mean nothing and none is shown; the
    reference figures the experiment declares are (one run for both)."""
    path = tmp_path / "two.yaml"
    path.write_text(
        EXPERIMENT.replace("repetitions: 3", "repetitions: 2")
        + "reference:\n  expert: {most_common: 75, matched_one: 91, source: the paper}\n"
    )
    done = narrow("evaluate", path, "--out", tmp_path / "out", "-w", "1", "--format", "none")
    assert done.code == 0, done.stderr
    assert "intervals are not meaningful with fewer than 3" in done.stdout
    assert "±" not in done.stdout
    assert "75 / 91" in done.stdout and "expert: the paper" in done.stdout


def test_the_adapt_table_is_whole_at_80_columns():
    args = ["adapt", "-c", "casebases/patrol-random.yaml", "-e", "examples/evaluated.yaml"]
    table = narrow(*args)
    record = json.loads(narrow(*args, "--json").stdout)
    assert table.code == 0, table.stderr
    assert "…" not in table.stdout
    rows = [line for line in table.stdout.splitlines() if line.startswith("│")]
    for ranked in record["retrieval"]["ranked"]:
        assert any(f"│ {ranked['similarity']:.3f} │" in row for row in rows), ranked
    assert all(len(row) <= 80 for row in rows)


def test_errors_are_red_on_a_terminal_unless_no_color(tmp_path):
    def stderr_on_a_terminal(env) -> str:
        leader, follower = pty.openpty()
        subprocess.run(
            [*trust_executable(), "explain", "-f", "missing.yaml", "--from", FROM, "--to", TO],
            stderr=follower,
            stdout=subprocess.DEVNULL,
            env=env,
            timeout=300,
            cwd=tmp_path,
        )
        os.close(follower)
        text = os.read(leader, 4096).decode()
        os.close(leader)
        return text

    coloured = stderr_on_a_terminal({k: v for k, v in os.environ.items() if k != "NO_COLOR"})
    plain = stderr_on_a_terminal({**os.environ, "NO_COLOR": "1"})
    assert "\x1b[31m" in coloured
    assert "\x1b[" not in plain and "error: missing.yaml: no such file" in plain


def test_a_closed_pipe_exits_0_quietly(kernels):
    command = (
        f"{' '.join(map(str, trust_executable()))} simulate -b {FROM} --operator speed-focused"
        " -n 300 --json | head -n 1 > /dev/null; echo ${PIPESTATUS[0]}"
    )
    done = subprocess.run(
        ["bash", "-c", command], capture_output=True, text=True, cwd=ROOT, timeout=300
    )
    assert done.stdout.strip() == "0", done.stderr
    assert done.stderr == ""


def test_ctrl_c_during_the_commands_imports_is_one_line():
    # Ctrl-C in the first second, while the commands are imported (before `main` could catch
    # anything), was a traceback of the import. Made to land there every time: the import of
    # trustcli.cli.app raises KeyboardInterrupt, as Ctrl-C during it would.
    code = (
        "import sys\n"
        "class Interrupts:\n"
        "    @staticmethod\n"
        "    def find_spec(name, path=None, target=None):\n"
        "        if name == 'trustcli.cli.app':\n"
        "            raise KeyboardInterrupt\n"
        "sys.meta_path.insert(0, Interrupts)\n"
        "from trustcli.cli import main\n"
        "main(['--version'])\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert (done.returncode, done.stderr, done.stdout) == (130, "error: interrupted\n", "")


def test_version_help_and_python_dash_m():
    from trustcli import __version__

    assert run_trust("--version").stdout.strip() == f"trust {__version__}"
    module = subprocess.run(
        [sys.executable, "-m", "trustcli", "--version"], capture_output=True, text=True
    )
    assert module.stdout.strip() == f"trust {__version__}"
    bare = run_cli()
    assert bare.code == 0 and "Usage: trust" in bare.stdout and "error" not in bare.stderr
    helped = narrow("evaluate", "--help", columns=120)
    assert "trustcli[distributed]" in helped.stdout  # brackets survive rich's markup


def test_options_that_do_not_apply_are_errors():
    done = run_cli(
        "adapt",
        "-c",
        "casebases/patrol-random.yaml",
        "-e",
        "examples/evaluated.yaml",
        "--cases",
        "3",
    )
    assert done.code == 2 and "--cases only applies with --learn" in done.stderr
    done = run_cli("schema", "--out", "x.json")
    assert done.code == 2 and "name the KIND" in done.stderr


def test_simulate_json_with_trust_carries_trust_b(kernels):
    done = run_cli(
        "simulate", "-b", FROM, "--operator", "speed-focused", "-n", "4", "--json", "--trust"
    )
    records = [json.loads(line) for line in done.stdout.splitlines()]
    # uniform weights: Trust_B after run k is the sum of the influences so far
    running = 0.0
    for r in records:
        running += 1.0 if r["outcome"] == "completed" else -1.0
        assert r["trust"] == running
        assert r["verdict"] in ("trustworthy", "untrustworthy", "undecided")
    from trustcli.files.schemas import RunRecord

    for line in done.stdout.splitlines():
        RunRecord.model_validate_json(line)


PLUGIN = textwrap.dedent(
    '''
    from trustcli.core.explanation import Selection


    def least_counted(candidates, vocabulary, rng):
        """The candidate with the lowest count: a selector of the user's own."""
        if not candidates:
            return None
        fr = min(candidates, key=lambda fr: fr.count)
        return Selection(fr.category, fr.feedback, fr)
    '''
)


def test_a_selector_of_ones_own_by_module_and_name(tmp_path):
    """A subprocess: the user's module is imported from their folder, which is put on the
    process's sys.path (here it would stay on the test worker's)."""
    (tmp_path / "myselectors.py").write_text(PLUGIN)
    noisy = ROOT / "examples" / "noisy-feedback.yaml"
    done = run_trust(
        "explain",
        "-f",
        noisy,
        "--from",
        FROM,
        "--to",
        TO,
        "-m",
        "myselectors:least_counted",
        "--json",
        cwd=tmp_path,
    )
    assert done.code == 0, done.stderr
    record = json.loads(done.stdout)
    assert record["selector"] == "myselectors:least_counted"
    assert record["chosen"]["count"] == min(c["count"] for c in record["candidates"])
    missing = run_trust(
        "explain", "-f", EXPERT, "--from", FROM, "--to", TO, "-m", "nosuchmodule:pick", cwd=tmp_path
    )
    assert missing.code == 2
    assert re.search(r"--method: cannot import the selector 'nosuchmodule:pick'", missing.stderr)
    wrong = run_trust(
        "explain",
        "-f",
        EXPERT,
        "--from",
        FROM,
        "--to",
        TO,
        "-m",
        "myselectors:nothing",
        cwd=tmp_path,
    )
    assert wrong.code == 2 and "has no 'nothing'" in wrong.stderr


def lend_the_kernels(installed: Path) -> None:
    """Copy the clone's compiled kernels into the cache of the installed copy at `installed`
    (its site-packages), so that it loads them rather than compiling them again (a minute
    of one core; the compile itself is the clone's tests' to check). numba keeps a module's
    kernels in a folder named for the module's folder and checks each against a digest of its
    source, which is the same in the wheel. Should numba name its folders otherwise, the
    installed copy compiles its own: slower, not wrong."""
    from numba.core.caching import _CacheLocator

    from trustcli.sim import compiled

    ours, sim = compiled.CACHE, installed / "trustcli" / "sim"
    theirs = sim / "__pycache__" / ours.name  # the name is a digest of the sources
    subfolder = _CacheLocator.get_suitable_cache_subpath
    for entry in ours.iterdir():
        if entry.is_dir():
            if entry.name == subfolder(str(compiled.__file__)):
                shutil.copytree(entry, theirs / subfolder(str(sim / "compiled.py")))
        else:  # compile_kernels's stamps
            theirs.mkdir(parents=True, exist_ok=True)
            shutil.copy2(entry, theirs / entry.name)


@pytest.mark.slow
def test_a_regular_install_works_from_any_folder(kernels, tmp_path):
    """A wheel of this tree, installed without the clone, runs from elsewhere.

    The wheel goes into a fresh venv with no packages; its dependencies come from this
    environment's site-packages through a path file (which carries none of its .pth hooks,
    so the editable install of the clone is not visible).
    """
    wheels = tmp_path / "wheels"
    built = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(wheels), str(ROOT)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert built.returncode == 0, built.stderr
    (wheel,) = wheels.glob("trustcli-*.whl")
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    site = next(venv.glob("lib/python*/site-packages"))
    ours = next(p for p in map(Path, sys.path) if p.name == "site-packages" and p.is_dir())
    (site / "dependencies.pth").write_text(f"{ours}\n")
    python = venv / "bin" / "python"
    installed = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "--python",
            str(python),
            "install",
            "--no-deps",
            "-q",
            str(wheel),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert installed.returncode == 0, installed.stderr
    lend_the_kernels(site)
    script = [str(venv / "bin" / "trust")]
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()

    def trust(*args):
        done = subprocess.run(
            [*script, *map(str, args)],
            capture_output=True,
            text=True,
            cwd=elsewhere,
            timeout=300,
            env={**os.environ, "COLUMNS": "100"},
        )
        assert done.returncode == 0, (args, done.stderr)
        return done

    where = subprocess.run(
        [str(python), "-c", "import trustcli; print(trustcli.__file__)"],
        capture_output=True,
        text=True,
        cwd=elsewhere,
    )
    assert str(site) in where.stdout and str(ROOT) not in where.stdout
    assert (
        "I adapted my behavior"
        in trust(
            "explain", "-f", "casebases/expert-feedback.yaml", "--from", FROM, "--to", TO
        ).stdout
    )
    trust("simulate", "-b", FROM, "--operator", "speed-focused", "-n", "2")
    trust("init", "copy")
    assert (elsewhere / "copy" / "scenarios" / "paper.yaml").exists()
    shipped = [
        p.relative_to(ROOT)
        for part in ("scenarios", "casebases", "examples")
        for pattern in ("*.yaml", "*.jsonl", "*.py", "*.csv")  # the tutorial's scripts too
        for p in (ROOT / part).glob(pattern)
    ]
    assert sorted(p.relative_to(elsewhere / "copy") for p in (elsewhere / "copy").rglob("*.*")) == (
        sorted(shipped)
    )
    # The evaluation of an experiment over the copied files: the paper's protocol reduced
    # (tests/data/portable.yaml, fewer trials), as the shipped paper.yaml's 4,000-trial
    # comparators' campaign would take this test half a minute of CPU.
    small = (ROOT / "tests" / "data" / "portable.yaml").read_text().replace("../../", "../")
    small = re.sub(r"(?m)^trials: .*$", "trials: 4", small)
    small = re.sub(r"(?m)^repetitions: .*$", "repetitions: 1", small)
    (elsewhere / "copy" / "scenarios" / "small.yaml").write_text(small)
    trust("evaluate", "copy/scenarios/small.yaml", "-w", "1", "--out", "ev")
    results = json.loads((elsewhere / "ev" / "results.json").read_text())
    assert (results["trials_per_repetition"], len(results["repetitions"])) == (4, 1)


# -- issue 21's "Terminal": what a researcher's terminal shows

COMMANDS = [
    [],
    *([c] for c in ("explain", "simulate", "adapt", "learn-feedback", "evaluate", "schema")),
    ["init"],
    *(["study", c] for c in ("", "serve", "pilot", "export", "score", "replay")),
]


@pytest.mark.parametrize("command", COMMANDS, ids=lambda c: " ".join(c).strip() or "trust")
def test_help_names_what_options_take_as_people_do(command):
    """No Python types as metavars (`<bool>`, `<list[Path]>`, `<int>`), no braces around an
    argument (`{DIR}`), and nothing the help points to that a regular install lacks."""
    done = narrow(*[c for c in command if c], "--help", columns=100)
    assert done.code == 0, done.stderr
    text = done.stdout
    assert not re.search(r"<[a-z][a-z|\[\]A-Z]*>", text), text
    assert "{" not in text and "}" not in text, text
    assert "docs/" not in text and "tools/" not in text, text
    for line in text.splitlines():
        if re.match(r"^│\s+--help", line):
            assert re.match(r"^│\s+--help\s+-h\s+Show this message", line), line


def test_flags_take_nothing_and_values_are_named():
    text = narrow("simulate", "--help", columns=120).stdout
    assert re.search(r"--json\s+Print the runs", text)
    assert re.search(r"--runs\s+-n\s+INTEGER", text)
    assert re.search(r"--tau-t\s+NUMBER", text)
    assert re.search(r"--out\s+-o\s+PATH", text)
    usage = narrow("init", "--help").stdout
    assert "Usage: trust init [OPTIONS] DIR" in usage
    assert "Usage: trust learn-feedback [OPTIONS] LOG…" in narrow("learn-feedback", "-h").stdout


def test_sentences_wrap_between_words_at_80_columns():
    """Piped (80 columns), every line fits and no word is cut: each line's words are words
    of the sentence as a whole (joined without the breaks, the text is what was meant)."""
    args = ["adapt", "-c", "casebases/patrol-random.yaml", "-e", "examples/evaluated.yaml",
            "-f", "casebases/expert-feedback.yaml"]  # fmt: skip
    done = narrow(*args)
    assert done.code == 0, done.stderr
    lines = done.stdout.splitlines()
    assert all(len(line) <= 80 for line in lines), max(lines, key=len)
    record = json.loads(narrow(*args, "--json").stdout)
    sentence = record["explanation"]["sentence"]
    start = next(i for i, line in enumerate(lines) if line.startswith("I adapted"))
    assert " ".join(lines[start : start + 2]) == sentence
    for line in [*lines[:2], *lines[start : start + 2]]:  # sentences end where their words do
        assert line == line.rstrip()
    schema = narrow("schema").stdout.splitlines()
    assert all(len(line) <= 80 and line == line.rstrip() for line in schema)
    assert any(line.startswith("study ") for line in schema)


@pytest.mark.parametrize(
    ("args", "says"),
    [
        (
            ["evaluate", "--format", "jpg"],
            "--format: must be one of png, svg, pdf, none, not 'jpg'",
        ),
        (["simulate", "--runs", "x"], "--runs: must be a whole number, not 'x'"),
        (["simulate", "--tau-t", "high"], "--tau-t: must be a number, not 'high'"),
        (["explain", "--fro", FROM], "no such option --fro (did you mean --from?)"),
        (["evalute"], "no such command 'evalute' (did you mean evaluate?)"),
        (["init"], "trust init: missing argument DIR"),
        (["explain", "--from", FROM, "--to", TO], "missing option --feedback-base"),
        (["schema", "feedbak-base"], "did you mean feedback-base?"),
        (
            ["explain", "-f", EXPERT, "--from", "nothere.yaml", "--to", TO],
            "--from nothere.yaml: no such file",
        ),
        (
            ["simulate", "-b", FROM, "--operator", "speed-focused", "-o", "runs.json"],
            "the runs are written as JSON Lines",
        ),
        (
            ["explain", "-f", EXPERT, "--pairs", "examples/adaptations.yaml", "-o", "e.json"],
            "name the file .jsonl or .ndjson",
        ),
    ],
)
def test_every_message_is_one_lower_case_error_line(args, says):
    done = run_cli(*args)
    assert done.code == 2, done.stderr
    assert done.stderr.count("\n") == 1 and done.stderr.startswith("error: "), done.stderr
    assert "Error" not in done.stderr and "Value error" not in done.stderr
    assert says in done.stderr, done.stderr


def test_a_group_without_its_command_shows_its_help():
    done = run_cli("study")
    assert done.code == 0 and "Usage: trust study" in done.stdout and done.stderr == ""


def test_install_hints_name_what_pip_can_install():
    from trustcli.errors import missing_extra

    hint = str(missing_extra("study", "uvicorn"))
    assert "trustcli[study]" not in hint  # trustcli is not on PyPI
    assert "'starlette>=1.0'" in hint and "'uvicorn>=0.30'" in hint
    assert "pip install -e '.[study]'" in hint
    assert "'dask[distributed]" in str(missing_extra("distributed", "distributed"))


SESSION = {"kind": "session-event", "schema_version": 1, "session": 0}
AT = {"speed": 10.0, "padding": 0.8, "scan_time": 2.5, "scan_distance": 0.5}


def _log(tmp_path, *, final, ended=True, given=True):
    events = [
        {**SESSION, "event": "session-start", "operator": "human"},
        {
            **SESSION,
            "event": "run",
            "feedback_given": given,
            "record": {
                "behavior": AT,
                "interruption": {"feedback": {"category": "speed", "phrase": "go faster"}},
            },
        },
    ]
    if ended:
        events.append({**SESSION, "event": "session-end", "final": final})
    path = tmp_path / "log.jsonl"
    path.write_text("".join(json.dumps(e) + "\n" for e in events))
    return path


@pytest.mark.parametrize(
    ("kind", "says"),
    [
        ("untrustworthy", "none of the 1 session in these logs ended trustworthy"),
        ("unended", "(1 never ended)"),
        ("not given", "no feedback was given to the agent"),
    ],
)
def test_learning_nothing_says_why_and_writes_nothing(tmp_path, kind, says):
    log = _log(tmp_path, final=None, ended=kind != "unended", given=kind != "not given")
    out = tmp_path / "fb.yaml"
    done = run_cli("learn-feedback", log, "-o", out)
    assert done.code == 2 and done.stderr.count("\n") == 1, done.stderr
    assert says in done.stderr and "nothing to learn from" in done.stderr
    assert not out.exists()


def test_learn_feedback_summarises_and_all_lists_every_relationship(tmp_path):
    log = ROOT / "casebases" / "patrol-random-feedback.jsonl"
    short = run_cli("learn-feedback", log, "-o", tmp_path / "a.yaml")
    every = run_cli("learn-feedback", log, "-o", tmp_path / "b.yaml", "--all")
    assert short.code == every.code == 0, short.stderr + every.stderr
    learned = json.loads(run_cli("learn-feedback", log, "-o", tmp_path / "c.yaml", "--json").stdout)
    n = len(learned["relationships"])
    rows = lambda text: [line for line in text.splitlines() if re.search(r"│ [<=>]{4} │", line)]
    assert len(rows(short.stdout)) == 10 and len(rows(every.stdout)) == n
    assert f"{n - 10} more in {tmp_path / 'a.yaml'}; --all lists them here." in " ".join(
        short.stdout.split()
    )
    assert "By feedback type" in short.stdout


def test_what_init_copies_is_what_the_package_installs():
    """`copy_shipped`'s patterns per folder are pyproject.toml's package-data for it: a file
    kind installed but not copied (the examples' scripts, before) or copied but not installed
    would make `trust init` differ between a clone and a regular install."""
    import tomllib

    from trustcli.files.shipped_files import SHIPPED

    data = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    installed = {
        name.removeprefix("trustcli.shipped."): tuple(patterns)
        for name, patterns in data["package-data"].items()
        if name.startswith("trustcli.shipped.")
    }
    assert installed == SHIPPED
