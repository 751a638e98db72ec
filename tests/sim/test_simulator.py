"""The patrol simulator: determinism, the record, and the trade-offs the model must show.

Statistical tests use fixed seeds and enough runs that the asserted direction holds with a
wide margin (the differences asserted are several standard errors); they assert a
direction, not a number.
"""

from __future__ import annotations

import json
from collections import Counter
from dataclasses import replace

import numpy as np
import pytest

from trustcli.files.records import RUN_KEYS
from trustcli.files.schemas import RunRecord
from trustcli.sim import engine, physics
from trustcli.sim.campaign import simulate
from trustcli.sim.engine import run_generator, simulate_run

pytestmark = pytest.mark.usefixtures("kernels")

BASE = {"speed": 2.0, "padding": 0.5, "scan_time": 3.0, "scan_distance": 0.5}


def behavior(world, **changes):
    return world.scenario.space.behavior({**BASE, **changes})


def passive(world):
    """An observer that never interrupts, so each run goes to the goal and counts everything."""
    model = world.operator("speed-focused")
    return replace(
        model, name="passive", p_late=0.0, p_missed=0.0, p_misclassified=0.0, p_contact=0.0
    )


def full_runs(world, runs=80, seed=11, **changes):
    b = behavior(world, **changes)
    observer = passive(world)
    return [simulate_run(world, b, observer, run_generator(seed, r)) for r in range(runs)]


def mean(results, what):
    return float(np.mean([what(r) for r in results]))


def test_a_run_is_a_function_of_its_seed(world):
    b = behavior(world)
    model = world.operator("speed-focused")
    first = simulate_run(world, b, model, run_generator(5, 3), run=3, seed=5).record()
    again = simulate_run(world, b, model, run_generator(5, 3), run=3, seed=5).record()
    other = simulate_run(world, b, model, run_generator(6, 3), run=3, seed=6).record()
    assert json.dumps(first) == json.dumps(again)
    assert json.dumps(first) != json.dumps(other)


def test_free_motion_off_pymunk_is_pymunk_bit_for_bit(world, monkeypatch):
    """Away from every shape the robot's motion is integrated without pymunk; with pymunk
    stepping every period instead, every run comes out the same, byte for byte, contacts
    included (fast, padding-free behaviors touch things)."""
    space = world.scenario.space
    rng = np.random.default_rng(4)
    behaviors = [behavior(world, speed=8.0, padding=0.1)]
    behaviors += [space.random_behavior(rng) for _ in range(5)]
    model = passive(world)

    def records():
        results = [
            simulate_run(world, b, model, run_generator(21, r), record_path=True)
            for b in behaviors
            for r in range(4)
        ]
        return [json.dumps(r.record()) for r in results], sum(r.pymunk_steps for r in results)

    free, free_steps = records()
    # Every manoeuvring period stepped by pymunk: as if a contact were always still cached.
    monkeypatch.setattr(physics, "PERSISTENCE", 10**12)
    stepped, all_steps = records()
    assert free == stepped
    assert any('"contact"' in r for r in stepped)
    assert 0 < free_steps < all_steps / 5  # pymunk did step, near things, and only there


def test_a_campaign_run_does_not_depend_on_the_campaign(world):
    b = behavior(world)
    alone = next(simulate(world, b, "speed-focused", runs=1, seed=9, first=4))
    within = list(simulate(world, b, "speed-focused", runs=6, seed=9))[4]
    assert json.dumps(alone.record()) == json.dumps(within.record())


def test_the_record_has_what_the_log_promises(world):
    results = list(simulate(world, behavior(world, speed=6.0), "speed-focused", runs=20, seed=1))
    for r in results:
        record = r.record()
        # The one run record type: every field it requires, none it does not know, in the
        # order it gives.
        RunRecord.model_validate(record)
        assert list(record) == [k for k in RUN_KEYS if k in record]
        assert record["outcome"] in ("completed", "interrupted", "failed")
        if record["outcome"] == "interrupted":
            i = record["interruption"]
            assert set(i) == {"reason", "at_s", "feedback"}
            category = world.scenario.vocabulary.category(i["feedback"]["category"])
            assert i["feedback"]["phrase"] in category.synonyms
        times = [e["t_s"] for e in record["events"]]
        assert times == sorted(times)


