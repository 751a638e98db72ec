"""The public library API: the names `trustcli` exports, their docs, and what they import."""

from __future__ import annotations

import inspect
import json
import re
import subprocess
import sys

import pytest

import trustcli
from tests.conftest import ROOT
from tests.sim.test_session import SESSION_LOG

API_DOC = ROOT / "docs" / "api.md"


@pytest.mark.parametrize("name", [n for n in trustcli.__all__ if n != "__version__"])
def test_each_public_name_imports_and_says_what_it_is(name):
    value = getattr(trustcli, name)
    doc = inspect.getdoc(value)
    assert doc and doc.strip(), f"{name} has no docstring"
    module = inspect.getmodule(value) or inspect.getmodule(type(value))
    assert module.__name__.startswith("trustcli."), name


def test_all_is_every_name_with_a_home():
    assert set(trustcli.__all__) == {"__version__", *trustcli._HOMES}


def test_type_checkers_see_each_name_reexported_from_its_home():
    """The `if TYPE_CHECKING:` block imports each public name as `name as name` (a re-export
    that `mypy --no-implicit-reexport` and pyright accept) from the module `_HOMES` names:
    what an editor sees is what `import trustcli` gives."""
    import ast

    tree = ast.parse((ROOT / "trustcli" / "__init__.py").read_text())
    (block,) = [
        node for node in tree.body
        if isinstance(node, ast.If) and getattr(node.test, "id", None) == "TYPE_CHECKING"
    ]  # fmt: skip
    seen = {}
    for node in block.body:
        assert isinstance(node, ast.ImportFrom), ast.dump(node)
        for alias in node.names:
            assert alias.asname == alias.name, f"{alias.name} is not imported as itself"
            seen[alias.name] = node.module
    assert seen == trustcli._HOMES


def test_the_package_docstring_lists_exactly_the_public_names():
    listed = set(re.findall(r"`([A-Za-z_]+)`", trustcli.__doc__.split("- Behaviors")[1]))
    assert listed == set(trustcli._HOMES)


def test_docs_api_lists_exactly_the_public_names():
    documented = set(re.findall(r"^### `([A-Za-z_]+)`", API_DOC.read_text(), re.M))
    assert documented == set(trustcli.__all__) - {"__version__"}


def test_docs_api_says_where_each_name_lives_and_what_it_is():
    """Each name's line ("kind · `module` — what it is"): the module `trustcli` says it lives
    in (`_HOMES`, which `test_type_checkers_see_each_name_reexported_from_its_home` holds to the
    package), and its kind (a hand-kept page drifts)."""
    entries = re.findall(r"^### `([A-Za-z_]+)`\n\n(\w+) · `([\w.]+)` — ", API_DOC.read_text(), re.M)
    assert {name for name, *_ in entries} == set(trustcli.__all__) - {"__version__"}
    for name, kind, module in entries:
        obj = getattr(trustcli, name)
        assert module == trustcli._HOMES[name], name
        if kind == "function":
            assert inspect.isfunction(obj), name
        elif kind in ("class", "exception", "protocol"):
            assert inspect.isclass(obj), name


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'simulate'"):
        trustcli.simulate  # noqa: B018


def test_the_package_is_typed():
    assert (ROOT / "trustcli" / "py.typed").is_file()


CHECK = """
import sys
from trustcli.cli import main
try:
    main({args!r})
except SystemExit as done:
    code = done.code
heavy = sorted(m for m in ("numba", "pymunk", "matplotlib", "scipy") if m in sys.modules)
print({{"code": code, "heavy": heavy}})
"""


def _imports(args: list[str]) -> dict:
    done = subprocess.run(
        [sys.executable, "-c", CHECK.format(args=args)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        check=True,
    )
    return eval(done.stdout.strip().splitlines()[-1])  # a dict literal we printed


def test_adapt_explain_and_learn_feedback_import_no_simulator_figures_or_scipy(tmp_path):
    """Neither numba nor pymunk (the simulator), matplotlib (figures) nor scipy (the
    evaluation's statistics): each is imported only by a command that needs it."""
    log = tmp_path / "log.jsonl"
    log.write_text("".join(json.dumps(e) + "\n" for e in SESSION_LOG))
    commands = [
        ["explain", "-f", "casebases/expert-feedback.yaml", "--from",
         "speed=1.0,padding=0.5,scan_time=2.0,scan_distance=1.0", "--to",
         "speed=3.0,padding=0.5,scan_time=2.0,scan_distance=1.0", "--json"],
        ["adapt", "-c", "casebases/patrol-random.yaml", "-e", "examples/evaluated.yaml",
         "-f", "casebases/expert-feedback.yaml", "--json"],
        ["learn-feedback", str(log), "--out", str(tmp_path / "fb.yaml"), "--json"],
    ]  # fmt: skip
    for args in commands:
        seen = _imports(args)
        assert seen == {"code": 0, "heavy": []}, (args, seen)


def test_the_help_of_evaluate_imports_no_simulator_figures_or_scipy():
    """`trust evaluate --help` reads the command's options only: what a run needs (the
    simulator, matplotlib, scipy) is imported when it runs."""
    assert _imports(["evaluate", "--help"]) == {"code": 0, "heavy": []}


def test_the_loop_example_prints_what_the_page_says_from_any_folder(tmp_path):
    """docs/api.md's first example, run from a folder without the shipped files (it finds
    them with `t.shipped`), prints the block that follows it."""
    text = API_DOC.read_text()
    example = re.search(r"```python\n([^`]*)```\n\nprints\n\n```\n([^`]*)```", text)
    code, printed = example.groups()
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, timeout=120
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout == printed


@pytest.mark.parametrize("page", ["README.md", "docs/index.md"])
def test_the_pages_python_examples_run_from_any_folder(page, tmp_path):
    """Each Python block of the page runs, as written, from a folder without the shipped
    files: the names it imports are the public ones (none from inside the package, whose
    modules may move) and the paths it reads are found."""
    import ast

    blocks = re.findall(r"```python\n(.*?)```", (ROOT / page).read_text(), re.S)
    assert blocks, page
    for code in blocks:
        inside = [
            ast.unparse(node) for node in ast.walk(ast.parse(code))
            if (isinstance(node, ast.ImportFrom) and (node.module or "").startswith("trustcli."))
            or (isinstance(node, ast.Import)
                and any(a.name.startswith("trustcli.") for a in node.names))
        ]  # fmt: skip
        assert inside == [], (page, code)
        done = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, timeout=120
        )
        assert done.returncode == 0, (page, code, done.stderr)
