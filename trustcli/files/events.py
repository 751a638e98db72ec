"""The session log's events (JSON lines of `kind: session-event`), built in one place.

Every trust-guided loop logs what its agent did with these: `trust adapt --learn`'s sessions
(`trustcli.sim.session`) and the study's sessions with people (`trustcli.study.driver`), so
`trust learn-feedback` reads both the same way. Each builder returns an event's data; `event`
puts the header on it. The study adds its own fields (who watched, what was shown) to the
same events.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from trustcli.core.agent import Adaptation, ExplicitAdaptation, Step
from trustcli.core.behavior import Behavior
from trustcli.core.cases import Case, EvaluatedPair, Retrieval
from trustcli.core.scenario import Scenario
from trustcli.files.load import explanation_data, pair_data

#: The session log's schema version (`SessionEventRecord`).
SCHEMA_VERSION = 1

__all__ = [
    "GAVE_UP",
    "LENGTH",
    "SCHEMA_VERSION",
    "TRUSTWORTHY_END",
    "adaptation_record",
    "event",
    "pair_data",
    "retrieval_data",
    "session_end_data",
    "session_event",
    "step_events",
]


def event(session: int, name: str, **data: Any) -> dict[str, Any]:
    """A session-event line: its header, then `data` in the order given."""
    return {
        "kind": "session-event",
        "schema_version": SCHEMA_VERSION,
        "session": session,
        "event": name,
        **data,
    }


#: `event` by the name the library exports it under (`trustcli.session_event`).
session_event = event


def retrieval_data(retrieval: Retrieval, shown: int = 3) -> dict[str, Any]:
    """The retrieval record as logged (the best few cases with their similarities)."""

    def ranked(r):
        return {
            "case": r.index,
            "similarity": round(r.similarity, 6),
            "per_pair": [round(v, 6) for v in r.per_pair],
            "per_component": list(r.per_component),
            "usable": r.usable,
        }

    return {
        "considered": retrieval.considered,
        "fallback": retrieval.fallback,
        "used": None if retrieval.used is None else ranked(retrieval.used),
        "tied": retrieval.tied,
        "ranked": [ranked(r) for r in retrieval.ranked[:shown]],
        "proposed": retrieval.proposed.as_dict(),
    }


def adaptation_record(adaptation: Adaptation, scenario: Scenario) -> dict[str, Any]:
    """The kind: adaptation record `trust adapt --json` prints: the behavior left, the
    retrieval (its best ten cases) and, when explained, the explanation."""
    record: dict[str, Any] = {
        "kind": "adaptation",
        "schema_version": SCHEMA_VERSION,
        "from": adaptation.pair.behavior.as_dict(),
        "retrieval": retrieval_data(adaptation.retrieval, shown=10),
    }
    if adaptation.explanation is not None:
        record["explanation"] = explanation_data(adaptation.explanation, scenario)
    return record


def step_events(
    step: Step, record: dict[str, Any], scenario: Scenario
) -> list[tuple[str, dict[str, Any]]]:
    """(event name, data) for one trust-guided step: the run (with `record`, the run's
    record without its kind and schema version), then what the agent did after it: found B
    trustworthy, adapted at τ_U, or acted on explicit feedback."""
    events = [
        (
            "run",
            {
                "behavior_number": step.behavior_number,
                "record": record,
                "trust": step.estimate,
                "verdict": step.verdict,
                "feedback_given": step.feedback_given,
            },
        )
    ]
    adaptation = step.adaptation
    if step.verdict == "trustworthy":
        events.append(
            (
                "trustworthy",
                {
                    "behavior": step.behavior.as_dict(),
                    "trust": step.estimate,
                    "commands": step.commands,
                },
            )
        )
    elif isinstance(adaptation, Adaptation):
        data = {
            "from": step.behavior.as_dict(),
            "to": adaptation.to.as_dict(),
            "evaluated_pair": pair_data(adaptation.pair),
            "retrieval": retrieval_data(adaptation.retrieval),
        }
        if adaptation.explanation is not None:
            data["explanation"] = explanation_data(adaptation.explanation, scenario)
        events.append(("adapted", data))
    elif isinstance(adaptation, ExplicitAdaptation):
        category, phrase = adaptation.feedback
        events.append(
            (
                "explicit-adaptation",
                {
                    "feedback": {"category": category, "phrase": phrase},
                    "relationship": adaptation.fr.relationship,
                    "count": adaptation.fr.count,
                    "matched": adaptation.fr.feedback,
                    "step": adaptation.step,
                    "from": step.behavior.as_dict(),
                    "to": adaptation.to.as_dict(),
                    "evaluated_pair": pair_data(adaptation.pair),
                },
            )
        )
    return events


#: How a session ended (the session-end event's `outcome`): it found a trustworthy behavior,
#: it gave up (every behavior it may try tried, or one reached its cap of commands), or, a
#: study's session only, it ran the study's length.
TRUSTWORTHY_END, GAVE_UP, LENGTH = "trustworthy", "gave-up", "length"


def session_end_data(
    outcome: str,
    runs: int,
    behaviors: int,
    final: Behavior | None,
    past: Iterable[EvaluatedPair],
) -> dict[str, Any]:
    """The session-end event's data (docs/formats.md, "Session logs"): how it ended
    (`TRUSTWORTHY_END`, `GAVE_UP`, or `LENGTH` for a study's), the commands it ran, the
    behaviors it evaluated, B_final (or None), E_past (each pair as `pair_data` writes it),
    and whether it makes a case (`Case.of_session`). A robot of your own logs its sessions'
    ends with it, as `trust adapt --learn` does.

    Examples:
        >>> from trustcli.core.behavior import BehaviorSpace, ModifiableComponent
        >>> space = BehaviorSpace((ModifiableComponent("speed", (1.0, 2.0)),))
        >>> slow, fast = (space.behavior({"speed": v}) for v in (1.0, 2.0))
        >>> end = session_end_data("trustworthy", 7, 2, fast, [EvaluatedPair(slow, 31.5, 4)])
        >>> end["final"], end["past"], end["case"]
        ({'speed': 2.0}, [{'behavior': {'speed': 1.0}, 'time_s': 31.5, 'commands': 4}], True)
    """
    past = tuple(past)
    return {
        "outcome": outcome,
        "runs": runs,
        "behaviors": behaviors,
        "final": None if final is None else final.as_dict(),
        "past": [pair_data(pair) for pair in past],
        "case": Case.of_session(past, final) is not None,
    }
