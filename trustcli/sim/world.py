"""The simulated patrol: map, robot, sensor, classifier and operators, as read from a scenario.

Every number of the model lives in the scenario file (`scenarios/patrol.yaml`, explained in
docs/simulator.md); this module holds them as frozen dataclasses and checks that the world
can be simulated at all: start and goal free, the goal reachable, room for the objects.
Lengths are metres, times seconds, speeds m/s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

import numpy as np

from trustcli.core.behavior import Behavior
from trustcli.core.scenario import Scenario
from trustcli.core.trust import REASONS
from trustcli.errors import InputError
from trustcli.files.load import scenario_from
from trustcli.files.read import read_document
from trustcli.files.schemas import ScenarioFile
from trustcli.sim.arith import exp, hypot
from trustcli.sim.compiled import kernel
from trustcli.sim.planner import PLANNERS, circle_polygon, rect_polygon

#: The walls round the map are pymunk segments this thick (radius) [m].
WALL_RADIUS_M = 0.05
#: The components the simulator reads from a behavior, and what it uses them for.
SPEED, PADDING, SCAN_TIME, SCAN_DISTANCE = "speed", "padding", "scan_time", "scan_distance"


@dataclass(frozen=True, slots=True)
class Obstacle:
    """A static obstacle: `rect` (x0, y0, x1, y1) or `circle` (x, y, r)."""

    kind: str
    rect: tuple[float, float, float, float] | None = None
    circle: tuple[float, float, float] | None = None

    def polygon(self, inflate: float = 0.0) -> np.ndarray:
        if self.rect is not None:
            return rect_polygon(self.rect, inflate)
        return circle_polygon(*self.circle, inflate)

    @property
    def box(self) -> tuple[float, float, float, float]:
        """Its bounding box (x0, y0, x1, y1) [m]."""
        if self.rect is not None:
            return self.rect
        x, y, r = self.circle
        return (x - r, y - r, x + r, y + r)

    def distance(self, point: np.ndarray) -> float:
        """Distance from `point` to the obstacle's surface (0 inside) [m]."""
        return obstacle_distance(float(point[0]), float(point[1]), np.array(self.packed))

    @property
    def packed(self) -> tuple[float, float, float, float, float]:
        """As the kernels read it: (x0, y0, x1, y1, 0) for a rectangle, (x, y, r, 0, 1) for
        a circle."""
        return (*self.rect, 0.0) if self.rect is not None else (*self.circle, 0.0, 1.0)


@dataclass(frozen=True, slots=True)
class Ground:
    kind: str
    rect: tuple[float, float, float, float]
    speed_factor: float


@dataclass(frozen=True, slots=True)
class Appearance:
    name: str
    radius_m: float
    visibility: float
    trace: float
    clutter: float


@dataclass(frozen=True, slots=True)
class Robot:
    """The robot's body and controller (see docs/simulator.md, "the robot")."""

    radius_m: float
    mass_kg: float
    max_acceleration_mps2: float
    corner_speed_mps: float
    lookahead_min_m: float
    lookahead_s: float
    response_time_s: float
    actuation_noise: float
    position_error_m: float
    position_error_s: float
    goal_tolerance_m: float


@dataclass(frozen=True, slots=True)
class Sensor:
    range_m: float
    rate_hz: float
    detection_rate_per_s: float
    blur_speed_mps: float
    localisation_noise_m: float

    def detection_rate(self, speed: float, visibility: float) -> float:
        """λ [1/s]: the hazard of detecting an object in range while moving at `speed`.

        Motion blur halves the rate every blur_speed·ln 2 m/s, so a fast robot both spends
        less time near each object and sees it less well while it does.
        """
        return detection_rate(self.detection_rate_per_s, visibility, speed, self.blur_speed_mps)


