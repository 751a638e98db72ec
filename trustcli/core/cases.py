"""Case-based behavior adaptation (paper §2, its ref. [1]): evaluated pairs, cases, retrieval.

An evaluated pair E = ⟨B, t⟩ is a behavior found untrustworthy and the time t it took to
reach τ_U. A case C = ⟨E_past, B_final⟩ is the search path of one session (its untrustworthy
behaviors) and the trustworthy behavior it ended with. To adapt, the agent retrieves the
case whose E_past is most like its own and proposes that case's B_final, never a behavior it
has already evaluated; with no usable case it falls back to a search (`SEARCHES`).

Similarity (DESIGN.md §3): for two evaluated pairs,

    sim(E_i, E_j) = mean_c (1 − |pos_c(B_i) − pos_c(B_j)|) × (1 − w + w · time_term),
    time_term     = 1 − |t_i − t_j| / max(t_i, t_j),

where pos_c is a value's position in its set scaled to [0, 1] and w the weight of the time
term (1 by default: the plain product). For two sets, each pair of the agent's E_past takes
its best match in the case's E_past, and the best matches are averaged.

Retrieval is vectorised over every evaluated pair of every case at once (numpy), so a base of
100,000 cases answers in milliseconds (bench figure retrieval_ms_100k).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from trustcli.core.behavior import Behavior, BehaviorSpace
from trustcli.core.registry import Registry
from trustcli.errors import InputError


@dataclass(frozen=True, slots=True)
class EvaluatedPair:
    """E = ⟨B, t⟩: a behavior found untrustworthy, and how long that took.

    Attributes:
        behavior: B.
        time_s: t, simulated seconds spent under B until Trust_B reached τ_U.
        commands: how many commands that took (logged beside t).
    """

    behavior: Behavior
    time_s: float
    commands: int = 0


@dataclass(frozen=True, slots=True)
class Case:
    """C = ⟨E_past, B_final⟩, with where it came from.

    Attributes:
        past: E_past, the untrustworthy behaviors on the session's search path, in order.
        final: B_final, the trustworthy behavior the session ended with.
        operator: the operator of the session that made it (provenance; not used to match).
    """

    past: tuple[EvaluatedPair, ...]
    final: Behavior
    operator: str | None = None

    @classmethod
    def of_session(
        cls, past: Sequence[EvaluatedPair], final: Behavior | None, operator: str | None = None
    ) -> Case | None:
        """The case a session makes: ⟨E_past, B_final⟩ when it ended with a trustworthy
        behavior after adapting at least once; None when it found none, or trusted its
        first behavior (an empty E_past: nothing to retrieve it by)."""
        if final is None or not past:
            return None
        return cls(tuple(past), final, operator)


def pair_similarity(a: EvaluatedPair, b: EvaluatedPair, time_weight: float = 1.0) -> float:
    """sim(E_a, E_b) in [0, 1]; 1 for equal behaviors and times.

    Examples:
        >>> from trustcli.core.behavior import ModifiableComponent
        >>> space = BehaviorSpace((ModifiableComponent("speed", (1.0, 2.0, 3.0)),))
        >>> fast, slow = space.parse_inline("speed=3.0"), space.parse_inline("speed=1.0")
        >>> pair_similarity(EvaluatedPair(fast, 10.0), EvaluatedPair(fast, 10.0))
        1.0
        >>> pair_similarity(EvaluatedPair(fast, 10.0), EvaluatedPair(slow, 5.0))
        0.0
    """
    space = a.behavior.space
    scale = np.array([max(len(c.values) - 1, 1) for c in space.components], dtype=float)
    gap = np.abs(np.array(a.behavior.indices) - np.array(b.behavior.indices)) / scale
    behavior_term = float(np.mean(1.0 - gap))
    return behavior_term * float(_time_factor(a.time_s, b.time_s, time_weight))


def _time_factor(ta, tb, weight):
    """1 − w + w · (1 − |t_a − t_b| / max(t_a, t_b)); 1 when both times are 0."""
    ta, tb = np.asarray(ta, float), np.asarray(tb, float)
    longest = np.maximum(ta, tb)
    term = 1.0 - np.abs(ta - tb) / np.where(longest > 0, longest, 1.0)
    return 1.0 - weight + weight * term


def set_similarity(
    current: Sequence[EvaluatedPair], past: Sequence[EvaluatedPair], time_weight: float = 1.0
) -> float:
    """The similarity of two E_past sets: each current pair's best match, averaged."""
    if not current or not past:
        return 0.0
    return float(np.mean([max(pair_similarity(e, p, time_weight) for p in past) for e in current]))


