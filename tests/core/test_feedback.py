from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from tests.conftest import make_scenario
from trustcli.core import FeedbackBase, FeedbackRelationship
from trustcli.errors import InputError

SMALL = make_scenario([3, 3, 2], categories=3)
NAMES = SMALL.space.names
PHRASES = [(c.name, p) for c in SMALL.vocabulary.categories for p in c.phrases]
RELATIONSHIPS = st.text(alphabet="<>=", min_size=3, max_size=3).filter(lambda r: r != "===")


@st.composite
def feedback_bases(draw, max_size=30):
    keys = draw(
        st.lists(
            st.tuples(st.sampled_from(PHRASES), RELATIONSHIPS),
            max_size=max_size,
            unique_by=lambda k: (k[0][1], k[1]),
        )
    )
    return FeedbackBase(
        NAMES,
        SMALL.vocabulary,
        [FeedbackRelationship(p, c, r, draw(st.integers(1, 9))) for (c, p), r in keys],
    )


@given(feedback_bases(), RELATIONSHIPS)
def test_index_finds_what_the_scan_finds_in_the_same_order(base, r):
    assert list(base.with_relationship(r)) == base.scan(r)


def fr(r="<==", count=1, category="k0", feedback="do k0"):
    return FeedbackRelationship(feedback, category, r, count)


@pytest.mark.parametrize(
    ("entry", "message", "loc"),
    [
        (fr(r="<="), "is not a relationship", (0, "relationship")),
        (fr(r="<x="), "is not a relationship", (0, "relationship")),
        (fr(r="==="), "nothing changed", (0, "relationship")),
        (fr(count=0), "count must be a whole number ≥ 1", (0, "count")),
        (fr(count=-3), "count must be a whole number ≥ 1", (0, "count")),
        (fr(category="k9"), "unknown feedback category 'k9'", (0, "category")),
        (fr(feedback="do k1"), "is not a phrase of category 'k0'", (0, "feedback")),
    ],
)
def test_bad_feedback_relationships_are_refused_with_their_place(entry, message, loc):
    with pytest.raises(InputError, match=message) as caught:
        FeedbackBase(NAMES, SMALL.vocabulary, [entry])
    assert caught.value.loc == loc


def test_a_repeated_feedback_and_relationship_is_refused():
    with pytest.raises(InputError, match="listed twice") as caught:
        FeedbackBase(NAMES, SMALL.vocabulary, [fr(), fr(r="=<="), fr(count=4)])
    assert caught.value.loc == (2,)


def test_synonyms_of_one_relationship_are_separate_relationships():
    base = FeedbackBase(NAMES, SMALL.vocabulary, [fr(), fr(feedback="k0 please")])
    assert len(base.with_relationship("<==")) == 2


@given(feedback_bases(), feedback_bases())
def test_merge_adds_counts(a, b):
    merged = a.merge(b)
    for key in {**a.counts(), **b.counts()}:
        assert merged.counts()[key] == a.counts().get(key, 0) + b.counts().get(key, 0)
    assert len(merged) == len({**a.counts(), **b.counts()})


def test_merge_refuses_other_components():
    other = make_scenario([2, 2])
    with pytest.raises(InputError, match="different components"):
        FeedbackBase(NAMES, SMALL.vocabulary, []).merge(
            FeedbackBase(other.space.names, other.vocabulary, [])
        )
