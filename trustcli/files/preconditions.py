"""What a command checks before it does any work: its outputs can be written, and none of
them would replace one of its inputs."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from trustcli.errors import InputError


def check_writable(path: str | Path) -> Path:
    """`path` as an output file: not a folder, in a folder that exists and takes new files.

    Checked before any work is done, so a bad --out fails at once and leaves nothing behind.
    Whether the folder takes a file is asked of the file system itself (a temporary file is
    made and removed), since permission bits do not tell about read-only mounts, immutable
    folders, or what root may do.
    """
    path = Path(path)
    if path.is_dir():
        raise InputError("is a folder, not a file", source=str(path))
    if not path.parent.is_dir():
        raise InputError(f"cannot be written: no folder '{path.parent}'", source=str(path))
    if path.exists() and not path.is_file():
        raise InputError("cannot be written: not a regular file", source=str(path))
    check_folder_writable(path.parent, str(path))
    return path


def check_folder_writable(folder: Path, source: str) -> None:
    """InputError unless a new file can be made in `folder`."""
    try:
        fd, probe = tempfile.mkstemp(dir=folder, prefix=".trust-probe.", suffix=".tmp")
    except OSError as error:
        raise InputError(
            f"cannot be written: the folder '{folder}' does not take new files ({error.strerror})",
            source=source,
        ) from None
    os.close(fd)
    os.unlink(probe)


def refuse_overwriting_inputs(outputs: dict[str, Path | None], inputs: Iterable[Any]) -> None:
    """InputError when an output would replace one of the command's inputs.

    Args:
        outputs: output option name → path (None when not given).
        inputs: paths read by the command (None and inline texts are skipped).
    """
    read = {}
    for given in inputs:
        if given is None:
            continue
        candidate = Path(given)
        if candidate.exists():
            read[candidate.resolve()] = str(given)
    seen: dict[Path, str] = {}
    for option, path in outputs.items():
        if path is None:
            continue
        target = Path(path).resolve()
        if target in read:
            raise InputError(
                f"would replace the input {read[target]}: name another output", source=option
            )
        if target in seen:
            raise InputError(f"is the same file as {seen[target]}", source=option)
        seen[target] = option
