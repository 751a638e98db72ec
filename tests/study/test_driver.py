"""The session driver: steps in order, state in SQLite, and the agent of `run_session`."""

from __future__ import annotations

import pytest

from tests.study.conftest import STUDY, Clock, click, stream_to, watch
from trustcli.files.schemas import RunRecord
from trustcli.sim.engine import simulate_run
from trustcli.sim.session import SessionSettings, run_session, session_seed
from trustcli.study.bots import Bot, DriverFace
from trustcli.study.driver import Driver
from trustcli.study.live import MAIN, cut_record, precompute
from trustcli.study.phases import StepError
from trustcli.study.store import Store

pytestmark = pytest.mark.usefixtures("kernels")

OPERATORS = ["speed-focused", "detection-focused"]


@pytest.mark.parametrize("operator", OPERATORS)
@pytest.mark.parametrize("run", range(6))
def test_a_silent_run_cut_at_the_interruption_is_the_interrupted_run(world, operator, run):
    """The prefix property: event for event, up to the interruption."""
    behavior = world.scenario.space.parse_inline(
        "speed=7.0,padding=0.2,scan_time=1.0,scan_distance=1.0"
    )
    model = world.operator(operator)
    live = precompute(world, behavior, model.silent(), 11, 0, MAIN, run)
    real = simulate_run(world, behavior, model, session_seed(11, 0, MAIN, run), run=run, seed=11)
    assert live.result.interruption is None
    if real.interruption is None:
        assert live.result.record() == {**real.record(), "operator": model.name}
        return
    i = real.interruption
    k = next(n for n, e in enumerate(real.events) if e["type"] == "interrupted")
    record = cut_record(live, i.at_s, k, i.category, i.phrase, operator=operator)
    assert record["events"][:-1] == real.events[:k]
    assert record["events"][-1]["type"] == "interrupted"
    RunRecord.model_validate(record)  # the one run record type, as a simulated run's
    expected = real.record()
    for key in (
        "behavior",
        "objects",
        "missed",
        "false_positives",
        "false_negatives",
        "classified",
        "duration_s",
    ):
        assert record[key] == expected[key], key
    if i.reason != "contact":  # a contact batch may log further contacts after the click
        assert record["contacts"] == expected["contacts"]
    assert record["interruption"]["feedback"] == {"category": i.category, "phrase": i.phrase}


def test_some_of_those_runs_were_interrupted(world):
    behavior = world.scenario.space.parse_inline(
        "speed=7.0,padding=0.2,scan_time=1.0,scan_distance=1.0"
    )
    model = world.operator("detection-focused")
    interrupted = [
        simulate_run(
            world, behavior, model, session_seed(11, 0, MAIN, r), run=r, seed=11
        ).interruption
        for r in range(6)
    ]
    assert any(i is not None for i in interrupted)


def test_a_click_must_be_at_a_frame_of_the_run(world):
    behavior = world.scenario.space.parse_inline(
        "speed=3.0,padding=0.5,scan_time=2.0,scan_distance=0.5"
    )
    live = precompute(world, behavior, world.operator("speed-focused").silent(), 1, 0, MAIN, 0)
    for t in (-1.0, live.duration_s + 1, float("nan")):
        with pytest.raises(ValueError, match="outside the run"):
            cut_record(live, t, None, "speed", "speed up", operator="human")
    t = live.events[1]["t_s"]
    with pytest.raises(ValueError, match="shows"):
        cut_record(live, t, 0, "speed", "speed up", operator="human")
    record = cut_record(live, t, None, "speed", "speed up", operator="human")
    assert record["duration_s"] == t and record["events"][-1]["reason"] == "human"


