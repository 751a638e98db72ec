"""The shipped hand-authored bases: complete, not redundant, and what their procedures write."""

from __future__ import annotations

import importlib.util
import itertools
import sys

import numpy as np
import pytest

from tests.conftest import EXPERT, ROOT

RULE_OF_THUMB = ROOT / "casebases" / "rule-of-thumb-feedback.yaml"
CHANGED = {"".join(s) for s in itertools.product("<=>", repeat=4)} - {"===="}


def author_module():
    spec = importlib.util.spec_from_file_location(
        "author_expert", ROOT / "tools" / "author_expert.py"
    )
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("author_expert", module)  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def rule_of_thumb(patrol):
    from trustcli.files import load_feedback_base

    return load_feedback_base(RULE_OF_THUMB, patrol)


@pytest.mark.parametrize("which", ["expert", "rule_of_thumb"])
def test_every_changed_relationship_has_exactly_one_feedback(which, request):
    base = request.getfixturevalue(which)
    assert len(CHANGED) == 80
    assert sorted(fr.relationship for fr in base) == sorted(CHANGED)
    assert all(len(base.with_relationship(r)) == 1 for r in CHANGED)


def test_the_rule_of_thumb_uses_every_category(rule_of_thumb, patrol):
    assert {fr.category for fr in rule_of_thumb} == set(patrol.vocabulary.names)


def test_both_files_are_what_the_procedures_write(tmp_path):
    expert, rule = tmp_path / "expert.yaml", tmp_path / "rule.yaml"
    author_module().main(str(expert), str(rule))
    assert expert.read_bytes() == EXPERT.read_bytes()
    assert rule.read_bytes() == RULE_OF_THUMB.read_bytes()


def test_the_rule_of_thumb_by_example():
    rule = author_module().rule_of_thumb_category
    names = ("speed", "padding", "scan_time", "scan_distance")
    case = lambda r: rule(dict(zip(names, r)))
    assert case("<>><") == "speed"
    assert case(">=<=") == "missed-object"
    assert case("=><<") == "false-negative"
    assert case("==>>") == "false-positive"
    assert case("=<==") == "safety"
    assert case("=>><") == "speed"


def test_the_expert_model_reproduces_the_documented_sweep(world):
    """The closed-form model against docs/simulator.md's figures (base behavior 2 m/s,
    padding 0.5 m, scan 3 s at 0.5 m), within a tenth or 0.1 a run."""
    model = author_module().ExpertModel(world)
    a = np.asarray
    assert model.duration_s(a(2.0), 0.5, 3.0) == pytest.approx(93, rel=0.1)
    assert model.duration_s(a(0.5), 0.5, 3.0) == pytest.approx(293, rel=0.1)
    assert 6 * model.p_missed(a(10.0)) == pytest.approx(1.9, rel=0.15)
    assert 6 * model.p_missed(a(2.0)) < 0.1
    assert 3 * model.p_false_negative(a(0.5), a(0.5)) == pytest.approx(1.9, rel=0.1)
    assert 3 * model.p_false_negative(a(3.0), a(1.0)) == pytest.approx(1.04, rel=0.1)
    assert 3 * model.p_false_positive(a(3.0), a(1.0)) == pytest.approx(0.43, rel=0.15)
    assert model.contacts(a(2.0), a(0.1)) == pytest.approx(2.4, rel=0.1)
    assert model.contacts(a(10.0), a(0.5)) == pytest.approx(2.1, rel=0.1)


def test_relationship_weights_is_the_literal_sum():
    weights = np.random.default_rng(0).random((3, 4, 2))
    module = author_module()
    for r in ("<>=", "=<>", ">>>", "<=<"):
        fast = module.relationship_weights(weights, r)
        for b in itertools.product(range(3), range(4), range(2)):
            literal = sum(
                weights[c]
                for c in itertools.product(range(3), range(4), range(2))
                if all({"<": cj > bj, ">": cj < bj, "=": cj == bj}[s] for s, bj, cj in zip(r, b, c))
            )
            assert fast[b] == pytest.approx(literal)


def test_the_feedback_cases_teach_the_shipped_learned_base(patrol):
    """casebases/patrol-random-feedback.jsonl (tools/feedback_cases.py, `make casebases`) keeps
    every piece of feedback of the Patrol Random sessions: learning from it gives the shipped
    learned base."""
    from trustcli.core.feedback import FeedbackBase
    from trustcli.files import load_feedback_base
    from trustcli.files.load import read_session_logs

    cases = read_session_logs([ROOT / "casebases" / "patrol-random-feedback.jsonl"], patrol)
    learned = FeedbackBase.learned(cases, patrol)
    assert len(cases) == 850
    assert learned == load_feedback_base(ROOT / "casebases" / "learned-feedback.yaml", patrol)


def test_make_casebases_regenerates_the_learned_bases_byte_for_byte(kernels, cli, tmp_path):
    """The Makefile's `casebases` recipe, run in a scratch folder: the Patrol Random case
    base, the learned feedback base and the feedback cases come out as shipped. (The only
    test that runs this 25-case campaign.)"""
    import shutil

    shutil.copytree(ROOT / "scenarios", tmp_path / "scenarios")
    (tmp_path / "build").mkdir()
    out = tmp_path / "casebases"
    out.mkdir()
    done = cli(
        "adapt",
        "--learn",
        "--operator",
        "speed-focused,detection-focused",
        "--cases",
        "25",
        "--seed",
        "2015",
        "--feedback-rate",
        "1.0",
        "--out",
        "casebases/patrol-random.yaml",
        "--log",
        "build/patrol-random-sessions.jsonl",
        "--json",
        cwd=tmp_path,
    )
    assert done.code == 0, done.stderr
    done = cli(
        "learn-feedback",
        "build/patrol-random-sessions.jsonl",
        "--out",
        "casebases/learned-feedback.yaml",
        "--json",
        cwd=tmp_path,
    )
    assert done.code == 0, done.stderr
    spec = importlib.util.spec_from_file_location(
        "feedback_cases", ROOT / "tools" / "feedback_cases.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    module.main(
        str(tmp_path / "build" / "patrol-random-sessions.jsonl"),
        str(out / "patrol-random-feedback.jsonl"),
    )
    for name in ("patrol-random.yaml", "learned-feedback.yaml", "patrol-random-feedback.jsonl"):
        assert (out / name).read_bytes() == (ROOT / "casebases" / name).read_bytes(), name
