"""Files ↔ core objects: load a file into a validated core object, dump one symmetrically.

Each `load_*` reads one file kind, checks it against its schema and then against the
scenario (component names, value sets, feedback categories), and returns plain core objects.
Each `*_data` turns a core object back into the mapping that `load_*` reads.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pydantic

from trustcli.core.behavior import Behavior, BehaviorSpace, ModifiableComponent, relationship_dict
from trustcli.core.cases import Case, CaseBase, EvaluatedPair
from trustcli.core.explanation import Explanation
from trustcli.core.feedback import (
    FeedbackBase,
    FeedbackCategory,
    FeedbackRelationship,
    FeedbackVocabulary,
)
from trustcli.core.scenario import Scenario
from trustcli.errors import InputError, format_loc
from trustcli.files.read import (
    Document,
    describe_error,
    gc_paused,
    parse_json,
    read_document,
    read_text,
)
from trustcli.files.schemas import (
    SCHEMA_VERSION,
    BehaviorFile,
    BehaviorPairsFile,
    CaseBaseFile,
    EvaluatedPairsFile,
    FeedbackBaseFile,
    RunFeedback,
    ScenarioFile,
    SessionEvent,
)
from trustcli.files.shipped_files import shipped
from trustcli.files.write import Flow, Quoted, write_document


def load_scenario(path: str | Path) -> Scenario:
    """The scenario in `path` (kind: scenario)."""
    document = read_document(path, "scenario")
    return scenario_from(document, document.validate(ScenarioFile))


def scenario_from(document: Document, spec: ScenarioFile) -> Scenario:
    """The core part of a validated scenario document: behavior space and vocabulary."""
    components = []
    for i, c in enumerate(spec.components):
        try:
            components.append(ModifiableComponent(c.name, tuple(c.values), c.unit, c.description))
        except InputError as error:
            raise document.locate(error, "components", i) from None
    try:
        space = BehaviorSpace(tuple(components))
    except InputError as error:
        raise document.locate(error, "components") from None
    try:
        vocabulary = FeedbackVocabulary(
            tuple(FeedbackCategory(f.name, f.phrase, tuple(f.synonyms)) for f in spec.feedback)
        )
    except InputError as error:
        raise document.locate(error, "feedback") from None
    return Scenario(spec.name, space, vocabulary, spec.description)


def behavior_from(
    values: Mapping[str, Any] | str, space: BehaviorSpace, document: Document, *loc: str | int
) -> Behavior:
    """A behavior written in a file, as a mapping or inline, located at `loc` on error."""
    try:
        if isinstance(values, str):
            return space.parse_inline(values)
        return space.behavior(values)
    except InputError as error:
        raise document.locate(error, *loc) from None


def load_behavior(ref: str, scenario: Scenario, option: str = "behavior") -> Behavior:
    """A behavior given on the command line: inline ("speed=1.0,…") or a kind: behavior file.

    Args:
        ref: the option's text; it is inline when it holds '=', a file path otherwise.
        scenario: the space the behavior must belong to.
        option: the option's name, to say where an inline behavior went wrong.
    """
    if "=" in ref:
        try:
            return scenario.space.parse_inline(ref)
        except InputError as error:
            raise error.within(source=option) from None
    ref = str(shipped(ref))  # a shipped file from any folder, as every other input
    if not Path(ref).exists():
        inline = ",".join(f"{n}=…" for n in scenario.space.names)
        raise InputError(
            f"no such file (nor an inline behavior: {inline})", source=f"{option} {ref}"
        )
    document = read_document(ref, "behavior")
    spec = document.validate(BehaviorFile)
    return behavior_from(spec.values, scenario.space, document, "values")


def behavior_data(behavior: Behavior, scenario: Scenario) -> dict[str, Any]:
    """The kind: behavior document of `behavior`."""
    return {
        "kind": "behavior",
        "schema_version": SCHEMA_VERSION,
        "scenario": scenario.name,
        "values": behavior.as_dict(),
    }


def load_feedback_base(path: str | Path, scenario: Scenario) -> FeedbackBase:
    """The feedback base in `path`, checked against the scenario's components and categories."""
    with gc_paused():
        return _load_feedback_base(path, scenario)


def _load_feedback_base(path: str | Path, scenario: Scenario) -> FeedbackBase:
    document = read_document(path, "feedback-base")
    spec = document.validate(FeedbackBaseFile)
    names = scenario.space.names
    if tuple(spec.components) != names:
        raise document.error(
            f"written over components {', '.join(spec.components)}, but scenario"
            f" '{scenario.name}' has {', '.join(names)}",
            ("components",),
        )
    vocabulary = scenario.vocabulary
    canonical = {c.name: c.phrase for c in vocabulary.categories}
    try:
        return FeedbackBase(
            names,
            vocabulary,
            [
                FeedbackRelationship(
                    fr.feedback or canonical.get(fr.category, ""),
                    fr.category,
                    fr.relationship,
                    fr.count,
                )
                for fr in spec.relationships
            ],
        )
    except InputError as error:
        raise document.locate(error, "relationships") from None


