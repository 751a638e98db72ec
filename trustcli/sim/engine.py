"""One run of the patrol command: the robot drives, scans and classifies; the operator watches.

A run is assembled from its parts, each in its own module with the kernels that compute it:
`mission` (what the robot sets out to do: the goal, the objects, detours, scans), `motion`
(the path and the controller), `perception` (the camera), `operator` (interruptions and the
log) and `physics` (pymunk near contacts, and the geometry that keeps it away otherwise).
docs/simulator.md describes the model.

A run is one call of the compiled `mission.execute` over the arrays of `state`; `_Run`
builds them and `RunResult` reads them (docs/simulator.md, "The engine: one compiled run").
Time is stepped only when something can happen that needs it (`motion`); while the robot
stands and scans, time jumps by the scan time.

Every random draw comes from the run's stream of uniforms (`draws`), drawn from its
generator in a fixed order, so a run is a function of (scenario, behavior, operator, seed),
the same on every machine.
"""

from __future__ import annotations

import functools
import hashlib
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from trustcli.core.behavior import Behavior
from trustcli.sim import physics
from trustcli.sim import state as st
from trustcli.sim.draws import Draws
from trustcli.sim.mission import DETOUR_MARGIN_M, SuspiciousObject, execute, place_objects
from trustcli.sim.motion import BRAKE_SHARE
from trustcli.sim.operator import (
    COMPLETED,
    END_FAILED,
    END_INTERRUPTED,
    FAILED,
    INTERRUPTED,
    Interruption,
    event_lines,
    operator_array,
)
from trustcli.sim.physics import Physics, contact_kinds
from trustcli.sim.world import OperatorModel, Patrol

__all__ = [
    "COMPLETED",
    "FAILED",
    "INTERRUPTED",
    "Interruption",
    "RunResult",
    "SuspiciousObject",
    "run_generator",
    "simulate_run",
]


@dataclass
class RunResult:
    """What happened in one run. `record()` is its JSON line; `path` is kept for pictures."""

    run: int
    seed: int
    behavior: Behavior
    operator: str
    outcome: str
    duration_s: float
    contacts: int
    missed: int
    false_positives: int
    false_negatives: int
    classified: int
    interruption: Interruption | None
    failure: str | None
    #: The compiled run's log (`operator.log`): its rows, and how to read them.
    log: tuple = field(repr=False)
    objects: tuple[SuspiciousObject, ...]
    said: dict[int, str]
    path: np.ndarray
    stepped_s: float
    #: pymunk steps the run took (the rest of its stepped time was integrated here).
    pymunk_steps: int = 0

    @property
    def completed(self) -> bool:
        return self.outcome == COMPLETED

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


