"""A run's record (kind: run, one JSON line of `trust simulate`), made in one place.

`RunRecord` (files/schemas.py) is the one type that says what a run's record holds and in
what order; `run_record` writes a simulated run as one, and `ordered` puts any run record's
keys (a study's cut or watched run, with who watched) in that order. The session log's
`run` events carry the same record, without its kind and schema version.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from trustcli.files.schemas import SCHEMA_VERSION, RunRecord

if TYPE_CHECKING:
    from trustcli.sim.engine import RunResult

__all__ = ["RUN_KEYS", "ordered", "run_record"]

#: A run record's keys in the order written: the kind and version first, then RunRecord's.
RUN_KEYS: tuple[str, ...] = (
    "kind",
    "schema_version",
    *(k for k in RunRecord.model_fields if k not in ("kind", "schema_version")),
)


def ordered(record: dict[str, Any], **extra: Any) -> dict[str, Any]:
    """`record` with `extra` (e.g. `by`, `trust`, `verdict`) and its keys in RUN_KEYS' order;
    keys it does not have are left out."""
    record = {**record, **extra}
    return {k: record[k] for k in RUN_KEYS if k in record}


def run_record(result: RunResult, **extra: Any) -> dict[str, Any]:
    """The record of a simulated run: times [s] to 1 ms, positions [m] to 1 mm; `extra` as in
    `ordered`."""
    record: dict[str, Any] = {
        "kind": "run",
        "schema_version": SCHEMA_VERSION,
        "run": result.run,
        "seed": result.seed,
        "behavior": result.behavior.as_dict(),
        "operator": result.operator,
        "outcome": result.outcome,
        "duration_s": round(result.duration_s, 3),
        "contacts": result.contacts,
        "missed": result.missed,
        "false_positives": result.false_positives,
        "false_negatives": result.false_negatives,
        "classified": result.classified,
    }
    if result.interruption is not None:
        i = result.interruption
        record["interruption"] = {
            "reason": i.reason,
            "at_s": round(i.at_s, 3),
            "feedback": {"category": i.category, "phrase": i.phrase},
        }
    if result.failure is not None:
        record["failure"] = result.failure
    record["objects"] = [
        {
            "position": [round(o.position[0], 3), round(o.position[1], 3)],
            "appearance": o.appearance.name,
            "dangerous": o.dangerous,
            "said": result.said.get(o.index),
        }
        for o in result.objects
    ]
    record["events"] = result.events
    return ordered(record, **extra) if extra else record
