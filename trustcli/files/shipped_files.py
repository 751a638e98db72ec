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
    if given.is_absolute() or _exists(given):
        return given
    candidate = shipped_root() / given
    return candidate if _exists(candidate) else given


def _exists(path: Path) -> bool:
    """Whether `path` exists; a name the system cannot even look up (too long, a NUL byte)
    does not, and the reader then says why in one line."""
    try:
        return path.exists()
    except (OSError, ValueError):
        return False


#: The shipped folders and the files of each that are installed (pyproject.toml's
#: package-data, which a test holds to this) and that `copy_shipped` copies out: the
#: examples' scripts too, so that docs/tutorial.md can be followed from a `trust init` folder.
SHIPPED = {
    "scenarios": ("*.yaml",),
    "casebases": ("*.yaml", "*.jsonl"),
    "examples": ("*.yaml", "*.csv", "*.py"),
}


def copy_shipped(folder: Path) -> list[str]:
    """Copy the shipped scenarios, case bases and examples into `folder` (new, or empty),
    all of them or nothing: they are staged beside it and renamed into place. Returns the
    files copied, as part/name."""
    import shutil

    root = shipped_root()
    staging = folder.parent / f".{folder.name}.init.tmp"
    shutil.rmtree(staging, ignore_errors=True)
    copied = []
    try:
        for part, patterns in SHIPPED.items():
            (staging / part).mkdir(parents=True)
            sources = {p for pattern in patterns for p in (root / part).glob(pattern)}
            for source in sorted(s for s in sources if s.name != "__init__.py"):
                shutil.copyfile(source, staging / part / source.name)
                copied.append(f"{part}/{source.name}")
        if folder.exists():
            folder.rmdir()
        staging.rename(folder)  # all of it or nothing
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return copied
