"""Reading and writing the project's files: YAML or JSON by suffix, located errors, atomic writes.

Every file is a mapping with a `kind` and a `schema_version`. Reading one checks, in order:
that the file exists and is text, that it parses, that it is a mapping of the expected kind,
and then its schema (pydantic). Any failure is an `InputError` naming the file, the place
(line and column for YAML, the path inside the document for JSON) and the problem.
"""

from __future__ import annotations

import gc
import json
import os
import tempfile
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

import pydantic
import yaml

from trustcli.errors import InputError, format_loc

YAML_SUFFIXES = (".yaml", ".yml")
JSON_SUFFIXES = (".json",)

M = TypeVar("M", bound=pydantic.BaseModel)

_YamlBase: type = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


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


class _Loader(_YamlBase):  # type: ignore[misc, valid-type]
    """The safe loader (libyaml's when installed), refusing a key given twice in a mapping."""

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            try:
                repeated = key in seen
            except TypeError:
                continue  # an unhashable key; the base constructor says so
            if repeated:
                raise yaml.constructor.ConstructorError(
                    None, None, f"the key '{key}' is given twice", key_node.start_mark
                )
            seen.add(key)
        return super().construct_mapping(node, deep)


def _unique_pairs(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    result = dict(pairs)
    if len(result) != len(pairs):
        seen: set[str] = set()
        key = next(k for k, _ in pairs if k in seen or seen.add(k))  # type: ignore[func-returns-value]
        raise ValueError(f"the key '{key}' is given twice")
    return result


@contextmanager
def gc_paused() -> Iterator[None]:
    """Pause the cyclic garbage collector while a large file becomes objects.

    Loading a million feedback relationships allocates millions of acyclic objects, and
    each allocation burst would trigger a full collection that finds nothing: that alone
    doubled the load time (bench figure feedback_base_load_s).
    """
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def file_format(path: Path) -> str:
    """'yaml' or 'json', by the file's suffix."""
    suffix = path.suffix.lower()
    if suffix in YAML_SUFFIXES:
        return "yaml"
    if suffix in JSON_SUFFIXES:
        return "json"
    raise InputError(
        f"unknown file type '{path.suffix or path.name}': name it .yaml, .yml or .json",
        source=str(path),
    )


def read_text(path: Path) -> str:
    """The file's text; InputError when it is missing, a folder, unreadable, binary or empty."""
    source = str(path)
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise InputError("no such file", source=source) from None
    except IsADirectoryError:
        raise InputError("is a folder, not a file", source=source) from None
    except OSError as error:
        raise InputError(f"cannot be read ({error.strerror})", source=source) from None
    nul = raw.find(b"\0")
    if nul >= 0:
        raise InputError(f"not a text file (a NUL byte at byte {nul})", source=source)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as error:
        raise InputError(
            f"not a UTF-8 text file (byte {error.start} cannot be decoded)", source=source
        ) from None
    if not text.strip():
        raise InputError("the file is empty", source=source)
    return text


@dataclass(frozen=True, slots=True)
class Document:
    """A parsed file: its data, and how to point at a place inside it.

    Attributes:
        path: the file, as the user named it.
        data: the parsed mapping.
        root: the YAML node tree (None for JSON), which knows the line of every item.
    """

    path: Path
    data: Any
    root: yaml.Node | None = None

    def where(self, loc: Iterable[str | int]) -> str:
        """A place for an error: "line 12, column 5 (relationships[3].count)" or the path."""
        loc = tuple(loc)
        path = format_loc(loc)
        node = self._node_at(loc)
        if node is None:
            return path
        mark = node.start_mark
        line = f"line {mark.line + 1}, column {mark.column + 1}"
        return f"{line} ({path})" if path else line

    def error(self, problem: str, loc: Iterable[str | int] = ()) -> InputError:
        return InputError(problem, source=str(self.path), place=self.where(loc) or None)

    def locate(self, error: InputError, *prefix: str | int) -> InputError:
        """`error` from the core, raised about the item at `prefix` + error.loc, located here."""
        if error.source:
            return error
        return self.error(error.problem, (*prefix, *error.loc))

    def _node_at(self, loc: tuple[str | int, ...]) -> yaml.Node | None:
        node = self.root
        for item in loc:
            if isinstance(node, yaml.MappingNode):
                child = next((v for k, v in node.value if k.value == str(item)), None)
            elif isinstance(node, yaml.SequenceNode) and isinstance(item, int):
                child = node.value[item] if 0 <= item < len(node.value) else None
            else:
                child = None
            if child is None:
                break
            node = child
        return node

    def validate(self, model: type[M]) -> M:
        """The document as `model`; the first schema violation as a located InputError."""
        try:
            return model.model_validate(self.data)
        except pydantic.ValidationError as error:
            errors = error.errors(include_url=False)
            # A misspelt field is both unknown and missing; its name is the better clue.
            first = next((e for e in errors if e["type"] == "extra_forbidden"), errors[0])
            raise self.error(_describe(first), first["loc"]) from None


def _describe(error: dict[str, Any]) -> str:
    """A pydantic error as one readable fragment."""
    kind, loc = error["type"], error["loc"]
    field = loc[-1] if loc else ""
    if kind == "missing":
        return f"missing field '{field}'"
    if kind == "extra_forbidden":
        return f"unknown field '{field}'"
    message = error["msg"]
    message = message[0].lower() + message[1:]
    shown = repr(error.get("input"))
    if len(shown) > 40:
        shown = shown[:37] + "..."
    return f"{message}, not {shown}"


def parse(path: Path, text: str) -> Document:
    """The parsed document of `text`, read from `path` (format by suffix)."""
    source = str(path)
    if file_format(path) == "json":
        try:
            return Document(path, json.loads(text, object_pairs_hook=_unique_pairs))
        except json.JSONDecodeError as error:
            raise InputError(
                f"not valid JSON: {error.msg}",
                source=source,
                place=f"line {error.lineno}, column {error.colno}",
            ) from None
        except ValueError as error:
            raise InputError(f"not valid JSON: {error}", source=source) from None
    loader = _Loader(text)
    try:
        root = loader.get_single_node()
        data = None if root is None else loader.construct_document(root)
    except yaml.MarkedYAMLError as error:
        mark = error.problem_mark or error.context_mark
        place = None if mark is None else f"line {mark.line + 1}, column {mark.column + 1}"
        raise InputError(
            f"not valid YAML: {error.problem or error.context}", source=source, place=place
        ) from None
    except yaml.YAMLError as error:
        raise InputError(f"not valid YAML: {error}", source=source) from None
    finally:
        loader.dispose()
    return Document(path, data, root)


def read_document(path: str | Path, kind: str) -> Document:
    """Read a file that must be of `kind`: exists, is text, parses, and says `kind: <kind>`."""
    path = Path(path)
    file_format(path)
    document = parse(path, read_text(path))
    data = document.data
    if not isinstance(data, dict):
        raise document.error(
            f"not a trust file: expected a mapping that starts with 'kind: {kind}',"
            f" found {_shape(data)}"
        )
    found = data.get("kind")
    if found is None:
        raise document.error(f"no 'kind' field: not a trust file (expected kind: {kind})")
    if found != kind:
        raise document.error(f"this is a '{found}' file, expected a '{kind}' file", ("kind",))
    return document


def _shape(data: Any) -> str:
    if isinstance(data, list):
        return "a list"
    if isinstance(data, str):
        return "plain text"
    return f"a {type(data).__name__} value"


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


def check_writable(path: str | Path) -> Path:
    """`path` as an output file: not a folder, in a folder that exists. Checked before any
    work is done, so a bad --out fails at once and leaves nothing behind."""
    path = Path(path)
    if path.is_dir():
        raise InputError("is a folder, not a file", source=str(path))
    if not path.parent.is_dir():
        raise InputError(f"cannot be written: no folder '{path.parent}'", source=str(path))
    return path


def write_bytes_atomic(path: str | Path, data: bytes) -> None:
    """Write `data` to `path` through a temporary file renamed over it: never half-written."""
    path = check_writable(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give what open() would
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_atomic(path: str | Path, text: str) -> None:
    """Write `text` (UTF-8, newlines as \\n) to `path` atomically."""
    write_bytes_atomic(path, text.encode("utf-8"))


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_document(path: str | Path, data: Any, header: str | None = None) -> None:
    """Write a document to `path`, as YAML or JSON by its suffix, atomically."""
    path = Path(path)
    write_atomic(path, dump_text(data, file_format(path), header))
