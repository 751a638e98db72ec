"""The feedback model of paper §3: feedback categories, FR = ⟨f, R, cnt⟩ and the feedback base.

The feedback f of a relationship is the phrase the operator used ("speed up"); the phrase's
category ("speed") is its *feedback type*. Two synonyms are two feedback relationships, and
the group selectors of Algorithm 1 pool them by type (docs/model.md, "feedback and its type").
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from trustcli.core.behavior import SAME, SYMBOLS, Behavior
from trustcli.errors import InputError

if TYPE_CHECKING:
    from trustcli.core.scenario import Scenario

_RELATIONSHIP = re.compile(r"[<>=]+")


@dataclass(frozen=True, slots=True)
class FeedbackCategory:
    """One feedback type with the phrases operators use for it.

    Attributes:
        name: the type's name in files ("speed", "false-positive").
        phrase: the canonical phrase, an instruction that completes the explanation sentence
            "... you were going to tell me to <phrase>".
        synonyms: the other phrases operators say for it ("speed up", "hurry up").
    """

    name: str
    phrase: str
    synonyms: tuple[str, ...] = ()

    @property
    def phrases(self) -> tuple[str, ...]:
        return (self.phrase, *self.synonyms)


@dataclass(frozen=True, slots=True)
class FeedbackVocabulary:
    """The scenario's feedback categories and the phrase → category map they define."""

    categories: tuple[FeedbackCategory, ...]
    _by_name: dict[str, FeedbackCategory] = field(init=False, repr=False, compare=False)
    _by_phrase: dict[str, FeedbackCategory] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not self.categories:
            raise InputError("a scenario needs at least one feedback category")
        by_name: dict[str, FeedbackCategory] = {}
        by_phrase: dict[str, FeedbackCategory] = {}
        for i, category in enumerate(self.categories):
            if category.name in by_name:
                raise InputError(f"feedback category '{category.name}' is listed twice", loc=(i,))
            by_name[category.name] = category
            for phrase in category.phrases:
                other = by_phrase.setdefault(phrase, category)
                if other is not category or category.phrases.count(phrase) > 1:
                    raise InputError(
                        f"the phrase '{phrase}' is given twice (in '{other.name}')", loc=(i,)
                    )
        object.__setattr__(self, "_by_name", by_name)
        object.__setattr__(self, "_by_phrase", by_phrase)

    @property
    def names(self) -> tuple[str, ...]:
        """The feedback categories' names, in the vocabulary's order."""
        return tuple(c.name for c in self.categories)

    def category(self, name: str) -> FeedbackCategory:
        """The category named `name`.

        Raises:
            InputError: no category has that name (the message lists those that do).
        """
        try:
            return self._by_name[name]
        except (KeyError, TypeError):
            raise InputError(
                f"unknown feedback category '{name}' (the categories are {', '.join(self.names)})"
            ) from None

    def check_phrase(self, category: str, phrase: str) -> FeedbackCategory:
        """The category `category`, when `phrase` is one of its phrases (canonical or
        synonym); InputError otherwise."""
        found = self.category(category)
        if phrase not in found.phrases:
            raise InputError(
                f"'{phrase}' is not a phrase of category '{category}'"
                f" ({', '.join(repr(p) for p in found.phrases)})"
            )
        return found

    def category_of(self, phrase: str) -> FeedbackCategory:
        """The category whose canonical phrase or synonym `phrase` is."""
        try:
            return self._by_phrase[phrase]
        except (KeyError, TypeError):
            raise InputError(f"'{phrase}' is not a phrase of any feedback category") from None


@dataclass(frozen=True, slots=True)
class FeedbackRelationship:
    """FR = ⟨f, R, cnt⟩: feedback f was followed by a change of behavior R, cnt times.

    Attributes:
        feedback: f, the phrase the operator used.
        category: the feedback type of f.
        relationship: R, one symbol of {<, >, =} per component in the space's order.
        count: cnt ≥ 1.
    """

    feedback: str
    category: str
    relationship: str
    count: int


