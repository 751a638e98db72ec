"""Run an experiment: its trials in tasks on a process pool or a Dask cluster (`executors`),
each repetition saved as it finishes (`resume`), then results.json from the figures of every
repetition (`summary`) and timing.json.

Determinism: every trial is a function of (experiment, repetition, trial) (see `trials`), a
repetition's trials are put in trial order before its file is written, and its figures are
made from sums of integer counts (`summary.tally`), which no order of adding changes: the same
seed gives the same files with one worker, many, or a Dask cluster, whatever task ran a trial.
"""

from __future__ import annotations

import functools
import json
import time
from collections import Counter
from collections.abc import Callable, Iterator
from concurrent.futures import Executor
from contextlib import contextmanager
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any

from trustcli.errors import WriteFailed
from trustcli.evaluation.chunks import Chunk, fit_chunk, run_chunk
from trustcli.evaluation.comparators import fit_for
from trustcli.evaluation.executors import (
    EvaluationStopped,
    check_cluster,
    dask_workers,
    executor_for,
    task_result,
    wind_down,
)
from trustcli.evaluation.experiment import Experiment
from trustcli.evaluation.report_md import FIGURES
from trustcli.evaluation.resume import prepare_folder, save_repetition_texts
from trustcli.evaluation.summary import metrics, summarise, tally
from trustcli.evaluation.trials import LOADED, collector_spared
from trustcli.files.write import write_atomic, write_atomic_replacing
from trustcli.sim.engine import plan_ahead
from trustcli.stopping import HELD, Terminated, exit_code, signal_name

#: Trials per task, at most: enough that handing a task over (pickling it and its results,
#: in the parent and in the worker) costs little beside the trials (about 1.5 ms of the
#: parent's CPU a task, which on two cores the workers lose; a trial takes about 2 ms), few
#: enough that progress moves often and a stop is quick (a task is about 0.1 s).
TRIALS_PER_TASK = 50
#: Trials per task, at least, when the run nears its end (`task_bounds`).
FEWEST_PER_TASK = 5
#: Near the end a task holds 1/(this × workers) of the trials left, so that the workers'
#: last tasks end close together, rather than one worker running a long last task alone.
_SHARE_OF_WHAT_IS_LEFT = 4
#: Tasks in flight per worker: enough to keep every worker busy, few enough that Ctrl-C
#: or a lost cluster stops the run within about two tasks per worker.
IN_FLIGHT_PER_WORKER = 2


def check_outputs(experiment: Experiment, out: Path) -> None:
    """InputError when a file the run writes, or a repetition file or figure it may remove,
    is one of the files the experiment reads (an experiment saved as OUT/results.json, a
    case base as OUT/timing.json, a base kept in OUT/repetitions/), by path or by inode; or
    when a file it writes cannot be written (a FIFO, a folder in its place)."""
    from trustcli.errors import InputError
    from trustcli.files.preconditions import check_outputs_writable, refuse_overwriting_inputs

    # Every figure's name, whatever the format asked for: one of another format is removed
    # when the results change (`write_atomic_replacing`).
    written = ["results.json", "timing.json", "report.md", ".lock", *FIGURES]
    outputs = {str(out / name): out / name for name in written}
    refuse_overwriting_inputs(outputs, experiment.files.values())
    check_outputs_writable(out, ("results.json", "timing.json", "report.md"))
    folder = (out / "repetitions").resolve()
    for role, path in experiment.files.items():
        if path.parent == folder:
            raise InputError(
                f"the folder holds the experiment's {role} ({path.name}), which a run may"
                " remove: name another --out",
                source=str(out),
            )


@functools.cache
def package_versions() -> dict[str, str]:
    """The installed versions of the packages results depend on, looked up once per process
    (the modules it runs were imported from those). Reading their metadata takes about
    8 ms, which `_collect` spends while the first trials run."""
    out = {}
    for name in ("trustcli", "numpy", "scipy", "pymunk", "pydantic"):
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            out[name] = "not installed"
    return out


@contextmanager
def folder_lock(out: Path):
    """Hold `out/.lock` for the run; a second run into the same folder is refused at once,
    naming the process that holds it. The lock goes with the process, however it ends; the
    file stays (removed at the end, it could be removed under a run that has just opened it,
    which would then hold a lock on a file no later run sees)."""
    import fcntl
    import os
    import socket

    from trustcli.errors import InputError

    path = out / ".lock"
    handle = open(path, "a+", encoding="utf-8")  # noqa: SIM115 (held for the whole run)
    try:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.seek(0)
            holder = handle.read().strip() or "another process"
            raise InputError(
                f"another evaluation is writing into this folder ({holder}); wait for it, or"
                " choose another --out",
                source=str(out),
            ) from None
        handle.seek(0)
        handle.truncate()
        handle.write(
            f"pid {os.getpid()} on {socket.gethostname()} since"
            f" {time.strftime('%Y-%m-%d %H:%M:%S')}\n"
        )
        handle.flush()
        yield
    finally:
        handle.close()


