"""Statistics across repetitions: means with 95% intervals, paired t-tests (scipy).

`intervals` and `paired_ps` take many series at once and call scipy once for all the series
of a length, along the rows of one array: the same numbers as a call per series (each row is
reduced alone, and the t distribution's quantile and tail are elementwise), for a fraction of
the time. scipy.stats wraps every call in argument handling that took about 0.5 ms, against
microseconds of arithmetic; results.json's 150 intervals and 324 t-tests took about 0.2 s
after the last trial, whatever the number of trials.
"""

from __future__ import annotations

from collections import defaultdict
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
    return intervals([values], confidence)[0]


def intervals(series: Sequence[Sequence[float]], confidence: float = 0.95) -> list[Interval]:
    """`interval` of each of `series`, in order."""
    from scipy import stats

    out: list[Interval | None] = [None] * len(series)
    spread: dict[int, list[tuple[int, np.ndarray, float]]] = defaultdict(list)  # by length
    for k, values in enumerate(series):
        data = np.asarray(values, dtype=float)
        mean = float(data.mean())
        if len(data) < 2 or float(data.std(ddof=1)) == 0.0:
            out[k] = Interval(mean, mean, mean, tuple(map(float, data)))
        else:
            spread[len(data)].append((k, data, mean))
    for n, group in spread.items():
        rows = np.array([data for _, data, _ in group])
        means = np.array([mean for _, _, mean in group])
        low, high = stats.t.interval(confidence, n - 1, loc=means, scale=stats.sem(rows, axis=1))
        for (k, data, mean), lo, hi in zip(group, low, high, strict=True):
            out[k] = Interval(mean, float(lo), float(hi), tuple(map(float, data)))
    return out  # type: ignore[return-value]


def paired_p(a: Sequence[float], b: Sequence[float]) -> float | None:
    """Two-sided p of a paired t-test of a against b; None when it is undefined (fewer than two
    pairs, or every difference equal)."""
    return paired_ps([(a, b)])[0]


def paired_ps(pairs: Sequence[tuple[Sequence[float], Sequence[float]]]) -> list[float | None]:
    """`paired_p` of each (a, b) of `pairs`, in order."""
    from scipy import stats

    out: list[float | None] = [None] * len(pairs)
    by_length: dict[int, list[tuple[int, np.ndarray, np.ndarray]]] = defaultdict(list)
    for k, (a, b) in enumerate(pairs):
        x, y = np.asarray(a, float), np.asarray(b, float)
        if len(x) < 2:
            continue
        if len(x) != len(y):
            raise ValueError(f"a paired t-test of {len(x)} values against {len(y)}")
        by_length[len(x)].append((k, x, y))
    for group in by_length.values():
        xs = np.array([x for _, x, _ in group])
        ys = np.array([y for _, _, y in group])
        differences = xs - ys
        # np.allclose of each row's differences to its first, as isclose is elementwise
        defined = ~np.isclose(differences, differences[:, :1]).all(axis=1)
        if not defined.any():
            continue
        p = stats.ttest_rel(xs[defined], ys[defined], axis=1).pvalue
        for (k, _, _), value in zip(
            (item for item, keep in zip(group, defined, strict=True) if keep), p, strict=True
        ):
            out[k] = float(value)
    return out
