"""What a session's agent does: the start of the main part (the agent's generator and
initial behavior), the agent's trust-guided step after a main run (`TrustGuidedAgent.observe`,
restored from and saved into the session's state), the adaptation page's content, the
session-end event and the next page. `Steps` is a part of `trustcli.study.driver.Driver`
(`driver.steps`).
"""

from __future__ import annotations

from typing import Any

from trustcli.core.agent import (
    ExplicitAdaptation,
    Observation,
    SessionSettings,
    TrustGuidedAgent,
)
from trustcli.core.cases import EvaluatedPair
from trustcli.core.trust import TRUSTWORTHY
from trustcli.files.events import (
    GAVE_UP,
    LENGTH,
    TRUSTWORTHY_END,
    event,
    session_end_data,
    step_events,
)
from trustcli.sim.session import session_generators
from trustcli.study.phases import (
    ADAPTATION,
    DONE,
    FINAL,
    QUESTIONNAIRE,
    RUN,
)
from trustcli.study.spec import Study
from trustcli.study.store import EVENT


class Steps:
    """What a session's agent does, over the session's state (the dict the driver loads from
    its store and saves): the main part's start, the trust-guided step after a main run, the
    session-end event, and the next page. A part of the driver (`driver.steps`); `trust study
    replay` runs the same steps on a logged session. Nothing here reads or writes the store."""

    def __init__(self, study: Study, clock, version: str):
        """`clock()` is the server's wall clock [s]; `version` the code's, logged with each
        session's start."""
        self.study, self.clock, self.version = study, clock, version

    def start_main(self, state: dict, logged: list) -> None:
        """The main part begins: the agent's initial behavior drawn from the session's
        stream, and the session-start event logged."""
        _, agent = session_generators(self.study.spec.seed, state["number"])
        space = self.study.patrol.scenario.space
        initial = space.random_behavior(agent)
        state.update(
            phase=RUN,
            behavior=initial.as_dict(),
            evaluated=[initial.as_dict()],
            past=[],
            commands=[],
            time_under=0.0,
            runs=0,
            watched_s=0.0,
            main_started=self.clock(),
            agent=agent.bit_generator.state,
            queue=[],
            pending=None,
            trust=0.0,
            end=None,
            final=None,
        )
        logged.append(
            (
                EVENT,
                self._event(
                    state,
                    "session-start",
                    operator=state["operator"],
                    seed=self.study.spec.seed,
                    initial=initial.as_dict(),
                    by=state["by"],
                    participant=state["participant"],
                    condition=state["condition"],
                    study=self.study.name,
                    code=self.version,
                    inputs=self.study.hashes,
                ),
            )
        )

    def _event(self, state: dict, name: str, **data: Any) -> dict[str, Any]:
        return event(state["number"], name, **data)

    def agent_step(self, state: dict, record: dict, duration_s: float, logged: list) -> None:
        """After a main run: the agent's trust-guided step (`TrustGuidedAgent.observe`, as
        in `run_session`), restored from the session's state and saved back into it."""
        study = self.study
        condition = study.condition(state["condition"])
        settings = SessionSettings(
            trust=study.trust,
            max_behaviors=study.spec.length.max_behaviors,
            # A person's feedback always reaches the log (the rate `trust adapt --learn`
            # draws against, here 1).
            feedback_rate=1.0,
            explain_with=condition.feedback_base,
            selector=condition.selector,
            max_commands=None,
            # `adapt_with: feedback`: the participant's feedback moves the behavior at once,
            # as `trust adapt --learn --use-feedback` (the paper's ref. [2]).
            use_feedback=condition.feedback_base if condition.adapt_with == "feedback" else None,
        )
        # The agent as it was after the last command: the session's state keeps what
        # `TrustGuidedAgent.saved` gives (its generator's state under the name `agent`).
        agent = TrustGuidedAgent.restored(
            condition.case_base, settings, {**state, "rng": state["agent"]}
        )
        interruption = record.get("interruption")
        step = agent.observe(
            Observation(
                record["outcome"],
                interruption["reason"] if interruption else record.get("failure"),
                duration_s,
                None
                if interruption is None
                else (interruption["feedback"]["category"], interruption["feedback"]["phrase"]),
            )
        )
        state["runs"] += 1
        state["watched_s"], state["ended_at"] = 0.0, None
        state["trust"] = step.estimate
        body = {k: v for k, v in record.items() if k not in ("kind", "schema_version")}
        queue: list[str] = []
        if study.questionnaires["per_run"]:
            queue.append("per_run")
        if step.verdict == TRUSTWORTHY:
            if study.spec.length.end_when_trustworthy:
                state["end"] = TRUSTWORTHY_END
                state["final"] = step.behavior.as_dict()
            else:
                agent.restart()
        elif step.gave_up:
            state["end"] = GAVE_UP
        if state["end"] is None:
            length = study.spec.length
            minutes = (self.clock() - state["main_started"]) / 60
            if state["runs"] >= length.commands or minutes >= length.minutes:
                state["end"] = LENGTH
        if step.adaptation is not None and state["end"] is None:
            # An adaptation page only when another patrol follows: after the last one the
            # change could not be seen (the adaptation is logged all the same, unshown).
            state["pending"] = self._pending(state, step, condition)
            queue.append(ADAPTATION)
        for name, data in step_events(step, body, study.patrol.scenario):
            if name == "adapted":
                data["shown"] = condition.explanations and ADAPTATION in queue
            logged.append((EVENT, self._event(state, name, **data)))
        saved = agent.saved()
        saved["agent"] = saved.pop("rng")  # the session state's name for it
        state.update(saved)
        if state["end"] is not None:
            logged.append((EVENT, self.end_event(state)))
        state["queue"] = queue
        self.advance(state)

    def _pending(self, state: dict, step, condition) -> dict[str, Any]:
        """What the adaptation page shows: the paper's sentence (when the condition shows
        explanations and Algorithm 1 found one), or for explicit feedback the feedback acted
        on; and the change, component by component."""
        adaptation = step.adaptation
        pending = {
            "from": step.behavior.as_dict(),
            "to": adaptation.to.as_dict(),
            "run": state["runs"] - 1,
        }
        if isinstance(adaptation, ExplicitAdaptation):
            category = self.study.patrol.scenario.vocabulary.category(adaptation.feedback[0])
            pending.update(
                explicit=True,
                expected=None,
                sentence=f"I changed my behavior because you told me to {category.phrase}"
                if condition.explanations
                else None,
            )
        else:
            explanation = adaptation.explanation
            pending.update(
                explicit=False,
                expected=explanation.expected_category,
                sentence=explanation.sentence if condition.explanations else None,
            )
        return pending

    def end_event(self, state: dict) -> dict[str, Any]:
        """The session-end event of the session in `state` (`session_end_data`)."""
        past = [EvaluatedPair(self.study.behavior(b), t, c) for b, t, c in state["past"]]
        final = state.get("final")
        end = session_end_data(
            state["end"],
            state["runs"],
            len(state["evaluated"]),
            None if final is None else self.study.behavior(final),
            past,
        )
        return self._event(state, "session-end", **end)

    def advance(self, state: dict) -> None:
        """To the next page: the queued forms, then the next run or the final questionnaire."""
        if state["queue"]:
            head = state["queue"][0]
            state["phase"] = ADAPTATION if head == ADAPTATION else QUESTIONNAIRE
            state["form"] = head
            return
        state["form"] = None
        if state["end"] is None:
            state["phase"] = RUN
        elif self.study.questionnaires["final"]:
            state["phase"], state["form"] = FINAL, "final"
        else:
            state["phase"] = DONE