def run_experiment(
    experiment: Experiment,
    out: Path,
    *,
    workers: int,
    scheduler: str | None = None,
    resume: bool = False,
    progress: Callable[[int], None] | None = None,
    note: Callable[[str], None] = lambda text: None,
) -> dict[str, Any]:
    """Run every repetition not already in `out/repetitions`, then write the results
    (results.json and timing.json; `write_report` draws the figures and report.md from them).

    `workers` processes on this machine run the trials, or the workers of the Dask cluster
    whose scheduler is at `scheduler` ("tcp://host:8786"); each loads the experiment from
    its files, as `load_experiment` loaded it here (its `overrides`), and refuses to run if
    they changed. `progress` is called with the trials done since its last call; `note`
    with each line to tell (a repetition file recomputed, say).

    `out` is checked first (`check_outputs`: no file the run writes or removes is one it
    reads). The executor (and so a Dask scheduler) is reached before anything is written to `out`;
    then `out` is locked, repetition files not part of this run are removed (all of them
    without `resume`; with it, those whose recorded inputs differ), and each repetition is
    saved as soon as its last trial is in. Raises EvaluationStopped when interrupted or when
    the cluster is lost, with the finished repetitions saved.
    """
    check_outputs(experiment, out)
    folder = out / "repetitions"
    started = time.perf_counter()
    path = str(experiment.path.resolve())
    overrides = experiment.overrides
    LOADED.keep(path, overrides, experiment)  # before the pool's workers fork from this process
    # The pool loads the kernels here (`executor_for`); what this process holds then is left
    # out of the collector's passes, and its workers fork from it at the first task.
    with executor_for(workers, scheduler, note) as (pool, client), collector_spared():
        out.mkdir(exist_ok=True)
        with folder_lock(out):
            folder.mkdir(exist_ok=True)
            # Each repetition's tally (`summary.tally`): of those kept, from their trials.
            done = {
                r: tally(trials, experiment.variants)
                for r, trials in prepare_folder(folder, experiment, resume, note).items()
            }
            if progress is not None:
                progress(sum(counts["trials"] for counts in done.values()))
            todo = [r for r in range(experiment.repetitions) if r not in done]
            if progress is not None and not todo:  # nothing to run, so nothing to fit
                progress(fitting_trials(experiment))
            if todo and scheduler is None:
                # Before the first task, at which the pool forks its workers: they have them.
                plan_ahead(experiment.patrol)
            try:
                _collect(pool, client, path, overrides, todo, done, folder, experiment, progress)
            except (KeyboardInterrupt, Terminated) as stop:
                raise EvaluationStopped(
                    f"stopped by {signal_name(stop)}: {_kept(done, experiment, folder)};"
                    " run the same command with --resume to go on",
                    exit_code(stop),
                ) from None
            except (EvaluationStopped, WriteFailed) as stop:
                raise EvaluationStopped(
                    f"{stop}: {_kept(done, experiment, folder)}; rerun with --resume to go on",
                    stop.code,
                ) from None
            wind_down(pool)  # no more tasks: the workers exit while the results are written
            try:
                results = _write_results(experiment, out, done, todo, started, workers, scheduler)
            except WriteFailed as failed:
                raise EvaluationStopped(
                    f"{failed}: {_kept(done, experiment, folder)}; free some space and rerun"
                    " with --resume to write the results",
                    failed.code,
                ) from None
    return results


def _kept(done: dict[int, Counter], experiment: Experiment, folder: Path) -> str:
    return f"{len(done)} of {experiment.repetitions} repetitions are saved in {folder}"


def _write_results(experiment, out, done, todo, started, workers, scheduler):
    elapsed = time.perf_counter() - started
    repetitions = [metrics(done[r], experiment.variants) for r in range(experiment.repetitions)]
    results = {
        "kind": "evaluation-results",
        "schema_version": 1,
        "experiment": json.loads(experiment.spec.model_dump_json()),
        "seed": experiment.seed,
        "packages": dict(package_versions()),
        "inputs": dict(sorted(experiment.inputs.items())),
        "trials_per_repetition": experiment.trials,
        "repetitions": repetitions,
        **summarise(experiment, repetitions),
    }
    # Figures drawn from other results (an earlier run into this folder, in any format) go
    # with them; the same results keep theirs (a --resume that draws another format).
    text = json.dumps(results, indent=1) + "\n"
    write_atomic_replacing(out / "results.json", text, [out / name for name in FIGURES])
    trials = sum(done[r]["trials"] for r in todo)
    write_atomic(
        out / "timing.json",
        json.dumps(
            {
                "kind": "evaluation-timing",
                "schema_version": 1,
                "wall_s": round(elapsed, 3),
                "trials_run": trials,
                "trials_per_s": round(trials / elapsed, 3) if elapsed > 0 and trials else None,
                "workers": workers if scheduler is None else f"dask at {scheduler}",
                "resumed_repetitions": sorted(set(range(experiment.repetitions)) - set(todo)),
            },
            indent=1,
        )
        + "\n",
    )
    return results


