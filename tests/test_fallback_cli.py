"""`trust explain --fallback nearest`: an R the base never saw is explained from its nearest."""

from __future__ import annotations

import json

from tests.conftest import ROOT

LEARNED = ROOT / "casebases" / "learned-feedback.yaml"
FROM = "speed=1.0,padding=0.5,scan_time=2.0,scan_distance=0.5"
TO = "speed=2.0,padding=0.5,scan_time=2.0,scan_distance=0.5"  # '<===', never learned


def test_the_nearest_fallback_explains_an_unseen_relationship(cli):
    args = ("explain", "-f", LEARNED, "--from", FROM, "--to", TO, "--json")
    plain = json.loads(cli(*args).stdout)
    assert plain["relationship"] == "<===" and plain["sentence"] is None
    done = cli(*args, "--fallback", "nearest")
    assert done.code == 0, done.stderr
    record = json.loads(done.stdout)
    assert record["sentence"].startswith("I adapted my behavior") and record["candidates"]


def test_an_unknown_fallback_is_one_line(cli):
    done = cli("explain", "-f", LEARNED, "--from", FROM, "--to", TO, "--fallback", "closest")
    assert done.code == 2 and len(done.stderr.strip().splitlines()) == 1
    assert "unknown fallback 'closest'" in done.stderr and "Traceback" not in done.stderr
