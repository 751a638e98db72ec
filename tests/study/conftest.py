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


class Clock:
    """A wall clock the test moves by hand [s]: the driver's review window and minutes."""

    def __init__(self, now: float = 1.8e9):
        self.now = now

    def __call__(self) -> float:
        return self.now

    def advance(self, seconds: float) -> None:
        self.now += seconds


def stream_to(driver, token: str, run: str, upto_s: float | None = None) -> dict:
    """What the server's stream does for a page, without the wait: run `run`'s frames up to
    the one at `upto_s` (default: its end) marked streamed. The last frame sent."""
    live = driver.live(token)
    for frame in live.frames(0.0, driver.streams.step_s):
        driver.streams.streaming(token, run, frame["t"], frame["end"])
        if upto_s is not None and frame["t"] >= round(upto_s, 3) - 5e-4:
            return frame
    return frame


def watch(driver, token: str, run: str) -> None:
    """A person watching run `run` to its end and through the review at the goal."""
    stream_to(driver, token, run)
    driver.clock.advance(driver.study.spec.playback.review_s)
    driver.watched(token, run)


def click(driver, token: str, run: str, t_s: float, *args, **kwargs) -> float:
    """A person clicking at the frame streamed at `t_s` (the first frame at or after it);
    the frame's time."""
    frame = stream_to(driver, token, run, t_s)
    driver.interrupt(token, run, frame["t"], *args, **kwargs)
    return frame["t"]


@pytest.fixture
def driver(study, tmp_path):
    from trustcli.study.driver import Driver
    from trustcli.study.store import Store

    store = Store(tmp_path / "data")
    yield Driver(study, store, clock=Clock())
    store.close()
