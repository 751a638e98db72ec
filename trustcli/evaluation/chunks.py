"""What a worker runs, a task of an experiment's trials or of its comparators' fitting
campaign, and what it sends back: for trials, a `Chunk`, the trials as their repetition file
holds them and their tally, so that the parent only joins and adds."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

from trustcli.evaluation.resume import trial_text
from trustcli.evaluation.summary import tally
from trustcli.evaluation.trials import LOADED, fitting_observations, keep_comparators, run_trial


@dataclass(frozen=True)
class Chunk:
    """Trials `first` … `first` + len(`texts`) − 1 of one repetition, as the worker that ran
    them sends them back: each trial's text as its repetition file holds it
    (`resume.trial_text`, which the file's checksum reads too) and the trials' tally
    (`summary.tally`).

    The parent joins the texts into the repetition's file and adds up the tallies for the
    figures; it never unpickles, serialises or scores a trial the workers ran (only those
    `--resume` reads from their files). On two cores whatever the parent does while the
    trials run is taken from a worker, and what it did at the end (the last repetition's file
    and every repetition's figures) was time no worker ran."""

    first: int
    texts: list[str]
    counts: Counter


def run_chunk(task: tuple) -> Chunk:
    """Trials first … last − 1 of one repetition, on whichever worker gets them; with the
    comparators fitted once by the parent (None when the experiment has none)."""
    path, overrides, digest, repetition, first, last, comparators = task
    experiment = LOADED.get(path, overrides, digest)
    if comparators is not None:
        keep_comparators(digest, comparators)
    trials = [run_trial(experiment, repetition, k) for k in range(first, last)]
    return Chunk(first, [trial_text(trial) for trial in trials], tally(trials, experiment.variants))


def fit_chunk(task: tuple) -> list:
    """The observations of trials first … last − 1 of the comparators' fitting campaign."""
    path, overrides, digest, first, last = task
    return fitting_observations(LOADED.get(path, overrides, digest), first, last)
