"""The evaluation's per-variant generator."""

import copy
import pickle

import numpy as np
import pytest

from trustcli.sim import compiled
from trustcli.sim.draws import RunSeed, SeededGenerator

KEY = (0, 3, 2, 12345)


def generator():
    return np.random.default_rng(np.random.SeedSequence(2017, spawn_key=KEY))


def test_a_variants_generator_is_made_on_its_first_draw_and_draws_as_the_generator():
    """The stand-in a built-in selector gets draws what the variant's generator would, makes
    it only when drawn from, and copies and pickles like a plain object."""
    lazy = SeededGenerator(RunSeed(2017, KEY))
    assert lazy._at is None and lazy._numpy is None
    copied = pickle.loads(pickle.dumps(copy.copy(lazy)))
    real = generator()
    assert [int(lazy.integers(7)) for _ in range(20)] == [int(real.integers(7)) for _ in range(20)]
    assert lazy._at is not None
    assert int(copied.integers(1000)) == int(generator().integers(1000))


def test_trials_run_with_the_loaded_objects_out_of_the_collectors_reach_and_give_them_back():
    """`collector_spared` freezes what the process holds for the block (`gc.freeze`) and
    gives it back to the collector after, even when the block raises."""
    import gc

    from trustcli.evaluation.trials import collector_spared

    gc.unfreeze()
    assert gc.get_freeze_count() == 0
    with collector_spared():
        assert gc.get_freeze_count() > 0
    assert gc.get_freeze_count() == 0
    try:
        with collector_spared():
            raise KeyError("stop")
    except KeyError:
        pass
    assert gc.get_freeze_count() == 0


@pytest.mark.usefixtures("kernels")
def test_a_trials_runs_come_in_calls_up_to_each_possible_verdict(monkeypatch):
    """A trial of the paper's protocol (τ = ±5, uniform weights) asks for its runs in one
    call up to each point where a verdict is possible: five at first, then as many as the
    estimate is from the nearer threshold; never a run the agent does not read."""
    from tests.conftest import ROOT
    from trustcli.evaluation import trials
    from trustcli.evaluation.experiment import load_experiment

    experiment = load_experiment(ROOT / "scenarios" / "paper.yaml", trials=12, repetitions=1)
    calls = []
    original = trials.simulate_runs

    def counted(patrol, behavior, operator, seeds, **kwargs):
        calls.append(len(seeds))
        return original(patrol, behavior, operator, seeds, **kwargs)

    monkeypatch.setattr(trials, "simulate_runs", counted)
    for k in range(12):
        calls.clear()
        result, _, _ = trials.simulate_trial(experiment, 0, k)
        assert calls[0] == 5 and sum(calls) == result["runs"], (calls, result["runs"])
        assert len(calls) < result["runs"] or result["runs"] == 5


@pytest.mark.usefixtures("kernels")
def test_a_trial_is_the_same_with_its_runs_made_one_at_a_time(monkeypatch):
    """The runs made ahead in one call (up to each possible verdict) are the runs made one
    at a time: the trial's record is the same with a bound of 1, and with one too high (the
    runs past the verdict are never read)."""
    from tests.conftest import ROOT
    from trustcli.evaluation import trials
    from trustcli.evaluation.experiment import load_experiment

    experiment = load_experiment(ROOT / "scenarios" / "paper.yaml", trials=12, repetitions=1)
    batched = [trials.simulate_trial(experiment, 0, k)[0] for k in range(12)]
    for bound in (1, 40):
        monkeypatch.setattr(trials, "fewest_to_verdict", lambda trust, commands, b=bound: b)
        assert [trials.simulate_trial(experiment, 0, k)[0] for k in range(12)] == batched


#: A fresh process that has run no patrol runs an experiment with `run_experiment` on one
#: worker, as from Python (no command line's `compile_kernels` first), its tasks wrapped to
#: write down, in the worker, what it has loaded (each kernel's compiled versions, the
#: patrol's planners) before and after each.
_WORKER_START = """
import json, os, sys, tempfile
from pathlib import Path
from trustcli.evaluation import run
from trustcli.evaluation.experiment import load_experiment
from trustcli.sim.compiled import KERNELS

experiment = load_experiment(Path(sys.argv[1]), trials=6, repetitions=1)
ORIGINAL = {"run": run.run_chunk, "fit": run.fit_chunk}


def loaded():
    kernels = {name: len(kernel.overloads) for name, kernel in KERNELS.items()}
    return kernels, sorted(experiment.patrol._planners)


def noted(kind, task):
    before = loaded()
    out = ORIGINAL[kind](task)
    with open(sys.argv[2], "a") as seen:
        seen.write(json.dumps([os.getpid(), kind, before, loaded()]) + "\\n")
    return out


def run_chunk(task):
    return noted("run", task)


def fit_chunk(task):
    return noted("fit", task)


assert not loaded()[0]["trustcli.sim.mission.execute"], "this process has run a patrol already"
run.run_chunk, run.fit_chunk = run_chunk, fit_chunk
with tempfile.TemporaryDirectory() as out:
    run.run_experiment(experiment, Path(out), workers=1)
print(os.getpid())
"""


