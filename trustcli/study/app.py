"""The web face of a study: thin Starlette routes over the session driver.

Participants arrive with their ID in the URL (`/?PID=…`), get a session with an unguessable
token and reach only `/s/<token>`; the page asks the driver what to show (`GET /api/s/<t>`),
streams the current run (server-sent events, at the study's playback speed, from where the
page was) and posts each step. Every POST body is bounded and parsed into a model; a step the
session is not waiting for is a 409 and changes nothing. The researcher's page and its API
sit behind a token printed when the server starts.
"""

from __future__ import annotations

import asyncio
import collections
import io
import json
import re
import secrets
import threading
import time
from importlib import resources
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

try:
    from starlette.applications import Starlette
    from starlette.concurrency import run_in_threadpool
    from starlette.middleware import Middleware
    from starlette.requests import Request
    from starlette.responses import (
        FileResponse,
        HTMLResponse,
        JSONResponse,
        RedirectResponse,
        Response,
        StreamingResponse,
    )
    from starlette.routing import Mount, Route
    from starlette.staticfiles import StaticFiles
except ImportError as error:  # pragma: no cover - the message is the point
    from trustcli.errors import missing_extra

    raise missing_extra("study", error.name) from None

from trustcli.study.driver import Driver
from trustcli.study.phases import StepError
from trustcli.study.spec import Study
from trustcli.study.store import Full, Store

#: The largest POST body accepted [bytes]; a final questionnaire's free text fits easily.
MAX_BODY = 64 * 1024
PARTICIPANT = re.compile(r"^[A-Za-z0-9_\-.]{1,64}$")
TOKEN = re.compile(r"^[A-Za-z0-9_\-]{20,64}$")
STATIC = resources.files("trustcli.study") / "static"
#: The server saves where a stream has got to this often [s of wall time]: what a restart
#: may lose of it (the page then replays that much). Each save rewrites the session's row,
#: so more often costs every session's clicks their latency under load.
SAVE_EVERY_S = 2.0
#: A stream lives at most this long past its run's remaining frames [s of wall time]: a
#: page that stopped reading is let go.
STREAM_SLACK_S = 30.0
#: The window `limits.new_per_address` counts new sessions in [s].
RATE_WINDOW_S = 3600.0
#: A request's body must arrive within this [s]: a client that sends slowly is let go.
BODY_TIMEOUT_S = 10.0
#: Recruitment platforms' ID placeholders ({{%PROLIFIC_PID%}}, ${ID}, %ID%): never an ID.
PLACEHOLDER = re.compile(r"[{}%$]")
FULL = (
    "<p>This study is full: it has all the participants it needs. Thank you for your"
    " interest. Please return the study on your recruitment platform.</p>"
)
#: Sent with every response: nothing but the study's own scripts and styles, no framing, no
#: guessing of content types, and no page address (it holds the token) to other sites.
SECURITY_HEADERS = {
    "content-security-policy": "default-src 'self'; img-src 'self' data:; object-src 'none';"
    " base-uri 'none'; form-action 'self'; frame-ancestors 'none'",
    "x-frame-options": "DENY",
    "x-content-type-options": "nosniff",
    "referrer-policy": "no-referrer",
    "cross-origin-opener-policy": "same-origin",
}
CLOSING = "The study's server is restarting. This page carries on by itself when it is back."
REPLACED = "This session is open in another window or tab. Carry on there, or reload here."


class _Body(BaseModel):
    # Strict: "yes" is not a bool, "3" not a number; a page sends exactly these types.
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)


class ConsentBody(_Body):
    agree: bool


class BeginBody(_Body):
    pass


RunId = Field(pattern=r"^[pm][0-9]{1,4}$")


class InterruptBody(_Body):
    run: str = RunId
    t_s: float = Field(ge=0, le=1e6, allow_inf_nan=False)
    events_seen: int | None = Field(None, ge=0, le=100_000)
    category: str = Field(max_length=64)
    phrase: str | None = Field(None, max_length=200)
    text: str | None = Field(None, max_length=1000)


