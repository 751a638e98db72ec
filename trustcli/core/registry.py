"""Pluggable parts by name: the name used in YAML and on the command line.

A name of the form `module:callable` (as cbrkit and uvicorn take them) names a part of the
user's own: the module is imported (the current folder is searched too), the attribute is
registered under that name, and from then on it is a part like the shipped ones.
"""

from __future__ import annotations

import contextvars
import importlib
import os
import sys
from collections.abc import Callable, Iterator
from typing import Any, Generic, TypeVar

from trustcli.errors import InputError

T = TypeVar("T")

#: Whether a `module:callable` named inside a file (an experiment's selectors, operators or
#: weighting) may be imported, which runs that module's code. Python callers load the files
#: they choose, so it is True for them; the command line sets it False unless given
#: --allow-code, so a shared experiment file cannot run code nobody asked for.
FILE_CODE_ALLOWED: contextvars.ContextVar[bool] = contextvars.ContextVar(
    "file_code_allowed", default=True
)


def check_file_code(name: object) -> None:
    """InputError when `name`, read from a file, is a `module:callable` of the user's own
    (not trustcli's) and FILE_CODE_ALLOWED is off."""
    if not isinstance(name, str) or ":" not in name or FILE_CODE_ALLOWED.get():
        return
    module = name.partition(":")[0]
    if module == "trustcli" or module.startswith("trustcli."):
        return
    raise InputError(
        f"names code of your own ('{name}'), which importing would run: allow it with"
        " `trust --allow-code …`"
    )


class Registry(Generic[T]):
    """Named implementations of one kind of part (selectors, operators, planners, …).

    Examples:
        >>> greeters = Registry("greeter")
        >>> @greeters.register("plain")
        ... def hello(): return "hello"
        >>> greeters.get("plain")()
        'hello'
        >>> greeters.get("fancy")  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        trustcli.errors.InputError: unknown greeter 'fancy' (known: plain, or module:callable...)
    """

    def __init__(self, kind: str, doc: str | None = None):
        """A registry of parts of `kind` (the word its errors use), described by `doc`
        (the registry's own docstring: what a part is given and returns)."""
        self.kind = kind
        self._parts: dict[str, T] = {}
        if doc is not None:
            self.__doc__ = doc

    def register(self, name: str) -> Callable[[T], T]:
        """Decorator: make `part` available under `name`."""

        def add(part: T) -> T:
            if name in self._parts:
                raise ValueError(f"a {self.kind} named '{name}' is registered already")
            self._parts[name] = part
            return part

        return add

    def get(self, name: str) -> T:
        try:
            return self._parts[name]
        except (KeyError, TypeError):
            pass
        if isinstance(name, str) and ":" in name:
            part = import_part(name, self.kind)
            self._parts[name] = part
            return part
        raise InputError(
            f"unknown {self.kind} '{name}' (known: {', '.join(self._parts)},"
            " or module:callable for one of your own)"
        )

    def names(self) -> tuple[str, ...]:
        return tuple(self._parts)

    def __contains__(self, name: object) -> bool:
        """Whether `name` is registered, or names an importable part of the user's own."""
        if name in self._parts:
            return True
        if isinstance(name, str) and ":" in name:
            try:
                self.get(name)
            except InputError:
                return False
            return True
        return False

    def __iter__(self) -> Iterator[str]:
        return iter(self._parts)


def import_part(reference: str, kind: str) -> Any:
    """The callable named by `module:attribute` (the attribute may be dotted).

    Raises:
        InputError: the module cannot be imported or has no such attribute.
    """
    module_name, _, attribute = reference.partition(":")
    if not module_name or not attribute:
        raise InputError(f"'{reference}' is not of the form module:callable")
    here = os.getcwd()
    if here not in sys.path:
        sys.path.append(here)  # as `python -m` would: a module beside the user's files
    try:
        target: Any = importlib.import_module(module_name)
    except Exception as error:
        raise InputError(
            f"cannot import the {kind} '{reference}' ({type(error).__name__}: {error})"
        ) from None
    for step in attribute.split("."):
        try:
            target = getattr(target, step)
        except AttributeError:
            raise InputError(
                f"cannot import the {kind} '{reference}': module '{module_name}' has no"
                f" '{attribute}'"
            ) from None
    if not callable(target):
        raise InputError(f"the {kind} '{reference}' is not callable")
    return target
