"""The trust-guided loop in your own robot, with behavior components of your own.

Your robot runs its commands; after each one it tells the agent how the command ended
(`Observation`). The agent keeps Trust_B for the behavior in use (paper §2), and at τ_U it
adapts: it retrieves, from its case base, the trustworthy behavior of the most similar earlier
search (paper §3) and explains the change with Algorithm 1 (paper §4). Each session that ends
trustworthy becomes a case ⟨E_past, B_final⟩, so the agent adapts better as it goes.

The robot here is a stand-in (`deliver`): a hospital delivery robot whose ward staff stop it
when it is slow, passes people too closely or takes the busy lobby. Replace it with your own
robot's command; the components and feedback phrases come from examples/delivery-robot.yaml.

Run it: python examples/own_robot_loop.py  (docs/tutorial.md walks through it)
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import trustcli as t

HERE = Path(__file__).resolve().parent


def deliver(behavior: t.Behavior, rng: np.random.Generator) -> t.Observation:
    """One delivery by the stand-in robot, and how the staff reacted.

    Replace this with your robot: run the command with `behavior`'s values, then report
    whether it completed, was interrupted (with the phrase the person used) or failed.
    """
    b = behavior.as_dict()
    distance_m = 120.0 if b["route"] == "shortest" else 170.0
    duration_s = distance_m / b["speed"] + rng.normal(0.0, 10.0)
    if duration_s > 180.0 and rng.random() < 0.8:  # the ward waited too long
        return t.Observation("interrupted", "late", duration_s, ("speed", "hurry up"))
    if b["clearance"] * 1.5 < b["speed"] and rng.random() < 0.7:  # fast and close to people
        return t.Observation("interrupted", "contact", duration_s / 2, ("safety", "too close!"))
    if b["route"] == "shortest" and rng.random() < 0.5:  # through the lobby at visiting time
        return t.Observation(
            "interrupted", "route", duration_s / 2, ("route", "not through the lobby")
        )
    return t.Observation("completed", None, duration_s)


def main() -> None:
    scenario = t.load_scenario(HERE / "delivery-robot.yaml")
    space = scenario.space
    # What the staff's feedback says about a change of behavior: ⟨f, R, cnt⟩ over
    # (speed, clearance, route). Written by hand here; examples/logs_to_feedback.py learns
    # one from a robot's logs instead.
    feedback = t.FeedbackBase(
        space.names,
        scenario.vocabulary,
        [
            t.FeedbackRelationship("hurry up", "speed", "<==", 3),
            t.FeedbackRelationship("hurry up", "speed", "<=>", 2),
            t.FeedbackRelationship("you're too slow", "speed", "<<>", 1),
            t.FeedbackRelationship("too close!", "safety", "><=", 4),
            t.FeedbackRelationship("too close!", "safety", "=<=", 3),
            t.FeedbackRelationship("not through the lobby", "route", "==<", 3),
            t.FeedbackRelationship("not through the lobby", "route", "=<<", 1),
        ],
    )
    settings = t.SessionSettings(explain_with=feedback, selector="highest-group-count")
    cases = t.CaseBase(space, [])  # no experience yet: the first adaptations search at random
    rng = np.random.default_rng(2016)

    for session in range(1, 6):
        agent = t.TrustGuidedAgent(cases, settings, rng, space.random_behavior(rng))
        print(f"session {session}: starts with {agent.current}")
        commands = 0
        while True:
            step = agent.observe(deliver(agent.current, rng))
            commands += 1
            adaptation = step.adaptation
            # (On giving up, `adaptation` is what the agent would have done; it stays with B.)
            if isinstance(adaptation, t.Adaptation) and not step.gave_up:
                how = (
                    f"case {adaptation.retrieval.used.index}"
                    if adaptation.retrieval.used is not None
                    else f"no usable case: {adaptation.retrieval.fallback}"
                )
                print(f"  Trust_B = {step.estimate:+.0f} after {step.commands} commands:"
                      f" adapt to {adaptation.to} ({how})")
                explanation = adaptation.explanation
                print(f"    {explanation.sentence}" if explanation.sentence is not None else
                      f"    (no feedback relationship has R = {explanation.relationship})")
            if step.ends:
                break
        if step.verdict == "trustworthy":
            print(f"  trustworthy after {commands} commands: {step.behavior}")
            if agent.past:  # a search happened: remember where it led
                cases = cases.add(t.Case(tuple(agent.past), step.behavior))
        else:
            print(f"  gave up after {commands} commands")
    print(f"{len(cases)} cases learned")


if __name__ == "__main__":
    main()
