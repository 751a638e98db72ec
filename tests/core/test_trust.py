from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from trustcli.core.trust import WEIGHTS, Command, InverseTrust
from trustcli.errors import InputError

OUTCOMES = st.sampled_from(
    [
        Command("completed"),
        Command("interrupted", "missed"),
        Command("interrupted", "contact"),
        Command("failed", "stuck"),
    ]
)


@given(st.lists(OUTCOMES, max_size=40))
def test_uniform_trust_counts_completions_minus_the_rest(commands):
    completed = sum(c.outcome == "completed" for c in commands)
    assert InverseTrust().estimate(commands) == completed - (len(commands) - completed)


@pytest.mark.parametrize("weights", WEIGHTS.names())
@given(commands=st.lists(OUTCOMES, max_size=40))
def test_the_estimate_is_bounded_by_the_weights(weights, commands):
    trust = InverseTrust(weights=weights, decay=0.8, reason_weights={"contact": 3.0})
    bound = sum(WEIGHTS.get(weights)(commands, trust))
    assert -bound - 1e-9 <= trust.estimate(commands) <= bound + 1e-9


def test_recency_weighs_the_latest_command_most():
    trust = InverseTrust(weights="recency", decay=0.5)
    late_failure = [Command("completed"), Command("failed", "stuck")]
    early_failure = [Command("failed", "stuck"), Command("completed")]
    assert trust.estimate(late_failure) == pytest.approx(0.5 - 1.0)
    assert trust.estimate(early_failure) == pytest.approx(-0.5 + 1.0)


def test_per_reason_weights():
    trust = InverseTrust(weights="per-reason", reason_weights={"contact": 3.0})
    assert trust.estimate([Command("interrupted", "contact"), Command("completed")]) == -2.0


@pytest.mark.parametrize(
    ("value", "verdict"),
    [(5.0, "trustworthy"), (4.0, "undecided"), (-5.0, "untrustworthy"), (-4.9, "undecided")],
)
def test_verdicts_at_the_thresholds(value, verdict):
    assert InverseTrust().verdict(value) == verdict


def test_bad_settings_are_refused():
    with pytest.raises(InputError, match="unknown trust weighting"):
        InverseTrust(weights="mood")
    with pytest.raises(InputError, match="τ_U < 0 < τ_T"):
        InverseTrust(trustworthy=-1.0)


ENDS = [
    Command("completed"),
    Command("failed", "stuck"),
    *(Command("interrupted", r) for r in ("late", "contact", "false_positive", "missed")),
]
ESTIMATORS = [
    InverseTrust(),
    InverseTrust(trustworthy=3.5, untrustworthy=-2.0),
    InverseTrust(weights="per-reason", reason_weights={"contact": 2.5, "completed": 0.5}),
    InverseTrust(weights="per-reason", untrustworthy=-1.0, reason_weights={"late": 0.0}),
]


@pytest.mark.parametrize("trust", ESTIMATORS, ids=lambda t: f"{t.weights}-{t.trustworthy}")
@given(
    st.lists(st.sampled_from(ENDS), max_size=12),
    st.lists(st.lists(st.sampled_from(ENDS), min_size=30, max_size=30), min_size=8, max_size=8),
)
def test_fewest_to_verdict_is_a_bound_and_a_tight_one(trust, commands, futures):
    """No further commands fewer than `fewest_to_verdict` reach a verdict, whichever they
    are (random ones, and the extremes: all completed, all of the heaviest end); with the
    behavior still undecided, the extremes reach one in exactly that many."""
    fewest = trust.fewest_to_verdict(commands)
    assert fewest >= 1
    heaviest = min(ENDS[1:], key=lambda c: trust.estimate([c]))  # the one weighing most
    extremes = [[Command("completed")] * 30, [heaviest] * 30]
    undecided = trust.verdict(trust.estimate(commands)) == "undecided"
    for future in [*futures, *extremes]:
        for n in range(1, min(fewest, 30)):
            assert trust.verdict(trust.estimate(commands + future[:n])) == "undecided"
    if undecided and fewest < 30:
        reached = [trust.verdict(trust.estimate(commands + e[: int(fewest)])) for e in extremes]
        assert set(reached) != {"undecided"}


def test_recency_weights_give_no_bound():
    assert InverseTrust(weights="recency").fewest_to_verdict([Command("completed")] * 3) == 1
