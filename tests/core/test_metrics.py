"""Most Common, lenient and strict, Matched One and Rank on hand-made trials with ties."""

from __future__ import annotations

import pytest

from trustcli.core.metrics import score

TIE = ["speed", "missed-object", "missed-object", "speed", "safety"]  # speed = missed 2, safety 1


@pytest.mark.parametrize(
    ("explained", "feedback", "lenient", "strict", "rank"),
    [
        ("speed", ["speed", "speed", "safety"], True, True, 1),
        ("speed", TIE, True, False, 1),  # tied for most: lenient hit, strict miss
        ("missed-object", TIE, True, False, 1),
        ("safety", TIE, False, False, 3),
        ("false-positive", TIE, False, False, 4),  # not given: list size + 1
        (None, TIE, False, False, 4),  # no explanation
        ("speed", ["speed"], True, True, 1),
        ("speed", [], False, False, 1),
    ],
)
def test_strict_and_lenient_most_common(explained, feedback, lenient, strict, rank):
    s = score(explained, feedback)
    assert (s.most_common, s.most_common_strict, s.rank) == (lenient, strict, rank)
    assert s.matched_one == (explained in feedback)


def test_strict_never_hits_where_lenient_misses():
    import itertools

    kinds = ["a", "b", "c"]
    for n in range(5):
        for feedback in itertools.product(kinds, repeat=n):
            for explained in [*kinds, None]:
                s = score(explained, feedback)
                assert not s.most_common_strict or s.most_common
