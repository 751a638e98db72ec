"""Every loader, fed structural mutations of a valid file, accepts it or raises InputError:
never another exception, whatever the mutation (a field dropped, a value replaced by any
JSON-like value, a list emptied or nested), written as YAML or as JSON."""

from __future__ import annotations

import contextlib
import copy
import functools
import json
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.conftest import EXPERT, PATROL, ROOT
from trustcli.errors import InputError
from trustcli.files.load import (
    load_behavior,
    load_case_base,
    load_evaluated_pairs,
    load_feedback_base,
    load_pairs,
    load_scenario,
    read_session_logs,
)
from trustcli.sim.world import load_patrol

SCENARIO = load_scenario(PATROL)

leaves = (
    st.none()
    | st.booleans()
    | st.integers(min_value=-(10**30), max_value=10**30)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=12)
    | st.sampled_from(["<", "=<>", "speed", "kind", "1.0", "speed=1.0", "-1"])
)
values = st.recursive(
    leaves,
    lambda inner: (
        st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=6), inner, max_size=3)
    ),
    max_leaves=8,
)


def paths(data, prefix=()):
    """Every place in `data`: (path, value)."""
    yield prefix, data
    if isinstance(data, dict):
        for k, v in data.items():
            yield from paths(v, (*prefix, k))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            yield from paths(v, (*prefix, i))


def mutate(data, draw):
    places = list(paths(data))
    where, _ = places[draw(st.integers(0, len(places) - 1))]
    how = draw(st.sampled_from(["replace", "drop", "empty", "nest", "duplicate"]))
    if not where:
        return draw(values) if how == "replace" else data
    parent = data
    for step in where[:-1]:
        parent = parent[step]
    key = where[-1]
    if how == "replace":
        parent[key] = draw(values)
    elif how == "drop":
        del parent[key]
    elif how == "empty":
        parent[key] = [] if isinstance(parent[key], list) else {}
    elif how == "nest":
        parent[key] = [parent[key]]
    elif isinstance(parent, list):
        parent.append(parent[key])
    return data


def dump(data, suffix: str) -> str:
    if suffix == ".json":
        return json.dumps(data, allow_nan=True)
    return yaml.safe_dump(data, allow_unicode=True)


LOADERS = {
    "scenario": (PATROL, lambda p: load_scenario(p)),
    "patrol": (PATROL, lambda p: load_patrol(p)),
    "behavior": (
        None,
        lambda p: load_behavior(str(p), SCENARIO),
    ),
    "feedback-base": (EXPERT, lambda p: load_feedback_base(p, SCENARIO)),
    "behavior-pairs": (ROOT / "examples" / "adaptations.yaml", lambda p: load_pairs(p, SCENARIO)),
    "case-base": (ROOT / "casebases" / "patrol-random.yaml", lambda p: load_case_base(p, SCENARIO)),
    "evaluated-pairs": (
        ROOT / "examples" / "evaluated.yaml",
        lambda p: load_evaluated_pairs(p, SCENARIO),
    ),
    "experiment": (ROOT / "scenarios" / "quick.yaml", None),
}
BEHAVIOR = {
    "kind": "behavior",
    "schema_version": 1,
    "values": {"speed": 1.0, "padding": 0.5, "scan_time": 2.0, "scan_distance": 0.5},
}


def original(kind: str):
    """A fresh copy of the valid data of `kind`, for an example to mutate."""
    return copy.deepcopy(_original(kind))


@functools.cache
def _original(kind: str):
    """The valid data of `kind`, parsed once per process: an example mutates a copy of it
    (PyYAML's pure-Python parse of the case base alone takes some 80 ms, which each of a
    test's examples would otherwise spend again on the same file)."""
    source = LOADERS[kind][0]
    if source is None:
        return json.loads(json.dumps(BEHAVIOR))
    data = yaml.safe_load(Path(source).read_text())
    if kind == "experiment":  # its files relative to the shipped folder, wherever it is copied
        for field in ("scenario", "case_base"):
            data[field] = str((ROOT / "scenarios" / data[field]).resolve())
        data["feedback_bases"] = {
            k: str((ROOT / "scenarios" / v).resolve()) for k, v in data["feedback_bases"].items()
        }
    if kind == "case-base":
        data["cases"] = data["cases"][:3]  # small, so each example stays fast
    return data


def load(kind: str, path: Path):
    if kind == "experiment":
        from trustcli.evaluation.experiment import load_experiment

        return load_experiment(path)
    return LOADERS[kind][1](path)


