"""Explaining your own agent's adaptations, whatever adapted them.

Algorithm 1 (paper §4) needs only the behavior before a change (B_curr), the behavior after
it (B_adapt) and a feedback base: it does not care whether case-based adaptation, a planner
of yours or a person chose B_adapt. This script explains a few adaptations of the delivery
robot (examples/delivery-robot.yaml) with the feedback base learned from its logs
(examples/logs_to_feedback.py), under each of the paper's four selectors, and writes them as
a kind: behavior-pairs file so that the command line explains them too:

    trust explain --scenario examples/delivery-robot.yaml -f delivery-feedback.yaml \
        --pairs delivery-pairs.yaml -o explained.jsonl

Run it: python examples/explain_adaptations.py  (docs/tutorial.md walks through it)
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import trustcli as t

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))  # logs_to_feedback beside this file, from any folder

from logs_to_feedback import session_events  # noqa: E402

#: Adaptations your agent made: (B_curr, B_adapt), inline.
ADAPTATIONS = [
    ("speed=0.3,clearance=0.8,route=quiet-corridors",
     "speed=1.2,clearance=1.0,route=quiet-corridors"),
    ("speed=1.5,clearance=0.2,route=shortest",
     "speed=1.2,clearance=0.6,route=shortest"),
    ("speed=0.9,clearance=0.8,route=shortest",
     "speed=1.2,clearance=0.6,route=quiet-corridors"),
    ("speed=1.2,clearance=1.0,route=shortest",
     "speed=1.2,clearance=1.0,route=quiet-corridors"),
]  # fmt: skip
SELECTORS = ("highest-count", "highest-group-count", "mean-group-count", "random")


def learned_base(scenario: t.Scenario, folder: Path) -> t.FeedbackBase:
    """The feedback base learned from examples/robot-log.csv (its session log in `folder`)."""
    import json

    log = folder / "robot-sessions.jsonl"
    events = session_events(HERE / "robot-log.csv", scenario)
    log.write_text("".join(json.dumps(e) + "\n" for e in events), encoding="utf-8")
    return t.FeedbackBase.learned(t.read_session_logs([log], scenario), scenario)


def main() -> None:
    scenario = t.load_scenario(HERE / "delivery-robot.yaml")
    out = Path.cwd()
    base = learned_base(scenario, out)
    header = "Learned from examples/robot-log.csv by examples/explain_adaptations.py"
    t.write_feedback_base(out / "delivery-feedback.yaml", base, scenario, header)
    pairs = [(scenario.space.parse_inline(a), scenario.space.parse_inline(b))
             for a, b in ADAPTATIONS]  # fmt: skip

    for b_curr, b_adapt in pairs:
        print(f"{b_curr}  →  {b_adapt}")
        for selector in SELECTORS:
            rng = np.random.default_rng(0)  # ties (and `random`) drawn from a seed: repeatable
            record = t.find_explanation(b_curr, b_adapt, base, selector, rng)
            if record.selection is None:  # F is empty: Algorithm 1 has nothing to say
                print(f"  R = {record.relationship}: no feedback relationship has it")
                break
            counts = ", ".join(f"{fr.feedback} {fr.count}" for fr in record.candidates)
            if selector == SELECTORS[0]:
                print(f"  R = {record.relationship}, candidates F: {counts}")
            print(f"  {selector:20} {record.selection.category:7} {record.sentence}")

    # The same adaptations for `trust explain --pairs` (kind: behavior-pairs).
    document = {
        "kind": "behavior-pairs",
        "schema_version": 1,
        "scenario": scenario.name,
        "pairs": [{"from": str(a), "to": str(b)} for a, b in pairs],
    }
    t.write_document(out / "delivery-pairs.yaml", document)
    print("→ delivery-feedback.yaml, delivery-pairs.yaml")


if __name__ == "__main__":
    main()
