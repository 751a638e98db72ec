"""One run of the patrol command: the robot drives, scans and classifies; the operator watches.

A run is assembled from its parts, each in its own module with the kernels that compute it:
`mission` (what the robot sets out to do: the goal, detours, scans), `placing` (where the
objects are), `motion` (the path and the controller), `perception` (the camera), `operator`
(interruptions and the log) and `physics` (pymunk near contacts, and the geometry that keeps
it away otherwise; Chipmunk's calls in `chipmunk`).
docs/simulator.md describes the model.

A run is one call of the compiled `mission.execute`, which places the objects, runs the
command and builds and takes down a pymunk space if it needs one (docs/simulator.md, "The
engine: one compiled run"). Python gives it three things, each an object of its own here:

- `RunInputs`: the arrays it reads, made once for a behavior and an operator and kept for
  the runs that follow (a trial's runs share them);
- `physics.PymunkShapes`: the shapes its spaces are made of, lent for the run;
- the run's draws (`draws.Draws`),

and `RunResult` reads what the kernel returns, each field when it is first asked for.

Runs of one behavior and one operator that are known to be needed can be one call of
`mission.execute` too (`simulate_runs`, each seeded from its `RunSeed`): `RunOutcome` then
says how each ended, all an evaluation's trial reads of a run.

Every random draw comes from the run's stream of uniforms, drawn from its generator in a
fixed order, so a run is a function of (scenario, behavior, operator, seed), the same on
every machine.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from typing import Any

import numpy as np

from trustcli.core.behavior import Behavior
from trustcli.sim import physics
from trustcli.sim import state as st
from trustcli.sim.draws import AT_SIZE, CHUNK, Draws, RunSeed, entropy_rows, entropy_words
from trustcli.sim.mission import (
    DETOUR_MARGIN_M,
    ENDED_AT,
    ENDED_COLUMNS,
    ENDED_END,
    ENDED_FAILURE,
    ENDED_PHRASE,
    ENDED_REASON,
    ENDED_T,
    execute,
)
from trustcli.sim.motion import BRAKE_SHARE
from trustcli.sim.operator import (
    COMPLETED,
    END_FAILED,
    END_INTERRUPTED,
    ENDS,
    FAILED,
    FAILURES,
    INTERRUPTED,
    Interruption,
    event_lines,
    operator_array,
    phrases,
)
from trustcli.sim.physics import PymunkShapes, contact_kinds
from trustcli.sim.placing import SuspiciousObject, objects_of, placing_arrays
from trustcli.sim.world import PADDING, REASONS, OperatorModel, Patrol
from trustcli.stopping import HELD

__all__ = [
    "COMPLETED",
    "FAILED",
    "INTERRUPTED",
    "Interruption",
    "RunInputs",
    "RunOutcome",
    "RunResult",
    "RunSeed",
    "SuspiciousObject",
    "plan_ahead",
    "run_generator",
    "simulate_run",
    "simulate_runs",
]

#: What the log calls the classifier's two answers (`state.SAID`).
_SAID = ("harmless", "dangerous")
#: Rows of a run's log at first (enough for most; a run that needs more runs again with
#: more).
_LOG_ROWS = 64
#: Runs' inputs kept per patrol: a trial's runs share one; trials come one after another.
_KEPT_INPUTS = 16


def plan_ahead(patrol: Patrol) -> None:
    """Build now every planner a run of `patrol` can ask for (`Patrol.planner_for`): one per
    padding its behaviors can have, and the detours'. For a process about to fork workers:
    they then all have them, instead of each building those its trials ask for (for the
    paper's space 21, of about 13 ms each, in every worker of every run)."""
    for padding in (*patrol.scenario.space.component(PADDING).values, DETOUR_MARGIN_M):
        patrol.planner_for(padding)


class RunInputs:
    """What the compiled run reads for one behavior and one operator model, made once and
    kept for the runs that follow (`RunInputs.of`): the controller's and the run's constants
    (`motion.advance`'s, `state`'s M), the static world, the planner for the behavior's
    padding, the static obstacles a detour keeps clear of, the operator's probabilities,
    and what the objects are placed by; with what the result is read with.

    Attributes:
        arrays: `mission.execute`'s inputs (`state.Inputs`).
        path_rows: room for a recorded path [control periods], 1 when none is recorded.
        feedback: per reason the operator interrupts for, its feedback category and phrases.
    """

    def __init__(self, patrol: Patrol, behavior: Behavior, operator: OperatorModel,
                 record_path: bool):  # fmt: skip
        self.patrol, self.behavior, self.operator = patrol, behavior, operator
        self.record_path = record_path
        values = patrol.behavior_values(behavior)
        planner = patrol.planner_for(values["padding"])
        if not hasattr(planner, "kernel_args"):
            raise TypeError(f"planner {type(planner).__name__} has no kernel_args()")
        controller, constants = _constants(patrol, values, operator, record_path)
        watching, self.feedback = _watching(patrol, operator)
        self.arrays = st.Inputs(
            controller, constants, patrol.shape_arrays(), planner.kernel_args(),
            patrol.planner_for(DETOUR_MARGIN_M).obstacles.packed, patrol.obstacle_arrays(),
            watching, placing_arrays(patrol),
        )  # fmt: skip
        timing = patrol.timing
        self.path_rows = int(timing.time_cap_s / timing.control_period_s) + 64 if record_path else 1

    @classmethod
    def of(cls, patrol: Patrol, behavior: Behavior, operator: OperatorModel,
           record_path: bool) -> RunInputs:  # fmt: skip
        """The inputs for runs of `behavior` watched by `operator`: the last ones made for
        these very objects, or new ones. Kept by the objects themselves, which the kept
        inputs hold: a model made anew (a `dataclasses.replace`) is another object, and
        can never be taken for one kept here even if CPython gives it a freed one's id."""
        kept = patrol._arrays.setdefault("run inputs", {})
        key = (id(behavior), id(operator), record_path, physics.PERSISTENCE)
        inputs = kept.get(key)
        if inputs is None or inputs.behavior is not behavior or inputs.operator is not operator:
            inputs = cls(patrol, behavior, operator, record_path)
            kept.pop(key, None)
            if len(kept) >= _KEPT_INPUTS:
                del kept[next(iter(kept))]
            kept[key] = inputs
        return inputs

    def run(self, draws: Draws, pym: np.ndarray) -> tuple[st.Result, list]:
        """The run by the compiled `mission.execute`, run again from its start with what it
        asked for when it stopped short (more draws, more room in its log): a run is a
        function of its draws, so it comes out as it would have at once. Returns the
        kernel's arrays (`state.Result`) and how the run ended (its row of `execute`'s
        `ended`, `mission.ENDED_*`, as Python numbers)."""
        log_rows, path_rows = _LOG_ROWS, self.path_rows
        ended = np.empty((1, ENDED_COLUMNS))
        while True:
            with HELD:  # a signal's exception never lands inside the compiled run
                _, arrays = execute(self.arrays, log_rows, path_rows, pym, draws.u, draws.at,
                                    _NO_SEEDS, ended)  # fmt: skip
            needs = arrays.ints[st.NEEDS]
            if needs == 0:
                draws.leave()
                return arrays, ended[0].tolist()
            if needs == st.NEEDS_DRAWS:
                draws.again()  # from the first draw again, with more room for them
            elif needs == st.NEEDS_ROOM:
                draws.restart()
                log_rows *= 4
                path_rows *= 2
            else:  # pragma: no cover - the scenario check guarantees room
                raise RuntimeError("no room for the objects")

    def runs(self, seeds: np.ndarray, pym: np.ndarray) -> tuple[int, np.ndarray]:
        """Runs seeded from the rows of `seeds` (`draws.entropy_words`), one after another
        in one call of the compiled `mission.execute`, up to the first that stops short.
        Returns how many were done and how each ended (`mission.ENDED_*`, a row each)."""
        ended = np.empty((seeds.shape[0], ENDED_COLUMNS))
        if not seeds.shape[0]:  # (`execute` given no seeds runs once from the stream given)
            return 0, ended
        with HELD:
            done, _ = execute(self.arrays, _LOG_ROWS, self.path_rows, pym, np.empty(CHUNK),
                              np.empty(AT_SIZE, dtype=np.int64), seeds, ended)  # fmt: skip
        return done, ended


#: `execute`'s seeds for one run from the stream given.
_NO_SEEDS = np.zeros((0, 1), dtype=np.int64)


def _watching(patrol: Patrol, operator: OperatorModel) -> tuple[np.ndarray, dict]:
    """What the run reads of the operator (`operator.operator_array`) and what its result is
    read with (per reason the operator interrupts for, its feedback category and phrases),
    made once per operator model: a trial's every behavior is watched by the same one. Kept
    by the model itself, as `RunInputs.of` keeps its inputs."""
    kept = patrol._arrays.setdefault("watching", {})
    made = kept.get(id(operator))
    if made is None or made[0] is not operator:
        vocabulary = patrol.scenario.vocabulary
        feedback = {
            reason: (vocabulary.category(operator.feedback[reason]).name,
                     phrases(operator, vocabulary, reason))
            for reason in REASONS if reason in operator.feedback
        }  # fmt: skip
        kept.pop(id(operator), None)
        if len(kept) >= _KEPT_INPUTS:
            del kept[next(iter(kept))]
        made = kept[id(operator)] = (operator, operator_array(operator, vocabulary), feedback)
    return made[1], made[2]


def _constants(patrol: Patrol, values: dict[str, float], operator: OperatorModel,
               record_path: bool) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """What the kernels read of the run: the controller's constants (`motion.advance`) and
    the rest (`state`'s M)."""
    robot, timing, sensor, world = patrol.robot, patrol.timing, patrol.sensor, patrol.world
    classifier = patrol.classifier
    cap = values["speed"]
    control = timing.control_period_s
    substeps = max(1, round(control / timing.time_step_s))
    controller = np.zeros(st.C_SIZE)  # the path's own, C_TOLERANCE … C_TOTAL: `motion.follow`
    for index, value in (
        (st.C_A_MAX, robot.max_acceleration_mps2), (st.C_MASS, robot.mass_kg),
        (st.C_TAU, robot.response_time_s), (st.C_LOOK_S, robot.lookahead_s),
        (st.C_LOOK_MIN, robot.lookahead_min_m),
        (st.C_BRAKE, BRAKE_SHARE * robot.max_acceleration_mps2), (st.C_TOP, cap),
        (st.C_STUCK_AFTER, timing.stuck_after_s), (st.C_CONTROL, control),
        (st.C_SUBSTEP, control / substeps), (st.C_SUBSTEPS, substeps),
        (st.C_INVERSE_MASS, 1.0 / robot.mass_kg), (st.C_RADIUS, robot.radius_m),
        (st.C_NOISE, robot.actuation_noise), (st.C_RANGE, sensor.range_m),
        (st.C_TIME_LIMIT, operator.time_limit_s), (st.C_TIME_CAP, timing.time_cap_s),
        (st.C_DETECTION_RATE, sensor.detection_rate_per_s),
        (st.C_BLUR_SPEED, sensor.blur_speed_mps),
    ):  # fmt: skip
        controller[index] = value
    constants = np.zeros(st.M_SIZE)
    for index, value in (
        (st.SIGMA, robot.position_error_m + robot.position_error_s * cap),
        (st.RADIUS, robot.radius_m), (st.CORNER_SPEED, robot.corner_speed_mps),
        (st.GOAL_TOLERANCE, robot.goal_tolerance_m), (st.SCAN_TIME, values["scan_time"]),
        (st.SCAN_DISTANCE, values["scan_distance"]),
        (st.LOCATE_NOISE, sensor.localisation_noise_m), (st.RANGE, sensor.range_m),
        (st.GOAL_X, world.goal[0]), (st.GOAL_Y, world.goal[1]),
        (st.TIME_LIMIT, operator.time_limit_s), (st.TIME_CAP, timing.time_cap_s),
        (st.CONTROL, control), (st.SUBSTEPS, substeps), (st.SUBSTEP, control / substeps),
        (st.RECORD, float(record_path)), (st.CAP, cap),
        (st.TRACE_RATE, classifier.trace_rate_per_s),
        (st.TRACE_DECAY, classifier.trace_decay_m),
        (st.FALSE_ALARM_BASE, classifier.false_alarm_base),
        (st.FALSE_ALARM_DISTANCE, classifier.false_alarm_distance_m),
        (st.FALSE_ALARM_TIME, classifier.false_alarm_time_s),
        (st.DETECTION_RATE, sensor.detection_rate_per_s),
        (st.BLUR_SPEED, sensor.blur_speed_mps),
        (st.START_X, world.start[0]), (st.START_Y, world.start[1]),
        (st.PERSISTENCE, physics.PERSISTENCE),
    ):  # fmt: skip
        constants[index] = value
    return controller, constants


class _Read:
    """A field of `RunResult` read from the kernel's arrays when first asked for: the
    element `index` of the array named `array` (S or N), as `kind` (float or int)."""

    def __init__(self, array: str, index: int, kind: type):
        self.array, self.index, self.kind = array, index, kind

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    def __get__(self, result, owner=None):
        if result is None:
            return self
        value = self.kind(getattr(result, self.array)[self.index])
        result.__dict__[self.name] = value  # read once: later reads find it in the instance
        return value


class RunOutcome:
    """How one run ended: what the agent is told of it (`session.observation`), and all an
    evaluation's trial reads. `simulate_runs` gives these; `RunResult` is one too.

    Fields: run, seed, behavior, operator (the model's name), outcome, duration_s [s],
    interruption (or None), failure (or None)."""

    def __init__(self, inputs: RunInputs, run: int, seed: int, ended: list) -> None:
        """The outcome of run `run` of a campaign seeded `seed`, from its row of
        `mission.execute`'s `ended` (`mission.ENDED_*`, as Python numbers)."""
        self.run, self.seed, self.behavior = run, seed, inputs.behavior
        self.operator = inputs.operator.name
        end = int(ended[ENDED_END])
        self.outcome = ENDS[end]
        self.duration_s = ended[ENDED_T]
        self.interruption: Interruption | None = None
        if end == END_INTERRUPTED:
            reason = REASONS[int(ended[ENDED_REASON])]
            category, said = inputs.feedback[reason]
            phrase = said[int(ended[ENDED_PHRASE])]
            self.interruption = Interruption(reason, ended[ENDED_AT], category, phrase)
        self.failure = FAILURES[int(ended[ENDED_FAILURE])] if end == END_FAILED else None

    def __repr__(self) -> str:
        return (f"{type(self).__name__}(run={self.run}, seed={self.seed},"
                f" outcome={self.outcome!r}, duration_s={self.duration_s!r})")  # fmt: skip

    @property
    def completed(self) -> bool:
        return self.outcome == COMPLETED


class RunResult(RunOutcome):
    """What happened in one run, read from the compiled run's arrays: how it ended at once,
    every other field when it is first asked for (an evaluation's trial reads its outcome,
    duration and interruption, and nothing else). `record()` is its JSON line; `path` is
    kept for pictures.

    Fields: those of `RunOutcome`, and contacts, missed, false_positives, false_negatives,
    classified, log (the compiled run's log and how to read it), objects, said (object →
    what the robot called it), path ((t [s], x, y [m]) per control period when recorded,
    else empty), stepped_s [s], pymunk_steps (pymunk steps the run took: the rest of its
    stepped time was integrated here)."""

    def __init__(self, inputs: RunInputs, arrays: st.Result, run: int, seed: int,
                 ended: list):  # fmt: skip
        """Run `run` of a campaign seeded `seed`: the kernel's arrays, and how it ended (its
        row of `mission.execute`'s `ended`, read at once; the rest when first asked for)."""
        self._inputs = inputs
        self._S, self._N, self._marks, self._objects, self._log_i, self._log_f, self._path = arrays
        super().__init__(inputs, run, seed, ended)

    stepped_s = _Read("_S", st.STEPPED, float)
    contacts = _Read("_N", st.CONTACTS, int)
    false_positives = _Read("_N", st.FALSE_POSITIVES, int)
    false_negatives = _Read("_N", st.FALSE_NEGATIVES, int)
    pymunk_steps = _Read("_N", st.STEPS, int)

    @functools.cached_property
    def missed(self) -> int:
        """Objects the operator saw missed: driven past undetected, or never classified by the
        time the robot reached the goal."""
        return int(self._marks[:, st.MISSED].sum())

    @functools.cached_property
    def said(self) -> dict[int, str]:
        """What the robot called each object it classified: {object index: "dangerous" or
        "harmless"}."""
        return {i: _SAID[s] for i, s in enumerate(self._marks[:, st.SAID].tolist()) if s >= 0}

    @functools.cached_property
    def classified(self) -> int:
        """Objects the robot classified (right or wrong)."""
        return len(self.said)

    @functools.cached_property
    def objects(self) -> tuple[SuspiciousObject, ...]:
        """The run's suspicious objects: where each is, how it looks, what it really is."""
        return objects_of(self._inputs.patrol, self._objects)

    @functools.cached_property
    def path(self) -> np.ndarray:
        """(t [s], x [m], y [m]) per control period when the run recorded its path
        (`record_path`), else an empty (0, 3) array."""
        if not self._inputs.record_path:
            return np.zeros((0, 3))
        return self._path[: self._N[st.PATH]].copy()

    @functools.cached_property
    def log(self) -> tuple:
        """The compiled run's log (`operator.log`): its rows, and how to read them."""
        patrol = self._inputs.patrol
        return (self._log_i, self._log_f, int(self._N[st.EVENTS]), self._inputs.operator,
                patrol.scenario.vocabulary, contact_kinds(patrol), _SAID)  # fmt: skip

    @functools.cached_property
    def logged(self) -> list[tuple]:
        """The log's lines: (t [s], type, x, y [m], data) each, made when first read (a trial
        of an evaluation never reads them)."""
        return event_lines(*self.log)

    @functools.cached_property
    def events(self) -> list[dict[str, Any]]:
        """The run's log, a line each: its time [s], type, where the robot was [m], data."""
        return [
            {"t_s": round(t, 3), "type": kind, "at": [round(x, 2), round(y, 2)], **data}
            for t, kind, x, y, data in self.logged
        ]

    def record(self) -> dict[str, Any]:
        """Its record, kind: run (`trustcli.files.records.run_record`)."""
        from trustcli.files.records import run_record

        return run_record(self)


def simulate_run(
    patrol: Patrol,
    behavior: Behavior,
    operator: OperatorModel,
    rng: np.random.Generator | RunSeed,
    *,
    run: int = 0,
    seed: int = 0,
    record_path: bool = False,
) -> RunResult:
    """One command: drive from start to goal, scanning the objects on the way, until done or
    interrupted. `rng`: the run's generator, or the seed of its SeedSequence as numbers
    (`RunSeed`: the same stream, made without numpy's seeding). `run` and `seed` are
    recorded so the run can be found again."""
    inputs = RunInputs.of(patrol, behavior, operator, record_path)
    draws = Draws.of(rng)
    with PymunkShapes.lent(patrol) as pym:
        arrays, ended = inputs.run(draws, pym)
    return RunResult(inputs, arrays, run, seed, ended)


def simulate_runs(
    patrol: Patrol,
    behavior: Behavior,
    operator: OperatorModel,
    seeds: Sequence[RunSeed],
    *,
    run: int = 0,
    seed: int = 0,
) -> list[RunOutcome]:
    """Commands of one behavior watched by one operator, run i seeded `seeds[i]`: how each
    ended, as `simulate_run(patrol, behavior, operator, seeds[i])` would say, bit for bit
    (a run depends on its seed alone). They run one after another in one call of the
    compiled run, so each costs its simulation and little else: an evaluation's trial runs
    its commands up to the first one a verdict could follow this way. `run` and `seed`: the
    first run's number (the others follow it) and the campaign's seed, recorded."""
    inputs = RunInputs.of(patrol, behavior, operator, False)
    outcomes: list[RunOutcome] = []
    words = entropy_rows(seeds)  # all at once, or (seeds of other sizes) a run at a time
    while len(outcomes) < len(seeds):
        first = len(outcomes)
        rest = words[first:] if words is not None else entropy_words(seeds[first])[None, :]
        with PymunkShapes.lent(patrol) as pym:
            done, ended = inputs.runs(rest, pym)
        outcomes += [RunOutcome(inputs, run + first + i, seed, row)
                     for i, row in enumerate(ended[:done].tolist())]  # fmt: skip
        if done < len(rest):  # it stopped short: this one run alone, given what it needs
            n = len(outcomes)
            outcomes.append(simulate_run(patrol, behavior, operator, seeds[n], run=run + n,
                                         seed=seed))  # fmt: skip
    return outcomes


def run_generator(seed: int, run: int) -> np.random.Generator:
    """The generator of run number `run` of a campaign seeded `seed`: independent of every
    other run and of how many workers share the campaign."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(run,)))
