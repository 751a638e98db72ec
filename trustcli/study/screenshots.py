"""Screenshots of every page of a study session, at a laptop's and a phone's size:
`python -m trustcli.study.screenshots [--out docs/study]`.

A real server (uvicorn, in a thread, on a free local port) serves the shipped pilot at 10×
its playback speed (with `show.change` on, so the adaptation page shows all it can), and the
system's Chromium (Playwright, never a downloaded browser) walks one participant through it:
consent, instructions, a practice patrol, a patrol, the per-run rating, an adaptation with its
explanation, the final questionnaire, the completion code, and the researcher's page. Each
page is taken at 1280×800 and at 390×844 (`N-name.png`, `N-name-phone.png`): a patrol's page
as the window shows it (what fits without scrolling), the others whole. Needs the test extra
(Playwright) and /usr/bin/chromium.
"""

from __future__ import annotations

import argparse
import tempfile
import threading
import time
from pathlib import Path

import yaml

CHROMIUM = Path("/usr/bin/chromium")
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run"]
ROOT = Path(__file__).resolve().parent.parent.parent
STUDY = ROOT / "scenarios" / "study.yaml"
LAPTOP, PHONE = {"width": 1280, "height": 800}, {"width": 390, "height": 844}
TOKEN = "screenshots-researcher-token"
#: A bound on a page that never comes [ms], not a wait: the waits are on the page.
TIMEOUT_MS = 120_000


def screenshot_study(folder: Path, **changes) -> Path:
    """The shipped pilot, its paths made absolute, at 10× playback with `changes`."""
    data = yaml.safe_load(STUDY.read_text())
    data["scenario"] = str((STUDY.parent / data["scenario"]).resolve())
    for c in data["conditions"]:
        c["case_base"] = str((STUDY.parent / c["case_base"]).resolve())
        c["feedback_base"] = str((STUDY.parent / c["feedback_base"]).resolve())
    data["playback"].update(speed=10.0, review_s=1)
    data["show"]["change"] = True
    data.update(changes)
    path = folder / "study.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


class Server:
    """A study served by uvicorn in a thread of this process, on a free port of 127.0.0.1."""

    def __init__(self, study, folder: Path, token: str = TOKEN):
        import uvicorn

        from trustcli.study.app import create_app
        from trustcli.study.serving import bind
        from trustcli.study.store import Store

        self.store = Store(folder)
        self.app = create_app(study, self.store, token)
        sock = bind("127.0.0.1", 0)
        self.url = f"http://127.0.0.1:{sock.getsockname()[1]}"
        self.server = uvicorn.Server(uvicorn.Config(self.app, log_level="warning"))
        self.thread = threading.Thread(
            target=self.server.run, kwargs={"sockets": [sock]}, daemon=True
        )
        self.thread.start()
        deadline = time.monotonic() + 120  # a bound on a loaded machine, not the wait
        while not self.server.started:
            if not self.thread.is_alive() or time.monotonic() > deadline:
                raise RuntimeError("the study server did not start")
            time.sleep(0.02)

    def stop(self) -> None:
        self.app.state.closing.set()
        self.server.should_exit = self.server.force_exit = True
        self.thread.join(120)
        self.store.close()


