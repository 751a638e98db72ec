"""Every error is one line: a string echoed back cannot forge a line or style the terminal."""

from __future__ import annotations

import pytest

from trustcli.cli import main
from trustcli.errors import one_line

FORGED = "speed=1.0,padding=0.5\nerror: forged"


@pytest.mark.parametrize(
    "args",
    [
        ["explain", "-f", "casebases/expert-feedback.yaml", "--from", FORGED, "--to", "speed=2.0"],
        ["explain", "-f", "\x1b[31mred\u2028x.yaml", "--from", "a", "--to", "b"],
        ["simulate", "-b", "speed=1.0\u0085error: forged", "--operator", "speed-focused"],
        ["schema", "run\rerror: forged"],
    ],
)
def test_a_quoted_string_stays_on_the_one_error_line(capsys, args):
    with pytest.raises(SystemExit) as done:
        main(args)
    assert done.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("error: ")
    line = err.rstrip("\n")
    assert line.isprintable(), repr(line)  # no control, format or line-separator character
    assert "\x1b" not in line and "\u2028" not in line and "\u0085" not in line


def test_one_line_keeps_what_is_printable_and_escapes_the_rest():
    assert one_line("café – ok") == "café – ok"
    assert one_line("a\tb\u202ec\x85") == "a\\tb\\u202ec\\x85"


@pytest.mark.parametrize(
    ("option", "says"),
    [
        (["--tau-t", "1e9"], "τ_T = 1e+09 cannot be reached within 200 commands"),
        (["--tau-u", "-50", "--max-commands", "40"], "τ_U = -50 cannot be reached within 40"),
    ],
)
def test_learning_with_a_threshold_out_of_reach_is_refused_up_front(capsys, tmp_path, option, says):
    out = tmp_path / "cases.yaml"
    with pytest.raises(SystemExit) as done:
        main(["adapt", "--learn", "--operator", "speed-focused", "--out", str(out), *option])
    err = capsys.readouterr().err
    assert done.value.code == 2 and says in err and not out.exists()
