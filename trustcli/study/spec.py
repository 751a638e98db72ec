"""The study file (`kind: study`): its schema, and loading it with everything it names.

Paths in a study file are relative to the file. Loading checks every name (bases,
selectors, questionnaire templates and item types) so that a mistake is one line before a
server starts, never a failure in front of a participant.
"""

from __future__ import annotations

import dataclasses
import hashlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from trustcli.core.behavior import Behavior
from trustcli.core.cases import CaseBase
from trustcli.core.estimators import TrustEstimator, make_estimator
from trustcli.core.explanation import SELECTORS
from trustcli.core.feedback import FeedbackBase
from trustcli.core.registry import check_file_code
from trustcli.core.trust import InverseTrust
from trustcli.errors import InputError
from trustcli.files.load import behavior_from, load_case_base, load_feedback_base
from trustcli.files.read import read_document
from trustcli.files.schemas import estimator_parts
from trustcli.files.study_schema import Items, ItemSpec, StudyFile, TemplateRef
from trustcli.sim.world import OperatorModel, Patrol, load_patrol
from trustcli.study.templates import TEMPLATES


@dataclass(frozen=True)
class Condition:
    name: str
    explanations: bool
    case_base: CaseBase
    feedback_base: FeedbackBase
    selector: str
    adapt_with: str = "trust"


@dataclass(frozen=True)
class Item:
    id: str
    type: str
    text: str
    min: int = 1
    max: int = 7
    labels: tuple[str, ...] = ()
    options: tuple[str, ...] = ()
    max_length: int = 1000
    required: bool = True

    def as_dict(self) -> dict[str, Any]:
        data = dataclasses.asdict(self)
        data["labels"], data["options"] = list(self.labels), list(self.options)
        return data


@dataclass(frozen=True)
class Study:
    """A loaded study: the file's settings with its scenario and bases in memory."""

    path: Path
    spec: StudyFile
    patrol: Patrol
    conditions: tuple[Condition, ...]
    trust: InverseTrust | TrustEstimator
    practice_behavior: Behavior | None
    questionnaires: dict[str, tuple[Item, ...]]
    #: sha256 of the study file and of every file it names, by path as written.
    hashes: dict[str, str]

    @property
    def name(self) -> str:
        return self.spec.name

    def condition(self, name: str) -> Condition:
        for c in self.conditions:
            if c.name == name:
                return c
        raise InputError(f"unknown condition '{name}'", source=str(self.path))

    def behavior(self, values: dict) -> Behavior:
        """A behavior of the study's scenario from its values (as a session's state keeps it)."""
        return self.patrol.scenario.space.behavior(values)

    def human(self) -> OperatorModel:
        """The silent operator a human's runs are precomputed with: it never interrupts and
        has no time limit of its own (the time cap still ends a run)."""
        return OperatorModel(
            "human", "human", self.patrol.timing.time_cap_s, 0, 0, 0, 0, {}
        ).silent()


def _sha256(path: Path) -> str:
    from trustcli.files.opener import read_bytes  # as every input is read: never waits

    return hashlib.sha256(read_bytes(path)).hexdigest()


def _items(document, specs: Items, where: str) -> tuple[Item, ...]:
    items: list[Item] = []
    for k, spec in enumerate(specs):
        if isinstance(spec, TemplateRef):
            if spec.template not in TEMPLATES:
                raise document.error(
                    f"unknown questionnaire template '{spec.template}' (known: "
                    f"{', '.join(TEMPLATES)})",
                    ("questionnaires", where, k, "template"),
                )
            found = [ItemSpec(**data) for data in TEMPLATES[spec.template]]
        else:
            found = [spec]
        for item in found:
            items.append(
                Item(
                    item.id,
                    item.type,
                    item.text,
                    item.min,
                    item.max,
                    tuple(item.labels),
                    tuple(item.options),
                    item.max_length,
                    item.required,
                )
            )
    ids = [i.id for i in items]
    repeated = sorted({i for i in ids if ids.count(i) > 1})
    if repeated:
        raise document.error(f"item id '{repeated[0]}' appears twice", ("questionnaires", where))
    return tuple(items)


def load_study(path: str | Path) -> Study:
    """The study in `path` with everything it names loaded and checked."""
    path = Path(path)
    document = read_document(path, "study")
    spec = document.validate(StudyFile)
    here = path.parent
    hashes = {str(path): _sha256(path)}

    def named(ref: str, loc: tuple) -> Path:
        target = here / ref
        if not target.is_file():
            raise document.error(f"no such file '{ref}' (relative to the study file)", loc)
        hashes[ref] = _sha256(target)
        return target

    patrol = load_patrol(named(spec.scenario, ("scenario",)))
    scenario = patrol.scenario
    names = [c.name for c in spec.conditions]
    if len(set(names)) < len(names):
        raise document.error("two conditions share a name", ("conditions",))
    conditions = []
    for k, c in enumerate(spec.conditions):
        loc = ("conditions", k)
        try:
            check_file_code(c.selector)
        except InputError as error:
            raise document.error(error.problem, (*loc, "selector")) from None
        if c.selector not in SELECTORS:
            raise document.error(
                f"unknown selector '{c.selector}' (known: {', '.join(SELECTORS)})",
                (*loc, "selector"),
            )
        conditions.append(
            Condition(
                c.name,
                c.explanations,
                load_case_base(named(c.case_base, (*loc, "case_base")), scenario),
                load_feedback_base(named(c.feedback_base, (*loc, "feedback_base")), scenario),
                c.selector,
                c.adapt_with,
            )
        )
    try:
        trust = InverseTrust(spec.trustworthy, spec.untrustworthy)
    except InputError as error:  # its `loc` is the threshold at fault: the field's name
        raise document.error(error.problem, error.loc) from None
    name, parameters = estimator_parts(spec.estimator)
    try:
        check_file_code(name)
        trust = make_estimator(name, parameters, trust)
    except InputError as error:
        raise document.error(error.problem, ("estimator", *error.loc)) from None
    practice = None
    if spec.practice.behavior is not None:
        practice = behavior_from(
            spec.practice.behavior, scenario.space, document, "practice", "behavior"
        )
    questionnaires = {
        where: _items(document, getattr(spec.questionnaires, where), where)
        for where in ("per_run", "per_adaptation", "final")
    }
    return Study(path, spec, patrol, tuple(conditions), trust, practice, questionnaires, hashes)