@dataclass(frozen=True, slots=True)
class Classifier:
    """The explosive-detection sensor used while standing at an object."""

    trace_rate_per_s: float
    trace_decay_m: float
    false_alarm_base: float
    false_alarm_distance_m: float
    false_alarm_time_s: float

    def p_false_negative(self, scan_time_s: float, gap_m: float, trace: float) -> float:
        """P(calling a dangerous object harmless): the trace is not picked up in time.

        The trace arrives as a Poisson stream whose rate falls off with distance, so the
        chance of seeing none in the scan time is exp(−rate · time).
        """
        return p_false_negative(
            self.trace_rate_per_s, self.trace_decay_m, scan_time_s, gap_m, trace
        )

    def p_false_positive(self, scan_time_s: float, gap_m: float, clutter: float) -> float:
        """P(calling a harmless object dangerous): background taken for a trace.

        The background in view grows with the square of the distance; a longer scan averages
        it away.
        """
        return p_false_positive(
            self.false_alarm_base, self.false_alarm_distance_m, self.false_alarm_time_s,
            scan_time_s, gap_m, clutter,
        )  # fmt: skip


@dataclass(frozen=True, slots=True)
class Timing:
    time_step_s: float
    control_period_s: float
    time_cap_s: float
    stuck_after_s: float


@dataclass(frozen=True, slots=True)
class OperatorModel:
    """A simulated operator of §5.2: interruption probabilities per reason.

    Attributes:
        time_limit_s: when the command is not done by then, interrupt with p_late (once).
        p_missed: on passing an object without detecting it.
        p_misclassified: on a wrong classification.
        p_contact: on each contact with an obstacle.
        feedback: reason → feedback category the operator's phrase is drawn from.
    """

    name: str
    model: str
    time_limit_s: float
    p_late: float
    p_missed: float
    p_misclassified: float
    p_contact: float
    feedback: dict[str, str]

    def p_interrupt(self, reason: str) -> float:
        """The probability that the operator interrupts when `reason` happens (one of
        `REASONS` but "human"): lateness, a missed object, a misclassification, a contact."""
        return {
            "late": self.p_late,
            "missed": self.p_missed,
            "false_positive": self.p_misclassified,
            "false_negative": self.p_misclassified,
            "contact": self.p_contact,
        }[reason]

    def silent(self) -> OperatorModel:
        """This operator with every interruption probability (each `p_` field) 0. Its draws
        still happen (a draw is made whether or not it interrupts), so its runs equal this
        operator's up to the interruption: the prefix property a study's live runs rest on,
        and what an estimator comparison's silent runs read."""
        quiet = {f.name: 0.0 for f in fields(self) if f.name.startswith("p_")}
        return replace(self, **quiet)


@dataclass(frozen=True, slots=True)
class World:
    size: tuple[float, float]
    start: tuple[float, float]
    goal: tuple[float, float]
    obstacles: tuple[Obstacle, ...]
    ground: tuple[Ground, ...]
    regions: tuple[tuple[str, tuple[float, float, float, float]], ...]
    object_count: int
    p_dangerous: float
    clearance_m: float
    separation_m: float
    appearances: tuple[Appearance, ...]


