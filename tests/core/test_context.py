"""The context-aware explanation: feedback cases retrieved by (B_curr, B_adapt)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.conftest import make_scenario
from trustcli.core.context import (
    FeedbackCase,
    FeedbackCaseBase,
    _scaled,
    explain_in_context,
)
from trustcli.errors import InputError

SMALL = make_scenario([5, 3], categories=3)
B = lambda a, b: SMALL.space.parse_inline(f"c0={a},c1={b}")


def cases(*entries):
    return FeedbackCaseBase(
        SMALL.vocabulary,
        [FeedbackCase(f"do {c}", c, B(*at), B(*final)) for c, at, final in entries],
    )


# Two cases near (B(0,0) → B(4,2)), three far from it.
BASE = cases(
    ("k0", (0, 0), (4, 2)),
    ("k0", (1, 0), (4, 2)),
    ("k1", (4, 2), (0, 0)),
    ("k1", (4, 1), (0, 0)),
    ("k1", (3, 2), (0, 1)),
)


def test_similarity_is_the_mean_of_the_two_behavior_similarities():
    sims = BASE.similarities(B(0, 0), B(4, 2))
    assert sims[0] == pytest.approx(1.0)
    # B_at (1,0) against (0,0): 1 − (1/4 + 0)/2; B_final equal.
    assert sims[1] == pytest.approx(0.5 * ((1 - 0.125) + 1.0))
    assert sims[2] == pytest.approx(0.0)
    assert np.all((sims >= 0) & (sims <= 1))


def test_the_k_nearest_vote():
    rng = np.random.default_rng(0)
    near = explain_in_context(B(0, 0), B(4, 2), BASE, 2, rng)
    assert near.neighbours == (0, 1) and near.expected_category == "k0"
    everything = explain_in_context(B(0, 0), B(4, 2), BASE, 5, rng)
    assert everything.expected_category == "k1"  # three k1 cases outvote two k0
    assert [(v.category, v.cases) for v in everything.votes] == [("k1", 3), ("k0", 2)]


def test_cases_tied_at_the_kth_are_all_kept_and_a_tied_vote_goes_to_similarity():
    base = cases(("k0", (2, 1), (2, 1)), ("k1", (0, 1), (2, 1)), ("k2", (4, 1), (2, 1)))
    e = explain_in_context(B(2, 1), B(2, 1), base, 2, np.random.default_rng(0))
    assert sorted(e.neighbours) == [0, 1, 2]  # cases 1 and 2 tie at the 2nd place
    assert e.expected_category == "k0"  # one case each: the most similar wins
    tied = explain_in_context(
        B(2, 1),
        B(2, 1),
        cases(*[(c, (0, 1), (2, 1)) for c in ("k1",)], ("k2", (4, 1), (2, 1))),
        2,
        np.random.default_rng(0),
    )
    assert tied.tied == 2 and tied.expected_category in {"k1", "k2"}


def test_no_cases_no_explanation_and_k_below_one_is_refused():
    empty = FeedbackCaseBase(SMALL.vocabulary, [])
    assert (
        explain_in_context(B(0, 0), B(1, 1), empty, 3, np.random.default_rng(0)).expected_category
        is None
    )
    with pytest.raises(InputError, match="k must be at least 1"):
        explain_in_context(B(0, 0), B(1, 1), BASE, 0, np.random.default_rng(0))


@settings(max_examples=60)
@given(
    entries=st.lists(
        st.tuples(
            st.sampled_from(["k0", "k1", "k2"]),
            st.tuples(st.integers(0, 4), st.integers(0, 2)),
            st.tuples(st.integers(0, 4), st.integers(0, 2)),
        ),
        min_size=1,
        max_size=30,
    ),
    k=st.integers(1, 8),
    curr=st.tuples(st.integers(0, 4), st.integers(0, 2)),
    adapt=st.tuples(st.integers(0, 4), st.integers(0, 2)),
)
def test_the_neighbours_are_those_of_a_full_stable_sort_and_kept_similarities_are_fresh(
    entries, k, curr, adapt
):
    """The k nearest (found by a partial sort) are every case at least as similar as the
    k-th of a full stable sort, in its order; similarities (kept once computed) are the
    formula's, the first time and when asked again."""
    base = cases(*entries)
    sims = base.similarities(B(*curr), B(*adapt))
    # the formula itself, for each half
    at = np.array([_scaled(c.b_at) for c in base.cases])
    final = np.array([_scaled(c.b_final) for c in base.cases])
    fresh = 0.5 * (
        (1.0 - np.abs(at - _scaled(B(*curr))).mean(axis=1))
        + (1.0 - np.abs(final - _scaled(B(*adapt))).mean(axis=1))
    )
    assert sims.tobytes() == fresh.tobytes()
    assert base.similarities(B(*curr), B(*adapt)).tobytes() == sims.tobytes()
    order = np.argsort(-sims, kind="stable")
    kth = sims[order[min(k, len(order)) - 1]]
    expected = tuple(int(i) for i in order[sims[order] >= kth])
    found = explain_in_context(B(*curr), B(*adapt), base, k, np.random.default_rng(0))
    assert found.neighbours == expected
