"""Reading the project's files: YAML or JSON by suffix, with located errors.

Every file is a mapping with a `kind` and a `schema_version`. Reading one checks, in order:
that the file exists and is text, that it parses, that it is a mapping of the expected kind,
and then its schema (pydantic). Any failure is an `InputError` naming the file, the place
(line and column for YAML, the path inside the document for JSON) and the problem.
"""

from __future__ import annotations

import gc
import json
import os
import stat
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

#: The largest file read [bytes]. The bench's million-relationship feedback base is 132 MB.
MAX_FILE_BYTES = 512 * 1024 * 1024
#: The most nodes a YAML document may hold once its aliases are expanded. A shipped base is
#: a few thousand; an alias bomb ("billion laughs") is refused here, before it is built.
MAX_YAML_NODES = 20_000_000
#: The deepest nesting of collections in a YAML file; the project's kinds nest at most 6 deep.
#: (JSON's nesting is bounded by Python's parser, at about 1,000 levels.)
MAX_DEPTH = 64

M = TypeVar("M", bound=pydantic.BaseModel)

_YamlBase: type = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _Loader(_YamlBase):  # type: ignore[misc, valid-type]
    """The safe loader (libyaml's when installed), refusing a key given twice in a mapping."""

    def construct_mapping(self, node, deep=False):
        if not isinstance(node, yaml.MappingNode):  # `!!map [1]`: a tag its value does not fit
            raise yaml.constructor.ConstructorError(
                None, None, f"cannot read this value as {_tag(node)}", node.start_mark
            )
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

    def construct_object(self, node, deep=False):
        # A tag the value does not fit (`!!int 1.5`, `!!bool maybe`, `!!float ""`, a
        # 5000-digit integer) fails inside PyYAML with a bare ValueError, KeyError or
        # IndexError; say where instead.
        try:
            return super().construct_object(node, deep)
        except (ValueError, TypeError, OverflowError, KeyError, IndexError) as error:
            what = (
                f"cannot read {_short(node.value)} as {_tag(node)}"
                if isinstance(node, yaml.ScalarNode)
                else f"cannot read this value ({error})"
            )
            raise yaml.constructor.ConstructorError(None, None, what, node.start_mark) from None


def _tag(node: yaml.Node) -> str:
    """A node's tag as written: `!!bool` for YAML's own."""
    return node.tag.replace("tag:yaml.org,2002:", "!!")


def _short(value: str) -> str:
    """A scalar as quoted in a message: repr, and cut at 40 characters."""
    return repr(value if len(value) <= 40 else value[:40] + "…")


def _check_yaml_size(root: yaml.Node | None) -> None:
    """Refuse a node tree too deep, recursive, or too large once aliases are expanded.

    PyYAML composes an alias as a second reference to its anchor's node, so the tree is
    small however much it expands; its expanded size is computed here without expanding it
    (each node's size once, memoised), so an alias bomb costs milliseconds to refuse.
    """
    if root is None:
        return
    size: dict[int, int] = {}
    depth: dict[int, int] = {}
    on_path: set[int] = set()
    stack: list[tuple[yaml.Node, bool]] = [(root, False)]
    while stack:
        node, children_done = stack.pop()
        key = id(node)
        if children_done:
            on_path.discard(key)
            kids = _children(node)
            size[key] = 1 + sum(size[id(k)] for k in kids)
            depth[key] = 1 + max((depth[id(k)] for k in kids), default=0)
            if size[key] > MAX_YAML_NODES:
                raise yaml.constructor.ConstructorError(
                    None,
                    None,
                    f"expands to more than {MAX_YAML_NODES:,} items (an alias bomb?)",
                    node.start_mark,
                )
            if depth[key] > MAX_DEPTH:
                raise yaml.constructor.ConstructorError(
                    None, None, f"nested more than {MAX_DEPTH} deep", node.start_mark
                )
            continue
        if key in size:
            continue
        if key in on_path:
            raise yaml.constructor.ConstructorError(
                None, None, "an alias refers to the collection it is in", node.start_mark
            )
        on_path.add(key)
        stack.append((node, True))
        stack.extend((k, False) for k in _children(node) if id(k) not in size)


def _children(node: yaml.Node) -> list[yaml.Node]:
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    return []