@pytest.mark.usefixtures("kernels")
@pytest.mark.skipif(compiled.PURE_PYTHON, reason="nothing is compiled in plain Python")
def test_a_pools_workers_start_with_what_their_trials_use_loaded(tmp_path):
    """`run_experiment` from Python, as from the command line, has the process its pool
    forks from load the kernels (`executor_for` calls `compile_kernels`) and build every
    planner a run can ask for (`plan_ahead`): a worker's tasks, the comparators' fitting
    campaign's and the trials', then load no kernel (from the cache, or on a cold one compile
    it) and build no planner of their own."""
    import json
    import subprocess
    import sys

    from tests.conftest import ROOT

    seen = tmp_path / "seen.jsonl"
    done = subprocess.run(
        [sys.executable, "-c", _WORKER_START, str(ROOT / "tests" / "data" / "portable.yaml"),
         str(seen)],
        capture_output=True, text=True, cwd=ROOT,
        timeout=600,  # a bound for a hang, not a measure
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    tasks = [json.loads(line) for line in seen.read_text().splitlines()]
    assert {kind for _, kind, _, _ in tasks} == {"fit", "run"}
    assert str(tasks[0][0]) != done.stdout.split()[-1]  # run by a worker, not the parent
    first, last = tasks[0][2], tasks[-1][3]
    assert first[0]["trustcli.sim.mission.execute"] >= 1
    assert last == first


@pytest.mark.parametrize(
    "repetitions, trials, workers, alone",
    [
        (1, 400, 2, False),
        (25, 1000, 2, False),
        (5, 60, 1, False),
        (1, 400, 1, False),  # a Dask cluster of one at the start, which may grow
        (1, 400, 1, True),  # a pool of one
        (5, 60, 1, True),
        (3, 7, 4, False),
    ],
)
def test_the_tasks_hold_every_trial_once_in_order_and_shrink_at_the_end(
    repetitions, trials, workers, alone
):
    """`task_bounds`: each repetition's trials 0 … trials − 1 once, in order, in tasks of at
    most TRIALS_PER_TASK, the last few small unless a worker is alone (a worker's last task
    ends close to the others'), none but a repetition's last below FEWEST_PER_TASK."""
    from trustcli.evaluation.run import FEWEST_PER_TASK, TRIALS_PER_TASK, task_bounds

    todo = list(range(repetitions))
    bounds = list(task_bounds(todo, trials, workers, alone=alone))
    for r in todo:
        mine = [(first, last) for rr, first, last in bounds if rr == r]
        assert [first for first, _ in mine] == [0, *[last for _, last in mine[:-1]]]
        assert mine[-1][1] == trials
        assert all(0 < last - first <= TRIALS_PER_TASK for first, last in mine)
        assert all(last - first >= FEWEST_PER_TASK for first, last in mine if last < trials)
    assert [rr for rr, _, _ in bounds] == sorted(rr for rr, _, _ in bounds)
    sizes = [last - first for _, first, last in bounds]
    if alone:  # nothing to end together with: every task but a repetition's last is full
        assert all(last - first == TRIALS_PER_TASK for _, first, last in bounds if last < trials)
    elif repetitions * trials > 4 * TRIALS_PER_TASK * workers:
        assert sizes[0] == TRIALS_PER_TASK and max(sizes[-3:]) <= FEWEST_PER_TASK


def test_a_pool_wound_down_has_its_workers_gone_when_it_is_left():
    """`wind_down` lets a pool's workers exit while its process goes on; `executor_for`
    waits for them at its end, whether the block ends normally or by an error (whose
    workers are killed). Twice is once, and a Dask executor is left alone."""
    import os

    from trustcli.evaluation.executors import executor_for, wind_down

    with executor_for(2, None) as (pool, _):
        assert pool.submit(os.getpid).result() != os.getpid()
        processes = list(pool._processes.values())
        wind_down(pool)
        wind_down(pool)
    assert processes and all(p.exitcode is not None for p in processes)

    with pytest.raises(ZeroDivisionError), executor_for(2, None) as (pool, _):
        pool.submit(os.getpid).result()
        processes = list(pool._processes.values())
        wind_down(pool)
        1 / 0  # noqa: B018 (an error after the wind-down)
    assert processes and all(p.exitcode is not None for p in processes)

    wind_down(object())  # not a process pool: nothing to do


def test_a_wind_down_whose_thread_cannot_start_leaves_the_error_it_met(monkeypatch):
    """A thread that fails to start (a process limit) is not kept: the block's error is that
    failure, and the pool is shut down and its workers killed as for any error."""
    import os
    import threading

    from trustcli.evaluation.executors import _WINDING, executor_for, wind_down

    def refuse(self):
        raise RuntimeError("can't start new thread")

    with pytest.raises(RuntimeError, match="can't start"), executor_for(2, None) as (pool, _):
        pool.submit(os.getpid).result()
        processes = list(pool._processes.values())
        monkeypatch.setattr(threading.Thread, "start", refuse)
        try:
            wind_down(pool)
        finally:
            monkeypatch.undo()
    assert pool not in _WINDING and pool._shutdown_thread
    # Killed at once, and reaped by the pool's own thread, which may take the exit status a
    # moment before it records it (a join here meanwhile sees no child): asked until it has.
    import time

    deadline = time.monotonic() + 60
    while any(p.exitcode is None for p in processes) and time.monotonic() < deadline:
        for process in processes:
            process.join(timeout=0.05)
    assert all(p.exitcode is not None for p in processes)
