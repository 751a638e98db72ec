"""Statistics across repetitions: means with 95% intervals, paired t-tests (scipy)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, slots=True)
class Interval:
    """A mean across repetitions with its 95% confidence interval (Student's t)."""

    mean: float
    low: float
    high: float
    values: tuple[float, ...]


def interval(values: Sequence[float], confidence: float = 0.95) -> Interval:
    """The mean of `values` and its `confidence` interval; with one value, the value itself."""
    from scipy import stats

    data = np.asarray(values, dtype=float)
    mean = float(data.mean())
    if len(data) < 2 or float(data.std(ddof=1)) == 0.0:
        return Interval(mean, mean, mean, tuple(map(float, data)))
    low, high = stats.t.interval(confidence, len(data) - 1, loc=mean, scale=stats.sem(data))
    return Interval(mean, float(low), float(high), tuple(map(float, data)))


def paired_p(a: Sequence[float], b: Sequence[float]) -> float | None:
    """Two-sided p of a paired t-test of a against b; None when it is undefined (fewer than two
    pairs, or every difference equal)."""
    from scipy import stats

    x, y = np.asarray(a, float), np.asarray(b, float)
    if len(x) < 2 or np.allclose(x - y, (x - y)[0]):
        return None
    return float(stats.ttest_rel(x, y).pvalue)
