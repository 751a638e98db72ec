"""Reading costs what the file writes out, never more (issue 22): an alias bomb is refused
within a few hundred kilobytes and a few hundred parser events, a file over the memory budget
in one line naming the file and the budget, and nothing but a regular file is read, however
the name changes while it is opened.

Memory is measured in a fresh interpreter (its peak, by tracemalloc and by the kernel's
ru_maxrss); time is measured by counting the work done (the parser's events, the objects
built), not by the clock, which a loaded machine stretches.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from tests.conftest import ROOT
from tests.test_bad_input import assert_one_line, run
from trustcli.errors import InputError
from trustcli.files import read

FROM = "speed=1.0,padding=0.5,scan_time=2.0,scan_distance=0.5"
TO = "speed=2.0,padding=0.5,scan_time=2.0,scan_distance=0.5"
PATROL = ROOT / "scenarios" / "patrol.yaml"

#: Runs `trust ARGS[1:]` in this fresh interpreter and prints, as JSON: the exit code, stderr,
#: the peak of Python's allocations during the command (tracemalloc) and of the process's
#: resident memory (ru_maxrss) above what it was before, and, while the file ARGS[0] is
#: parsed, the parser events read and the YAML objects built.
PROBE = textwrap.dedent(
    """
    import contextlib, io, json, resource, sys, tracemalloc
    import trustcli.files.read as read
    from trustcli.cli.app import main  # the commands imported before the peak is measured
    import trustcli.report  # and what they print with (its compile is no part of a parse)

    counts = {"events": 0, "built": 0}
    probed, counting = sys.argv.pop(1), []

    class Counted(read._YamlBase):
        def get_event(self):
            counts["events"] += any(counting)
            return super().get_event()

    class Built(read._Loader):
        def construct_object(self, node, deep=False):
            counts["built"] += any(counting)
            return super().construct_object(node, deep)

    def parse(path, text, parse=read.parse):
        counting.append(str(path) == probed)
        try:
            return parse(path, text)
        finally:
            counting.pop()

    read._YamlBase, read._Loader, read.parse = Counted, Built, parse
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    tracemalloc.start()
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        try:
            main(sys.argv[1:])
        except SystemExit as done:
            code = done.code
    peak = tracemalloc.get_traced_memory()[1]
    after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(json.dumps({"code": code, "err": err.getvalue(), "peak": peak,
                      "rss": (after - before) * 1024, **counts}))
    """
)


def probe(probed: Path, *args, env: dict | None = None) -> dict:
    """What `trust ARGS` costs, counting the parser's work on `probed` (see PROBE)."""
    done = subprocess.run(
        [sys.executable, "-c", PROBE, str(probed), *map(str, args)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env={**os.environ, **(env or {})},
        timeout=300,  # a bound for a hung process, not a measure
    )
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def billion_laughs(levels: int = 12) -> str:
    """The classic: ten of the level below, `levels` deep (10^12 items from 14 lines)."""
    lines = ["kind: feedback-base", "a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]" for i in range(1, levels)]
    return "\n".join(lines) + "\n"


MB = 1024 * 1024


@pytest.mark.parametrize("levels", [8, 12, 40])
def test_a_billion_laughs_is_refused_in_kilobytes_and_a_few_hundred_events(tmp_path, levels):
    """Refused before anything is built: the events read are those of the text (14 lines,
    a few hundred events, so far inside 2 s on any machine), nothing is constructed, and the
    peak stays far under 300 MB, at 10^8 items as at 10^40."""
    path = tmp_path / "bomb.yaml"
    path.write_text(billion_laughs(levels))
    seen = probe(path, "explain", "-f", path, "--from", FROM, "--to", TO)
    assert seen["code"] == 2
    (line,) = seen["err"].splitlines()
    assert line.startswith(f"error: {path}: line {levels + 1}, column ")
    assert "an alias bomb?" in line
    assert seen["built"] == 0
    assert seen["events"] <= 20 * levels  # every event of the text, once
    assert seen["peak"] < 5 * MB and seen["rss"] < 300 * MB


def test_a_case_base_of_nested_aliases_under_the_old_cap_is_refused_too(tmp_path):
    """Issue 22's 10.8 KB case base expanded to 19.5 M items, under the old 20 M cap, and
    `adapt` took 61 s and 1.5 GB to accept it. Now its cost is what it writes out."""
    case = "{past: [{behavior: &b {speed: 1.0, padding: 0.5, scan_time: 2.0, scan_distance: 0.5}, time_s: 1, commands: 1}], final: *b}"  # noqa: E501
    levels = ["c0: &c0 [" + ", ".join([case] * 1) + "]"]
    levels += [f"c{i}: &c{i} [{', '.join([f'*c{i - 1}'] * 8)}]" for i in range(1, 8)]
    text = (
        "kind: adaptation-case-base\nschema_version: 1\n"
        "components: [speed, padding, scan_time, scan_distance]\n"
        + "\n".join(levels)
        + "\ncases: *c7\n"
    )
    path = tmp_path / "cases.yaml"
    path.write_text(text)
    seen = probe(path, "adapt", "-c", path, "-e", ROOT / "examples" / "evaluated.yaml")
    assert seen["code"] == 2 and "an alias bomb?" in seen["err"], seen["err"]
    assert seen["built"] == 0 and seen["events"] < 200
    assert seen["rss"] < 300 * MB


def test_many_aliases_of_one_relationship_are_refused_at_the_largest(tmp_path):
    """Issue 22's 10.5 MB feedback base of 2.1 M aliases (refused after 40 s at 1.35 GB), a
    tenth the size: each alias expands to a whole relationship, so the aliases add four times
    what is written out; refused after one walk over the events."""
    rows = 50_000
    text = (
        "kind: feedback-base\nschema_version: 1\n"
        "components: [speed, padding, scan_time, scan_distance]\n"
        "relationships:\n  - &r {category: speed, feedback: go faster, relationship: '<===',"
        " count: 1}\n" + "  - *r\n" * rows
    )
    path = tmp_path / "fb.yaml"
    path.write_text(text)
    seen = probe(path, "explain", "-f", path, "--from", FROM, "--to", TO)
    assert seen["code"] == 2 and "an alias bomb?" in seen["err"], seen["err"]
    assert f"{path}: line 6, column 5" in seen["err"]  # the first alias of the largest size
    assert seen["built"] == 0 and seen["events"] < rows + 100
    assert seen["rss"] < 300 * MB


def test_anchors_used_as_people_use_them_are_read(tmp_path):
    """A few aliases (a shared list of components, a behavior written once) are fine."""
    path = tmp_path / "pairs.yaml"
    path.write_text(
        "kind: behavior-pairs\nschema_version: 1\npairs:\n"
        f"  - {{from: &a '{FROM}', to: &b '{TO}'}}\n  - {{from: *b, to: *a}}\n"
    )
    from trustcli.files.load import load_pairs, load_scenario

    pairs = load_pairs(path, load_scenario(PATROL))
    assert len(pairs) == 2 and pairs[0] == pairs[1][::-1]


def test_the_cost_model_errs_high(tmp_path):
    """The budget's per-item costs bound what loading a feedback base really takes, in JSON and
    in YAML (measured in a fresh interpreter: the peak of Python's allocations), for 5,000
    relationships over 10 components (the cost is per item: the measured share of the
    estimate is the same to 0.2 % at 20,000, 0.91 in JSON and 0.77 in YAML)."""
    import itertools

    from trustcli.files.write import write_document

    names = [f"m{i}" for i in range(10)]
    scenario = tmp_path / "s.yaml"
    write_document(
        scenario,
        {
            "kind": "scenario",
            "schema_version": 1,
            "name": "ten",
            "components": [{"name": n, "values": [0.0, 1.0, 2.0]} for n in names],
            "feedback": [{"name": "speed", "phrase": "go faster", "synonyms": ["speed up"]}],
        },
    )
    relationships = itertools.islice(
        ("".join(r) for r in itertools.product("<=>", repeat=10) if set(r) != {"="}), 5_000
    )
    document = {
        "kind": "feedback-base",
        "schema_version": 1,
        "components": names,
        "relationships": [
            {"feedback": "speed up", "category": "speed", "relationship": r, "count": 7}
            for r in relationships
        ],
    }
    for suffix in (".json", ".yaml"):
        path = tmp_path / f"fb{suffix}"
        write_document(path, document)
        text = path.read_text()
        estimate = (
            read._json_cost(text)
            if suffix == ".json"
            else 2 * len(text) + sum(1 for _ in _items(text)) * read.YAML_NODE_BYTES
        )
        script = (
            "import tracemalloc\n"
            "from trustcli.files.load import load_feedback_base, load_scenario\n"
            f"scenario = load_scenario({str(scenario)!r})\n"
            "tracemalloc.start()\n"
            f"base = load_feedback_base({str(path)!r}, scenario)\n"
            "print(tracemalloc.get_traced_memory()[1])\n"
        )
        done = subprocess.run(
            [sys.executable, "-c", script], capture_output=True, text=True, timeout=300
        )
        assert done.returncode == 0, done.stderr
        used = int(done.stdout)
        assert estimate / 3 < used < estimate, (suffix, used, estimate)


def _items(text: str):
    import yaml

    nodes = (yaml.ScalarEvent, yaml.AliasEvent, yaml.SequenceStartEvent, yaml.MappingStartEvent)
    return (e for e in yaml.parse(text, Loader=read._YamlBase) if isinstance(e, nodes))


@pytest.mark.parametrize("suffix", [".yaml", ".json"])
def test_a_file_over_the_memory_budget_is_one_line_naming_it_and_the_budget(
    capsys, monkeypatch, tmp_path, suffix
):
    """YAML is refused at the item that passes the budget, JSON before it is parsed."""
    import yaml

    from trustcli.files.write import write_document

    path = tmp_path / f"fb{suffix}"
    base = ROOT / "casebases" / "learned-feedback-400.yaml"  # 37 KB; the scenario, 15 KB
    write_document(path, yaml.safe_load(base.read_text()))
    monkeypatch.setenv("TRUST_MEMORY_BUDGET", "450K")
    code, _, err = run(capsys, "explain", "-f", path, "--from", FROM, "--to", TO)
    says = "line " if suffix == ".yaml" else "too large to load: it would take about"
    assert_one_line(code, err, f"{path}: {says}")
    assert "budget of 450.0 KiB (TRUST_MEMORY_BUDGET sets it)" in err
    monkeypatch.setenv("TRUST_MEMORY_BUDGET", "2G")
    code, _, err = run(capsys, "explain", "-f", path, "--from", FROM, "--to", TO)
    assert code == 0, err


@pytest.mark.parametrize("given", ["x", "-1G", "0", "12Q", "1e400G"])
def test_a_bad_budget_is_one_line(capsys, monkeypatch, given):
    monkeypatch.setenv("TRUST_MEMORY_BUDGET", given)
    code, _, err = run(capsys, "explain", "-f", "casebases/expert-feedback.yaml",
                       "--from", FROM, "--to", TO)  # fmt: skip
    assert_one_line(code, err, "TRUST_MEMORY_BUDGET: must be a size")


def test_memory_running_out_while_loading_is_one_line(capsys, monkeypatch):
    def exhausted(self, model):
        raise MemoryError

    monkeypatch.setattr(read.Document, "validate", exhausted)
    # the command line's own catch, for memory that runs out past the file layer
    code, _, err = run(capsys, "explain", "-f", "casebases/expert-feedback.yaml",
                       "--from", FROM, "--to", TO)  # fmt: skip
    assert code == 1 and err.count("\n") == 1 and "out of memory" in err, err


# -- the opener: regular files only, never waiting


def test_a_name_swapped_for_a_fifo_after_it_was_looked_at_is_refused_not_waited_on(tmp_path):
    """The name said "regular file"; by the time it is opened it is a FIFO with no writer.
    Opened non-blocking, the descriptor's fstat refuses it: the race issue 22 saw block
    2 reads in 4,000, made certain here by answering the first look with a regular file's."""
    fifo = tmp_path / "fb.yaml"
    os.mkfifo(fifo)
    regular = tmp_path / "regular.yaml"
    regular.write_text("kind: feedback-base\n")
    script = textwrap.dedent(
        f"""
        import os
        import trustcli.files.read as read
        real = os.stat
        read.os = type(os)("os_seen")
        read.os.__dict__.update(os.__dict__)
        read.os.stat = lambda p, *a, **k: real({str(regular)!r}) if str(p) == {str(fifo)!r} else real(p, *a, **k)
        try:
            read.read_text({str(fifo)!r})
        except read.InputError as error:
            print(error)
        """  # noqa: E501
    )
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=300
    )  # the timeout bounds a hang (a blocking open): it measures nothing
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == f"{fifo}: not a regular file (a FIFO)"


