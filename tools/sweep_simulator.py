"""Sweep each modifiable component of the patrol scenario and plot what the simulator does.

From a base behavior, one component at a time takes each of its values; every behavior is run
`--runs` times watched by a *passive* observer (it never interrupts, so every run goes to the
goal and every effect is counted in full), and again by each of the scenario's operators to
count how often a run completes. Writes docs/img/sweep.png and docs/sweep.json, which
docs/simulator.md discusses.

    python tools/sweep_simulator.py [--runs 200] [--seed 7] [--workers 2]
"""

from __future__ import annotations

import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from trustcli.sim.engine import run_generator, simulate_run  # noqa: E402
from trustcli.sim.world import load_patrol  # noqa: E402

BASE = {"speed": 2.0, "padding": 0.5, "scan_time": 3.0, "scan_distance": 0.5}
SCENARIO = ROOT / "scenarios" / "patrol.yaml"


def measure(job: tuple[dict, int, int]) -> dict:
    values, runs, seed = job
    patrol = load_patrol(SCENARIO)
    behavior = patrol.scenario.space.behavior(values)
    first = next(iter(patrol.operators.values()))
    passive = replace(
        first, name="passive", p_late=0.0, p_missed=0.0, p_misclassified=0.0, p_contact=0.0
    )
    full = [simulate_run(patrol, behavior, passive, run_generator(seed, r)) for r in range(runs)]
    row = {
        "values": values,
        "duration_s": float(np.mean([r.duration_s for r in full])),
        "late_share": float(np.mean([r.duration_s > first.time_limit_s for r in full])),
        "contacts": float(np.mean([r.contacts for r in full])),
        "missed": float(np.mean([r.missed for r in full])),
        "false_positives": float(np.mean([r.false_positives for r in full])),
        "false_negatives": float(np.mean([r.false_negatives for r in full])),
        "failed_share": float(
            np.mean(
                [
                    r.failure not in (None, "objects left unclassified or misclassified")
                    for r in full
                ]
            )
        ),
    }
    for name, model in patrol.operators.items():
        outcomes = [
            simulate_run(patrol, behavior, model, run_generator(seed, r)).outcome
            for r in range(runs)
        ]
        row[f"completed:{name}"] = float(np.mean([o == "completed" for o in outcomes]))
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=200)
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()

    patrol = load_patrol(SCENARIO)
    jobs, index = [], []
    for component in patrol.scenario.space.components:
        for value in component.values:
            jobs.append(({**BASE, component.name: value}, args.runs, args.seed))
            index.append((component.name, value))
    with ProcessPoolExecutor(args.workers) as pool:
        rows = list(pool.map(measure, jobs, chunksize=1))
    sweep: dict[str, list] = {}
    for (component, value), row in zip(index, rows):
        sweep.setdefault(component, []).append({"value": value, **row})
    out = ROOT / "docs" / "sweep.json"
    out.write_text(
        json.dumps({"base": BASE, "runs": args.runs, "seed": args.seed, "sweep": sweep}, indent=1)
        + "\n"
    )
    plot(sweep, patrol, ROOT / "docs" / "img" / "sweep.png", args.runs)


def plot(sweep: dict, patrol, out: Path, runs: int) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    components = list(sweep)
    figure, axes = plt.subplots(
        3, len(components), figsize=(4.2 * len(components), 10), sharey="row"
    )
    for column, component in enumerate(components):
        rows = sweep[component]
        x = [r["value"] for r in rows]
        ax = axes[0, column]
        for name in patrol.operators:
            ax.plot(x, [r[f"completed:{name}"] for r in rows], marker="o", ms=3, label=name)
        ax.set_title(f"{component} (others at base)")
        ax.set_ylim(0, 1)
        if column == 0:
            ax.set_ylabel("share of runs completed")
            ax.legend(fontsize=8)
        ax = axes[1, column]
        for key, label in (
            ("contacts", "contacts"),
            ("missed", "missed objects"),
            ("false_positives", "false positives"),
            ("false_negatives", "false negatives"),
        ):
            ax.plot(x, [r[key] for r in rows], marker="o", ms=3, label=label)
        if column == 0:
            ax.set_ylabel("per run, passive observer")
            ax.legend(fontsize=8)
        ax = axes[2, column]
        ax.plot(x, [r["duration_s"] for r in rows], marker="o", ms=3, color="black")
        ax.axhline(120, color="grey", ls="--", lw=0.8)
        ax.set_xlabel(component)
        if column == 0:
            ax.set_ylabel("time to the goal [s]")
    figure.suptitle(
        f"Patrol simulator sweep: {runs} runs per point, base "
        + ", ".join(f"{k}={v}" for k, v in BASE.items())
    )
    figure.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(out, dpi=90, metadata={"Software": None})


if __name__ == "__main__":
    main()
