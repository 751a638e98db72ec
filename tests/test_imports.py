"""Import circles among trustcli's modules, read from the source with ast (nothing imported).

What is counted:
- A node is a module of trustcli: a .py file, a package being its __init__.py.
- An edge A → B is an import statement in A naming B, resolved to the most specific trustcli
  module it names: `from trustcli.files import shipped` is an edge to trustcli.files (its
  __init__ runs), `from trustcli.files.read import parse` one to trustcli.files.read. The
  parent packages Python initialises on the way are not edges: a package's __init__ that
  imports its own submodules is not a circle.
- A module-level import is one that runs when the module is imported: at the top, in a class
  body, under `if`/`try` (one under `if TYPE_CHECKING:` never runs and is not counted). A
  function-level import is one inside a function's body, run only when the function is
  called.
- A circle is a strongly connected component of more than one module (or a module importing
  itself): modules each of which imports, directly or round a ring, every other.

Module-level circles must be none: with one, which module works depends on which was
imported first. Function-level imports are how a module reaches a heavy or a higher part only
when needed; the circles they close are counted separately and listed when they grow.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "trustcli"
#: The circles function-level imports close, as this test found them when written: none. One
#: made on purpose (a module reaching back into its caller on demand) raises this, with why.
FUNCTION_LEVEL_CIRCLES = 0


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules() -> dict[str, Path]:
    return {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _imports(tree: ast.Module):
    """(import node, True when it is inside a function) for every import in `tree`."""
    found = []

    def visit(node: ast.AST, in_function: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if _type_checking_only(child):
                continue
            if isinstance(child, ast.Import | ast.ImportFrom):
                found.append((child, in_function))
            inside = in_function or isinstance(
                child, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda
            )
            visit(child, inside)

    visit(tree, False)
    return found


def _type_checking_only(node: ast.AST) -> bool:
    """`if TYPE_CHECKING:` (or `typing.TYPE_CHECKING`) without an else: for type checkers."""
    if not isinstance(node, ast.If) or node.orelse:
        return False
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _targets(node: ast.Import | ast.ImportFrom, here: str, is_package: bool, known) -> list[str]:
    if isinstance(node, ast.Import):
        names = [alias.name for alias in node.names]
    else:
        base = node.module or ""
        if node.level:
            parts = here.split(".")
            keep = len(parts) - node.level + (1 if is_package else 0)
            base = ".".join([*parts[:keep], *([base] if base else [])])
        names = [
            f"{base}.{alias.name}" if f"{base}.{alias.name}" in known else base
            for alias in node.names
        ]
    out = []
    for name in names:
        while name and name not in known:  # `import a.b.c` of a name inside a module
            name = name.rpartition(".")[0]
        if name:
            out.append(name)
    return out


def import_graph() -> tuple[dict[str, set[str]], dict[str, set[str]]]:
    """(module-level edges, function-level edges), each module → the modules it imports."""
    known = modules()
    module_level: dict[str, set[str]] = {name: set() for name in known}
    function_level: dict[str, set[str]] = {name: set() for name in known}
    for name, path in known.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
        for node, in_function in _imports(tree):
            edges = function_level if in_function else module_level
            edges[name].update(_targets(node, name, path.name == "__init__.py", known))
    return module_level, function_level


def circles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module, or of one importing itself
    (Tarjan's algorithm, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found = []
    for root in sorted(edges):
        if root in index:
            continue
        work = [(root, iter(sorted(edges[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(edges[child]))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1 or node in edges[node]:
                    found.append(sorted(component))
    return sorted(found)


def test_the_graph_is_read():
    module_level, function_level = import_graph()
    assert "trustcli.files.load" in module_level["trustcli.files"]
    assert "trustcli.files.read" in module_level["trustcli.files.load"]
    assert "trustcli.sim.precompile" in function_level["trustcli.cli.simulate"]


def test_circles_are_found():
    ring = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}, "e": {"e"}, "f": set()}
    assert circles(ring) == [["a", "b", "c"], ["e"]]


def test_no_module_level_circle():
    module_level, _ = import_graph()
    assert circles(module_level) == []


def test_function_level_circles_are_counted():
    """The circles of all imports, module- and function-level, that the module-level imports
    alone do not make."""
    module_level, function_level = import_graph()
    both = {name: module_level[name] | function_level[name] for name in module_level}
    found = [c for c in circles(both) if c not in circles(module_level)]
    if len(found) != FUNCTION_LEVEL_CIRCLES:
        pytest.fail(
            f"{len(found)} circles closed by function-level imports, not"
            f" {FUNCTION_LEVEL_CIRCLES}:\n" + "\n".join(" ↔ ".join(c) for c in found)
        )


def test_the_library_never_imports_the_command_line():
    """The command line is a layer over the library: no module outside trustcli.cli (but the
    entry points, `trustcli.__main__`) imports it, at module or function level, so the
    library works, and is tested, without it."""
    module_level, function_level = import_graph()
    entry = {"trustcli.__main__"}
    upward = sorted(
        f"{name} → {target}"
        for edges in (module_level, function_level)
        for name, targets in edges.items()
        if not name.startswith("trustcli.cli") and name not in entry
        for target in targets
        if target.startswith("trustcli.cli")
    )
    assert upward == []


def test_every_package_of_trustcli_is_installed():
    """pyproject.toml lists the packages a regular install holds: a package missing there
    works in the clone's editable install and is absent from a wheel."""
    import tomllib

    from tests.conftest import ROOT

    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
                 ["packages"])  # fmt: skip
    packages = {
        ".".join(init.parent.relative_to(ROOT).parts)
        for init in (ROOT / "trustcli").rglob("__init__.py")
    }
    assert packages <= listed, packages - listed