@pytest.mark.parametrize("number", range(4))
def test_a_bot_through_the_driver_is_a_trust_guided_session(long_study, tmp_path, number):
    """The driver's agent is run_session's: the same runs, trust, adaptations, explanations."""
    operator = OPERATORS[number % 2]
    driver = Driver(long_study, Store(tmp_path))
    tokens = [driver.join(f"p{k}", by="bot", operator=operator) for k in range(number + 1)]
    token = tokens[-1]
    Bot(long_study, operator, DriverFace(driver, token), number).take_part()
    condition = long_study.condition(driver.state(token)["condition"])
    settings = SessionSettings(
        trust=long_study.trust,
        max_behaviors=30,
        explain_with=condition.feedback_base,
        selector=condition.selector,
        use_feedback=condition.feedback_base if condition.adapt_with == "feedback" else None,
    )
    expected = run_session(
        long_study.patrol, operator, condition.case_base, settings, long_study.spec.seed, number
    ).events
    mine = driver.store.logged(token, "session-event")
    assert [e["event"] for e in mine] == [e["event"] for e in expected]
    for got, want in zip(mine, expected):
        if got["event"] == "run":
            assert got["trust"] == want["trust"] and got["verdict"] == want["verdict"]
            g, w = got["record"], want["record"]
            assert g["behavior"] == w["behavior"] and g["outcome"] == w["outcome"]
            assert g["by"] == "bot" and g["duration_s"] == w["duration_s"]
            cut = len(g["events"]) - (g["outcome"] == "interrupted")
            assert g["events"][:cut] == w["events"][:cut]
        elif got["event"] == "adapted":
            for key in ("from", "to", "evaluated_pair", "retrieval", "explanation"):
                assert got[key] == want[key], key
        elif got["event"] == "explicit-adaptation":  # the fourth condition adapts with feedback
            assert got == want
        elif got["event"] in ("trustworthy", "session-end"):
            for key, value in want.items():
                assert got[key] == value, key


def test_a_session_resumes_after_a_restart(study, tmp_path):
    first = Driver(study, Store(tmp_path), clock=Clock())
    token = first.join("alice")
    first.consent(token, True)
    first.begin(token)
    page = first.view(token)
    watch(first, token, page["run"])  # the practice
    page = first.view(token)
    assert page["phase"] == "run" and page["run"] == "m0"
    first.watching(token, "m0", 12.5)
    saved = first.state(token)
    first.store.close()
    again = Driver(study, Store(tmp_path), clock=first.clock)
    page = again.view(token)
    assert page["phase"] == "run" and page["run"] == "m0" and page["resume_s"] == 12.5
    assert again.state(token) == saved and saved["watched_s"] == 12.5


def test_steps_out_of_order_change_nothing(driver):
    token = driver.join("bob")
    before = driver.state(token)
    for step in (
        lambda: driver.begin(token),
        lambda: driver.watched(token, "m0"),
        lambda: driver.interrupt(token, "m0", 1.0, "speed"),
        lambda: driver.answer(token, "final", {}),
    ):
        with pytest.raises(StepError):
            step()
    assert driver.state(token) == before
    driver.consent(token, True)
    driver.begin(token)
    with pytest.raises(StepError, match="over"):
        driver.watched(token, "m0")  # the practice comes first
    stream_to(driver, token, "p0", 1.0)
    with pytest.raises(StepError, match="feedback"):
        driver.interrupt(token, "p0", 1.0, "speeed")
    with pytest.raises(StepError, match="not a phrase"):
        driver.interrupt(token, "p0", 1.0, "speed", "be careful")


def test_one_session_per_participant_and_balanced_conditions(driver, study):
    names = [c.name for c in study.conditions]
    n = 2 * len(names)
    tokens = [driver.join(f"p{k}") for k in range(n)]
    assert driver.join("p0") is None
    assert len(set(tokens)) == n and all(len(t) >= 32 for t in tokens)
    conditions = [driver.state(t)["condition"] for t in tokens]
    assert conditions == names * 2
    driver.consent(tokens[0], False)  # a refusal frees its place
    assert driver.state(driver.join(f"p{n}"))["condition"] == names[0]


def test_declining_keeps_only_the_refusal(driver):
    token = driver.join("carol")
    driver.consent(token, False)
    assert driver.view(token)["phase"] == "declined"
    assert driver.store.logged(token) == []
    assert set(driver.state(token)) == {
        "phase",
        "number",
        "participant",
        "condition",
        "by",
        "operator",
    }


