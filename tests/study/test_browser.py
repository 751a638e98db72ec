"""A participant's session in a real browser: open, watch, click, reload, finish.

Headless Chromium (the system's, /usr/bin/chromium) driven by Playwright against a real
uvicorn server on a free local port. Skipped, with the reason, where either is missing.
Set STUDY_SCREENSHOTS=DIR to keep a screenshot of every page there (`python -m
trustcli.study.screenshots` makes docs/study/'s, at both sizes).
"""

from __future__ import annotations

import os
import threading
import time
from pathlib import Path

import pytest

from tests.study.conftest import write_study

CHROMIUM = Path("/usr/bin/chromium")
ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]

sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed")
pytest.importorskip("uvicorn", reason="the study extra (uvicorn) is not installed")
if not CHROMIUM.exists():
    pytest.skip(f"no Chromium at {CHROMIUM} (apt-get install chromium)", allow_module_level=True)

import uvicorn  # noqa: E402

from trustcli.study.app import create_app  # noqa: E402
from trustcli.study.serving import bind  # noqa: E402
from trustcli.study.spec import load_study  # noqa: E402
from trustcli.study.store import Store  # noqa: E402

pytestmark = pytest.mark.usefixtures("kernels")

TIMEOUT_MS = 120_000  # a bound for a page that never comes, not a wait: the waits are on the page


class Server:
    """The study served by uvicorn in a thread, on a free port of 127.0.0.1."""

    def __init__(self, study, folder: Path):
        self.store = Store(folder)
        self.app = create_app(study, self.store, "researcher-token-for-tests")
        sock = bind("127.0.0.1", 0)
        self.url = f"http://127.0.0.1:{sock.getsockname()[1]}"
        config = uvicorn.Config(self.app, log_level="warning", access_log=False)
        self.server = uvicorn.Server(config)
        self.thread = threading.Thread(
            target=self.server.run, kwargs={"sockets": [sock]}, daemon=True
        )
        self.thread.start()
        deadline = time.monotonic() + 120  # a bound on a loaded machine, not the wait
        while not self.server.started:
            assert self.thread.is_alive(), "the server stopped before it started"
            assert time.monotonic() < deadline, "the server did not start"
            time.sleep(0.02)

    def stop(self):
        # Without waiting for open connections: a page's event stream stays open as long as
        # the page (uvicorn would wait for it; a second Ctrl-C sets force_exit too).
        self.server.should_exit = self.server.force_exit = True
        self.thread.join(120)
        assert not self.thread.is_alive(), "the server did not stop"
        self.store.close()

    @property
    def driver(self):
        return self.app.state.driver


@pytest.fixture(scope="module")
def browser():
    with sync_api.sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=str(CHROMIUM), args=ARGS)
        yield browser
        browser.close()


def serve(tmp_path, **changes):
    study = load_study(write_study(tmp_path, **changes))
    return Server(study, tmp_path / "data")


@pytest.fixture
def server(tmp_path):
    """The pilot at 10× playback, with a one-second review at the goal."""
    server = serve(tmp_path, playback={"speed": 10.0, "frame_rate": 15, "review_s": 1})
    yield server
    server.stop()


@pytest.fixture
def page(browser):
    context = browser.new_context(viewport={"width": 1100, "height": 640})
    page = context.new_page()
    page.set_default_timeout(TIMEOUT_MS)
    yield page
    context.close()


def shot(page, name: str) -> None:
    folder = os.environ.get("STUDY_SCREENSHOTS")
    if folder:
        Path(folder).mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(Path(folder) / f"{name}.png"), full_page=True)


def frame_time(page) -> float:
    return float(page.locator("#patrol").get_attribute("data-t") or -1)


def wait_for_time(page, at_least: float) -> float:
    page.wait_for_function(
        f"() => Number(document.querySelector('#patrol')?.dataset.t ?? -1) >= {at_least}"
    )
    return frame_time(page)


def phase(page, name: str) -> None:
    page.wait_for_selector(f"#page[data-phase='{name}']")


def token_of(page) -> str:
    return page.url.rsplit("/", 1)[-1]


def open_session(page, server, who="P7") -> None:
    page.goto(f"{server.url}/?PROLIFIC_PID={who}")
    phase(page, "consent")
    assert "how people judge a robot" in page.locator("#page").inner_text()
    shot(page, "1-consent")
    page.get_by_role("button", name="I agree to take part").click()
    phase(page, "instructions")
    assert "drives from its start (S)" in page.locator("#page p").first.inner_text()
    shot(page, "2-instructions")
    page.get_by_role("button", name="Start").click()


