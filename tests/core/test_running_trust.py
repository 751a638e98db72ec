"""Trust_B after each command, online, is the estimate of the commands so far, to the bit."""

from __future__ import annotations

import numpy as np
import pytest

from trustcli.core.trust import REASONS, Command, InverseTrust


@pytest.mark.parametrize(
    ("weights", "table"),
    [
        ("uniform", {}),
        ("per-reason", {"contact": 3.0, "missed": 0.7, "completed": 1.3, "failed": 0.1}),
        ("recency", {}),
    ],
)
def test_running_equals_the_estimate_of_the_commands_so_far(weights, table):
    rng = np.random.default_rng(5)
    trust = InverseTrust(weights=weights, reason_weights=table)
    commands = []
    for _ in range(400):
        outcome = ["completed", "interrupted", "failed"][int(rng.integers(3))]
        reason = REASONS[int(rng.integers(len(REASONS)))] if outcome == "interrupted" else None
        commands.append(Command(outcome, reason))
    after = trust.running()
    online = [after(c) for c in commands]
    assert online == [trust.estimate(commands[: k + 1]) for k in range(len(commands))]
    assert trust.estimates(commands) == online
