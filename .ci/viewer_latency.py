"""The viewer's latency: key press on a tension slider to the new payload text, in headless
Chromium with software WebGL (SwiftShader), at three window sizes; and the server's share.

    python .ci/viewer_latency.py [PRESSES] [--one-message]

For each window it serves problems/straight.yaml on a free loopback port, opens the page, and
presses ArrowLeft/ArrowRight on the T1 slider PRESSES times (default 20), each once the scene
has settled from the last one (0.6 s: viser renders for 250 ms after a scene change), timing
inside the page from the keydown to the readout's new text (a MutationObserver on
``#harp-payload``). The server's share is the session's own clock from the widget's update to
the readout and scene sent (apply + closed form + utilisation + messages). Prints one line per
window; docs/guide/viewer.md ("Speed") quotes them. Not a test: the figures depend on the
machine.

``--one-message`` measures the order before issue 23 for comparison: the readout and the
scene's changes sent in one message (the session's flush between them skipped), so that the
page shows the number only with the redrawn scene.
"""
from __future__ import annotations

import statistics
import sys
from pathlib import Path

import harp_nlp

ROOT = Path(__file__).resolve().parents[1]
ARGS = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--no-sandbox"]
WINDOWS = ((400, 300), (1280, 800), (1920, 1080))

#: One key press, timed in the page: keydown to the readout's new text (ms).
PRESS = """async (key) => {
    const shown = document.querySelector('#harp-payload').textContent;
    const thumb = document.querySelectorAll('[role=slider]')[0];
    thumb.focus();
    const changed = new Promise(resolve => {
        const watch = new MutationObserver(() => {
            const now = document.querySelector('#harp-payload');
            if (now && now.textContent !== shown) { watch.disconnect(); resolve(performance.now()); }
        });
        watch.observe(document.body, {subtree: true, childList: true, characterData: true});
        setTimeout(() => { watch.disconnect(); resolve(NaN); }, 10000);
    });
    const t0 = performance.now();
    thumb.dispatchEvent(new KeyboardEvent('keydown', {key: key, bubbles: true}));
    return (await changed) - t0;
}"""


def measure(browser, size: tuple[int, int], presses: int) -> tuple[list[float], list[float]]:
    """(page latencies, server shares), ms, of ``presses`` key presses in a window of ``size``."""
    viewer = harp_nlp.view(harp_nlp.load_problem(ROOT / "problems" / "straight.yaml"), port=0, block=False)
    try:
        page = browser.new_page(viewport={"width": size[0], "height": size[1]})
        page.set_default_timeout(60_000)
        page.goto(viewer.url)
        page.wait_for_selector("#harp-payload")
        page.wait_for_timeout(2000)                               # the first scene drawn
        session = next(iter(viewer.sessions.values()))
        session.update_ms.clear()
        times = []
        for k in range(presses):
            times.append(page.evaluate(PRESS, "ArrowLeft" if k % 2 else "ArrowRight"))
            page.wait_for_timeout(600)
        page.close()
        return times, list(session.update_ms)
    finally:
        viewer.stop()


def one_message() -> None:
    """Send the readout with the scene (no flush between them): the order before issue 23."""
    from harp_nlp.view import app

    refresh = app.Session.refresh

    def unflushed(self) -> None:
        flush = self.client.flush
        self.client.flush = lambda: None
        try:
            refresh(self)
        finally:
            self.client.flush = flush

    app.Session.refresh = unflushed


def main(presses: int = 20) -> list[str]:
    from playwright.sync_api import sync_playwright

    lines = []
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path="/usr/bin/chromium", headless=True, args=ARGS)
        try:
            for size in WINDOWS:
                page_ms, server_ms = measure(browser, size, presses)
                lines.append(f"{size[0]} x {size[1]}: key press -> readout median {statistics.median(page_ms):.0f} ms "
                             f"(max {max(page_ms):.0f}); server median {statistics.median(server_ms):.1f} ms "
                             f"(max {max(server_ms):.1f}); {presses} presses")
                print(lines[-1], flush=True)
        finally:
            browser.close()
    return lines


if __name__ == "__main__":
    if "--one-message" in sys.argv:
        one_message()
    main(*(int(a) for a in sys.argv[1:] if a.isdigit()))
