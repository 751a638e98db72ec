"""The evaluation's per-variant generator."""

import copy
import pickle

import numpy as np
import pytest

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
