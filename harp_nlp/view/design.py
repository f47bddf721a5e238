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

from ..errors import ProblemError
from ..model import shapes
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

    ``kind`` is ``"slider"`` (``low``/``high``/``step``), ``"dropdown"`` (``options``),
    ``"text"`` (comma-separated numbers) or ``"checkbox"``; ``group`` the folder it sits in.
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


@dataclass
class Readout:
    """What the page shows after a solve. ``load`` (N) is where ``utilisation`` is evaluated:
    the payload when "at the payload" is on, else the load slider's value."""

    result: Result
    load: float
    utilisation: np.ndarray          #: per joint, max(F_f / mu_f F_N, |M_t| / mu_m F_N); inf: lift-off
    time_s: float                    #: s, solve + utilisation

    @property
    def payload(self) -> float | None:
        return self.result.payload

    def payload_text(self) -> str:
        """The payload to four decimals, as ``harp-nlp solve`` prints it."""
        p = self.result.payload
        if self.result.status == "failed":
            return "failed"
        return "unbounded" if p is None else f"{p:.4f}"


@dataclass
class Design:
    """The problem on the page and the page-only settings (load, method)."""

    problem: Problem
    method: str = "closed-form"
    load: float = 0.0                #: N, the load slider
    at_payload: bool = True          #: colour at the payload (else at ``load``)
    history: list[str] = field(default_factory=list)

    # -- controls ---------------------------------------------------------------------------
    def controls(self) -> list[Control]:
        """Every widget, in page order: tensions, load, robot, problem choices, shape, method."""
        p, r = self.problem, self.problem.robot
        out = []
        for k, (t, a) in enumerate(zip(p.tensions, r.tendon_angles_deg)):
            out.append(Control(f"tensions[{k}]", f"T{k + 1} ({a:g}°) [N]", "slider", t, "tensions",
                               0.0, max(100.0, math.ceil(t)), 0.5))
        out += [Control("load", "load F [N]", "slider", self.load, "load", 0.0,
                        max(10.0, math.ceil(self.load)), 0.01),
                Control("at_payload", "colour at the payload", "checkbox", self.at_payload, "load"),
                Control("load_direction", "load direction", "text", _csv(p.load_direction), "load"),
                Control("gravity", "gravity [m/s²]", "text", _csv(p.gravity), "load")]
        for name, label, lo, hi, step in _ROBOT_SLIDERS:
            v = getattr(r, name)
            out.append(Control(f"robot.{name}", label, "slider", v, "robot", lo, max(hi, v), step))
        for name, label, options in _PROBLEM_CHOICES:
            out.append(Control(name, label, "dropdown", getattr(p, name), "robot", options=options))
        out += self.shape_controls()
        out.append(Control("method", "method", "dropdown", self.method, "method", options=VIEW_METHODS))
        return out

    def shape_controls(self) -> list[Control]:
        """The shape form and its parameters, or a (phi, theta) slider pair per joint."""
        (form, args), = self.problem.shape.spec.items()
        n, limit = self.problem.robot.links, self.problem.robot.max_bend_deg or 30.0
        out = [Control("shape.form", "shape", "dropdown", form, "shape", options=shapes.FORMS)]
        if form == "joints_deg":
            for i, (phi, theta) in enumerate(args):
                out += [Control(f"shape.joints_deg[{i}][0]", f"φ{i + 1} [°]", "slider", phi, "joints",
                                -max(limit, abs(phi)), max(limit, abs(phi)), 0.1),
                        Control(f"shape.joints_deg[{i}][1]", f"θ{i + 1} [°]", "slider", theta, "joints",
                                min(-180.0, theta), max(180.0, theta), 1.0)]
            return out
        if form == "straight":
            return out
        for name, value in args.items():
            if name == "split":
                out.append(Control("shape.split", "split (joints bent +)", "slider", value, "shape", 0, n, 1))
            elif name == "bend_deg":
                out.append(Control("shape.bend_deg", "bend [°]", "slider", value, "shape",
                                   -max(limit, abs(value)), max(limit, abs(value)), 0.1))
            else:
                label = {"direction_deg": "direction [°]", "twist_deg": "twist [°/joint]"}[name]
                out.append(Control(f"shape.{name}", label, "slider", value, "shape",
                                   min(-180.0, value), max(180.0, value), 1.0))
        return out

    # -- changes ----------------------------------------------------------------------------
    def set(self, key: str, value: Any) -> bool:
        """Apply one control's value; return whether the controls' layout changed (a new shape
        form). A bad value raises :class:`ProblemError` naming ``key`` and changes nothing."""
        p = self.problem
        try:
            if key.startswith("tensions["):
                k = int(key[len("tensions["):-1])
                t = list(p.tensions)
                t[k] = _number(value)
                self.problem = replace(p, tensions=tuple(t))
            elif key == "load":
                load = _number(value)
                if not load >= 0:
                    raise ProblemError(f"must be >= 0, got {value!r}")
                self.load = load
            elif key == "at_payload":
                self.at_payload = bool(value)
            elif key == "method":
                if value not in VIEW_METHODS:
                    raise ProblemError(f"choose from {', '.join(VIEW_METHODS)}, got {value!r}")
                self.method = value
            elif key in ("load_direction", "gravity"):
                try:
                    v = _numbers(value, 3)
                except ProblemError as e:             # named as the problem file names it
                    raise ProblemError(e.message, key={"load_direction": "load.direction"}.get(key, key)) from None
                self.problem = replace(p, **{key: v})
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
        """Take a planned problem (its shape and tensions) as the design."""
        self.problem = problem

    # -- answers ----------------------------------------------------------------------------
    def readout(self, method: str = "closed-form") -> Readout:
        """Solve the current problem with ``method``; the utilisation at the current load."""
        start = time.perf_counter()
        result = solve(self.problem, method=method)
        load = (result.payload or 0.0) if self.at_payload else self.load
        with np.errstate(all="ignore"):
            util = utilisation(self.problem, load)
        return Readout(result, load, util, time.perf_counter() - start)

    def problem_yaml(self) -> str:
        """The current problem as a problem file (what ``harp-nlp solve`` reads)."""
        return yaml.safe_dump(self.problem.to_dict(), sort_keys=False, default_flow_style=None)


def _number(value: Any) -> float:
    x = float(value)
    if not math.isfinite(x):
        raise ProblemError(f"expected a finite number, got {value!r}")
    return x


def _numbers(text: Any, length: int) -> tuple[float, ...]:
    parts = str(text).replace(" ", "").strip("[]()").split(",")
    try:
        v = tuple(float(s) for s in parts)
    except ValueError:
        v = ()
    if len(v) != length or not all(math.isfinite(x) for x in v):
        raise ProblemError(f"expected {length} comma-separated numbers, got {str(text)!r}")
    return v


def _csv(v: Any) -> str:
    return ",".join(f"{x:g}" for x in v)
