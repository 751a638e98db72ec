"""Writing the project's files: YAML or JSON by suffix, atomically (never half-written)."""

from __future__ import annotations

import contextlib
import glob
import json
import os
import stat
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml

from trustcli.errors import InputError, WriteFailed
from trustcli.files.opener import read_bytes
from trustcli.files.preconditions import check_writable
from trustcli.files.read import file_format
from trustcli.stopping import HELD

#: When this process started [s since the epoch]: temporary files of ours older than this
#: are left over from a killed write and are cleaned up when the same file is next written.
_STARTED = time.time()


class Quoted(str):
    """A string always written in quotes in YAML: a relationship such as '<<' or '=' would
    otherwise be read back as YAML's merge or value key."""


class _Dumper(getattr(yaml, "CSafeDumper", yaml.SafeDumper)):  # type: ignore[misc]
    pass


class Flow(dict):
    """A mapping written on one line in YAML ({a: 1, b: 2}), however its values are styled."""


_Dumper.add_representer(
    Flow,
    lambda dumper, m: dumper.represent_mapping("tag:yaml.org,2002:map", m.items(), True),
)
_Dumper.add_representer(
    Quoted, lambda dumper, text: dumper.represent_scalar("tag:yaml.org,2002:str", str(text), "'")
)


def dump_text(data: Any, fmt: str, header: str | None = None) -> str:
    """`data` as YAML or JSON text; `header` becomes a leading comment block in YAML.

    YAML is written block-style at the top with every innermost collection in flow style, so
    a feedback relationship or a behavior stays on one line.
    """
    if fmt == "json":
        return json.dumps(data, indent=2, ensure_ascii=False) + "\n"
    body = yaml.dump(
        data,
        Dumper=_Dumper,
        sort_keys=False,
        default_flow_style=None,
        allow_unicode=True,
        width=100,
    )
    if not header:
        return body
    comment = "".join(f"# {line}".rstrip() + "\n" for line in header.strip("\n").splitlines())
    return comment + body


def write_bytes_atomic(path: str | Path, data: bytes | Sequence[bytes]) -> None:
    """Write `data` (bytes, or pieces of bytes written one after another) to `path` through
    a temporary file renamed over it: never half-written.

    A file replaced keeps its permission bits (a 0600 file stays 0600); a new one gets what
    open() would give. Temporary files of an earlier write of the same file that was killed
    are removed (only ours, and only those older than this process).
    """
    path = check_writable(path)
    _clean_leftovers(path)
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    except OSError as error:
        raise WriteFailed(str(path), error.strerror or str(error)) from None
    try:
        try:
            mode = stat.S_IMODE(os.stat(path).st_mode)
        except FileNotFoundError:
            mode = 0o666 & ~_umask()  # mkstemp makes 0600; give what open() would
        os.chmod(tmp, mode)
        with os.fdopen(fd, "wb") as handle:
            if isinstance(data, bytes | bytearray | memoryview):
                handle.write(data)
            else:
                handle.writelines(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except OSError as error:  # the disk full, a quota, an I/O error: say which file
        Path(tmp).unlink(missing_ok=True)
        raise WriteFailed(str(path), error.strerror or str(error)) from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _clean_leftovers(path: Path) -> None:
    uid = os.getuid() if hasattr(os, "getuid") else None
    for leftover in path.parent.glob(f".{glob.escape(path.name)}.*.tmp"):
        try:
            info = leftover.lstat()
            if (
                stat.S_ISREG(info.st_mode)
                and (uid is None or info.st_uid == uid)
                and info.st_mtime < _STARTED
            ):
                leftover.unlink()
        except OSError:
            continue  # another process's, gone already, or not ours to remove


class LineStream:
    """Lines written to `path` as they are made, through a temporary file beside it that
    takes its place when the stream is closed: the file is never half a line, and a reader
    sees the old file or the new one.

    A command stopped early (SIGTERM, Ctrl-C) closes it too, publishing the complete lines
    written so far; `discard()` leaves the old file as it was.
    """

    def __init__(self, path: str | Path):
        self.path = check_writable(path)
        _clean_leftovers(self.path)
        try:
            fd, self._tmp = tempfile.mkstemp(
                dir=self.path.parent, prefix=f".{self.path.name}.", suffix=".tmp"
            )
        except OSError as error:
            raise WriteFailed(str(self.path), error.strerror or str(error)) from None
        self._handle = os.fdopen(fd, "w", encoding="utf-8", newline="\n")
        self.lines = 0

    def write(self, line: str) -> None:
        """One line (its newline included). A stop (SIGTERM, Ctrl-C) that arrives during it
        waits until the line is written and counted, so `lines` is what the file holds: a
        stop raised between the two once made `trust simulate` report one line fewer."""
        with HELD:
            try:
                self._handle.write(line)
            except OSError as error:
                self.discard()
                raise WriteFailed(str(self.path), error.strerror or str(error)) from None
            self.lines += 1

    def close(self) -> None:
        """Flush, sync, and put the file in its place (nothing, once discarded)."""
        if self._handle.closed:
            return
        try:
            try:
                mode = stat.S_IMODE(os.stat(self.path).st_mode)
            except FileNotFoundError:
                mode = 0o666 & ~_umask()
            self._handle.flush()
            os.fsync(self._handle.fileno())
            self._handle.close()
            os.chmod(self._tmp, mode)
            os.replace(self._tmp, self.path)
        except OSError as error:
            self.discard()
            raise WriteFailed(str(self.path), error.strerror or str(error)) from None

    def discard(self) -> None:
        """Drop what was written; the file at `path` stays as it was (and `lines` is 0: none
        of them was written there)."""
        with contextlib.suppress(OSError):
            self._handle.close()
        Path(self._tmp).unlink(missing_ok=True)
        self.lines = 0


def write_atomic(path: str | Path, text: str) -> None:
    """Write `text` (UTF-8, newlines as \\n) to `path` atomically."""
    write_bytes_atomic(path, text.encode("utf-8"))


def write_atomic_replacing(path: str | Path, text: str, derived) -> None:
    """`text` into `path` atomically, as `write_atomic`; when that changes what `path` held,
    the files of `derived` (paths drawn from its old contents: an evaluation's figures) are
    removed first, so that none of them is left showing other results than `path` holds.
    When the contents are the same, they still show them and are kept. Removed before the
    write: a run stopped in between leaves fewer files, never a stale one."""
    path = check_writable(path)  # a refused write removes nothing
    try:  # through the opener: a FIFO or a /proc file in its place is never waited on
        same = read_bytes(path) == text.encode("utf-8")
    except InputError:  # not there, or no file: whatever was drawn from it is unknown
        same = False
    if not same:
        for stale in derived:
            # a folder of that name is not a file this tool wrote: left alone
            with contextlib.suppress(IsADirectoryError):
                Path(stale).unlink(missing_ok=True)
    write_atomic(path, text)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_document(path: str | Path, data: Any, header: str | None = None) -> None:
    """Write a document to `path`, as YAML or JSON by its suffix, atomically."""
    path = Path(path)
    write_atomic(path, dump_text(data, file_format(path), header))