def test_the_robot_moves_and_a_feedback_button_interrupts_it(page, server):
    open_session(page, server)
    phase(page, "practice")
    wait_for_time(page, 0.5)
    before = page.locator("#patrol").screenshot()
    wait_for_time(page, frame_time(page) + 3)
    after = page.locator("#patrol").screenshot()
    assert before != after  # the robot moved on the canvas
    # ... and the robot's first call about an object appears on it.
    page.wait_for_function("() => Number(document.querySelector('#patrol').dataset.calls) >= 1")
    shot(page, "3-practice")
    page.locator("button[data-category='missed-object']").click()
    phase(page, "run")
    token = token_of(page)
    practice = [e for e in server.driver.store.logged(token, "study") if e.get("event")]
    record = practice[-1]["record"]
    assert record["outcome"] == "interrupted" and record["by"] == "human"
    assert record["interruption"]["feedback"]["category"] == "missed-object"
    assert record["duration_s"] > 3
    classified = [e for e in record["events"] if e["type"] == "classified"]
    assert classified and classified[0]["t_s"] <= record["duration_s"]


def test_a_reload_mid_run_resumes_where_it_was(page, server):
    open_session(page, server)
    phase(page, "practice")
    page.locator("button[data-category='speed']").click()  # end the practice at once
    phase(page, "run")
    seen = wait_for_time(page, 5)
    page.reload()
    phase(page, "run")
    page.wait_for_function("() => document.querySelector('#patrol')?.dataset.t !== undefined")
    resumed = frame_time(page)
    assert resumed >= seen - 1  # from the last frame it was sent, not from the start
    # ... with the trail up to there redrawn, and the planned route.
    drawn = page.evaluate("() => [window.studyView.trail.length, window.studyView.route.length]")
    assert drawn[0] >= resumed / 1.0 and drawn[1] >= 2
    assert page.locator("#progress").inner_text() == "Patrol 1 of 20"
    shot(page, "4-patrol")


def test_an_adaptation_shows_the_explanation_and_records_the_answer(page, server):
    open_session(page, server)
    phase(page, "practice")
    page.locator("button[data-category='speed']").click()
    for number in range(1, 6):  # five interruptions take trust from 0 to τ_U = −5
        phase(page, "run")
        assert page.locator("#progress").inner_text() == f"Patrol {number} of 20"
        wait_for_time(page, 1)
        page.locator("button[data-category='safety']").click()
        phase(page, "questionnaire")
        if number == 1:
            shot(page, "5-trust-rating")
        page.locator("input[name=trust_percent]").fill("30")
        page.get_by_role("button", name="Continue").click()
    phase(page, "adaptation")
    sentence = page.locator("#explanation").inner_text()
    assert sentence.startswith("“I adapted my behavior because I think you were going to tell me")
    page.get_by_label("No").check()
    page.locator("select[name=would_say]").select_option("safety")
    page.locator("fieldset[data-item=change_good] input[value='5']").check()
    shot(page, "6-explanation")
    page.get_by_role("button", name="Continue").click()
    phase(page, "run")
    token = token_of(page)
    answer = server.driver.store.logged(token, "answer")[-1]
    assert answer["form"] == "adaptation" and answer["agree"] is False
    assert answer["would_say"] == "safety" and answer["answers"] == {"change_good": 5}
    ratings = [
        a["answers"]["trust_percent"]
        for a in server.driver.store.logged(token, "answer")
        if a["form"] == "per_run"
    ]
    assert ratings == [30] * 5
    adapted = [
        e for e in server.driver.store.logged(token, "session-event") if e["event"] == "adapted"
    ]
    assert len(adapted) == 1 and adapted[0]["explanation"]["sentence"] in sentence


def test_a_run_watched_to_the_end_and_the_questionnaire_completes(page, tmp_path):
    server = serve(
        tmp_path,
        playback={"speed": 100.0, "frame_rate": 15, "review_s": 1},
        practice={"runs": 0},
        length={"commands": 1},
        questionnaires={"final": [{"template": "jian-12"}]},
    )
    try:
        page.goto(f"{server.url}/?PROLIFIC_PID=P9")
        page.get_by_role("button", name="I agree to take part").click()
        page.get_by_role("button", name="Start").click()
        phase(page, "run")
        # Nobody interrupts: the goal, the review window, then the run counts as it ended.
        phase(page, "questionnaire")
        token = token_of(page)
        run = next(
            e for e in server.driver.store.logged(token, "session-event") if e["event"] == "run"
        )
        assert run["record"]["outcome"] in ("completed", "failed")
        assert "interruption" not in run["record"]
        page.get_by_role("button", name="Continue").click()  # the slider not yet moved
        assert "Please answer" in page.locator(".error").inner_text()
        page.locator("input[name=trust_percent]").fill("80")
        page.get_by_role("button", name="Continue").click()
        phase(page, "final")
        for k in range(1, 13):
            page.locator(f"fieldset[data-item=jian_{k:02d}] input[value='{1 + k % 7}']").check()
        shot(page, "7-questionnaire")
        page.get_by_role("button", name="Continue").click()
        phase(page, "done")
        assert page.locator("#code").inner_text() == "C7Q2PATROL"
        assert "Thank you for taking part" in page.locator("#page").inner_text()
        shot(page, "8-done")
        final = server.driver.store.logged(token, "answer")[-1]
        assert final["form"] == "final" and final["answers"]["jian_12"] == 6
        # The researcher sees the finished session.
        page.goto(f"{server.url}/researcher?token=researcher-token-for-tests")
        page.wait_for_selector("#sessions details")
        assert "done" in page.locator("#sessions").inner_text()
        shot(page, "9-researcher")
    finally:
        server.stop()