def test_a_whole_session_by_hand(driver, study):
    """Interrupt every run: trust falls to τ_U, the agent adapts and explains."""
    token = driver.join("dave")
    driver.consent(token, True)
    driver.begin(token)
    click(driver, token, "p0", 0.0, "speed")
    for _ in range(5):
        page = driver.view(token)
        assert page["phase"] == "run"
        click(driver, token, page["run"], 2.0, "safety", "be careful")
        page = driver.view(token)
        assert page["phase"] == "questionnaire" and page["items"][0]["id"] == "trust_percent"
        with pytest.raises(StepError, match="whole number"):
            driver.answer(token, "per_run", {"trust_percent": 101})
        driver.answer(token, "per_run", {"trust_percent": 40})
    page = driver.view(token)
    assert page["phase"] == "adaptation" and page["sentence"].startswith("I adapted my behavior")
    with pytest.raises(StepError, match="would have told"):
        driver.answer(token, "adaptation", {"change_good": 4})
    driver.answer(token, "adaptation", {"change_good": 4}, agree=False, would_say="safety")
    events = driver.store.logged(token, "session-event")
    assert [e["event"] for e in events] == ["session-start"] + ["run"] * 5 + ["adapted"]
    assert events[-1]["from"] == events[1]["record"]["behavior"]
    assert events[5]["trust"] == -5.0 and events[5]["verdict"] == "untrustworthy"
    assert all(e["record"]["by"] == "human" for e in events[1:6])
    assert driver.view(token)["phase"] == "run"
    answers = driver.store.logged(token, "answer")
    assert answers[-1]["agree"] is False and answers[-1]["would_say"] == "safety"


def test_concurrent_steps_of_one_session_take_turns(driver):
    """A double click records one interruption; the other is refused, and nothing is lost."""
    from concurrent.futures import ThreadPoolExecutor

    token = driver.join("erin")
    driver.consent(token, True)
    driver.begin(token)
    watch(driver, token, "p0")
    stream_to(driver, token, "m0", 1.0)

    def press(_):
        try:
            driver.interrupt(token, "m0", 1.0, "speed")
            return "recorded"
        except StepError:
            return "refused"

    with ThreadPoolExecutor(4) as pool:
        outcomes = list(pool.map(press, range(8)))
    assert outcomes.count("recorded") == 1
    runs = [e for e in driver.store.logged(token, "session-event") if e["event"] == "run"]
    assert len(runs) == 1 and driver.state(token)["runs"] == 1


def test_a_persons_session_replays_exactly_from_its_log(driver, study, tmp_path):
    import json

    from trustcli.study.replay import replay

    token = driver.join("fay")
    driver.consent(token, True)
    driver.begin(token)
    watch(driver, token, "p0")
    clicks = [(3.2, "speed", "hurry up", "too slow!"), (0.0, "safety", None, None)]
    for k in range(7):
        page = driver.view(token)
        if page["phase"] == "questionnaire":
            driver.answer(token, "per_run", {"trust_percent": 10 * k})
            continue
        if page["phase"] == "adaptation":
            driver.answer(token, "adaptation", {"change_good": 3}, agree=True)
            continue
        live = driver.live(token)
        t, category, phrase, text = clicks[k % 2]
        click(driver, token, page["run"], min(t, live.duration_s), category, phrase, text=text)
    log = tmp_path / "fay.jsonl"
    events = driver.store.logged(token, "session-event")
    log.write_text("".join(json.dumps(e) + "\n" for e in events))
    result = replay(study, log)
    assert result.exact, result.differences
    assert result.runs == sum(e["event"] == "run" for e in events) >= 3


def test_a_session_ends_when_its_minutes_are_up(tmp_path):
    from tests.study.conftest import write_study
    from trustcli.study.spec import load_study

    study = load_study(write_study(tmp_path, length={"minutes": 1e-9}, practice={"runs": 0}))
    driver = Driver(study, Store(tmp_path / "d"), clock=Clock())
    token = driver.join("gus")
    driver.consent(token, True)
    driver.begin(token)
    watch(driver, token, "m0")
    end = driver.store.logged(token, "session-event")[-1]
    assert end["event"] == "session-end" and end["outcome"] == "length" and end["final"] is None


