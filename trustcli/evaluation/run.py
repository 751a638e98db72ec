"""Run an experiment: trials in parallel (processes or Dask), repetitions saved as they finish,
metrics per repetition, then means, 95% intervals and paired t-tests across repetitions.

Determinism: every trial is a function of (experiment, repetition, trial) (see `trials`), and
results are ordered by (repetition, trial) before anything is computed from them, so the same
seed gives the same results.json with one worker, many, or a Dask cluster.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from concurrent.futures import Executor, ProcessPoolExecutor
from contextlib import contextmanager, suppress
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any

from trustcli.evaluation.experiment import BASELINE, Experiment
from trustcli.evaluation.stats import interval, paired_p
from trustcli.evaluation.trials import UNTRUSTWORTHY_TRIAL, fit_chunk, fit_for, run_chunk
from trustcli.files.write import write_atomic

METRICS = ("most_common", "most_common_strict", "matched_one", "mean_rank")
#: The range of each metric, to which its intervals are clipped: Most Common and Matched One
#: in % of trials; Mean Rank from 1 to (number of feedback types + 1), set per experiment.
RANGES = {
    "most_common": (0.0, 100.0),
    "most_common_strict": (0.0, 100.0),
    "matched_one": (0.0, 100.0),
    "no_candidates": (0.0, 100.0),
}


def repetition_metrics(trials: list[dict[str, Any]], variants) -> dict[str, Any]:
    """One repetition's figures: per variant, overall and per operator."""
    scored = [t for t in trials if t["outcome"] == UNTRUSTWORTHY_TRIAL]
    operators = sorted({t["operator"] for t in trials})

    def figures(subset):
        out = {}
        for v in variants:
            s = [t["scores"][v.name] for t in subset]
            n = len(s)
            out[v.name] = {
                "most_common": 100.0 * sum(x["most_common"] for x in s) / n if n else None,
                "most_common_strict": 100.0 * sum(x["most_common_strict"] for x in s) / n
                if n
                else None,
                "matched_one": 100.0 * sum(x["matched_one"] for x in s) / n if n else None,
                "mean_rank": sum(x["rank"] for x in s) / n if n else None,
                "no_candidates": 100.0 * sum(x["explained"] is None for x in s) / n if n else None,
            }
        return out

    return {
        "trials": len(trials),
        "scored": len(scored),
        "trustworthy": sum(t["outcome"] == "trustworthy" for t in trials),
        "undecided": sum(t["outcome"] == "undecided" for t in trials),
        "overall": figures(scored),
        "by_operator": {
            op: figures([t for t in scored if t["operator"] == op]) for op in operators
        },
    }


def summarise(experiment: Experiment, repetitions: list[dict[str, Any]]) -> dict[str, Any]:
    """Means, intervals and p-values across repetitions: the content of results.json."""
    variants = experiment.variants
    rows = []

    def series(name, metric, scope=None):
        values = []
        for rep in repetitions:
            figures = rep["overall"] if scope is None else rep["by_operator"].get(scope, {})
            value = figures.get(name, {}).get(metric)
            if value is not None:
                values.append(value)
        return values

    for v in variants:
        row: dict[str, Any] = {
            "name": v.name,
            "feedback_base": v.feedback_base,
            "selector": v.selector,
        }
        if v.fallback is not None:
            row["fallback"] = v.fallback
        if v.feedback_base in experiment.feedback_bases:
            row["feedback_pieces"] = feedback_pieces(experiment.feedback_bases[v.feedback_base])
        categories = len(experiment.patrol.scenario.vocabulary.categories)
        ranges = {**RANGES, "mean_rank": (1.0, categories + 1.0)}
        for metric in (*METRICS, "no_candidates"):
            values = series(v.name, metric)
            i = interval(values) if values else None
            low, high = ranges[metric]
            entry = {
                "mean": None if i is None else round(i.mean, 6),
                # the t interval of a few repetitions can pass the metric's bounds
                "ci_low": None if i is None else round(max(i.low, low), 6),
                "ci_high": None if i is None else round(min(i.high, high), 6),
                "per_repetition": [round(x, 6) for x in values],
            }
            if metric in METRICS:
                baseline = series(BASELINE, metric)
                p = (
                    None
                    if v.name == BASELINE or len(baseline) != len(values)
                    else paired_p(values, baseline)
                )
                entry["p_vs_baseline"] = None if p is None else float(f"{p:.6g}")
            row[metric] = entry
        row["by_operator"] = {
            op: {
                metric: _mean(series(v.name, metric, op)) for metric in (*METRICS, "no_candidates")
            }
            for op in experiment.spec.operators
        }
        rows.append(row)
    comparisons = []
    for base in experiment.feedback_bases:
        names = [v.name for v in variants if v.feedback_base == base]
        for i, a in enumerate(names):
            for b in names[i + 1 :]:
                for metric in METRICS:
                    p = paired_p(series(a, metric), series(b, metric))
                    comparisons.append(
                        {
                            "a": a,
                            "b": b,
                            "metric": metric,
                            "p": None if p is None else float(f"{p:.6g}"),
                        }
                    )
    return {"variants": rows, "selector_comparisons": comparisons}


