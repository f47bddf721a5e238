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
from dataclasses import replace
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from ..errors import HarpError, ProblemError
from ..model.problem import Problem, load_problem
from . import page, scene
from .design import Control, Design, Readout, walk

_TENDON, _LOAD, _GRAVITY, _WEAK = (60, 60, 60), (220, 20, 60), (70, 110, 220), (255, 0, 0)
#: A loose snake (its cables slack: it carries nothing), known point loads, a contact's support.
_LOOSE, _KNOWN, _SUPPORT = (175, 175, 175), (200, 120, 20), (40, 150, 90)
_PLANNED = (230, 120, 200)
#: One NLP or plan at a time in the process: the built IPOPT programs are shared by every tab
#: (so is the whole-snake program that a closed-form readout with contacts runs: two tabs at once
#: crashed the process in casadi).
_HEAVY = threading.Lock()
#: Where the target gizmo starts, in snake lengths: within reach, beside and below the middle of
#: the straight snake, clear of its tip and of the load arrow hanging from it.
TARGET = np.array([0.55, 0.4, -0.4])


class Viewer:
    """A running viewer: ``url``, ``port``, ``sessions`` (one per open tab); :meth:`stop`."""

    def __init__(self, problem: Problem, host: str = "127.0.0.1", port: int = 8080,
                 obstacles: Sequence[Sequence[float]] = (), file: str = ""):
        import viser

        _check_host(host)
        self.problem, self.file = problem, file
        #: The open list: the problem files in the folder of ``file`` (the shipped problems for
        #: ``harp-nlp view problems/straight.yaml``); none without a file.
        self.folder = Path(file).parent if file not in ("", "-") else None
        self.files = sorted(p.name for p in self.folder.glob("*.yaml")) if self.folder else []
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
    """One tab: its :class:`Design`, widgets, scene nodes and worker thread.

    Every redraw leaves the scene as a fresh tab opened on the same design would draw it
    (:meth:`scene_state` is what tests compare): a shape, link count or geometry change redraws
    the snake from nothing, the weakest-link marker is removed when there is no weakest link,
    and a plan is dropped (its pink snake removed) when it fails or the design changes.
    """

    def __init__(self, viewer: Viewer, client: Any):
        self.viewer, self.client = viewer, client
        self.design = Design(viewer.problem)
        self._start_load()
        self.lock = threading.RLock()
        self.worker = ThreadPoolExecutor(max_workers=1, thread_name_prefix="harp-view")
        self.generation = 0
        self.widgets: dict[str, Any] = {}
        self.boxes: dict[str, Any] = {}
        self.folders: list[Any] = []
        self.closed = False
        self.last: Readout | None = None
        self.update_ms: list[float] = []
        self.drawn: dict[str, dict[str, Any]] = {}
        self.gravity: tuple[float, ...] | None = None
        self.invalid: dict[str, str] = {}             #: control key -> its message
        self.errors: list[str] = []                   #: messages not tied to one box (a solve, a file)
        self.readout_text = ""
        self.planned: Any = None
        self.gait_pending: Problem | None = None     #: the design whose gait the worker computes
        self.last_label = "closed form"

    def _readout(self) -> Readout:
        """The closed-form readout; with contacts under :data:`_HEAVY` (an IPOPT program)."""
        with _HEAVY if self.design.problem.contacts else contextlib.nullcontext():
            return self.design.readout(gait=False)

    def _start_load(self) -> None:
        try:
            self.design.load = round(self._readout().payload or 0.0, 2)
        except HarpError:                             # refresh() will show the message
            self.design.load = 0.0

    @property
    def name(self) -> str:
        return self.design.problem.name or self.viewer.file or "problem"

    # -- layout -----------------------------------------------------------------------------
    def start(self) -> None:
        gui, c = self.client.gui, self.client
        with self.lock:
            self.header_html = gui.add_html("", order=0)
            self.title_html = gui.add_html(page.STYLE + page.title_setter(self.name), order=1)
            self.chart_html = gui.add_html("", order=2)
            self.legend_html = gui.add_html(page.legend(), order=3)
            with gui.add_folder("file", order=4):
                self.undo_button = gui.add_button("Undo", disabled=True)
                self.undo_button.on_click(lambda _: self._undo())
                self.reset_button = gui.add_button("Reset to file")
                self.reset_button.on_click(lambda _: self._reset())
                if self.viewer.files:
                    self.open_menu = gui.add_dropdown("open", options=[_SHIPPED_PROMPT, *self.viewer.files],
                                                      initial_value=_SHIPPED_PROMPT)
                    self.open_menu.on_update(lambda e: self._open_listed(e))
                self.upload = gui.add_upload_button("Open a problem file…", mime_type=".yaml,.yml,.json")
                self.upload.on_upload(lambda e: self._open_upload(e.target.value))
                self.save_button = gui.add_button("Save problem")
                self.save_button.on_click(lambda _: self._save())
                self.picture_button = gui.add_button("Save picture")
                self.picture_button.on_click(lambda _: self._picture())
            self._build_controls()
            with gui.add_folder("plan to a target", order=_PLAN_ORDER):
                self.plan_button = gui.add_button("plan")
                self.plan_button.on_click(lambda _: self._plan())
                self.adopt_button = gui.add_button("use the planned shape", disabled=True)
                self.adopt_button.on_click(lambda _: self._adopt())
                self.plan_html = gui.add_html(_PLAN_PROMPT)
            L = self.design.problem.robot.length
            self.target = c.scene.add_transform_controls("/target", scale=0.25 * L, disable_rotations=True,
                                                         position=TARGET * L)
            for k, ob in enumerate(self.viewer.obstacles):
                c.scene.add_icosphere(f"/obstacles/{k}", radius=ob[3], color=(230, 100, 0), opacity=0.5,
                                      position=ob[:3])
            c.camera.position = (0.5 * L, -1.3 * L, 0.5 * L)
            c.camera.look_at = (0.5 * L, 0.0, 0.0)
            c.camera.up_direction = (0.0, 0.0, 1.0)
            self.refresh()

    def _build_controls(self) -> None:
        """(Re)build every control folder from the design's rows, in their places."""
        for folder in self.folders:
            folder.remove()
        self.folders, self.widgets, self.boxes = [], {}, {}
        groups: dict[str, list[Control]] = {}
        for ctl in self.design.controls():
            groups.setdefault(ctl.group, []).append(ctl)
        for k, group in enumerate(("tensions", "load", "robot", "harp", "contacts", "design", "shape", "joints",
                                   "method")):
            if group in groups:
                title = {"design": "design (robot geometry)", "joints": "shape: joint angles",
                         "harp": "whole HARP: state and gait", "contacts": "contacts along the body"}.get(group, group)
                folder = self.client.gui.add_folder(title, order=_CONTROLS_ORDER + k)
                self.folders.append(folder)
                with folder:
                    for ctl in groups[group]:
                        self._add(ctl)

    def _add(self, ctl: Control) -> None:
        gui = self.client.gui
        if ctl.kind in ("slider", "number"):            # a validated number box; a slider under it
            box = gui.add_text(ctl.label, initial_value=_text(ctl.value), hint=ctl.hint)
            box.on_update(lambda e, key=ctl.key: e.client is not None and self.change(key, e.target.value))
            self.boxes[ctl.key] = box
            if ctl.kind == "number":
                self.widgets[ctl.key] = box
                return
            cast = int if ctl.integer else float
            w = gui.add_slider("", min=cast(ctl.low), max=cast(ctl.high), step=cast(ctl.step),
                               initial_value=cast(min(max(ctl.value, ctl.low), ctl.high)), hint=ctl.hint)
            w.on_update(lambda e, key=ctl.key, step=ctl.step:
                        e.client is not None and self.change(key, e.target.value, step))
        elif ctl.kind == "dropdown":
            w = gui.add_dropdown(ctl.label, options=list(ctl.options), initial_value=str(ctl.value))
            w.on_update(lambda e, key=ctl.key: e.client is not None and self.change(key, e.target.value))
        elif ctl.kind == "checkbox":
            w = gui.add_checkbox(ctl.label, initial_value=bool(ctl.value))
            w.on_update(lambda e, key=ctl.key: e.client is not None and self.change(key, e.target.value))
        else:
            w = gui.add_text(ctl.label, initial_value=str(ctl.value), hint=ctl.hint or None)
            w.on_update(lambda e, key=ctl.key: e.client is not None and self.change(key, e.target.value))
        self.widgets[ctl.key] = w

    def _sync(self, typed: str | None = None) -> None:
        """Widgets to the design's values (not the box being typed in); a slider's span grows
        to a value typed beyond it. Server-side assignments do not call back (``e.client`` is None)."""
        for ctl in self.design.controls():
            box, w = self.boxes.get(ctl.key), self.widgets.get(ctl.key)
            if box is not None and ctl.key != typed:
                box.value = _text(ctl.value)
            if w is not None and w is not box and ctl.kind == "slider":
                if ctl.high > w.max:
                    w.max = ctl.high
                if ctl.low < w.min:
                    w.min = ctl.low
                w.value = min(max(ctl.value, w.min), w.max)
            elif w is not None and box is None and ctl.key != typed and ctl.kind in ("dropdown", "checkbox"):
                w.value = ctl.value

    # -- changes ----------------------------------------------------------------------------
    def change(self, key: str, value: Any, step: float | None = None) -> None:
        """One widget's new value: apply, solve with the closed form, show the number, redraw."""
        start = time.perf_counter()
        if step is not None:                          # the slider's own grid: 35.5, not 35.50000001
            value = round(float(value), max(0, -math.floor(math.log10(step))) + 1)
        with self.lock:
            if self.closed:
                return
            try:
                relayout = self.design.set(key, value)
            except ProblemError as e:
                self.invalid[key] = str(e)
                self._header()
                return
            self.invalid.pop(key, None)
            self._drop_plan()
            if relayout:
                self._build_controls()
            else:
                self._sync(typed=key if step is None else None)
            self.refresh()
            self.update_ms.append(1e3 * (time.perf_counter() - start))
            del self.update_ms[:-200]

    def _changed_wholesale(self) -> None:
        """After undo, reset or open: every widget anew, the scene redrawn."""
        self.invalid.clear()
        self._drop_plan()
        self._build_controls()
        self.title_html.content = page.STYLE + page.title_setter(self.name)
        self.refresh()

    def refresh(self) -> None:
        """Closed form now (the number is sent first, the scene after it); the NLP afterwards
        on the worker when it is the method."""
        self.generation += 1
        self.undo_button.disabled = not self.design.undo_stack
        try:
            r = self._readout()
        except HarpError as e:
            self.errors = [str(e)]
            self._header()
            return
        self.errors = []
        self.last = r
        self._show(r, "closed form")
        self.client.flush()                           # the readout in a GUI-only batch: shown at once
        self._draw(r)
        if self.design.gait_stale and self.gait_pending is not self.design.problem:
            self.gait_pending = self.design.problem   # the gait once per design, off the keypress
            self.worker.submit(self._gait, self.design.problem)
        if self.design.method == "nlp":
            gen = self.generation
            self.readout_text += "<div><small>NLP (IPOPT) running…</small></div>"
            self._header()
            self.worker.submit(self._nlp, gen)

    def _nlp(self, gen: int) -> None:
        try:
            with _HEAVY:
                r = self.design.readout("nlp")
        except HarpError as e:
            with self.lock:
                if gen == self.generation and not self.closed:
                    self.errors = [f"NLP: {e}"]
                    self._header()
            return
        with self.lock:
            if gen == self.generation and not self.closed:
                self._show(r, "NLP (IPOPT)")
                self._draw(r)

    def _gait(self, problem: Problem) -> None:
        """The gait of ``problem`` (the closed form), then the readout again if it is still the design."""
        if problem is not self.design.problem:        # the design moved on meanwhile: its own job follows
            return
        answer = walk(problem)
        with self.lock:
            if self.closed or problem is not self.design.problem:
                return
            self.design.keep_gait(problem, answer)
            if self.last is not None:
                self.last.gait, self.last.gait_note = self.design.gait_entry(compute=False)
                self._show(self.last, self.last_label)

    def _header(self) -> None:
        messages = [*self.invalid.values(), *self.errors]
        if self.invalid:
            messages.append("not solved: the design keeps its last valid value")
        self.header_html.content = page.header(self.name, self.readout_text, messages)

    def _show(self, r: Readout, label: str) -> None:
        res, p, more = r.result, self.design.problem, ""
        self.last, self.last_label = r, label
        if res.contact_forces is not None or res.payload_unsupported is not None:
            more += page.support(res.payload_unsupported, res.contact_forces or [])
        if res.locked is not None:
            more += page.state(res.locked, res.payload_single)
            if self.design.gait_depth:
                more += page.gait(min(self.design.gait_depth, p.robot.links), self.design.gait_step, r.gait,
                                  r.gait_note)
        self.readout_text = page.readout(r.payload_text(), res.payload is not None, label, res.weakest_link,
                                         res.binding, r.load, 1e3 * r.time_s, more)
        self._header()
        self.chart_html.content = page.bars(res.per_link, res.weakest_link)

    # -- undo, reset, open ------------------------------------------------------------------
    def _undo(self) -> None:
        with self.lock:
            if self.design.undo():
                self._changed_wholesale()

    def _reset(self) -> None:
        with self.lock:
            self.design.reset()
            self._changed_wholesale()

    def open(self, problem: Problem) -> None:
        """Edit another problem in this tab (what the open list and the upload do)."""
        with self.lock:
            self.design.open(problem)
            self._start_load()
            self._changed_wholesale()

    def _open_listed(self, event: Any) -> None:
        name = event.target.value
        if event.client is None or name == _SHIPPED_PROMPT:
            return
        self._open_file(lambda: load_problem(self.viewer.folder / name))
        event.target.value = _SHIPPED_PROMPT

    def _open_upload(self, upload: Any) -> None:
        self._open_file(lambda: problem_from_upload(upload.content, upload.name))

    def _open_file(self, read: Callable[[], Problem]) -> None:
        """Open what ``read`` returns; a bad file is a message naming it (the design stays)."""
        try:
            problem = read()
        except ProblemError as e:
            with self.lock:
                self.errors = [str(e)]
                self._header()
            return
        self.open(problem)

    # -- drawing ----------------------------------------------------------------------------
    def _draw(self, r: Readout, prefix: str = "/snake", colours: np.ndarray | None = None,
              problem: Problem | None = None) -> None:
        """Send what changed: link colours always; the snake from nothing when its geometry
        changed; the weakest-link marker whenever the weakest link did (removed when none)."""
        s = self.client.scene
        problem = self.design.problem if problem is None else problem
        n = problem.robot.links
        rgb = _colours(r.utilisation, n) if colours is None else colours
        irgb = _colours(r.inner_utilisation, n) if colours is None else colours
        drawn = self.drawn.setdefault(prefix, {})
        key = (problem.shape.phi.tobytes(), problem.shape.theta.tobytes(), problem.load_point,
               problem.load_direction, problem.robot, problem.gravity, problem.load_link, problem.loads,
               problem.contacts)
        weak = r.result.weakest_link
        with self.client.atomic():
            if drawn.get("key") != key:
                s.remove_by_name(prefix)
                g = scene.geometry(problem)
                links, inner = [], []
                for i in range(len(g.origins) - 1):      # link i spans O_{i-1} .. O_i
                    a, b = g.origins[i], g.origins[i + 1]
                    pose = dict(height=g.link_length, cast_shadow=False, receive_shadow=False,
                                wxyz=tuple(scene.quaternion_z_to(b - a)), position=tuple((a + b) / 2))
                    links.append(s.add_cylinder(f"{prefix}/link{i + 1}", radius=g.contact_radius,
                                                color=tuple(int(x) for x in rgb[i]), opacity=0.4, **pose))
                    if prefix == "/snake" and problem.robot.inner is None:
                        links[-1].on_click(lambda e, link=i + 1: self._clicked(link))
                    if problem.robot.inner is not None:   # the inner snake in its outer one (§9.1)
                        inner.append(s.add_cylinder(f"{prefix}/inner/link{i + 1}",
                                                    radius=problem.robot.inner.contact_radius,
                                                    color=tuple(int(x) for x in irgb[i]), opacity=0.9, **pose))
                if inner:                                # its central cable along the axis
                    s.add_line_segments(f"{prefix}/inner/cable",
                                        points=scene.segments(g.origins[None]).astype(np.float32),
                                        colors=_TENDON, thickness=0.0004)
                s.add_point_cloud(f"{prefix}/joints", points=g.origins[:-1].astype(np.float32),
                                  colors=(20, 20, 20), point_size=0.0015, point_shape="circle")
                s.add_line_segments(f"{prefix}/tendons", points=scene.segments(g.tendons).astype(np.float32),
                                    colors=_TENDON, thickness=0.0004)
                if prefix == "/snake":
                    u = np.asarray(problem.load_direction) * 0.2 * g.length
                    s.add_arrows("/snake/load", points=np.array([[g.tip, g.tip + u]], dtype=np.float32),
                                 colors=_LOAD, shaft_radius=0.0008, head_radius=0.002, head_length=0.005)
                    s.add_label("/snake/load/label", "load", position=tuple(g.tip + u))
                    self._known(problem, g)
                    self._frame(problem)
                drawn.clear()
                drawn.update(key=key, links=links, rgb=rgb.copy(), inner=inner, irgb=irgb.copy(), origins=g.origins,
                             weak=_NOTHING, forces=_NOTHING)
            else:
                for name, handles in (("rgb", drawn["links"]), ("irgb", drawn["inner"])):
                    for handle, old, new in zip(handles, drawn[name], rgb if name == "rgb" else irgb):
                        if (old != new).any():
                            handle.color = tuple(int(x) for x in new)
                drawn["rgb"], drawn["irgb"] = rgb.copy(), irgb.copy()
            if prefix == "/snake" and problem.contacts:
                forces = r.result.contact_forces
                state = None if forces is None else tuple(f.force for f in forces)
                if drawn["forces"] != state:
                    drawn["forces"] = state
                    self._support(problem, forces)
            if prefix == "/snake" and drawn["weak"] != weak:
                if drawn["weak"] not in (_NOTHING, None):
                    s.remove_by_name("/snake/weakest")
                drawn["weak"] = weak
                if weak is not None:
                    R = problem.robot.contact_radius
                    s.add_icosphere("/snake/weakest", radius=1.35 * R, color=_WEAK, wireframe=True,
                                    cast_shadow=False, receive_shadow=False,
                                    position=tuple(drawn["origins"][weak - 1]))
                    s.add_label("/snake/weakest/label", f"weakest link {weak}", position=(0.0, 0.0, 2.0 * R))

    def _known(self, problem: Problem, g: scene.SnakeGeometry) -> None:
        """Known point loads (arrows along their forces, 0.15 L long, labelled in N) and each
        contact's point and normal (an arrow from the environment into the robot, labelled with
        its mu_e and cap)."""
        s, L = self.client.scene, g.length
        for k, load in enumerate(problem.loads):
            at = scene.point_on_link(g, load)
            f = np.asarray(load.force)
            size = float(np.linalg.norm(f))
            if size > 0:
                s.add_arrows(f"/snake/loads/{k}", points=np.array([[at, at + 0.15 * L * f / size]], dtype=np.float32),
                             colors=_KNOWN, shaft_radius=0.0006, head_radius=0.0016, head_length=0.004)
            s.add_label(f"/snake/loads/{k}/label", f"load {k + 1}: {size:.3g} N", position=tuple(at))
        for k, c in enumerate(problem.contacts):
            at = scene.point_on_link(g, c)
            nrm = np.asarray(c.normal)
            s.add_arrows(f"/snake/contacts/{k}", points=np.array([[at - 0.08 * L * nrm, at]], dtype=np.float32),
                         colors=_SUPPORT, shaft_radius=0.0004, head_radius=0.0012, head_length=0.003)
            s.add_label(f"/snake/contacts/{k}/label", f"contact {k + 1}",
                        position=tuple(at - 0.08 * L * nrm))

    def _support(self, problem: Problem, forces: Sequence[Any] | None) -> None:
        """The certified contact forces: arrows ending at their points, a force at the cap
        0.2 L long, coloured by cone utilisation (viridis; above 1 the slip colour)."""
        s = self.client.scene
        s.remove_by_name("/snake/support")
        if not forces:
            return
        g = scene.geometry(problem)
        for k, (c, f) in enumerate(zip(problem.contacts, forces)):
            at, v = scene.point_on_link(g, c), np.asarray(f.force)
            if not np.linalg.norm(v) > 0:
                continue
            tail = at - 0.2 * g.length * v / max(c.max_force, 1e-12)
            rgb = scene.colours(np.array([f.cone_utilisation]))[0]
            s.add_arrows(f"/snake/support/{k}", points=np.array([[tail, at]], dtype=np.float32),
                         colors=tuple(int(x) for x in rgb), shaft_radius=0.0009, head_radius=0.0022,
                         head_length=0.005)

    def _clicked(self, link: int) -> None:
        """A click on link ``link``: a contact there, where "click a link to add a contact" is on."""
        if self.design.click_adds:
            self.change("add_contact", link)

    def _frame(self, problem: Problem) -> None:
        """The world axes and base marker at the base, a scale bar and the grid under the snake,
        the gravity arrow: all sized by the snake's length."""
        s, L = self.client.scene, problem.robot.length
        s.remove_by_name("/frame")
        s.add_frame("/frame/axes", axes_length=0.15 * L, axes_radius=0.004 * L, origin_radius=0.008 * L)
        s.add_label("/frame/axes/label", "x y z (m)", position=(0.0, 0.0, 0.17 * L))
        s.add_box("/frame/base", color=(90, 90, 90), dimensions=(0.02 * L, 0.12 * L, 0.12 * L),
                  position=(-0.01 * L, 0.0, 0.0), cast_shadow=False, receive_shadow=False)
        s.add_label("/frame/base/label", "base", position=(0.0, 0.0, -0.08 * L))
        bar = scene.scale_bar(L)
        y, z = -0.25 * L, -0.3 * L
        s.add_line_segments("/frame/scale", points=np.array([[[0.0, y, z], [bar, y, z]]], dtype=np.float32),
                            colors=(0, 0, 0), thickness=0.002 * L)
        s.add_label("/frame/scale/label", f"{1e3 * bar:g} mm", position=(bar / 2, y, z))
        s.add_grid("/frame/grid", width=2 * L, height=2 * L, cell_size=scene.scale_bar(L) / 2,
                   position=(0.5 * L, 0, z))
        g = np.asarray(problem.gravity)
        norm = float(np.linalg.norm(g))
        if norm > 0:
            base = np.array([0.0, 0.3 * L, 0.3 * L])
            s.add_arrows("/frame/gravity", points=np.array([[base, base + 0.2 * L * g / norm]], dtype=np.float32),
                         colors=_GRAVITY, shaft_radius=0.0008, head_radius=0.002, head_length=0.005)
            s.add_label("/frame/gravity/label", f"g = {norm:.3g} m/s²", position=tuple(base))

    def scene_state(self) -> dict[str, tuple]:
        """Every scene node this tab's server holds, with what it draws (kind, pose, colour,
        geometry): equal for two tabs exactly when they draw the same scene."""
        out = {}
        for name, handle in list(self.client.scene._handle_from_node_name.items()):
            impl = handle._impl
            if impl.removed:
                continue
            props = {k: (v.tobytes() if isinstance(v, np.ndarray) else v)
                     for k, v in vars(impl.props).items()}
            out[name] = (type(impl.props).__name__, tuple(np.round(impl.position, 12)),
                         tuple(np.round(impl.wxyz, 12)), impl.visible, repr(sorted(props.items())))
        return out

    # -- plan, save -------------------------------------------------------------------------
    def _plan(self) -> None:
        target = tuple(float(x) for x in self.target.position)
        self.plan_html.content = f"<small>planning to {_vec(target)} m…</small>"
        self.plan_button.disabled = True
        design = Design(self.design.problem)                # a copy: the sliders may move meanwhile
        gen = self.generation
        self.worker.submit(self._run_plan, design, target, gen)

    def _run_plan(self, design: Design, target: tuple[float, ...], gen: int) -> None:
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
            if gen != self.generation:                      # the design changed meanwhile
                plan, text = None, '<div id="harp-plan">plan dropped: the design changed meanwhile</div>'
            self.plan_html.content = text
            self._drop_plan(keep_text=True)
            if plan is not None:
                self.planned = plan
                self.adopt_button.disabled = False
                n = plan.problem.robot.links
                self._draw(Readout(_closed(plan.problem), 0.0, np.zeros(n), 0.0), prefix="/planned",
                           colours=np.tile(_PLANNED, (n, 1)).astype(np.uint8), problem=plan.problem)

    def _drop_plan(self, keep_text: bool = False) -> None:
        """No plan: the pink snake removed, "use the planned shape" off."""
        if self.planned is not None or "/planned" in self.drawn:
            self.planned = None
            self.client.scene.remove_by_name("/planned")
            self.drawn.pop("/planned", None)
            self.adopt_button.disabled = True
        if not keep_text:                                   # "no plan: ..." was for the old design too
            self.plan_html.content = _PLAN_PROMPT

    def _adopt(self) -> None:
        with self.lock:
            plan = self.planned
            if plan is None:
                return
            self.design.adopt(plan.problem)
            self._changed_wholesale()

    def _save(self) -> None:
        with self.lock:
            text = self.design.problem_yaml()
        self.client.send_file_download(f"{_file_name(self.name)}.yaml", text.encode(), save_immediately=True)

    def _picture(self) -> None:
        """The canvas as a PNG download, at the browser's canvas size."""
        from PIL import Image

        try:
            w, h = _canvas_size(self.client)
            image = self.client.get_render(height=h, width=w, transport_format="png", timeout=30)
        except Exception as e:  # noqa: BLE001 - a tab that closed or never answered: say so
            with self.lock:
                self.errors = [f"Save picture: the browser gave no picture ({type(e).__name__})"]
                self._header()
            return
        out = io.BytesIO()
        Image.fromarray(np.asarray(image)).save(out, format="PNG")
        self.client.send_file_download(f"{_file_name(self.name)}.png", out.getvalue(), save_immediately=True)

    def close(self) -> None:
        with self.lock:
            self.closed = True
            self.widgets.clear()
            self.boxes.clear()
        self.worker.shutdown(wait=False, cancel_futures=True)