@dataclass(frozen=True)
class Patrol:
    """Everything `trust simulate` needs: the scenario's core part and its simulated world."""

    scenario: Scenario
    world: World
    robot: Robot
    sensor: Sensor
    classifier: Classifier
    timing: Timing
    operators: dict[str, OperatorModel]
    planner: str = "visibility-graph"
    # Caches of what is made from the fields above: never copied (`dataclasses.replace`
    # makes new ones), never compared.
    _planners: dict = field(default_factory=dict, init=False, repr=False, compare=False)
    _arrays: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def operator(self, name: str | OperatorModel) -> OperatorModel:
        """The scenario's operator `name`, or one of the user's own named `module:callable`
        (called with this Patrol, it returns an OperatorModel); an OperatorModel is itself."""
        if isinstance(name, OperatorModel):
            return name
        if not isinstance(name, str):
            raise InputError(f"an operator is a name or an OperatorModel, not {name!r}")
        if name in self.operators:
            return self.operators[name]
        if ":" in name:
            from trustcli.core.registry import import_part

            made = import_part(name, "operator")(self)
            if not isinstance(made, OperatorModel):
                raise InputError(f"'{name}' returned {type(made).__name__}, not an OperatorModel")
            self.operators[name] = made
            return made
        raise InputError(
            f"unknown operator '{name}' (the scenario's operators are"
            f" {', '.join(self.operators)}, or module:callable for one of your own)"
        )

    def inflation(self, padding: float) -> float:
        """How far the planned path keeps the robot's centre from obstacles [m]."""
        return self.robot.radius_m + padding

    def planner_for(self, padding: float):
        """The planner over obstacles inflated for `padding`, built once per padding."""
        if padding not in self._planners:
            inflate = self.inflation(padding)
            w, h = self.world.size
            self._planners[padding] = PLANNERS.get(self.planner)(
                [o.polygon(inflate) for o in self.world.obstacles],
                (inflate, inflate, w - inflate, h - inflate),
                [o.polygon(self.robot.radius_m) for o in self.world.obstacles],
            )
        return self._planners[padding]

    def shape_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The static world as the kernels read it, made once: rectangles (x0, y0, x1, y1),
        circles (x, y, r), the walls (x0, y0, x1, y1, radius) and ground (rect, factor)."""
        if "shapes" not in self._arrays:
            w, h = self.world.size
            walls = [(0, 0, w, 0), (w, 0, w, h), (w, h, 0, h), (0, h, 0, 0)]
            self._arrays["shapes"] = (
                np.array(
                    [o.rect for o in self.world.obstacles if o.rect is not None], float
                ).reshape(-1, 4),
                np.array([o.circle for o in self.world.obstacles if o.rect is None], float).reshape(
                    -1, 3
                ),
                np.array([(*wall, WALL_RADIUS_M) for wall in walls], float).reshape(-1, 5),
                np.array([(*g.rect, g.speed_factor) for g in self.world.ground], float).reshape(
                    -1, 5
                ),
            )
        return self._arrays["shapes"]

    def behavior_values(self, behavior: Behavior) -> dict[str, float]:
        """The four values the simulator reads; any other components are ignored."""
        values = behavior.as_dict()
        return {name: float(values[name]) for name in (SPEED, PADDING, SCAN_TIME, SCAN_DISTANCE)}

    def clearance(self, point: np.ndarray) -> float:
        """Distance from `point` to the nearest obstacle surface [m]."""
        return min((o.distance(point) for o in self.world.obstacles), default=math.inf)

    def obstacle_arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """The obstacles as `nearer_than_kernel` reads them, made once: per obstacle its
        shape (x0, y0, x1, y1, 0) for a rectangle or (x, y, r, 0, 1) for a circle, and its
        bounding box."""
        if "obstacles" not in self._arrays:
            shapes = [o.packed for o in self.world.obstacles]
            self._arrays["obstacles"] = (
                np.array(shapes, dtype=float).reshape(-1, 5),
                np.array([o.box for o in self.world.obstacles], dtype=float).reshape(-1, 4),
            )
        return self._arrays["obstacles"]

    def nearer_than(self, point, margin: float, *, inclusive: bool = False) -> bool:
        """Whether some obstacle surface is nearer to `point` than `margin` [m] (or as near,
        when `inclusive`): `clearance(point) < margin` (`<=`), the same answer, at the cost
        of only the obstacles whose bounding box comes within the margin."""
        shapes, boxes = self.obstacle_arrays()
        x, y = float(point[0]), float(point[1])
        return nearer_than_kernel(x, y, margin, inclusive, shapes, boxes)


@kernel
def detection_rate(rate_per_s, visibility, speed, blur_speed):
    """`Sensor.detection_rate` [1/s] of an object of `visibility` at `speed` [m/s]."""
    return rate_per_s * visibility * exp(-speed / blur_speed)


@kernel
def p_false_negative(trace_rate, trace_decay, scan_time, gap, trace):
    """`Classifier.p_false_negative` [probability]: rates in 1/s, lengths in m, time in s."""
    rate = trace_rate * trace * exp(-gap / trace_decay)
    return exp(-rate * scan_time)


@kernel
def p_false_positive(base, distance, time, scan_time, gap, clutter):
    """`Classifier.p_false_positive` [probability], at most 0.95."""
    p = base * clutter * (gap / distance) * (gap / distance) * exp(-scan_time / time)
    return min(p, 0.95)


@kernel
def obstacle_distance(x, y, shape):
    """`Obstacle.distance` of the obstacle packed as `shape` (see `Patrol.obstacle_arrays`)."""
    if shape[4] == 0.0:
        dx = _max3(shape[0] - x, 0.0, x - shape[2])
        dy = _max3(shape[1] - y, 0.0, y - shape[3])
        return hypot(dx, dy)
    d = hypot(x - shape[0], y - shape[1]) - shape[2]
    return d if d > 0.0 else 0.0


@kernel
def _max3(a, b, c):
    """Python's `max(a, b, c)`: the first of the largest."""
    best = a
    if b > best:
        best = b
    if c > best:
        best = c
    return best


