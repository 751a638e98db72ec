"""One run record type: RunRecord says what a record holds and in what order."""

from __future__ import annotations

import json

from trustcli.files.records import RUN_KEYS, ordered, run_record
from trustcli.files.schemas import RunRecord
from trustcli.sim.engine import run_generator, simulate_run

BEHAVIOR = "speed=7.0,padding=0.2,scan_time=1.0,scan_distance=1.0"


def test_a_simulated_runs_record_is_a_run_record_in_its_order(kernels, world):
    behavior = world.scenario.space.parse_inline(BEHAVIOR)
    model = world.operator("detection-focused")
    outcomes = set()
    for r in range(8):
        result = simulate_run(world, behavior, model, run_generator(5, r), run=r, seed=5)
        record = result.record()
        outcomes.add(record["outcome"])
        assert record == run_record(result)
        keys = list(record)
        assert keys == [k for k in RUN_KEYS if k in record]
        parsed = RunRecord.model_validate_json(json.dumps(record))
        assert parsed.model_dump(exclude_unset=True).keys() == record.keys()
        with_trust = run_record(result, trust=-1.0, verdict="undecided")
        assert list(with_trust)[-2:] == ["trust", "verdict"]
    assert "interrupted" in outcomes  # the records checked include an interruption


def test_ordered_puts_by_after_operator_and_leaves_out_what_is_missing():
    record = ordered({"events": [], "operator": "human", "kind": "run", "run": 0}, by="human")
    assert list(record) == ["kind", "run", "operator", "by", "events"]