#: Trials of the comparators' fitting campaign a task runs.
FIT_CHUNK = 50


def fitting_trials(experiment: Experiment) -> int:
    """The trials of the comparators' campaign a run starts with (0 when it has none): a
    progress bar counts them with the evaluation's."""
    spec = experiment.spec.comparators
    return 0 if spec is None or not experiment.trials else spec.trials


def _fit_comparators(pool: Executor, path, overrides, experiment, progress=None):
    """The comparators, fitted once here from their campaign run across the pool (rather
    than by every worker on its own), or None when the experiment has none. `progress` is
    told of each chunk of fitting trials as it comes in."""
    spec = experiment.spec.comparators
    if not fitting_trials(experiment):
        return None
    tasks = [
        (path, overrides, experiment.digest, first, min(first + FIT_CHUNK, spec.trials))
        for first in range(0, spec.trials, FIT_CHUNK)
    ]
    observations = []
    for task, chunk in zip(tasks, pool.map(fit_chunk, tasks), strict=True):  # in trial order
        observations += chunk
        if progress is not None:
            progress(task[4] - task[3])
    return fit_for(experiment, observations)


def task_bounds(
    todo: list[int], trials: int, workers: int, *, alone: bool = False
) -> Iterator[tuple[int, int, int]]:
    """(repetition, first, last) of each task in turn, trials first … last − 1 of one of the
    repetitions `todo`: `TRIALS_PER_TASK` trials, then, as the trials left grow few, a
    share of them (1/`_SHARE_OF_WHAT_IS_LEFT` per worker) and at least `FEWEST_PER_TASK`.
    Which task runs a trial changes nothing in its result (`evaluation.trials`), only how
    evenly the workers end. A worker `alone` (a pool of one, which no worker joins later as
    one may join a Dask cluster) has no other to end with, and keeps the full size (400
    trials in 8 tasks rather than 17, each about 1 ms handed over)."""
    left = len(todo) * trials
    for r in todo:
        first = 0
        while first < trials:
            share = trials if alone else left // (_SHARE_OF_WHAT_IS_LEFT * workers)
            last = min(first + max(FEWEST_PER_TASK, min(TRIALS_PER_TASK, share)), trials)
            yield r, first, last
            left -= last - first
            first = last


def _collect(pool: Executor, client, path, overrides, todo, done, folder, experiment, progress):
    """Run the trials of `todo` on the pool, a bounded number in flight, saving each
    repetition as soon as all its trials are in (results are put in trial order first, so
    the order they finish in never matters), and putting its tally in `done`."""
    from concurrent.futures import FIRST_COMPLETED, wait

    comparators = _fit_comparators(pool, path, overrides, experiment, progress) if todo else None
    workers = getattr(pool, "_max_workers", None) or dask_workers(client) or 1
    tasks = iter(
        (path, overrides, experiment.digest, r, first, last, comparators)
        for r, first, last in task_bounds(
            todo, experiment.trials, workers, alone=client is None and workers == 1
        )
    )
    pending: dict[int, list[Chunk]] = {r: [] for r in todo}
    arrived: dict[int, int] = dict.fromkeys(todo, 0)  # trials in, per repetition
    limit = max(4, IN_FLIGHT_PER_WORKER * workers)  # a cluster may grow after the start
    in_flight: dict[Any, tuple] = {}
    no_workers_since: float | None = None

    def submit_more() -> None:
        while len(in_flight) < limit:
            task = next(tasks, None)
            if task is None:
                return
            in_flight[pool.submit(run_chunk, task)] = task

    submit_more()
    package_versions()  # read now, while the first tasks run, rather than after the last
    while in_flight:
        finished, _ = wait(in_flight, timeout=1.0, return_when=FIRST_COMPLETED)
        if not finished:
            if client is not None:
                no_workers_since = check_cluster(client, no_workers_since)
            continue
        no_workers_since = None
        for future in finished:
            task = in_flight.pop(future)
            chunk: Chunk = task_result(future, client)
            r = task[3]
            pending[r].append(chunk)
            arrived[r] += len(chunk.texts)
            if progress is not None:
                progress(len(chunk.texts))
            if arrived[r] == experiment.trials:
                chunks = sorted(pending.pop(r), key=lambda c: c.first)
                counts: Counter = Counter()
                for part in chunks:
                    counts.update(part.counts)
                texts = [text for part in chunks for text in part.texts]
                with HELD:  # a stop waits until the file is saved and counted
                    save_repetition_texts(folder, experiment, r, texts)
                    done[r] = counts
        submit_more()
