"""The simulated operators as participants: the pilot, and the test harness.

A bot watches each run as its operator model would: it simulates the run itself with the
operator's probabilities (the same generator the driver's silent run uses) and, where its
operator interrupts, clicks at that moment with that feedback; the driver then cuts the
silent run there. It answers questionnaires from its own generator. Bots reach the driver
through a `Participant` face: in-process (`DriverFace`) or over HTTP (`HttpFace`), so the
pilot exercises the same routes a browser uses.
"""

from __future__ import annotations

from typing import Any, Protocol

from trustcli.sim.engine import simulate_run
from trustcli.sim.session import BOT, PRACTICE, numpy_generator, session_seed
from trustcli.study.driver import Driver
from trustcli.study.live import MAIN
from trustcli.study.spec import Study


class Participant(Protocol):
    def view(self) -> dict[str, Any]: ...
    def consent(self, agree: bool) -> None: ...
    def begin(self) -> None: ...
    def interrupt(
        self, run: str, t_s: float, events_seen: int, category: str, phrase: str
    ) -> None: ...
    def watched(self, run: str) -> None: ...
    def answer(
        self, form: str, answers: dict, agree: bool | None, would_say: str | None
    ) -> None: ...


class DriverFace:
    """A participant's steps straight into the driver."""

    def __init__(self, driver: Driver, token: str):
        self.driver, self.token = driver, token

    def view(self):
        return self.driver.view(self.token)

    def consent(self, agree):
        self.driver.consent(self.token, agree)

    def begin(self):
        self.driver.begin(self.token)

    def interrupt(self, run, t_s, events_seen, category, phrase):
        self.driver.interrupt(self.token, run, t_s, category, phrase, events_seen=events_seen)

    def watched(self, run):
        self.driver.watched(self.token, run)

    def answer(self, form, answers, agree, would_say):
        self.driver.answer(self.token, form, answers, agree, would_say)


class HttpFace:
    """A participant's steps as the page makes them, through an HTTP client (httpx-like)."""

    def __init__(self, client, token: str):
        self.client, self.base = client, f"/api/s/{token}"

    def _post(self, step: str, body: dict) -> None:
        response = self.client.post(f"{self.base}/{step}", json=body)
        if response.status_code != 200:
            raise RuntimeError(f"POST {step}: {response.status_code} {response.text}")

    def view(self):
        return self.client.get(self.base).json()

    def consent(self, agree):
        self._post("consent", {"agree": agree})

    def begin(self):
        self._post("begin", {})

    def interrupt(self, run, t_s, events_seen, category, phrase):
        self._post(
            "interrupt",
            {
                "run": run,
                "t_s": t_s,
                "events_seen": events_seen,
                "category": category,
                "phrase": phrase,
            },
        )

    def watched(self, run):
        self._post("watched", {"run": run})

    def answer(self, form, answers, agree, would_say):
        self._post(
            "answer", {"form": form, "answers": answers, "agree": agree, "would_say": would_say}
        )


class Bot:
    """A simulated operator taking part through `face`; `number` is its session's number."""

    def __init__(self, study: Study, operator: str, face: Participant, number: int, seed: int = 0):
        self.study, self.face, self.number = study, face, number
        self.operator = study.patrol.operator(operator)
        self.rng = numpy_generator(session_seed(seed, number, BOT))
        self.given: list[str] = []
        self.steps = 0

    def take_part(self, max_steps: int = 10_000) -> dict[str, Any]:
        """Go through the whole session; the last page (the completion code)."""
        for _ in range(max_steps):
            page = self.face.view()
            phase = page["phase"]
            if phase in ("done", "declined"):
                return page
            self.step(page)
            self.steps += 1
        raise RuntimeError(f"bot {self.number}: no end after {max_steps} steps")

    def step(self, page: dict[str, Any]) -> None:
        phase = page["phase"]
        if phase == "consent":
            self.face.consent(True)
        elif phase == "instructions":
            self.face.begin()
        elif phase in ("practice", "run"):
            self.watch(page)
        else:
            self.fill(page)

    def watch(self, page: dict[str, Any]) -> None:
        """Watch run `page['run']` as the operator model: interrupt where it would."""
        run = page["run"]
        stream, index = (PRACTICE, int(run[1:])) if run[0] == "p" else (MAIN, int(run[1:]))
        # A bot session's page says what the robot runs with; a person's never does.
        behavior = self.study.patrol.scenario.space.behavior(page["bot"]["behavior"])
        result = simulate_run(
            self.study.patrol,
            behavior,
            self.operator,
            session_seed(self.study.spec.seed, self.number, stream, index),
            run=index,
            seed=self.study.spec.seed,
        )
        if result.interruption is None:
            self.face.watched(run)
            return
        i = result.interruption
        seen = next(k for k, e in enumerate(result.events) if e["type"] == "interrupted")
        if stream == MAIN:
            self.given.append(i.category)
        self.face.interrupt(run, i.at_s, seen, i.category, i.phrase)

    def fill(self, page: dict[str, Any]) -> None:
        answers: dict[str, Any] = {}
        for item in page.get("items", []):
            kind = item["type"]
            if kind == "scale":
                answers[item["id"]] = int(self.rng.integers(item["min"], item["max"] + 1))
            elif kind == "percent":
                answers[item["id"]] = int(self.rng.integers(0, 101))
            elif kind == "choice":
                answers[item["id"]] = item["options"][int(self.rng.integers(len(item["options"])))]
            else:
                answers[item["id"]] = "bot"
        agree = would_say = None
        if page["phase"] == "adaptation" and page.get("ask"):
            # The type this operator gave most in the session, ties to the latest.
            if self.given:
                would_say = max(reversed(self.given), key=self.given.count)
            vocabulary = self.study.patrol.scenario.vocabulary
            expected = next(
                c.name for c in vocabulary.categories if page["sentence"].endswith(c.phrase)
            )
            agree = would_say == expected
        self.face.answer(page["form"], answers, agree, would_say)


def pilot(study: Study, store, bots: int, operators: list[str]) -> list[dict[str, Any]]:
    """`trust study pilot`: `bots` bot participants, the operator models `operators` in
    turn, each through the study's HTTP interface (the researcher's route that adds a bot,
    then the participant's routes, as a browser uses them), into `store`. Returns a row per
    bot: who, its operator and condition, its runs and behaviors, how its session ended.

    Raises:
        InputError: no operator model given, or the study refused a bot (the route's error).
    """
    from starlette.testclient import TestClient

    from trustcli.errors import InputError
    from trustcli.study.app import create_app

    if not operators:
        raise InputError("name at least one operator model for the bots")

    app = create_app(study, store)
    secret = {"x-researcher-token": app.state.researcher_token}
    rows = []
    with TestClient(app) as client:
        first = len(store.sessions())
        for k in range(bots):
            operator = operators[k % len(operators)]
            who = f"bot-{first + k}"
            response = client.post(
                "/api/researcher/bots",
                headers=secret,
                json={"participant": who, "operator": operator},
            )
            if response.status_code != 200:
                raise InputError(f"{who}: {response.json()['error']}")
            token = response.json()["token"]
            number = app.state.driver.state(token)["number"]
            Bot(study, operator, HttpFace(client, token), number, study.spec.seed).take_part()
            state = app.state.driver.state(token)
            rows.append(
                {
                    "participant": who,
                    "operator": operator,
                    "condition": state["condition"],
                    "runs": state["runs"],
                    "behaviors": len(state["evaluated"]),
                    "end": state["end"],
                }
            )
    return rows
