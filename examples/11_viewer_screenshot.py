"""The viewer's screenshot for docs/guide/viewer.md (docs/figures/viewer.png), taken from the real page.

    python examples/11_viewer_screenshot.py [PROBLEM.yaml] [OUT.png]

Serves PROBLEM (default problems/vertical_s.yaml) on a free loopback port with one obstacle,
opens it in headless Chromium (/usr/bin/chromium with software WebGL, through playwright: the
``view`` and ``test`` extras) and saves the page. tests/test_view.py runs :func:`capture` on its own page.
"""
from __future__ import annotations

import sys
from pathlib import Path

import harp_nlp

ROOT = Path(__file__).resolve().parents[1]
OBSTACLES = [(0.10, 0.035, 0.0, 0.012)]         #: m: a sphere beside the snake
ARGS = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader"]


def screenshot(context, url: str, out: str, size: tuple[int, int] = (1400, 860)) -> str:
    """Open ``url`` in a new page of the playwright browser ``context`` and save it as ``out``."""
    page = context.new_page()
    try:
        page.set_viewport_size({"width": size[0], "height": size[1]})
        page.set_default_timeout(60_000)
        page.goto(url)
        page.wait_for_selector("#harp-payload")
        return capture(page, out)
    finally:
        page.close()


def capture(page, out: str) -> str:
    """Save a loaded viewer page as ``out``, without the browser's software-WebGL notice."""
    for button in page.locator(".mantine-Notification-closeButton").all():
        button.click()
    page.wait_for_timeout(1000)                                  # a few frames
    page.screenshot(path=out)
    return out


def main(problem: str = str(ROOT / "problems" / "vertical_s.yaml"),
         out: str = str(ROOT / "docs" / "figures" / "viewer.png")) -> str:
    from playwright.sync_api import sync_playwright

    viewer = harp_nlp.view(harp_nlp.load_problem(problem), port=0, block=False, obstacles=OBSTACLES)
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path="/usr/bin/chromium", headless=True, args=ARGS)
            try:
                return screenshot(browser.new_context(), viewer.url, out)
            finally:
                browser.close()
    finally:
        viewer.stop()


if __name__ == "__main__":
    print(main(*sys.argv[1:3]))
