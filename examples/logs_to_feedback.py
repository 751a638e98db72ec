"""A feedback base learned from your robot's own logs.

`trust learn-feedback` learns ⟨f, R, cnt⟩ from session logs (JSON Lines of kind:
session-event, docs/formats.md): each piece of feedback f the operator gave while the robot
behaved as B counts once for R = relationship(B, B_final), B_final being the behavior the
robot's search went on to find trustworthy (paper §3, its ref. [2]). A robot that is not our
simulator logs its own way; this script converts one simple log format into session events,
then learns the base from them, as the command would:

    python examples/logs_to_feedback.py examples/robot-log.csv robot-sessions.jsonl
    trust learn-feedback robot-sessions.jsonl --scenario examples/delivery-robot.yaml \
        --out delivery-feedback.yaml

The log format (examples/robot-log.csv; lines starting with # are comments), one row per
command the robot ran and one row when a search for a trusted behavior ended:

    session    any id of one search: from a starting behavior, through the robot's
               adaptations, to a behavior the operator trusts (or to giving up)
    time_s     when the row happened [s] since the session started
    event      command (a command ended), trusted (the behavior in use is trusted: the
               session's B_final) or gave-up (the session ended without one)
    outcome    for a command: completed, interrupted or failed
    phrase     what the operator said when interrupting, word for word; empty if nothing
    <one column per component of the scenario>   the behavior in use, as its values

Run it: python examples/logs_to_feedback.py  (docs/tutorial.md walks through it)
"""

from __future__ import annotations

import csv
import json
import sys
from collections.abc import Iterator
from pathlib import Path

import trustcli as t

HERE = Path(__file__).resolve().parent
COLUMNS = ("session", "time_s", "event", "outcome", "phrase")


def session_events(log: Path, scenario: t.Scenario) -> Iterator[dict]:
    """The session-event lines of a robot log in the format above, session by session.

    A run event carries a run record with what learn-feedback reads (the behavior, the
    interruption and its feedback) and what a person reads (outcome, duration); the
    simulator's own records hold more (the objects, the timed events), which a robot of
    yours need not have.

    Raises:
        t.InputError: a row that does not fit the format, named by its line.
    """
    rows = _rows(log, scenario)
    sessions: dict[str, list[tuple[int, dict]]] = {}
    for line, row in rows:
        sessions.setdefault(row["session"], []).append((line, row))
    for number, (name, session) in enumerate(sessions.items()):
        first = _behavior(session[0], scenario, log)
        yield t.session_event(number, "session-start", robot_session=name, initial=first.as_dict())
        behaviors, last_time, final, runs = [first], 0.0, None, 0
        # E_past: each behavior the robot left, with the time [s] and the commands it ran
        # with it (what a case ⟨E_past, B_final⟩ is retrieved by).
        past, since, commands = [], 0.0, 0
        for line, row in session:
            behavior = _behavior((line, row), scenario, log)
            if behavior != behaviors[-1]:
                past.append(t.EvaluatedPair(behaviors[-1], last_time - since, commands))
                behaviors.append(behavior)
                since, commands = last_time, 0
            if row["event"] == "command":
                record = _run_record(line, row, behavior, last_time, scenario, log)
                runs += 1
                commands += 1
                yield t.session_event(
                    number, "run", behavior_number=len(behaviors), record=record,
                    feedback_given="interruption" in record or None,
                )  # fmt: skip
                last_time = float(row["time_s"])
            else:
                final = behavior if row["event"] == "trusted" else None
        if final is None:  # given up: the last behavior was left too
            past.append(t.EvaluatedPair(behaviors[-1], last_time - since, commands))
        end = t.session_end_data(
            "trustworthy" if final else "gave-up", runs, len(behaviors), final, past
        )
        yield t.session_event(number, "session-end", **end)


def _rows(log: Path, scenario: t.Scenario) -> list[tuple[int, dict]]:
    """(line number, row) for each row of the log, its header checked."""
    lines = log.read_text(encoding="utf-8").splitlines()
    numbered = [(i, text) for i, text in enumerate(lines, start=1) if not text.startswith("#")]
    reader = csv.DictReader(text for _, text in numbered)
    wanted = (*COLUMNS, *scenario.space.names)
    missing = [c for c in wanted if c not in (reader.fieldnames or ())]
    if missing:
        raise t.InputError(f"no column {', '.join(missing)}", source=str(log))
    rows = []
    for (number, _), row in zip(numbered[1:], reader):
        if row["event"] not in ("command", "trusted", "gave-up"):
            raise t.InputError(f"unknown event {row['event']!r}", source=str(log),
                               place=f"line {number}")  # fmt: skip
        rows.append((number, row))
    return rows


def _behavior(numbered: tuple[int, dict], scenario: t.Scenario, log: Path) -> t.Behavior:
    line, row = numbered
    try:
        return scenario.space.behavior({name: row[name] for name in scenario.space.names})
    except t.InputError as error:
        raise error.within(source=str(log), place=f"line {line}") from None


def _run_record(line, row, behavior, last_time, scenario, log) -> dict:
    """A run record (kind: run without its header) of one command row."""
    if row["outcome"] not in ("completed", "interrupted", "failed"):
        raise t.InputError(f"unknown outcome {row['outcome']!r}", source=str(log),
                           place=f"line {line}")  # fmt: skip
    record = {
        "behavior": behavior.as_dict(),
        "outcome": row["outcome"],
        "duration_s": round(float(row["time_s"]) - last_time, 3),
    }
    if row["outcome"] == "interrupted" and row["phrase"]:
        try:
            category = scenario.vocabulary.category_of(row["phrase"]).name
        except t.InputError as error:
            raise error.within(source=str(log), place=f"line {line}, phrase") from None
        record["interruption"] = {
            "reason": "human",  # a person stopped the robot (as in `trust study`)
            "at_s": record["duration_s"],
            "feedback": {"category": category, "phrase": row["phrase"]},
        }
    return record


def main(argv: list[str]) -> None:
    log = Path(argv[0]) if argv else HERE / "robot-log.csv"
    out = Path(argv[1]) if len(argv) > 1 else Path("robot-sessions.jsonl")
    scenario = t.load_scenario(HERE / "delivery-robot.yaml")
    events = list(session_events(log, scenario))
    out.write_text("".join(json.dumps(e) + "\n" for e in events), encoding="utf-8")
    sessions = sum(e["event"] == "session-start" for e in events)
    print(f"{log.name}: {sessions} sessions, {len(events)} session events → {out}")

    # What `trust learn-feedback` does with them, through the library:
    observations = t.read_session_logs([out], scenario)
    base = t.FeedbackBase.learned(observations, scenario)
    print(f"{len(base)} feedback relationships from {len(observations)} pieces of feedback,"
          f" R over {', '.join(scenario.space.names)}:")  # fmt: skip
    for fr in list(base)[:8]:
        print(f"  {fr.relationship}  {fr.count:3}  {fr.feedback} ({fr.category})")


if __name__ == "__main__":
    try:
        main(sys.argv[1:])
    except t.InputError as error:  # a row that does not fit: one line, as trust says it
        print(f"error: {error}", file=sys.stderr)
        sys.exit(2)
