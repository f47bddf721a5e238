"""The ``uncertainty:`` block of a problem file: which parameters are uncertain, and how.

Per parameter, exactly one of

    normal: [mean, std]      a Gaussian (std >= 0), truncated to the parameter's range
    uniform: [lo, hi]        uniform on [lo, hi] (lo <= hi)
    interval: [lo, hi]       unknown within [lo, hi]: the box of the guaranteed payload
                             (Monte Carlo samples it uniformly)

for the parameters

    friction, contact_radius, ring_radius, tendon_radius, link_mass   the values themselves (SI)
    tensions            an error added to each of the file's tensions, in N; with
                        ``relative: true`` a fraction of it (T_k (1 + e)). One spec for every
                        tendon, or a list of K specs (``null`` for an exact tendon)
    joint_angles_deg    a per-joint error in degrees (the mold's tolerance): each joint's bend
                        vector phi_i (cos theta_i, sin theta_i) gets two independent errors,
                        about its y and z axes, each drawn from the spec
    loads               the known loads' forces (``loads:``, docs/model.md §3.1): an error in N
                        added to each world component of the force (three independent errors
                        per load); with ``relative: true`` one factor per load, f (1 + e). One
                        spec for every load, or a list of one per load (``null`` for an exact one)

One value per sample is shared by every link (friction, radii, mass): the links of one robot
are molded of one material at one size; the tensions and the joint angles are per tendon and
per joint. docs/guide/uncertainty.md states the semantics in full.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from . import _checks as check
from ..errors import ProblemError
from .robot import MIN_LENGTH

#: The distributions a parameter may have.
KINDS = ("normal", "uniform", "interval")
#: Robot fields that may be uncertain (one value per sample), and the least value each may take.
ROBOT_PARAMETERS = {"friction": 0.0, "contact_radius": MIN_LENGTH, "ring_radius": MIN_LENGTH,
                    "tendon_radius": MIN_LENGTH, "link_mass": 0.0, "tendon_friction": 0.0}
#: The inner snake's fields and its central cable (a whole HARP, docs/model.md §9: they need a
#: ``robot.inner`` block), the values themselves (SI; ``inner_tension`` in N, not an error), and
#: the least value each may take. ``inner.load_share`` also stays <= 1 and takes bounded specs only.
INNER_PARAMETERS = {"inner.contact_radius": MIN_LENGTH, "inner.ring_radius": MIN_LENGTH, "inner.friction": 0.0,
                    "inner.link_mass": 0.0, "inner.channel_length": MIN_LENGTH, "inner.tendon_friction": 0.0,
                    "inner.load_share": 0.0, "inner_tension": 0.0}
#: Every key the block accepts, in the order its inputs are drawn (the inner ones after the
#: outer robot's, so that a block without them draws as it always did).
PARAMETERS = (*ROBOT_PARAMETERS, *INNER_PARAMETERS, "tensions", "joint_angles_deg", "loads")
#: The parameters whose spec may be one per tendon / load (a list) and relative.
PER_ENTRY = ("tensions", "loads")
#: Least values: a strict bound (> low) for these, >= low for the rest.
_STRICT = ("friction", "inner.friction")
#: Largest joint-angle error (deg): beyond it the tolerance is not a tolerance.
MAX_ANGLE_ERROR_DEG = 90.0


@dataclass(frozen=True)
class Spec:
    """One parameter's distribution: ``kind`` with its two numbers ``a, b``.

    Parameters
    ----------
    kind : {"normal", "uniform", "interval"}
        ``normal``: a, b = mean, std (truncated to the parameter's range); ``uniform``: lo, hi;
        ``interval``: lo, hi, unknown within (a box for the guarantee; Monte Carlo samples it
        uniformly).
    a, b : float
        Its numbers.
    relative : bool
        Only for tensions: the error is a fraction of each tension, T_k (1 + e).

    Raises
    ------
    ProblemError
        If the kind is unknown, std < 0 or lo > hi.

    Examples
    --------
    >>> from harp_nlp.model.uncertainty import Spec
    >>> Spec("interval", 0.52, 0.64).bounded, Spec("normal", 0.58, 0.03).bounded
    (True, False)
    """

    kind: str
    a: float
    b: float
    relative: bool = False

    @property
    def bounded(self) -> bool:
        """Whether the spec has a finite range (uniform, interval): a box for the guarantee."""
        return self.kind != "normal"

    @property
    def range(self) -> tuple[float, float]:
        """[lo, hi] of a bounded spec."""
        return (self.a, self.b)

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {self.kind: [self.a, self.b]}
        if self.relative:
            out["relative"] = True
        return out

    def describe(self) -> str:
        return f"{self.kind}({self.a:g}, {self.b:g})" + (" relative" if self.relative else "")

    @classmethod
    def from_dict(cls, data: Any, key: str, relative_ok: bool = False) -> "Spec":
        allowed = KINDS + (("relative",) if relative_ok else ())
        if not isinstance(data, Mapping):
            raise ProblemError(f"expected a distribution such as {{normal: [mean, std]}}, "
                               f"{{uniform: [lo, hi]}} or {{interval: [lo, hi]}}, got {check._show(data)}",
                               key=key)
        for k in data:
            if k == "relative" and not relative_ok:
                raise ProblemError("relative is only for tensions and loads", key=f"{key}.relative")
            if k not in allowed:
                raise ProblemError(f"unknown distribution '{k}' (allowed: {', '.join(allowed)})",
                                   key=f"{key}.{k}")
        kinds = [k for k in data if k in KINDS]
        if len(kinds) != 1:
            raise ProblemError(f"give exactly one of {', '.join(KINDS)} (given: {', '.join(kinds) or 'none'})",
                               key=key)
        kind = kinds[0]
        a, b = check.numbers(data[kind], f"{key}.{kind}", length=2)
        relative = data.get("relative", False)
        if not isinstance(relative, bool):
            raise ProblemError(f"expected true or false, got {check._show(relative)}", key=f"{key}.relative")
        return cls(kind, a, b, relative).checked(key)

    def checked(self, key: str) -> "Spec":
        """Itself, or ProblemError naming ``key`` (std < 0, lo > hi)."""
        if self.kind not in KINDS:
            raise ProblemError(f"unknown distribution '{self.kind}' (allowed: {', '.join(KINDS)})", key=key)
        where = f"{key}.{self.kind}"
        for i, x in enumerate((self.a, self.b)):
            object.__setattr__(self, "ab"[i], check.number(x, f"{where}[{i}]"))
        if not isinstance(self.relative, bool):
            raise ProblemError(f"expected true or false, got {check._show(self.relative)}", key=f"{key}.relative")
        if self.kind == "normal" and self.b < 0:
            raise ProblemError(f"std must be >= 0, got {self.b:g}", key=where)
        if self.kind != "normal" and self.a > self.b:
            raise ProblemError(f"lo must be <= hi, got [{self.a:g}, {self.b:g}]", key=where)
        return self


@dataclass(frozen=True)
class Uncertainty:
    """The uncertain parameters of a problem: the ``uncertainty:`` block of a problem file.

    Parameters
    ----------
    specs : dict or sequence of (name, Spec)
        A name of :data:`PARAMETERS` -> its :class:`Spec` (``tensions``: one Spec for every tendon,
        or a tuple of one Spec or None per tendon). It is kept as sorted pairs, so equal blocks
        compare equal.

    Raises
    ------
    ProblemError
        If a name is unknown (with its near miss), or a spec does not fit its parameter.

    Examples
    --------
    >>> from harp_nlp.model.uncertainty import Spec, Uncertainty
    >>> u = Uncertainty((("friction", Spec("normal", 0.58, 0.03)),))
    >>> u.to_dict()
    {'friction': {'normal': [0.58, 0.03]}}
    """

    specs: tuple[tuple[str, Any], ...] = ()

    def __post_init__(self) -> None:
        specs = dict(self.specs)
        for name, spec in specs.items():
            key = f"uncertainty.{name}"
            if name not in PARAMETERS:
                raise ProblemError(_unknown(name), key=key)
            if name in PER_ENTRY and isinstance(spec, (tuple, list)):
                for k, s in enumerate(spec):
                    if s is not None:
                        _spec(s, f"{key}[{k}]").checked(f"{key}[{k}]")
                        _check_range(name, s, f"{key}[{k}]")
                spec = tuple(spec)
            else:
                _spec(spec, key).checked(key)
                _check_range(name, spec, key)
            specs[name] = spec
        order = {n: i for i, n in enumerate(PARAMETERS)}
        object.__setattr__(self, "specs", tuple(sorted(specs.items(), key=lambda kv: order[kv[0]])))

    def __getitem__(self, name: str) -> Any:
        return dict(self.specs)[name]

    def __contains__(self, name: str) -> bool:
        return name in dict(self.specs)

    def __bool__(self) -> bool:
        return bool(self.specs)

    def items(self):
        return iter(self.specs)

    def with_spec(self, name: str, spec: Any) -> "Uncertainty":
        """The block with ``name`` set to ``spec`` (a command-line option over the file)."""
        specs = dict(self.specs)
        specs[name] = spec
        return Uncertainty(tuple(specs.items()))

    def tension_specs(self, tendons: int) -> tuple[Spec | None, ...]:
        """One spec (or None) per tendon."""
        spec = dict(self.specs).get("tensions")
        return spec if isinstance(spec, tuple) else (spec,) * tendons

    def load_specs(self, loads: int) -> tuple[Spec | None, ...]:
        """One spec (or None) per known load."""
        spec = dict(self.specs).get("loads")
        return spec if isinstance(spec, tuple) else (spec,) * loads

    def check(self, tensions: tuple[float, ...], loads: int = 0) -> None:
        """Checks that need the problem: one spec per tendon (per load) in a list, a ``loads`` spec
        only with known loads, and no interval that takes a tension below 0 (a tendon cannot push)."""
        spec = dict(self.specs).get("loads")
        if spec is not None and not loads:
            raise ProblemError("the problem has no known loads (a 'loads:' list)", key="uncertainty.loads")
        if isinstance(spec, tuple) and len(spec) != loads:
            raise ProblemError(f"expected {loads} specs (one per load, null for an exact one), got {len(spec)}",
                               key="uncertainty.loads")
        spec = dict(self.specs).get("tensions")
        if spec is None:
            return
        K = len(tensions)
        if isinstance(spec, tuple) and len(spec) != K:
            raise ProblemError(f"expected {K} specs (one per tendon, null for an exact one), "
                               f"got {len(spec)}", key="uncertainty.tensions")
        for k, (s, T) in enumerate(zip(self.tension_specs(K), tensions)):
            if s is not None and T + (s.a * T if s.relative else s.a) < 0:
                key = "uncertainty.tensions" + (f"[{k}]" if isinstance(spec, tuple) else "")
                what = "mean" if s.kind == "normal" else "lo"
                raise ProblemError(f"{what} = {s.a:g}{'' if s.relative else ' N'} takes tension {k + 1} "
                                   f"({T:g} N) below 0", key=f"{key}.{s.kind}")

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for name, spec in self.specs:
            out[name] = ([None if s is None else s.to_dict() for s in spec] if isinstance(spec, tuple)
                         else spec.to_dict())
        return out

    def describe(self) -> str:
        """One line, e.g. ``friction ~ normal(0.58, 0.03); tensions + normal(0, 1) N``."""
        parts = []
        for name, spec in self.specs:
            if name in PER_ENTRY:
                specs = spec if isinstance(spec, tuple) else (spec,)
                text = ", ".join("exact" if s is None else s.describe() for s in specs)
                unit = "" if all(s is None or s.relative for s in specs) else " N"
                what = "tensions" if name == "tensions" else "load forces"
                parts.append(f"{what} + {text}{unit}" + (" each" if not isinstance(spec, tuple) else ""))
            elif name == "joint_angles_deg":
                parts.append(f"joint angles + {spec.describe()} deg per joint and axis")
            else:
                parts.append(f"{name} ~ {spec.describe()}")
        return "; ".join(parts)

    @classmethod
    def from_dict(cls, data: Any, key: str = "uncertainty") -> "Uncertainty":
        if data is None:
            return cls()
        if not isinstance(data, Mapping):
            raise ProblemError(f"expected a mapping of parameters to distributions, got {check._show(data)}",
                               key=key)
        specs = {}
        for name, value in data.items():
            k = f"{key}.{name}"
            if name not in PARAMETERS:
                raise ProblemError(_unknown(str(name)), key=k)
            if name in PER_ENTRY and isinstance(value, list):
                if len(value) > 1000:
                    raise ProblemError("too many specs (one per tendon or load)", key=k)
                specs[name] = tuple(None if v is None else Spec.from_dict(v, f"{k}[{i}]", relative_ok=True)
                                    for i, v in enumerate(value))
            else:
                specs[name] = Spec.from_dict(value, k, relative_ok=name in PER_ENTRY)
        return cls(tuple(specs.items()))


def _spec(spec: Any, key: str) -> Spec:
    if not isinstance(spec, Spec):
        raise ProblemError(f"expected a Spec, got {check._show(spec)}", key=key)
    return spec


def _unknown(name: str) -> str:
    import difflib

    near = difflib.get_close_matches(name, PARAMETERS, n=1, cutoff=0.6)
    hint = f"did you mean '{near[0]}'?" if near else f"allowed: {', '.join(PARAMETERS)}"
    return f"unknown parameter '{name}' ({hint})"


def _check_range(name: str, spec: Spec, key: str) -> None:
    """A spec's numbers within the parameter's range: a normal's mean, a range's lo."""
    where = f"{key}.{spec.kind}"
    if spec.relative and name not in PER_ENTRY:
        raise ProblemError("relative is only for tensions and loads", key=f"{key}.relative")
    if name in ROBOT_PARAMETERS or name in INNER_PARAMETERS:
        low = {**ROBOT_PARAMETERS, **INNER_PARAMETERS}[name]
        value = spec.a
        strict = name in _STRICT
        if (value <= low) if (strict and low == 0.0) else (value < low):
            what = "mean" if spec.kind == "normal" else "lo"
            bound = "> 0" if strict and low == 0.0 else f">= {low:g}"
            raise ProblemError(f"{what} must be {bound} (a {name.replace('_', ' ').replace('.', ' ')}), "
                               f"got {value:g}", key=where)
    if name == "inner.load_share" and (spec.kind == "normal" or spec.b > 1):
        raise ProblemError("a share is within [0, 1]: give {interval: [lo, hi]} or {uniform: [lo, hi]} "
                           "with hi <= 1", key=where)
    if name == "joint_angles_deg" and not max(abs(spec.a), abs(spec.b)) <= MAX_ANGLE_ERROR_DEG:
        raise ProblemError(f"errors beyond {MAX_ANGLE_ERROR_DEG:g} deg are not a tolerance", key=where)
    if name == "tensions" and spec.relative and spec.kind != "normal" and spec.a < -1:
        raise ProblemError(f"a relative error below -1 makes a negative tension, got lo = {spec.a:g}",
                           key=where)