def _json_constant(name: str) -> float:
    raise ValueError(f"{name} is not a number a file may hold")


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
    """The file's text; InputError when it is missing, not a regular file (a folder, a FIFO,
    a device, through a symlink or not), larger than MAX_FILE_BYTES, unreadable, binary or
    empty. Nothing but a regular file is ever opened, so a FIFO cannot block the read."""
    source = str(path)
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise InputError("no such file", source=source) from None
    except OSError as error:
        raise InputError(f"cannot be read ({error.strerror})", source=source) from None
    if stat.S_ISDIR(info.st_mode):
        raise InputError("is a folder, not a file", source=source)
    if not stat.S_ISREG(info.st_mode):
        raise InputError(f"not a regular file ({_file_type(info.st_mode)})", source=source)
    if info.st_size > MAX_FILE_BYTES:
        raise InputError(
            f"too large ({info.st_size:,} bytes; at most {MAX_FILE_BYTES:,} are read)",
            source=source,
        )
    try:
        with open(path, "rb") as handle:
            raw = handle.read(MAX_FILE_BYTES + 1)
    except OSError as error:
        raise InputError(f"cannot be read ({error.strerror})", source=source) from None
    if len(raw) > MAX_FILE_BYTES:
        raise InputError(f"too large (more than {MAX_FILE_BYTES:,} bytes)", source=source)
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


def _file_type(mode: int) -> str:
    for test, name in (
        (stat.S_ISFIFO, "a FIFO"),
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISSOCK, "a socket"),
    ):
        if test(mode):
            return name
    return "not a file"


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
            raise self.error(describe_error(first), first["loc"]) from None


def describe_error(error: dict[str, Any]) -> str:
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
        return Document(path, parse_json(text, source))
    loader = _Loader(text)
    try:
        root = loader.get_single_node()
        _check_yaml_size(root)
        data = None if root is None else loader.construct_document(root)
    except yaml.MarkedYAMLError as error:
        mark = error.problem_mark or error.context_mark
        place = None if mark is None else f"line {mark.line + 1}, column {mark.column + 1}"
        raise InputError(
            f"not valid YAML: {error.problem or error.context}", source=source, place=place
        ) from None
    except yaml.reader.ReaderError as error:  # a character YAML refuses, by its offset
        before = text[: error.position]
        place = f"line {before.count(chr(10)) + 1}, column {len(before.rpartition(chr(10))[2]) + 1}"
        what = f"#x{error.character:04x}" if isinstance(error.character, int) else "a byte"
        raise InputError(
            f"not valid YAML: {error.reason} (the character {what})",
            source=source,
            place=place,
        ) from None
    except yaml.YAMLError as error:  # PyYAML's own message, folded onto the one line
        raise InputError(f"not valid YAML: {' '.join(str(error).split())}", source=source) from None
    finally:
        loader.dispose()
    return Document(path, data, root)


def parse_json(text: str, source: str, place: str | None = None) -> Any:
    """JSON text as data: duplicate keys, NaN and ±Infinity refused, nesting bounded.

    Args:
        text: the JSON text (a whole file, or one line of a JSON Lines file).
        source: the file, for errors.
        place: where `text` sits in the file ("line 12"), for errors; None for a whole file.
    """
    try:
        return json.loads(text, object_pairs_hook=_unique_pairs, parse_constant=_json_constant)
    except json.JSONDecodeError as error:
        where = f"line {error.lineno}, column {error.colno}"
        raise InputError(
            f"not valid JSON: {error.msg}", source, where if place is None else place
        ) from None
    except RecursionError:
        # Python's parser bounds JSON nesting (about 1,000 levels); the kinds nest 6 deep.
        raise InputError(
            "not accepted: nested too deep", source, place or _too_deep_at(text)
        ) from None
    except ValueError as error:
        raise InputError(f"not valid JSON: {error}", source, place) from None


def _too_deep_at(text: str, limit: int = 500) -> str | None:
    """ "line L, column C" of the bracket that nests `limit` deep, scanning only that far."""
    depth, in_string, escaped, line, column = 0, False, False, 1, 0
    for char in text:
        column += 1
        if char == "\n":
            line, column = line + 1, 0
        elif in_string:
            if escaped:
                escaped = False
            elif char == "\\":
                escaped = True
            elif char == '"':
                in_string = False
        elif char == '"':
            in_string, escaped = True, False
        elif char in "[{":
            depth += 1
            if depth >= limit:
                return f"line {line}, column {column}"
        elif char in "]}":
            depth -= 1
    return None


def read_document(path: str | Path, kind: str) -> Document:
    """Read a file that must be of `kind`: exists, is text, parses, and says `kind: <kind>`."""
    path = Path(path)
    try:
        folder = path.is_dir()
    except (OSError, ValueError) as error:  # a name too long to look up, a NUL byte
        raise InputError(
            f"cannot be read ({getattr(error, 'strerror', None) or error})", source=str(path)
        ) from None
    if folder:  # before its suffix: `-f casebases` is a folder, not an unknown type
        raise InputError("is a folder, not a file", source=str(path))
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
        raise document.error(
            f"this is {_a(str(found))} '{found}' file, expected {_a(kind)} '{kind}' file", ("kind",)
        )
    return document


def _a(word: str) -> str:
    return "an" if word[:1].lower() in "aeiou" else "a"


def _shape(data: Any) -> str:
    if isinstance(data, list):
        return "a list"
    if isinstance(data, str):
        return "plain text"
    return f"a {type(data).__name__} value"