@dataclass(frozen=True, slots=True)
class RankedCase:
    """One case as retrieval weighed it.

    Attributes:
        index: the case's position in the base.
        similarity: the set similarity of its E_past to the agent's.
        per_pair: for each of the agent's evaluated pairs, its best match's similarity.
        per_component: for each of the agent's pairs, the best match's per-component terms
            1 − |Δpos| (component → value).
        usable: False when the case's B_final was already evaluated in this session.
    """

    index: int
    similarity: float
    per_pair: tuple[float, ...]
    per_component: tuple[dict[str, float], ...]
    usable: bool


@dataclass(frozen=True, slots=True)
class Retrieval:
    """The record of one adaptation: what was weighed, what was used, what is proposed.

    Attributes:
        ranked: the best cases, most similar first (at most `top` of them).
        used: the case whose B_final is proposed, or None when retrieval fell back.
        proposed: the next behavior.
        fallback: the name of the search used when no case was usable, else None.
        tied: how many usable cases shared the best similarity (1: no tie was broken).
        considered: how many cases the base holds.
    """

    ranked: tuple[RankedCase, ...]
    used: RankedCase | None
    proposed: Behavior
    fallback: str | None
    tied: int
    considered: int


Search = Callable[[BehaviorSpace, set[tuple[int, ...]], np.random.Generator], Behavior]

#: How a learning session adapts (`trustcli.sim.session.learn_case_base`): by the fallback
#: search alone (the paper's "Patrol Random": the cases of a search that knows no cases yet)
#: or with the cases learned so far.
LEARNING = ("search", "case-base")

SEARCHES: Registry[Search] = Registry(
    "search",
    """The fallback searches by name (`SessionSettings.fallback`): each is called with the
    behavior space, the behaviors already evaluated (as index tuples) and a generator, and
    returns a behavior not yet evaluated.""",
)


@SEARCHES.register("random-unevaluated")
def random_unevaluated(space, evaluated, rng):
    """A behavior drawn uniformly from those not yet evaluated in this session."""
    if len(evaluated) >= space.size:
        raise InputError("every behavior of the space has been evaluated")
    while True:
        candidate = space.random_behavior(rng)
        if candidate.indices not in evaluated:
            return candidate


