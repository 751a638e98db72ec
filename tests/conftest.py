"""Shared fixtures: the shipped scenario and bases, small hand-made spaces, the real CLI."""

from __future__ import annotations

import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest
from hypothesis import settings

from trustcli.core import (
    BehaviorSpace,
    FeedbackCategory,
    FeedbackVocabulary,
    ModifiableComponent,
    Scenario,
)
from trustcli.files import load_feedback_base, load_scenario

# No per-example deadline: on a loaded 2-core machine a 200 ms deadline fails examples that
# are merely slow, which says nothing about the law being tested.
settings.register_profile("trust", deadline=None)
settings.load_profile("trust")

ROOT = Path(__file__).resolve().parent.parent
PATROL = ROOT / "scenarios" / "patrol.yaml"
EXPERT = ROOT / "casebases" / "expert-feedback.yaml"
NOISY = ROOT / "examples" / "noisy-feedback.yaml"



def pytest_configure(config):
    """Compile the simulator's kernels once, in the controlling process, before
    pytest-xdist starts its workers: they then load the machine code from the cache instead
    of each compiling it (about a minute on a cold cache)."""
    if hasattr(config, "workerinput"):
        return
    from trustcli.sim.engine import compile_kernels

    compile_kernels()

@pytest.fixture(scope="session")
def patrol() -> Scenario:
    return load_scenario(PATROL)


@pytest.fixture(scope="session")
def world():
    """The patrol scenario with its simulated world."""
    from trustcli.sim.world import load_patrol

    return load_patrol(PATROL)


@pytest.fixture(scope="session")
def expert(patrol):
    return load_feedback_base(EXPERT, patrol)


@pytest.fixture(scope="session")
def noisy(patrol):
    return load_feedback_base(NOISY, patrol)


def make_scenario(sizes: list[int], categories: int = 3) -> Scenario:
    """A scenario with components c0, c1, … of the given sizes and categories k0, k1, …"""
    space = BehaviorSpace(
        tuple(
            ModifiableComponent(f"c{i}", tuple(float(v) for v in range(size)))
            for i, size in enumerate(sizes)
        )
    )
    vocabulary = FeedbackVocabulary(
        tuple(FeedbackCategory(f"k{j}", f"do k{j}", (f"k{j} please",)) for j in range(categories))
    )
    return Scenario("test", space, vocabulary)


@dataclass
class Result:
    code: int
    stdout: str
    stderr: str


def trust_executable() -> list[str]:
    """The installed `trust` console script beside this interpreter, else `python -m trustcli`."""
    script = Path(sys.executable).parent / "trust"
    return [str(script)] if script.exists() else [sys.executable, "-m", "trustcli"]


def run_trust(*args: str, cwd: Path | None = None) -> Result:
    """Run the real `trust` entry point in a subprocess."""
    done = subprocess.run(
        [*trust_executable(), *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd or ROOT,
        timeout=120,
    )
    return Result(done.returncode, done.stdout, done.stderr)


@pytest.fixture
def trust():
    return run_trust