def problem_from_upload(data: bytes, name: str) -> Problem:
    """An uploaded problem file, read by :func:`~harp_nlp.load_problem` (bounded, YAML 1.2,
    named after the file's stem) from a scratch copy; a :class:`ProblemError` names ``name``."""
    import tempfile

    safe = _file_name(Path(name).name)
    with tempfile.TemporaryDirectory(prefix="harp-view-") as tmp:
        path = Path(tmp) / safe
        path.write_bytes(data)
        try:
            problem = load_problem(path)
        except ProblemError as e:
            raise e.with_file(name) from None
    return problem if problem.name != path.stem else replace(problem, name=Path(name).stem)


def _canvas_size(client: Any) -> tuple[int, int]:
    """The browser's canvas size, px (viser's camera reports the aspect; height from its
    image_height where known, else 720)."""
    cam = client.camera
    h = int(getattr(cam, "image_height", 0) or 720)
    w = int(getattr(cam, "image_width", 0) or round(h * float(cam.aspect)))
    return w, h


def _file_name(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name).strip("_") or "problem"


def _text(value: Any) -> str:
    """A number box's text: ``35``, ``0.58``, ``0.0085`` (what ``{:g}`` would not round)."""
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return repr(float(value)).removesuffix(".0")


#: The plan folder's text before any plan.
_PLAN_PROMPT = "<small>drag the target gizmo, then press plan</small>"
#: The open list's first entry (nothing chosen).
_SHIPPED_PROMPT = "(choose a problem)"
#: Where the control folders and the plan folder sit in the panel (viser's ``order``).
_CONTROLS_ORDER, _PLAN_ORDER = 10, 50
#: The weakest-link marker's state before anything is drawn (None: drawn as "no weakest link").
_NOTHING = object()


def _check_host(host: str) -> None:
    """Refuse an address this machine cannot listen on, before viser tries (it retries 1000
    ports and then waits forever)."""
    try:
        family, kind, _, _, address = socket.getaddrinfo(host, 0, type=socket.SOCK_STREAM)[0]
        with socket.socket(family, kind) as s:
            s.bind(address[:2] if family == socket.AF_INET else address)
    except (OSError, UnicodeError) as e:
        raise ProblemError(f"cannot listen on {host!r} ({getattr(e, 'strerror', None) or e})", key="host") from None


def _colours(utilisation: np.ndarray | None, n: int) -> np.ndarray:
    """Each link's colour (:func:`.scene.colours`), or the loose snake's grey (None)."""
    return np.tile(_LOOSE, (n, 1)).astype(np.uint8) if utilisation is None else scene.colours(utilisation)


def _closed(problem: Problem):
    from ..solvers.solve import solve
    return solve(problem, method="closed-form")


def _vec(v: Sequence[float]) -> str:
    return "(" + ", ".join(f"{x:.4f}" for x in v) + ")"


