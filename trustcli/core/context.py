"""A context-aware explanation: feedback cases retrieved by the behaviors, not by R alone.

Beyond the paper. Algorithm 1 sees an adaptation only through R = relationship(B_curr,
B_adapt), so no explanation built on it can do better than the best single type per R (the
evaluation's `ceiling`). A *feedback case* keeps what a feedback base forgets: the behavior
the feedback was given under and the behavior the session then found trustworthy,
⟨f, B_at, B_final⟩ (the session logs hold both; `learn_feedback` reduces each to
cnt(f, relationship(B_at, B_final))). `explain_in_context` retrieves the k cases most similar
to the adaptation and returns the type most of them carry.

Similarity of an adaptation (B_curr, B_adapt) to a case (B_at, B_final):

    sim = ½ · (sim_B(B_curr, B_at) + sim_B(B_adapt, B_final)),
    sim_B(x, y) = mean over components of 1 − |position(x_i) − position(y_i)| / (|M_i| − 1),

the behavior term of the project's evaluated-pair similarity (docs/model.md), in [0, 1].
The k nearest are every case at least as similar as the k-th most similar (cases tied with
it are all kept). Their vote: the type carried by the most of them; a tie goes to the type
with the larger summed similarity, and a tie in that uniformly at random.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from trustcli.core.behavior import Behavior
from trustcli.core.feedback import FeedbackVocabulary
from trustcli.errors import InputError


@dataclass(frozen=True, slots=True)
class FeedbackCase:
    """⟨f, B_at, B_final⟩: feedback f of `category` given under B_at, in a session that went
    on to find B_final trustworthy."""

    feedback: str
    category: str
    b_at: Behavior
    b_final: Behavior


@dataclass(frozen=True, slots=True)
class ContextVote:
    """One type's share of the k nearest cases."""

    category: str
    cases: int
    similarity: float


@dataclass(frozen=True, slots=True)
class ContextExplanation:
    """The record of one context-aware explanation.

    Attributes:
        k: the number of nearest cases asked for.
        neighbours: the indices of the cases retrieved (more than k when tied at the k-th),
            most similar first.
        similarities: their similarities, in the same order.
        votes: each type among them, most cases first.
        expected_category: the type chosen, or None with no cases at all.
        tied: how many types tied for the vote (1: no tie broken).
    """

    k: int
    neighbours: tuple[int, ...]
    similarities: tuple[float, ...]
    votes: tuple[ContextVote, ...]
    expected_category: str | None
    tied: int = 1


class FeedbackCaseBase:
    """Feedback cases with their behaviors as scaled positions, for vectorised retrieval.

    Args:
        vocabulary: the scenario's feedback categories (each case's category must be one).
        cases: the feedback cases, all over one behavior space.
    """

    __slots__ = ("_at", "_final", "_terms", "cases", "categories", "vocabulary")

    def __init__(self, vocabulary: FeedbackVocabulary, cases: Iterable[FeedbackCase]):
        self.vocabulary = vocabulary
        self.cases = tuple(cases)
        for i, case in enumerate(self.cases):
            try:
                vocabulary.category(case.category)
            except InputError as error:
                raise error.under(i, "category") from None
        self.categories = tuple(c.category for c in self.cases)
        self._at = _positions([c.b_at for c in self.cases])
        self._final = _positions([c.b_final for c in self.cases])
        self._terms: dict[tuple, tuple[object, np.ndarray]] = {}

    def __len__(self) -> int:
        return len(self.cases)

    def similarities(self, b_curr: Behavior, b_adapt: Behavior) -> np.ndarray:
        """sim of (b_curr, b_adapt) to every case, in the base's order."""
        return 0.5 * (self._term(self._at, b_curr) + self._term(self._final, b_adapt))

    def _term(self, positions: np.ndarray, b: Behavior) -> np.ndarray:
        """sim_B of `b` to the behavior of every case at `positions` (their B_at or their
        B_final), computed once per behavior and kept (up to _KEPT_TERMS): an evaluation
        explains thousands of adaptations from and to the same few hundred behaviors, and
        the kept array is the very one computing it again would give."""
        key = (id(positions), b.indices, id(b.space))
        kept = self._terms.get(key)
        if kept is not None and kept[0] is b.space:
            return kept[1]
        if len(self._terms) >= _KEPT_TERMS:
            self._terms.clear()
        term = 1.0 - np.abs(positions - _scaled(b)).mean(axis=1)
        term.flags.writeable = False  # shared by every call that asks for it
        self._terms[key] = (b.space, term)
        return term


