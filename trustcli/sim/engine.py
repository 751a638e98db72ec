"""One run of the patrol command: the robot drives, scans and classifies; the operator watches.

A run is assembled from its parts, each in its own module with the kernels that compute it:
`mission` (what the robot sets out to do: the goal, the objects, detours, scans), `motion`
(the path and the controller), `perception` (the camera), `operator` (interruptions and the
log) and `physics` (pymunk near contacts, and the geometry that keeps it away otherwise).
docs/simulator.md describes the model.

Time is stepped only when something can happen that needs it (`motion`); while the robot
stands and scans, time jumps by the scan time.

Every random draw comes from the run's generator, in a fixed order, so a run is a function of
(scenario, behavior, operator, seed).
"""

from __future__ import annotations

import functools
import hashlib
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from trustcli.core.behavior import Behavior
from trustcli.sim.draws import Draws
from trustcli.sim.mission import Mission, SuspiciousObject, place_objects
from trustcli.sim.motion import BRAKE_SHARE, Motion
from trustcli.sim.operator import COMPLETED, FAILED, INTERRUPTED, Interruption, Watching
from trustcli.sim.perception import Perception
from trustcli.sim.physics import Physics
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
    #: What `Watching.event` logged: (t [s], type, x, y [m], data) each.
    logged: list[tuple]
    objects: tuple[SuspiciousObject, ...]
    said: dict[int, str]
    path: np.ndarray
    stepped_s: float

    @property
    def completed(self) -> bool:
        return self.outcome == COMPLETED

    @functools.cached_property
    def events(self) -> list[dict[str, Any]]:
        """The run's log, a line each: its time [s], type, where the robot was [m], data."""
        return [
            {"t_s": round(t, 3), "type": kind, "at": [round(x, 2), round(y, 2)], **data}
            for t, kind, x, y, data in self.logged
        ]

    def record(self) -> dict[str, Any]:
        record: dict[str, Any] = {
            "kind": "run",
            "schema_version": 1,
            "run": self.run,
            "seed": self.seed,
            "behavior": self.behavior.as_dict(),
            "operator": self.operator,
            "outcome": self.outcome,
            "duration_s": round(self.duration_s, 3),
            "contacts": self.contacts,
            "missed": self.missed,
            "false_positives": self.false_positives,
            "false_negatives": self.false_negatives,
            "classified": self.classified,
        }
        if self.interruption is not None:
            i = self.interruption
            record["interruption"] = {
                "reason": i.reason,
                "at_s": round(i.at_s, 3),
                "feedback": {"category": i.category, "phrase": i.phrase},
            }
        if self.failure is not None:
            record["failure"] = self.failure
        record["objects"] = [
            {
                "position": [round(o.position[0], 3), round(o.position[1], 3)],
                "appearance": o.appearance.name,
                "dangerous": o.dangerous,
                "said": self.said.get(o.index),
            }
            for o in self.objects
        ]
        record["events"] = self.events
        return record


class _Run(Mission, Motion, Perception, Watching, Physics):
    """The state of one run. Positions are (x, y) tuples of floats [m]."""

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
        self.brake = BRAKE_SHARE * self.robot.max_acceleration_mps2
        #: The run's random numbers: every draw of the run, in order (`draws.Draws`).
        self.draws = Draws(rng)
        #: What the controller kernel reads of the run, packed by the first `follow`.
        self.constants: np.ndarray | None = None

        self.objects = place_objects(patrol, self.draws)
        self.object_xy = np.array(
            [(*o.position, o.appearance.visibility) for o in self.objects], dtype=float
        ).reshape(-1, 3)
        #: Per object, as kernels read it: 0 unnoticed, 1 unnoticed in range, 2 detected or missed.
        self.sensing = np.zeros(len(self.objects), dtype=np.int64)
        self.detected: set[int] = set()
        self.missed: set[int] = set()
        self.classified: dict[int, str] = {}
        self.queue: list[int] = []
        #: Where the robot believes each detected object is (its camera's estimate).
        self.sensed: dict[int, tuple[float, float]] = {}
        self.refined: set[int] = set()
        #: Where the camera last looked at every object, how far the robot may move from
        #: there before any unnoticed object can come into range, and the slack of an update
        #: under way [m] (see `perception.camera`).
        self.sense_slack = (0.0, 0.0, -math.inf, math.inf)

        self.t = 0.0
        self.stepped_s = 0.0
        #: The log as `Watching.event` keeps it (see `RunResult.events`).
        self.events: list[tuple] = []
        self.path_log: list[tuple[float, float, float]] = []
        self.contacts = 0
        self.false_positives = 0
        self.false_negatives = 0
        self.late_checked = False
        self.end: tuple[str, Interruption | None, str | None] | None = None
        self._init_physics()

    def position(self) -> tuple[float, float]:
        return self.x, self.y

    def result(self) -> RunResult:
        self.release_space()
        outcome, interruption, failure = self.end
        path = np.array(self.path_log) if self.record_path else np.zeros((0, 3))
        return RunResult(
            run=self.run_index,
            seed=self.seed,
            behavior=self.behavior,
            operator=self.operator.name,
            outcome=outcome,
            duration_s=self.t,
            contacts=self.contacts,
            missed=len(self.missed),
            false_positives=self.false_positives,
            false_negatives=self.false_negatives,
            classified=len(self.classified),
            interruption=interruption,
            failure=failure,
            logged=self.events,
            objects=self.objects,
            said=dict(self.classified),
            path=path,
            stepped_s=self.stepped_s,
        )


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