#: Run before the page's own scripts: every EventSource the page opens is kept where the test
#: can read it. A closed one (readyState 2) dispatches no more events (the HTML standard's
#: EventSource queues each event only while the source is not closed).
KEEP_STREAMS = """
window.studyStreams = [];
window.EventSource = class extends window.EventSource {
  constructor(...args) { super(...args); window.studyStreams.push(this); }
};
"""

#: (streams opened, streams still open) of the page.
STREAMS = """() => [window.studyStreams.length,
                    window.studyStreams.filter((s) => s.readyState !== 2).length]"""


def set_hidden(page, hidden: bool) -> None:
    """The page told that it is hidden (or shown again), as a browser tells it."""
    page.evaluate(
        """(hidden) => { Object.defineProperty(document, 'hidden', {value: hidden,
                                                                   configurable: true});
                         document.dispatchEvent(new Event('visibilitychange')); }""",
        hidden,
    )


def test_a_hidden_page_pauses_the_stream(page, server):
    page.add_init_script(KEEP_STREAMS)
    open_session(page, server)
    phase(page, "practice")
    wait_for_time(page, 1)
    set_hidden(page, True)
    paused = frame_time(page)
    # Nothing may move while hidden: the page's every stream is closed (closing is
    # synchronous, and a closed stream dispatches nothing more, so no frame can arrive after
    # `paused` was read), and what could make it open one again while still hidden (another
    # visibility change, a resize) opens none.
    opened, still_open = page.evaluate(STREAMS)
    assert opened >= 1 and still_open == 0, (opened, still_open)
    set_hidden(page, True)
    page.evaluate("() => window.dispatchEvent(new Event('resize'))")
    assert page.evaluate(STREAMS) == [opened, 0]
    assert frame_time(page) == paused and page.locator("#note").inner_text() == "Paused"
    set_hidden(page, False)
    wait_for_time(page, paused + 2)
    assert page.evaluate(STREAMS) == [opened + 1, 1]  # one stream again, from where it was


# ---- the page survives ------------------------------------------------------------------------


def test_a_failed_click_is_tried_again_and_a_proxys_error_page_is_understood(page, server):
    open_session(page, server)
    phase(page, "practice")
    failures = []

    def proxy(route):
        if not failures:  # the first try: a proxy's HTML error page, not JSON
            failures.append(route.request.url)
            route.fulfill(status=502, body="<html>Bad Gateway</html>", content_type="text/html")
        else:
            route.continue_()

    page.route("**/interrupt", proxy)
    wait_for_time(page, 1)
    page.locator("button[data-category='speed']").click()
    phase(page, "run")  # the second try was recorded
    assert len(failures) == 1
    assert server.driver.store.logged(token_of(page), "study")[-1]["record"]["outcome"] == (
        "interrupted"
    )


def test_when_every_try_fails_the_page_says_what_to_do_and_the_patrol_goes_on(browser, server):
    context = browser.new_context(viewport={"width": 1280, "height": 800})
    context.add_init_script("window.studyBackoff = [10, 10];")
    page = context.new_page()
    page.set_default_timeout(TIMEOUT_MS)
    try:
        open_session(page, server)
        phase(page, "practice")
        page.route("**/interrupt", lambda route: route.abort())
        seen = wait_for_time(page, 1)
        page.locator("button[data-category='speed']").click()
        alert = page.get_by_role("alert")
        alert.wait_for()
        assert "cannot be reached" in alert.inner_text() and "Try again" in alert.inner_text()
        # Not recorded: the stream reconnects from the last frame and the buttons work.
        wait_for_time(page, seen + 1)
        assert page.locator("button[data-category='speed']").is_enabled()
        assert page.locator("#note").inner_text() == "Live"
        page.unroute("**/interrupt")
        page.keyboard.press("2")  # the second button's shortcut: "watch out for obstacles"
        phase(page, "run")
        record = server.driver.store.logged(token_of(page), "study")[-1]["record"]
        assert record["interruption"]["feedback"]["category"] == "safety"
    finally:
        context.close()


