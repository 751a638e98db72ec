"""What makes the numbers: this package's own source and the versions of what it runs on.

A result saved by one build of the code is reused (`trust evaluate --resume`) or compared
(`trust study replay`) only against the same: the version string alone would let an edited
`trustcli/sim/motion.py` reuse repetitions it would no longer make.
"""

from __future__ import annotations

import functools
import hashlib
import platform
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

from trustcli import __version__

#: The distributions a trial's numbers depend on, whose versions are part of `code_digest`.
DEPENDENCIES = ("numpy", "numba", "llvmlite", "pymunk", "scipy", "pydantic", "PyYAML")

__all__ = ["DEPENDENCIES", "code_digest", "code_version", "source_digest"]


@functools.cache
def source_digest(root: Path | None = None) -> str:
    """SHA-256 of every Python source under `root` (default: this package), each file's
    relative path and bytes, in path order."""
    root = Path(__file__).resolve().parent if root is None else root
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        digest.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


@functools.cache
def code_digest() -> str:
    """SHA-256 of the package's source, Python's version and DEPENDENCIES' versions."""
    parts = [source_digest(), f"python {platform.python_version()}"]
    for name in DEPENDENCIES:
        try:
            parts.append(f"{name} {version(name)}")
        except PackageNotFoundError:
            parts.append(f"{name} not installed")
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()


def code_version() -> str:
    """trustcli's version and the first 12 digits of its source digest, for logs."""
    return f"{__version__}+{source_digest()[:12]}"
