"""An operator model of your own, watching the simulated patrol.

The paper's two operators (speed-focused, detection-focused) are in scenarios/patrol.yaml. An
operator of your own is a function that takes the loaded `Patrol` and returns an
`OperatorModel`: when it interrupts (its time limit and a probability per reason) and which
feedback category it speaks from for each reason. Named `module:callable`, it works wherever
an operator's name does:

    cd examples && trust simulate -b speed=3.0,padding=0.5,scan_time=2.0,scan_distance=0.5 \
        --operator own_operator:safety_officer --runs 100

This script compares it with the paper's speed-focused operator on the same behavior and the
same runs, then lets it drive one trust-guided session (the agent adapting to it, paper §2–3).

Run it: python examples/own_operator.py  (docs/tutorial.md walks through it)
"""

from __future__ import annotations

from collections import Counter

import trustcli as t


def safety_officer(patrol: t.Patrol) -> t.OperatorModel:
    """A safety officer: patient about time, strict about contacts, and who reads a missed or
    misclassified object as carelessness (the safety category) rather than as a detection
    error. The categories must be the scenario's (`patrol.scenario.vocabulary`)."""
    return t.OperatorModel(
        name="safety-officer",
        model="interrupting",
        time_limit_s=300.0,  # [s] interrupts late only after five minutes
        p_late=0.2,
        p_missed=0.5,
        p_misclassified=0.5,
        p_contact=0.9,  # almost every contact with an obstacle
        feedback={
            "late": "speed",
            "contact": "safety",
            "false_positive": "false-positive",
            "false_negative": "safety",
            "missed": "safety",
        },
    )


def summary(patrol: t.Patrol, behavior: t.Behavior, operator: t.OperatorModel, runs: int) -> str:
    """How `runs` commands with `behavior` ended under `operator`: outcomes, then feedback."""
    seed = 7  # the same seed for both operators: run r meets the same world under each
    ended, said = Counter(), Counter()
    for r in range(runs):
        rng = t.run_generator(seed, r)
        result = t.simulate_run(patrol, behavior, operator, rng, run=r, seed=seed)
        ended[result.outcome] += 1
        if result.interruption is not None:
            said[result.interruption.category] += 1
    outcomes = ", ".join(f"{n} {o}" for o, n in sorted(ended.items()))
    feedback = ", ".join(f"{c} {n}" for c, n in said.most_common())
    return f"{outcomes}; feedback: {feedback or 'none'}"


def main() -> None:
    patrol = t.load_patrol(t.shipped("scenarios/patrol.yaml"))
    behavior = patrol.scenario.space.parse_inline(
        "speed=3.0,padding=0.2,scan_time=2.0,scan_distance=0.5"
    )
    print(f"100 runs of {behavior}")
    mine = safety_officer(patrol)
    for operator in (patrol.operator("speed-focused"), mine):
        print(f"  {operator.name:15} {summary(patrol, behavior, operator, 100)}")

    # A trust-guided session watched by the safety officer, named as on the command line
    # (this file's folder is on Python's path when it runs as a script).
    cases = t.load_case_base(t.shipped("casebases/patrol-random.yaml"), patrol.scenario)
    expert = t.load_feedback_base(t.shipped("casebases/expert-feedback.yaml"), patrol.scenario)
    settings = t.SessionSettings(explain_with=expert)
    session = t.run_session(
        patrol, "own_operator:safety_officer", cases, settings, seed=11, session=0,
        initial=behavior,
    )  # fmt: skip
    print(f"A session with the safety officer from {behavior}:")
    for event in session.events:
        if event["event"] == "adapted":
            print(f"  adapted to {_inline(event['to'])}")
            print(f"    {event['explanation']['sentence']}")
    print(f"  {session.outcome} after {session.runs} runs, with {session.final}")


def _inline(values: dict) -> str:
    """A logged behavior ({component: value}) as written inline."""
    return ",".join(f"{name}={value}" for name, value in values.items())


if __name__ == "__main__":
    main()