class WatchedBody(_Body):
    run: str = RunId


Answer = int | float | str | None


class AnswerBody(_Body):
    form: Literal["per_run", "adaptation", "final"]
    answers: dict[str, Answer] = Field(default_factory=dict, max_length=200)
    agree: bool | None = None
    would_say: str | None = Field(None, max_length=64)


class BotBody(_Body):
    participant: str = Field(pattern=PARTICIPANT.pattern)
    operator: str = Field(max_length=64)


def _error(status: int, message: str) -> JSONResponse:
    return JSONResponse({"error": message}, status_code=status)


async def _body(request: Request, model: type[_Body]) -> _Body | JSONResponse:
    """The request's JSON body as `model`, or the 4xx to answer with."""
    if request.headers.get("content-type", "").split(";")[0].strip() != "application/json":
        return _error(415, "send application/json")
    declared = request.headers.get("content-length")
    if declared is not None and (not declared.isdigit() or int(declared) > MAX_BODY):
        return _error(413, f"a body is at most {MAX_BODY} bytes")
    data = b""

    async def read() -> bool:
        nonlocal data
        async for chunk in request.stream():
            data += chunk
            if len(data) > MAX_BODY:
                return False
        return True

    try:
        if not await asyncio.wait_for(read(), BODY_TIMEOUT_S):
            return _error(413, f"a body is at most {MAX_BODY} bytes")
    except TimeoutError:
        return _error(408, f"the body did not arrive within {BODY_TIMEOUT_S:g} s")
    try:
        return model.model_validate_json(data or b"{}")
    except ValidationError as error:
        first = error.errors(include_url=False)[0]
        where = ".".join(str(p) for p in first["loc"]) or "body"
        return _error(422, f"{where}: {first['msg']}")


