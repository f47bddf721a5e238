"""The viser server: one :class:`Session` per browser tab (its own design, widgets and scene),
created when the tab connects and dropped when it closes.

Each change runs the closed form at once and sends the scene and the readout; the NLP (method
"nlp") and planning run on the session's worker thread, and only the answer to the latest
change is shown. A bad value shows an inline message and leaves the design as it was.
"""
from __future__ import annotations

import contextlib
import html
import io
import math
import re
import socket
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from typing import Any, Sequence

import numpy as np

from ..errors import HarpError, ProblemError
from ..model.problem import Problem
from . import scene
from .design import Control, Design, Readout

_TENDON, _LOAD, _GRAVITY, _WEAK = (60, 60, 60), (220, 20, 60), (70, 110, 220), (255, 0, 0)
_PLANNED = (230, 120, 200)
#: One NLP or plan at a time in the process: the built IPOPT programs are shared by every tab.
_HEAVY = threading.Lock()
#: Where the target gizmo starts, in snake lengths: within reach, below the straight snake's tip.
TARGET = np.array([0.9, 0.1, -0.3])


class Viewer:
    """A running viewer: ``url``, ``port``, ``sessions`` (one per open tab); :meth:`stop`."""

    def __init__(self, problem: Problem, host: str = "127.0.0.1", port: int = 8080,
                 obstacles: Sequence[Sequence[float]] = (), file: str = ""):
        import viser

        _check_host(host)
        self.problem, self.file = problem, file
        self.obstacles = [tuple(float(x) for x in o) for o in obstacles]
        self.sessions: dict[int, Session] = {}
        self._lock = threading.Lock()
        with contextlib.redirect_stdout(io.StringIO()):    # viser's banner: the caller prints the URL
            self.server = viser.ViserServer(host=host, port=port, verbose=False)
        self.server.gui.configure_theme(control_width="large", show_logo=False)
        # no HDR environment map and no shadow pass: the page stays light in software WebGL
        self.server.scene.configure_environment_map(hdri=None)
        self.server.scene.configure_default_lights(enabled=True, cast_shadow=False)
        self.server.scene.add_light_ambient("/ambient", intensity=1.2)
        self.server.on_client_connect(self._connect)
        self.server.on_client_disconnect(self._disconnect)

    @property
    def port(self) -> int:
        return int(self.server.get_port())

    @property
    def url(self) -> str:
        host = self.server.get_host()
        return f"http://{'127.0.0.1' if host in ('0.0.0.0', '') else host}:{self.port}"

    def _connect(self, client: Any) -> None:
        session = Session(self, client)
        with self._lock:
            self.sessions[client.client_id] = session
        session.start()

    def _disconnect(self, client: Any) -> None:
        with self._lock:
            session = self.sessions.pop(client.client_id, None)
        if session is not None:
            session.close()

    def stop(self) -> None:
        """Close every session and the server (idempotent)."""
        with self._lock:
            sessions, self.sessions = list(self.sessions.values()), {}
        for s in sessions:
            s.close()
        with contextlib.redirect_stdout(io.StringIO()):
            self.server.stop()


