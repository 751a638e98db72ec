"""The comparators: each ceiling is the best R-only explanation for its own metric on the
campaign it is fitted on, and the table says when a variant is above one on the evaluation."""

from __future__ import annotations

import json
from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

from trustcli.core.metrics import score
from trustcli.evaluation.comparators import CEILINGS, COMPARATORS, fit_comparators

NAMES = ("speed", "safety", "false-positive", "false-negative", "missed-object")
RELATIONSHIPS = ("<===", ">===", "=<==", "==>=")

observation = st.tuples(
    st.sampled_from(RELATIONSHIPS), st.lists(st.sampled_from(NAMES), min_size=1, max_size=6)
)


def total(metric: str, choose, observations) -> int:
    """How many of the observations the R → type mapping `choose` scores on `metric`."""
    return sum(getattr(score(choose(r), feedback), metric) for r, feedback in observations)


@settings(max_examples=200, deadline=None)
@given(
    st.lists(observation, min_size=1, max_size=40),
    st.dictionaries(st.sampled_from(RELATIONSHIPS), st.sampled_from(NAMES)),
)
def test_each_ceiling_is_the_best_r_only_mapping_on_its_own_campaign(observations, other):
    fitted = fit_comparators(NAMES, observations, seed=1, trials=len(observations))
    for ceiling, metric in CEILINGS.items():
        best = total(metric, lambda r, c=ceiling: fitted.explain(c, r), observations)
        # against any mapping of R to a type, and against every other comparator
        assert best >= total(metric, lambda r: other.get(r, "speed"), observations)
        for rival in COMPARATORS:
            assert best >= total(metric, lambda r, c=rival: fitted.explain(c, r), observations)


def results_with(rows: list[dict], repetitions: int = 3) -> dict:
    return {
        "experiment": {"comparators": {"seed": 7, "trials": 40}, "reference": {}},
        "repetitions": [{"scored": 10, "trustworthy": 0, "undecided": 0}] * repetitions,
        "trials_per_repetition": 10,
        "variants": rows,
    }


def row(name: str, selector: str, values: list[float], base: str | None = None) -> dict:
    entry = {
        "mean": sum(values) / len(values),
        "ci_low": min(values),
        "ci_high": max(values),
        "per_repetition": values,
    }
    return {"name": name, "feedback_base": base, "selector": selector, "matched_one": entry}


def test_the_table_says_which_variant_is_above_its_ceiling_and_by_what_interval():
    from trustcli.evaluation.table import above_ceilings

    results = results_with(
        [
            row("expert/highest-count", "highest-count", [92.0, 93.0, 92.5], "expert"),
            row("learned/random", "random", [60.0, 61.0, 59.0], "learned"),
            row("context/knn-10", "context-knn", [95.0, 95.0, 95.0], "cases"),
            row("ceiling-matched-one", "ceiling-matched-one", [91.0, 92.0, 91.5]),
        ]
    )
    lines = above_ceilings(results)
    # the expert above by 1.0 in every repetition: beyond chance; the context-aware variant
    # sees more than R, and learned/random is below
    assert len(lines) == 2
    assert lines[0].startswith(
        "Above ceiling-matched-one on Matched One (91.5% [91.0–92.0]):"
        " expert/highest-count +1.0 [+1.0, +1.0] points"
    )
    assert "beyond the repetitions' chance" in lines[0] and "context" not in lines[0]
    assert "(40 trials)" in lines[1]
    # a difference that changes sign across repetitions is within chance; a base's
    # selectors with the same figures are named once
    results["variants"][0]["matched_one"]["per_repetition"] = [93.0, 91.0, 93.5]
    results["variants"][0]["matched_one"]["mean"] = 92.5
    twin = json.loads(json.dumps(results["variants"][0]))
    twin["name"] = "expert/random"
    results["variants"].insert(1, twin)
    line = above_ceilings(results)[0]
    assert "expert/* (2 selectors alike) +1.0 [" in line
    assert "all within the repetitions' chance" in line
    assert above_ceilings(results_with([row("ceiling-matched-one", "x", [1.0])])) == []
    # variants of no base with the same figures (two comparators) are each named, never
    # grouped as a base's selectors
    alike = [row(n, n, [93.0, 94.0, 93.5]) for n in ("ceiling", "ceiling-strict")]
    line = above_ceilings(results_with([*alike, row("ceiling-matched-one", "x", [91.0] * 3)]))[0]
    assert "ceiling +" in line and "ceiling-strict +" in line and "None" not in line


def test_the_legend_names_every_column_and_comparator_and_quotes_the_paper():
    from trustcli.evaluation.table import PAPER_MOST_COMMON, legend

    paper = Path("/work/shared/paper/000_0537a198c0736c70.txt").read_text(encoding="utf-8")
    quoted = PAPER_MOST_COMMON.split("“")[1].split("”")[0]
    assert quoted in paper  # word for word
    results = results_with([row(name, name, [1.0]) for name in ("majority", *CEILINGS, "baseline")])
    terms = [term for term, _ in legend(results)]
    for term in (
        "Most Common",
        "Most Common strict",
        "Matched One",
        "no candidate",
        "majority",
        *CEILINGS,
        "baseline",
    ):
        assert term in terms, term
    text = json.dumps(legend(results), ensure_ascii=False)
    assert "this project's" in text and "(40 trials, seed 7;" in text
