"""Joint-angle generators: the shape of the snake as (phi_i, theta_i), i = 1..n (eq. 4).

``phi`` is the bending angle and ``theta`` the bending-direction angle of joint i
(MODEL.md §2). A :class:`Shape` keeps the problem-file form it was made from (``spec``),
so a problem round-trips to and from YAML.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _checks as check
from ..errors import ProblemError

#: The shape forms a problem file may give, exactly one at a time.
FORMS = ("straight", "arc", "s_curve", "helix", "joints_deg")


@dataclass(frozen=True, eq=False)
class Shape:
    """Joint angles in rad, one pair per joint; ``spec`` is the problem-file form."""

    phi: np.ndarray
    theta: np.ndarray
    spec: dict[str, Any]

    def __post_init__(self) -> None:
        for name in ("phi", "theta"):
            a = np.array(getattr(self, name), dtype=float)
            a.setflags(write=False)
            object.__setattr__(self, name, a)
        if self.phi.shape != self.theta.shape or self.phi.ndim != 1:
            raise ProblemError("phi and theta must be 1-D arrays of one length", key="shape")

    @property
    def joints(self) -> int:
        return self.phi.size

    def to_dict(self) -> dict[str, Any]:
        return dict(self.spec)


def straight(n: int) -> Shape:
    """All joints straight."""
    return Shape(np.zeros(n), np.zeros(n), {"straight": True})


def arc(n: int, bend_deg: float, direction_deg: float = 0.0) -> Shape:
    """The same (phi, theta) at every joint: a planar circular arc."""
    phi, theta = np.full(n, np.deg2rad(bend_deg)), np.full(n, np.deg2rad(direction_deg))
    return Shape(phi, theta, {"arc": {"bend_deg": bend_deg, "direction_deg": direction_deg}})


def s_curve(n: int, bend_deg: float, direction_deg: float = 0.0, split: int | None = None) -> Shape:
    """+bend at joints 1..split, -bend at joints split+1..n, all in one plane."""
    split = n // 2 if split is None else split
    if not 0 <= split <= n:
        raise ProblemError(f"must be between 0 and links ({n}), got {split}", key="shape.s_curve.split")
    phi = np.deg2rad(bend_deg) * np.where(np.arange(1, n + 1) <= split, 1.0, -1.0)
    spec = {"s_curve": {"bend_deg": bend_deg, "direction_deg": direction_deg, "split": split}}
    return Shape(phi, np.full(n, np.deg2rad(direction_deg)), spec)


def helix(n: int, bend_deg: float, twist_deg: float, direction_deg: float = 0.0) -> Shape:
    """Constant bend, bending direction advancing by ``twist`` per joint: theta_i = (i-1) twist."""
    theta = np.deg2rad(direction_deg + twist_deg * np.arange(n))
    spec = {"helix": {"bend_deg": bend_deg, "twist_deg": twist_deg, "direction_deg": direction_deg}}
    return Shape(np.full(n, np.deg2rad(bend_deg)), theta, spec)


def joints_deg(pairs: Any) -> Shape:
    """Explicit [[phi_1, theta_1], ..., [phi_n, theta_n]] in degrees."""
    key = "shape.joints_deg"
    if isinstance(pairs, (str, bytes, dict)) or not hasattr(pairs, "__iter__"):
        raise ProblemError("expected a list of [phi_deg, theta_deg] pairs", key=key)
    rows = [check.numbers(p, f"{key}[{i}]", length=2) for i, p in enumerate(pairs)]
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
            raise ProblemError(f"expected 'true', got {args!r}", key=k)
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
