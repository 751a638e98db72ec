"""The schema of every file kind (pydantic v2), used at the file boundary only; the study
file's, which builds on the types here, is in `trustcli.files.study_schema`.

`trust schema KIND` prints the JSON Schema of each model in `trustcli.files.kinds.KINDS`.
Inside the program the data lives in the core's frozen dataclasses; `trustcli.files.load`
converts between the two.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    StrictFloat,
    StrictInt,
    StrictStr,
    StringConstraints,
    model_serializer,
)

SCHEMA_VERSION = 1
#: Upper bounds of an experiment's size: far above the paper's 1000 × 25, low enough that a
#: typo is an error and not weeks of computing.
MAX_TRIALS = 1_000_000
MAX_REPETITIONS = 10_000

Name = Annotated[str, StringConstraints(pattern=r"^[A-Za-z_][A-Za-z0-9_\-]*$")]
#: A pluggable part: a registered name, or `module:callable` for one of the user's own.
Part = Annotated[str, StringConstraints(pattern=r"^[A-Za-z_][A-Za-z0-9_\-.]*(:[A-Za-z_][\w.]*)?$")]
Phrase = Annotated[str, StringConstraints(strip_whitespace=True, min_length=1)]
#: A component value: a number, or a name for components such as a planning algorithm.
Value = StrictInt | StrictFloat | StrictStr
#: R written as one of <, >, = per component, in the order of the file's `components`.
RelationshipText = Annotated[str, StringConstraints(pattern=r"^[<>=]+$")]
Count = Annotated[StrictInt, Field(ge=1)]
#: A behavior in a file: {component: value, …} or the inline form "speed=1.0,padding=0.5,…".
BehaviorRef = dict[str, Value] | str


class _Model(BaseModel):
    # NaN and ±inf are refused in every number of every file (`time_s: .inf` would
    # otherwise pass `ge=0` and poison every similarity it enters). defer_build: a model's
    # validator is built when it first validates, so a command builds those of the kinds it
    # reads, not all of them at import (46 ms of the 350 ms `import trustcli.cli` took).
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, defer_build=True)


class _File(_Model):
    schema_version: Literal[1] = Field(description="The file format's version: 1.")


class ComponentSpec(_Model):
    """A modifiable component and its ordered set of values M_i."""

    name: Name
    values: list[Value] = Field(min_length=1, description="M_i in ascending order.")
    unit: str = ""
    description: str = ""


class CategorySpec(_Model):
    """A feedback type: its canonical phrase and the synonyms operators use."""

    name: Name
    phrase: Phrase = Field(description="Completes 'I think you were going to tell me to <phrase>'.")
    synonyms: list[Phrase] = []


Positive = Annotated[float, Field(gt=0)]
NonNegative = Annotated[float, Field(ge=0)]
Probability = Annotated[float, Field(ge=0, le=1)]
Point = tuple[float, float]
#: An axis-aligned rectangle [x_min, y_min, x_max, y_max] in metres.
Rect = tuple[float, float, float, float]


class ObstacleSpec(_Model):
    """A static obstacle: a rectangle or a circle [x, y, radius] (metres)."""

    kind: Literal["building", "vehicle", "cone", "box", "wall"]
    rect: Rect | None = None
    circle: tuple[float, float, Positive] | None = None


class GroundSpec(_Model):
    """A ground region; the robot's speed cap is scaled by `speed_factor` on it."""

    kind: Name
    rect: Rect
    speed_factor: Annotated[float, Field(gt=0, le=1)] = 1.0


class RegionSpec(_Model):
    """A region in which suspicious objects are placed uniformly at random."""

    name: Name
    rect: Rect


class AppearanceSpec(_Model):
    """One look a suspicious object may have, and how it affects sensing."""

    name: Name
    radius_m: Positive
    visibility: Positive = Field(1.0, description="Scales the detection rate.")
    trace: Positive = Field(1.0, description="Scales the explosive-trace signal.")
    clutter: NonNegative = Field(1.0, description="Scales the false-alarm probability.")


