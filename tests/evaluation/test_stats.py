"""`stats.intervals` and `stats.paired_ps`, many series in one scipy call per length, give
exactly the numbers of one scipy call per series: results.json's figures must not move by
a bit for being computed together."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats as scipy_stats

from trustcli.evaluation.stats import interval, intervals, paired_p, paired_ps


def one_interval(values):
    """scipy, one series at a time, as `stats.interval` was written before it was batched."""
    data = np.asarray(values, dtype=float)
    mean = float(data.mean())
    if len(data) < 2 or float(data.std(ddof=1)) == 0.0:
        return mean, mean, mean
    low, high = scipy_stats.t.interval(0.95, len(data) - 1, loc=mean, scale=scipy_stats.sem(data))
    return mean, float(low), float(high)


def one_p(a, b):
    x, y = np.asarray(a, float), np.asarray(b, float)
    if len(x) < 2 or np.allclose(x - y, (x - y)[0]):
        return None
    return float(scipy_stats.ttest_rel(x, y).pvalue)


def same(got, expected) -> bool:
    if got is None or expected is None:
        return got is expected
    return got == expected or (math.isnan(got) and math.isnan(expected))


FIGURE = st.floats(0, 100, allow_nan=False) | st.sampled_from([0.0, 50.0, 100.0, 1 / 3])
SERIES = st.lists(FIGURE, min_size=1, max_size=30)


@settings(max_examples=200, deadline=None)
@given(st.lists(SERIES, min_size=1, max_size=12))
def test_intervals_together_are_the_intervals_one_by_one(series):
    for values, got in zip(series, intervals(series), strict=True):
        assert (got.mean, got.low, got.high) == one_interval(values)
        assert got.values == tuple(values)
        assert interval(values) == got


@st.composite
def pairs(draw):
    n = draw(st.integers(1, 25))
    a = draw(st.lists(FIGURE, min_size=n, max_size=n))
    kind = draw(st.sampled_from(["noise", "shifted", "same"]))
    if kind == "noise":
        b = draw(st.lists(FIGURE, min_size=n, max_size=n))
    elif kind == "shifted":  # every difference equal: no t-test
        shift = draw(st.floats(-5, 5, allow_nan=False))
        b = [x + shift for x in a]
    else:
        b = list(a)
    return a, b


@settings(max_examples=200, deadline=None)
@given(st.lists(pairs(), min_size=1, max_size=12))
def test_t_tests_together_are_the_t_tests_one_by_one(many):
    for (a, b), got in zip(many, paired_ps(many), strict=True):
        assert same(got, one_p(a, b))
        assert same(paired_p(a, b), got)


def test_random_figures_of_every_length_agree_to_the_bit():
    rng = np.random.default_rng(2017)
    series = [rng.uniform(0, 100, int(n)).tolist() for n in rng.integers(1, 40, 400)]
    for values, got in zip(series, intervals(series), strict=True):
        assert (got.mean, got.low, got.high) == one_interval(values)
    many = [(s, (np.asarray(s) + rng.normal(0, 3, len(s))).tolist()) for s in series]
    for (a, b), got in zip(many, paired_ps(many), strict=True):
        assert same(got, one_p(a, b))


def test_a_nan_figure_and_unequal_lengths():
    assert math.isnan(paired_p([1.0, float("nan"), 3.0], [2.0, 2.0, 2.0]))
    assert paired_p([1.0], [2.0]) is None
    with pytest.raises(ValueError, match="3 values against 2"):
        paired_ps([([1.0, 2.0], [1.0, 2.0]), ([1.0, 2.0, 3.0], [1.0, 2.0])])
