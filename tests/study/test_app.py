"""The web face without a browser: routes over the driver, through Starlette's TestClient."""

from __future__ import annotations

import json

import pytest

pytest.importorskip("starlette", reason="the study extra (starlette) is not installed")

from starlette.testclient import TestClient

from tests.study.conftest import write_study
from trustcli.study.app import MAX_BODY, create_app
from trustcli.study.bots import Bot, HttpFace
from trustcli.study.spec import load_study
from trustcli.study.store import Store

pytestmark = pytest.mark.usefixtures("kernels")


@pytest.fixture
def fast(tmp_path):
    """The pilot played 500 times as fast, so a stream ends in a moment."""
    return load_study(
        write_study(tmp_path, playback={"speed": 500.0, "frame_rate": 20, "review_s": 0})
    )


@pytest.fixture
def client(fast, tmp_path):
    store = Store(tmp_path / "data")
    app = create_app(fast, store, "researcher-secret-token")
    with TestClient(app) as client:
        yield client
    store.close()


def arrive(client, who="P1") -> str:
    response = client.get(f"/?PROLIFIC_PID={who}", follow_redirects=False)
    assert response.status_code == 303
    return response.headers["location"].removeprefix("/s/")


def events(client, token, run, start=None):
    url = f"/api/s/{token}/stream?run={run}" + ("" if start is None else f"&from={start}")
    with client.stream("GET", url) as response:
        assert response.status_code == 200
        assert response.headers["content-type"].startswith("text/event-stream")
        text = "".join(response.iter_text())
    out = []
    for block in text.strip().split("\n\n"):
        lines = dict(line.split(": ", 1) for line in block.splitlines())
        out.append((lines["event"], json.loads(lines["data"])))
    return out


def test_a_participant_arrives_and_reaches_only_their_session(client):
    token = arrive(client)
    assert client.get(f"/s/{token}").status_code == 200
    assert client.get(f"/api/s/{token}").json()["phase"] == "consent"
    assert client.get("/s/" + "x" * 32).status_code == 404
    assert client.get("/api/s/" + "x" * 32).status_code == 404
    # The same browser returns to its session; another one with the same ID does not.
    again = client.get("/?PROLIFIC_PID=P1", follow_redirects=False)
    assert again.headers["location"] == f"/s/{token}"
    client.cookies.clear()
    assert client.get("/?PROLIFIC_PID=P1", follow_redirects=False).status_code == 409
    assert client.get("/?PROLIFIC_PID=bad id!").status_code == 400
    page = client.get("/").text
    assert "invitation" in page


def test_the_stream_plays_the_run_and_a_click_cuts_it(client):
    token = arrive(client)
    client.post(f"/api/s/{token}/consent", json={"agree": True})
    page = client.post(f"/api/s/{token}/begin", json={}).json()
    assert page["phase"] == "practice" and page["run"] == "p0"
    assert "bot" not in page and "condition" not in page
    stream = events(client, token, "p0")
    kind, first = stream[0]
    assert kind == "run" and len(first["objects"]) == 6 and "dangerous" in first["objects"][0]
    frames = [data for kind, data in stream[1:]]
    assert frames[-1]["end"] and frames[0]["t"] == 0.0
    times = [f["t"] for f in frames]
    assert times == sorted(times) and len(frames) >= 3  # 25 s of the run a frame, at 500×
    assert sum(len(f["events"]) for f in frames) == frames[-1]["seen"]
    # A resumed stream starts where it is asked to, with every event up to there.
    later = events(client, token, "p0", start=frames[2]["t"])
    assert later[1][1]["t"] == frames[2]["t"]
    assert later[1][1]["seen"] == frames[2]["seen"] == len(later[1][1]["events"])
    page = client.post(f"/api/s/{token}/watched", json={"run": "p0"}).json()
    assert page["phase"] == "run" and page["run"] == "m0"
    frame = events(client, token, "m0")[2][1]  # inside the run (the last frame is its end)
    page = client.post(
        f"/api/s/{token}/interrupt",
        json={
            "run": "m0",
            "t_s": frame["t"],
            "events_seen": frame["seen"],
            "category": "speed",
            "phrase": "hurry up",
            "text": "too slow",
        },
    ).json()
    assert page.get("phase") == "questionnaire", page
    driver = client.app.state.driver
    run = driver.store.logged(token, "session-event")[-1]
    assert run["event"] == "run" and run["record"]["by"] == "human"
    assert run["record"]["duration_s"] == frame["t"]
    assert run["record"]["interruption"]["feedback"] == {"category": "speed", "phrase": "hurry up"}
    assert run["record"]["events"][-1]["text"] == "too slow"
    assert len(run["record"]["events"]) == frame["seen"] + 1