@kernel
def nearer_than_kernel(x, y, margin, inclusive, shapes, boxes):
    """Whether some obstacle surface (`shapes`, `boxes` as `Patrol.obstacle_arrays` packs
    them) is nearer to (x, y) than `margin` [m], or as near when `inclusive`."""
    reach = margin + 1e-9
    for k in range(shapes.shape[0]):
        if x < boxes[k, 0] - reach or x > boxes[k, 2] + reach:
            continue
        if y < boxes[k, 1] - reach or y > boxes[k, 3] + reach:
            continue
        d = obstacle_distance(x, y, shapes[k])
        if d < margin or (inclusive and d == margin):
            return True
    return False


def _rect(value, where: str, document, loc) -> tuple[float, float, float, float]:
    x0, y0, x1, y1 = value
    if not (x0 < x1 and y0 < y1):
        raise document.error(f"{where}: a rectangle needs x_min < x_max and y_min < y_max", loc)
    return (x0, y0, x1, y1)


def load_patrol(path: str | Path, *, check: bool = True) -> Patrol:
    """The scenario in `path` with its simulated world; InputError when it cannot be simulated.
    `check=False` leaves out the checks that run the planner (`_check_world`): for a file
    known to pass them, when their kernels are not to be compiled yet
    (`precompile.compile_kernels`)."""
    document = read_document(path, "scenario")
    spec = document.validate(ScenarioFile)
    scenario = scenario_from(document, spec)
    for section in ("world", "robot", "sensor", "classifier", "simulation"):
        if getattr(spec, section) is None:
            raise document.error(f"no '{section}' section: this scenario cannot be simulated")
    if not spec.operators:
        raise document.error("no 'operators' section: this scenario cannot be simulated")
    names = set(scenario.space.names)
    missing = [c for c in (SPEED, PADDING, SCAN_TIME, SCAN_DISTANCE) if c not in names]
    if missing:
        raise document.error(
            f"the simulator needs the components {', '.join(missing)}", ("components",)
        )
    interpreted = (SPEED, PADDING, SCAN_TIME, SCAN_DISTANCE)
    for i, name in enumerate(scenario.space.names):
        if name not in interpreted:
            # Accepting it would give runs identical whatever its value: a silent no-op.
            raise document.error(
                f"the simulator does not interpret the component '{name}' (it reads"
                f" {', '.join(interpreted)}); `explain`, `adapt` and `learn-feedback` take any",
                ("components", i, "name"),
            )
    w = spec.world
    obstacles = []
    for i, o in enumerate(w.obstacles):
        loc = ("world", "obstacles", i)
        if (o.rect is None) == (o.circle is None):
            raise document.error("give exactly one of 'rect' and 'circle'", loc)
        rect = None if o.rect is None else _rect(o.rect, "obstacle", document, (*loc, "rect"))
        obstacles.append(Obstacle(o.kind, rect, None if o.circle is None else tuple(o.circle)))
    ground = tuple(
        Ground(
            g.kind,
            _rect(g.rect, "ground", document, ("world", "ground", i, "rect")),
            g.speed_factor,
        )
        for i, g in enumerate(w.ground)
    )
    regions = tuple(
        (r.name, _rect(r.rect, "region", document, ("world", "object_regions", i, "rect")))
        for i, r in enumerate(w.object_regions)
    )
    objects = w.objects
    world = World(
        size=tuple(w.size),
        start=tuple(w.start),
        goal=tuple(w.goal),
        obstacles=tuple(obstacles),
        ground=ground,
        regions=regions,
        object_count=objects.count,
        p_dangerous=objects.p_dangerous,
        clearance_m=objects.clearance_m,
        separation_m=objects.separation_m,
        appearances=tuple(Appearance(**a.model_dump()) for a in objects.appearances),
    )
    operators = {}
    for i, o in enumerate(spec.operators):
        loc = ("operators", i)
        if o.name in operators:
            raise document.error(f"operator '{o.name}' is listed twice", (*loc, "name"))
        if o.model != "interrupting":
            raise document.error(
                f"unknown operator model '{o.model}' (known: interrupting)", (*loc, "model")
            )
        unknown = sorted(set(o.feedback) - set(REASONS))
        if unknown or set(o.feedback) != set(REASONS):
            raise document.error(
                f"feedback must map each of {', '.join(REASONS)} to a category", (*loc, "feedback")
            )
        for reason, category in o.feedback.items():
            if category not in scenario.vocabulary.names:
                raise document.error(
                    f"unknown feedback category '{category}' (the categories are"
                    f" {', '.join(scenario.vocabulary.names)})",
                    (*loc, "feedback", reason),
                )
        operators[o.name] = OperatorModel(**o.model_dump())
    patrol = Patrol(
        scenario=scenario,
        world=world,
        robot=Robot(**spec.robot.model_dump()),
        sensor=Sensor(**spec.sensor.model_dump()),
        classifier=Classifier(**spec.classifier.model_dump()),
        timing=Timing(**spec.simulation.model_dump()),
        operators=operators,
    )
    if check:
        _check_world(patrol, document)
    return patrol