def test_more_padding_means_fewer_contacts(world):
    tight = full_runs(world, speed=4.0, padding=0.1)
    wide = full_runs(world, speed=4.0, padding=1.0)
    assert mean(tight, lambda r: r.contacts) > mean(wide, lambda r: r.contacts) + 0.5


def test_more_padding_means_a_longer_way(world):
    """Wider berths round every obstacle: a longer path with more bends (about +2 s at
    2 m/s, over a standard error of 0.3 s with 40 runs)."""
    assert world.planner_for(2.0).plan(world.world.start, world.world.goal) is not None
    tight = full_runs(world, padding=0.5, runs=40)
    wide = full_runs(world, padding=2.0, runs=40)
    assert mean(wide, lambda r: r.duration_s) > mean(tight, lambda r: r.duration_s) + 1.0


def misclassified(r):
    return r.false_positives + r.false_negatives


def test_a_longer_scan_misclassifies_less(world):
    short = full_runs(world, scan_time=1.0)
    long = full_runs(world, scan_time=4.0)
    assert mean(short, misclassified) > mean(long, misclassified) + 0.5
    assert mean(short, lambda r: r.false_positives) > mean(long, lambda r: r.false_positives)
    assert mean(short, lambda r: r.false_negatives) > mean(long, lambda r: r.false_negatives)


def test_a_closer_scan_misclassifies_less(world):
    far = full_runs(world, scan_distance=1.0)
    near = full_runs(world, scan_distance=0.25)
    assert mean(far, misclassified) > mean(near, misclassified) + 0.5


def test_longer_scans_take_longer(world):
    assert (
        mean(full_runs(world, scan_time=5.0, runs=30), lambda r: r.duration_s)
        > mean(full_runs(world, scan_time=0.5, runs=30), lambda r: r.duration_s) + 15
    )


def test_speed_trades_time_outs_for_misses_and_contacts(world):
    slow = full_runs(world, speed=1.0)
    fast = full_runs(world, speed=6.0)
    late = lambda r: r.duration_s > 120
    assert mean(slow, late) > mean(fast, late) + 0.5
    assert mean(fast, lambda r: r.missed) > mean(slow, lambda r: r.missed) + 0.3
    assert mean(fast, lambda r: r.contacts) > mean(slow, lambda r: r.contacts) + 0.5


def test_each_feedback_category_occurs_in_a_campaign(world):
    rng = np.random.default_rng(2)
    seen = Counter()
    for trial in range(150):
        b = world.scenario.space.random_behavior(rng)
        operator = ("speed-focused", "detection-focused")[trial % 2]
        for r in simulate(world, b, operator, runs=2, seed=trial):
            if r.interruption is not None:
                seen[r.interruption.category] += 1
    assert set(seen) == set(world.scenario.vocabulary.names), seen


def test_the_operators_find_different_behaviors_trustworthy(world):
    """Slow and careful suits the detection-focused operator, not the speed-focused one."""
    b = behavior(world, speed=1.0, scan_time=4.0, scan_distance=0.25)

    def completed(operator):
        results = list(simulate(world, b, operator, runs=40, seed=3))
        return mean(results, lambda r: r.completed)

    assert completed("detection-focused") > completed("speed-focused") + 0.5


def test_the_lent_shapes_step_as_new_ones(world):
    """A run borrows this thread's pymunk shapes and gives them back at its end; a run that
    finds them lent (another run still holds them) makes its own; either way a run with
    contacts comes out as it did alone, byte for byte."""
    import dataclasses
    import threading

    from trustcli.sim.physics import SPACE, PymunkShapes

    # A world of its own: other tests' runs may hold the shared world's shapes.
    world = dataclasses.replace(world)  # its caches are its own
    b = behavior(world, speed=8.0, padding=0.1)
    model = passive(world)
    key = ("pymunk shapes", threading.get_ident())

    def record(r):
        return json.dumps(simulate_run(world, b, model, run_generator(21, r)).record())

    first = [record(r) for r in range(4)]
    assert any('"contact"' in r for r in first)
    assert world._arrays[key].busy is False  # given back
    with PymunkShapes.lent(world) as held:  # holds the thread's shapes meanwhile
        assert held is world._arrays[key].record
        assert [record(r) for r in range(4)] == first
    assert world._arrays[key].busy is False
    assert [record(r) for r in range(4)] == first

    # A run that raises once pymunk has stepped it gives them back too, its space taken down.
    touching = next(r for r in range(4) if '"contact"' in first[r])
    original = engine.execute

    def failing(inputs, log_rows, path_rows, pym, u, at, seeds, ended):
        objects = original(inputs, log_rows, path_rows, pym, u, at, seeds, ended)[1].objects
        # Interrupted with its space up (Ctrl-C in plain-Python mode, inside a step).
        physics.open_space(pym, objects, world.robot.mass_kg, *world.world.start)
        raise KeyboardInterrupt

    engine.execute = failing
    try:
        with pytest.raises(KeyboardInterrupt):
            simulate_run(world, b, model, run_generator(21, touching))
    finally:
        engine.execute = original
    assert world._arrays[key].busy is False
    assert world._arrays[key].record[SPACE] == 0
    assert [record(r) for r in range(4)] == first


