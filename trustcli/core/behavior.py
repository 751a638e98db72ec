"""Modifiable components, behaviors, and the relationship between two behaviors (paper §2–3).

A behavior B = ⟨m_1, …, m_n⟩ holds one value m_i per modifiable component i, taken from that
component's ordered set M_i. Nothing here knows which components exist: they come from the
scenario file, so a space of seven components works exactly like the paper's four.

A behavior is stored as the index of each value in its set. The paper's relationship only
asks whether a value rose, fell or stayed, and in an ordered set that is the sign of the
index difference, so indices are all the core ever compares.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from trustcli.errors import InputError

#: The relationship symbols of the paper, O = {<, >, =}: '<' when the value rose from B_i to
#: B_j, '>' when it fell, '=' when unchanged.
ROSE, FELL, SAME = "<", ">", "="
SYMBOLS = frozenset((ROSE, FELL, SAME))

Value = float | int | str


def format_value(value: Value) -> str:
    """A value as a person writes it: 1.0 stays "1.0", 2 stays "2", strings are bare."""
    return str(value)


@dataclass(frozen=True, slots=True)
class ModifiableComponent:
    """One modifiable component i with its ordered set of possible values M_i.

    Attributes:
        name: the component's name as written in files and inline behaviors ("speed").
        values: M_i, in ascending order. Numbers must increase strictly, so that "the value
            rose" and "the index rose" agree; strings (algorithms, maps) are ordered as listed.
        unit: the values' unit, for people ("m/s"); empty when they have none.
        description: one line on what the component controls.
    """

    name: str
    values: tuple[Value, ...]
    unit: str = ""
    description: str = ""
    _index: dict[Value, int] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not self.values:
            raise InputError(f"component '{self.name}' has no values", loc=("values",))
        numeric = [not isinstance(v, str) for v in self.values]
        if any(numeric) and not all(numeric):
            raise InputError(
                f"component '{self.name}' mixes numbers and names in its values", loc=("values",)
            )
        if all(numeric) and any(b <= a for a, b in zip(self.values, self.values[1:])):
            raise InputError(
                f"the values of component '{self.name}' must increase strictly", loc=("values",)
            )
        index = {value: i for i, value in enumerate(self.values)}
        if len(index) != len(self.values):
            raise InputError(f"component '{self.name}' lists a value twice", loc=("values",))
        object.__setattr__(self, "_index", index)

    @property
    def numeric(self) -> bool:
        return not isinstance(self.values[0], str)

    def index(self, value: Value) -> int:
        """The position of `value` in M_i; InputError when it is not one of them."""
        try:
            return self._index[value]
        except (KeyError, TypeError):
            raise InputError(
                f"{format_value(value)!s} is not one of its values ({self.describe_values()})",
                loc=(self.name,),
            ) from None

    def parse(self, text: str) -> Value:
        """A value from its written form ("1.0" → 1.0 for a numeric component)."""
        text = text.strip()
        if not self.numeric:
            return text
        try:
            return float(text)
        except ValueError:
            raise InputError(
                f"'{text}' is not a number (one of {self.describe_values()})", loc=(self.name,)
            ) from None

    def coerce(self, value: Value) -> Value:
        """A value read from a file: a number written as a string ("1.0") becomes a number."""
        return self.parse(value) if isinstance(value, str) and self.numeric else value

    def describe_values(self) -> str:
        """M_i shortened for an error message: "0.5, 1.0, …, 10.0"."""
        shown = [format_value(v) for v in self.values]
        if len(shown) > 6:
            shown = [*shown[:2], "…", shown[-1]]
        return ", ".join(shown)


@dataclass(frozen=True, slots=True)
class BehaviorSpace:
    """The set of all behaviors: the product of the components' value sets.

    Examples:
        >>> space = BehaviorSpace((ModifiableComponent("speed", (0.5, 1.0, 1.5)),
        ...                        ModifiableComponent("padding", (0.1, 0.2))))
        >>> b = space.parse_inline("speed=1.0,padding=0.2")
        >>> b.as_dict()
        {'speed': 1.0, 'padding': 0.2}
        >>> str(b)
        'speed=1.0,padding=0.2'
    """

    components: tuple[ModifiableComponent, ...]
    _position: dict[str, int] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not self.components:
            raise InputError("a behavior space needs at least one modifiable component")
        position = {c.name: i for i, c in enumerate(self.components)}
        if len(position) != len(self.components):
            names = [c.name for c in self.components]
            twice = sorted({n for n in names if names.count(n) > 1})
            raise InputError(f"component {twice[0]!r} is listed twice")
        object.__setattr__(self, "_position", position)

    @property
    def names(self) -> tuple[str, ...]:
        """The components' names, in the space's order (the order of a behavior's values)."""
        return tuple(c.name for c in self.components)

    @property
    def size(self) -> int:
        """|B|, the number of distinct behaviors."""
        return int(np.prod([len(c.values) for c in self.components], dtype=object))

    def component(self, name: str) -> ModifiableComponent:
        """The component named `name`.

        Raises:
            InputError: no component has that name (the message lists those that do).
        """
        try:
            return self.components[self._position[name]]
        except KeyError:
            raise InputError(
                f"unknown component '{name}' (the components are {', '.join(self.names)})",
                loc=(name,),
            ) from None

    def behavior(self, values: Mapping[str, Value]) -> Behavior:
        """The behavior with these values; every component is required, no other allowed."""
        for name in values:
            self.component(name)
        missing = [name for name in self.names if name not in values]
        if missing:
            raise InputError(f"missing component{'s' * (len(missing) > 1)} {', '.join(missing)}")
        return Behavior(self, tuple(c.index(c.coerce(values[c.name])) for c in self.components))

    def parse_inline(self, text: str) -> Behavior:
        """A behavior from "speed=1.0,padding=0.5,…" (the scenario's component names)."""
        values: dict[str, Value] = {}
        for item in filter(None, (part.strip() for part in text.split(","))):
            name, sep, written = item.partition("=")
            name = name.strip()
            if not sep or not name:
                raise InputError(f"'{item}' is not of the form component=value")
            if name in values:
                raise InputError(f"component '{name}' is given twice", loc=(name,))
            values[name] = self.component(name).parse(written)
        return self.behavior(values)

    def from_indices(self, indices: Sequence[int]) -> Behavior:
        """The behavior whose value for component i is M_i[indices[i]]."""
        indices = tuple(int(i) for i in indices)
        if len(indices) != len(self.components) or any(
            not 0 <= i < len(c.values) for i, c in zip(indices, self.components)
        ):
            raise InputError(f"{indices} are not value indices of this space")
        return Behavior(self, indices)

    def random_behavior(self, rng: np.random.Generator) -> Behavior:
        """A behavior drawn uniformly: each component's value uniformly from M_i (§5.2)."""
        return Behavior(self, tuple(int(rng.integers(len(c.values))) for c in self.components))


@dataclass(frozen=True, slots=True, eq=False)
class Behavior:
    """B = ⟨m_1, …, m_n⟩, held as the index of each m_i in M_i.

    Build one through its space (`BehaviorSpace.behavior`, `.parse_inline`), which checks
    every value; this constructor trusts its arguments. Two behaviors are equal when their
    spaces have the same components and they pick the same values.
    """

    space: BehaviorSpace = field(repr=False)
    indices: tuple[int, ...]

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Behavior):
            return NotImplemented
        return self.indices == other.indices and (
            self.space is other.space or self.space == other.space
        )

    def __hash__(self) -> int:
        return hash(self.indices)

    @property
    def values(self) -> tuple[Value, ...]:
        return tuple(c.values[i] for c, i in zip(self.space.components, self.indices))

    def as_dict(self) -> dict[str, Value]:
        """{component name: value}, in the space's order (as files and logs write it)."""
        return dict(zip(self.space.names, self.values))

    def __str__(self) -> str:
        return ",".join(f"{n}={format_value(v)}" for n, v in zip(self.space.names, self.values))

    def __repr__(self) -> str:
        """The values, as a person reads them; the indices are how the core stores them.

        Examples:
            >>> space = BehaviorSpace((ModifiableComponent("speed", (0.5, 1.0)),
            ...                        ModifiableComponent("planner", ("grid", "rrt"))))
            >>> space.parse_inline("speed=1.0,planner=rrt")
            Behavior(speed=1.0, planner='rrt')
        """
        values = ", ".join(f"{n}={v!r}" for n, v in zip(self.space.names, self.values))
        return f"Behavior({values})"