def feedback_pieces(base) -> int:
    """The pieces of feedback a base holds, Σ cnt (for a learned base: what it learned from)."""
    return sum(fr.count for fr in base)


def _mean(values):
    return None if not values else round(sum(values) / len(values), 6)


def package_versions() -> dict[str, str]:
    out = {}
    for name in ("trustcli", "numpy", "scipy", "pymunk", "pydantic"):
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            out[name] = "not installed"
    return out


#: How long a Dask cluster may have no worker at all before the run gives up [s]
#: (the environment variable TRUST_NO_WORKERS_TIMEOUT_S sets another).
NO_WORKERS_TIMEOUT_S = 60.0
#: Trials per task: enough that handing a task over (pickling it and its results, in the
#: parent and in the worker) costs little beside the trials (about 1.5 ms of the parent's
#: CPU a task, which on two cores the workers lose), few enough that progress moves often.
TRIALS_PER_TASK = 10
#: Tasks in flight per worker: enough to keep every worker busy, few enough that Ctrl-C
#: or a lost cluster stops the run within about two tasks per worker.
IN_FLIGHT_PER_WORKER = 2


class EvaluationStopped(Exception):
    """The run stopped before its end (a signal, a lost cluster); finished repetitions are
    saved. `code` is the exit code the command line gives."""

    def __init__(self, message: str, code: int):
        super().__init__(message)
        self.code = code


class Terminated(Exception):
    """SIGTERM arrived (raised from its handler in the command line)."""


def check_scheduler(address: str) -> None:
    """InputError unless `address` reads as a Dask scheduler address: [proto://]host:port."""
    from urllib.parse import urlsplit

    from trustcli.errors import InputError

    text = address if "://" in address else f"tcp://{address}"
    try:
        parts = urlsplit(text)
        port = parts.port
    except ValueError as error:
        raise InputError(f"not an address ({error})", source="--scheduler") from None
    if parts.scheme not in ("tcp", "tls", "ws", "wss", "inproc", "ucx") or not parts.hostname:
        raise InputError(
            f"'{address}' is not an address of the form tcp://HOST:PORT", source="--scheduler"
        )
    if port is None or parts.path not in ("", "/"):
        raise InputError(
            f"'{address}' is not an address of the form tcp://HOST:PORT", source="--scheduler"
        )


def _worker_start(parent: int) -> None:
    """Set up a pool worker: Ctrl-C is the parent's to handle, and the worker dies with it.

    Without this a worker whose parent was killed (kill -9) would wait for work forever.
    """
    import os
    import signal
    import threading

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:  # Linux: the kernel sends SIGKILL when the parent goes
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass

    def watch() -> None:  # everywhere else, and if the parent died before prctl
        while os.getppid() == parent:
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


