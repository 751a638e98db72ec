"""The shipped expert base: complete, not redundant, and what its authoring rule writes."""

from __future__ import annotations

import importlib.util
import itertools

from tests.conftest import EXPERT, ROOT


def author_module():
    spec = importlib.util.spec_from_file_location(
        "author_expert", ROOT / "tools" / "author_expert.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_changed_relationship_has_exactly_one_feedback(expert):
    changed = {"".join(s) for s in itertools.product("<=>", repeat=4)} - {"===="}
    assert len(changed) == 80
    assert sorted(fr.relationship for fr in expert) == sorted(changed)
    assert all(len(expert.with_relationship(r)) == 1 for r in changed)


def test_every_category_is_used(expert, patrol):
    assert {fr.category for fr in expert} == set(patrol.vocabulary.names)


def test_the_file_is_what_the_rule_writes(tmp_path):
    out = tmp_path / "expert.yaml"
    author_module().main(str(out))
    assert out.read_bytes() == EXPERT.read_bytes()


def test_the_rule_of_thumb_by_example():
    rule = author_module().expert_category
    names = ("speed", "padding", "scan_time", "scan_distance")
    case = lambda r: rule(dict(zip(names, r)))
    assert case("<>><") == "speed"
    assert case(">=<=") == "missed-object"
    assert case("=><<") == "false-negative"
    assert case("==>>") == "false-positive"
    assert case("=<==") == "safety"
    assert case("=>><") == "speed"
