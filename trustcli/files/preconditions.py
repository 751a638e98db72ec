"""What a command checks before it does any work: its outputs can be written, and none of
them would replace one of its inputs."""

from __future__ import annotations

import os
import stat
import tempfile
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from trustcli.errors import InputError

#: The picture formats every figure is drawn in, by file suffix (here rather than with the
#: drawing, `trustcli.render`, so that a command checks a name without importing matplotlib).
PICTURE_FORMATS = ("png", "svg", "pdf")
#: Their suffixes as a sentence says them: ".png, .svg or .pdf".
PICTURE_NAMES = ", ".join(f".{f}" for f in PICTURE_FORMATS[:-1]) + f" or .{PICTURE_FORMATS[-1]}"


def check_picture(path: str | Path) -> Path:
    """`path` as the name of a picture to draw: InputError unless it ends .png, .svg or .pdf
    (any case)."""
    path = Path(path)
    if path.suffix.lower().lstrip(".") not in PICTURE_FORMATS:
        raise InputError(f"name it {PICTURE_NAMES}", source=str(path))
    return path


def check_output_folder(folder: str | Path, *, empty: bool = False) -> Path:
    """`folder` as a command's output folder: a folder, or a new name in a folder that
    exists, that takes new files; with `empty`, one that holds nothing yet. Checked before
    any work is done, as `check_writable` checks a file."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise InputError("is a file, not a folder", source=str(folder))
    if empty and folder.is_dir() and any(folder.iterdir()):
        raise InputError("is not an empty folder: name a new or empty one", source=str(folder))
    if not folder.parent.is_dir():
        raise InputError(f"cannot be written: no folder '{folder.parent}'", source=str(folder))
    check_folder_writable(folder if folder.is_dir() else folder.parent, str(folder))
    return folder


def check_writable(path: str | Path) -> Path:
    """`path` as an output file: not a folder, in a folder that exists and takes new files.

    Checked before any work is done, so a bad --out fails at once and leaves nothing behind.
    Whether the folder takes a file is asked of the file system itself (a temporary file is
    made and removed), since permission bits do not tell about read-only mounts, immutable
    folders, or what root may do.
    """
    path = Path(path)
    try:
        info = os.stat(path)
    except FileNotFoundError:
        info = None
    except (OSError, ValueError) as error:  # a name too long, a NUL byte, a loop of links
        raise InputError(f"cannot be written ({_reason(error)})", source=str(path)) from None
    if info is not None and stat.S_ISDIR(info.st_mode):
        raise InputError("is a folder, not a file", source=str(path))
    if not path.parent.is_dir():
        raise InputError(f"cannot be written: no folder '{path.parent}'", source=str(path))
    if info is not None and not stat.S_ISREG(info.st_mode):
        raise InputError("cannot be written: not a regular file", source=str(path))
    check_folder_writable(path.parent, str(path))
    return path


def _reason(error: Exception) -> str:
    return getattr(error, "strerror", None) or str(error)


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


def check_outputs_writable(out: Path, names: Iterable[str]) -> None:
    """`check_writable` for each file `names` of the output folder `out`, when it exists
    already (a new folder takes any file): a run that writes them only at its end refuses a
    FIFO or a folder in their place before doing any work."""
    if out.is_dir():
        for name in names:
            check_writable(out / name)


def refuse_overwriting_inputs(outputs: dict[str, Path | None], inputs: Iterable[Any]) -> None:
    """InputError when an output would replace one of the command's inputs, or another
    output: the same path once resolved (links followed), or the same file by another name
    (a hard link: the same device and inode).

    Args:
        outputs: output option (or file) name → path (None when not given).
        inputs: paths read by the command (None and inline texts are skipped).
    """
    read: dict[Any, str] = {}
    for given in inputs:
        if given is None:
            continue
        for key in _identities(Path(given)):
            read.setdefault(key, str(given))
    seen: dict[Any, str] = {}
    for option, path in outputs.items():
        if path is None:
            continue
        keys = _identities(Path(path))
        for key in keys:
            if key in read:
                raise InputError(
                    f"would replace the input {read[key]}: name another output", source=option
                )
        for key in keys:
            if key in seen:
                raise InputError(f"is the same file as {seen[key]}", source=option)
        for key in keys:
            seen[key] = option


def _identities(path: Path) -> list[Any]:
    """What names one file: its resolved path and, when it exists, (device, inode). A name
    the system cannot look up (too long, a NUL byte) names nothing here; reading or writing
    it then says why."""
    try:
        keys: list[Any] = [path.resolve()]
    except (OSError, ValueError, RuntimeError):
        return []
    try:
        info = os.stat(path)
    except (OSError, ValueError):
        return keys
    return [*keys, (info.st_dev, info.st_ino)]