#: The kinds whose loading builds the simulated world (its planner runs compiled kernels).
SIMULATED = {"patrol", "experiment"}


@pytest.mark.parametrize("suffix", [".yaml", ".json"])
@pytest.mark.parametrize(
    "kind",
    [pytest.param(k, marks=pytest.mark.simulated) if k in SIMULATED else k for k in LOADERS],
)
@settings(max_examples=25, deadline=None, suppress_health_check=list(HealthCheck))
@given(data=st.data())
def test_every_loader_accepts_or_raises_input_error(tmp_path, kind, suffix, data):
    mutated = original(kind)
    for _ in range(data.draw(st.integers(1, 3))):
        mutated = mutate(mutated, data.draw)
    path = tmp_path / f"file{suffix}"
    path.write_text(dump(mutated, suffix))
    with contextlib.suppress(InputError):
        load(kind, path)


@settings(max_examples=60, deadline=None, suppress_health_check=list(HealthCheck))
@given(data=st.data())
def test_session_logs_accept_or_raise_input_error(tmp_path, data):
    events = [
        {"kind": "session-event", "schema_version": 1, "session": 0, "event": "session-start"},
        {
            "kind": "session-event",
            "schema_version": 1,
            "session": 0,
            "event": "run",
            "feedback_given": True,
            "record": {
                "behavior": dict(BEHAVIOR["values"]),
                "interruption": {"feedback": {"category": "speed", "phrase": "speed up"}},
            },
        },
        {
            "kind": "session-event",
            "schema_version": 1,
            "session": 0,
            "event": "session-end",
            "final": dict(BEHAVIOR["values"], speed=5.0),
        },
    ]
    k = data.draw(st.integers(0, 2))
    events[k] = mutate(events[k], data.draw)
    path = tmp_path / "log.jsonl"
    path.write_text("".join(json.dumps(e, allow_nan=True) + "\n" for e in events))
    with contextlib.suppress(InputError):
        read_session_logs([path], SCENARIO)


# -- YAML aliases (issue 22): the cost walk counts what loading builds, and bounds it

anchors = st.sampled_from(["a", "b", "c"])


@st.composite
def aliased(draw, depth=0):
    """YAML text of nested collections where any item may be anchored or an alias."""
    if depth > 3 or draw(st.booleans()):
        return draw(st.sampled_from(["x", "1", "'s'", "*a", "*b", "*c"]))
    items = draw(st.lists(aliased(depth + 1), max_size=4))
    anchor = f"&{draw(anchors)} " if draw(st.booleans()) else ""
    if draw(st.booleans()):
        return f"{anchor}[{', '.join(items)}]"
    return anchor + "{" + ", ".join(f"k{i}: {v}" for i, v in enumerate(items)) + "}"


def expanded_size(value) -> int:
    """The items of `value` once every alias is copied out: what validation walks."""
    if isinstance(value, dict):
        return 1 + sum(1 + expanded_size(v) for v in value.values())
    if isinstance(value, list):
        return 1 + sum(expanded_size(v) for v in value)
    return 1


@settings(max_examples=300, deadline=None)
@given(text=aliased())
def test_the_cost_walk_counts_exactly_what_aliases_expand_to(text):
    """For every document PyYAML composes, the walk's expanded count is the size of what it
    builds with each alias copied out; a document the walk refuses is one PyYAML cannot
    build (an alias inside itself) or whose aliases add more than the allowance."""
    from trustcli.files import read

    document = f"v: {text}\n"
    try:
        data = yaml.load(document, Loader=read._Loader)
    except (yaml.YAMLError, RecursionError, ValueError):
        data = None
    try:
        written, expanded = read._check_yaml_cost(document, "t.yaml", read.memory_budget())
    except InputError as error:
        assert "alias" in error.problem, error
        return
    if data is not None:
        assert expanded == expanded_size(data)
        assert written <= expanded


def test_the_cost_walk_refuses_what_the_old_cap_let_through():
    """A bomb under the old 20 M cap (issue 22's 19.5 M): refused at its largest alias."""
    from trustcli.files import read

    lines = ["a0: &a0 [x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 5)}]" for i in range(1, 10)]
    text = "\n".join(lines) + "\n"
    with pytest.raises(InputError, match="an alias bomb") as refused:
        read._check_yaml_cost(text, "b.yaml", read.memory_budget())
    assert refused.value.place == "line 10, column 10"  # its first *a8