def test_a_path_flipping_between_a_file_and_a_fifo_never_blocks(tmp_path):
    """Reads while another process swaps the name between a file and a FIFO, as in issue 22:
    each read gives the file's text or one refusal; none waits (the run's timeout bounds a
    hang, nothing else)."""
    path = tmp_path / "fb.yaml"
    script = textwrap.dedent(
        f"""
        import os, subprocess, sys, collections
        import trustcli.files.read as read
        path = {str(path)!r}
        flipper = subprocess.Popen([sys.executable, "-c", '''
        import os, sys
        path = sys.argv[1]
        file, fifo = path + ".file", path + ".fifo"
        while True:
            with open(file, "w") as handle:
                handle.write("kind: feedback-base\\\\n")
            os.replace(file, path)
            os.mkfifo(fifo)
            os.replace(fifo, path)
        ''', path])
        seen = collections.Counter()
        try:
            # 2,000 reads once the flipping has begun, both kinds among them
            while not os.path.lexists(path):
                pass
            while sum(seen.values()) < 2000 or len(seen) < 2 and sum(seen.values()) < 10**6:
                try:
                    seen["read" if read.read_text(path) == "kind: feedback-base\\n" else "other"] += 1
                except read.InputError as error:
                    seen[error.problem] += 1
        finally:
            flipper.kill()
        print(dict(seen))
        """  # noqa: E501
    )
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr
    seen = eval(done.stdout)  # a dict's repr, printed above
    assert set(seen) <= {"read", "no such file", "not a regular file (a FIFO)"}, seen
    assert seen.get("not a regular file (a FIFO)", 0) > 0