class _Run(Physics):
    """One run: what Python builds for the compiled run (`mission.execute`), and what it
    reads back. Positions are (x, y) tuples of floats [m]."""

    def __init__(
        self,
        patrol: Patrol,
        behavior: Behavior,
        operator: OperatorModel,
        rng: np.random.Generator,
        run: int,
        seed: int,
        record_path: bool,
    ):
        self.patrol, self.behavior, self.operator, self.rng = patrol, behavior, operator, rng
        self.run_index, self.seed, self.record_path = run, seed, record_path
        values = patrol.behavior_values(behavior)
        self.cap = values["speed"]
        self.padding = values["padding"]
        self.scan_time = values["scan_time"]
        self.scan_distance = values["scan_distance"]
        self.robot, self.sensor, self.timing = patrol.robot, patrol.sensor, patrol.timing
        self.planner = patrol.planner_for(self.padding)
        if not hasattr(self.planner, "kernel_args"):
            raise TypeError(f"planner {type(self.planner).__name__} has no kernel_args()")
        self.brake = BRAKE_SHARE * self.robot.max_acceleration_mps2
        #: The run's random numbers: every draw of the run, in order (`draws.Draws`).
        self.draws = Draws(rng)
        self.objects = place_objects(patrol, self.draws)
        #: The objects as the kernels read them (`state.OBJ_*`).
        self.object_rows = np.array(
            [
                (*o.position, o.appearance.visibility, o.appearance.radius_m, o.dangerous,
                 o.appearance.trace, o.appearance.clutter)
                for o in self.objects
            ],
            dtype=float,
        ).reshape(-1, 7)  # fmt: skip
        self._init_physics()

    def _constants(self) -> tuple[np.ndarray, np.ndarray]:
        """What the kernels read of the run: the controller's constants (`motion.advance`)
        and the rest (`state`'s M)."""
        robot, timing, sensor, world = self.robot, self.timing, self.sensor, self.patrol.world
        classifier = self.patrol.classifier
        control = timing.control_period_s
        substeps = max(1, round(control / timing.time_step_s))
        controller = np.array(
            [
                robot.max_acceleration_mps2, robot.mass_kg, robot.response_time_s,
                robot.lookahead_s, robot.lookahead_min_m, self.brake, self.cap,
                timing.stuck_after_s, control, control / substeps, substeps,
                1.0 / robot.mass_kg, robot.radius_m, 0.0, 0.0, 0.0, 0.0, robot.actuation_noise,
                sensor.range_m, self.operator.time_limit_s, timing.time_cap_s,
                sensor.detection_rate_per_s, sensor.blur_speed_mps,
            ],
            dtype=float,
        )  # fmt: skip
        constants = np.zeros(st.M_SIZE)
        for index, value in (
            (st.SIGMA, robot.position_error_m + robot.position_error_s * self.cap),
            (st.RADIUS, robot.radius_m), (st.CORNER_SPEED, robot.corner_speed_mps),
            (st.GOAL_TOLERANCE, robot.goal_tolerance_m), (st.SCAN_TIME, self.scan_time),
            (st.SCAN_DISTANCE, self.scan_distance),
            (st.LOCATE_NOISE, sensor.localisation_noise_m), (st.RANGE, sensor.range_m),
            (st.GOAL_X, world.goal[0]), (st.GOAL_Y, world.goal[1]),
            (st.TIME_LIMIT, self.operator.time_limit_s), (st.TIME_CAP, timing.time_cap_s),
            (st.CONTROL, control), (st.SUBSTEPS, substeps), (st.SUBSTEP, control / substeps),
            (st.RECORD, float(self.record_path)), (st.CAP, self.cap),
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

    def execute(self) -> RunResult:
        """The run, by the compiled `mission.execute`: run again from the start, with what
        it asked for, when it stopped short (its space, more draws, more room in the log);
        a run is a function of its draws, so it comes out as it would have at once."""
        patrol = self.patrol
        # By the operator's fields, not its id: a model made anew (a `dataclasses.replace`)
        # may get a freed one's id.
        key = ("run inputs", repr(self.operator), physics.PERSISTENCE, self.cap, self.padding,
               self.scan_time, self.scan_distance, self.record_path)  # fmt: skip
        made = patrol._arrays.get(key)
        if made is None:  # the same for every run of this behavior and operator
            controller, constants = self._constants()
            operator = operator_array(self.operator, patrol.scenario.vocabulary)
            statics = patrol.planner_for(DETOUR_MARGIN_M).obstacles.packed
            made = patrol._arrays[key] = (controller, constants, operator, statics)
        controller, constants, operator, statics = made
        objects = self.object_rows
        world = (self.ground, self.rects, self.circles, self.walls)
        run = (controller, constants, world, self.planner.kernel_args(), statics,
               patrol.obstacle_arrays(), operator, objects)  # fmt: skip
        # Whether the last run of this behavior needed pymunk: then its space is built
        # first, not after a run that stops short for it (either way, the same run).
        needed = patrol._arrays.setdefault("needed a space", {})
        if needed.get(key[3:]):
            self._build_space()
        draws = self.draws
        draws.reserve(_DRAWS)
        start = int(draws.at[0])
        log_rows, path_rows = _LOG_ROWS, 1
        if self.record_path:
            path_rows = int(self.timing.time_cap_s / self.timing.control_period_s) + 64
        while True:
            S, N, marks, sensed, order, queue = st.fresh(len(self.objects))
            log_i, log_f = np.zeros((log_rows, 4), dtype=np.int64), np.zeros((log_rows, 4))
            path_log = np.zeros((path_rows, 3))
            mut = (S, N, marks, sensed, order, queue, log_i, log_f, path_log)
            self.contacts[:] = 0
            draws.at[0] = start
            execute(run, mut, (self.handles, self.view, self.contacts), draws.u, draws.at)
            needs = N[st.NEEDS]
            if needs == 0:
                needed[key[3:]] = self.space is not None and N[st.STEPS] > 0
                break
            if needs == st.NEEDS_SPACE or N[st.STEPS] > 0:
                # A fresh space: one the stopped run has stepped keeps its contacts cached.
                self.release_space()
                self._build_space()
            if needs == st.NEEDS_DRAWS:
                draws.at[0] = start
                draws.reserve(2 * (draws.u.shape[0] - start))
                start = int(draws.at[0])
            elif needs == st.NEEDS_ROOM:
                log_rows *= 4
                path_rows *= 2
        self.release_space()
        return self.result(S, N, marks, log_i, log_f, path_log)

    def result(self, S, N, marks, log_i, log_f, path_log) -> RunResult:
        from trustcli.sim.operator import ENDS, FAILURES, phrases
        from trustcli.sim.world import REASONS

        vocabulary = self.patrol.scenario.vocabulary
        interruption = failure = None
        if N[st.END] == END_INTERRUPTED:
            reason = REASONS[N[st.REASON]]
            category = vocabulary.category(self.operator.feedback[reason]).name
            phrase = phrases(self.operator, vocabulary, reason)[N[st.PHRASE]]
            interruption = Interruption(reason, float(S[st.INTERRUPTED_AT]), category, phrase)
        elif N[st.END] == END_FAILED:
            failure = FAILURES[N[st.FAILURE]]
        said = {
            i: _SAID[s] for i, s in enumerate(marks[:, st.SAID].tolist()) if s >= 0
        }
        log = (log_i, log_f, int(N[st.EVENTS]), self.operator, vocabulary,
               contact_kinds(self.patrol), _SAID)  # fmt: skip
        path = path_log[: N[st.PATH]].copy() if self.record_path else np.zeros((0, 3))
        return RunResult(
            run=self.run_index,
            seed=self.seed,
            behavior=self.behavior,
            operator=self.operator.name,
            outcome=ENDS[int(N[st.END])],
            duration_s=float(S[st.T]),
            contacts=int(N[st.CONTACTS]),
            missed=int(marks[:, st.MISSED].sum()),
            false_positives=int(N[st.FALSE_POSITIVES]),
            false_negatives=int(N[st.FALSE_NEGATIVES]),
            classified=len(said),
            interruption=interruption,
            failure=failure,
            log=log,
            objects=self.objects,
            said=said,
            path=path,
            stepped_s=float(S[st.STEPPED]),
            pymunk_steps=int(N[st.STEPS]),
        )


#: What the log calls the classifier's two answers (`state.SAID`).
_SAID = ("harmless", "dangerous")
#: Uniforms drawn for a run before it starts, and rows of its log (enough for most; a run
#: that needs more runs again with more).
_DRAWS, _LOG_ROWS = 1024, 64


def simulate_run(
    patrol: Patrol,
    behavior: Behavior,
    operator: OperatorModel,
    rng: np.random.Generator,
    *,
    run: int = 0,
    seed: int = 0,
    record_path: bool = False,
) -> RunResult:
    """One command: drive from start to goal, scanning the objects on the way, until done or
    interrupted. `run` and `seed` are recorded so the run can be found again."""
    state = _Run(patrol, behavior, operator, rng, run, seed, record_path)
    try:
        return state.execute()
    finally:  # the lent shapes go back even when the run raises (Ctrl-C in a notebook)
        state.release_space()


def run_generator(seed: int, run: int) -> np.random.Generator:
    """The generator of run number `run` of a campaign seeded `seed`: independent of every
    other run and of how many workers share the campaign."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(run,)))


#: Behaviors whose runs reach every kernel a run calls: fast with no padding (contacts,
#: pymunk), slow and careful (approaches, scans, detours), and one recorded period by period.
_WARM_UP = (
    ("speed=10.0,padding=0.1,scan_time=0.5,scan_distance=1.0", False),
    ("speed=2.0,padding=0.5,scan_time=3.0,scan_distance=0.5", False),
    ("speed=0.5,padding=2.0,scan_time=5.0,scan_distance=0.25", True),
)


def _machine() -> str:
    """What numba compiles for: the CPU it targets and its features."""
    import llvmlite.binding
    import numba

    cpu = numba.config.CPU_NAME or llvmlite.binding.get_host_cpu_name()
    features = numba.config.CPU_FEATURES or llvmlite.binding.get_host_cpu_features().flatten()
    return hashlib.sha256(f"{cpu} {features}".encode()).hexdigest()[:16]


def compile_kernels(note=None) -> bool:
    """Compile the simulator's kernels into their cache (`compiled.CACHE`) unless this
    machine's are there already, saying so first through `note` ("compiling the simulator,
    first run only"). Call it in the parent before workers start: they then load the machine
    code from the cache instead of each compiling it. Returns whether it compiled."""
    from trustcli.files.io import shipped
    from trustcli.sim.compiled import CACHE, PURE_PYTHON
    from trustcli.sim.world import load_patrol

    if PURE_PYTHON:
        return False
    stamp = CACHE / f"compiled-{_machine()}"
    if stamp.exists():
        return False
    if note is not None:
        note("compiling the simulator, first run only")
    patrol = load_patrol(shipped("scenarios/patrol.yaml"))
    operator = patrol.operator("speed-focused")
    for k, (behavior, record_path) in enumerate(_WARM_UP):
        chosen = patrol.scenario.space.parse_inline(behavior)
        for run in range(3):
            simulate_run(patrol, chosen, operator, run_generator(k, run), record_path=record_path)
    try:
        stamp.parent.mkdir(parents=True, exist_ok=True)
        stamp.touch()
    except OSError:  # a cache that cannot be written: numba compiles in memory every time
        pass
    return True