def feedback_base_data(base: FeedbackBase, scenario: Scenario) -> dict[str, Any]:
    """The kind: feedback-base document of `base`."""
    return {
        "kind": "feedback-base",
        "schema_version": SCHEMA_VERSION,
        "scenario": scenario.name,
        "components": list(base.components),
        "relationships": [
            Flow(
                feedback=fr.feedback,
                category=fr.category,
                relationship=Quoted(fr.relationship),
                count=fr.count,
            )
            for fr in base
        ],
    }


def write_feedback_base(
    path: str | Path, base: FeedbackBase, scenario: Scenario, header: str | None = None
) -> None:
    """Write `base` to `path` as a kind: feedback-base file (YAML or JSON by its suffix,
    atomically), with `header` as its leading comment."""
    write_document(path, feedback_base_data(base, scenario), header)


def load_pairs(path: str | Path, scenario: Scenario) -> list[tuple[Behavior, Behavior]]:
    """The (B_curr, B_adapt) pairs of a kind: behavior-pairs file; InputError at a pair whose
    two behaviors are the same (nothing was adapted, so there is nothing to explain)."""
    document = read_document(path, "behavior-pairs")
    spec = document.validate(BehaviorPairsFile)
    space = scenario.space
    pairs = []
    for i, pair in enumerate(spec.pairs):
        b_from = behavior_from(pair.from_, space, document, "pairs", i, "from")
        b_to = behavior_from(pair.to, space, document, "pairs", i, "to")
        if b_from == b_to:
            raise document.error(
                f"the two behaviors are the same ({b_from}): nothing was adapted", ("pairs", i)
            )
        pairs.append((b_from, b_to))
    return pairs


def explanation_data(explanation: Explanation, scenario: Scenario) -> dict[str, Any]:
    """The kind: explanation record of one run of Algorithm 1 (see `ExplanationRecord`)."""
    selection = explanation.selection
    chosen = None if selection is None else selection.chosen
    return {
        "kind": "explanation",
        "schema_version": SCHEMA_VERSION,
        "scenario": scenario.name,
        "from": explanation.b_curr.as_dict(),
        "to": explanation.b_adapt.as_dict(),
        "relationship": explanation.relationship,
        "changes": relationship_dict(explanation.relationship, scenario.space.names),
        "selector": explanation.selector,
        "candidates": [_candidate(fr) for fr in explanation.candidates],
        "groups": []
        if selection is None
        else [
            {"category": g.category, "size": g.size, "total": g.total, "mean": g.mean}
            for g in selection.groups
        ],
        "expected_feedback": None
        if selection is None
        else {"category": selection.category, "feedback": selection.feedback},
        "chosen": None if chosen is None else _candidate(chosen),
        "tied": None if selection is None else selection.tied,
        "sentence": explanation.sentence,
    }


def _candidate(fr: FeedbackRelationship) -> dict[str, Any]:
    return {"feedback": fr.feedback, "category": fr.category, "count": fr.count}


def _pairs_from(specs, space: BehaviorSpace, document: Document, *loc) -> tuple[EvaluatedPair, ...]:
    return tuple(
        EvaluatedPair(
            behavior_from(e.behavior, space, document, *loc, i, "behavior"), e.time_s, e.commands
        )
        for i, e in enumerate(specs)
    )


def _check_components(document: Document, names: list[str], scenario: Scenario) -> None:
    if tuple(names) != scenario.space.names:
        raise document.error(
            f"written over components {', '.join(names)}, but scenario"
            f" '{scenario.name}' has {', '.join(scenario.space.names)}",
            ("components",),
        )


def load_case_base(path: str | Path, scenario: Scenario) -> CaseBase:
    """The adaptation case base in `path`, checked against the scenario's behavior space."""
    with gc_paused():
        document = read_document(path, "adaptation-case-base")
        spec = document.validate(CaseBaseFile)
        _check_components(document, spec.components, scenario)
        space = scenario.space
        return CaseBase(
            space,
            [
                Case(
                    _pairs_from(c.past, space, document, "cases", k, "past"),
                    behavior_from(c.final, space, document, "cases", k, "final"),
                    c.operator,
                )
                for k, c in enumerate(spec.cases)
            ],
        )


def pair_data(pair: EvaluatedPair) -> dict[str, Any]:
    """E = ⟨B, t⟩ as logged and as a case base stores it: the behavior, its time [s] to 1 ms,
    its commands."""
    return {
        "behavior": pair.behavior.as_dict(),
        "time_s": round(pair.time_s, 3),
        "commands": pair.commands,
    }


def _pair_flow(pair: EvaluatedPair) -> dict[str, Any]:
    data = pair_data(pair)
    return Flow(data, behavior=Flow(data["behavior"]))


def case_base_data(base: CaseBase, scenario: Scenario) -> dict[str, Any]:
    """The kind: adaptation-case-base document of `base`."""
    cases = []
    for case in base:
        entry: dict[str, Any] = {
            "past": [_pair_flow(e) for e in case.past],
            "final": Flow(case.final.as_dict()),
        }
        if case.operator is not None:
            entry["operator"] = case.operator
        cases.append(entry)
    return {
        "kind": "adaptation-case-base",
        "schema_version": SCHEMA_VERSION,
        "scenario": scenario.name,
        "components": list(scenario.space.names),
        "cases": cases,
    }


