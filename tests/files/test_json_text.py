"""`dumps_indented` writes the characters `json.dumps(…, indent=…)` writes, whatever it is
given, and fails where it fails, with the same error."""

from __future__ import annotations

import enum
import json
import math
from collections import OrderedDict
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from trustcli.files.json_text import dumps_indented

ROOT = Path(__file__).resolve().parents[2]

KEYS = st.one_of(
    st.text(max_size=6),
    st.integers(-(10**20), 10**20),
    st.floats(allow_nan=True, allow_infinity=True),
    st.booleans(),
    st.none(),
)
SCALARS = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**30), 10**30),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=8),
)
VALUES = st.recursive(
    SCALARS,
    lambda children: st.one_of(
        st.lists(children, max_size=5),
        st.lists(children, max_size=4).map(tuple),
        st.dictionaries(KEYS, children, max_size=5),
    ),
    max_leaves=40,
)


@settings(max_examples=600, deadline=None)
@given(VALUES, st.integers(0, 3), st.booleans())
def test_the_same_text_as_json_dumps(value, indent, ensure_ascii):
    assert dumps_indented(value, indent, ensure_ascii=ensure_ascii) == json.dumps(
        value, indent=indent, ensure_ascii=ensure_ascii
    )


class Level(enum.IntEnum):
    LOW = 1


class Ratio(float):
    def __repr__(self) -> str:  # the encoders write float.__repr__, not this
        return "a ratio"


@pytest.mark.parametrize(
    "value",
    [
        {"a": [1, 2.5, None], "b": {"c": "é\n\u2028", "d": []}, "e": {}},
        [[], {}, [[]], [{}], ""],
        {"x": (1, (2, 3))},
        {"n": math.nan, "i": -math.inf, 0.5: "float key", 3: "int key", None: 0, True: 1},
        {"level": Level.LOW, "ratio": Ratio(0.25), "f64": np.float64(1 / 3)},
        [Level.LOW, Ratio(2.0), np.float64(-0.0)],
        OrderedDict([("z", 1), ("a", [OrderedDict(b=2)])]),
        "just text",
        5e-324,
    ],
)
def test_subclasses_and_corners(value):
    for indent in (1, 2):
        for ensure_ascii in (True, False):
            assert dumps_indented(value, indent, ensure_ascii=ensure_ascii) == json.dumps(
                value, indent=indent, ensure_ascii=ensure_ascii
            )


@pytest.mark.parametrize(
    "value", [{"a": np.int64(1)}, [object()], {"a": [1, {2, 3}]}, {(1, 2): "tuple key"}]
)
def test_what_json_refuses_is_refused_alike(value):
    with pytest.raises(TypeError) as ours:
        dumps_indented(value, 1)
    with pytest.raises(TypeError) as theirs:
        json.dumps(value, indent=1)
    assert str(ours.value) == str(theirs.value)


def test_a_circular_reference_is_refused():
    inner: list = [1]
    outer = {"a": [inner]}
    inner.append(outer)
    with pytest.raises(ValueError, match="Circular reference detected"):
        dumps_indented(outer, 1)


def test_the_paper_results_file_is_written_as_before():
    text = (ROOT / "docs" / "paper-results.json").read_text(encoding="utf-8")
    assert dumps_indented(json.loads(text), 1) + "\n" == text