@pytest.mark.parametrize(
    "target",
    [
        "/proc/self/status",
        "/proc/self/pagemap",
        "/proc/kmsg",
        "/sys/kernel/mm/transparent_hugepage/enabled",
    ],
)
def test_a_proc_or_sys_file_is_refused_without_reading_on(capsys, tmp_path, target):
    """/proc and /sys files say they are regular (size 0, or 4096), but what they hold is
    not what their size says: refused after one byte past the size, never read for 512 MiB
    (pagemap) nor waited on (kmsg)."""
    if not os.path.exists(target):
        pytest.skip(f"no {target} here")
    path = tmp_path / "fb.yaml"
    path.symlink_to(target)
    code, _, err = run(capsys, "explain", "-f", path, "--from", FROM, "--to", TO)
    assert_one_line(code, err, str(path))
    assert any(
        says in err for says in ("its size says", "cannot be read", "reading it would wait")
    ), err


def test_every_file_a_command_reads_goes_through_the_opener(tmp_path):
    """No reader of the package opens a path for reading but `read_bytes`: the loaders, the
    hashes of an experiment's and a study's inputs, the repetitions --resume reads."""
    import re

    allowed = {  # the opener itself, the parser that reads through it, our own source
        Path("trustcli/files/opener.py"),
        Path("trustcli/files/read.py"),
        Path("trustcli/provenance.py"),
    }
    pattern = re.compile(r"\.read_(text|bytes)\(|\bopen\([^)]*[\"']r|json\.load\(|yaml\.\w*load\(")
    found = []
    for source in sorted((ROOT / "trustcli").rglob("*.py")):
        relative = source.relative_to(ROOT)
        if relative in allowed or relative.parts[1] == "sim":
            continue
        for number, line in enumerate(source.read_text().splitlines(), start=1):
            if pattern.search(line) and "STUDY" not in line:  # the bench's own shipped file
                found.append(f"{relative}:{number}: {line.strip()}")
    assert not found, "\n".join(found)


def test_the_opener_refuses_what_it_must(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        read.read_bytes(tmp_path / "none")
    with pytest.raises(InputError, match="is a folder"):
        read.read_bytes(tmp_path)
    (tmp_path / "f").write_bytes(b"x" * 10)
    assert read.read_bytes(tmp_path / "f") == b"x" * 10
    (tmp_path / "empty.yaml").write_bytes(b"")
    with pytest.raises(InputError, match="the file is empty"):
        read.read_text(tmp_path / "empty.yaml")
