"""Trust-guided sessions, explicit-feedback adaptation, and learning both bases.

The commands run in this process (`trustcli.cli.main`). The Patrol Random campaign that
`make casebases` runs is held to the shipped bases by tests/test_expert_base.py."""

from __future__ import annotations

import json

import pytest

from tests.conftest import ROOT
from tests.conftest import run_cli as trust
from trustcli.core.cases import CaseBase
from trustcli.errors import InputError
from trustcli.files import load_feedback_base
from trustcli.sim.session import SessionSettings, learn_case_base, run_session

pytestmark = pytest.mark.usefixtures("kernels")

BAD = "speed=9.0,padding=0.1,scan_time=0.5,scan_distance=1.0"


@pytest.mark.parametrize("operator", ["speed-focused", "detection-focused"])
def test_a_session_finds_a_trustworthy_behavior_for_each_operator(world, operator):
    start = world.scenario.space.parse_inline(BAD)
    result = run_session(
        world,
        operator,
        CaseBase(world.scenario.space, ()),
        SessionSettings(max_behaviors=60),
        seed=3,
        session=0,
        initial=start,
    )
    assert result.outcome == "trustworthy"
    assert result.final is not None and result.final != start
    assert result.past[0].behavior == start and result.case is not None
    kinds = [e["event"] for e in result.events]
    assert kinds[0] == "session-start" and kinds[-1] == "session-end"
    assert kinds.count("adapted") == len(result.past)
    # Every adaptation happened exactly when the estimate reached τ_U.
    for k, event in enumerate(result.events):
        if event["event"] == "adapted":
            assert result.events[k - 1]["verdict"] == "untrustworthy"
    assert result.events[-2]["event"] == "trustworthy"


def test_a_session_takes_an_operator_model_as_its_name_would_run(world):
    """An OperatorModel of one's own (here the scenario's own, as an object) runs the
    session its name runs, and the log names it by its name."""
    start = world.scenario.space.parse_inline(BAD)

    def session(operator):
        return run_session(
            world, operator, CaseBase(world.scenario.space, ()), SessionSettings(),
            seed=3, session=0, initial=start,
        )  # fmt: skip

    by_name, by_model = session("speed-focused"), session(world.operator("speed-focused"))
    assert by_model.events == by_name.events and by_model.operator == "speed-focused"
    with pytest.raises(InputError, match="a name or an OperatorModel"):
        session({"name": "speed-focused"})


def test_a_session_explains_its_adaptations(world, patrol):
    expert = load_feedback_base(ROOT / "casebases" / "expert-feedback.yaml", patrol)
    start = world.scenario.space.parse_inline(BAD)
    result = run_session(
        world,
        "speed-focused",
        CaseBase(world.scenario.space, ()),
        SessionSettings(explain_with=expert),
        seed=3,
        session=0,
        initial=start,
    )
    adapted = [e for e in result.events if e["event"] == "adapted"]
    assert adapted and all(e["explanation"]["sentence"].startswith("I adapted") for e in adapted)


def test_explicit_feedback_changes_the_behavior_at_once(world, patrol):
    learned = load_feedback_base(ROOT / "casebases" / "learned-feedback.yaml", patrol)
    start = world.scenario.space.parse_inline(BAD)
    result = run_session(
        world,
        "speed-focused",
        CaseBase(world.scenario.space, ()),
        SessionSettings(use_feedback=learned, step=2),
        seed=5,
        session=0,
        initial=start,
    )
    events = result.events
    explicit = [k for k, e in enumerate(events) if e["event"] == "explicit-adaptation"]
    assert explicit
    for k in explicit:
        run = events[k - 1]
        assert run["event"] == "run" and run["verdict"] == "undecided"
        assert events[k]["feedback"] == run["record"]["interruption"]["feedback"]
        assert events[k]["from"] != events[k]["to"]


def test_the_patrol_random_base_has_cases_of_both_operators(patrol):
    from trustcli.files.load import load_case_base

    base = load_case_base(ROOT / "casebases" / "patrol-random.yaml", patrol)
    assert len(base) == 25
    assert {c.operator for c in base} == {"speed-focused", "detection-focused"}


def event(session, kind, **data):
    return {"kind": "session-event", "schema_version": 1, "session": session, "event": kind, **data}


def feedback_run(session, speed, category, phrase, given=True):
    """A run event: an interruption with `phrase` while driving at `speed`."""
    behavior = {"speed": speed, "padding": 0.5, "scan_time": 2.0, "scan_distance": 0.5}
    return event(
        session,
        "run",
        feedback_given=given,
        record={
            "behavior": behavior,
            "interruption": {"feedback": {"category": category, "phrase": phrase}},
        },
    )


