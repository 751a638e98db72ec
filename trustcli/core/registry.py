"""Pluggable parts by name: the name used in YAML and on the command line."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Generic, TypeVar

from trustcli.errors import InputError

T = TypeVar("T")


class Registry(Generic[T]):
    """Named implementations of one kind of part (selectors, operators, planners, …).

    Examples:
        >>> greeters = Registry("greeter")
        >>> @greeters.register("plain")
        ... def hello(): return "hello"
        >>> greeters.get("plain")()
        'hello'
        >>> greeters.get("fancy")
        Traceback (most recent call last):
        ...
        trustcli.errors.InputError: unknown greeter 'fancy' (known: plain)
    """

    def __init__(self, kind: str):
        self.kind = kind
        self._parts: dict[str, T] = {}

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
            raise InputError(
                f"unknown {self.kind} '{name}' (known: {', '.join(self._parts)})"
            ) from None

    def names(self) -> tuple[str, ...]:
        return tuple(self._parts)

    def __contains__(self, name: object) -> bool:
        return name in self._parts

    def __iter__(self) -> Iterator[str]:
        return iter(self._parts)
