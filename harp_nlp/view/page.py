"""The page's HTML pieces (no viser here): the fixed header with the readout and the messages,
the colour legend, the per-joint bar chart, and the style that makes the slider's own number
field give way to the validated number box above it.
"""
from __future__ import annotations

import html
import json
from collections.abc import Sequence

import numpy as np

from . import scene

#: The header sits over the bottom left of the canvas (viser's notifications take the top left),
#: outside the scrolling panel, so that the readout and any message stay in sight whatever the
#: panel shows.
HEADER_STYLE = ("position:fixed;bottom:8px;left:8px;z-index:1000;max-width:min(520px,calc(100vw - 24px));"
                "padding:6px 10px;border-radius:6px;background:rgba(255,255,255,0.92);"
                "box-shadow:0 1px 4px rgba(0,0,0,0.25);font-size:14px;line-height:1.45;color:#111")

#: Viser's slider carries its own number field (a Mantine NumberInput that drops what it cannot
#: parse: ``abc`` is emptied, ``1e9`` becomes ``19``); the page hides it, every slider having a
#: validated number box above it. No other widget of the page is a NumberInput.
STYLE = "<style>.mantine-NumberInput-root{display:none !important}</style>"


def title(name: str) -> str:
    """The tab's title: ``harp-nlp view · NAME``."""
    return f"harp-nlp view · {name}"


def title_setter(name: str) -> str:
    """HTML that sets the browser tab's title (viser's page is titled "Viser" and offers no
    setting: an image that cannot load runs its ``onerror``)."""
    text = html.escape(json.dumps(title(name)), quote=True)
    return f'<img alt="" src="data:," style="display:none" onerror="document.title={text}">'


def header(name: str, readout: str, messages: Sequence[str]) -> str:
    """The fixed header: title, readout (``#harp-payload`` inside) and messages (``#harp-message``)."""
    shown = "".join(f"<div>{html.escape(m)}</div>" for m in messages)
    message = f'<div id="harp-message" style="color:#c00;font-weight:600">{shown}</div>' if messages else ""
    return (f'<div id="harp-header" style="{HEADER_STYLE}"><div style="font-size:12px;color:#555">'
            f'{html.escape(title(name))}</div>{readout}{message}</div>')


def readout(payload: str, unit: bool, label: str, weakest: int | None, binding: str | None,
            load: float, ms: float, more: str = "") -> str:
    """The readout's lines (payload, weakest link, binding, ``more`` (:func:`support`,
    :func:`state`, :func:`gait`), where the colours are)."""
    weak = "-" if weakest is None else str(weakest)
    return ('<div>'
            f'<div><b>payload</b> <span id="harp-payload" style="font-size:1.3em">{payload}</span>'
            f'{" N" if unit else ""} <small>({label})</small></div>'
            f'<div>weakest link <b id="harp-weakest">{weak}</b>, binding <b id="harp-binding">'
            f'{html.escape(binding or "-")}</b></div>{more}'
            f'<div><small>colours at {load:.3f} N · solved in {ms:.2f} ms</small></div></div>')


def legend() -> str:
    """The viridis scale 0..1 as an HTML gradient (the figures' colour bar), and the slip colour."""
    stops = ", ".join(f"rgb({r},{g},{b}) {100 * t:.0f}%"
                      for t, (r, g, b) in zip(np.linspace(0, 1, 6), scene.viridis(np.linspace(0, 1, 6))))
    slip = "rgb({},{},{})".format(*scene.SLIP)
    return ('<div style="font-size:0.8em">friction utilisation max(F_f/μ_f F_N, |M_t|/μ_m F_N)'
            f'<div style="height:10px;background:linear-gradient(to right, {stops})"></div>'
            '<div style="display:flex;justify-content:space-between"><span>0</span><span>0.5</span>'
            '<span>1</span></div>'
            f'<div><span style="display:inline-block;width:18px;height:10px;background:{slip}"></span>'
            ' above 1: the joint slips (or lifts off)</div>'
            '<span style="color:#c00">○</span> weakest link</div>')