class FeedbackBase:
    """A set of feedback relationships over one list of components.

    Candidate lookup (`with_relationship`) goes through an index keyed by relationship, so
    Algorithm 1 costs one dictionary lookup instead of a scan of the base. The index keeps
    the base's order within each key, so the candidates (and therefore every tie broken by a
    given generator) are exactly those of the scan in `scan`.

    Args:
        components: the component names the relationships are written over, in order.
        vocabulary: the feedback categories the base may use.
        relationships: the FRs; (f, R) may appear once.

    Raises:
        InputError: a malformed relationship, an all-'=' relationship (no adaptation
            produces one), a count below 1, an unknown category, a phrase of another category,
            or a repeated (f, R). Its `loc` is (index,) or (index, field).
    """

    __slots__ = ("_index", "_near", "components", "relationships", "vocabulary")

    def __init__(
        self,
        components: Sequence[str],
        vocabulary: FeedbackVocabulary,
        relationships: Iterable[FeedbackRelationship],
    ):
        self.components = tuple(components)
        self.vocabulary = vocabulary
        self.relationships = tuple(relationships)
        self._index = self._build_index()
        self._near: dict[str, tuple[tuple[str, ...], tuple[FeedbackRelationship, ...]]] = {}

    def _build_index(self) -> dict[str, tuple[FeedbackRelationship, ...]]:
        frs = self.relationships
        # Whole-base checks run at C speed on sets; only when one fails are the entries
        # checked one by one, to name the first bad one.
        relationships = {fr.relationship for fr in frs}
        n = len(self.components)
        allowed = {(c.name, p) for c in self.vocabulary.categories for p in c.phrases}
        if (
            {len(r) for r in relationships} - {n}
            or not set("".join(relationships)) <= SYMBOLS
            or SAME * n in relationships
            or not {(fr.category, fr.feedback) for fr in frs} <= allowed
            or not all(type(fr.count) is int and fr.count >= 1 for fr in frs)
        ):
            for i, fr in enumerate(frs):
                self._check_entry(i, fr)
        index: dict[str, list[FeedbackRelationship]] = {}
        for fr in frs:
            index.setdefault(fr.relationship, []).append(fr)
        for group in index.values():
            if len(group) > 1 and len({fr.feedback for fr in group}) < len(group):
                self._raise_repeated()
        return {r: tuple(group) for r, group in index.items()}

    def _check_entry(self, i: int, fr: FeedbackRelationship) -> None:
        """InputError, located at entry `i`, if `fr` cannot be part of this base."""
        n = len(self.components)
        r = fr.relationship
        if len(r) != n or not _RELATIONSHIP.fullmatch(r):
            raise InputError(
                f"'{r}' is not a relationship: one of <, >, = for each of the {n}"
                f" components {', '.join(self.components)}",
                loc=(i, "relationship"),
            )
        if r == SAME * n:
            raise InputError(
                "a relationship in which nothing changed is never an adaptation",
                loc=(i, "relationship"),
            )
        if type(fr.count) is not int or fr.count < 1:
            raise InputError(f"count must be a whole number ≥ 1, not {fr.count}", loc=(i, "count"))
        try:
            self.vocabulary.category(fr.category)
        except InputError as error:
            raise error.under(i, "category") from None
        try:
            self.vocabulary.check_phrase(fr.category, fr.feedback)
        except InputError as error:
            raise error.under(i, "feedback") from None

    def _raise_repeated(self) -> None:
        seen: dict[tuple[str, str], int] = {}
        for i, fr in enumerate(self.relationships):
            first = seen.setdefault((fr.feedback, fr.relationship), i)
            if first != i:
                raise InputError(
                    f"feedback '{fr.feedback}' with relationship '{fr.relationship}' is listed"
                    f" twice (first as entry {first})",
                    loc=(i,),
                )

    def with_relationship(self, r: str) -> tuple[FeedbackRelationship, ...]:
        """Every FR with FR.R = r, in the base's order (Algorithm 1, lines 3–5)."""
        return self._index.get(r, ())

    def nearest(self, r: str) -> tuple[tuple[str, ...], tuple[FeedbackRelationship, ...]]:
        """The relationships of the base nearest to r (`nearest_relationships`) and every FR
        with one of them, in the base's order: what Algorithm 1's ``nearest`` fallback takes
        as F when no FR has R. Found once per r and kept (up to _KEPT_NEAREST): the search
        reads the whole base, which never changes."""
        found = self._near.get(r)
        if found is None:
            if len(self._near) >= _KEPT_NEAREST:
                self._near.clear()
            near = nearest_relationships(r, self)
            wanted = set(near)
            found = (near, tuple(fr for fr in self.relationships if fr.relationship in wanted))
            self._near[r] = found
        return found

    def scan(self, r: str) -> list[FeedbackRelationship]:
        """Algorithm 1's literal scan, kept to check the index against."""
        return [fr for fr in self.relationships if fr.relationship == r]

    def __len__(self) -> int:
        return len(self.relationships)

    def __iter__(self) -> Iterator[FeedbackRelationship]:
        return iter(self.relationships)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, FeedbackBase):
            return NotImplemented
        return (self.components, self.vocabulary, self.relationships) == (
            other.components,
            other.vocabulary,
            other.relationships,
        )

    __hash__ = None  # type: ignore[assignment]

    def counts(self) -> dict[tuple[str, str, str], int]:
        """{(feedback, category, relationship): cnt}, in the base's order."""
        return {(fr.feedback, fr.category, fr.relationship): fr.count for fr in self}

    @classmethod
    def from_counts(
        cls,
        components: Sequence[str],
        vocabulary: FeedbackVocabulary,
        counts: Mapping[tuple[str, str, str], int],
    ) -> FeedbackBase:
        """A base from {(feedback, category, relationship): cnt}, ordered by count, then f, R."""
        ordered = sorted(counts.items(), key=lambda item: (-item[1], item[0]))
        return cls(
            components,
            vocabulary,
            (FeedbackRelationship(f, category, r, cnt) for (f, category, r), cnt in ordered),
        )

    @classmethod
    def learned(
        cls,
        observations: Iterable[tuple[str, str, Behavior, Behavior]],
        scenario: Scenario,
    ) -> FeedbackBase:
        """The base learned from sessions' feedback (`learn_feedback`: each observation is
        (f, its category, B at the feedback, the session's B_final)), over the scenario's
        components and feedback vocabulary: what `trust learn-feedback` writes.

        Examples:
            >>> from trustcli.core.behavior import BehaviorSpace, ModifiableComponent
            >>> from trustcli.core.scenario import Scenario
            >>> world = Scenario("lane", BehaviorSpace((ModifiableComponent("speed", (1.0, 2.0)),)),
            ...                  FeedbackVocabulary((FeedbackCategory("speed", "go faster"),)))
            >>> slow, fast = (world.space.behavior({"speed": v}) for v in (1.0, 2.0))
            >>> [(fr.feedback, fr.relationship, fr.count)
            ...  for fr in FeedbackBase.learned([("go faster", "speed", slow, fast)] * 2, world)]
            [('go faster', '<', 2)]
        """
        counts = learn_feedback(observations)
        return cls.from_counts(scenario.space.names, scenario.vocabulary, counts)

    def merge(self, other: FeedbackBase) -> FeedbackBase:
        """The union of two bases over the same components; counts of a shared (f, R) add."""
        if other.components != self.components:
            raise InputError(
                f"cannot merge feedback bases over different components"
                f" ({', '.join(self.components)} and {', '.join(other.components)})"
            )
        counts = self.counts()
        for key, cnt in other.counts().items():
            counts[key] = counts.get(key, 0) + cnt
        return FeedbackBase.from_counts(self.components, self.vocabulary, counts)


