"""`trust study replay`: re-run a session from its log and check it reproduces exactly.

The session log holds every action of the participant that the agent saw: each run's record
says where it was cut (the click's exact time and the events the page had shown) and with
which feedback. Replaying runs the study's driver on those actions alone, from the study's
seed, and compares what it logs, event for event, with the log.
"""

from __future__ import annotations

import json
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from trustcli.errors import InputError
from trustcli.files.events import LENGTH
from trustcli.files.read import read_text
from trustcli.files.records import ordered
from trustcli.study.driver import Driver, session_state
from trustcli.study.live import cut_record, watched_record
from trustcli.study.phases import RUN
from trustcli.study.spec import Study
from trustcli.study.store import Store


@dataclass(frozen=True)
class Replay:
    events: int
    runs: int
    differences: list[str]
    code_then: str | None
    code_now: str

    @property
    def exact(self) -> bool:
        return not self.differences


def read_log(path: str | Path) -> list[dict[str, Any]]:
    events = []
    for number, line in enumerate(read_text(Path(path)).splitlines(), start=1):
        if not line.strip():
            continue
        try:
            event = json.loads(line)
        except json.JSONDecodeError as error:
            raise InputError(f"not valid JSON ({error.msg})", str(path), f"line {number}") from None
        if not isinstance(event, dict) or event.get("kind") != "session-event":
            raise InputError("not a session event", str(path), f"line {number}")
        events.append(event)
    if not events or events[0]["event"] != "session-start" or "participant" not in events[0]:
        raise InputError(
            "not the log of a study session (no session-start of `trust study`)", str(path)
        )
    return events


def replay(study: Study, path: str | Path) -> Replay:
    """Re-run the session logged in `path` with `study`; the differences found."""
    log = read_log(path)
    start = log[0]
    if start.get("study") != study.name:
        raise InputError(
            f"a session of study '{start.get('study')}', not '{study.name}'", str(path)
        )
    if start.get("inputs") != study.hashes:
        changed = sorted(
            k
            for k in set(start.get("inputs", {})) | set(study.hashes)
            if start.get("inputs", {}).get(k) != study.hashes.get(k)
        )
        raise InputError(
            f"the study's inputs changed since the session ({', '.join(changed)})", str(path)
        )
    with tempfile.TemporaryDirectory() as folder:
        store = Store(folder)
        try:
            driver = Driver(study, store)
            mine = _rerun(driver, start, log)
        finally:
            store.close()
    differences = []
    for k, (got, want) in enumerate(zip(mine, log)):
        keys = sorted((set(got) | set(want)) - {"code"})
        wrong = [key for key in keys if got.get(key) != want.get(key)]
        if wrong:
            differences.append(f"event {k} ({want['event']}): {', '.join(wrong)} differ")
    if len(mine) != len(log):
        differences.append(f"the replay logged {len(mine)} events, the log {len(log)}")
    runs = sum(e["event"] == "run" for e in log)
    return Replay(len(log), runs, differences, start.get("code"), driver.version)


def _rerun(driver: Driver, start: dict, log: list[dict]) -> list[dict]:
    state = session_state(RUN, start["session"], start["participant"], start["condition"],
                          start["by"], start["operator"])  # fmt: skip
    logged: list = []
    driver.steps.start_main(state, logged)
    for event in log:
        if event["event"] != "run" or state["end"] is not None:
            continue
        record = event["record"]
        live = driver.live("", state)
        if record["outcome"] == "interrupted" and record["interruption"]["reason"] == "human":
            click = record["events"][-1]
            feedback = record["interruption"]["feedback"]
            cut = cut_record(
                live,
                click["click_s"],
                len(record["events"]) - 1,
                feedback["category"],
                feedback["phrase"],
                operator=state["operator"],
                text=click.get("text"),
            )
            duration = click["click_s"]
        else:
            cut, duration = watched_record(live, operator=state["operator"]), live.duration_s
        driver.steps.agent_step(state, ordered(cut, by=state["by"]), duration, logged)
        state["queue"] = []
        if state["end"] is None:
            state["phase"] = RUN
    ended = log[-1]["event"] == "session-end" and log[-1]["outcome"] == LENGTH
    if ended and state["end"] is None:
        state["end"] = LENGTH
        logged.append((None, driver.steps.end_event(state)))
    return [data for _, data in logged]