class ObjectsSpec(_Model):
    count: Annotated[int, Field(ge=1)]
    p_dangerous: Probability
    clearance_m: NonNegative = Field(description="Least distance from any obstacle.")
    separation_m: NonNegative = Field(description="Least distance between two objects.")
    appearances: list[AppearanceSpec] = Field(min_length=1)


class WorldSpec(_Model):
    """The patrol map (metres; x to the east, y to the north)."""

    size: tuple[Positive, Positive]
    start: Point
    goal: Point
    obstacles: list[ObstacleSpec] = []
    ground: list[GroundSpec] = []
    object_regions: list[RegionSpec] = Field(min_length=1)
    objects: ObjectsSpec


class RobotSpec(_Model):
    radius_m: Positive
    mass_kg: Positive
    max_acceleration_mps2: Positive
    corner_speed_mps: Positive
    lookahead_min_m: Positive
    lookahead_s: NonNegative
    response_time_s: Positive
    actuation_noise: NonNegative
    position_error_m: NonNegative = Field(description="Map localisation error standing [m].")
    position_error_s: NonNegative = Field(description="... growing by this × speed [s].")
    goal_tolerance_m: Positive


class SensorSpec(_Model):
    range_m: Positive
    rate_hz: Positive
    detection_rate_per_s: Positive
    blur_speed_mps: Positive
    localisation_noise_m: NonNegative


class ClassifierSpec(_Model):
    trace_rate_per_s: Positive
    trace_decay_m: Positive
    false_alarm_base: Probability
    false_alarm_distance_m: Positive
    false_alarm_time_s: Positive


class SimulationSpec(_Model):
    time_step_s: Positive
    control_period_s: Positive
    time_cap_s: Positive
    stuck_after_s: Positive


class OperatorSpec(_Model):
    """A simulated operator: when it interrupts, and the feedback type of each reason."""

    name: Name
    model: Name = "interrupting"
    time_limit_s: Positive
    p_late: Probability
    p_missed: Probability
    p_misclassified: Probability
    p_contact: Probability
    feedback: dict[str, Name] = Field(
        default_factory=lambda: {
            "late": "speed",
            "contact": "safety",
            "false_positive": "false-positive",
            "false_negative": "false-negative",
            "missed": "missed-object",
        },
        description="Interruption reason → feedback category.",
    )


class ScenarioFile(_File):
    """kind: scenario: the behavior space, the feedback vocabulary and the simulated world."""

    kind: Literal["scenario"]
    name: Name
    description: str = ""
    components: list[ComponentSpec] = Field(min_length=1)
    feedback: list[CategorySpec] = Field(min_length=1)
    world: WorldSpec | None = None
    robot: RobotSpec | None = None
    sensor: SensorSpec | None = None
    classifier: ClassifierSpec | None = None
    simulation: SimulationSpec | None = None
    operators: list[OperatorSpec] = []


class BehaviorFile(_File):
    """kind: behavior: one value per modifiable component."""

    kind: Literal["behavior"]
    scenario: Name | None = None
    values: dict[str, Value]


class FeedbackRelationshipSpec(_Model):
    """FR = ⟨f, R, cnt⟩ with f's feedback type."""

    feedback: Phrase | None = Field(
        None, description="f, the operator's phrase; the category's canonical phrase if absent."
    )
    category: Name
    relationship: RelationshipText
    count: Count


class FeedbackBaseFile(_File):
    """kind: feedback-base: feedback relationships over a list of components."""

    kind: Literal["feedback-base"]
    scenario: Name | None = None
    components: list[Name] = Field(
        min_length=1, description="The order in which each relationship lists its symbols."
    )
    relationships: list[FeedbackRelationshipSpec]


class BehaviorPair(_Model):
    """Two behaviors: the one adapted from and the one adapted to."""

    model_config = ConfigDict(populate_by_name=True)

    from_: BehaviorRef = Field(alias="from")
    to: BehaviorRef


class BehaviorPairsFile(_File):
    """kind: behavior-pairs: adaptations to explain with `trust explain --pairs`."""

    kind: Literal["behavior-pairs"]
    scenario: Name | None = None
    pairs: list[BehaviorPair] = Field(min_length=1)


class CandidateRecord(_Model):
    feedback: str
    category: str
    count: int


