"""`trust study` through the real entry point: pilot → export → learn-feedback, score,
replay; and every bad input one line with exit code 2.

The commands run in this process (`trustcli.cli.main`, `run_cli`), except `serve`,
which is a server process, and the one that hides the study extra from its interpreter."""

from __future__ import annotations

import csv
import json
import signal
import socket

import pytest

from tests.conftest import once, run_cli
from tests.study.conftest import STUDY, write_study

pytest.importorskip("starlette", reason="the study extra (starlette) is not installed")

pytestmark = pytest.mark.usefixtures("kernels")


@pytest.fixture(scope="session")
def piloted(kernels, tmp_path_factory):
    """Four bots through the shipped pilot, exported (once per test run)."""

    def make(folder):
        data, out = folder / "data", folder / "export"
        done = run_cli("study", "pilot", STUDY, "--bots", "4", "--data", data, "--json")
        assert done.code == 0, done.stderr
        (folder / "pilot.json").write_text(done.stdout)
        done_export = run_cli("study", "export", data, "--out", out)
        assert done_export.code == 0, done_export.stderr

    folder = once(tmp_path_factory, "pilot", make)
    return json.loads((folder / "pilot.json").read_text()), folder / "data", folder / "export"


def test_the_pilot_runs_every_bot_to_the_end(piloted):
    rows, _, _ = piloted
    assert [r["participant"] for r in rows] == ["bot-0", "bot-1", "bot-2", "bot-3"]
    assert all(r["end"] in ("trustworthy", "gave-up", "length") for r in rows)
    assert len({r["condition"] for r in rows}) == 4  # balanced over the four


def test_the_export_is_in_the_projects_own_kinds(piloted, tmp_path):
    from trustcli.files.schemas import RunRecord, SessionEvent

    _, _, out = piloted
    logs = sorted((out / "sessions").glob("*.jsonl"))
    assert len(logs) == 4
    for log in logs:
        for line in log.read_text().splitlines():
            SessionEvent.model_validate_json(line)
    for runs in (out / "runs").glob("*.jsonl"):
        for line in runs.read_text().splitlines():
            assert RunRecord.model_validate_json(line).by == "bot"
    learned = tmp_path / "learned.yaml"
    done = run_cli("learn-feedback", *logs, "--out", learned)
    assert done.code == 0, done.stderr
    assert "relationships:" in learned.read_text()
    with open(out / "answers.csv") as f:
        rows = list(csv.DictReader(f))
    assert {"trust_percent", "jian_01", "agree"} <= {r["item"] for r in rows}


def test_score_reports_the_papers_metrics_per_condition(piloted):
    _, data, _ = piloted
    done = run_cli("study", "score", data, "--json")
    assert done.code == 0, done.stderr
    results = json.loads(done.stdout)
    assert results and all(
        0 <= r["most_common"] <= r["matched_one"] <= 1 for r in results if r["explanations"]
    )
    assert all(r["mean_rank"] >= 1 for r in results if r["explanations"])
    table = run_cli("study", "score", data, env={"COLUMNS": "120"})  # the same, for people
    assert table.code == 0, table.stderr
    for r in results:
        assert r["condition"] in table.stdout
    assert "Most Common" in table.stdout and "Mean Rank" in table.stdout


def test_replay_reproduces_every_session_exactly(piloted):
    _, _, out = piloted
    for log in sorted((out / "sessions").glob("*.jsonl")):
        done = run_cli("study", "replay", log, "--study", STUDY)
        assert done.code == 0, done.stdout + done.stderr
        assert "reproduced exactly" in done.stdout


def test_replay_notices_a_changed_log(piloted, tmp_path):
    _, _, out = piloted
    log = sorted((out / "sessions").glob("*.jsonl"))[0]
    lines = [json.loads(line) for line in log.read_text().splitlines()]
    run = next(e for e in lines if e["event"] == "run")
    run["trust"] += 1
    changed = tmp_path / "changed.jsonl"
    changed.write_text("".join(json.dumps(e) + "\n" for e in lines))
    done = run_cli("study", "replay", changed, "--study", STUDY)
    assert done.code == 1 and "trust differ" in done.stdout


BAD_STUDIES = [
    (
        {
            "conditions": [
                {
                    "name": "a",
                    "explanations": True,
                    "case_base": "nope.yaml",
                    "feedback_base": "nope.yaml",
                }
            ]
        },
        "no such file 'nope.yaml'",
    ),
    ({"conditions": [{"name": "a", "explanations": True}]}, "missing field 'case_base'"),
    ({"questionnaires": {"final": [{"template": "jian-13"}]}}, "unknown questionnaire template"),
    ({"questionnaires": {"final": [{"id": "q", "type": "slider", "text": "?"}]}}, "type"),
    ({"trustworthy": -1}, "τ_U < 0 < τ_T"),
]