def relationship(b_i: Behavior, b_j: Behavior) -> str:
    """R_ij: per component, '<' if its value rose from B_i to B_j, '>' if it fell, '=' if not.

    The relationship is written as one symbol per component, in the space's order, so it is a
    plain string that hashes fast and reads like the paper's tuple without the brackets.

    Examples:
        >>> space = BehaviorSpace((ModifiableComponent("speed", (1.0, 5.0)),
        ...                        ModifiableComponent("padding", (0.5, 1.0))))
        >>> relationship(space.parse_inline("speed=1.0,padding=0.5"),
        ...              space.parse_inline("speed=5.0,padding=0.5"))
        '<='
    """
    if b_i.space is not b_j.space and b_i.space.names != b_j.space.names:
        raise InputError("the two behaviors are of different behavior spaces")
    return "".join(
        [ROSE if j > i else FELL if j < i else SAME for i, j in zip(b_i.indices, b_j.indices)]
    )


def mirror(r: str) -> str:
    """relationship(B_j, B_i) from relationship(B_i, B_j): every '<' becomes '>' and back."""
    return r.translate(_MIRROR)


_MIRROR = str.maketrans({ROSE: FELL, FELL: ROSE})


def relationship_dict(r: str, names: Sequence[str]) -> dict[str, str]:
    """R as {component: symbol}, for records people read."""
    return dict(zip(names, r))