class CaseBase:
    """Cases over one behavior space, packed for vectorised retrieval.

    Args:
        space: the behavior space every case's behaviors belong to.
        cases: the cases, in order.
    """

    __slots__ = (
        "_columns",
        "_final_codes",
        "_owner",
        "_positions",
        "_scale",
        "_starts",
        "_strides",
        "_times",
        "cases",
        "space",
    )

    def __init__(self, space: BehaviorSpace, cases: Iterable[Case]):
        self.space = space
        self.cases = tuple(cases)
        scale = np.array([max(len(c.values) - 1, 1) for c in space.components], dtype=float)
        pairs = [(k, e) for k, case in enumerate(self.cases) for e in case.past]
        n = len(space.components)
        self._scale = scale
        self._positions = (
            np.array([e.behavior.indices for _, e in pairs], dtype=float).reshape(-1, n) / scale
        )
        self._columns = np.ascontiguousarray(self._positions.T)  # (n, P): a component's row
        self._times = np.array([e.time_s for _, e in pairs], dtype=float)
        self._owner = np.array([k for k, _ in pairs], dtype=np.int64)
        # Pairs are stored case by case, so each case's pairs start at a known offset.
        counts = np.array([len(case.past) for case in self.cases], dtype=np.int64)
        self._starts = np.concatenate([[0], np.cumsum(counts)[:-1]]) if len(counts) else counts
        # Each behavior as one integer (mixed radix over the value sets), so "already
        # evaluated?" is one vectorised membership test.
        sizes = [len(c.values) for c in space.components]
        self._strides = np.cumprod([1, *sizes[:0:-1]])[::-1].astype(np.int64)
        finals = np.array([case.final.indices for case in self.cases], dtype=np.int64)
        self._final_codes = finals.reshape(-1, n) @ self._strides
        if (counts == 0).any():
            raise InputError(
                "a case needs at least one evaluated pair in its E_past",
                loc=(int(np.argmax(counts == 0)), "past"),
            )

    def __len__(self) -> int:
        return len(self.cases)

    def __iter__(self):
        return iter(self.cases)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, CaseBase):
            return NotImplemented
        return self.space == other.space and self.cases == other.cases

    __hash__ = None  # type: ignore[assignment]

    def add(self, case: Case) -> CaseBase:
        """A new base with `case` appended."""
        return CaseBase(self.space, (*self.cases, case))

    def similarities(
        self, current: Sequence[EvaluatedPair], time_weight: float = 1.0
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every case's set similarity (C,), every (current pair, stored pair) similarity
        (k, P), and each current pair's best match in each case (k, C)."""
        mine = np.array([e.behavior.indices for e in current], dtype=float) / self._scale  # (k, n)
        my_times = np.array([e.time_s for e in current], dtype=float)  # (k,)
        # Σ_c |Δpos_c|, one component at a time in the space's order: no (k, P, n) temporary.
        columns, n = self._columns, mine.shape[1]
        gap = np.abs(mine[:, 0, None] - columns[0])
        for c in range(1, n):
            gap += np.abs(mine[:, c, None] - columns[c])
        behavior_term = 1.0 - gap / n
        pair_sim = behavior_term * _time_factor(
            my_times[:, None], self._times[None, :], time_weight
        )  # (k, P)
        best = np.maximum.reduceat(pair_sim, self._starts, axis=1)  # (k, C)
        # The mean over the agent's pairs, as `best.mean(axis=0)` takes it (numpy's sum, then
        # one division), without its wrapper's cost.
        return np.add.reduce(best, axis=0) / len(current), pair_sim, best

    def retrieve(
        self,
        current: Sequence[EvaluatedPair],
        evaluated: Iterable[Behavior],
        rng: np.random.Generator,
        *,
        time_weight: float = 1.0,
        fallback: str = "random-unevaluated",
        top: int = 10,
    ) -> Retrieval:
        """The next behavior for an agent whose E_past is `current`.

        The most similar case whose B_final is not among `evaluated` is used (ties broken
        uniformly with `rng`); without one, the `fallback` search proposes a behavior.

        Raises:
            InputError: `current` is empty (there is nothing to adapt from), or an unknown
                fallback.
        """
        search = SEARCHES.get(fallback)
        if not current:
            raise InputError("adaptation needs at least one evaluated pair")
        seen = {b.indices for b in evaluated} | {e.behavior.indices for e in current}
        if len(self) == 0:
            proposed = search(self.space, seen, rng)
            return Retrieval((), None, proposed, fallback, 0, 0)
        scores, pair_sim, best_sim = self.similarities(current, time_weight)
        # One comparison per behavior seen (a session sees at most max_behaviors of them):
        # cheaper than a membership test's sort for any base.
        strides = self._strides.tolist()
        usable = np.ones(len(self.cases), dtype=bool)
        for indices in sorted(seen):
            usable &= self._final_codes != sum(i * s for i, s in zip(indices, strides))
        ranked = self._top(top, scores, pair_sim, best_sim, usable, current)
        if not usable.any():
            proposed = search(self.space, seen, rng)
            return Retrieval(ranked, None, proposed, fallback, 0, len(self))
        best = scores[usable].max()
        tied = np.flatnonzero(usable & (scores == best))
        k = int(tied[0] if len(tied) == 1 else tied[int(rng.integers(len(tied)))])
        used = self._ranked(k, scores, pair_sim, best_sim, usable, current)
        return Retrieval(ranked, used, self.cases[k].final, None, len(tied), len(self))

    def _top(self, top, scores, pair_sim, best_sim, usable, current) -> tuple[RankedCase, ...]:
        """The `top` cases by similarity (none for 0), ties in base order: a partial sort,
        then a full one."""
        if top <= 0:
            return ()
        head = min(top, len(scores))
        candidates = (
            np.argpartition(-scores, head - 1)[:head]
            if head < len(scores)
            else np.arange(len(scores))
        )
        cutoff = scores[candidates].min()
        candidates = np.flatnonzero(scores >= cutoff)
        order = candidates[np.lexsort((candidates, -scores[candidates]))][:top]
        return tuple(
            self._ranked(int(k), scores, pair_sim, best_sim, usable, current) for k in order
        )

    def _ranked(self, k, scores, pair_sim, best_sim, usable, current) -> RankedCase:
        names = self.space.names
        start = int(self._starts[k])
        stop = start + len(self.cases[k].past)
        per_component = []
        for row in range(len(current)):
            pair = start + int(pair_sim[row, start:stop].argmax())  # its best match
            mine = np.array(current[row].behavior.indices, dtype=float) / self._scale
            terms = (1.0 - np.abs(mine - self._positions[pair])).tolist()
            per_component.append({n: round(v, 6) for n, v in zip(names, terms)})
        return RankedCase(
            index=k,
            similarity=float(scores[k]),
            per_pair=tuple(best_sim[:, k].tolist()),
            per_component=tuple(per_component),
            usable=bool(usable[k]),
        )
