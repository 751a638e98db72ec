"""The shipped scenarios, case bases and examples, found from any folder."""

from __future__ import annotations

from pathlib import Path

#: The folder this package runs from; in a clone (an editable install) it holds scenarios/.
_PROJECT_ROOT = Path(__file__).resolve().parent.parent.parent


def shipped_root() -> Path:
    """Where the shipped scenarios/, casebases/ and examples/ are: the clone this package
    runs from (an editable install), else the copies installed inside the package."""
    if (_PROJECT_ROOT / "pyproject.toml").is_file() and (_PROJECT_ROOT / "scenarios").is_dir():
        return _PROJECT_ROOT
    from importlib.resources import files

    return Path(str(files("trustcli") / "shipped"))


def shipped(path: str | Path) -> Path:
    """An input path as the command line reads it: as given when it exists (or is absolute),
    else the shipped file of that name, so "scenarios/patrol.yaml" works from any folder.

    Examples:
        >>> shipped("scenarios/patrol.yaml").is_file()
        True
    """
    given = Path(path)
    if given.is_absolute() or given.exists():
        return given
    candidate = shipped_root() / given
    return candidate if candidate.exists() else given