#: sim_B arrays a feedback case base keeps [count]: every behavior of the paper's space
#: twice (B_at and B_final), a few MB for its 850 cases.
_KEPT_TERMS = 4096


def _positions(behaviors: Sequence[Behavior]) -> np.ndarray:
    """One row of scaled positions per behavior (no rows for none)."""
    return np.array([_scaled(b) for b in behaviors]) if behaviors else np.zeros((0, 0))


def _scaled(b: Behavior) -> np.ndarray:
    """Each component's value position scaled to [0, 1] (0 for a one-value component)."""
    sizes = np.array([len(c.values) for c in b.space.components], dtype=float)
    return np.asarray(b.indices, dtype=float) / np.maximum(sizes - 1.0, 1.0)


def explain_in_context(
    b_curr: Behavior,
    b_adapt: Behavior,
    cases: FeedbackCaseBase,
    k: int,
    rng: np.random.Generator,
) -> ContextExplanation:
    """The feedback type most of the k feedback cases nearest to (b_curr, b_adapt) carry.

    Examples:
        >>> from trustcli.core import BehaviorSpace, ModifiableComponent
        >>> from trustcli.core import FeedbackCategory, FeedbackVocabulary
        >>> space = BehaviorSpace([ModifiableComponent("speed", (1.0, 2.0, 3.0))])
        >>> vocabulary = FeedbackVocabulary((FeedbackCategory("speed", "go faster"),
        ...                                  FeedbackCategory("safety", "be careful")))
        >>> b = lambda v: space.behavior({"speed": v})
        >>> base = FeedbackCaseBase(vocabulary, [
        ...     FeedbackCase("go faster", "speed", b(1.0), b(3.0)),
        ...     FeedbackCase("be careful", "safety", b(3.0), b(1.0))])
        >>> explain_in_context(b(1.0), b(2.0), base, 1, np.random.default_rng(0)).expected_category
        'speed'
    """
    if k < 1:
        raise InputError(f"k must be at least 1, not {k}")
    if not len(cases):
        return ContextExplanation(k, (), (), (), None)
    sims = cases.similarities(b_curr, b_adapt)
    # The k-th largest similarity by a partial sort; then every case at least as similar,
    # most similar first and ties in the base's order (a stable sort of those few only).
    kth = -np.partition(-sims, min(k, len(sims)) - 1)[min(k, len(sims)) - 1]
    chosen = np.flatnonzero(sims >= kth)
    chosen = chosen[np.argsort(-sims[chosen], kind="stable")]
    neighbours, similarities = chosen.tolist(), sims[chosen].tolist()
    counts: dict[str, int] = {}
    totals: dict[str, float] = {}
    for i, sim in zip(neighbours, similarities):
        category = cases.categories[i]
        counts[category] = counts.get(category, 0) + 1
        totals[category] = totals.get(category, 0.0) + sim
    votes = sorted(
        (ContextVote(c, counts[c], totals[c]) for c in counts),
        key=lambda v: (-v.cases, -v.similarity),
    )
    best = (votes[0].cases, votes[0].similarity)
    tied: Sequence[ContextVote] = [v for v in votes if (v.cases, v.similarity) == best]
    pick = tied[0] if len(tied) == 1 else tied[int(rng.integers(len(tied)))]
    return ContextExplanation(
        k,
        tuple(neighbours),
        tuple(similarities),
        tuple(votes),
        pick.category,
        len(tied),
    )
