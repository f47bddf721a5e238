"""The screenshot of docs/guide/viewer.md (docs/figures/viewer.png), from the real page.

    python examples/viewer_screenshot.py [PROBLEM.yaml] [OUT.png]

Serves PROBLEM (default problems/vertical_s.yaml) on a free loopback port with an obstacle,
opens it in headless Chromium (/usr/bin/chromium, software WebGL, through playwright: the
``view`` and ``test`` extras) and saves the page.
"""
from __future__ import annotations

import sys
from pathlib import Path

import harp_nlp

ROOT = Path(__file__).resolve().parents[1]


def main(problem: str = str(ROOT / "problems" / "vertical_s.yaml"),
         out: str = str(ROOT / "docs" / "figures" / "viewer.png")) -> str:
    from playwright.sync_api import sync_playwright

    viewer = harp_nlp.view(harp_nlp.load_problem(problem), port=0, block=False,
                           obstacles=[(0.10, 0.035, 0.0, 0.012)])
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path="/usr/bin/chromium", headless=True,
                                         args=["--use-angle=swiftshader", "--enable-unsafe-swiftshader"])
            page = browser.new_page(viewport={"width": 1400, "height": 860})
            page.set_default_timeout(60_000)
            page.goto(viewer.url)
            page.wait_for_selector("#harp-payload")
            for button in page.locator(".mantine-Notification-closeButton").all():   # the software-WebGL notice
                button.click()
            page.wait_for_timeout(2000)                                     # a few frames
            page.screenshot(path=out)
            browser.close()
    finally:
        viewer.stop()
    return out


if __name__ == "__main__":
    print(main(*sys.argv[1:3]))