def walk(page, url: str, shot) -> None:
    """One participant through every page, `shot(name, whole)` at each."""

    def phase(name: str) -> None:
        page.wait_for_selector(f"#page[data-phase='{name}']")

    def at_least(t: float) -> None:
        page.wait_for_function(
            f"() => Number(document.querySelector('#patrol')?.dataset.t ?? -1) >= {t}"
        )

    page.goto(f"{url}/?PROLIFIC_PID=SCREENSHOTS")
    phase("consent")
    shot("1-consent", True)
    page.get_by_role("button", name="I agree to take part").click()
    phase("instructions")
    shot("2-instructions", True)
    page.get_by_role("button", name="Start").click()
    phase("practice")
    page.wait_for_function("() => Number(document.querySelector('#patrol').dataset.calls) >= 1")
    shot("3-practice", False)
    page.locator("button[data-category='missed-object']").click()
    for number in range(1, 6):  # five interruptions take trust to τ_U: an adaptation
        phase("run")
        at_least(8 if number == 1 else 1)
        if number == 1:
            shot("4-patrol", False)
        page.locator("button[data-category='safety']").click()
        phase("questionnaire")
        page.locator("input[name=trust_percent]").fill("40")
        if number == 1:
            shot("5-trust-rating", True)
        page.get_by_role("button", name="Continue").click()
    phase("adaptation")
    page.get_by_label("No").check()
    page.locator("select[name=would_say]").select_option("safety")
    page.locator("fieldset[data-item=change_good] input[value='5']").check()
    shot("6-explanation", True)
    page.get_by_role("button", name="Continue").click()


def finish(page, url: str, shot) -> None:
    """A one-patrol session to its final questionnaire and completion code."""
    page.goto(f"{url}/?PROLIFIC_PID=SCREENSHOTS-2")
    page.get_by_role("button", name="I agree to take part").click()
    page.get_by_role("button", name="Start").click()
    page.wait_for_selector("#page[data-phase='run']")
    page.locator("button[data-category='speed']").click()
    page.wait_for_selector("#page[data-phase='questionnaire']")
    page.locator("input[name=trust_percent]").fill("70")
    page.get_by_role("button", name="Continue").click()
    page.wait_for_selector("#page[data-phase='final']")
    for k in range(1, 13):
        page.locator(f"fieldset[data-item=jian_{k:02d}] input[value='{1 + k % 7}']").check()
    shot("7-questionnaire", True)
    page.get_by_role("button", name="Continue").click()
    page.wait_for_selector("#page[data-phase='done']")
    shot("8-done", True)
    page.goto(f"{url}/researcher?token={TOKEN}")
    page.wait_for_selector("#sessions details")
    page.wait_for_selector("#conditions tbody tr")
    shot("9-researcher", True)


def take(out: Path) -> list[Path]:
    """Every page's screenshots into `out`; the files written."""
    from playwright.sync_api import sync_playwright

    from trustcli.sim.precompile import compile_kernels
    from trustcli.study.spec import load_study

    if not CHROMIUM.exists():
        raise SystemExit(f"no Chromium at {CHROMIUM} (apt-get install chromium)")
    compile_kernels()
    out.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    with tempfile.TemporaryDirectory() as tmp, sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=str(CHROMIUM), args=ARGS)
        servers = []
        try:
            main = Server(load_study(screenshot_study(Path(tmp))), Path(tmp) / "data")
            servers.append(main)
            short_folder = Path(tmp) / "short"
            short_folder.mkdir()
            short = Server(
                load_study(
                    screenshot_study(
                        short_folder,
                        practice={"runs": 0},
                        length={"commands": 1, "minutes": 30, "max_behaviors": 10},
                    )
                ),
                short_folder / "data",
            )
            servers.append(short)
            context = browser.new_context(viewport=LAPTOP)
            page = context.new_page()
            page.set_default_timeout(TIMEOUT_MS)

            def shot(name: str, whole: bool) -> None:
                # The same page at both sizes: the phone's view right after the laptop's.
                for size, suffix in ((LAPTOP, ""), (PHONE, "-phone")):
                    page.set_viewport_size(size)
                    page.wait_for_timeout(150)  # a relayout, for the picture only
                    path = out / f"{name}{suffix}.png"
                    page.screenshot(path=str(path), full_page=whole)
                    written.append(path)
                page.set_viewport_size(LAPTOP)

            walk(page, main.url, shot)
            finish(page, short.url, shot)
            context.close()
        finally:
            for server in servers:
                server.stop()
            browser.close()
    return written


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "study")
    args = parser.parse_args(argv)
    for path in take(args.out):
        print(path)


if __name__ == "__main__":
    main()