def learn_feedback(
    observations: Iterable[tuple[str, str, Behavior, Behavior]],
) -> dict[tuple[str, str, str], int]:
    """Feedback relationships learned from sessions (paper §3, its ref. [2]).

    Each observation is (f, its category, B at the feedback, B_final of the session): the
    operator said f while the agent behaved as B, and the session went on to find B_final
    trustworthy. cnt(f, relationship(B, B_final)) counts them; a relationship in which
    nothing changed says nothing about what f asks for, and is dropped.

    Returns:
        {(f, category, R): cnt}, ready for `FeedbackBase.from_counts`.
    """
    from trustcli.core.behavior import relationship

    counts: dict[tuple[str, str, str], int] = {}
    for phrase, category, at_feedback, final in observations:
        r = relationship(at_feedback, final)
        if set(r) == {SAME}:
            continue
        key = (phrase, category, r)
        counts[key] = counts.get(key, 0) + 1
    return counts


#: Relationships whose nearest a feedback base keeps found [count].
_KEPT_NEAREST = 4096
#: Each symbol of a relationship as a sign, for `relationship_distance`.
_SIGN = {"<": 1, "=": 0, ">": -1}


def relationship_distance(a: str, b: str) -> int:
    """The distance of two relationships over the per-component signs: Σ |s_a − s_b| with
    '<' = +1, '=' = 0, '>' = −1, so '<' and '=' differ by 1 and '<' and '>' by 2.

    Examples:
        >>> relationship_distance("<=>", "<=>"), relationship_distance("<=>", "==>")
        (0, 1)
        >>> relationship_distance("<==", ">==")
        2
    """
    return sum(abs(_SIGN[x] - _SIGN[y]) for x, y in zip(a, b, strict=True))


def nearest_relationships(r: str, feedback_base: FeedbackBase) -> tuple[str, ...]:
    """The relationships of the base nearest to r (`relationship_distance`): every one at the
    smallest distance (ties all kept), in the order they first appear in the base."""
    present = dict.fromkeys(fr.relationship for fr in feedback_base)
    if not present:
        return ()
    distance = {other: relationship_distance(r, other) for other in present}
    best = min(distance.values())
    return tuple(other for other in present if distance[other] == best)
