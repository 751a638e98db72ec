from __future__ import annotations

from collections import Counter

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.conftest import make_scenario
from tests.core.test_feedback import feedback_bases
from trustcli.core import (
    SELECTORS,
    SENTENCE,
    FeedbackBase,
    FeedbackRelationship,
    find_explanation,
    relationship,
)
from trustcli.core.explanation import _partition
from trustcli.errors import InputError

SMALL = make_scenario([3, 3, 2], categories=3)
SPACE = SMALL.space
B_CURR = SPACE.parse_inline("c0=0,c1=1,c2=0")
B_ADAPT = SPACE.parse_inline("c0=2,c1=1,c2=1")  # R = '<=<'
R = relationship(B_CURR, B_ADAPT)


def base_of(*entries):
    return FeedbackBase(
        SPACE.names,
        SMALL.vocabulary,
        [FeedbackRelationship(f, c, r, n) for f, c, r, n in entries],
    )


# For R: k0 has one FR of cnt 4; k1 two synonyms of cnt 3 and 2; k2 one of cnt 1.
DISAGREE = base_of(
    ("do k0", "k0", R, 4),
    ("do k1", "k1", R, 3),
    ("k1 please", "k1", R, 2),
    ("do k2", "k2", R, 1),
    ("do k2", "k2", "<==", 9),
)


def explain(base, selector, seed=0):
    return find_explanation(B_CURR, B_ADAPT, base, selector, np.random.default_rng(seed))


@pytest.mark.parametrize(
    ("selector", "category"),
    [("highest-count", "k0"), ("highest-group-count", "k1"), ("mean-group-count", "k0")],
)
def test_each_count_selector_gives_its_known_answer(selector, category):
    e = explain(DISAGREE, selector)
    assert e.relationship == R == "<=<"
    assert [fr.count for fr in e.candidates] == [4, 3, 2, 1]
    assert e.expected_category == category
    assert e.selection.tied == 1
    assert e.sentence == SENTENCE.format(feedback=f"do {category}")


def test_group_selectors_report_the_partition():
    groups = explain(DISAGREE, "highest-group-count").selection.groups
    assert [(g.category, g.size, g.total, g.mean) for g in groups] == [
        ("k0", 1, 4, 4.0),
        ("k1", 2, 5, 2.5),
        ("k2", 1, 1, 1.0),
    ]


def test_highest_count_returns_the_operators_phrase():
    base = base_of(("k1 please", "k1", R, 5), ("do k1", "k1", R, 1))
    selection = explain(base, "highest-count").selection
    assert selection.feedback == "k1 please"
    assert selection.chosen.count == 5


def draws(base, selector, n=3000):
    rng = np.random.default_rng(7)
    return Counter(
        find_explanation(B_CURR, B_ADAPT, base, selector, rng).selection.feedback for _ in range(n)
    )


def assert_uniform(counts: Counter, options: int, n: int = 3000):
    assert len(counts) == options
    for seen in counts.values():  # each within ±5 standard deviations of n/options
        p = 1 / options
        assert abs(seen - n * p) < 5 * (n * p * (1 - p)) ** 0.5


def test_ties_of_highest_count_are_broken_uniformly():
    base = base_of(
        ("do k0", "k0", R, 3),
        ("do k1", "k1", R, 3),
        ("do k2", "k2", R, 3),
        ("k2 please", "k2", R, 1),
    )
    assert_uniform(draws(base, "highest-count"), 3)
    assert explain(base, "highest-count").selection.tied == 3


def test_ties_of_group_sums_and_means_are_broken_uniformly():
    sums = base_of(("do k0", "k0", R, 4), ("do k1", "k1", R, 2), ("k1 please", "k1", R, 2))
    assert_uniform(draws(sums, "highest-group-count"), 2)
    means = base_of(("do k0", "k0", R, 2), ("do k1", "k1", R, 1), ("k1 please", "k1", R, 3))
    assert_uniform(draws(means, "mean-group-count"), 2)


def test_random_is_uniform_over_relationships_not_types():
    assert_uniform(draws(DISAGREE, "random"), 4)


def test_baseline_is_uniform_over_the_scenarios_types_and_ignores_the_base():
    empty = base_of()
    counts = Counter(
        find_explanation(B_CURR, B_ADAPT, empty, "baseline", rng).expected_category
        for rng in [np.random.default_rng(3)]
        for _ in range(3000)
    )
    assert_uniform(counts, 3)


@pytest.mark.parametrize(
    "selector", ["highest-count", "highest-group-count", "mean-group-count", "random"]
)
def test_an_empty_candidate_set_is_no_explanation_not_an_error(selector):
    e = explain(base_of(("do k0", "k0", "<==", 2)), selector)
    assert e.candidates == ()
    assert e.selection is None and e.sentence is None and e.expected_category is None


def test_a_lone_candidate_draws_nothing_from_the_generator():
    rng = np.random.default_rng(5)
    state = rng.bit_generator.state
    find_explanation(B_CURR, B_ADAPT, base_of(("do k0", "k0", R, 1)), "highest-count", rng)
    assert rng.bit_generator.state == state


def test_an_unknown_selector_lists_the_known_ones():
    with pytest.raises(InputError, match=r"unknown selector 'best'.*highest-count"):
        explain(DISAGREE, "best")


