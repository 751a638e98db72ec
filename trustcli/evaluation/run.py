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
from contextlib import contextmanager
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any

from trustcli.evaluation.experiment import BASELINE, Experiment
from trustcli.evaluation.stats import interval, paired_p
from trustcli.evaluation.trials import UNTRUSTWORTHY_TRIAL, run_chunk
from trustcli.files.io import write_atomic

METRICS = ("most_common", "most_common_strict", "matched_one", "mean_rank")
#: The paper's reported figures (§5.3): Expert, and the best learned selectors.
PAPER = {
    "expert": {"most_common": 75.0, "matched_one": 91.0},
    "learned": {"most_common": 61.0, "matched_one": 81.0},
}
CHUNK = 25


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
        for metric in (*METRICS, "no_candidates"):
            values = series(v.name, metric)
            i = interval(values) if values else None
            entry = {
                "mean": None if i is None else round(i.mean, 6),
                "ci_low": None if i is None else round(i.low, 6),
                "ci_high": None if i is None else round(i.high, 6),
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


@contextmanager
def executor_for(workers: int, scheduler: str | None):
    """A process pool of `workers`, or the Executor of a Dask cluster at `scheduler`."""
    if scheduler is None:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            yield pool
        return
    from trustcli.errors import InputError

    try:
        from distributed import Client
    except ImportError:
        raise InputError(
            "needs Dask: pip install 'trustcli[distributed]'", source="--scheduler"
        ) from None
    try:
        client = Client(scheduler, timeout=5)
    except (OSError, TimeoutError) as error:
        raise InputError(
            f"cannot reach the scheduler ({type(error).__name__}: {error})", source="--scheduler"
        ) from None
    try:
        yield client.get_executor()
    finally:
        client.close()


def run_experiment(
    experiment: Experiment,
    out: Path,
    overrides: tuple,
    *,
    workers: int,
    scheduler: str | None = None,
    resume: bool = False,
    progress: Callable[[int], None] | None = None,
) -> dict[str, Any]:
    """Run every repetition not already in `out/repetitions`, then write the results.

    The executor (and so a Dask scheduler) is reached before anything is written to `out`.
    """
    folder = out / "repetitions"
    done: dict[int, list] = {}
    if resume and folder.is_dir():
        for r in range(experiment.repetitions):
            path = folder / f"repetition-{r:03d}.json"
            if path.exists():
                saved = json.loads(path.read_text())
                if saved.get("experiment") == experiment.digest:
                    done[r] = saved["trials"]
                    if progress is not None:
                        progress(len(saved["trials"]))
    todo = [r for r in range(experiment.repetitions) if r not in done]
    started = time.perf_counter()
    path = str(experiment.path.resolve())
    tasks = [
        (path, overrides, r, first, min(first + CHUNK, experiment.trials))
        for r in todo
        for first in range(0, experiment.trials, CHUNK)
    ]
    pending: dict[int, list] = {r: [] for r in todo}
    remaining = {r: len(range(0, experiment.trials, CHUNK)) for r in todo}
    if tasks:
        with executor_for(workers, scheduler) as pool:
            folder.mkdir(parents=True, exist_ok=True)
            _collect(pool, tasks, pending, remaining, done, folder, experiment, progress)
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


def _collect(pool: Executor, tasks, pending, remaining, done, folder, experiment, progress):
    """Map the chunks over the pool; save each repetition as soon as all its chunks are in."""
    for task, chunk in zip(tasks, pool.map(run_chunk, tasks)):
        r = task[2]
        pending[r].extend(chunk)
        remaining[r] -= 1
        if progress is not None:
            progress(len(chunk))
        if remaining[r] == 0:
            trials = sorted(pending.pop(r), key=lambda t: t["trial"])
            done[r] = trials
            write_atomic(
                folder / f"repetition-{r:03d}.json",
                json.dumps(
                    {
                        "kind": "evaluation-repetition",
                        "schema_version": 1,
                        "experiment": experiment.digest,
                        "repetition": r,
                        "trials": trials,
                    }
                )
                + "\n",
            )
