"""Joint-angle generators: the shape of the snake as (phi_i, theta_i), i = 1..n (eq. 4).

``phi`` is the bending angle and ``theta`` the bending-direction angle of joint i
(docs/model.md §2). A :class:`Shape` keeps the problem-file form it was made from (``spec``),
so a problem round-trips to and from YAML. The generators are the problem file's shape forms:
``straight(n)``, ``arc(n, bend_deg, direction_deg)``, ``s_curve(n, bend_deg, direction_deg,
split)``, ``helix(n, bend_deg, twist_deg, direction_deg)`` and ``joints_deg(pairs)``.

Examples
--------
>>> from harp_nlp import shapes
>>> s = shapes.s_curve(4, bend_deg=3, split=2)
>>> s.to_dict()
{'s_curve': {'bend_deg': 3.0, 'direction_deg': 0.0, 'split': 2}}
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _checks as check
from ..errors import ProblemError
from ..limits import MAX_LINKS

#: rad: larger joint angles are refused (they lose every digit of their sine)
MAX_ANGLE = 1e6

#: The shape forms a problem file may give, exactly one at a time.
FORMS = ("straight", "arc", "s_curve", "helix", "joints_deg")


@dataclass(frozen=True, eq=False)
class Shape:
    """Joint angles in rad, one pair (phi_i, theta_i) per joint (eq. 4); ``spec`` is the
    problem-file form.

    Build one with the generators of :mod:`harp_nlp.shapes` or from arrays with
    :meth:`from_radians` or :meth:`from_degrees`. Without a ``spec`` (None or empty) the shape
    is saved as its ``joints_deg`` list, so every shape round-trips through a problem file.

    Parameters
    ----------
    phi : numpy.ndarray
        Bending angles, (n,), rad.
    theta : numpy.ndarray
        Bending-direction angles, (n,), rad.
    spec : dict, optional
        The problem-file form it was made from (``{"arc": {"bend_deg": 3}}``).

    Raises
    ------
    ProblemError
        If an angle is not finite or beyond 1e6 rad, or there are more than ``MAX_LINKS`` joints.

    Examples
    --------
    >>> import harp_nlp
    >>> s = harp_nlp.Shape.from_degrees([3, 3], [0, 90])
    >>> s.joints, round(float(s.phi[0]), 6)           # rad
    (2, 0.05236)
    """

    phi: np.ndarray
    theta: np.ndarray
    spec: dict[str, Any] | None = None

    def __post_init__(self) -> None:
        for name in ("phi", "theta"):
            try:
                a = np.array(getattr(self, name), dtype=float)
            except (TypeError, ValueError):
                raise ProblemError(f"{name} must be an array of numbers", key="shape") from None
            a.setflags(write=False)
            object.__setattr__(self, name, a)
        if self.phi.shape != self.theta.shape or self.phi.ndim != 1:
            raise ProblemError("phi and theta must be 1-D arrays of one length", key="shape")
        if not 1 <= self.phi.size <= MAX_LINKS:
            raise ProblemError(f"needs 1 to {MAX_LINKS} joints, got {self.phi.size}", key="shape")
        for name in ("phi", "theta"):
            a = getattr(self, name)
            bad = np.flatnonzero(~(np.abs(a) <= MAX_ANGLE))
            if bad.size:
                raise ProblemError(f"joint {bad[0] + 1}: {name} must be finite and within "
                                   f"{MAX_ANGLE:g} rad, got {a[bad[0]]}", key="shape")
        if not self.spec:
            object.__setattr__(self, "spec", {"joints_deg": np.degrees(np.c_[self.phi, self.theta]).tolist()})

    @classmethod
    def from_radians(cls, phi: Any, theta: Any) -> "Shape":
        """A shape from bend angles phi_i and bending directions theta_i in rad (eq. 4)."""
        return cls(phi, theta)

    @classmethod
    def from_degrees(cls, phi_deg: Any, theta_deg: Any) -> "Shape":
        """A shape from bend angles and bending directions in degrees (the file's units)."""
        return cls(np.deg2rad(np.asarray(phi_deg, dtype=float)), np.deg2rad(np.asarray(theta_deg, dtype=float)))

    @property
    def joints(self) -> int:
        return self.phi.size

    def to_dict(self) -> dict[str, Any]:
        return dict(self.spec)


def _joints(n: Any) -> int:
    """A joint count, checked before anything of that size is allocated."""
    return check.integer(n, "robot.links", minimum=1, maximum=MAX_LINKS)


def _angles(form: str, **values: Any) -> tuple[float, ...]:
    """A generator's angle arguments (deg), checked as the file's ``shape.FORM.KEY`` are."""
    return tuple(check.number(v, f"shape.{form}.{k}") for k, v in values.items())


def straight(n: int) -> Shape:
    """All joints straight."""
    n = _joints(n)
    return Shape(np.zeros(n), np.zeros(n), {"straight": True})


def arc(n: int, bend_deg: float, direction_deg: float = 0.0) -> Shape:
    """The same (phi, theta) at every joint: a planar circular arc."""
    n, bend_deg, direction_deg = _joints(n), *_angles("arc", bend_deg=bend_deg, direction_deg=direction_deg)
    phi, theta = np.full(n, np.deg2rad(bend_deg)), np.full(n, np.deg2rad(direction_deg))
    return Shape(phi, theta, {"arc": {"bend_deg": bend_deg, "direction_deg": direction_deg}})


def s_curve(n: int, bend_deg: float, direction_deg: float = 0.0, split: int | None = None) -> Shape:
    """+bend at joints 1..split, -bend at joints split+1..n, all in one plane."""
    n, bend_deg, direction_deg = _joints(n), *_angles("s_curve", bend_deg=bend_deg, direction_deg=direction_deg)
    split = n // 2 if split is None else check.integer(split, "shape.s_curve.split")
    if not 0 <= split <= n:
        raise ProblemError(f"must be between 0 and links ({n}), got {split}", key="shape.s_curve.split")
    phi = np.deg2rad(bend_deg) * np.where(np.arange(1, n + 1) <= split, 1.0, -1.0)
    spec = {"s_curve": {"bend_deg": bend_deg, "direction_deg": direction_deg, "split": split}}
    return Shape(phi, np.full(n, np.deg2rad(direction_deg)), spec)


def helix(n: int, bend_deg: float, twist_deg: float, direction_deg: float = 0.0) -> Shape:
    """Constant bend, bending direction advancing by ``twist`` per joint: theta_i = (i-1) twist."""
    n, bend_deg, twist_deg, direction_deg = _joints(n), *_angles(
        "helix", bend_deg=bend_deg, twist_deg=twist_deg, direction_deg=direction_deg)
    theta = np.deg2rad(direction_deg + twist_deg * np.arange(n))
    spec = {"helix": {"bend_deg": bend_deg, "twist_deg": twist_deg, "direction_deg": direction_deg}}
    return Shape(np.full(n, np.deg2rad(bend_deg)), theta, spec)


def joints_deg(pairs: Any) -> Shape:
    """Explicit [[phi_1, theta_1], ..., [phi_n, theta_n]] in degrees."""
    key = "shape.joints_deg"
    if isinstance(pairs, (str, bytes, dict)) or not hasattr(pairs, "__iter__"):
        raise ProblemError("expected a list of [phi_deg, theta_deg] pairs", key=key)
    rows = [check.numbers(p, f"{key}[{i}]", length=2)
            for i, p in enumerate(itertools.islice(pairs, MAX_LINKS + 1))]
    if len(rows) > MAX_LINKS:
        raise ProblemError(f"more than {MAX_LINKS} pairs (the limit of robot.links)", key=key)
    if not rows:
        raise ProblemError("expected at least one [phi_deg, theta_deg] pair", key=key)
    a = np.deg2rad(np.array(rows))
    return Shape(a[:, 0], a[:, 1], {"joints_deg": [list(r) for r in rows]})


def from_dict(data: Any, links: int, key: str = "shape") -> Shape:
    """The shape of a problem file's ``shape:`` section, for a robot of ``links`` joints."""
    data = check.mapping(data, key, FORMS)
    if len(data) != 1:
        given = ", ".join(data) or "none"
        raise ProblemError(f"give exactly one of {', '.join(FORMS)} (given: {given})", key=key)
    (form, args), = data.items()
    k = f"{key}.{form}"
    if form == "straight":
        if args is not True:
            raise ProblemError(f"expected 'true', got {check._show(args)}", key=k)
        return straight(links)
    if form == "joints_deg":
        shape = joints_deg(args)
        if shape.joints != links:
            raise ProblemError(f"expected {links} pairs (one per joint, robot.links), "
                               f"got {shape.joints}", key=k)
        return shape
    params = {"arc": (("bend_deg",), ("direction_deg",)),
              "s_curve": (("bend_deg",), ("direction_deg", "split")),
              "helix": (("bend_deg", "twist_deg"), ("direction_deg",))}[form]
    args = check.mapping(args, k, params[0] + params[1])
    for name in params[0]:
        if name not in args:
            raise ProblemError("missing", key=f"{k}.{name}")
    values = {name: (check.integer(v, f"{k}.{name}", minimum=0) if name == "split"
                     else check.number(v, f"{k}.{name}")) for name, v in args.items()}
    return {"arc": arc, "s_curve": s_curve, "helix": helix}[form](links, **values)