def create_app(
    study: Study, store: Store, researcher_token: str | None = None, *, clock=time.time
) -> Starlette:
    """The study's ASGI app. `app.state.researcher_token` opens the researcher's page;
    `clock` is the driver's wall clock (a test's to move by hand)."""
    driver = Driver(study, store, clock=clock)
    # Kept in the data folder, so the researcher's link survives a restart.
    researcher = researcher_token or store.secret("researcher", lambda: secrets.token_urlsafe(24))
    param = study.spec.participant_param
    scene = scene_of(study)
    #: Set when the server is asked to stop (SIGTERM): every stream says so and ends.
    closing = threading.Event()

    async def call(fn, *args, **kwargs) -> Any:
        try:
            return await run_in_threadpool(fn, *args, **kwargs)
        except StepError as error:
            return _error(error.status, str(error))

    def token_of(request: Request) -> str | None:
        token = request.path_params["token"]
        return token if TOKEN.match(token) else None

    recent: dict[str, collections.deque] = {}  # client address → its new sessions' times

    def too_many(address: str) -> bool:
        """Whether `address` has started `limits.new_per_address` sessions in the last hour."""
        now = time.monotonic()
        times = recent.setdefault(address, collections.deque())
        while times and now - times[0] > RATE_WINDOW_S:
            times.popleft()
        return len(times) >= study.spec.limits.new_per_address

    async def landing(request: Request) -> Response:
        participant = request.query_params.get(param)
        if participant is None:
            return HTMLResponse(
                _page("Study", "<p>Please use the link from your invitation to take part.</p>")
            )
        if PLACEHOLDER.search(participant):
            # The link as printed for the recruitment platform, opened as it is.
            return HTMLResponse(
                _page(
                    "Study",
                    "<p>This is the study's link as the recruitment platform is given it: the"
                    " platform puts each participant's ID in place of the placeholder. No"
                    " session was started.</p>",
                )
            )
        if not PARTICIPANT.match(participant):
            return HTMLResponse(_page("Study", "<p>That participant ID is not valid.</p>"), 400)
        known = await run_in_threadpool(store.token_of, participant)
        if known is not None:
            # The same browser comes back to its session; anyone else needs the session link.
            if request.cookies.get("study_session") == known:
                return RedirectResponse(f"/s/{known}", 303)
            return HTMLResponse(
                _page(
                    "Study",
                    "<p>This ID already has a session. Please"
                    " continue it from the browser you started in.</p>",
                ),
                409,
            )
        address = request.client.host if request.client else "?"
        if too_many(address):
            return HTMLResponse(
                _page(
                    "Study",
                    "<p>Too many new sessions were started from this address. Please try"
                    " again later, or contact the researcher.</p>",
                ),
                429,
                headers={"retry-after": str(int(RATE_WINDOW_S))},
            )
        try:
            token = await run_in_threadpool(driver.join, participant)
        except Full:
            return HTMLResponse(_page("Study", FULL), 503)
        if token is None:
            return HTMLResponse(_page("Study", "<p>This ID already has a session.</p>"), 409)
        recent[address].append(time.monotonic())
        response = RedirectResponse(f"/s/{token}", 303)
        response.set_cookie(
            "study_session", token, httponly=True, samesite="strict", max_age=7 * 24 * 3600
        )
        return response

    async def session_page(request: Request) -> Response:
        token = token_of(request)
        if token is None or await run_in_threadpool(store.load, token) is None:
            return HTMLResponse(_page("Study", "<p>No such session.</p>"), 404)
        return FileResponse(str(STATIC / "session.html"), headers={"cache-control": "no-store"})

    async def view(request: Request) -> Response:
        token = token_of(request)
        if token is None:
            return _error(404, "no such session")
        page = await call(driver.view, token)
        return (
            page
            if isinstance(page, Response)
            else JSONResponse(page, headers={"cache-control": "no-store"})
        )

    async def scene_route(request: Request) -> Response:
        if token_of(request) is None or store.load(request.path_params["token"]) is None:
            return _error(404, "no such session")
        return JSONResponse(scene)

    streams: dict[str, int] = {}  # token → the number of its live stream (one a session)
    opened = iter(range(1, 1 << 62))

    async def stream(request: Request) -> Response:
        token = token_of(request)
        if token is None:
            return _error(404, "no such session")
        state = await call(driver.state, token)
        if isinstance(state, Response):
            return state
        run = request.query_params.get("run")
        if run is None or driver.streams.run_id(state) != run:
            return _error(409, f"run '{run}' is not the one being watched")
        live = await call(driver.live, token, state)
        if isinstance(live, Response):
            return live
        playback = study.spec.playback
        interval = 1.0 / playback.frame_rate
        step_s = driver.streams.step_s
        far, _ = driver.streams.streamed(token, state)
        try:
            start = float(request.query_params.get("from", far))
        except ValueError:
            return _error(422, "from: not a number")
        if not 0.0 <= start <= live.duration_s:
            return _error(422, f"from: outside the run (0 … {live.duration_s:.3f} s)")
        # The server's playback clock decides: a stream starts at or before the furthest
        # frame already sent. A page may ask from a little further (its last frame, when a
        # restart lost the last save of where it was): it gets the stream from the server's.
        if start > far + (SAVE_EVERY_S + 2 * interval) * playback.speed:
            return _error(409, f"from: {start} s was never streamed (the stream is at {far} s)")
        start = min(start, far)
        show = study.spec.show
        objects = [
            {
                "index": o.index,
                "x": o.position[0],
                "y": o.position[1],
                "radius": o.appearance.radius_m,
                "appearance": o.appearance.name,
                **({"dangerous": o.dangerous} if show.truth else {}),
            }
            for o in live.result.objects
        ]
        behavior = driver.streams.run_behavior(state)
        route = study.patrol.planner_for(behavior.as_dict()["padding"]).plan(
            study.patrol.world.start, study.patrol.world.goal
        )
        deadline = driver.streams.deadline(state) if state["by"] != "bot" else None
        mine = next(opened)
        streams[token] = mine  # a newer stream of the session replaces this one
        frames_left = live.last_frame(step_s) - live.first_frame(start, step_s) + 1
        lifetime_s = frames_left * interval + STREAM_SLACK_S

        async def frames():
            yield _sse(
                "run",
                {
                    "run": run,
                    "objects": objects,
                    "from": start,
                    "classifications": show.classifications,
                    "route": [[round(x, 2), round(y, 2)] for x, y in route or []],
                    "trail": live.trail(start, step_s),
                },
            )
            saved = begun = time.monotonic()
            shown = None
            try:
                for k, frame in enumerate(live.frames(start, step_s)):
                    if closing.is_set():
                        yield _sse("closing", {"message": CLOSING})
                        break
                    if streams.get(token) != mine:
                        yield _sse("replaced", {"message": REPLACED})
                        break
                    if time.monotonic() - begun > lifetime_s or await request.is_disconnected():
                        break
                    if (
                        deadline is not None
                        and driver.clock() >= deadline
                        and await run_in_threadpool(driver.time_up, token, run)
                    ):
                        yield _sse("over", {"message": "Time is up for the patrols."})
                        break
                    driver.streams.streaming(token, run, frame["t"], frame["end"])
                    yield _sse("frame", frame)
                    shown = frame["t"]
                    if time.monotonic() - saved >= SAVE_EVERY_S or frame["end"]:
                        await run_in_threadpool(driver.watching, token, run, shown, frame["end"])
                        saved = time.monotonic()
                    if frame["end"]:
                        break
                    # Frames go by the clock, not one interval after another: simulated time
                    # keeps pace with the wall clock however long a frame took to send.
                    await asyncio.sleep(max(0.0, begun + (k + 1) * interval - time.monotonic()))
            finally:
                if streams.get(token) == mine:
                    del streams[token]
                # A page that goes (a reload, a hidden tab) resumes from its last frame.
                if shown is not None:
                    driver.watching(token, run, shown)

        return StreamingResponse(
            frames(),
            media_type="text/event-stream",
            headers={"cache-control": "no-store", "x-accel-buffering": "no"},
        )

    def step(model, act):
        async def route(request: Request) -> Response:
            token = token_of(request)
            if token is None:
                return _error(404, "no such session")
            body = await _body(request, model)
            if isinstance(body, Response):
                return body

            def act_and_view():
                act(token, body)
                return driver.view(token)

            # One trip to the thread pool: under load each trip waits its turn.
            page = await call(act_and_view)
            return page if isinstance(page, Response) else JSONResponse(page)

        return route

    def researcher_ok(request: Request) -> bool:
        given = request.headers.get("x-researcher-token") or request.query_params.get("token")
        return given is not None and secrets.compare_digest(given, researcher)

    async def researcher_page(request: Request) -> Response:
        if not researcher_ok(request):
            return HTMLResponse(_page("Study", "<p>Not allowed.</p>"), 403)
        return FileResponse(str(STATIC / "researcher.html"), headers={"cache-control": "no-store"})

    async def sessions(request: Request) -> Response:
        if not researcher_ok(request):
            return _error(403, "not allowed")
        from trustcli.study.export import overview

        return JSONResponse(await run_in_threadpool(overview, store, study))

    async def export_zip(request: Request) -> Response:
        if not researcher_ok(request):
            return _error(403, "not allowed")
        from trustcli.study.export import export_zip as make

        buffer = io.BytesIO()
        await run_in_threadpool(make, store, study, buffer)
        return Response(
            buffer.getvalue(),
            media_type="application/zip",
            headers={"content-disposition": f'attachment; filename="{study.name}-export.zip"'},
        )

    async def bots(request: Request) -> Response:
        if not researcher_ok(request):
            return _error(403, "not allowed")
        body = await _body(request, BotBody)
        if isinstance(body, Response):
            return body
        if body.operator not in study.patrol.operators:
            return _error(422, f"unknown operator '{body.operator}'")
        token = await run_in_threadpool(
            driver.join, body.participant, by="bot", operator=body.operator
        )
        if token is None:
            return _error(409, "that participant already has a session")
        return JSONResponse({"token": token})

    routes = [
        Route("/", landing),
        Route("/s/{token}", session_page),
        Route("/api/s/{token}", view),
        Route("/api/s/{token}/scene", scene_route),
        Route("/api/s/{token}/stream", stream),
        Route(
            "/api/s/{token}/consent",
            step(ConsentBody, lambda t, b: driver.consent(t, b.agree)),
            methods=["POST"],
        ),
        Route(
            "/api/s/{token}/begin", step(BeginBody, lambda t, b: driver.begin(t)), methods=["POST"]
        ),
        Route(
            "/api/s/{token}/interrupt",
            step(
                InterruptBody,
                lambda t, b: driver.interrupt(
                    t, b.run, b.t_s, b.category, b.phrase, events_seen=b.events_seen, text=b.text
                ),
            ),
            methods=["POST"],
        ),
        Route(
            "/api/s/{token}/watched",
            step(WatchedBody, lambda t, b: driver.watched(t, b.run)),
            methods=["POST"],
        ),
        Route(
            "/api/s/{token}/answer",
            step(
                AnswerBody,
                lambda t, b: driver.answer(t, b.form, dict(b.answers), b.agree, b.would_say),
            ),
            methods=["POST"],
        ),
        Route("/researcher", researcher_page),
        Route("/api/researcher/sessions", sessions),
        Route("/api/researcher/export", export_zip),
        Route("/api/researcher/bots", bots, methods=["POST"]),
        Mount("/static", StaticFiles(directory=str(STATIC)), name="static"),
    ]
    app = Starlette(routes=routes, middleware=[Middleware(SecurityHeaders)])
    app.state.researcher_token = researcher
    app.state.driver = driver
    app.state.closing = closing
    return app