def _check_world(patrol: Patrol, document) -> None:
    """Refuse a world no run could finish in: blocked start or goal, unreachable goal, no room."""
    world, robot = patrol.world, patrol.robot
    width, height = world.size
    for name in ("start", "goal"):
        point = np.asarray(getattr(world, name))
        if not (
            robot.radius_m <= point[0] <= width - robot.radius_m
            and robot.radius_m <= point[1] <= height - robot.radius_m
        ):
            raise document.error(
                f"the {name} {tuple(point)} is not inside the map", ("world", name)
            )
        if patrol.clearance(point) < robot.radius_m:
            raise document.error(
                f"the {name} {tuple(point)} is inside an obstacle", ("world", name)
            )
    smallest = float(patrol.scenario.space.component(PADDING).values[0])
    if patrol.planner_for(smallest).plan(world.start, world.goal) is None:
        raise document.error(
            "the goal cannot be reached from the start, even with the smallest padding",
            ("world", "goal"),
        )
    for i, (name, rect) in enumerate(world.regions):
        x0, y0, x1, y1 = rect
        if x0 < 0 or y0 < 0 or x1 > width or y1 > height:
            raise document.error(
                f"region '{name}' reaches outside the map", ("world", "object_regions", i, "rect")
            )
    # Room for the objects: place them on a fine grid of free points, greedily apart.
    free = free_region_points(patrol, spacing=0.25)
    chosen: list[np.ndarray] = []
    for point in free:
        if all(hypot(*(point - c)) >= world.separation_m for c in chosen):
            chosen.append(point)
            if len(chosen) == world.object_count:
                return
    raise document.error(
        f"the object regions leave room for {len(chosen)} of the {world.object_count} objects"
        f" (each {world.clearance_m} m from obstacles and {world.separation_m} m apart)",
        ("world", "object_regions"),
    )


def free_region_points(patrol: Patrol, spacing: float) -> np.ndarray:
    """Grid points of the object regions that keep the objects' clearance from obstacles."""
    world = patrol.world
    largest = max(a.radius_m for a in world.appearances)
    points = []
    shapes, _ = patrol.obstacle_arrays()
    for _, (x0, y0, x1, y1) in world.regions:
        xs = np.arange(x0, x1 + 1e-9, spacing)
        ys = np.arange(y0, y1 + 1e-9, spacing)
        keep = _clear_grid(xs, ys, shapes, world.clearance_m + largest)
        points.extend(np.array([x, y]) for x, y in keep.tolist())
    return np.array(points).reshape(-1, 2)


@kernel
def _clear_grid(xs, ys, shapes, margin):
    """The grid points (x, y) at least `margin` from every obstacle (`shapes` packed as
    `Patrol.obstacle_arrays` packs them), x major."""
    out = np.empty((xs.shape[0] * ys.shape[0], 2))
    count = 0
    for x in xs:
        for y in ys:
            best = math.inf
            for k in range(shapes.shape[0]):
                best = min(best, obstacle_distance(x, y, shapes[k]))
            if best >= margin:
                out[count, 0], out[count, 1] = x, y
                count += 1
    return out[:count]