def load_evaluated_pairs(path: str | Path, scenario: Scenario) -> tuple[EvaluatedPair, ...]:
    """E_past from a kind: evaluated-pairs file, oldest first."""
    document = read_document(path, "evaluated-pairs")
    spec = document.validate(EvaluatedPairsFile)
    return _pairs_from(spec.pairs, scenario.space, document, "pairs")


def _feedback_of(record: Any) -> dict[str, str]:
    """The feedback of a run event's record, checked: category and phrase are text."""
    try:
        feedback = RunFeedback.model_validate(record["interruption"]["feedback"])
    except pydantic.ValidationError as error:
        first = error.errors(include_url=False)[0]
        where = format_loc(("record", "interruption", "feedback", *first["loc"]))
        raise InputError(f"{where}: {describe_error(first)}") from None
    return {"category": feedback.category, "phrase": feedback.phrase}


def _behavior_at(space: BehaviorSpace, event: dict, *loc: str) -> Behavior:
    """The behavior at `loc` in a session event, located there on error."""
    values = event
    for key in loc:
        values = values[key]
    try:
        return space.behavior(values)
    except InputError as error:
        raise error.under(*loc) from None


def read_session_logs(paths, scenario: Scenario, tally: dict[str, int] | None = None):
    """(f, category, B at the feedback, B_final) for every feedback given to the agent in
    the sessions of these logs (JSON lines, kind: session-event), for `learn_feedback`.

    Feedback the operator gave but that was not given to the agent (`feedback_given` false)
    is not learned from; sessions that gave up (no B_final) teach nothing. `tally`, when
    given, counts what was read, to say why little was learned: "sessions" ended,
    "trustworthy" sessions (with a B_final), "given" pieces of feedback given to the agent,
    "unused" those given in sessions that never found a B_final, "unended" sessions
    with no session-end event.
    """
    tally = {} if tally is None else tally
    for key in ("sessions", "trustworthy", "given", "unused", "unended"):
        tally.setdefault(key, 0)
    observations = []
    space = scenario.space
    for path in paths:
        text = read_text(Path(path))
        pending: dict[int, list] = {}
        seen_event = False
        for number, line in enumerate(text.splitlines(), start=1):
            if not line.strip():
                continue
            place = f"line {number}"
            try:
                event = parse_json(line, str(path), place)
            except InputError as error:
                hint = (
                    "not a session log (JSON Lines of kind: session-event)"
                    if not seen_event
                    else f"{error.problem} (a truncated line?)"
                )
                raise InputError(hint, source=str(path), place=place) from None
            if not isinstance(event, dict) or event.get("kind") != "session-event":
                found = event.get("kind") if isinstance(event, dict) else None
                what = f"a '{found}' record" if found else "not a record"
                raise InputError(
                    f"not a session log ({what}; expected kind: session-event)",
                    source=str(path),
                    place=place,
                )
            try:
                SessionEvent.model_validate(event)
            except pydantic.ValidationError as error:
                first = error.errors(include_url=False)[0]
                raise InputError(
                    describe_error(first),
                    source=str(path),
                    place=f"{place}, {format_loc(first['loc'])}",
                ) from None
            seen_event = True
            try:
                session = int(event["session"])
                kind = event["event"]
                if kind == "run" and event.get("feedback_given"):
                    feedback = _feedback_of(event["record"])
                    where = ("record", "interruption", "feedback")
                    try:
                        scenario.vocabulary.category(feedback["category"])
                    except InputError as error:
                        raise error.under(*where, "category") from None
                    try:
                        scenario.vocabulary.check_phrase(feedback["category"], feedback["phrase"])
                    except InputError as error:
                        raise error.under(*where, "phrase") from None
                    at = _behavior_at(space, event, "record", "behavior")
                    pending.setdefault(session, []).append(
                        (feedback["phrase"], feedback["category"], at)
                    )
                    tally["given"] += 1
                elif kind == "session-end":
                    given = pending.pop(session, [])
                    tally["sessions"] += 1
                    if event.get("final") is not None:
                        final = _behavior_at(space, event, "final")
                        observations.extend((f, c, at, final) for f, c, at in given)
                        tally["trustworthy"] += 1
                    else:
                        tally["unused"] += len(given)
            except InputError as error:
                at_loc = f"{place}, {format_loc(error.loc)}" if error.loc else place
                raise InputError(error.problem, source=str(path), place=at_loc) from None
            except (KeyError, TypeError, AttributeError) as error:
                raise InputError(
                    f"a session event without its fields ({type(error).__name__}: {error})",
                    source=str(path),
                    place=place,
                ) from None
        if not seen_event:
            raise InputError("no session events: not a session log", source=str(path))
        tally["unended"] += len(pending)  # no session-end: no B_final either
        tally["unused"] += sum(len(given) for given in pending.values())
    return observations