def test_a_refused_step_shows_the_servers_state(page, server):
    open_session(page, server)
    phase(page, "practice")
    token = token_of(page)
    wait_for_time(page, 1)
    # Another tab ends the practice meanwhile: this page's click is refused (409) and it
    # shows where the session is.
    t = server.driver.streams.streamed(token, server.driver.state(token))[0]
    server.driver.interrupt(token, "p0", t, "speed")
    page.locator("button[data-category='safety']").click()
    phase(page, "run")
    assert "brought up to date" in page.locator("#status").inner_text()


def test_declining_asks_once_more(page, server):
    page.goto(f"{server.url}/?PROLIFIC_PID=P8")
    phase(page, "consent")
    page.get_by_role("button", name="I do not agree").click()
    assert "Are you sure" in page.locator("#confirm-no").inner_text()
    page.get_by_role("button", name="Back").click()
    page.get_by_role("button", name="I do not agree").click()
    page.get_by_role("button", name="Yes, I do not take part").click()
    phase(page, "declined")


# ---- the screen -------------------------------------------------------------------------------


@pytest.mark.parametrize("size", [(1280, 800), (1366, 768)])
def test_the_map_and_the_buttons_are_in_view_together(browser, server, size):
    width, height = size
    context = browser.new_context(viewport={"width": width, "height": height})
    page = context.new_page()
    page.set_default_timeout(TIMEOUT_MS)
    try:
        open_session(page, server)
        phase(page, "practice")
        wait_for_time(page, 0.5)
        assert page.locator("#progress").inner_text() == "Practice patrol 1 of 1"
        for selector in ("#patrol", ".feedback button >> nth=4", "#note", "#clock"):
            box = page.locator(selector).bounding_box()
            assert box["y"] >= 0 and box["y"] + box["height"] <= height, (selector, box)
            assert box["x"] >= 0 and box["x"] + box["width"] <= width, (selector, box)
        canvas = page.locator("#patrol").bounding_box()
        assert canvas["width"] >= 800  # the calls and labels readable
    finally:
        context.close()


def test_a_phone_is_asked_for_a_larger_screen_and_nothing_streams(browser, server):
    context = browser.new_context(viewport={"width": 390, "height": 844})
    page = context.new_page()
    page.set_default_timeout(TIMEOUT_MS)
    try:
        page.goto(f"{server.url}/?PROLIFIC_PID=P6")
        phase(page, "consent")
        assert "needs a larger screen" in page.locator(".notice").inner_text()
        page.get_by_role("button", name="I agree to take part").click()
        page.get_by_role("button", name="Start").click()
        phase(page, "practice")
        assert page.locator(".notice").is_visible() and not page.locator("#patrol").is_visible()
        assert page.locator("#note").inner_text() == "Paused"
        driver = server.driver
        assert driver.streams.streamed(token_of(page), driver.state(token_of(page)))[0] == 0
        page.set_viewport_size({"width": 1280, "height": 800})  # a wider window: it plays
        wait_for_time(page, 1)
    finally:
        context.close()


# ---- accessibility ----------------------------------------------------------------------------


def test_no_page_has_a_serious_or_critical_accessibility_violation(browser, tmp_path):
    axe = pytest.importorskip("axe_playwright_python.sync_playwright", reason="no axe-playwright")
    from trustcli.study.screenshots import Server as Shots
    from trustcli.study.screenshots import finish, screenshot_study, walk

    found = {}

    def check(name, whole):
        results = axe.Axe().run(page)
        bad = [
            f"{v['id']}: {v['help']}"
            for v in results.response["violations"]
            if v["impact"] in ("serious", "critical")
        ]
        found[name] = bad

    main = Shots(load_study(screenshot_study(tmp_path)), tmp_path / "data")
    (tmp_path / "short").mkdir()
    short = Shots(
        load_study(
            screenshot_study(
                tmp_path / "short",
                practice={"runs": 0},
                length={"commands": 1, "minutes": 30, "max_behaviors": 10},
            )
        ),
        tmp_path / "short" / "data",
    )
    context = browser.new_context(viewport={"width": 1280, "height": 800})
    page = context.new_page()
    page.set_default_timeout(TIMEOUT_MS)
    try:
        walk(page, main.url, check)
        finish(page, short.url, check)
    finally:
        context.close()
        main.stop()
        short.stop()
    assert len(found) == 9 and all(not bad for bad in found.values()), found
