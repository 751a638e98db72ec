from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings

from tests.conftest import PATROL
from tests.core.test_feedback import SMALL, feedback_bases
from trustcli.errors import InputError
from trustcli.files import (
    KINDS,
    behavior_data,
    feedback_base_data,
    load_behavior,
    load_feedback_base,
    load_scenario,
    read_document,
    write_atomic,
    write_document,
)
from trustcli.files.write import dump_text

SCENARIO_TEXT = PATROL.read_text()


def small_scenario_file(tmp: Path) -> Path:
    """SMALL written as a scenario file, to round-trip bases over it."""
    data = {
        "kind": "scenario",
        "schema_version": 1,
        "name": SMALL.name,
        "components": [{"name": c.name, "values": list(c.values)} for c in SMALL.space.components],
        "feedback": [
            {"name": c.name, "phrase": c.phrase, "synonyms": list(c.synonyms)}
            for c in SMALL.vocabulary.categories
        ],
    }
    path = tmp / "small.yaml"
    write_document(path, data)
    return path


@pytest.mark.parametrize("suffix", [".yaml", ".json"])
@settings(max_examples=40, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(base=feedback_bases())
def test_a_feedback_base_dumped_then_loaded_is_equal(tmp_path, suffix, base):
    scenario = load_scenario(small_scenario_file(tmp_path))
    path = tmp_path / f"base{suffix}"
    write_document(path, feedback_base_data(base, scenario))
    assert load_feedback_base(path, scenario) == base


def test_a_behavior_dumped_then_loaded_is_equal(tmp_path, patrol):
    b = patrol.space.parse_inline("speed=2.5,padding=1.1,scan_time=0.5,scan_distance=1.0")
    for suffix in (".yaml", ".json"):
        path = tmp_path / f"b{suffix}"
        write_document(path, behavior_data(b, patrol))
        assert load_behavior(str(path), patrol) == b


def test_the_scenario_loads_back_from_json(tmp_path, patrol):
    path = tmp_path / "patrol.json"
    write_document(path, read_document(PATROL, "scenario").data)
    assert load_scenario(path) == patrol


def located(path: Path, text: str, load) -> InputError:
    path.write_text(text)
    with pytest.raises(InputError) as caught:
        load(path)
    return caught.value


def test_yaml_schema_errors_name_the_line(tmp_path):
    text = SCENARIO_TEXT.replace("name: scan_time", "name: scan_time\n    colour: red")
    error = located(tmp_path / "s.yaml", text, load_scenario)
    line = text.splitlines().index("    colour: red") + 1
    assert error.place == f"line {line}, column 13 (components[2].colour)"
    assert error.problem == "unknown field 'colour'"


def test_yaml_syntax_errors_name_the_line(tmp_path):
    error = located(tmp_path / "s.yaml", "kind: scenario\nname: [unclosed\n", load_scenario)
    assert error.place.startswith("line 3")
    assert "not valid YAML" in error.problem


def test_core_errors_are_located_in_the_file(tmp_path, patrol):
    base = tmp_path / "fb.yaml"
    base.write_text(
        "kind: feedback-base\nschema_version: 1\n"
        "components: [speed, padding, scan_time, scan_distance]\n"
        "relationships:\n- {category: speed, relationship: '<===', count: 1}\n"
        "- {category: speeed, relationship: '<===', count: 1}\n"
    )
    with pytest.raises(InputError) as caught:
        load_feedback_base(base, patrol)
    assert caught.value.place == "line 6, column 14 (relationships[1].category)"
    assert "unknown feedback category 'speeed'" in caught.value.problem


def test_json_errors_name_the_path(tmp_path, patrol):
    data = json.loads(json.dumps(read_document(PATROL, "scenario").data))
    data["components"][1]["values"] = [0.1, "x"]
    path = tmp_path / "s.json"
    path.write_text(json.dumps(data))
    with pytest.raises(InputError, match="mixes numbers") as caught:
        load_scenario(path)
    assert caught.value.place == "components[1].values"


def test_a_key_given_twice_is_refused(tmp_path):
    error = located(
        tmp_path / "s.yaml",
        SCENARIO_TEXT.replace("name: patrol", "name: patrol\nname: x"),
        load_scenario,
    )
    assert "the key 'name' is given twice" in error.problem
    error = located(tmp_path / "s.json", '{"kind": "scenario", "kind": "x"}', load_scenario)
    assert "given twice" in error.problem


def test_a_base_over_other_components_is_refused(tmp_path, patrol):
    path = tmp_path / "fb.yaml"
    path.write_text(
        "kind: feedback-base\nschema_version: 1\ncomponents: [speed, padding]\nrelationships: []\n"
    )
    with pytest.raises(InputError, match="written over components speed, padding"):
        load_feedback_base(path, patrol)


def test_atomic_write_replaces_whole_and_leaves_no_temporary(tmp_path):
    path = tmp_path / "out.json"
    path.write_text("old")
    write_atomic(path, "new\n")
    assert path.read_text() == "new\n"
    assert [p.name for p in tmp_path.iterdir()] == ["out.json"]


def test_atomic_write_refuses_a_folder(tmp_path):
    with pytest.raises(InputError, match="is a folder"):
        write_atomic(tmp_path, "x")


def test_relationships_are_quoted_so_yaml_keys_do_not_swallow_them():
    text = dump_text(
        {"r": __import__("trustcli.files.write", fromlist=["Quoted"]).Quoted("<<")}, "yaml"
    )
    assert text == "r: '<<'\n"


@pytest.mark.parametrize("kind", list(KINDS))
def test_every_kind_has_a_json_schema(kind):
    schema = KINDS[kind].model_json_schema(by_alias=True)
    assert schema["properties"]["kind"]["const"] == kind


def test_a_validators_own_words_are_quoted_without_pydantics_prefix(tmp_path):
    """A model validator's ValueError reads as its own sentence: no stray "Value error,"."""
    import pydantic

    from trustcli.errors import InputError
    from trustcli.files.read import Document

    class Scale(pydantic.BaseModel):
        low: int
        high: int

        @pydantic.model_validator(mode="after")
        def ordered(self):
            if self.low >= self.high:
                raise ValueError(f"a scale needs min < max, not {self.low} … {self.high}")
            return self

    document = Document(tmp_path / "s.yaml", {"low": 3, "high": 1})
    with pytest.raises(InputError) as refused:
        document.validate(Scale)
    assert refused.value.problem.startswith("a scale needs min < max, not 3 … 1")
    assert "alue error" not in str(refused.value)


def test_a_stop_during_a_streamed_line_waits_until_it_is_counted(tmp_path):
    # A signal's handler runs at the first bytecode after the line reaches the file; before,
    # it could land between the write and the count, and `trust simulate` said "120 of …
    # runs written" over a file of 121 (seen once under load in CI).
    import signal

    from trustcli.files.write import LineStream
    from trustcli.stopping import sigterm_raises

    class SignalsAfterWriting:
        def __init__(self, handle):
            self.handle = handle

        def write(self, text):
            self.handle.write(text)
            signal.raise_signal(signal.SIGINT)  # its handler runs before this returns

        def __getattr__(self, name):
            return getattr(self.handle, name)

    stream = LineStream(tmp_path / "runs.jsonl")
    stream.write("{}\n")
    stream._handle = SignalsAfterWriting(stream._handle)
    with sigterm_raises(), pytest.raises(KeyboardInterrupt):
        stream.write("{}\n")
    stream.close()
    assert stream.lines == len((tmp_path / "runs.jsonl").read_text().splitlines()) == 2


def stopped_in_a_destructor(sent: str) -> None:
    """Inside `sigterm_raises`: signal `sent` raised by a destructor (its handler runs there,
    where Python cannot raise), then a wait that only the stop sent again interrupts; passes
    when the stop is raised (60 s bounds a failure, never a pass)."""
    import signal
    import threading

    from trustcli.stopping import Terminated, sigterm_raises

    signum = getattr(signal, sent)

    class StopsWhenFreed:
        def __del__(self):
            signal.raise_signal(signum)  # its handler runs before this returns: in here

    expected = Terminated if sent == "SIGTERM" else KeyboardInterrupt
    with sigterm_raises(), pytest.raises(expected):
        StopsWhenFreed()  # freed at once
        threading.Event().wait(60)


@pytest.mark.parametrize("sent", ["SIGTERM", "SIGINT"])
def test_a_stop_that_lands_in_a_destructor_is_raised_after_it(capfd, sent):
    # A handler that runs inside a destructor (pymunk frees a body through a cffi callback)
    # raises where Python only prints "Exception ignored": `trust simulate` ran on after
    # SIGTERM (seen under load). The stop is sent again, and raised in code that can.
    stopped_in_a_destructor(sent)
    assert "Exception ignored" not in capfd.readouterr().err


@pytest.mark.parametrize("sent", ["SIGTERM", "SIGINT"])
def test_a_stop_sent_again_that_lands_in_the_hook_is_sent_once_more(capfd, monkeypatch, sent):
    # The worst timing for the stop sent again: it lands while the hook that sends it still
    # runs (in CI, under load, it landed in threading's wait for a new thread to start, inside
    # the hook, and was lost there). Here the first sending is made to happen at once, in the
    # hook; the stop must be deferred, sent once more, and raised after.
    import _thread
    import signal

    signum = getattr(signal, sent)
    start = _thread.start_new_thread
    calls = []

    def at_once_the_first_time(function, args):
        calls.append(args)
        if len(calls) == 1:
            signal.raise_signal(*args)  # its handler runs here, inside the hook
            return None
        return start(function, args)

    monkeypatch.setattr(_thread, "start_new_thread", at_once_the_first_time)
    stopped_in_a_destructor(sent)
    assert calls == [(signum,), (signum,)]
    assert "Exception ignored" not in capfd.readouterr().err


def test_a_discarded_stream_closed_after_leaves_the_old_file(tmp_path):
    # A stop that lands after a failed write closes the stream the failure discarded: the
    # file stays as it was, and the stream says that none of its lines is there.
    from trustcli.files.write import LineStream

    path = tmp_path / "runs.jsonl"
    path.write_text("old\n")
    stream = LineStream(path)
    stream.write("{}\n")
    stream.discard()
    stream.close()
    assert stream.lines == 0 and path.read_text() == "old\n"
    assert not list(tmp_path.glob(".runs.jsonl.*.tmp"))


def test_replacing_a_file_removes_what_was_drawn_from_other_contents(tmp_path):
    from trustcli.files.write import write_atomic_replacing

    results, drawn, folder = tmp_path / "results.json", tmp_path / "fig1.png", tmp_path / "fig2.png"
    folder.mkdir()  # not a file the tool wrote: left alone
    results.write_text("{}\n")
    drawn.write_text("a picture of {}")
    write_atomic_replacing(results, "{}\n", [drawn, folder])  # the same contents
    assert drawn.exists() and results.read_text() == "{}\n"
    write_atomic_replacing(results, '{"a": 1}\n', [drawn, folder, tmp_path / "fig3.png"])
    assert not drawn.exists() and folder.is_dir() and results.read_text() == '{"a": 1}\n'
    results.unlink()
    drawn.write_text("a picture of what was there")
    write_atomic_replacing(results, '{"a": 1}\n', [drawn])  # nothing to compare with
    assert not drawn.exists() and results.exists()


def test_replacing_a_fifo_is_refused_before_anything_is_removed(tmp_path):
    # A FIFO where the results go is never opened (nor waited on): the write is refused
    # first, and what was drawn beside it stays.
    import os

    from trustcli.files.write import write_atomic_replacing

    results, drawn = tmp_path / "results.json", tmp_path / "fig1.png"
    os.mkfifo(results)
    drawn.write_text("a picture")
    with pytest.raises(InputError, match="not a regular file"):
        write_atomic_replacing(results, "{}\n", [drawn])
    assert drawn.read_text() == "a picture"


@pytest.mark.parametrize(
    ("name", "refused"), [("a.png", False), ("A.SVG", False), ("b.pdf", False), ("c.jpg", True),
                          ("png", True)],
)  # fmt: skip
def test_a_picture_is_named_by_a_format_it_is_drawn_in(name, refused):
    from trustcli.files.preconditions import check_picture
    from trustcli.render.common import figure_format

    if refused:
        with pytest.raises(InputError, match=r"name it \.png, \.svg or \.pdf"):
            check_picture(name)
    else:
        assert check_picture(name).name == name
        assert figure_format(name) == name.split(".")[1].lower()  # what the drawing writes