@pytest.mark.parametrize(("change", "message"), BAD_STUDIES)
def test_a_bad_study_file_is_one_line_and_exit_2(tmp_path, change, message):
    path = write_study(tmp_path, **change)
    done = run_cli("study", "pilot", path, "--bots", "1", "--data", tmp_path / "d")
    assert done.code == 2 and message in done.stderr, done.stderr
    assert len(done.stderr.strip().splitlines()) == 1 and "Traceback" not in done.stderr
    assert not (tmp_path / "d").exists()


def test_an_unknown_selector_is_refused(tmp_path):
    import yaml

    path = write_study(tmp_path)
    data = yaml.safe_load(path.read_text())
    data["conditions"][0]["selector"] = "loudest"
    path.write_text(yaml.safe_dump(data))
    done = run_cli("study", "pilot", path, "--bots", "1", "--data", tmp_path / "d")
    assert done.code == 2 and "unknown selector 'loudest'" in done.stderr


def test_a_port_in_use_is_one_line_and_exit_2(tmp_path):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen(1)
        port = taken.getsockname()[1]
        done = run_cli("study", "serve", STUDY, "--data", tmp_path / "d", "--port", str(port))
    assert done.code == 2 and f"cannot listen on 127.0.0.1:{port}" in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1


def test_export_and_score_need_a_study_folder(tmp_path):
    for args in (("export", tmp_path, "--out", tmp_path / "o"), ("score", tmp_path)):
        done = run_cli("study", *args)
        assert done.code == 2 and "no study data here" in done.stderr


def test_serve_prints_its_links_and_serves(tmp_path):
    import subprocess
    import urllib.request

    from tests.conftest import trust_executable

    server = subprocess.Popen(
        [
            *trust_executable(),
            "study",
            "serve",
            str(STUDY),
            "--data",
            str(tmp_path / "d"),
            "--port",
            "0",
            "--token",
            "t" * 24,
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        participants = server.stdout.readline()
        researcher = server.stdout.readline()
        assert "/?PROLIFIC_PID={{%PROLIFIC_PID%}}" in participants
        assert researcher.endswith("t" * 24 + "\n")
        base = participants.split(" at ")[1].split("/?")[0]
        with urllib.request.urlopen(f"{base}/?PROLIFIC_PID=P1", timeout=300) as response:
            assert response.url.startswith(f"{base}/s/") and b"session.js" in response.read()
            api = response.url.replace("/s/", "/api/s/")
        for step, body in (("consent", b'{"agree": true}'), ("begin", b"{}")):
            request = urllib.request.Request(
                f"{api}/{step}", body, {"content-type": "application/json"}
            )
            urllib.request.urlopen(request, timeout=300).close()
        # A page watching its practice patrol when the server is asked to stop (SIGTERM):
        # the stream says so and ends, and the server exits (within STOP_WITHIN_S = 2 s,
        # uvicorn's graceful timeout; not timed here, the machine may be loaded).
        stream = urllib.request.urlopen(f"{api}/stream?run=p0&from=0", timeout=300)
        assert stream.readline() == b"event: run\n"
        server.terminate()
        lines = [line.decode().strip() for line in stream]
        assert "event: closing" in lines
        assert "restarting" in lines[lines.index("event: closing") + 1]
        # uvicorn raises the signal again once it has shut down: the usual exit for SIGTERM.
        assert server.wait(300) in (0, -signal.SIGTERM)
    finally:
        server.terminate()
        server.wait(300)


def test_a_data_folder_belongs_to_one_version_of_a_study(tmp_path):
    done = run_cli("study", "pilot", STUDY, "--bots", "1", "--data", tmp_path / "d")
    assert done.code == 0, done.stderr
    changed = write_study(tmp_path, completion_code="OTHER")
    done = run_cli("study", "pilot", changed, "--bots", "1", "--data", tmp_path / "d")
    assert done.code == 2 and "another version of study 'patrol-pilot'" in done.stderr


def test_without_the_extra_serve_names_it(tmp_path):
    import subprocess
    import sys

    code = (
        "import sys; sys.modules['starlette'] = None; from trustcli.cli import main;"
        f" main(['study', 'serve', {str(STUDY)!r}, '--data', {str(tmp_path / 'd')!r}])"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    # the extra's own requirements (trustcli is not on PyPI), and the clone's editable form
    assert "needs the 'study' extra (starlette is missing): pip install 'starlette" in done.stderr
    assert "pip install -e '.[study]'" in done.stderr