class Session:
    """One tab: its :class:`Design`, widgets, scene nodes and worker thread."""

    def __init__(self, viewer: Viewer, client: Any):
        self.viewer, self.client = viewer, client
        self.design = Design(viewer.problem)
        try:
            self.design.load = round(self.design.readout().payload or 0.0, 2)
        except HarpError:                             # refresh() will show the message
            self.design.load = 0.0
        self.lock = threading.RLock()
        self.worker = ThreadPoolExecutor(max_workers=1, thread_name_prefix="harp-view")
        self.generation = 0
        self.widgets: dict[str, Any] = {}
        self.shape_folder: Any = None
        self.closed = False
        self.last: Readout | None = None
        self.update_ms: list[float] = []
        self.drawn: dict[str, dict[str, Any]] = {}
        self.gravity: tuple[float, ...] | None = None

    # -- layout -----------------------------------------------------------------------------
    def start(self) -> None:
        gui, c = self.client.gui, self.client
        with self.lock:
            name = self.design.problem.name or self.viewer.file or "problem"
            gui.add_markdown(f"**harp-nlp view** · {html.escape(name)}")
            self.readout_html = gui.add_html("")
            self.message_html = gui.add_html("")
            self.chart_html = gui.add_html("")
            self.legend_html = gui.add_html(_legend())
            groups: dict[str, list[Control]] = {}
            for ctl in self.design.controls():
                groups.setdefault(ctl.group, []).append(ctl)
            for group in ("tensions", "load", "robot", "method"):
                if group in groups:
                    with gui.add_folder(group):
                        for ctl in groups[group]:
                            self._add(ctl)
            self.shape_folder = gui.add_folder("shape")
            self._build_shape()
            with gui.add_folder("plan to a target"):
                self.plan_button = gui.add_button("plan")
                self.plan_button.on_click(lambda _: self._plan())
                self.adopt_button = gui.add_button("use the planned shape", disabled=True)
                self.adopt_button.on_click(lambda _: self._adopt())
                self.plan_html = gui.add_html("<small>drag the target gizmo, then press plan</small>")
            self.save_button = gui.add_button("Save problem")
            self.save_button.on_click(lambda _: self._save())
            L = self.design.problem.robot.length
            self.target = c.scene.add_transform_controls("/target", scale=0.25 * L, disable_rotations=True,
                                                         position=TARGET * L)
            c.scene.add_grid("/grid", width=2 * L, height=2 * L, cell_size=0.01, position=(0.5 * L, 0, -0.3 * L))
            for k, ob in enumerate(self.viewer.obstacles):
                c.scene.add_icosphere(f"/obstacles/{k}", radius=ob[3], color=(230, 100, 0), opacity=0.5,
                                      position=ob[:3])
            g = np.asarray(self.design.problem.gravity)
            self._gravity(g)
            c.camera.position = (0.5 * L, -1.3 * L, 0.5 * L)
            c.camera.look_at = (0.5 * L, 0.0, 0.0)
            c.camera.up_direction = (0.0, 0.0, 1.0)
            self.refresh()

    def _add(self, ctl: Control) -> None:
        gui = self.client.gui
        if ctl.kind == "slider":
            integer = ctl.step == 1 and float(ctl.value).is_integer() and ctl.key == "shape.split"
            cast = int if integer else float
            w = gui.add_slider(ctl.label, min=cast(ctl.low), max=cast(ctl.high), step=cast(ctl.step),
                               initial_value=cast(ctl.value))
        elif ctl.kind == "dropdown":
            w = gui.add_dropdown(ctl.label, options=list(ctl.options), initial_value=str(ctl.value))
        elif ctl.kind == "checkbox":
            w = gui.add_checkbox(ctl.label, initial_value=bool(ctl.value))
        else:
            w = gui.add_text(ctl.label, initial_value=str(ctl.value))
        step = ctl.step if ctl.kind == "slider" else None
        w.on_update(lambda event, key=ctl.key, step=step: self.change(key, event.target.value, step))
        self.widgets[ctl.key] = w

    def _build_shape(self) -> None:
        for key in [k for k in self.widgets if k.startswith("shape.")]:
            self.widgets.pop(key).remove()
        with self.shape_folder:
            for ctl in self.design.shape_controls():
                self._add(ctl)

    # -- changes ----------------------------------------------------------------------------
    def change(self, key: str, value: Any, step: float | None = None) -> None:
        """One widget's new value: apply, solve with the closed form, redraw."""
        start = time.perf_counter()
        if step is not None:                          # the slider's own grid: 35.5, not 35.50000001
            value = round(float(value), max(0, -math.floor(math.log10(step))) + 1)
        with self.lock:
            if self.closed:
                return
            try:
                relayout = self.design.set(key, value)
            except ProblemError as e:
                self._message(str(e))
                return
            if relayout:
                self._build_shape()
            self._message("")
            self.refresh()
            self.update_ms.append(1e3 * (time.perf_counter() - start))
            del self.update_ms[:-200]

    def refresh(self) -> None:
        """Closed form now; the NLP afterwards on the worker when it is the method."""
        self.generation += 1
        try:
            r = self.design.readout()
        except HarpError as e:
            self._message(str(e))
            return
        self.last = r
        self._draw(r)
        self._show(r, "closed form")
        if self.design.method == "nlp":
            gen = self.generation
            self.readout_html.content += "<div><small>NLP (IPOPT) running…</small></div>"
            self.worker.submit(self._nlp, gen)

    def _nlp(self, gen: int) -> None:
        try:
            with _HEAVY:
                r = self.design.readout("nlp")
        except HarpError as e:
            with self.lock:
                if gen == self.generation and not self.closed:
                    self._message(f"NLP: {e}")
            return
        with self.lock:
            if gen == self.generation and not self.closed:
                self._draw(r)
                self._show(r, "NLP (IPOPT)")

    def _message(self, text: str) -> None:
        self.message_html.content = (f'<div id="harp-message" style="color:#c00">{html.escape(text)}</div>'
                                     if text else "")

    # -- drawing ----------------------------------------------------------------------------
    def _draw(self, r: Readout, prefix: str = "/snake", colours: np.ndarray | None = None,
              problem: Problem | None = None) -> None:
        """Send what changed: link colours always, the shape's nodes only when it moved."""
        s = self.client.scene
        problem = self.design.problem if problem is None else problem
        rgb = scene.viridis(r.utilisation) if colours is None else colours
        drawn = self.drawn.setdefault(prefix, {})
        key = (problem.shape.phi.tobytes(), problem.shape.theta.tobytes(), problem.load_point,
               problem.load_direction, problem.robot.link_length, problem.robot.contact_radius,
               problem.robot.tendon_radius, problem.robot.channel_length)
        weak = r.result.weakest_link
        with self.client.atomic():
            if drawn.get("key") != key:
                g = scene.geometry(problem)
                n = len(g.origins) - 1
                links = []
                for i in range(n):                       # link i spans O_{i-1} .. O_i
                    a, b = g.origins[i], g.origins[i + 1]
                    links.append(s.add_cylinder(
                        f"{prefix}/link{i + 1}", radius=g.contact_radius, height=g.link_length,
                        color=tuple(int(x) for x in rgb[i]), opacity=0.4, cast_shadow=False,
                        receive_shadow=False, wxyz=tuple(scene.quaternion_z_to(b - a)),
                        position=tuple((a + b) / 2)))
                s.add_point_cloud(f"{prefix}/joints", points=g.origins[:-1].astype(np.float32),
                                  colors=(20, 20, 20), point_size=0.0015, point_shape="circle")
                s.add_line_segments(f"{prefix}/tendons", points=scene.segments(g.tendons).astype(np.float32),
                                    colors=_TENDON, thickness=0.0004)
                if prefix == "/snake":
                    u = np.asarray(problem.load_direction) * 0.2 * g.length
                    s.add_arrows("/snake/load", points=np.array([[g.tip, g.tip + u]], dtype=np.float32),
                                 colors=_LOAD, shaft_radius=0.0008, head_radius=0.002, head_length=0.005)
                    s.add_label("/snake/load/label", "load", position=tuple(g.tip + u))
                drawn.update(key=key, links=links, rgb=rgb.copy(), origins=g.origins, weak=None)
            else:
                for handle, old, new in zip(drawn["links"], drawn["rgb"], rgb):
                    if (old != new).any():
                        handle.color = tuple(int(x) for x in new)
                drawn["rgb"] = rgb.copy()
            if prefix == "/snake" and drawn.get("weak", 0) != weak:
                drawn["weak"] = weak
                if weak is not None:
                    R = problem.robot.contact_radius
                    s.add_icosphere("/snake/weakest", radius=1.35 * R, color=_WEAK, wireframe=True,
                                    cast_shadow=False, receive_shadow=False,
                                    position=tuple(drawn["origins"][weak - 1]))
                    s.add_label("/snake/weakest/label", f"weakest: joint {weak}", position=(0.0, 0.0, 2.0 * R))
                else:
                    s.remove_by_name("/snake/weakest")

    def _gravity(self, g: np.ndarray) -> None:
        if self.gravity == tuple(g):
            return
        self.gravity = tuple(g)
        self.client.scene.remove_by_name("/gravity")
        L = self.design.problem.robot.length
        norm = float(np.linalg.norm(g))
        if norm > 0:
            base = np.array([0.0, 0.3 * L, 0.3 * L])
            self.client.scene.add_arrows("/gravity", points=np.array([[base, base + 0.2 * L * g / norm]],
                                                                      dtype=np.float32),
                                         colors=_GRAVITY, shaft_radius=0.0008, head_radius=0.002, head_length=0.005)
            self.client.scene.add_label("/gravity/label", f"g = {norm:.3g} m/s²", position=tuple(base))

    def _show(self, r: Readout, label: str) -> None:
        res = r.result
        weak = "-" if res.weakest_link is None else str(res.weakest_link)
        self.readout_html.content = (
            '<div style="font-size:0.95em;line-height:1.5">'
            f'<div><b>payload</b> <span id="harp-payload" style="font-size:1.3em">{r.payload_text()}</span>'
            f'{" N" if res.payload is not None else ""} <small>({label})</small></div>'
            f'<div>weakest link <b id="harp-weakest">{weak}</b>, binding <b id="harp-binding">'
            f'{html.escape(res.binding or "-")}</b></div>'
            f'<div><small>colours at {r.load:.3f} N · solved in {1e3 * r.time_s:.2f} ms</small></div></div>')
        self.chart_html.content = _bars(res.per_link, res.weakest_link)
        self._gravity(np.asarray(self.design.problem.gravity))

    # -- plan, save -------------------------------------------------------------------------
    def _plan(self) -> None:
        target = tuple(float(x) for x in self.target.position)
        self.plan_html.content = f"<small>planning to {_vec(target)} m…</small>"
        self.plan_button.disabled = True
        design = Design(self.design.problem)                # a copy: the sliders may move meanwhile
        self.worker.submit(self._run_plan, design, target)

    def _run_plan(self, design: Design, target: tuple[float, ...]) -> None:
        try:
            with _HEAVY:
                plan = design.plan(target, self.viewer.obstacles)
        except HarpError as e:
            text = f'<div id="harp-plan" style="color:#c00">no plan: {html.escape(str(e))}</div>'
            plan = None
        else:
            pay = "unbounded" if plan.payload is None else f"{plan.payload:.4f} N"
            text = (f'<div id="harp-plan">planned: payload <b>{pay}</b>, tip error '
                    f'{plan.tip_error:.2e} m ({plan.time_s:.1f} s)</div>')
        with self.lock:
            if self.closed:
                return
            self.plan_button.disabled = False
            self.plan_html.content = text
            self.planned = plan
            self.adopt_button.disabled = plan is None
            if plan is not None:
                n = plan.problem.robot.links
                self._draw(Readout(_closed(plan.problem), 0.0, np.zeros(n), 0.0), prefix="/planned",
                           colours=np.tile(_PLANNED, (n, 1)).astype(np.uint8), problem=plan.problem)

    def _adopt(self) -> None:
        with self.lock:
            plan = getattr(self, "planned", None)
            if plan is None:
                return
            self.design.adopt(plan.problem)
            self.client.scene.remove_by_name("/planned")
            self.drawn.pop("/planned", None)
            for key, ctl in {c.key: c for c in self.design.controls()}.items():
                if key in self.widgets and not key.startswith("shape."):
                    self.widgets[key].value = ctl.value
            self._build_shape()
            self.refresh()

    def _save(self) -> None:
        with self.lock:
            text = self.design.problem_yaml()
            name = re.sub(r"[^A-Za-z0-9_.-]+", "_", self.design.problem.name or "problem").strip("_") or "problem"
        self.client.send_file_download(f"{name}.yaml", text.encode(), save_immediately=True)

    def close(self) -> None:
        with self.lock:
            self.closed = True
            self.widgets.clear()
        self.worker.shutdown(wait=False, cancel_futures=True)


