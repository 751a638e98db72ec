from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tests.conftest import make_scenario
from trustcli.core import BehaviorSpace, ModifiableComponent, mirror, relationship
from trustcli.errors import InputError

INLINE = "speed=1.0,padding=0.5,scan_time=2.0,scan_distance=0.5"


def test_inline_behavior_reads_every_component(patrol):
    b = patrol.space.parse_inline(INLINE)
    assert b.as_dict() == {"speed": 1.0, "padding": 0.5, "scan_time": 2.0, "scan_distance": 0.5}
    assert str(b) == INLINE
    assert patrol.space.parse_inline(str(b)) == b


def test_paper_value_sets(patrol):
    sizes = {c.name: len(c.values) for c in patrol.space.components}
    assert sizes == {"speed": 20, "padding": 20, "scan_time": 10, "scan_distance": 4}
    assert patrol.space.size == 20 * 20 * 10 * 4


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("speed=1.0,padding=0.5,scan_time=2.0", "missing component scan_distance"),
        (INLINE + ",sped=1.0", "unknown component 'sped'"),
        (INLINE.replace("speed=1.0", "speed=1.25"), "1.25 is not one of its values"),
        (INLINE.replace("speed=1.0", "speed=fast"), "'fast' is not a number"),
        (INLINE + ",speed=2.0", "component 'speed' is given twice"),
        ("speed", "is not of the form component=value"),
    ],
)
def test_inline_behavior_errors(patrol, text, message):
    with pytest.raises(InputError, match=message):
        patrol.space.parse_inline(text)


def test_paper_example_relationship():
    space = BehaviorSpace(
        (ModifiableComponent("speed", (1.0, 5.0)), ModifiableComponent("padding", (0.5,)))
    )
    b1 = space.behavior({"speed": 1.0, "padding": 0.5})
    b2 = space.behavior({"speed": 5.0, "padding": 0.5})
    assert relationship(b1, b2) == "<="
    assert relationship(b2, b1) == ">="


def test_named_values_are_ordered_as_listed():
    planner = ModifiableComponent("planner", ("straight", "astar", "rrt"))
    space = BehaviorSpace((planner,))
    assert (
        relationship(space.parse_inline("planner=rrt"), space.parse_inline("planner=astar")) == ">"
    )


@pytest.mark.parametrize(
    ("values", "message"),
    [((), "has no values"), ((1.0, 0.5), "must increase strictly"), ((1.0, "a"), "mixes")],
)
def test_component_value_sets_are_checked(values, message):
    with pytest.raises(InputError, match=message):
        ModifiableComponent("x", values)


SEVEN = make_scenario([3, 5, 2, 4, 3, 2, 6])


@st.composite
def behavior_pairs(draw):
    space = SEVEN.space
    pick = lambda: space.from_indices(
        [draw(st.integers(0, len(c.values) - 1)) for c in space.components]
    )
    return pick(), pick()


@given(behavior_pairs())
def test_relationship_is_the_mirror_of_its_reverse(pair):
    a, b = pair
    assert relationship(b, a) == mirror(relationship(a, b))
    assert len(relationship(a, b)) == 7


@given(behavior_pairs())
def test_relationship_is_all_equal_exactly_for_equal_behaviors(pair):
    a, b = pair
    assert (relationship(a, b) == "=" * 7) == (a == b)
    assert relationship(a, a) == "=" * 7


def test_random_behavior_covers_every_value(patrol):
    rng = np.random.default_rng(1)
    seen = [set() for _ in patrol.space.components]
    for _ in range(2000):
        for i, index in enumerate(patrol.space.random_behavior(rng).indices):
            seen[i].add(index)
    assert [len(s) for s in seen] == [len(c.values) for c in patrol.space.components]
