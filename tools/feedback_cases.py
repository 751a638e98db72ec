"""Keep of session logs only what feedback cases need: casebases/patrol-random-feedback.jsonl.

A full session log holds every run's objects and events (4.6 MB for the Patrol Random
sessions). A feedback case ⟨f, B_at, B_final⟩ (trustcli/core/context.py) needs only each
given piece of feedback with the behavior it was given under, and each session's B_final.
This writes those events, still a session log (kind: session-event): `trust learn-feedback`
learns the same base from it as from the full log (a test checks it).

    python tools/feedback_cases.py SESSIONS.jsonl OUT.jsonl
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from trustcli.files.write import write_atomic  # noqa: E402


def trimmed(lines):
    """The session-start, given-feedback run and session-end events, cut to their fields."""
    for line in lines:
        if not line.strip():
            continue
        event = json.loads(line)
        head = {k: event[k] for k in ("kind", "schema_version", "session", "event")}
        if event["event"] == "session-start":
            yield {**head, "operator": event["operator"], "seed": event["seed"]}
        elif event["event"] == "run" and event.get("feedback_given"):
            record = event["record"]
            yield {
                **head,
                "feedback_given": True,
                "record": {
                    "behavior": record["behavior"],
                    "interruption": {"feedback": record["interruption"]["feedback"]},
                },
            }
        elif event["event"] == "session-end":
            yield {**head, "final": event.get("final")}


def main(sessions: str, out: str) -> None:
    text = Path(sessions).read_text(encoding="utf-8")
    events = trimmed(text.splitlines())
    write_atomic(
        Path(out),
        "".join(json.dumps(e, ensure_ascii=False, separators=(",", ":")) + "\n" for e in events),
    )


if __name__ == "__main__":
    main(*sys.argv[1:])