def bars(per_link: Sequence[float], weakest: int | None) -> str:
    """Per-joint payloads as an SVG bar chart with a joint axis (unbounded joints hatched grey
    at full height, the weakest red); no scale when every joint is unbounded."""
    v = np.asarray(per_link, dtype=float)
    finite = np.isfinite(v)
    W, H, pad, n = 300, 90, 14, len(v)
    w = W / n
    top = float(v[finite].max()) if finite.any() else 0.0
    rects = []
    for i, x in enumerate(v):
        h = H if not np.isfinite(x) or top <= 0 else H * max(x, 0.0) / top
        colour = "#ddd" if not np.isfinite(x) else ("#e00" if i + 1 == weakest else "#3b75af")
        what = "unbounded" if not np.isfinite(x) else f"{x:.4f} N"
        rects.append(f'<rect x="{i * w + 0.5:.1f}" y="{H - h:.1f}" width="{max(w - 1, 0.5):.1f}" '
                     f'height="{h:.1f}" fill="{colour}"><title>joint {i + 1}: {what}</title></rect>')
    ticks = sorted({1, (n + 1) // 2, n})
    labels = "".join(f'<text x="{(k - 0.5) * w:.1f}" y="{H + 11}" font-size="10" text-anchor="middle">{k}</text>'
                     for k in ticks)
    axis = f'<line x1="0" y1="{H + 0.5}" x2="{W}" y2="{H + 0.5}" stroke="#444" stroke-width="1"/>'
    caption = (f"per-joint payload (max {top:.3g} N; red: weakest)" if finite.any() and top > 0
               else "per-joint payload: every joint unbounded")
    return (f'<div id="harp-bars-caption" style="font-size:0.8em">{caption}</div>'
            f'<svg id="harp-bars" viewBox="0 0 {W} {H + pad}" width="100%" height="{H + pad}">'
            f'{"".join(rects)}{axis}{labels}</svg><div style="font-size:0.75em;text-align:center">joint</div>')


def newtons(x: float | None) -> str:
    """A payload as the readout prints it: four decimals, or ``unbounded``."""
    return "unbounded" if x is None else f"{x:.4f}"


def support(unsupported: float | None, forces: Sequence) -> str:
    """With contacts: the payload without them (``#harp-unsupported``) and each contact's
    certified force: normal force and cone utilisation (``#harp-contact-forces``)."""
    each = "; ".join(f"{k + 1}: {f.normal_force:.3f} N, cone {f.cone_utilisation:.2f}" for k, f in enumerate(forces))
    return (f'<div>without the contacts <b id="harp-unsupported">{newtons(unsupported)}</b>'
            f'{"" if unsupported is None else " N"}</div>'
            f'<div id="harp-contact-forces"><small>contact forces (f_n, cone) {html.escape(each or "-")}</small></div>')


def state(locked: str, single: float | None) -> str:
    """A whole HARP: the locked state (``#harp-locked``), and with both locked the payload of one
    snake carrying everything (``#harp-single``)."""
    alone = (f'; one snake alone <span id="harp-single">{newtons(single)}</span>{"" if single is None else " N"}'
             if locked == "both" else "")
    return f'<div>locked <b id="harp-locked">{html.escape(locked)}</b>{alone}</div>'


def gait(depth: int, number: int, step, note: str) -> str:
    """The gait scrubber's step: its payload (``#harp-gait-payload``), action, state and links;
    or ``note`` (why there is none)."""
    if step is None:
        return f'<div>gait depth {depth}, step {number}: <span id="harp-gait-payload">-</span> ({html.escape(note)})</div>'
    pay = "failed" if step.status == "failed" else newtons(step.payload)
    return (f'<div>gait depth {depth}, step {number}: <b id="harp-gait-payload">{pay}</b>'
            f'{" N" if step.bounded and step.status != "failed" else ""} <small>({html.escape(step.action)}, '
            f'{step.locked} locked, outer {step.outer_links} / inner {step.inner_links} links)</small></div>')