class GroupRecord(_Model):
    category: str
    size: int
    total: int
    mean: float


class ExpectedFeedback(_Model):
    category: str
    feedback: str


class ExplanationRecord(_File):
    """kind: explanation: one run of Algorithm 1, as `trust explain --json` prints it."""

    model_config = ConfigDict(populate_by_name=True)

    kind: Literal["explanation"]
    scenario: str
    from_: dict[str, Value] = Field(alias="from")
    to: dict[str, Value]
    relationship: RelationshipText
    changes: dict[str, Literal["<", ">", "="]]
    selector: str
    candidates: list[CandidateRecord]
    groups: list[GroupRecord]
    expected_feedback: ExpectedFeedback | None
    chosen: CandidateRecord | None
    tied: int | None
    sentence: str | None


class RunFeedback(_Model):
    category: str
    phrase: str


class RunInterruption(_Model):
    #: "human": a participant of `trust study` interrupted.
    reason: Literal["late", "contact", "false_positive", "false_negative", "missed", "human"]
    at_s: float
    feedback: RunFeedback


class RunObject(_Model):
    position: tuple[float, float]
    appearance: str
    dangerous: bool
    said: Literal["dangerous", "harmless"] | None


class RunRecord(_File):
    """kind: run: one command of `trust simulate`, one JSON line each."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    kind: Literal["run"]
    run: int
    seed: int
    behavior: dict[str, Value]
    operator: str
    by: Literal["human", "bot"] | None = Field(
        None, description="Who watched, in `trust study` runs: a person, or a simulated one."
    )
    outcome: Literal["completed", "interrupted", "failed"]
    duration_s: float
    contacts: int
    missed: int
    false_positives: int
    false_negatives: int
    classified: int
    interruption: RunInterruption | None = None
    failure: str | None = None
    objects: list[RunObject]
    events: list[dict[str, object]] = Field(
        description="Timed events: t_s, type, at (the robot's position) and their details."
    )
    trust: float | None = Field(
        None,
        description="With `simulate --trust`: Trust_B after this run (another estimator's"
        " estimate with --estimator).",
    )
    verdict: Literal["trustworthy", "untrustworthy", "undecided"] | None = Field(
        None,
        description="With `simulate --trust`: Trust_B against τ_T and τ_U (another"
        " estimator's verdict with --estimator).",
    )


class EvaluatedPairSpec(_Model):
    """E = ⟨B, t⟩: a behavior found untrustworthy, and the time it took."""

    behavior: BehaviorRef
    time_s: Annotated[float, Field(ge=0)]
    commands: Annotated[int, Field(ge=0)] = 0


class CaseSpec(_Model):
    """C = ⟨E_past, B_final⟩."""

    past: list[EvaluatedPairSpec] = Field(min_length=1)
    final: BehaviorRef
    operator: Name | None = None


class CaseBaseFile(_File):
    """kind: adaptation-case-base: cases ⟨E_past, B_final⟩ for case-based adaptation."""

    kind: Literal["adaptation-case-base"]
    scenario: Name | None = None
    components: list[Name] = Field(min_length=1)
    cases: list[CaseSpec]


class EvaluatedPairsFile(_File):
    """kind: evaluated-pairs: an agent's E_past; the last pair's behavior is its current one."""

    kind: Literal["evaluated-pairs"]
    scenario: Name | None = None
    pairs: list[EvaluatedPairSpec] = Field(min_length=1)


class SessionEvent(_File):
    """kind: session-event: one step of a trust-guided session (a line of a session log)."""

    model_config = ConfigDict(extra="allow", frozen=True)

    kind: Literal["session-event"]
    session: Annotated[int, Field(ge=0)]
    event: Literal[
        "session-start", "run", "adapted", "explicit-adaptation", "trustworthy", "session-end"
    ]


class ReferenceFigures(_Model):
    """Figures reported elsewhere for one feedback base (e.g. the paper's), in %."""

    most_common: Annotated[float, Field(ge=0, le=100)]
    matched_one: Annotated[float, Field(ge=0, le=100)]
    source: str = ""


class ContextSpec(_Model):
    """The context-aware explanation: feedback cases retrieved by (B_curr, B_adapt)."""

    cases: str = Field(
        description="Session log (kind: session-event) whose given feedback are the cases,"
        " relative to this file."
    )
    k: int = Field(10, description="How many nearest cases vote (ties at the k-th all kept).")


class ComparatorSpec(_Model):
    """The campaign `majority` and `ceiling` are fitted on: the protocol's trials, with a
    seed of their own (never the evaluation's)."""

    seed: Annotated[int, Field(ge=0)]
    trials: Annotated[int, Field(ge=1)] = 2000


#: The paper's inverse trust: the estimator of a file that names none.
DEFAULT_ESTIMATOR = "inverse-trust"


class EstimatorSpec(_Model):
    """A trust estimator (trustcli.core.estimators, docs/estimators.md) with its parameters."""

    name: Part = Field(description="inverse-trust, beta-reputation, bayes-interruption, or"
                       " module:callable.")  # fmt: skip
    parameters: dict[Name, StrictInt | StrictFloat] = Field(
        default_factory=dict,
        description="By name, e.g. {forgetting: 0.9} (docs/estimators.md lists each"
        " estimator's); inverse-trust takes its own from trustworthy, untrustworthy, weights.",
    )


#: A trust estimator in a file: its name (default parameters), or {name, parameters}.
EstimatorRef = Part | EstimatorSpec


def estimator_parts(ref: EstimatorRef) -> tuple[str, dict[str, float]]:
    """(name, parameters) of an estimator as a file gives it."""
    if isinstance(ref, str):
        return ref, {}
    return ref.name, dict(ref.parameters)


class ExperimentFile(_File):
    """kind: experiment: the paper's evaluation protocol (§5.2), or a variation of it."""

    kind: Literal["experiment"]
    name: Name
    description: str = ""
    scenario: str = Field(description="Scenario file, relative to this file.")
    operators: list[Part] = Field(
        min_length=1,
        description="Trial k is watched by operators[k mod their number]: the scenario's,"
        " or module:callable.",
    )
    trustworthy: float = Field(5.0, description="τ_T.")
    untrustworthy: float = Field(-5.0, description="τ_U.")
    weights: Part = "uniform"
    reason_weights: dict[str, float] = Field(
        default_factory=dict, description="With weights per-reason: w by how a command ended."
    )
    case_base: str = Field(description="Adaptation case base, relative to this file.")
    feedback_bases: dict[Name, str] = Field(
        min_length=1, description="Feedback bases by name, relative to this file."
    )
    selectors: list[Part] = Field(min_length=1, description="By name, or module:callable.")
    fallbacks: dict[Name, Name] = Field(
        default_factory=dict,
        description="Feedback base name → fallback ('nearest'): its variants again, with the"
        " fallback when no FR has R.",
    )
    context: ContextSpec | None = None
    comparators: ComparatorSpec | None = None
    baseline: bool = True
    trials: Annotated[int, Field(ge=1, le=MAX_TRIALS)] = Field(
        description="Trials started per repetition, trustworthy ones included."
    )
    repetitions: Annotated[int, Field(ge=1, le=MAX_REPETITIONS)]
    seed: Annotated[int, Field(ge=0, lt=2**63)] = 0
    reference: dict[Name, ReferenceFigures] = Field(
        default_factory=dict,
        description="Figures to show beside this experiment's, by feedback base (the paper's"
        " for scenarios/paper.yaml); none by default.",
    )
    max_runs: Annotated[int, Field(ge=1, le=100_000)] = Field(
        200, description="A trial undecided after this many runs is set aside."
    )
    estimator: EstimatorRef = Field(
        DEFAULT_ESTIMATOR,
        description="The trust estimator (docs/estimators.md); the paper's inverse trust,"
        " with trustworthy, untrustworthy and weights, by default.",
    )

    @model_serializer(mode="wrap")
    def _dump(self, handler):
        # The default estimator is left out of a dump, so every experiment written before
        # estimators were selectable keeps its digest and its results.json byte for byte.
        data = handler(self)
        if data.get("estimator") == DEFAULT_ESTIMATOR:
            del data["estimator"]
        return data