def test_a_feedback_condition_adapts_toward_what_the_participant_said(tmp_path):
    """adapt_with: feedback: "speed up" moves the behavior at once (`--use-feedback`), and
    the page says what changed, without asking about an explanation it did not give."""
    from tests.study.conftest import write_study
    from trustcli.study.spec import load_study

    conditions = [
        {
            "name": "feedback-adapted",
            "explanations": True,
            "adapt_with": "feedback",
            "case_base": str((STUDY.parent / "../casebases/patrol-random.yaml").resolve()),
            "feedback_base": str((STUDY.parent / "../casebases/expert-feedback.yaml").resolve()),
        }
    ]
    study = load_study(
        write_study(tmp_path, conditions=conditions, show={"change": True}, practice={"runs": 0})
    )
    driver = Driver(study, Store(tmp_path / "d"), clock=Clock())
    token = driver.join("hal")
    driver.consent(token, True)
    driver.begin(token)
    before = driver.state(token)["behavior"]
    click(driver, token, "m0", 1.0, "speed", "speed up")
    driver.answer(token, "per_run", {"trust_percent": 20})
    page = driver.view(token)
    assert page["phase"] == "adaptation" and page["ask"] is False
    assert page["sentence"] == "I changed my behavior because you told me to go faster"
    changed = {c["component"]: (c["from"], c["to"]) for c in page["change"]}
    assert changed["speed"][1] > changed["speed"][0] == before["speed"]
    driver.answer(token, "adaptation", {"change_good": 6})  # no agree asked, none needed
    events = driver.store.logged(token, "session-event")
    assert [e["event"] for e in events] == ["session-start", "run", "explicit-adaptation"]
    assert driver.state(token)["behavior"]["speed"] == changed["speed"][1]


def test_no_adaptation_page_after_the_last_patrol(tmp_path):
    from tests.study.conftest import write_study
    from trustcli.study.spec import load_study

    study = load_study(
        write_study(tmp_path, length={"commands": 5}, practice={"runs": 0}, untrustworthy=-5)
    )
    driver = Driver(study, Store(tmp_path / "d"), clock=Clock())
    token = driver.join("ida")
    driver.consent(token, True)
    driver.begin(token)
    for _ in range(5):  # the fifth interruption reaches τ_U on the last patrol
        click(driver, token, driver.view(token)["run"], 1.0, "safety")
        driver.answer(token, "per_run", {"trust_percent": 20})
    assert driver.view(token)["phase"] == "final"
    events = driver.store.logged(token, "session-event")
    adapted = [e for e in events if e["event"] == "adapted"]
    assert len(adapted) == 1 and adapted[0]["shown"] is False  # logged, never shown
    assert events[-1]["event"] == "session-end" and events[-1]["outcome"] == "length"


def test_the_minutes_end_a_session_within_a_run(driver):
    token = driver.join("jo")
    driver.consent(token, True)
    driver.begin(token)
    watch(driver, token, "p0")
    stream_to(driver, token, "m0", 4.0)
    assert driver.time_up(token, "m0") is False  # not yet
    driver.clock.advance(60 * driver.study.spec.length.minutes)
    assert driver.view(token)["phase"] == "final"  # the page, back, finds the session over
    events = driver.store.logged(token, "session-event")
    assert [e["event"] for e in events] == ["session-start", "session-end"]
    assert events[-1]["outcome"] == "length" and events[-1]["runs"] == 0
    assert driver.store.logged(token, "study")[-1] == {
        "event": "time-up",
        "run": 0,
        "watched_s": 4.0,
    }


def test_frames_sit_on_one_grid_and_the_end_is_a_frame(driver):
    token = driver.join("kim")
    driver.consent(token, True)
    driver.begin(token)
    live, step = driver.live(token), driver.streams.step_s
    frames = list(live.frames(0.0, step))
    assert frames[-1]["end"] and frames[-1]["t"] == round(live.duration_s, 3)
    for frame in frames:  # every frame is found where a page shows it
        assert live.frame_at(frame["t"], step) == frame["t"]
    for frame in frames[:-2]:  # and nothing between two (the end's may be nearer)
        assert live.frame_at(frame["t"] + step / 2, step) is None
    # A stream resumed from any frame sends the same frames from there.
    middle = frames[len(frames) // 2]
    assert next(iter(live.frames(middle["t"], step)))["t"] == middle["t"]
    assert [f["t"] for f in live.frames(middle["t"], step)][1:] == [
        f["t"] for f in frames[len(frames) // 2 + 1 :]
    ]