class SecurityHeaders:
    """Pure ASGI middleware adding SECURITY_HEADERS to every response (a streaming one too,
    which Starlette's BaseHTTPMiddleware would buffer)."""

    def __init__(self, app):
        self.app = app

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)

        async def with_headers(message):
            if message["type"] == "http.response.start":
                message.setdefault("headers", [])
                message["headers"] = list(message["headers"]) + [
                    (k.encode(), v.encode()) for k, v in SECURITY_HEADERS.items()
                ]
            await send(message)

        await self.app(scope, receive, with_headers)


def _sse(event: str, data: dict[str, Any]) -> str:
    return f"event: {event}\ndata: {json.dumps(data, separators=(',', ':'))}\n\n"


def _page(title: str, body: str) -> str:
    return (
        f'<!doctype html><html lang="en"><head><meta charset="utf-8"><title>{title}</title>'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        '<link rel="stylesheet" href="/static/study.css"></head>'
        f'<body><main class="card">{body}</main></body></html>'
    )


def scene_of(study: Study) -> dict[str, Any]:
    """The map the canvas draws under every run [m]."""
    world = study.patrol.world
    obstacles = []
    for o in world.obstacles:
        if o.rect is not None:
            obstacles.append({"kind": o.kind, "rect": list(o.rect)})
        else:
            obstacles.append({"kind": o.kind, "circle": list(o.circle)})
    return {
        "size": list(world.size),
        "start": list(world.start),
        "goal": list(world.goal),
        "obstacles": obstacles,
        "ground": [
            {"kind": g.kind, "rect": list(g.rect), "speed_factor": g.speed_factor}
            for g in world.ground
        ],
        "robot_radius": study.patrol.robot.radius_m,
    }
