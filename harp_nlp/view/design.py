"""The designer's state, without any browser: the problem being edited, the controls that edit
it, and the readout of one solve (payload, weakest link, binding, per-link payloads and each
link's friction utilisation at the current load).

Every control is a :class:`Control` row of :func:`controls`; the page builds one widget per row
and sends its value to :meth:`Design.set`, which makes a new :class:`~harp_nlp.Problem`, so a
bad value is refused by the problem's own checks (a :class:`~harp_nlp.ProblemError` naming the
key) and the design keeps its last good state. A new robot or problem field is one more row
(see ``_ROBOT_SLIDERS`` and ``_PROBLEM_CHOICES``).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np
import yaml

from .. import limits
from ..errors import ProblemError
from ..model import shapes
from ..model.body_contacts import BodyContact
from ..model.inner import BOTH, INNER, LOCKED_STATES
from ..model.problem import Problem
from ..model.robot import Robot
from ..solvers.result import Result
from ..solvers.solve import solve
from ..studies.plots import utilisation

#: Methods the page offers: the closed form follows every change; the NLP runs on demand.
VIEW_METHODS = ("closed-form", "nlp")

#: Default parameters of a shape form chosen on the page (deg; split: half the joints).
FORM_DEFAULTS = {"arc": {"bend_deg": 3.0, "direction_deg": 0.0},
                 "s_curve": {"bend_deg": 3.0, "direction_deg": 0.0},
                 "helix": {"bend_deg": 3.0, "twist_deg": 18.0, "direction_deg": 0.0}}

#: The range of a typed angle (bend, direction, twist, joint angles, tendon angles), deg.
ANGLE_DEG = (-360.0, 360.0)

#: The robot's lengths in the "design" folder: (field, label).
_DESIGN_LENGTHS = (("link_length", "link length [m]"), ("channel_length", "channel length [m]"),
                   ("contact_radius", "contact radius r_o [m]"), ("ring_radius", "ring radius r_c [m]"),
                   ("tendon_radius", "tendon radius r [m]"))

#: Page keys that a problem file names otherwise.
_FILE_KEYS = {"load_direction": "load.direction", "load_point": "load.point"}

#: A contact added by clicking a link (docs/guide/viewer.md, "Loads and contacts"): at the link's
#: origin (its frame's (0, 0, 0), the convention of load.point), its normal opposite to gravity
#: (+z without gravity), its friction mu_e and cap from the "new contact" boxes, which start at
#: the shipped problems/resting_on_tissue.yaml's 0.3 and 0.5 N.
NEW_CONTACT_FRICTION, NEW_CONTACT_MAX_FORCE = 0.3, 0.5
#: Keys whose consecutive changes are separate undo steps (each click adds a contact).
_NO_MERGE = ("add_contact",)
#: The gait's steps per depth (docs/model.md §9.4); at the last depth only steps 1 and 2.
GAIT_STEPS = 6


def _has(cls: type, name: str) -> bool:
    return name in {f.name for f in fields(cls)}


#: Robot fields with a slider: (field, label, minimum, maximum, step). Tendon friction (issue 15)
#: is one where the model has it.
_ROBOT_SLIDERS: tuple[tuple[str, str, float, float, float], ...] = (
    ("friction", "friction μ_f", 0.01, 1.5, 0.01),
    *((("tendon_friction", "tendon friction μ_t", 0.0, 1.0, 0.01),) if _has(Robot, "tendon_friction") else ()))


def _tendon_states() -> tuple[str, ...]:
    from ..model.tendons import TENDON_STATES  # type: ignore[import-not-found]
    return tuple(TENDON_STATES)


#: Problem fields with a dropdown: (field, label, options); the tendon state where the model has it.
_PROBLEM_CHOICES: tuple[tuple[str, str, tuple[str, ...]], ...] = (
    (("tendon_state", "tendon state", _tendon_states()),) if _has(Problem, "tendon_state") else ())


@dataclass(frozen=True)
class Control:
    """One widget of the page: ``key`` is what :meth:`Design.set` receives.

    ``kind`` is ``"slider"`` (a slider over ``low``..``high`` in ``step``s, with a number box
    under it), ``"number"`` (a number box alone), ``"dropdown"`` (``options``), ``"text"``
    (comma-separated numbers) or ``"checkbox"``; ``group`` the folder it sits in. ``name`` is
    the field in messages (``T1: not a number``); ``valid`` the closed range a typed value must
    fall in (the limits table, :mod:`harp_nlp.limits`; None: any finite number), in ``unit``.
    """

    key: str
    label: str
    kind: str
    value: Any
    group: str
    low: float = 0.0
    high: float = 1.0
    step: float = 1.0
    options: tuple[str, ...] = ()
    name: str = ""
    valid: tuple[float, float] | None = None
    unit: str = ""
    integer: bool = False

    @property
    def hint(self) -> str:
        """The range shown on hover, e.g. ``0 to 1000 N``."""
        if self.valid is None:
            return self.name
        return f"{self.name}: {_range(self.valid, self.unit)}"


@dataclass
class Readout:
    """What the page shows after a solve. ``load`` (N) is where ``utilisation`` is evaluated:
    the payload when "at the payload" is on, else the load slider's value."""

    result: Result
    load: float
    utilisation: np.ndarray | None   #: per joint, max(F_f / mu_f F_N, |M_t| / mu_m F_N); inf: lift-off;
                                     #: the outer snake's (None: loose, in the inner state)
    time_s: float                    #: s, solve + utilisation
    inner_utilisation: np.ndarray | None = None   #: the inner snake's (None: none, or loose)
    gait: Any = None                 #: the scrubber's GaitStep (None: scrubber unused or no step)
    gait_note: str = ""              #: why there is no step, or the gait's error

    @property
    def payload(self) -> float | None:
        return self.result.payload

    def payload_text(self) -> str:
        """The payload to four decimals, as ``harp-nlp solve`` prints it."""
        p = self.result.payload
        if self.result.status == "failed":
            return "failed"
        return "unbounded" if p is None else f"{p:.4f}"


