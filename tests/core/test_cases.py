from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.conftest import make_scenario
from trustcli.core.cases import Case, CaseBase, EvaluatedPair, pair_similarity, set_similarity
from trustcli.errors import InputError

SPACE = make_scenario([4, 3, 5]).space


@st.composite
def behaviors(draw):
    return SPACE.from_indices([draw(st.integers(0, len(c.values) - 1)) for c in SPACE.components])


pairs = st.builds(EvaluatedPair, behaviors(), st.floats(0, 500, allow_nan=False), st.integers(0, 9))


@given(pairs, pairs, st.floats(0, 1))
def test_pair_similarity_is_in_0_1_symmetric_and_1_for_itself(a, b, w):
    s = pair_similarity(a, b, w)
    assert 0.0 <= s <= 1.0
    assert s == pytest.approx(pair_similarity(b, a, w))
    assert pair_similarity(a, a, w) == pytest.approx(1.0)


@given(st.lists(pairs, min_size=1, max_size=4), st.lists(pairs, min_size=1, max_size=4))
def test_set_similarity_is_in_0_1_and_1_for_itself(xs, ys):
    assert 0.0 <= set_similarity(xs, ys) <= 1.0
    assert set_similarity(xs, xs) == pytest.approx(1.0)


cases = st.builds(Case, st.lists(pairs, min_size=1, max_size=3).map(tuple), behaviors())


@settings(max_examples=80)
@given(
    st.lists(cases, min_size=1, max_size=12),
    st.lists(pairs, min_size=1, max_size=3),
    st.integers(0, 2**32 - 1),
)
def test_vectorised_retrieval_picks_a_most_similar_unevaluated_case(base_cases, current, seed):
    base = CaseBase(SPACE, base_cases)
    retrieval = base.retrieve(current, [], np.random.default_rng(seed))
    seen = {e.behavior for e in current}
    scores = [set_similarity(current, c.past) for c in base_cases]
    usable = [k for k, c in enumerate(base_cases) if c.final not in seen]
    if not usable:
        assert retrieval.fallback == "random-unevaluated" and retrieval.used is None
        assert retrieval.proposed not in seen
        return
    best = max(scores[k] for k in usable)
    assert retrieval.used.similarity == pytest.approx(best)
    assert retrieval.used.index in usable
    assert scores[retrieval.used.index] == pytest.approx(best)
    assert retrieval.proposed == base_cases[retrieval.used.index].final
    ranked = [r.similarity for r in retrieval.ranked]
    assert ranked == sorted(ranked, reverse=True)


def test_an_evaluated_behavior_is_never_proposed_again():
    a, b = SPACE.from_indices([0, 0, 0]), SPACE.from_indices([3, 2, 4])
    e = EvaluatedPair(a, 10.0)
    base = CaseBase(SPACE, [Case((e,), b), Case((EvaluatedPair(b, 90.0),), a)])
    retrieval = base.retrieve([e], [b], np.random.default_rng(0))
    assert retrieval.fallback == "random-unevaluated"
    assert retrieval.proposed not in (a, b)
    assert [r.usable for r in retrieval.ranked] == [False, False]


def test_an_empty_base_falls_back_and_says_so():
    retrieval = CaseBase(SPACE, ()).retrieve(
        [EvaluatedPair(SPACE.from_indices([1, 1, 1]), 5.0)], [], np.random.default_rng(0)
    )
    assert retrieval.used is None and retrieval.fallback == "random-unevaluated"
    assert retrieval.ranked == () and retrieval.considered == 0


def test_ties_are_broken_uniformly():
    e = EvaluatedPair(SPACE.from_indices([0, 0, 0]), 10.0)
    finals = [SPACE.from_indices([k, 1, 1]) for k in (1, 2, 3)]
    base = CaseBase(SPACE, [Case((e,), f) for f in finals])
    rng = np.random.default_rng(4)
    counts = np.bincount([base.retrieve([e], [], rng).used.index for _ in range(900)], minlength=3)
    assert all(abs(c - 300) < 75 for c in counts), counts


def test_per_component_similarities_are_reported():
    e = EvaluatedPair(SPACE.from_indices([0, 0, 0]), 10.0)
    base = CaseBase(
        SPACE,
        [
            Case(
                (EvaluatedPair(SPACE.from_indices([3, 0, 2]), 10.0),), SPACE.from_indices([1, 1, 1])
            )
        ],
    )
    used = base.retrieve([e], [], np.random.default_rng(0)).used
    assert used.per_component == ({"c0": 0.0, "c1": 1.0, "c2": 0.5},)
    assert used.similarity == pytest.approx(0.5)


def test_adaptation_needs_an_evaluated_pair():
    with pytest.raises(InputError, match="at least one evaluated pair"):
        CaseBase(SPACE, ()).retrieve([], [], np.random.default_rng(0))