# A literal transcription of Algorithm 1 and the paper's selectors, scanning the whole base,
# to hold the indexed implementation against.
def reference(b_curr, b_adapt, base, selector, rng):
    F = []
    r = relationship(b_curr, b_adapt)
    for fr in base.relationships:
        if fr.relationship == r:
            F.append(fr)
    if selector == "baseline":
        options = list(base.vocabulary.names)
        return options[int(rng.integers(len(options)))] if len(options) > 1 else options[0]
    if not F:
        return None
    if selector in ("highest-count", "random"):
        best = max(fr.count for fr in F) if selector == "highest-count" else None
        tied = F if best is None else [fr for fr in F if fr.count == best]
    else:
        groups = _partition(F)
        score = (lambda g: g.total) if selector == "highest-group-count" else (lambda g: g.mean)
        best = max(score(g) for g in groups)
        tied = [g for g in groups if score(g) == best]
    pick = tied[0] if len(tied) == 1 else tied[int(rng.integers(len(tied)))]
    return pick.category


@settings(max_examples=150)
@given(feedback_bases(), st.sampled_from(SELECTORS.names()), st.integers(0, 2**32 - 1), st.data())
def test_indexed_algorithm_1_equals_the_literal_scan(base, selector, seed, data):
    indices = lambda: [data.draw(st.integers(0, len(c.values) - 1)) for c in SPACE.components]
    b_curr, b_adapt = SPACE.from_indices(indices()), SPACE.from_indices(indices())
    got = find_explanation(b_curr, b_adapt, base, selector, np.random.default_rng(seed))
    want = reference(b_curr, b_adapt, base, selector, np.random.default_rng(seed))
    assert got.expected_category == want
    assert list(got.candidates) == base.scan(got.relationship)


@pytest.mark.parametrize("selector", SELECTORS.names())
def test_the_expert_base_gives_every_selector_the_same_answer(patrol, expert, selector):
    rng = np.random.default_rng(11)
    for _ in range(200):
        a, b = patrol.space.random_behavior(rng), patrol.space.random_behavior(rng)
        if a == b:
            continue
        e = find_explanation(a, b, expert, selector, rng)
        if selector != "baseline":
            assert len(e.candidates) == 1
            assert e.expected_category == e.candidates[0].category


# ---- the nearest-relationship fallback (beyond the paper) ------------------------------------

from trustcli.core.explanation import nearest_relationships, relationship_distance  # noqa: E402


def test_relationship_distance_counts_sign_steps():
    assert relationship_distance("<=<", "<=<") == 0
    assert relationship_distance("<=<", "==<") == 1
    assert relationship_distance("<=<", ">=<") == 2
    assert relationship_distance("<=<", ">>>") == 2 + 1 + 2
    assert relationship_distance("<>=", "><=") == relationship_distance("><=", "<>=")


# R = '<=<'. Nothing has R; '==<' and '<==' are at distance 1, '>=<' at 2.
NEAR = base_of(
    ("do k2", "k2", ">=<", 9),
    ("do k0", "k0", "==<", 2),
    ("do k1", "k1", "<==", 3),
    ("k0 please", "k0", "<==", 2),
)


def test_nearest_takes_every_relationship_at_the_smallest_distance():
    assert nearest_relationships(R, NEAR) == ("==<", "<==")
    assert nearest_relationships(R, base_of()) == ()


@pytest.mark.parametrize(
    ("selector", "expected"),
    [("highest-count", "k1"), ("highest-group-count", "k0"), ("mean-group-count", "k1")],
)
def test_the_fallback_explains_from_the_nearest_relationships(selector, expected):
    rng = np.random.default_rng(0)
    plain = find_explanation(B_CURR, B_ADAPT, NEAR, selector, rng)
    assert plain.selection is None and plain.candidates == ()
    e = find_explanation(B_CURR, B_ADAPT, NEAR, selector, rng, fallback="nearest")
    assert e.nearest == ("==<", "<==")
    assert [fr.relationship for fr in e.candidates] == ["==<", "<==", "<=="]  # base order
    assert e.expected_category == expected  # k0 pools 2 + 2 = 4 > k1's 3; means 2 < 3


def test_the_fallback_changes_nothing_when_r_has_candidates():
    base = base_of(("do k2", "k2", R, 1), ("do k0", "k0", "==<", 5))
    e = find_explanation(
        B_CURR, B_ADAPT, base, "highest-count", np.random.default_rng(0), "nearest"
    )
    assert e.nearest == () and e.expected_category == "k2"


def test_an_unknown_fallback_is_refused():
    with pytest.raises(InputError, match="unknown fallback 'closest'"):
        find_explanation(
            B_CURR, B_ADAPT, NEAR, "highest-count", np.random.default_rng(0), "closest"
        )


@pytest.mark.parametrize("selector", ["highest-count", "highest-group-count", "mean-group-count"])
def test_a_selectors_options_are_kept_for_a_tuple_and_made_again_for_a_list(selector):
    """A base's candidate tuple gets the very Selection again (its options are kept); a list
    F, which its owner may change, is read afresh at every call."""
    select = SELECTORS.get(selector)
    vocabulary = SMALL.vocabulary
    rng = np.random.default_rng(0)
    candidates = DISAGREE.with_relationship(R)
    assert type(candidates) is tuple
    first = select(candidates, vocabulary, rng)
    assert select(candidates, vocabulary, rng) is first
    changing = list(candidates)
    assert select(changing, vocabulary, rng) == first
    changing[:] = [FeedbackRelationship("do k2", "k2", R, 50)]
    assert select(changing, vocabulary, rng).category == "k2"
