"""Study fixtures: the shipped pilot study, variants of it written to a temporary folder, a
driver over a fresh data folder."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from tests.conftest import ROOT

STUDY = ROOT / "scenarios" / "study.yaml"


def write_study(folder: Path, **changes) -> Path:
    """The shipped study with `changes` to its top-level fields, its paths made absolute."""
    data = yaml.safe_load(STUDY.read_text())
    here = STUDY.parent
    data["scenario"] = str((here / data["scenario"]).resolve())
    for c in data["conditions"]:
        c["case_base"] = str((here / c["case_base"]).resolve())
        c["feedback_base"] = str((here / c["feedback_base"]).resolve())
    for key, value in changes.items():
        if isinstance(value, dict) and isinstance(data.get(key), dict):
            data[key] = {**data[key], **value}
        else:
            data[key] = value
    path = folder / "study.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


@pytest.fixture(scope="session")
def study():
    from trustcli.study.spec import load_study

    return load_study(STUDY)


@pytest.fixture(scope="session")
def long_study(tmp_path_factory):
    """The pilot with room for a whole trust-guided session (no length limit)."""
    from trustcli.study.spec import load_study

    folder = tmp_path_factory.mktemp("long")
    return load_study(
        write_study(folder, length={"commands": 1000, "minutes": 600, "max_behaviors": 30})
    )


@pytest.fixture
def driver(study, tmp_path):
    from trustcli.study.driver import Driver
    from trustcli.study.store import Store

    store = Store(tmp_path / "data")
    yield Driver(study, store)
    store.close()
