"""The home page's screenshots: the viewer and three pages of this manual, as a reader meets them at 1280 × 800.

    python examples/14_manual_screenshots.py [--site DIR] [--out DIR]

Builds the manual (`mkdocs build --strict`, the `docs` extra) into a scratch folder, or takes
one already built (`--site`), serves it on a free loopback port and opens Getting started, the
solving guide and the API reference's solving page in headless Chromium (/usr/bin/chromium,
through playwright: the `test` extra). Then it starts the viewer (`harp_nlp.view`, the `view`
extra) on problems/vertical_s.yaml and takes the page as it first opens, without touching a
control. Writes docs/figures/screenshot_*.png (or into `--out`); tests/test_docs.py runs it on
the site it builds.
"""
from __future__ import annotations

import argparse
import functools
import http.server
import os
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

import harp_nlp

ROOT = Path(__file__).resolve().parents[1]
SIZE = {"width": 1280, "height": 800}                        #: px, the issue's reading size
#: The manual's pages to take: file stem -> the page's path in the site.
PAGES = {"getting_started": "getting-started/", "solving": "guide/solving/",
         "api": "reference/api/solving/"}
CHROMIUM = "/usr/bin/chromium"
ARGS = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader"]   # software WebGL, for the viewer


def build_site(out: Path) -> Path:
    """``mkdocs build --strict`` of this checkout into ``out``."""
    subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-q", "-d", str(out)],
                   cwd=ROOT, check=True, timeout=300, env={**os.environ, "NO_MKDOCS_2_WARNING": "1"})
    return out


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args) -> None:                       # no line per request
        pass


def serve(site: Path) -> http.server.ThreadingHTTPServer:
    """The built site on a free loopback port, served from a daemon thread."""
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(_Quiet, directory=str(site)))
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return server


def manual_pages(browser, base: str, out: Path) -> list[Path]:
    """One screenshot per page of ``PAGES``, the top of the page as it opens."""
    page = browser.new_page(viewport=SIZE)
    shots = []
    try:
        for stem, path in PAGES.items():
            page.goto(base + path, wait_until="networkidle")
            shots.append(out / f"screenshot_{stem}.png")
            page.screenshot(path=str(shots[-1]))
    finally:
        page.close()
    return shots


def viewer(browser, problem: Path, out: Path) -> Path:
    """The viewer as it first opens on ``problem``: started, waited for, taken."""
    served = harp_nlp.view(harp_nlp.load_problem(problem), port=0, block=False)
    page = browser.new_page(viewport=SIZE)
    try:
        page.set_default_timeout(60_000)
        page.goto(served.url)
        page.wait_for_selector("#harp-payload")                    # the payload is shown
        for button in page.locator(".mantine-Notification-closeButton").all():
            button.click()                                         # the software-WebGL notice
        page.wait_for_timeout(1500)                                # a few frames of the scene
        shot = out / "screenshot_viewer.png"
        page.screenshot(path=str(shot))
        return shot
    finally:
        page.close()
        served.stop()


def main(argv: list[str] | None = None) -> list[Path]:
    from playwright.sync_api import sync_playwright

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--site", type=Path, help="a built site (default: build one)")
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "figures")
    ap.add_argument("--problem", type=Path, default=ROOT / "problems" / "vertical_s.yaml")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as scratch:
        site = args.site or build_site(Path(scratch) / "site")
        server = serve(site)
        try:
            with sync_playwright() as pw:
                browser = pw.chromium.launch(executable_path=CHROMIUM, headless=True, args=ARGS)
                try:
                    base = f"http://127.0.0.1:{server.server_address[1]}/"
                    shots = manual_pages(browser, base, args.out) + [viewer(browser, args.problem, args.out)]
                finally:
                    browser.close()
        finally:
            server.shutdown()
    for shot in shots:
        print(shot)
    return shots


if __name__ == "__main__":
    main()
