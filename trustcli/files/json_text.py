"""Indented JSON text, the same characters as `json.dumps(data, indent=…)` writes, made
mostly by the C encoder.

The standard library encodes with C only when `indent` is None; indented, it walks every
value in Python generators: 40 ms for the paper protocol's results.json (660 KB), against
16 ms unindented and 25 ms here. Here only the containers that hold other containers are
walked in Python. A container of scalars alone (most of a results file: each repetition's
figures, each interval) goes to the C encoder whole, with the item separator carrying the
newline and indentation of its depth.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from functools import cache
from json.encoder import c_make_encoder, encode_basestring, encode_basestring_ascii
from typing import Any

_INFINITY = float("inf")


def dumps_indented(data: Any, indent: int, *, ensure_ascii: bool = True) -> str:
    """`json.dumps(data, indent=indent, ensure_ascii=ensure_ascii)`, character for character
    (keys in their order, NaN and ±Infinity as the standard library writes them)."""
    return _Indenter(" " * indent, ensure_ascii).encode(data, "\n")


@cache
def _scalars_encoder(separator: str, ensure_ascii: bool) -> Callable[[Any], str]:
    """The C encoder writing a container of scalars with `separator` between its items: its
    text differs from the indented one only after the opening bracket and before the closing
    one.

    `json.JSONEncoder.encode` makes a new C encoder at every call, which cost more than
    encoding a results file's five-figure dicts; this one is made once per depth."""
    encoder = json.JSONEncoder(separators=(separator, ": "), ensure_ascii=ensure_ascii)
    if c_make_encoder is None:  # an interpreter without json's C accelerator
        return encoder.encode
    make = c_make_encoder(
        None,  # no check for circular references: a container of scalars holds none
        encoder.default,
        encode_basestring_ascii if ensure_ascii else encode_basestring,
        None,
        ": ",
        separator,
        False,  # sort_keys
        False,  # skipkeys
        True,  # allow_nan
    )
    return lambda value: "".join(make(value, 0))


#: The types a container of scalars alone holds. Exact types, so that the test is one C loop
#: (`_all_scalars`); a subclass (an IntEnum, a numpy float64) only sends its container the
#: slower way, which writes it as the encoders do.
_SCALAR_TYPES = frozenset({str, int, float, bool, type(None)})
_is_scalar_type = _SCALAR_TYPES.__contains__


def _all_scalars(values) -> bool:
    return all(map(_is_scalar_type, map(type, values)))


def _float_text(key: float) -> str:
    """A float as the encoders write it, value or key."""
    if key != key:
        return "NaN"
    if key == _INFINITY:
        return "Infinity"
    if key == -_INFINITY:
        return "-Infinity"
    return float.__repr__(key)


def _key_text(key: Any) -> str:
    """A key as the encoders turn it into a string (json.encoder's `_iterencode_dict`)."""
    if isinstance(key, str):
        return key
    if isinstance(key, float):
        return _float_text(key)
    if key is True:
        return "true"
    if key is False:
        return "false"
    if key is None:
        return "null"
    if isinstance(key, int):
        return int.__repr__(key)
    raise TypeError(f"keys must be str, int, float, bool or None, not {key.__class__.__name__}")


class _Indenter:
    def __init__(self, step: str, ensure_ascii: bool):
        self.step = step
        self.ensure_ascii = ensure_ascii
        self.string = encode_basestring_ascii if ensure_ascii else encode_basestring
        self.markers: set[int] = set()
        # A scalar beside containers, by its exact type, as the encoders write it.
        self.scalars: dict[type, Callable[[Any], str]] = {
            str: self.string,
            float: _float_text,
            int: int.__repr__,
            bool: lambda flag: "true" if flag else "false",
            type(None): lambda _: "null",
        }

    def encode(self, value: Any, newline: str) -> str:
        """`value` as it is written at the depth whose line break and indentation is
        `newline`."""
        scalar = self.scalars.get(type(value))
        if scalar is not None:
            return scalar(value)
        if not isinstance(value, dict | list | tuple):
            # A number, None, or what the encoder refuses with its own TypeError.
            return _scalars_encoder(",", self.ensure_ascii)(value)
        if not value:
            return "{}" if isinstance(value, dict) else "[]"
        inner = newline + self.step
        children = value.values() if isinstance(value, dict) else value
        if _all_scalars(children):
            text = _scalars_encoder("," + inner, self.ensure_ascii)(value)
            return text[0] + inner + text[1:-1] + newline + text[-1]
        if id(value) in self.markers:
            raise ValueError("Circular reference detected")
        self.markers.add(id(value))
        if isinstance(value, dict):
            parts = [
                self.string(_key_text(key)) + ": " + self.encode(child, inner)
                for key, child in value.items()
            ]
            opening, closing = "{", "}"
        else:
            parts = [self.encode(child, inner) for child in value]
            opening, closing = "[", "]"
        self.markers.discard(id(value))
        return opening + inner + ("," + inner).join(parts) + newline + closing
