"""What a participant's page shows (`Driver.view`): the phase's text, the run to stream and
its feedback buttons, a form's items, the adaptation's sentence and change; and the check of
a form's answers against its items. A part of `trustcli.study.driver.Driver`.
"""

from __future__ import annotations

import math
from typing import Any

from trustcli.study import phases
from trustcli.study.phases import StepError
from trustcli.study.spec import Item, Study
from trustcli.study.stream import Streams


class Pages:
    """The driver's pages (a base of `Driver`, which has the steps they show, and the runs in
    its part `streams`)."""

    study: Study
    streams: Streams

    def items(self, state: dict) -> tuple[Item, ...]:
        form = state.get("form")
        if state["phase"] == phases.ADAPTATION:
            return self.study.questionnaires["per_adaptation"]
        return self.study.questionnaires[form] if form else ()

    # ---- what the page shows ---------------------------------------------------------------
    def view(self, token: str) -> dict[str, Any]:
        """What the participant's page shows now: never the condition or the agent's state."""
        state = self.state(token)
        deadline = self.streams.deadline(state)
        if deadline is not None and state["by"] != "bot" and self.clock() >= deadline:
            self.time_up(token, self.streams.run_id(state))  # a page away past the time: its end
            state = self.state(token)
        spec, phase = self.study.spec, state["phase"]
        page: dict[str, Any] = {"phase": phase, "title": spec.title or spec.name}
        if phase == phases.CONSENT:
            page["text"] = spec.texts.consent
        elif phase == phases.INSTRUCTIONS:
            page["text"] = spec.texts.instructions
            page["buttons"] = feedback_buttons(self.study)
        elif phase in (phases.PRACTICE_RUN, phases.RUN):
            practice = phase == phases.PRACTICE_RUN
            page.update(
                run=self.streams.run_id(state),
                practice=practice,
                number=(state["practice"] if practice else state["runs"]) + 1,
                of=spec.practice.runs if practice else spec.length.commands,
                resume_s=state.get("watched_s", 0.0),
                playback=spec.playback.model_dump(),
                buttons=feedback_buttons(self.study),
            )
            if state["by"] == "bot":
                page["bot"] = {
                    "behavior": self.streams.run_behavior(state).as_dict(),
                    "number": state["number"],
                }
        elif phase in (phases.QUESTIONNAIRE, phases.FINAL):
            page.update(form=state["form"], items=[i.as_dict() for i in self.items(state)])
        elif phase == phases.ADAPTATION:
            pending = state["pending"]
            page.update(
                form=phases.ADAPTATION,
                sentence=pending["sentence"],
                ask=pending["sentence"] is not None and not pending.get("explicit"),
                change=self._change(pending) if spec.show.change else None,
                items=[i.as_dict() for i in self.items(state)],
                categories=[
                    {"name": c.name, "label": button_phrase(c)}
                    for c in self.study.patrol.scenario.vocabulary.categories
                ],
            )
        elif phase == phases.DONE:
            page.update(text=spec.texts.thanks, code=spec.completion_code)
        return page

    def _change(self, pending: dict) -> list[dict[str, Any]]:
        """The components the adaptation changed: name, unit, before, after."""
        space = self.study.patrol.scenario.space
        return [
            {
                "component": c.name,
                "unit": getattr(c, "unit", "") or "",
                "from": pending["from"][c.name],
                "to": pending["to"][c.name],
            }
            for c in space.components
            if pending["from"][c.name] != pending["to"][c.name]
        ]


def button_phrase(category) -> str:
    """What a feedback button says: the first thing the scenario's operators say for it."""
    return category.synonyms[0] if category.synonyms else category.phrase


def feedback_buttons(study: Study) -> list[dict[str, str]]:
    return [
        {"category": c.name, "phrase": button_phrase(c)}
        for c in study.patrol.scenario.vocabulary.categories
    ]


def check_answers(items: tuple[Item, ...], answers: dict[str, Any]) -> dict[str, Any]:
    """The answers to `items`, each checked against its item; StepError (422) otherwise."""
    known = {i.id: i for i in items}
    unknown = sorted(set(answers) - set(known))
    if unknown:
        raise StepError(f"unknown item '{unknown[0]}'", 422)
    checked: dict[str, Any] = {}
    for item in items:
        value = answers.get(item.id)
        if value is None or value == "":
            if item.required:
                raise StepError(f"item '{item.id}' needs an answer", 422)
            checked[item.id] = None
            continue
        if item.type in ("scale", "percent"):
            low, high = (item.min, item.max) if item.type == "scale" else (0, 100)
            if (
                isinstance(value, bool)
                or not isinstance(value, int | float)
                or not (math.isfinite(value) and value == int(value) and low <= value <= high)
            ):
                raise StepError(f"item '{item.id}' takes a whole number {low} … {high}", 422)
            checked[item.id] = int(value)
        elif item.type == "choice":
            if value not in item.options:
                raise StepError(f"item '{item.id}' takes one of its options", 422)
            checked[item.id] = value
        else:
            if not isinstance(value, str) or len(value) > item.max_length:
                raise StepError(
                    f"item '{item.id}' takes text up to {item.max_length} characters", 422
                )
            checked[item.id] = value
    return checked