@contextmanager
def executor_for(workers: int, scheduler: str | None):
    """(an Executor, the Dask client or None): a process pool of `workers`, or the Executor
    of a Dask cluster at `scheduler`."""
    if scheduler is None:
        import os

        pool = ProcessPoolExecutor(
            max_workers=workers, initializer=_worker_start, initargs=(os.getpid(),)
        )
        try:
            yield pool, None
        except BaseException:
            # Stop at once: cancel what has not started and end the workers now, rather than
            # wait for the trials in flight.
            pool.shutdown(wait=False, cancel_futures=True)
            for process in list((getattr(pool, "_processes", None) or {}).values()):
                process.kill()
            raise
        else:
            pool.shutdown(wait=True)
        return
    from trustcli.errors import InputError

    check_scheduler(scheduler)
    try:
        from distributed import Client
    except ImportError:
        raise InputError(
            "needs Dask: install trust with its 'distributed' extra"
            " (pip install '.[distributed]' in the clone)",
            source="--scheduler",
        ) from None
    import logging
    import os

    if not os.environ.get("TRUST_DEBUG"):
        # A lost scheduler is one line from us; distributed would add pages of reconnects.
        for name in ["distributed", *logging.root.manager.loggerDict]:
            if name.startswith("distributed"):
                logging.getLogger(name).setLevel(logging.CRITICAL + 1)
    try:
        client = Client(scheduler, timeout=5)
    except (OSError, TimeoutError) as error:
        raise InputError(
            f"cannot reach the scheduler ({type(error).__name__}: {error})", source="--scheduler"
        ) from None
    try:
        yield client.get_executor(), client
    finally:
        with suppress(Exception):  # a scheduler already gone: nothing left to close
            client.close(timeout=5)


def repetition_file(folder: Path, r: int) -> Path:
    return folder / f"repetition-{r:03d}.json"


def _provenance(experiment: Experiment) -> dict[str, Any]:
    """What a repetition's trials depend on, recorded in its file and checked on --resume."""
    from trustcli import __version__

    return {
        "experiment": experiment.digest,
        "inputs": dict(sorted(experiment.inputs.items())),
        "trustcli": __version__,
        "seed": experiment.seed,
        "trials_per_repetition": experiment.trials,
    }


def _reusable(path: Path, experiment: Experiment, r: int) -> tuple[list | None, str]:
    """(the trials saved in `path`, "") when they were computed from exactly these inputs,
    else (None, why not)."""
    try:
        saved = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError, RecursionError) as error:
        return None, f"unreadable or truncated ({type(error).__name__})"
    if not isinstance(saved, dict) or saved.get("kind") != "evaluation-repetition":
        return None, "not a repetition file"
    expected = _provenance(experiment)
    for key, label in (
        ("trustcli", "the package version"),
        ("seed", "the seed"),
        ("trials_per_repetition", "the number of trials"),
    ):
        if saved.get(key) != expected[key]:
            return None, f"{label} changed"
    inputs = saved.get("inputs")
    if isinstance(inputs, dict):
        # the experiment file's own bytes are recorded, not compared: its fields are, below
        changed = sorted(
            k
            for k in set(inputs) | set(expected["inputs"])
            if k != "experiment" and inputs.get(k) != expected["inputs"].get(k)
        )
        if changed:
            return None, f"the file of {', '.join(changed)} changed"
    if saved.get("experiment") != experiment.digest:
        return None, "the experiment's settings changed"
    trials = saved.get("trials")
    if (
        saved.get("repetition") != r
        or not isinstance(trials, list)
        or len(trials) != experiment.trials
        or [t.get("trial") if isinstance(t, dict) else None for t in trials]
        != list(range(experiment.trials))
    ):
        return None, "its trials are incomplete"
    return trials, ""