@dataclass(frozen=True)
class State:
    """What one undo step restores: the problem and the page-only settings."""

    problem: Problem
    method: str
    load: float
    at_payload: bool


#: Undo steps kept per tab.
UNDO_DEPTH = 100


@dataclass
class Design:
    """The problem on the page and the page-only settings (load, method), with an undo stack
    and the file's problem to reset to.

    Every :meth:`set` that changes something is one undo step, except that consecutive changes
    of one control merge into one (typing ``50`` in a box sends ``5`` then ``50``; one undo
    goes back to the value before the ``5``).
    """

    problem: Problem
    method: str = "closed-form"
    load: float = 0.0                #: N, the load slider
    at_payload: bool = True          #: colour at the payload (else at ``load``)
    original: Problem | None = None  #: what "Reset to file" restores (default: ``problem``)
    undo_stack: list[State] = field(default_factory=list)
    click_adds: bool = False         #: a click on a link adds a contact there
    new_friction: float = NEW_CONTACT_FRICTION     #: mu_e of a contact added by a click
    new_max_force: float = NEW_CONTACT_MAX_FORCE   #: N, its cap
    gait_depth: int = 0              #: the gait scrubber's depth (0: unused, the gait not computed)
    gait_step: int = 1               #: its step, 1..6
    _last_key: str | None = None
    _gait: tuple[Any, Any] | None = None          #: (problem, Gait or the error): once per design

    def __post_init__(self) -> None:
        if self.original is None:
            self.original = self.problem

    # -- controls ---------------------------------------------------------------------------
    def controls(self) -> list[Control]:
        """Every widget, in page order: tensions, load, robot, problem choices, shape, method."""
        p, r = self.problem, self.problem.robot
        force = limits.VIEW_FORCE_N
        out = []
        for k, (t, a) in enumerate(zip(p.tensions, r.tendon_angles_deg)):
            out.append(Control(f"tensions[{k}]", f"T{k + 1} ({a:g}°) [N]", "slider", t, "tensions",
                               0.0, _span(100.0, t), 0.5, name=f"T{k + 1}", valid=force, unit="N"))
        out += [Control("load", "load F [N]", "slider", self.load, "load", 0.0, _span(10.0, self.load), 0.01,
                        name="load F", valid=force, unit="N"),
                Control("at_payload", "colour at the payload", "checkbox", self.at_payload, "load"),
                Control("load_direction", "load direction", "text", _csv(p.load_direction), "load",
                        name="load direction"),
                Control("load_point", "load point [m]", "text", _csv(p.load_point), "load", name="load point",
                        valid=(-limits.VIEW_LENGTH_M[1], limits.VIEW_LENGTH_M[1]), unit="m"),
                Control("gravity", "gravity [m/s²]", "text", _csv(p.gravity), "load", name="gravity")]
        for name, label, lo, hi, step in _ROBOT_SLIDERS:
            v = getattr(r, name)
            valid = limits.VIEW_FRICTION if name == "friction" else (0.0, limits.VIEW_FRICTION[1])
            out.append(Control(f"robot.{name}", label, "slider", v, "robot", lo, _span(hi, v), step,
                               name=label, valid=valid))
        for name, label, options in _PROBLEM_CHOICES:
            out.append(Control(name, label, "dropdown", getattr(p, name), "robot", options=options))
        out += self.harp_controls() if r.inner is not None else self.contact_controls()
        out += self.design_controls()
        out += self.shape_controls()
        out.append(Control("method", "method", "dropdown", self.method, "method", options=VIEW_METHODS))
        return out

    def harp_controls(self) -> list[Control]:
        """A whole HARP (folder "whole HARP"): the locked state, the central cable's tension,
        and the gait scrubber (depth 1..n, step 1..6; docs/model.md §9.4)."""
        p, n = self.problem, self.problem.robot.links
        t = p.inner_tension
        return [Control("locked", "locked state", "dropdown", p.locked, "harp", options=LOCKED_STATES),
                Control("inner_tension", "inner cable T_i [N]", "slider", t, "harp", 0.0, _span(100.0, t), 0.5,
                        name="inner cable", valid=limits.VIEW_FORCE_N, unit="N"),
                Control("gait.depth", "gait depth", "slider", self.gait_depth or n, "harp", 1, n, 1,
                        name="gait depth", valid=(1, n), integer=True),
                Control("gait.step", "gait step", "slider", self.gait_step, "harp", 1, GAIT_STEPS, 1,
                        name="gait step", valid=(1, GAIT_STEPS), integer=True)]

    def contact_controls(self) -> list[Control]:
        """Contacts along the body (folder "contacts"): each contact's friction mu_e (a slider)
        and cap, then clicking a link to add one and the new contact's mu_e and cap."""
        out, mu, force = [], limits.VIEW_CONTACT_FRICTION, limits.VIEW_FORCE_N
        for k, c in enumerate(self.problem.contacts):
            out += [Control(f"contacts[{k}].friction", f"contact {k + 1} (link {c.link}) μ_e", "slider", c.friction,
                            "contacts", 0.0, _span(1.0, c.friction), 0.01, name=f"contact {k + 1} μ_e", valid=mu),
                    Control(f"contacts[{k}].max_force", f"contact {k + 1} max force [N]", "number", c.max_force,
                            "contacts", name=f"contact {k + 1} max force", valid=force, unit="N")]
        return out + [
            Control("click_adds", "click a link to add a contact", "checkbox", self.click_adds, "contacts"),
            Control("new_contact.friction", "new contact μ_e", "number", self.new_friction, "contacts",
                    name="new contact μ_e", valid=mu),
            Control("new_contact.max_force", "new contact max force [N]", "number", self.new_max_force, "contacts",
                    name="new contact max force", valid=force, unit="N")]

    def design_controls(self) -> list[Control]:
        """The robot's geometry (folder "design"): number boxes in SI units, ranges from the
        limits table."""
        r = self.problem.robot
        out = [Control("robot.links", "links", "number", r.links, "design", name="links",
                       valid=(1, limits.MAX_LINKS), integer=True)]
        for name, label in _DESIGN_LENGTHS:
            out.append(Control(f"robot.{name}", label, "number", getattr(r, name), "design", name=label.split(" [")[0],
                               valid=limits.VIEW_LENGTH_M, unit="m"))
        out += [Control("robot.link_mass", "link mass [kg]", "number", r.link_mass, "design", name="link mass",
                        valid=limits.VIEW_LINK_MASS_KG, unit="kg"),
                Control("robot.tendon_angles_deg", "tendon angles [°]", "text", _csv(r.tendon_angles_deg), "design",
                        name="tendon angles", valid=ANGLE_DEG, unit="°")]
        return out

    def shape_controls(self) -> list[Control]:
        """The shape form and its parameters, or a (phi, theta) slider pair per joint."""
        (form, args), = self.problem.shape.spec.items()
        n, limit = self.problem.robot.links, self.problem.robot.max_bend_deg or 30.0
        out = [Control("shape.form", "shape", "dropdown", form, "shape", options=shapes.FORMS)]
        if form == "joints_deg":
            for i, (phi, theta) in enumerate(args):
                out += [Control(f"shape.joints_deg[{i}][0]", f"φ{i + 1} [°]", "slider", phi, "joints",
                                -max(limit, abs(phi)), max(limit, abs(phi)), 0.1, name=f"φ{i + 1}",
                                valid=ANGLE_DEG, unit="°"),
                        Control(f"shape.joints_deg[{i}][1]", f"θ{i + 1} [°]", "slider", theta, "joints",
                                min(-180.0, theta), max(180.0, theta), 1.0, name=f"θ{i + 1}",
                                valid=ANGLE_DEG, unit="°")]
            return out
        if form == "straight":
            return out
        for name, value in args.items():
            if name == "split":
                out.append(Control("shape.split", "split (joints bent +)", "slider", value, "shape", 0, n, 1,
                                   name="split", valid=(0, n), integer=True))
            elif name == "bend_deg":
                out.append(Control("shape.bend_deg", "bend [°]", "slider", value, "shape",
                                   -max(limit, abs(value)), max(limit, abs(value)), 0.1, name="bend",
                                   valid=ANGLE_DEG, unit="°"))
            else:
                label = {"direction_deg": "direction [°]", "twist_deg": "twist [°/joint]"}[name]
                out.append(Control(f"shape.{name}", label, "slider", value, "shape",
                                   min(-180.0, value), max(180.0, value), 1.0, name=label.split(" [")[0],
                                   valid=ANGLE_DEG, unit="°"))
        return out

    # -- changes ----------------------------------------------------------------------------
    def control(self, key: str) -> Control | None:
        """The row of ``key`` (None: a key without a row)."""
        return next((c for c in self.controls() if c.key == key), None)

    def set(self, key: str, value: Any) -> bool:
        """Apply one control's value (a number, or the text of its box); return whether the
        controls' layout changed (a new shape form, link count or tendon count). A bad value
        raises :class:`ProblemError` naming the field (``T1: not a number``) and changes nothing."""
        before = self.state()
        relayout = self._apply(key, value)
        if self.state() != before:
            if key != self._last_key or not self.undo_stack or key in _NO_MERGE:
                self._push(before)
            self._last_key = key
        return relayout

    def _apply(self, key: str, value: Any) -> bool:
        p = self.problem
        ctl = self.control(key)
        try:
            if ctl is not None and ctl.kind in ("slider", "number"):
                value = parse_number(ctl, value)
            if key.startswith("tensions["):
                k = int(key[len("tensions["):-1])
                t = list(p.tensions)
                t[k] = value
                self.problem = replace(p, tensions=tuple(t))
            elif key == "load":
                self.load = _number(value)
            elif key == "at_payload":
                self.at_payload = bool(value)
            elif key == "click_adds":
                self.click_adds = bool(value)
            elif key == "new_contact.friction":
                self.new_friction = value
            elif key == "new_contact.max_force":
                self.new_max_force = value
            elif key == "add_contact":
                return self._add_contact(int(value))
            elif key.startswith("contacts["):
                k, name = int(key[len("contacts["):key.index("]")]), key[key.index("].") + 2:]
                contacts = list(p.contacts)
                contacts[k] = replace(contacts[k], **{name: value})
                self.problem = replace(p, contacts=tuple(contacts))
            elif key == "gait.depth":
                self.gait_depth = int(value)
            elif key == "gait.step":
                self.gait_step = int(value)
                self.gait_depth = self.gait_depth or p.robot.links
            elif key == "locked":
                self.problem = replace(p, locked=value)
            elif key == "inner_tension":
                self.problem = replace(p, inner_tension=value)
            elif key == "method":
                if value not in VIEW_METHODS:
                    raise ProblemError(f"choose from {', '.join(VIEW_METHODS)}, got {value!r}")
                self.method = value
            elif key in ("load_direction", "gravity", "load_point"):
                try:
                    v = _numbers(value, 3, ctl.valid if ctl else None, ctl.unit if ctl else "")
                except ProblemError as e:             # named as the problem file names it
                    raise ProblemError(e.message, key=_FILE_KEYS.get(key, key)) from None
                self.problem = replace(p, **{key: v})
            elif key == "robot.links":
                return self._set_links(int(value))
            elif key == "robot.tendon_angles_deg":
                return self._set_angles(value, ctl)
            elif key.startswith("robot."):
                robot = replace(p.robot, **{key[len("robot."):]: _number(value)})
                self.problem = replace(p, robot=robot)
            elif key in {name for name, _, _ in _PROBLEM_CHOICES}:
                self.problem = replace(p, **{key: value})
            elif key == "shape.form":
                return self._set_form(str(value))
            elif key.startswith("shape."):
                self.problem = replace(p, shape=self._shape_with(key[len("shape."):], value))
            else:
                raise ProblemError("no such control")
        except ProblemError as e:
            raise ProblemError(e.message, key=e.key or key) from None
        except (TypeError, ValueError) as e:
            raise ProblemError(str(e), key=key) from None
        return False

    def _add_contact(self, link: int) -> bool:
        """A contact on ``link`` (the defaults of :data:`NEW_CONTACT_FRICTION`): at the link's
        origin, its normal opposite to gravity (+z without gravity)."""
        p = self.problem
        if len(p.contacts) >= limits.MAX_CONTACTS:
            raise ProblemError(f"at most {limits.MAX_CONTACTS} contacts (the limit)", key="contacts")
        g = np.asarray(p.gravity, dtype=float)
        normal = tuple(-g) if np.linalg.norm(g) > 0 else (0.0, 0.0, 1.0)
        c = BodyContact(link=link, normal=normal, max_force=self.new_max_force, friction=self.new_friction)
        self.problem = replace(p, contacts=(*p.contacts, c))
        return True

    def _set_links(self, n: int) -> bool:
        """Another link count: the shape's form kept (its parameters; ``joints_deg`` cut or
        padded with straight joints, ``split`` at most ``n``)."""
        p = self.problem
        if n == p.robot.links:
            return False
        self.gait_depth = min(self.gait_depth, n)
        (form, args), = p.shape.spec.items()
        if form == "joints_deg":
            rows = [list(r) for r in args][:n]
            args = rows + [[0.0, 0.0]] * (n - len(rows))
        elif isinstance(args, dict) and "split" in args:
            args = dict(args, split=min(int(args["split"]), n))
        robot = replace(p.robot, links=n)
        self.problem = replace(p, robot=robot, shape=shapes.from_dict({form: args}, n))
        return True

    def _set_angles(self, text: Any, ctl: Control | None) -> bool:
        """New tendon angles: a tendon added takes the last tendon's tension, one removed drops
        its tension."""
        p = self.problem
        valid = ctl.valid if ctl else None
        try:
            angles = _numbers(text, None, valid, "°")
        except ProblemError as e:
            raise ProblemError(e.message, key="tendon angles") from None
        if not 3 <= len(angles) <= limits.MAX_TENDONS:
            raise ProblemError(f"expected 3 to {limits.MAX_TENDONS} angles (the limit), got {len(angles)}",
                               key="tendon angles")
        t = list(p.tensions[:len(angles)])
        t += [t[-1]] * (len(angles) - len(t))
        self.problem = replace(p, robot=replace(p.robot, tendon_angles_deg=angles), tensions=tuple(t))
        return len(angles) != len(p.tensions) or angles != p.robot.tendon_angles_deg

    # -- undo, reset, open ------------------------------------------------------------------
    def state(self) -> State:
        return State(self.problem, self.method, self.load, self.at_payload)

    def _push(self, state: State) -> None:
        self.undo_stack.append(state)
        del self.undo_stack[:-UNDO_DEPTH]

    def _restore(self, state: State) -> None:
        self.problem, self.method, self.load, self.at_payload = (state.problem, state.method, state.load,
                                                                 state.at_payload)
        self._last_key = None

    def undo(self) -> bool:
        """Go back one change (False: nothing to undo)."""
        if not self.undo_stack:
            return False
        self._restore(self.undo_stack.pop())
        return True

    def reset(self) -> None:
        """Back to the file's problem (itself one undo step)."""
        self.open(self.original, keep_original=True)

    def open(self, problem: Problem, keep_original: bool = False) -> None:
        """Edit another problem (an opened or uploaded file: it becomes what reset restores);
        one undo step. The load slider starts at the new payload."""
        if not isinstance(problem, Problem):
            raise ProblemError(f"expected a Problem, got {type(problem).__name__}", key="problem")
        self._push(self.state())
        self.problem = problem
        if not keep_original:
            self.original = problem
        self._last_key = None

    def _shape_with(self, name: str, value: Any) -> shapes.Shape:
        (form, args), = self.problem.shape.spec.items()
        n = self.problem.robot.links
        if form == "joints_deg":
            i, j = (int(s) for s in name[len("joints_deg["):-1].split("]["))
            pairs = [list(row) for row in args]
            pairs[i][j] = _number(value)
            return shapes.from_dict({"joints_deg": pairs}, n)
        args = dict(args)
        args[name] = int(round(_number(value))) if name == "split" else _number(value)
        return shapes.from_dict({form: args}, n)

    def _set_form(self, form: str) -> bool:
        p = self.problem
        (old, _), = p.shape.spec.items()
        if form == old:
            return False
        n = p.robot.links
        if form == "joints_deg":
            pairs = np.round(np.degrees(np.c_[p.shape.phi, p.shape.theta]), 6).tolist()
            spec: dict[str, Any] = {"joints_deg": pairs}
        elif form == "straight":
            spec = {"straight": True}
        elif form in FORM_DEFAULTS:
            spec = {form: dict(FORM_DEFAULTS[form], **({"split": n // 2} if form == "s_curve" else {}))}
        else:
            raise ProblemError(f"choose from {', '.join(shapes.FORMS)}, got {form!r}")
        self.problem = replace(p, shape=shapes.from_dict(spec, n))
        return True

    def plan(self, target: Any, obstacles: Any = ()) -> Any:
        """:func:`~harp_nlp.plan_shape` of the current problem to ``target`` (m) around
        ``obstacles``: a :class:`~harp_nlp.Plan` (payload certified by the closed form).
        Raises :class:`~harp_nlp.PlanError` when it cannot be planned."""
        from ..planning import plan_shape
        return plan_shape(self.problem, tuple(float(x) for x in target), obstacles=obstacles)

    def adopt(self, problem: Problem) -> None:
        """Take a planned problem (its shape and tensions) as the design (one undo step)."""
        self._push(self.state())
        self.problem = problem
        self._last_key = None

    # -- answers ----------------------------------------------------------------------------
    def readout(self, method: str = "closed-form", gait: bool = True) -> Readout:
        """Solve the current problem with ``method``; the utilisation at the current load (with
        contacts, their certified forces held fixed; in the both-locked state,
        :func:`both_utilisation`), and the gait
        scrubber's step once the scrubber is used (``gait=False``: only a gait already computed
        for this design; the page computes it on its worker)."""
        start = time.perf_counter()
        p = self.problem
        result = solve(p, method=method)
        load = (result.payload or 0.0) if self.at_payload else self.load
        forces = None if result.contact_forces is None else [f.force for f in result.contact_forces]
        outer = inner = None
        if p.robot.inner is not None and p.locked == BOTH:
            outer, inner = both_utilisation(p, load, [l.extra.get("outer_share", 1.0) for l in result.links])
        else:
            with np.errstate(all="ignore"):
                util = utilisation(p, load, forces)
            outer, inner = (None, util) if p.locked == INNER else (util, None)
        step, note = self.gait_entry(gait)
        return Readout(result, load, outer, time.perf_counter() - start, inner, step, note)

    @property
    def gait_stale(self) -> bool:
        """The scrubber is in use and the gait of this design is not computed yet."""
        return (self.problem.robot.inner is not None and bool(self.gait_depth)
                and (self._gait is None or self._gait[0] is not self.problem))

    def gait(self) -> Any:
        """:func:`~harp_nlp.walk_gait` of the current problem by the closed form, computed once
        per design (a :class:`ProblemError` is kept as the answer)."""
        if self._gait is None or self._gait[0] is not self.problem:
            self._gait = (self.problem, walk(self.problem))
        return self._gait[1]

    def keep_gait(self, problem: Problem, answer: Any) -> None:
        """Keep ``answer`` (:func:`walk` of ``problem``, computed elsewhere) if ``problem`` is
        still the design's."""
        if problem is self.problem:
            self._gait = (problem, answer)

    def gait_entry(self, compute: bool = True) -> tuple[Any, str]:
        """The scrubber's :class:`~harp_nlp.planning.gait.GaitStep` and a note (None and why
        where there is none; (None, "") before the scrubber is used or without an inner snake;
        ``compute=False`` and no gait yet: (None, "computing…"))."""
        n = self.problem.robot.links
        if self.problem.robot.inner is None or not self.gait_depth:
            return None, ""
        k, s = min(self.gait_depth, n), self.gait_step
        if k == n and s > 2:
            return None, f"depth {n} is the last: only steps 1 and 2 (nothing is left to advance)"
        if not compute and self.gait_stale:
            return None, "computing…"
        gait = self.gait()
        if isinstance(gait, ProblemError):
            return None, f"gait: {gait}"
        return gait.steps[GAIT_STEPS * (k - 1) + s - 1], ""

    def problem_yaml(self) -> str:
        """The current problem as a problem file (what ``harp-nlp solve`` reads)."""
        return yaml.safe_dump(self.problem.to_dict(), sort_keys=False, default_flow_style=None)


#: Shares s of the both-locked colours' scan (the closed-form search's grid, docs/model.md §9.3).
COLOUR_SHARES = 201


def both_utilisation(problem: Problem, load: float, own: Any = None) -> tuple[np.ndarray, np.ndarray]:
    """Each joint's outer and inner contact utilisation at ``load`` (N) with both snakes locked,
    at the share s_i that makes its larger utilisation least (the split of the possible-equilibrium
    criterion, docs/model.md §9.2), of :data:`COLOUR_SHARES` in [0, 1] and ``own`` (each joint's
    share from the solver, at its own payload: exact at the weakest joint), or
    ``robot.inner.load_share``'s."""
    from ..model.contact import contact_state, utilisation as contact_utilisation

    robot = problem.robot
    inner = robot.inner.robot(robot)
    fixed = robot.inner.load_share
    n = robot.links
    if fixed is None:
        grid = np.broadcast_to(np.linspace(0.0, 1.0, COLOUR_SHARES)[:, None], (COLOUR_SHARES, n))
        shares = np.vstack([grid, np.broadcast_to(np.asarray(1.0 if own is None else own, dtype=float), (1, n))])
    else:
        shares = np.full((1, n), 1.0 - fixed)
    wo, wi = problem.shared_parts().contacts(shares)                   # (S, n) joints
    with np.errstate(all="ignore"):
        uo = contact_utilisation(contact_state(*wo.at(load), robot.contact_radius, wo.axis), robot)
        ui = contact_utilisation(contact_state(*wi.at(load), inner.contact_radius, wi.axis), inner)
    best = np.argmin(np.maximum(uo, ui), axis=0)
    j = np.arange(uo.shape[1])
    return uo[best, j], ui[best, j]


def walk(problem: Problem) -> Any:
    """:func:`~harp_nlp.walk_gait` by the closed form, or the :class:`ProblemError` it raises."""
    from ..planning.gait import walk_gait
    try:
        return walk_gait(problem)
    except ProblemError as e:
        return e


def _number(value: Any) -> float:
    x = float(value)
    if not math.isfinite(x):
        raise ProblemError(f"expected a finite number, got {value!r}")
    return x


def parse_number(ctl: Control, value: Any) -> float | int:
    """The value of a number box or slider: text as Python reads a number (``1e9``, ``-0.5``),
    in ``ctl.valid``; a :class:`ProblemError` naming ``ctl.name`` otherwise
    (``T1: not a number``, ``friction μ_f: 19 is above the range 0.01 to 2``)."""
    name = ctl.name or ctl.key
    if isinstance(value, bool):
        raise ProblemError("not a number", key=name)
    try:
        x = float(str(value).strip()) if isinstance(value, str) else float(value)
    except (TypeError, ValueError):
        x = math.nan
    if not math.isfinite(x):
        raise ProblemError("not a number", key=name)
    if ctl.integer:
        if not x.is_integer():
            raise ProblemError(f"not a whole number: {value}", key=name)
        x = int(x)
    if ctl.valid is not None:
        lo, hi = ctl.valid
        if x < lo:
            raise ProblemError(f"{_g(x)}{' ' + ctl.unit if ctl.unit else ''} is below the range "
                               f"{_range(ctl.valid, ctl.unit)}", key=name)
        if x > hi:
            raise ProblemError(f"{_g(x)}{' ' + ctl.unit if ctl.unit else ''} is above the range "
                               f"{_range(ctl.valid, ctl.unit)}", key=name)
    return x


def _numbers(text: Any, length: int | None, valid: tuple[float, float] | None = None,
             unit: str = "") -> tuple[float, ...]:
    parts = str(text).replace(" ", "").strip("[]()").split(",")
    try:
        v = tuple(float(s) for s in parts)
    except ValueError:
        v = ()
    what = f"{length} comma-separated numbers" if length else "comma-separated numbers"
    if (length and len(v) != length) or not v or not all(math.isfinite(x) for x in v):
        raise ProblemError(f"expected {what}, got {str(text)!r}")
    if valid is not None and not all(valid[0] <= x <= valid[1] for x in v):
        raise ProblemError(f"each must be in {_range(valid, unit)}, got {str(text)!r}")
    return v


def _g(x: float) -> str:
    return f"{x:g}"


def _range(valid: tuple[float, float], unit: str) -> str:
    return f"{_g(valid[0])} to {_g(valid[1])}{' ' + unit if unit else ''}"


def _span(default: float, value: float) -> float:
    """A slider's upper end: ``default``, or above the value typed in its box."""
    return float(max(default, math.ceil(value)))


def _csv(v: Any) -> str:
    return ",".join(f"{x:g}" for x in v)
