"""The schema of every file kind (pydantic v2), used at the file boundary only.

`trust schema KIND` prints the JSON Schema of each model in `KINDS`. Inside the program the
data lives in the core's frozen dataclasses; `trustcli.files.load` converts between the two.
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
)

SCHEMA_VERSION = 1

Name = Annotated[str, StringConstraints(pattern=r"^[A-Za-z_][A-Za-z0-9_\-]*$")]
Phrase = Annotated[str, StringConstraints(strip_whitespace=True, min_length=1)]
#: A component value: a number, or a name for components such as a planning algorithm.
Value = StrictInt | StrictFloat | StrictStr
#: R written as one of <, >, = per component, in the order of the file's `components`.
RelationshipText = Annotated[str, StringConstraints(pattern=r"^[<>=]+$")]
Count = Annotated[StrictInt, Field(ge=1)]
#: A behavior in a file: {component: value, …} or the inline form "speed=1.0,padding=0.5,…".
BehaviorRef = dict[str, Value] | str


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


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


class ScenarioFile(_File):
    """kind: scenario: the behavior space and the feedback vocabulary."""

    kind: Literal["scenario"]
    name: Name
    description: str = ""
    components: list[ComponentSpec] = Field(min_length=1)
    feedback: list[CategorySpec] = Field(min_length=1)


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


#: Every file kind and its schema.
KINDS: dict[str, type[_File]] = {
    "scenario": ScenarioFile,
    "behavior": BehaviorFile,
    "feedback-base": FeedbackBaseFile,
    "behavior-pairs": BehaviorPairsFile,
    "explanation": ExplanationRecord,
}
