"""Inputs that once crashed a loader (issue 22) now get one located line and exit 2."""

from __future__ import annotations

import copy
import json

import pytest

from tests.conftest import ROOT
from tests.sim.test_session import SESSION_LOG
from trustcli.cli import main

EXPERT = "casebases/expert-feedback.yaml"


def run(capsys, *args) -> tuple[int, str]:
    with pytest.raises(SystemExit) as done:
        main([str(a) for a in args])
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    return done.value.code, err


@pytest.mark.parametrize(
    ("text", "says"),
    [
        ("kind: feedback-base\nschema_version: 1\ncomponents: !!map [1]\n", "line 3, column 13"),
        ("kind: feedback-base\nschema_version: 1\nscenario: !!bool maybe\n", "'maybe' as !!bool"),
        ('kind: !!float ""\nschema_version: 1\n', "'' as !!float"),
        ("kind: feedback-base\nschema_version: !!int 1.5\n", "'1.5' as !!int"),
    ],
)
def test_a_tag_its_value_does_not_fit_is_located(capsys, tmp_path, text, says):
    path = tmp_path / "base.yaml"
    path.write_text(text)
    code, err = run(capsys, "explain", "-f", path, "--from", "speed=1.0", "--to", "speed=2.0")
    assert code == 2 and says in err and str(path) in err


def test_a_name_too_long_to_look_up_is_one_line(capsys, tmp_path):
    long = tmp_path / ("x" * 300 + ".yaml")
    code, err = run(capsys, "explain", "-f", long, "--from", "a", "--to", "b")
    assert code == 2 and "cannot be read (File name too long)" in err
    code, err = run(capsys, "explain", "-f", EXPERT, "--from", "a", "--to", "b", "-o", long)
    assert code == 2 and "cannot be written (File name too long)" in err


def test_a_session_log_whose_phrase_is_not_text_is_located(capsys, tmp_path):
    log = copy.deepcopy(SESSION_LOG)
    given = next(e for e in log if e.get("event") == "run" and e.get("feedback_given"))
    given["record"]["interruption"]["feedback"]["phrase"] = ["speed", "up"]
    path = tmp_path / "log.jsonl"
    path.write_text("".join(json.dumps(e) + "\n" for e in log))
    code, err = run(capsys, "learn-feedback", path, "--out", tmp_path / "fb.yaml")
    assert code == 2 and "record.interruption.feedback.phrase" in err and "line" in err
    assert not (tmp_path / "fb.yaml").exists()


def test_an_output_that_is_an_input_by_another_name_is_refused(capsys, tmp_path):
    base = tmp_path / "base.yaml"
    base.write_text((ROOT / EXPERT).read_text())
    other = tmp_path / "other-name.yaml"
    other.hardlink_to(base)
    before = base.read_bytes()
    code, err = run(
        capsys, "explain", "-f", base, "--from", "speed=1.0", "--to", "speed=2.0", "-o", other
    )
    assert code == 2 and "would replace the input" in err
    assert base.read_bytes() == before


def test_a_control_character_is_located_and_yamls_message_folded(capsys, tmp_path):
    path = tmp_path / "base.yaml"
    path.write_text('kind: feedback-base\nschema_version: 1\nx: "a\x07b"\n')
    code, err = run(capsys, "explain", "-f", path, "--from", "a", "--to", "b")
    assert code == 2 and "line 3, column 6" in err and "#x0007" in err and "\\n" not in err