def test_a_remade_operator_model_is_never_taken_for_an_old_one(world):
    """What a run reads of its operator is kept between runs, by the model's fields: a model
    made anew (CPython may give it a freed one's id) gets its own probabilities."""
    b = behavior(world, speed=8.0, padding=0.1)
    base = world.operator("speed-focused")
    records = []
    for p in (1.0, 0.0, 1.0, 0.0):
        model = replace(base, p_late=p, p_missed=p, p_misclassified=p, p_contact=p)
        records.append(json.dumps(simulate_run(world, b, model, run_generator(3, 1)).record()))
        del model
    assert records[0] == records[2] and records[1] == records[3]
    assert records[0] != records[1]


def key(run):
    """What an agent is told of a run, and which run it was."""
    i = run.interruption
    said = None if i is None else (i.reason, i.at_s, i.category, i.phrase)
    return run.run, run.seed, run.outcome, run.duration_s, run.failure, said


@pytest.mark.parametrize("room", ["as shipped", "too little"])
def test_runs_in_one_call_are_the_runs_one_at_a_time(world, room, monkeypatch):
    """`simulate_runs` gives each run's outcome as `simulate_run` of its seed would, bit for
    bit, for behaviors that complete, get interrupted for every reason and fail; with too
    little room for draws and for the log (so most runs stop short inside the call and run
    again alone), and with seeds whose words are of different sizes (run alone)."""
    if room == "too little":
        monkeypatch.setattr(engine, "CHUNK", 16)
        monkeypatch.setattr(engine, "_LOG_ROWS", 4)
    alone = []  # the runs that stopped short inside the call, run again alone
    monkeypatch.setattr(
        engine, "simulate_run", lambda *a, **k: alone.append(a[3]) or simulate_run(*a, **k)
    )
    rng = np.random.default_rng(5)
    space = world.scenario.space
    ways = set()
    for b in [
        behavior(world, speed=8.0, padding=0.1),
        *(space.random_behavior(rng) for _ in range(5)),
    ]:
        for name in world.operators:
            model = world.operator(name)
            seeds = [engine.RunSeed(31, (4, 9, 0, n)) for n in range(5)]
            seeds += [engine.RunSeed(2**40, (4, 9, 0, 5)), engine.RunSeed(31, (6,))]
            many = engine.simulate_runs(world, b, model, seeds, run=3, seed=31)
            one = [
                simulate_run(world, b, model, s, run=3 + n, seed=31) for n, s in enumerate(seeds)
            ]
            assert [key(r) for r in many] == [key(r) for r in one]
            ways |= {
                (r.outcome, r.interruption.reason if r.interruption else r.failure) for r in one
            }
    assert {w[0] for w in ways} == {"completed", "interrupted", "failed"}, ways
    assert (len(alone) > 50) if room == "too little" else not alone


def test_a_silent_operator_never_interrupts_and_keeps_the_rest():
    """Every interruption probability (each `p_` field, whatever fields are added) is 0; the
    rest (its time limit, its feedback, its name) is the operator's."""
    from dataclasses import fields

    from tests.conftest import PATROL
    from trustcli.sim.world import load_patrol

    operator = load_patrol(PATROL).operator("detection-focused")
    quiet = operator.silent()
    for f in fields(operator):
        expected = 0.0 if f.name.startswith("p_") else getattr(operator, f.name)
        assert getattr(quiet, f.name) == expected, f.name
    assert any(getattr(operator, f.name) > 0 for f in fields(operator) if f.name.startswith("p_"))
