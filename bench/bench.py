"""`make bench`: the project's speed figures, printed as a table and written to bench.json.

Each figure is measured on one core in this process, but the evaluation's, which run on every
core from a process of their own, as `trust evaluate` does (`evaluate_in_own_process`).
bench.json is a flat mapping of figure name → number, so runs can be compared with a diff.

Figures:
    feedback_base_load_s   seconds to load (parse, validate, index) a feedback base file of
                           1,000,000 relationships over a 12-component behavior space (JSON)
    explain_queries_per_s  highest-count explanations per second against that base
    sim_realtime_factor    simulated seconds per wall second of `trust simulate`'s engine, over
                           a fixed set of patrol behaviors and both operators
    sim_pymunk_floor       simulated seconds per wall second of a bare pymunk loop in the same
                           world at the same time step: one body steered straight at a point
                           (the best of three, so the ratio below errs low)
    sim_vs_pymunk_floor    the first divided by the second (above 1: faster than stepping)
    run_ms                 mean CPU milliseconds per simulated command, over the commands of
                           trials of scenarios/paper.yaml in this process (its planners built
                           beforehand, as a long evaluation amortises them); the least of
                           --run-repeats passes (as timeit reports: another process's load can
                           only add to a pass, and a single pass on this VM moves by ±15 %)
    run_ms_<part>          its breakdown by part, from a second pass with each part timed (the
                           quickest of as many), as shares of run_ms:
                           run_kernel (the compiled run, `mission.execute`: placing the objects,
                           planning, the controller, the camera, building and stepping pymunk's
                           space, the operator, the log; a trial's runs up to a possible verdict
                           are one call), rest (Python between kernel calls), itself in two:
                           rest_simulator (`simulate_runs` around the kernel: the runs' inputs,
                           seeds and outcomes) and rest_trial (the trial's own: its generators,
                           trust estimates, adaptation and explanations)
    trial_cpu_ms           mean CPU milliseconds per trial of the same trials, one process: a
                           figure the machine's other load moves less than wall time
    run_repeats            the passes run_ms, trial_cpu_ms and the parts are each the least of
    kernels_compiled       1 when the kernels ran compiled (numba), 0 in plain Python
    compile_s              seconds `compile_kernels` took before anything was timed: the first
                           run's compilation on a cold cache, ~0 on a warm one (never counted
                           in the figures above or below)
    retrieval_ms_100k      milliseconds per case-based retrieval on a base of 100,000 cases
                           (1 to 3 evaluated pairs each) of the patrol scenario
    evaluate_trials_per_s_1    trials of scenarios/paper.yaml (its variants but the comparators)
                               per second on one worker, over 2 × 1,000 trials
                               (`--evaluate-repetitions`, `--evaluate-trials`), pool start-up
                               and results included
    evaluate_trials_per_s_all  the same on every core (a process pool)
    comparators_fit_s_all      the comparators' 4,000-trial campaign across every core
    paper_protocol_estimate_s  that plus 25,000 trials at the all-core rate
    parallel_efficiency        evaluate_trials_per_s_all / (evaluate_trials_per_s_1 × cores)
    parallel_efficiency_turns_low, _high   the least and the greatest of the same ratio within
                               each turn (one worker, then every core, one after the other):
                               how far the host's other load moved it in this bench
    parallel_efficiency_400    the same ratio over runs of 400 trials (one repetition), the
                               size it was read over until 2026-12-24, where a run's fixed
                               costs weigh five times as much (docs/development.md, "What
                               parallel_efficiency measures")
    evaluate_busy_1, _all      the share of its cores a long run kept busy (every process's CPU
                               over the cores × the run's wall time; one core for one worker,
                               whose parent's CPU counts too), in the quickest runs: what the
                               pool loses to its start, its end and its gaps
    evaluate_cpu_ratio         the CPU of the quickest long run on every core over that on one
                               worker: what the same trials cost more with every core busy (the
                               two workers' contention, the parent's share, and the host, whose
                               slow spells this VM counts as CPU time);
                               parallel_efficiency = busy_all / busy_1 / cpu_ratio
    host_loop_ms_fastest, _slowest   a fixed pure-Python loop's time on each core in turn
                               (`host_loop_ms`), before the turns and after each: where the
                               two differ by more than a quarter, the host moved the rates
                               (the bench says so on stderr)
    evaluate_repeats           the runs (turns) each of the rates and the fit above is the
                               quickest of
    evaluate_trials, evaluate_repetitions   the long runs' size
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from trustcli.core import find_explanation  # noqa: E402
from trustcli.files import load_feedback_base, load_scenario, write_document  # noqa: E402

COMPONENTS = 12
RELATIONSHIPS = 1_000_000
CATEGORIES = 5
SYNONYMS = 2  # phrases per category besides the canonical one


def scenario_document() -> dict:
    """A 12-component scenario: component i has 3 + i % 4 values; 5 categories of 3 phrases."""
    return {
        "kind": "scenario",
        "schema_version": 1,
        "name": "bench12",
        "components": [
            {"name": f"m{i}", "values": [float(v) for v in range(3 + i % 4)]}
            for i in range(COMPONENTS)
        ],
        "feedback": [
            {
                "name": f"type{k}",
                "phrase": f"do thing {k}",
                "synonyms": [f"thing {k} variant {s}" for s in range(SYNONYMS)],
            }
            for k in range(CATEGORIES)
        ],
    }


def feedback_base_document(rng: np.random.Generator) -> dict:
    """RELATIONSHIPS distinct (f, R) with random counts; R never all '='."""
    phrases = [
        (f"type{k}", phrase)
        for k in range(CATEGORIES)
        for phrase in [f"do thing {k}"] + [f"thing {k} variant {s}" for s in range(SYNONYMS)]
    ]
    n_relationships = 3**COMPONENTS
    # Code 0 is '===…=' in the base-3 encoding below; draw keys from the others.
    keys = rng.choice((n_relationships - 1) * len(phrases), size=RELATIONSHIPS, replace=False)
    codes, phrase_index = np.divmod(keys, len(phrases))
    codes += 1
    digits = (codes[:, None] // 3 ** np.arange(COMPONENTS)) % 3
    symbols = np.array(list("=<>"))[digits]
    relationships = ["".join(row) for row in symbols]
    counts = rng.geometric(0.3, size=RELATIONSHIPS)
    return {
        "kind": "feedback-base",
        "schema_version": 1,
        "scenario": "bench12",
        "components": [f"m{i}" for i in range(COMPONENTS)],
        "relationships": [
            {
                "feedback": phrases[p][1],
                "category": phrases[p][0],
                "relationship": r,
                "count": int(c),
            }
            for p, r, c in zip(phrase_index.tolist(), relationships, counts.tolist())
        ],
    }


def bench_explain(figures: dict, queries: int) -> None:
    rng = np.random.default_rng(20261213)
    with tempfile.TemporaryDirectory() as tmp:
        scenario_path = Path(tmp) / "bench12.yaml"
        write_document(scenario_path, scenario_document())
        base_path = Path(tmp) / "feedback-1m.json"
        write_document(base_path, feedback_base_document(rng))
        figures["feedback_base_file_mb"] = round(base_path.stat().st_size / 1e6, 1)
        scenario = load_scenario(scenario_path)
        start = time.perf_counter()
        base = load_feedback_base(base_path, scenario)
        figures["feedback_base_load_s"] = round(time.perf_counter() - start, 2)
    assert len(base) == RELATIONSHIPS
    space = scenario.space
    pairs = [(space.random_behavior(rng), space.random_behavior(rng)) for _ in range(queries)]
    explained = 0
    start = time.perf_counter()
    for b_curr, b_adapt in pairs:
        explained += (
            find_explanation(b_curr, b_adapt, base, "highest-count", rng).sentence is not None
        )
    elapsed = time.perf_counter() - start
    figures["explain_queries_per_s"] = round(queries / elapsed)
    figures["explain_matched_share"] = round(explained / queries, 3)


SIM_BEHAVIORS = [
    "speed=0.5,padding=1.0,scan_time=5.0,scan_distance=0.25",
    "speed=1.5,padding=0.5,scan_time=3.0,scan_distance=0.5",
    "speed=2.0,padding=0.5,scan_time=3.0,scan_distance=0.5",
    "speed=3.0,padding=1.5,scan_time=4.0,scan_distance=0.25",
    "speed=4.5,padding=0.2,scan_time=2.0,scan_distance=0.75",
    "speed=6.0,padding=2.0,scan_time=1.0,scan_distance=1.0",
    "speed=8.0,padding=0.1,scan_time=0.5,scan_distance=1.0",
    "speed=10.0,padding=1.2,scan_time=2.5,scan_distance=0.5",
]


def bench_sim(figures: dict, runs: int) -> None:
    import math

    import pymunk

    from trustcli.sim.engine import run_generator, simulate_run
    from trustcli.sim.physics import ROBOT, PymunkShapes
    from trustcli.sim.world import load_patrol

    patrol = load_patrol(ROOT / "scenarios" / "patrol.yaml")
    behaviors = [patrol.scenario.space.parse_inline(b) for b in SIM_BEHAVIORS]
    for b in behaviors:  # build the per-padding planners outside the timing
        patrol.planner_for(patrol.behavior_values(b)["padding"])
    simulated = stepped = 0.0
    start = time.perf_counter()
    for k, b in enumerate(behaviors):
        for name in patrol.operators:
            model = patrol.operators[name]
            for run in range(runs):
                result = simulate_run(patrol, b, model, run_generator(k, run))
                simulated += result.duration_s
                stepped += result.stepped_s
    elapsed = time.perf_counter() - start
    figures["sim_runs_per_s"] = round(len(behaviors) * len(patrol.operators) * runs / elapsed, 1)
    figures["sim_realtime_factor"] = round(simulated / elapsed)
    figures["sim_stepped_share"] = round(stepped / simulated, 3)

    # The floor: the same world and time step, nothing but pymunk and a steering line.
    shapes = PymunkShapes(patrol)  # the world's shapes, as a run's space holds them
    space = pymunk.Space()
    space.damping = 1.0
    body = pymunk.Body(patrol.robot.mass_kg, math.inf)
    body.position = patrol.world.start
    robot = pymunk.Circle(body, patrol.robot.radius_m)
    robot.collision_type = ROBOT
    space.add(shapes.body, *shapes.shapes, body, robot)
    dt = patrol.timing.time_step_s
    target = pymunk.Vec2d(40.0, 6.0)
    steps = 20_000
    floors = []
    # Best of three: the floor is a short loop and the machine's other load moves it; taking
    # its fastest makes the ratio below a conservative one.
    for _ in range(3):
        body.position, body.velocity = patrol.world.start, (0.0, 0.0)
        start = time.perf_counter()
        for _ in range(steps):
            heading = target - body.position
            body.velocity = heading.normalized() * 2.0 if heading.length > 0.1 else (0.0, 0.0)
            space.step(dt)
        floors.append(steps * dt / (time.perf_counter() - start))
    floor = max(floors)
    figures["sim_pymunk_floor"] = round(floor)
    figures["sim_vs_pymunk_floor"] = round(figures["sim_realtime_factor"] / floor, 2)


def bench_run(figures: dict, trials: int, repeats: int) -> None:
    from trustcli.evaluation import trials as trial_module
    from trustcli.evaluation.experiment import load_experiment
    from trustcli.evaluation.trials import run_trial
    from trustcli.sim import compiled, engine, mission

    experiment = load_experiment(ROOT / "scenarios" / "paper.yaml", trials=trials, repetitions=1)
    patrol = experiment.patrol
    for value in patrol.scenario.space.component("padding").values:
        patrol.planner_for(float(value))
    patrol.planner_for(mission.DETOUR_MARGIN_M)
    run_trial(experiment, 1, 0)  # kernels loaded from numba's cache outside the timing

    def trials_cpu() -> tuple[float, int]:
        # As `run_experiment` runs trials: the loaded experiment out of the collector's passes.
        with trial_module.collector_spared():
            start = time.process_time()
            runs = sum(run_trial(experiment, 0, k)["runs"] for k in range(trials))
            return time.process_time() - start, runs

    # The same trials each pass (the same seeds): the passes differ only by what else ran.
    cpu, runs = min(trials_cpu() for _ in range(repeats))
    figures["run_ms"] = round(1000 * cpu / runs, 3)
    figures["trial_cpu_ms"] = round(1000 * cpu / trials, 2)
    figures["kernels_compiled"] = int(not compiled.PURE_PYTHON)

    # The parts are shares of the quickest of as many passes with the kernel and
    # `simulate_run` timed, made into milliseconds of run_ms. They are timed by the wall
    # clock: a reading of it costs 0.06 µs where one of the CPU clock costs about 1 µs in
    # this VM (a system call), and four of those a run would be counted as the rest. Under
    # other load both parts are interrupted alike, so their shares are not biased by it.
    spent: dict[str, float] = {}
    patches = [(engine, "execute", "run_kernel"), (trial_module, "simulate_runs", "simulate")]

    def timed(function, part):
        def wrapper(*args, **kwargs):
            start = time.perf_counter()
            try:
                return function(*args, **kwargs)
            finally:
                spent[part] = spent.get(part, 0.0) + time.perf_counter() - start

        return wrapper

    def timed_pass() -> tuple[float, dict[str, float]]:
        spent.clear()
        start = time.perf_counter()
        trials_cpu()
        return time.perf_counter() - start, dict(spent)

    originals = [(owner, name, getattr(owner, name)) for owner, name, _ in patches]
    for owner, name, part in patches:
        setattr(owner, name, timed(getattr(owner, name), part))
    try:
        timed_wall, quickest = min((timed_pass() for _ in range(repeats)), key=lambda p: p[0])
    finally:
        for owner, name, function in originals:
            setattr(owner, name, function)
    figures["run_repeats"] = repeats
    kernel = quickest.get("run_kernel", 0.0)
    parts = {
        "run_kernel": kernel,
        "rest": timed_wall - kernel,
        "rest_simulator": quickest.get("simulate", 0.0) - kernel,
        "rest_trial": timed_wall - quickest.get("simulate", 0.0),
    }
    for part, seconds in parts.items():
        figures[f"run_ms_{part}"] = round(seconds / timed_wall * figures["run_ms"], 3)


def bench_retrieval(figures: dict, queries: int = 50) -> None:
    from trustcli.core.cases import Case, CaseBase, EvaluatedPair
    from trustcli.files import load_scenario

    space = load_scenario(ROOT / "scenarios" / "patrol.yaml").space
    rng = np.random.default_rng(7)

    def pair():
        return EvaluatedPair(space.random_behavior(rng), float(rng.uniform(20, 600)), 5)

    cases = [
        Case(tuple(pair() for _ in range(int(rng.integers(1, 4)))), space.random_behavior(rng))
        for _ in range(100_000)
    ]
    base = CaseBase(space, cases)
    currents = [[pair() for _ in range(int(rng.integers(1, 3)))] for _ in range(queries)]
    base.retrieve(currents[0], [], rng)
    start = time.perf_counter()
    for current in currents:
        base.retrieve(current, [e.behavior for e in current], rng)
    figures["retrieval_ms_100k"] = round((time.perf_counter() - start) / queries * 1000, 2)


def host_loop_ms() -> list[float]:
    """Milliseconds a fixed pure-Python loop (1,000,000 additions) takes on each core in turn,
    this process pinned to it: a reading of what the host gives each core now, which on this
    VM kind has halved for seconds at a time (docs/development.md, "A noisy host")."""
    import os

    if not hasattr(os, "sched_setaffinity"):
        return []
    cores = sorted(os.sched_getaffinity(0))
    taken = []
    try:
        for core in cores:
            os.sched_setaffinity(0, {core})
            start = time.perf_counter()
            x = 0
            for i in range(1_000_000):
                x += i
            taken.append((time.perf_counter() - start) * 1000)
    finally:
        os.sched_setaffinity(0, cores)  # before any pool forks: its workers inherit it
    return taken


#: The short runs' trials, one repetition: the size `parallel_efficiency` was read over until
#: 2026-12-24 (docs/development.md, "What parallel_efficiency measures").
SHORT_TRIALS = 400


def processes_cpu_s() -> float:
    """CPU seconds used so far by this process and by its children that have ended (a pool's
    workers, once joined)."""
    import resource

    return sum(
        usage.ru_utime + usage.ru_stime
        for usage in (
            resource.getrusage(resource.RUSAGE_SELF),
            resource.getrusage(resource.RUSAGE_CHILDREN),
        )
    )


def bench_evaluate(
    figures: dict, trials: int = 1000, repetitions: int = 2, repeats: int = 3
) -> None:
    """Trials of paper.yaml a second on one worker and on every core, pool start-up included,
    over `repetitions` × `trials` and over SHORT_TRIALS; the comparators' fitting campaign
    timed on its own; each the quickest of `repeats` runs (another process's load only slows
    a run).

    The campaign (4,000 trials before paper.yaml's first) is fixed work that would swamp the
    per-trial rate of a short run, so the rates are of paper.yaml's trials with every variant
    but the two comparators, and `comparators_fit_s_*` is the campaign across the same pool.
    `paper_protocol_estimate_s` puts the two together for 25 × 1000 trials.
    """
    import os
    from concurrent.futures import ProcessPoolExecutor

    from trustcli.evaluation.experiment import load_experiment
    from trustcli.evaluation.run import _fit_comparators, run_experiment
    from trustcli.sim.engine import plan_ahead

    cores = os.cpu_count() or 1
    paper = ROOT / "scenarios" / "paper.yaml"
    full = load_experiment(paper, trials=trials, repetitions=1)
    text = paper.read_text().replace("../", f"{ROOT}/").replace(
        "scenario: patrol.yaml", f"scenario: {ROOT}/scenarios/patrol.yaml"
    )
    text = "\n".join(line for line in text.splitlines() if not line.startswith("comparators:"))
    long_trials = trials * repetitions
    with tempfile.TemporaryDirectory() as folder:
        without = Path(folder) / "paper-without-comparators.yaml"
        without.write_text(text + "\n")
        sizes = {
            "long": load_experiment(without, trials=trials, repetitions=repetitions),
            "short": load_experiment(without, trials=SHORT_TRIALS, repetitions=1),
        }
        with tempfile.TemporaryDirectory() as tmp:
            # Untimed: a process's first run imports scipy.stats (about 0.4 s, for the
            # results' intervals) and builds the planners, which no later run repeats.
            run_experiment(sizes["short"], Path(tmp), workers=1)
        quickest = {(size, w): float("inf") for size in sizes for w in (1, cores)}
        cpu = {}  # the CPU seconds of the quickest run of each, every process's
        turns = []  # each long turn's efficiency, to show how far the host moves it
        host = host_loop_ms()
        for _ in range(repeats):
            # By turns, one worker then every core, so that a slow spell of the host weighs
            # on both rates rather than on one (this VM's speed has halved for seconds at a
            # time: docs/development.md, "A noisy host").
            took = {}
            for size, experiment in sizes.items():
                for workers in (1, cores):
                    with tempfile.TemporaryDirectory() as tmp:
                        used = processes_cpu_s()
                        start = time.perf_counter()
                        run_experiment(experiment, Path(tmp), workers=workers)
                        took[size, workers] = time.perf_counter() - start
                        used = processes_cpu_s() - used  # the pool's workers are joined
                    if took[size, workers] < quickest[size, workers]:
                        quickest[size, workers] = took[size, workers]
                        cpu[size, workers] = used
            turns.append(took["long", 1] / (took["long", cores] * cores))
            host += host_loop_ms()
    figures["evaluate_trials_per_s_1"] = round(long_trials / quickest["long", 1], 2)
    figures["evaluate_trials_per_s_all"] = round(long_trials / quickest["long", cores], 2)
    # parallel_efficiency = (busy_all / busy_1) / cpu_ratio, exactly: how fully the runs kept
    # their cores busy, which is the pool's doing, and what a trial cost in CPU with every
    # core busy against one, which is the trials' and the host's.
    busy_1 = cpu["long", 1] / quickest["long", 1]
    busy_all = cpu["long", cores] / (cores * quickest["long", cores])
    figures["evaluate_busy_1"] = round(busy_1, 3)
    figures["evaluate_busy_all"] = round(busy_all, 3)
    figures["evaluate_cpu_ratio"] = round(cpu["long", cores] / cpu["long", 1], 3)
    plan_ahead(full.patrol)  # as run_experiment does before its pool forks
    quickest_fit = float("inf")
    for _ in range(repeats):
        with ProcessPoolExecutor(cores) as pool:
            start = time.perf_counter()
            _fit_comparators(pool, str(paper.resolve()), (trials, 1, None), full)
            quickest_fit = min(quickest_fit, time.perf_counter() - start)
    figures["comparators_fit_s_all"] = round(quickest_fit, 2)
    figures["evaluate_repeats"] = repeats
    figures["evaluate_trials"] = trials
    figures["evaluate_repetitions"] = repetitions
    figures["parallel_efficiency"] = round(
        figures["evaluate_trials_per_s_all"] / (figures["evaluate_trials_per_s_1"] * cores), 2
    )
    figures["parallel_efficiency_turns_low"] = round(min(turns), 2)
    figures["parallel_efficiency_turns_high"] = round(max(turns), 2)
    figures["parallel_efficiency_400"] = round(
        quickest["short", 1] / (quickest["short", cores] * cores), 2
    )
    if host:
        figures["host_loop_ms_fastest"] = round(min(host), 1)
        figures["host_loop_ms_slowest"] = round(max(host), 1)
        if max(host) > 1.25 * min(host):
            print(
                f"note: the host's speed moved during the evaluation's figures (a fixed loop"
                f" took {min(host):.0f}–{max(host):.0f} ms on one core or another): read"
                " parallel_efficiency with care, or run again",
                file=sys.stderr,
            )
    figures["paper_protocol_estimate_s"] = round(
        figures["comparators_fit_s_all"] + 25_000 / figures["evaluate_trials_per_s_all"], 1
    )


def evaluate_in_own_process(trials: int, repetitions: int, repeats: int) -> dict:
    """`bench_evaluate`'s figures from a process of their own (this script with --only
    evaluate), as `trust evaluate` runs in one: a pool forks from its parent, and after the
    figures above this process holds a heap a third larger (the 1,000,000-relationship base
    and the 100,000 cases, freed but still mapped), whose pages every fork copies the tables
    of and every worker's exit tears down. Measured here, parallel_efficiency read 0.83
    where the same runs in a process of their own read 0.91."""
    import subprocess

    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "evaluate.json"
        subprocess.run(
            [sys.executable, __file__, "--only", "evaluate", "--out", str(out),
             "--evaluate-trials", str(trials), "--evaluate-repetitions", str(repetitions),
             "--evaluate-repeats", str(repeats)],
            check=True,
            stdout=subprocess.DEVNULL,  # its own table; the figures come back in its file
        )  # fmt: skip
        figures = json.loads(out.read_text())
    figures.pop("compile_s")  # this process's is the one that counts
    return figures


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--queries", type=int, default=200_000)
    parser.add_argument("--sim-runs", type=int, default=15, help="runs per behavior and operator")
    parser.add_argument("--run-trials", type=int, default=300, help="trials timed for run_ms")
    parser.add_argument(
        "--run-repeats", type=int, default=5, help="passes over them (run_ms: the least)"
    )
    parser.add_argument(
        "--only",
        choices=["explain", "sim", "run", "retrieval", "evaluate"],
        help="one group of figures",
    )
    parser.add_argument(
        "--evaluate-repeats", type=int, default=3, help="runs of each evaluation (the quickest)"
    )
    parser.add_argument(
        "--evaluate-trials",
        type=int,
        default=1000,
        help="paper.yaml's trials per repetition in the long evaluations (as the protocol's)",
    )
    parser.add_argument(
        "--evaluate-repetitions",
        type=int,
        default=2,
        help="repetitions in the long evaluations (parallel_efficiency is read over them)",
    )
    parser.add_argument("--out", default=str(ROOT / "bench.json"))
    args = parser.parse_args()
    for option, value in (("--run-repeats", args.run_repeats),
                          ("--evaluate-repeats", args.evaluate_repeats),
                          ("--evaluate-trials", args.evaluate_trials),
                          ("--evaluate-repetitions", args.evaluate_repetitions)):  # fmt: skip
        if value < 1:
            parser.error(f"{option} must be at least 1, not {value}")

    figures: dict[str, float] = {}
    from trustcli.sim.precompile import compile_kernels

    # Compilation (a cold cache's first run) is not simulation: done, and timed, first.
    start = time.perf_counter()
    compile_kernels(note=lambda text: print(text, file=sys.stderr))
    figures["compile_s"] = round(time.perf_counter() - start, 2)
    if args.only in (None, "explain"):
        bench_explain(figures, args.queries)
    if args.only in (None, "sim"):
        bench_sim(figures, args.sim_runs)
    if args.only in (None, "run"):
        bench_run(figures, args.run_trials, args.run_repeats)
    if args.only in (None, "retrieval"):
        bench_retrieval(figures)
    if args.only == "evaluate":
        bench_evaluate(
            figures, args.evaluate_trials, args.evaluate_repetitions, args.evaluate_repeats
        )
    elif args.only is None:
        figures.update(
            evaluate_in_own_process(
                args.evaluate_trials, args.evaluate_repetitions, args.evaluate_repeats
            )
        )

    from rich.console import Console
    from rich.table import Table

    table = Table(title="trust bench (one core)", title_justify="left")
    table.add_column("figure")
    table.add_column("value", justify="right")
    for name, value in figures.items():
        table.add_row(name, f"{value:,}")
    Console().print(table)
    Path(args.out).write_text(json.dumps(figures, indent=2) + "\n")


if __name__ == "__main__":
    main()