SESSION_LOG = [
    event(0, "session-start"),
    feedback_run(0, 1.0, "speed", "speed up"),
    feedback_run(0, 1.0, "speed", "speed up"),
    feedback_run(0, 1.0, "safety", "be careful", given=False),
    feedback_run(0, 3.0, "false-negative", "that was a threat!"),
    event(
        0,
        "session-end",
        final={"speed": 3.0, "padding": 0.5, "scan_time": 4.0, "scan_distance": 0.5},
    ),
    feedback_run(1, 1.0, "speed", "go faster"),
    event(1, "session-end", final=None),
]


def test_learn_feedback_counts_a_hand_made_log(tmp_path):
    log = tmp_path / "log.jsonl"
    log.write_text("".join(json.dumps(e) + "\n" for e in SESSION_LOG))
    out = tmp_path / "fb.json"
    done = trust("learn-feedback", log, "--out", out)
    assert done.code == 0, done.stderr
    learned = {
        (r["feedback"], r["relationship"]): r["count"]
        for r in json.loads(out.read_text())["relationships"]
    }
    # Two "speed up" at speed 1.0 → final speed 3.0, scan 4.0: '<=<=' twice; "be careful" was
    # not given; "that was a threat!" at speed 3.0: '==<='; session 1 found no B_final.
    assert learned == {("speed up", "<=<="): 2, ("that was a threat!", "==<="): 1}
    merged = tmp_path / "merged.json"
    done = trust("learn-feedback", log, "--out", merged, "--merge", out)
    assert done.code == 0, done.stderr
    counts = {
        (r["feedback"], r["relationship"]): r["count"]
        for r in json.loads(merged.read_text())["relationships"]
    }
    assert counts == {("speed up", "<=<="): 4, ("that was a threat!", "==<="): 2}


EVALUATED = """kind: evaluated-pairs
schema_version: 1
pairs:
  - behavior: {speed: 9.0, padding: 0.1, scan_time: 0.5, scan_distance: 1.0}
    time_s: 41.2
    commands: 5
"""


def test_adapt_proposes_the_next_behavior_and_explains_it(tmp_path):
    evaluated = tmp_path / "e.yaml"
    evaluated.write_text(EVALUATED)
    out = tmp_path / "next.yaml"
    done = trust(
        "adapt",
        "-c",
        "casebases/patrol-random.yaml",
        "-e",
        evaluated,
        "-f",
        "casebases/expert-feedback.yaml",
        "-o",
        out,
        "--json",
    )
    assert done.code == 0, done.stderr
    record = json.loads(done.stdout)
    assert record["retrieval"]["fallback"] is None
    assert record["explanation"]["sentence"].startswith("I adapted my behavior")
    assert "kind: behavior" in out.read_text()
    table = trust("adapt", "-c", "casebases/patrol-random.yaml", "-e", evaluated)
    assert "Most similar cases" in table.stdout and "│ used │" in table.stdout


def test_adapt_with_an_empty_case_base_falls_back_and_says_so(tmp_path):
    evaluated, empty = tmp_path / "e.yaml", tmp_path / "empty.yaml"
    evaluated.write_text(EVALUATED)
    empty.write_text(
        "kind: adaptation-case-base\nschema_version: 1\n"
        "components: [speed, padding, scan_time, scan_distance]\ncases: []\n"
    )
    done = trust("adapt", "-c", empty, "-e", evaluated)
    assert done.code == 0, done.stderr
    # a sentence wraps between words at 80 columns: read it as one line
    assert "fell back to the 'random-unevaluated' search" in " ".join(done.stdout.split())


def _log_with(line: int, value, what: str) -> str:
    """SESSION_LOG with one value of event `line` (1-based) changed: its feedback's phrase
    or category, its behavior's speed (or that component's name), or its B_final's speed."""
    events = json.loads(json.dumps(SESSION_LOG))
    event = events[line - 1]
    if what in ("phrase", "category"):
        event["record"]["interruption"]["feedback"][what] = value
    elif what == "speed":
        event["record"]["behavior"]["speed"] = value
    elif what == "component":  # another robot's component in place of speed
        behavior = event["record"]["behavior"]
        behavior[value] = behavior.pop("speed")
    else:
        event["final"]["speed"] = value
    return "".join(json.dumps(e) + "\n" for e in events)