def _check_host(host: str) -> None:
    """Refuse an address this machine cannot listen on, before viser tries (it retries 1000
    ports and then waits forever)."""
    try:
        family, kind, _, _, address = socket.getaddrinfo(host, 0, type=socket.SOCK_STREAM)[0]
        with socket.socket(family, kind) as s:
            s.bind(address[:2] if family == socket.AF_INET else address)
    except (OSError, UnicodeError) as e:
        raise ProblemError(f"cannot listen on {host!r} ({getattr(e, 'strerror', None) or e})", key="host") from None


def _closed(problem: Problem):
    from ..solvers.solve import solve
    return solve(problem, method="closed-form")


def _vec(v: Sequence[float]) -> str:
    return "(" + ", ".join(f"{x:.4f}" for x in v) + ")"


def _legend() -> str:
    """The viridis scale 0..1 as an HTML gradient (the figures' colour bar)."""
    stops = ", ".join(f"rgb({r},{g},{b}) {100 * t:.0f}%"
                      for t, (r, g, b) in zip(np.linspace(0, 1, 6), scene.viridis(np.linspace(0, 1, 6))))
    return ('<div style="font-size:0.8em">friction utilisation max(F_f/μ_f F_N, |M_t|/μ_m F_N)'
            f'<div style="height:10px;background:linear-gradient(to right, {stops})"></div>'
            '<div style="display:flex;justify-content:space-between"><span>0</span><span>0.5</span>'
            '<span>1 (slips)</span></div><span style="color:#c00">○</span> weakest joint</div>')


def _bars(per_link: Sequence[float], weakest: int | None) -> str:
    """Per-joint payloads as an SVG bar chart (unbounded joints hatched grey, weakest red)."""
    v = np.asarray(per_link, dtype=float)
    finite = np.isfinite(v)
    top = float(v[finite].max()) if finite.any() else 1.0
    top = top if top > 0 else 1.0
    W, H, n = 300, 90, len(v)
    w = W / n
    rects = []
    for i, x in enumerate(v):
        h = H if not np.isfinite(x) else H * max(x, 0.0) / top
        colour = "#ddd" if not np.isfinite(x) else ("#e00" if i + 1 == weakest else "#3b75af")
        title = "unbounded" if not np.isfinite(x) else f"{x:.4f} N"
        rects.append(f'<rect x="{i * w + 0.5:.1f}" y="{H - h:.1f}" width="{max(w - 1, 0.5):.1f}" '
                     f'height="{h:.1f}" fill="{colour}"><title>joint {i + 1}: {title}</title></rect>')
    return (f'<div style="font-size:0.8em">per-joint payload (max {top:.3g} N; red: weakest)</div>'
            f'<svg id="harp-bars" viewBox="0 0 {W} {H}" width="100%" height="{H}">{"".join(rects)}</svg>')
