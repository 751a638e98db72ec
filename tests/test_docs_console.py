"""The console blocks of README.md and docs/*.md say what the commands print today
(tools/console_blocks.py), and the tool itself: options, rewriting, refusing a failure."""

from __future__ import annotations

import contextlib
import importlib.util
import io
import subprocess
import sys
import textwrap

import pytest

from tests.conftest import ROOT, run_cli

TOOL = ROOT / "tools" / "console_blocks.py"


def _tool():
    spec = importlib.util.spec_from_file_location("console_blocks", TOOL)
    module = importlib.util.module_from_spec(spec)
    sys.modules["console_blocks"] = module  # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def run_tool(*args):
    """The tool as a script, in a process of its own: what a person runs."""
    return subprocess.run(
        [sys.executable, str(TOOL), *map(str, args)],
        capture_output=True, text=True, cwd=ROOT, timeout=3600,  # a bound for a hang
    )  # fmt: skip


def run_tool_here(*args) -> subprocess.CompletedProcess:
    """The tool's `main` in this process (the commands of the blocks still each run in a
    `bash` of their own, as from the script): the same exit code and output as `run_tool`
    without a Python process's start, for the tests of what the tool does with a page rather
    than of the script."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = _tool().main([str(a) for a in args])
    return subprocess.CompletedProcess(args, code, out.getvalue(), err.getvalue())


PAGE = """\
# A page

<!-- console: 2:hide -->
```console
$ trust schema | head -n 2
stale output
$ echo hidden output
```

<!-- console: head=1 -->
```console
$ printf 'one\\ntwo\\nthree\\n'
```

```console
$ echo a \\
    b
```

<!-- console: skip -->
```console
$ trust explain --from … --to …
whatever was written
```
"""


def test_write_reruns_each_block_and_check_then_agrees(tmp_path):
    """The page's one `trust` command is the checkout's (first on PATH); the others are the
    shell's, since what is checked is what the tool writes of a command's output."""
    page = tmp_path / "page.md"
    page.write_text(PAGE)
    assert run_tool_here("--check", page).returncode == 1  # "stale output" differs
    done = run_tool_here("--write", page)
    assert done.returncode == 0, done.stderr
    text = page.read_text()
    after = text.split("$ trust schema | head -n 2\n")[1]
    first_two = after.split("$ echo hidden output")[0]
    # the tool's terminal is 80 columns wide, where `trust schema` wraps its descriptions
    schema = run_cli("schema", env={"COLUMNS": "80"}).stdout
    assert first_two.splitlines() == schema.splitlines()[:2]
    assert "$ echo hidden output\n```" in text  # hidden: the command alone
    assert "$ printf 'one\\ntwo\\nthree\\n'\none\n…\n```" in text  # head=1
    assert "$ echo a \\\n    b\na b\n```" in text  # a command continued on the next line
    assert "whatever was written" in text  # skipped: untouched
    assert run_tool_here("--check", page).returncode == 0


def test_a_command_that_fails_stops_the_tool_and_writes_nothing(tmp_path):
    page = tmp_path / "page.md"
    original = "```console\n$ trust explain -f no-such.yaml --from a --to b\nold\n```\n"
    page.write_text(original)
    done = run_tool("--write", page)
    assert done.returncode == 2
    assert "exited 2, not 0" in done.stderr and "no-such.yaml" in done.stderr
    assert page.read_text() == original


def test_an_expected_exit_code_is_written_like_any_output(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("<!-- console: exit=2 -->\n```console\n$ trust schema nothing\n```\n")
    assert run_tool_here("--write", page).returncode == 0
    assert "error: KIND: unknown file kind 'nothing'" in page.read_text()


def test_an_unknown_option_is_refused():
    tool = _tool()
    with pytest.raises(SystemExit, match="unknown console option 'tall'"):
        tool.parse_options("tall=3", "page.md:1")


def test_the_blocks_that_do_not_simulate_say_what_the_commands_print(request):
    """Every page's blocks but the slow ones (`--quick`): what `make test-quick` checks of
    them. A page whose `test_every_block_says_what_the_commands_print` is in this run (as in
    `make test`) is left to it: that test reruns all of the page's blocks, these too, so
    none of them runs twice."""
    rerun = {
        item.callspec.params["page"]
        for item in request.session.items
        if getattr(item, "originalname", None) == "test_every_block_says_what_the_commands_print"
    }
    pages = [page for page in _pages_to_rerun() if page not in rerun]
    if pages:
        done = run_tool_here("--check", "--quick", *(ROOT / page for page in pages))
        assert done.returncode == 0, done.stdout + done.stderr


def _pages_to_rerun() -> list[str]:
    """The pages `--check` reruns (README.md, docs/*.md) that hold a block it runs, relative
    to the clone: one test each, so that pytest-xdist spreads them over its workers (each
    page has a scratch folder of its own, so none depends on another)."""
    tool = _tool()
    return [
        str(page.relative_to(ROOT))
        for page in tool.pages([])
        if any("skip" not in b.options and b.commands for b in tool.find_blocks(page))
    ]


@pytest.mark.slow
@pytest.mark.parametrize("page", _pages_to_rerun())
def test_every_block_says_what_the_commands_print(kernels, page):
    done = run_tool_here("--check", ROOT / page)
    assert done.returncode == 0, done.stdout + done.stderr


def test_every_page_with_console_blocks_is_one_the_tool_reruns():
    tool = _tool()
    pages = tool.pages([])
    with_blocks = {p for p in [ROOT / "README.md", *(ROOT / "docs").rglob("*.md")]
                   if "```console" in p.read_text()}  # fmt: skip
    assert with_blocks <= set(pages), with_blocks - set(pages)
    for page in pages:
        for block in tool.find_blocks(page):
            assert block.commands, f"{block.where}: a console block without a $ command"


def test_the_tools_docstring_lists_every_option():
    tool = _tool()
    for name in ("skip", "slow", "head", "tail", "hide", "exit", "as", "columns"):
        assert textwrap.dedent(tool.__doc__).count(f"\n    {name}") == 1, name
