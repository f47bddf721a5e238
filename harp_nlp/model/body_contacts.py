"""Contacts along the body: bounded support from the environment (docs/model.md §3.2).

A contact on link ``k`` touches the snake at ``point`` (m, in link k's frame) with the unit
``normal`` n (world frame, from the environment into the robot). Its force f (world, N) is
unknown; it is admissible when it lies in the exact friction cone and under the support's cap:

    0 <= f . n <= max_force,      |f - (f . n) n| <= mu_e (f . n).

It reaches every joint i = 1..k through the same linear map as a known point load
(:func:`harp_nlp.model.loads.force_map`, the one statement of that term of eqs. 6-11).

``max_force`` is required: in a locked snake a support reaction is statically indeterminate, and
an uncapped support that pushes the tip back toward the base compresses every joint as hard as
one likes, so the payload would have no bound (docs/model.md §3.2).

Examples
--------
>>> c = BodyContact(link=10, normal=(0.0, 0.0, 2.0), friction=0.3, max_force=0.5)
>>> c.normal, c.friction
((0.0, 0.0, 1.0), 0.3)
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _checks as check
from ..errors import ProblemError
from ..limits import MAX_CONTACTS
from .keys import children
from .kinematics import link_frames
from .loads import force_map

#: The keys of one entry of the ``contacts:`` list.
ENTRY_KEYS = children("contacts")
ORIGIN = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class BodyContact:
    """One support on link ``link`` (1..n): ``point`` (m, link frame), ``normal`` (world, unit
    after checking), ``friction`` mu_e >= 0 and ``max_force`` (N, >= 0), docs/model.md §3.2."""

    link: int
    normal: tuple[float, float, float]
    max_force: float
    friction: float = 0.0
    point: tuple[float, float, float] = ORIGIN

    def __post_init__(self) -> None:
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731
        set_("link", check.integer(self.link, "contacts[0].link", minimum=1))
        set_("normal", _unit(self.normal, "contacts[0].normal"))
        set_("max_force", check.number(self.max_force, "contacts[0].max_force", nonnegative=True))
        set_("friction", check.number(self.friction, "contacts[0].friction", nonnegative=True))
        set_("point", check.numbers(self.point, "contacts[0].point", length=3))

    def checked(self, links: int, key: str = "contacts[0]") -> "BodyContact":
        """This contact with its link checked against a snake of ``links`` links."""
        check.integer(self.link, f"{key}.link", minimum=1, maximum=links, bound="robot.links")
        return self

    def tangents(self) -> np.ndarray:
        """(3, 3): the rows n, e1, e2, an orthonormal frame with e1, e2 spanning the contact plane."""
        n = np.asarray(self.normal)
        helper = np.eye(3)[int(np.argmin(np.abs(n)))]
        e1 = np.cross(n, helper)
        e1 /= np.linalg.norm(e1)
        return np.array([n, e1, np.cross(n, e1)])

    def to_dict(self) -> dict[str, Any]:
        return {"link": self.link, "point": list(self.point), "normal": list(self.normal),
                "friction": self.friction, "max_force": self.max_force}

    @classmethod
    def from_dict(cls, data: Any, key: str = "contacts[0]") -> "BodyContact":
        data = check.mapping(data, key, ENTRY_KEYS)
        for name in ("link", "normal", "max_force"):
            if name not in data:
                raise ProblemError("missing (required)", key=f"{key}.{name}")
        try:
            return cls(link=data["link"], normal=data["normal"], max_force=data["max_force"],
                       friction=data.get("friction", 0.0), point=data.get("point", ORIGIN))
        except ProblemError as e:                          # name the entry, not entry 0
            raise ProblemError(e.message, key=e.key.replace("contacts[0]", key, 1)) from None


def _unit(value: Any, key: str) -> tuple[float, float, float]:
    v = np.array(check.numbers(value, key, length=3))
    norm = float(np.linalg.norm(v))
    if not norm > 1e-12 * max(1.0, float(np.abs(v).max())):
        raise ProblemError("must not be the zero vector", key=key)
    return tuple(float(x) for x in v / norm)


def check_contacts(contacts: Any, links: int, key: str = "contacts") -> tuple[BodyContact, ...]:
    """A tuple of checked :class:`BodyContact` (each a BodyContact or a mapping of a file)."""
    return tuple((e if isinstance(e, BodyContact) else BodyContact.from_dict(e, k)).checked(links, k)
                 for k, e in check.entries(contacts, key, MAX_CONTACTS, "contacts"))


def refuse_contacts(problem: Any, what: str, why: str) -> None:
    """Raise a one-line :class:`ProblemError` (key ``contacts``) where ``problem`` has contacts
    along the body and ``what`` does not model them, saying ``why`` (docs/model.md §3.2, the
    table of what takes contacts). Nothing takes them silently."""
    if getattr(problem, "contacts", ()):
        raise ProblemError(f"{what} does not take contacts along the body ({why}): remove the file's "
                           "contacts: for the unsupported snake", key="contacts")


def in_cone(force: np.ndarray, contacts: tuple[BodyContact, ...], rtol: float = 0.0) -> np.ndarray:
    """Whether each force (C, 3) lies in its contact's cone and under its cap (``rtol`` of the cap)."""
    f = np.asarray(force, dtype=float)
    n = np.array([c.normal for c in contacts]).reshape(-1, 3)
    fn = (f * n).sum(axis=-1)
    ft = np.linalg.norm(f - fn[:, None] * n, axis=-1)
    cap = np.array([c.max_force for c in contacts])
    mu = np.array([c.friction for c in contacts])
    slack = rtol * cap
    return (fn >= -slack) & (fn <= cap + slack) & (ft <= mu * np.maximum(fn, 0.0) + slack)


def contact_maps(contacts: tuple[BodyContact, ...], phi: np.ndarray, theta: np.ndarray,
                 link_length: float) -> np.ndarray:
    """(C, n, 6, 3): each contact's linear map from its world force to every joint's [F_i; M_i]
    (moments about c_i = O_{i-1}; zero beyond its link), :func:`~.loads.force_map`'s term of
    eqs. 6-11 (docs/model.md §3.1-3.2)."""
    rot, org = link_frames(np.asarray(phi, dtype=float), np.asarray(theta, dtype=float), link_length)
    if not contacts:
        return np.zeros((0, rot.shape[-3] - 1, 6, 3))
    return force_map(rot, org, np.array([c.link for c in contacts]), np.array([c.point for c in contacts]))
