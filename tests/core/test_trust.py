from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from trustcli.core.trust import WEIGHT_KEYS, WEIGHTS, Command, InverseTrust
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
    table = {"contact": 3.0} if weights == "per-reason" else {}  # the others refuse a table
    trust = InverseTrust(weights=weights, decay=0.8, reason_weights=table)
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


@pytest.mark.parametrize(
    ("settings", "says", "loc"),
    [
        ({"weights": "mood"}, "unknown trust weighting", ("weights",)),
        ({"trustworthy": -1.0}, "τ_U < 0 < τ_T", ("trustworthy",)),
        ({"untrustworthy": 0.5}, "τ_U < 0 < τ_T", ("untrustworthy",)),
        ({"trustworthy": math.inf}, "finite numbers", ("trustworthy",)),
        ({"untrustworthy": math.nan}, "finite numbers", ("untrustworthy",)),
        ({"weights": "recency", "decay": 0.0}, "recency decay", ("decay",)),
        (
            {"weights": "per-reason", "reason_weights": {"contact": -1.0}},
            "finite number ≥ 0",
            ("reason_weights", "contact"),
        ),
        # A table the weighting never reads would be ignored, silently.
        (
            {"reason_weights": {"contact": 3.0}},
            "goes with the per-reason weighting, not uniform",
            ("reason_weights",),
        ),
        (
            {"weights": "recency", "reason_weights": {"contact": 3.0}},
            "not recency",
            ("reason_weights",),
        ),
    ],
)
def test_bad_settings_are_refused_naming_the_attribute(settings, says, loc):
    """The library refuses what the command line and the files refuse: they name their own
    option or field by the error's `loc`."""
    with pytest.raises(InputError, match=says) as raised:
        InverseTrust(**settings)
    assert raised.value.loc == loc


def test_a_key_no_command_of_the_simulator_has_is_refused_against_its_reasons():
    """Which keys a command can have is the robot's: a robot of your own may have reasons of
    its own, the simulator has `WEIGHT_KEYS` (contact is its reason, not contacts)."""
    trust = InverseTrust(weights="per-reason", reason_weights={"contacts": 3.0})
    with pytest.raises(InputError, match="unknown reason 'contacts'") as raised:
        trust.check_reasons(WEIGHT_KEYS)
    assert raised.value.loc == ("reason_weights", "contacts")


def test_a_weighting_of_your_own_may_read_any_table(monkeypatch):
    def hourly(commands, trust):
        return [trust.reason_weights.get("hour", 1.0)] * len(commands)

    # As `WEIGHTS.register("hourly")` would, for this test alone.
    monkeypatch.setitem(WEIGHTS._parts, "hourly", hourly)
    trust = InverseTrust(weights="hourly", reason_weights={"hour": 2.0})
    assert trust.estimate([Command("completed")]) == 2.0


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


def test_a_threshold_may_be_any_real_number():
    """numpy's scalars too: a sweep over `np.arange(1, 10)` makes its estimators from them."""
    import numpy as np

    for tau in (np.int64(5), np.float32(5.0), 5, 5.0):
        assert InverseTrust(trustworthy=tau).verdict(5.0) == "trustworthy"
    with pytest.raises(InputError, match="must be a number, not '5'") as raised:
        InverseTrust(trustworthy="5")
    assert raised.value.loc == ("trustworthy",)