BAD_POSTS = [
    ("consent", {"agree": "yes"}, 422),
    ("consent", {"agree": True, "extra": 1}, 422),
    ("begin", {}, 409),
    ("interrupt", {"run": "p0", "t_s": 1, "category": "speed"}, 409),
    ("interrupt", {"run": "../x", "t_s": 1, "category": "speed"}, 422),
    ("interrupt", {"run": "m0", "t_s": "NaN", "category": "speed"}, 422),
    ("watched", {"run": "m0"}, 409),
    ("answer", {"form": "final", "answers": {}}, 409),
    ("answer", {"form": "nonsense"}, 422),
]


@pytest.mark.parametrize(("step", "body", "status"), BAD_POSTS)
def test_malformed_or_foreign_posts_get_a_4xx_and_change_nothing(client, step, body, status):
    token = arrive(client)
    before = client.app.state.driver.state(token)
    response = client.post(f"/api/s/{token}/{step}", json=body)
    assert response.status_code == status and "error" in response.json()
    assert client.app.state.driver.state(token) == before


def test_bodies_are_bounded_and_must_be_json(client):
    token = arrive(client)
    before = client.app.state.driver.state(token)
    big = client.post(
        f"/api/s/{token}/consent",
        content=b"{" + b" " * MAX_BODY + b"}",
        headers={"content-type": "application/json"},
    )
    assert big.status_code == 413
    form = client.post(f"/api/s/{token}/consent", data={"agree": "true"})
    assert form.status_code == 415
    broken = client.post(
        f"/api/s/{token}/consent",
        content=b"{not json",
        headers={"content-type": "application/json"},
    )
    assert broken.status_code == 422
    assert client.post(f"/api/s/{'y' * 32}/consent", json={"agree": True}).status_code == 404
    assert client.app.state.driver.state(token) == before


def test_the_researcher_pages_need_the_token(client):
    arrive(client)
    assert client.get("/researcher").status_code == 403
    assert client.get("/api/researcher/sessions?token=wrong").status_code == 403
    assert client.get("/api/researcher/export").status_code == 403
    assert client.post("/api/researcher/bots", json={}).status_code == 403
    listed = client.get(
        "/api/researcher/sessions", headers={"x-researcher-token": "researcher-secret-token"}
    ).json()
    assert [s["participant"] for s in listed["sessions"]] == ["P1"]
    assert client.get("/researcher?token=researcher-secret-token").status_code == 200


def test_bots_take_part_over_http_and_the_export_downloads(client, fast):
    import io
    import zipfile

    secret = {"x-researcher-token": "researcher-secret-token"}
    for k, operator in enumerate(["speed-focused", "detection-focused"]):
        token = client.post(
            "/api/researcher/bots",
            headers=secret,
            json={"participant": f"bot-{k}", "operator": operator},
        ).json()["token"]
        page = Bot(fast, operator, HttpFace(client, token), k).take_part()
        assert page["phase"] == "done" and page["code"] == fast.spec.completion_code
    archive = client.get("/api/researcher/export", headers=secret)
    assert archive.status_code == 200
    names = zipfile.ZipFile(io.BytesIO(archive.content)).namelist()
    assert f"{fast.name}/sessions/bot-0.jsonl" in names and f"{fast.name}/answers.csv" in names
