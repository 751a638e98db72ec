"""Behavior adaptation explanation: Algorithm 1 of paper §4 and its selectFeedback variants.

`find_explanation` is Algorithm 1. Its `selectFeedback` is one of the selectors registered in
`SELECTORS` under the names used in files and on the command line:

- ``highest-count``: the FR with the largest cnt; its f.
- ``highest-group-count``: partition F by feedback type; the type with the largest Σ cnt.
- ``mean-group-count``: the same partition; the type with the largest mean cnt.
- ``random``: an FR of F uniformly at random; its f.
- ``baseline``: a feedback type uniformly at random from the scenario's, ignoring F (the
  paper's *Baseline*, named so as not to be confused with *Random*).

Every tie is broken uniformly at random with the generator passed in, and only a real tie
draws from it.

Beyond the paper, `find_explanation(..., fallback="nearest")` does not stop at an empty F:
it takes the FRs of the relationships nearest to R (`nearest_relationships`), for every
selector (docs/model.md, "when no FR has R").
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from trustcli.core.behavior import Behavior, relationship
from trustcli.core.feedback import FeedbackBase, FeedbackRelationship, FeedbackVocabulary

# The fallback's search is the base's own (`FeedbackBase.nearest`); named here too, where
# Algorithm 1 uses it.
from trustcli.core.feedback import nearest_relationships as nearest_relationships
from trustcli.core.feedback import relationship_distance as relationship_distance
from trustcli.core.registry import Registry
from trustcli.errors import InputError

SENTENCE = "I adapted my behavior because I think you were going to tell me to {feedback}"


@dataclass(frozen=True, slots=True)
class GroupScore:
    """One subset P_l of the partition of F by feedback type.

    Attributes:
        category: the feedback type shared by the subset.
        size: |P_l|, the number of feedback relationships in it.
        total: sum_l = Σ cnt over P_l.
    """

    category: str
    size: int
    total: int

    @property
    def mean(self) -> float:
        """μ_l = sum_l / |P_l|."""
        return self.total / self.size


@dataclass(frozen=True, slots=True)
class Selection:
    """What selectFeedback returned and why.

    Attributes:
        category: the feedback type of the expected feedback.
        feedback: the piece of feedback returned: f of the chosen FR for the selectors that
            choose a relationship; the type's canonical phrase for those that choose a type.
        chosen: the FR selected, or None when a type was selected.
        tied: how many options shared the winning score (1: no tie was broken).
        groups: the partition's scores, for the group selectors; empty otherwise.
    """

    category: str
    feedback: str
    chosen: FeedbackRelationship | None
    tied: int = 1
    groups: tuple[GroupScore, ...] = ()


Selector = Callable[
    [Sequence[FeedbackRelationship], FeedbackVocabulary, np.random.Generator], Selection | None
]

#: What a built-in selector chooses among: the tied best Selections for F and the vocabulary.
Options = Callable[[Sequence[FeedbackRelationship], FeedbackVocabulary], tuple[Selection, ...]]


SELECTORS: Registry[Selector] = Registry(
    "selector",
    """The selectFeedback variants by name (``highest-count``, ``highest-group-count``,
    ``mean-group-count``, ``random``, ``baseline``): each is called with the candidate set F
    (a sequence of FeedbackRelationship), the scenario's FeedbackVocabulary and a numpy
    Generator for ties, and returns a `Selection`, or None when it has nothing to choose
    from. Register your own with ``@SELECTORS.register(name)``, or name one as
    ``module:callable``.""",
)

#: What Algorithm 1 may do when no FR has R, by name: nothing (the paper), or the nearest.
FALLBACKS = ("nearest",)


def check_fallback(name: str | None) -> None:
    """InputError unless `name` is None (no fallback, the paper's) or one of `FALLBACKS`."""
    if name is not None and name not in FALLBACKS:
        raise InputError(f"unknown fallback '{name}' (known: {', '.join(FALLBACKS)})")


@dataclass(frozen=True, slots=True)
class Explanation:
    """The record of one run of Algorithm 1.

    Attributes:
        b_curr: the behavior adapted from.
        b_adapt: the behavior adapted to.
        relationship: R = relationship(B_curr, B_adapt).
        candidates: F, every FR with FR.R = R, in the base's order.
        selector: the selectFeedback variant's name.
        selection: what it chose, or None when F was empty (and the selector needs F): then
            there is no explanation.
        sentence: the explanation for the operator, or None with no selection.
        fallback: the fallback asked for (None: the paper's Algorithm 1).
        nearest: when the fallback was used (no FR had R), the relationships whose FRs were
            taken as F instead; empty otherwise.
    """

    b_curr: Behavior
    b_adapt: Behavior
    relationship: str
    candidates: tuple[FeedbackRelationship, ...]
    selector: str
    selection: Selection | None
    sentence: str | None
    fallback: str | None = None
    nearest: tuple[str, ...] = ()

    @property
    def expected_category(self) -> str | None:
        """The feedback type the agent expects, the unit the evaluation scores."""
        return None if self.selection is None else self.selection.category


def find_explanation(
    b_curr: Behavior,
    b_adapt: Behavior,
    feedback_base: FeedbackBase,
    selector: str,
    rng: np.random.Generator,
    fallback: str | None = None,
) -> Explanation:
    """Algorithm 1, findExplanation(B_curr, B_adapt): the feedback the operator would have given.

    Args:
        b_curr: the behavior before adaptation.
        b_adapt: the behavior case-based adaptation chose.
        feedback_base: the FRs to explain with.
        selector: the name of a selectFeedback variant in `SELECTORS`.
        rng: draws for ties (and for ``random``/``baseline``).
        fallback: None for the paper's algorithm; ``"nearest"``: when no FR has R, F is the
            FRs of the nearest relationships of the base (`nearest_relationships`), in the
            base's order.

    Returns:
        The record: R, the candidate set F, the selection, and the sentence. An empty F gives
        a record with no selection and no sentence, not an error.
    """
    select_feedback = SELECTORS.get(selector)
    # Line 1: F ← ∅.  Lines 3–5: F ← F ∪ {FR ∈ FeedbackBase | FR.R = R}, looked up in the
    # base's index, which yields what the scan of lines 3–4 would, in the same order.
    r = relationship(b_curr, b_adapt)  # line 2
    candidates = feedback_base.with_relationship(r)
    nearest: tuple[str, ...] = ()
    check_fallback(fallback)
    if fallback is not None and not candidates:
        nearest, candidates = feedback_base.nearest(r)
    vocabulary = feedback_base.vocabulary
    selection = select_feedback(candidates, vocabulary, rng)  # line 6
    sentence = None if selection is None else _sentence(vocabulary, selection.category)
    return Explanation(
        b_curr, b_adapt, r, candidates, selector, selection, sentence, fallback, nearest
    )


def _sentence(vocabulary: FeedbackVocabulary, category: str) -> str:
    """The explanation for the operator naming `category`'s canonical phrase, made once per
    vocabulary and type (an evaluation explains thousands of adaptations with a few)."""
    return _kept(
        ("sentence", category, id(vocabulary)),
        (vocabulary,),
        lambda: SENTENCE.format(feedback=vocabulary.category(category).phrase),
    )


# ---- the selectors -----------------------------------------------------------------------
#
# Each built-in selector is the same two steps: its options, the Selections that share the
# best score (a function of F and the vocabulary alone), then one of them uniformly at
# random (`_pick`: a lone option draws nothing). F is a tuple the base keeps for each R, and
# an evaluation asks the same few hundred of them again and again, so a selector's options
# are made once per (selector, F, vocabulary) and kept (`_options`): what is kept is made
# of frozen records, and it is found again only for these very objects.

#: Up to how many selectors' options and vocabularies' sentences are kept.
_KEPT = 4096
_MADE: dict[tuple, tuple[tuple, object]] = {}


def _kept(key: tuple, owners: tuple, make: Callable[[], object]):
    """`make()`, kept under `key`, which holds the ids of `owners`. The entry holds the owners
    too, so while it is kept no other object can have their ids: a key found is always
    these very objects'."""
    kept = _MADE.get(key)
    if kept is None:
        if len(_MADE) >= _KEPT:
            _MADE.clear()
        kept = _MADE[key] = (owners, make())
    return kept[1]


def _options(name: str, candidates: Sequence[FeedbackRelationship],
             vocabulary: FeedbackVocabulary,
             make: Options) -> tuple[Selection, ...]:  # fmt: skip
    """`make(candidates, vocabulary)`, the tied best Selections of selector `name`, kept
    for a tuple F (a list may change, so its options are made every time)."""
    if type(candidates) is not tuple:
        return make(candidates, vocabulary)
    return _kept(
        (name, id(candidates), id(vocabulary)),
        (candidates, vocabulary),
        lambda: make(candidates, vocabulary),
    )


def _pick(options: Sequence, rng: np.random.Generator):
    """One of the tied options, uniformly; a lone option draws nothing from the generator."""
    return options[0] if len(options) == 1 else options[int(rng.integers(len(options)))]


def _by_relationship(frs: Sequence[FeedbackRelationship]) -> tuple[Selection, ...]:
    """One Selection per FR of `frs`, each saying how many were tied."""
    return tuple(Selection(fr.category, fr.feedback, fr, len(frs)) for fr in frs)


def _selector(name: str, options: Options, *, needs_f: bool = True) -> Selector:
    """The selector `name`, registered: one of `options(F, vocabulary)` uniformly at random
    (kept per F, `_options`), or None for an empty F when it `needs_f`. Its docstring is
    its options'."""

    def select(candidates, vocabulary, rng):
        if needs_f and not candidates:
            return None
        # A selector that ignores F keeps its options under the one empty tuple.
        return _pick(_options(name, candidates if needs_f else (), vocabulary, options), rng)

    select.__name__ = select.__qualname__ = name.replace("-", "_")
    select.__doc__ = options.__doc__
    return SELECTORS.register(name)(select)


def _highest_count(candidates, vocabulary):
    """The FR_i with FR_i.cnt ≥ FR_j.cnt for every FR_j ∈ F; ties uniformly at random."""
    best = max(fr.count for fr in candidates)
    return _by_relationship([fr for fr in candidates if fr.count == best])


def _partition(candidates: Sequence[FeedbackRelationship]) -> tuple[GroupScore, ...]:
    """F split into one subset per feedback type, in order of first appearance."""
    groups: dict[str, list[int]] = {}  # type → [|P_l|, sum_l]
    for fr in candidates:
        group = groups.get(fr.category)
        if group is None:
            groups[fr.category] = [1, fr.count]
        else:
            group[0] += 1
            group[1] += fr.count
    return tuple(GroupScore(c, size, total) for c, (size, total) in groups.items())


def _best_groups(candidates, vocabulary, score: Callable[[GroupScore], float]):
    """A Selection per subset of the partition with the best `score`, each with the scores."""
    groups = _partition(candidates)
    scores = [score(g) for g in groups]
    best = max(scores)
    tied = [g for g, s in zip(groups, scores, strict=True) if s == best]
    return tuple(
        Selection(g.category, vocabulary.category(g.category).phrase, None, len(tied), groups)
        for g in tied
    )


def _highest_group_count(candidates, vocabulary):
    """The feedback type whose subset has the largest sum_l = Σ cnt; ties uniformly."""
    return _best_groups(candidates, vocabulary, lambda g: g.total)


def _mean_group_count(candidates, vocabulary):
    """The feedback type whose subset has the largest μ_l = sum_l / |P_l|; ties uniformly."""
    # Equal rationals divide to the same double, so float means tie exactly when they should.
    return _best_groups(candidates, vocabulary, lambda g: g.mean)


def _every_relationship(candidates, vocabulary):
    """One FR of F uniformly at random; its f."""
    return _by_relationship(candidates)


def _every_type(candidates, vocabulary):
    """A feedback type uniformly at random from the scenario's, whatever F holds."""
    categories = vocabulary.categories
    return tuple(Selection(c.name, c.phrase, None, len(categories)) for c in categories)


highest_count = _selector("highest-count", _highest_count)
highest_group_count = _selector("highest-group-count", _highest_group_count)
mean_group_count = _selector("mean-group-count", _mean_group_count)
random_relationship = _selector("random", _every_relationship)
baseline = _selector("baseline", _every_type, needs_f=False)