@pytest.mark.parametrize(
    ("files", "problem", "place"),
    [
        (
            {"e.yaml": EVALUATED.replace("speed: 9.0", "speed: 9.25")},
            "9.25 is not one of its values",
            "pairs[0].behavior.speed",
        ),
        (
            {
                "c.yaml": "kind: adaptation-case-base\nschema_version: 1\n"
                "components: [speed, padding]\ncases: []\n"
            },
            "written over components speed, padding",
            "components",
        ),
        ({"log.jsonl": '{"kind": "run", "run": 0}\n'}, "not a session log", "line 1"),
        (
            {"log.jsonl": _log_with(2, "be quicker", "phrase")},
            "'be quicker' is not a phrase of category 'speed'",
            "line 2, record.interruption.feedback.phrase",
        ),
        (
            {"log.jsonl": _log_with(2, "speeed", "category")},
            "unknown feedback category 'speeed'",
            "line 2, record.interruption.feedback.category",
        ),
        (
            {"log.jsonl": _log_with(2, 11.0, "speed")},
            "11.0 is not one of its values",
            "line 2, record.behavior.speed",
        ),
        (
            {"log.jsonl": _log_with(2, "clearance", "component")},
            "unknown component 'clearance' (the components are speed, padding, scan_time,"
            " scan_distance); a log of another scenario's sessions: name it with --scenario",
            "line 2, record.behavior.clearance",
        ),
        (
            {"log.jsonl": _log_with(6, 0.3, "final")},
            "0.3 is not one of its values",
            "line 6, final.speed",
        ),
        (
            {"log.jsonl": json.dumps(SESSION_LOG[0]) + "\n" + json.dumps(SESSION_LOG[1])[:40]},
            "truncated line",
            "line 2",
        ),
    ],
)
def test_adapt_and_learn_feedback_bad_input(tmp_path, files, problem, place):
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    (tmp_path / "e.ok.yaml").write_text(EVALUATED)
    name = next(iter(files))
    if name.endswith(".jsonl"):
        args = ["learn-feedback", tmp_path / name, "--out", tmp_path / "out.yaml"]
    elif name.startswith("e"):
        args = [
            "adapt",
            "-c",
            ROOT / "casebases/patrol-random.yaml",
            "-e",
            tmp_path / name,
            "-o",
            tmp_path / "out.yaml",
        ]
    else:
        args = [
            "adapt",
            "-c",
            tmp_path / name,
            "-e",
            tmp_path / "e.ok.yaml",
            "-o",
            tmp_path / "out.yaml",
        ]
    done = trust(*args)
    assert done.code == 2, (done.stdout, done.stderr)
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in done.stderr
    assert problem in lines[0] and place in lines[0] and name in lines[0], lines[0]
    assert not (tmp_path / "out.yaml").exists()


def test_every_session_event_matches_its_schema(world):
    from trustcli.files.schemas import SessionEvent

    start = world.scenario.space.parse_inline(BAD)
    result = run_session(
        world,
        "detection-focused",
        CaseBase(world.scenario.space, ()),
        SessionSettings(),
        seed=1,
        session=2,
        initial=start,
    )
    for event in result.events:
        SessionEvent.model_validate_json(json.dumps(event))


def test_learning_that_could_never_make_a_case_is_refused_when_it_is_asked_for():
    """At the call, not at the first session: a generator's checks would wait for the first
    `next`, after the caller had, say, compiled the simulator to run it."""
    patrol = object()  # never read: the refusal comes first
    for cases, settings, place in (
        (5, SessionSettings(max_behaviors=1), "max_behaviors"),
        (0, SessionSettings(), "cases"),
    ):
        with pytest.raises(InputError) as raised:
            learn_case_base(patrol, ["speed-focused"], cases, settings, 0)
        assert raised.value.place == place
    with pytest.raises(InputError, match="unknown learning strategy 'guess'"):
        learn_case_base(patrol, ["speed-focused"], 5, SessionSettings(), 0, adapt_with="guess")


def test_a_weight_of_a_reason_the_simulator_never_gives_is_refused_before_a_run():
    from trustcli.core.trust import InverseTrust

    trust = InverseTrust(weights="per-reason", reason_weights={"contacts": 3.0})
    with pytest.raises(InputError, match="unknown reason 'contacts'"):
        run_session(object(), "speed-focused", None, SessionSettings(trust=trust), 0, 0)
    with pytest.raises(InputError, match="unknown reason 'contacts'"):
        learn_case_base(object(), ["speed-focused"], 5, SessionSettings(trust=trust), 0)


def test_learning_without_operators_or_sessions_is_refused_when_it_is_asked_for(world):
    """As `check_learning`'s refusals: at the call, before any session."""
    for operators, max_sessions, says in (
        ([], None, "name at least one operator"),
        (["speed-focused", "nobody"], None, "nobody"),
        (["speed-focused"], 0, "max_sessions: must be a whole number ≥ 1, not 0"),
    ):
        with pytest.raises(InputError, match=says):
            learn_case_base(world, operators, 5, SessionSettings(), 0, max_sessions=max_sessions)