def _prepare_folder(
    folder: Path, experiment: Experiment, resume: bool, note: Callable[[str], None]
) -> dict[int, list]:
    """The repetitions to keep from `folder`; every other repetition file is removed, so the
    folder never holds a file that is not part of this run's result."""
    done: dict[int, list] = {}
    why: dict[str, list[int]] = {}
    for path in sorted(folder.glob("repetition-*.json")):
        stem = path.stem.removeprefix("repetition-")
        r = int(stem) if stem.isdigit() else -1
        if resume and 0 <= r < experiment.repetitions:
            trials, reason = _reusable(path, experiment, r)
            if trials is not None:
                done[r] = trials
                continue
            if "unreadable" in reason:
                note(f"{path}: {reason}: recomputed")
            why.setdefault(reason, []).append(r)
        path.unlink()
    if resume:
        recompute = experiment.repetitions - len(done)
        reasons = "; ".join(
            f"{', '.join(map(str, rs))}: {reason}" for reason, rs in sorted(why.items())
        )
        note(
            f"--resume: {len(done)} of {experiment.repetitions} repetitions reused,"
            f" {recompute} to compute" + (f" (recomputed {reasons})" if reasons else "")
        )
    return done


@contextmanager
def folder_lock(out: Path):
    """Hold `out/.lock` for the run; a second run into the same folder is refused at once,
    naming the process that holds it. The lock goes with the process, however it ends."""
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
    overrides: tuple,
    *,
    workers: int,
    scheduler: str | None = None,
    resume: bool = False,
    progress: Callable[[int], None] | None = None,
    note: Callable[[str], None] = lambda text: None,
) -> dict[str, Any]:
    """Run every repetition not already in `out/repetitions`, then write the results.

    The executor (and so a Dask scheduler) is reached before anything is written to `out`;
    then `out` is locked, repetition files not part of this run are removed (all of them
    without `resume`; with it, those whose recorded inputs differ), and each repetition is
    saved as soon as its last trial is in. Raises EvaluationStopped when interrupted or when
    the cluster is lost, with the finished repetitions saved.
    """
    folder = out / "repetitions"
    started = time.perf_counter()
    path = str(experiment.path.resolve())
    with executor_for(workers, scheduler) as (pool, client):
        out.mkdir(exist_ok=True)
        with folder_lock(out):
            folder.mkdir(exist_ok=True)
            done = _prepare_folder(folder, experiment, resume, note)
            if progress is not None:
                progress(sum(len(t) for t in done.values()))
            todo = [r for r in range(experiment.repetitions) if r not in done]
            try:
                _collect(pool, client, path, overrides, todo, done, folder, experiment, progress)
            except (KeyboardInterrupt, Terminated) as stop:
                signal_name = "SIGTERM" if isinstance(stop, Terminated) else "Ctrl-C"
                raise EvaluationStopped(
                    f"stopped by {signal_name}: {_kept(done, experiment, folder)};"
                    " run the same command with --resume to go on",
                    130 if signal_name == "Ctrl-C" else 143,
                ) from None
            except EvaluationStopped as stop:
                raise EvaluationStopped(
                    f"{stop}: {_kept(done, experiment, folder)}; rerun with --resume to go on",
                    stop.code,
                ) from None
            results = _write_results(experiment, out, done, todo, started, workers, scheduler)
    return results


def _kept(done: dict[int, list], experiment: Experiment, folder: Path) -> str:
    return f"{len(done)} of {experiment.repetitions} repetitions are saved in {folder}"


def _write_results(experiment, out, done, todo, started, workers, scheduler):
    elapsed = time.perf_counter() - started
    repetitions = [
        repetition_metrics(done[r], experiment.variants) for r in range(experiment.repetitions)
    ]
    results = {
        "kind": "evaluation-results",
        "schema_version": 1,
        "experiment": json.loads(experiment.spec.model_dump_json()),
        "seed": experiment.seed,
        "packages": package_versions(),
        "inputs": dict(sorted(experiment.inputs.items())),
        "trials_per_repetition": experiment.trials,
        "repetitions": repetitions,
        **summarise(experiment, repetitions),
    }
    write_atomic(out / "results.json", json.dumps(results, indent=1) + "\n")
    trials = sum(len(done[r]) for r in todo)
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


#: Trials of the comparators' fitting campaign a task runs (no progress to show for them).
FIT_CHUNK = 50


def _fit_comparators(pool: Executor, path, overrides, experiment):
    """The comparators, fitted once here from their campaign run across the pool (rather
    than by every worker on its own), or None when the experiment has none."""
    spec = experiment.spec.comparators
    if spec is None or not experiment.trials:
        return None
    tasks = [
        (path, overrides, experiment.digest, first, min(first + FIT_CHUNK, spec.trials))
        for first in range(0, spec.trials, FIT_CHUNK)
    ]
    observations = [o for chunk in pool.map(fit_chunk, tasks) for o in chunk]  # in trial order
    return fit_for(experiment, observations)


def _collect(pool: Executor, client, path, overrides, todo, done, folder, experiment, progress):
    """Run the trials of `todo` on the pool, a bounded number in flight, saving each
    repetition as soon as all its trials are in (results are put in trial order first, so
    the order they finish in never matters)."""
    from concurrent.futures import FIRST_COMPLETED, wait

    comparators = _fit_comparators(pool, path, overrides, experiment) if todo else None
    per_task = TRIALS_PER_TASK
    tasks = iter(
        (
            path,
            overrides,
            experiment.digest,
            r,
            k,
            min(k + per_task, experiment.trials),
            comparators,
        )
        for r in todo
        for k in range(0, experiment.trials, per_task)
    )
    pending: dict[int, list] = {r: [] for r in todo}
    workers = getattr(pool, "_max_workers", None) or _dask_workers(client) or 1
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
    while in_flight:
        finished, _ = wait(in_flight, timeout=1.0, return_when=FIRST_COMPLETED)
        if not finished:
            if client is not None:
                no_workers_since = _check_cluster(client, no_workers_since)
            continue
        no_workers_since = None
        for future in finished:
            task = in_flight.pop(future)
            chunk = _result(future, client)
            r = task[3]
            pending[r].extend(chunk)
            if progress is not None:
                progress(len(chunk))
            if len(pending[r]) == experiment.trials:
                trials = sorted(pending.pop(r), key=lambda t: t["trial"])
                done[r] = trials
                write_atomic(
                    repetition_file(folder, r),
                    json.dumps(
                        {
                            "kind": "evaluation-repetition",
                            "schema_version": 1,
                            **_provenance(experiment),
                            "repetition": r,
                            "trials": trials,
                        }
                    )
                    + "\n",
                )
        submit_more()


def _dask_workers(client) -> int:
    if client is None:
        return 0
    try:
        return len(client.scheduler_info().get("workers", {}))
    except Exception:
        return 0


def _check_cluster(client, since: float | None) -> float | None:
    """When the cluster has had no worker for NO_WORKERS_TIMEOUT_S, stop; the time since
    it has had none otherwise."""
    if client.status not in ("running", "connecting"):
        raise EvaluationStopped("lost the Dask scheduler", 1)
    if _dask_workers(client):
        return None
    import os

    limit = float(os.environ.get("TRUST_NO_WORKERS_TIMEOUT_S", NO_WORKERS_TIMEOUT_S))
    now = time.monotonic()
    if since is None:
        return now
    if now - since > limit:
        raise EvaluationStopped(f"the Dask cluster has had no worker for {limit:g} s", 1)
    return since


def _result(future, client) -> list[dict[str, Any]]:
    """A finished task's trials; a lost scheduler as EvaluationStopped."""
    from trustcli.errors import InputError

    try:
        return future.result()
    except InputError:
        raise
    except Exception as error:
        if client is None:
            raise
        if (
            client.status not in ("running", "connecting")
            or isinstance(error, OSError | TimeoutError)
            or type(error).__name__ in ("CancelledError", "CommClosedError", "FutureCancelledError")
        ):
            raise EvaluationStopped(
                f"lost the Dask scheduler ({type(error).__name__}: {error})", 1
            ) from None
        raise
