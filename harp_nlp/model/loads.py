"""Loads along the body: known point loads on any link, and the payload on any link
(docs/model.md §3.1).

A force ``f`` (world frame, N) at a point ``p`` of link ``k`` (in link k's frame, m) acts on the
sub-chain i..n of every joint i <= k, at the world point P = O_k + R_k^w p. About joint i's
rotation centre c_i = O_{i-1} it adds

    F_i += f,      M_i += (P - c_i) x f        (i = 1..k; nothing at the joints beyond k)

and a pure moment ``m`` (world, N m) on link k adds M_i += m at the same joints. This module is
the one statement of that term of eqs. (6)-(11): :func:`force_map` is the *linear* map from a
world force to every joint's wrench contribution, (..., n, 6, 3) with rows [F_i; M_i], and
:func:`moment_map` the map of a pure moment. :func:`~.wrench.joint_wrenches` builds the unit
payload's F1, M1 and the known loads' part of F0, M0 from them; the whole-snake contact program
applies the same maps to its symbolic contact forces.

Examples
--------
>>> import numpy as np
>>> from harp_nlp.model.kinematics import link_frames
>>> rot, org = link_frames(np.zeros(3), np.zeros(3), 0.01)
>>> A = force_map(rot, org, 2, (0.0, 0.0, 0.0))        # a point at link 2's origin
>>> (A @ np.array([0.0, 0.0, -1.0])).round(6).tolist()   # [F_i; M_i] of joints 1..3
[[0.0, 0.0, -1.0, 0.0, 0.02, 0.0], [0.0, 0.0, -1.0, 0.0, 0.01, 0.0], [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]]
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _checks as check
from ..errors import ProblemError
from ..limits import MAX_LOADS
from .keys import children

#: The keys of one entry of the ``loads:`` list.
ENTRY_KEYS = children("loads")
ORIGIN = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class PointLoad:
    """A known load on one link (docs/model.md §3.1): one entry of a problem file's ``loads:``.

    It adds ``force`` and ``(P - c_i) x force + moment`` to the wrench of every joint
    i = 1..``link`` (c_i = O_{i-1}, P the point in the world frame), nothing beyond.

    Parameters
    ----------
    link : int
        The link it acts on, 1..n.
    force : sequence of 3 float
        N, world frame.
    point : sequence of 3 float
        m, in the link's frame (as ``load.point``); default its origin.
    moment : sequence of 3 float
        A pure moment, N m, world frame; default none.

    Examples
    --------
    >>> import harp_nlp
    >>> p = harp_nlp.load_problem("problems/straight.yaml")
    >>> cable = harp_nlp.PointLoad(link=12, force=(0.0, 0.0, -0.3))
    >>> with_cable = harp_nlp.Problem(robot=p.robot, shape=p.shape, tensions=p.tensions, loads=[cable])
    >>> round(harp_nlp.solve(with_cable, "closed-form").payload, 4)
    1.6901
    """

    link: int
    force: tuple[float, float, float]
    point: tuple[float, float, float] = ORIGIN
    moment: tuple[float, float, float] = ORIGIN

    def checked(self, links: int, key: str = "loads[0]") -> "PointLoad":
        """This load with its numbers checked against a snake of ``links`` links."""
        return PointLoad(link=check.integer(self.link, f"{key}.link", minimum=1, maximum=links, bound="robot.links"),
                         force=check.numbers(self.force, f"{key}.force", length=3),
                         point=check.numbers(self.point, f"{key}.point", length=3),
                         moment=check.numbers(self.moment, f"{key}.moment", length=3))

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"link": self.link, "point": list(self.point), "force": list(self.force)}
        if any(self.moment):
            out["moment"] = list(self.moment)
        return out

    @classmethod
    def from_dict(cls, data: Any, key: str = "loads[0]") -> "PointLoad":
        data = check.mapping(data, key, ENTRY_KEYS)
        for name in ("link", "force"):
            if name not in data:
                raise ProblemError("missing (required)", key=f"{key}.{name}")
        return cls(link=data["link"], force=data["force"], point=data.get("point", ORIGIN),
                   moment=data.get("moment", ORIGIN))


def check_loads(loads: Any, links: int, key: str = "loads") -> tuple[PointLoad, ...]:
    """A tuple of checked :class:`PointLoad` (each entry a PointLoad or a mapping of a file)."""
    return tuple((e if isinstance(e, PointLoad) else PointLoad.from_dict(e, k)).checked(links, k)
                 for k, e in check.entries(loads, key, MAX_LOADS, "loads"))


def deployed(loads: tuple[PointLoad, ...], links: int) -> tuple[PointLoad, ...]:
    """The loads on links 1..``links`` (a snake deployed to that depth: a load on a link not yet
    deployed is absent, docs/model.md §3.1)."""
    return tuple(p for p in loads if p.link <= links)


def payload_link_at(load_link: int | None, links: int) -> int | None:
    """``load_link`` on a snake of ``links`` links: None (the distal link) where it is beyond."""
    return None if load_link is None or load_link >= links else load_link


@dataclass(frozen=True, eq=False)
class BodyLoads:
    """Known point loads as arrays for the solvers (docs/model.md §3.1), and the per-problem
    loads of :func:`harp_nlp.solve_batch` (a study's load axis, an uncertain force's samples).

    Parameters
    ----------
    link : numpy.ndarray
        (L,) int, 1-based, shared by every problem of a batch.
    point, force, moment : numpy.ndarray
        (L, 3) or (B, L, 3): m in each link's frame; N and N m in the world frame.

    Examples
    --------
    >>> import numpy as np
    >>> import harp_nlp
    >>> r = harp_nlp.Robot()
    >>> z = np.zeros((2, r.links))
    >>> forces = np.array([[[0.0, 0.0, -0.2]], [[0.0, 0.0, -0.5]]])       # one load, two problems
    >>> loads = harp_nlp.BodyLoads(np.array([12]), np.zeros((1, 3)), forces, np.zeros((1, 3)))
    >>> harp_nlp.solve_batch(r, z, z, [35.0] * 3, [0, 0, -1.0], loads=loads)["payload"].round(4).tolist()
    [1.7501, 1.5701]
    """

    link: np.ndarray
    point: np.ndarray
    force: np.ndarray
    moment: np.ndarray

    @classmethod
    def of(cls, loads: "BodyLoads | tuple[PointLoad, ...] | None") -> "BodyLoads | None":
        """Arrays of ``loads`` (None or empty: None, no known load)."""
        if loads is None or isinstance(loads, BodyLoads):
            return loads if loads is None or len(loads.link) else None
        if not len(loads):
            return None
        a = lambda name: np.array([getattr(p, name) for p in loads], dtype=float)  # noqa: E731
        return cls(np.array([p.link for p in loads], dtype=int), a("point"), a("force"), a("moment"))

    def __len__(self) -> int:
        return len(self.link)

    def rows(self, index: Any) -> "BodyLoads":
        """The problems ``index`` of loads whose arrays run over problems, (B, L, 3) (an array
        (L, 3) is every problem's)."""
        pick = lambda a: a[index] if np.ndim(a) == 3 else a  # noqa: E731
        return BodyLoads(self.link, pick(self.point), pick(self.force), pick(self.moment))

    @classmethod
    def batch(cls, loads: Any, links: int, B: int, key: str = "loads") -> "BodyLoads | None":
        """Known loads for B problems, checked (ProblemError naming ``key``): a sequence of
        :class:`PointLoad` (or file mappings), shared by every problem, or a ``BodyLoads`` whose
        point, force and moment are (L, 3) or (B, L, 3); returned with arrays (B, L, 3)."""
        from .batch import array
        if loads is None:
            return None
        if not isinstance(loads, BodyLoads):
            return cls.of(check_loads(loads, links, key)) if B else None
        L = len(loads.link)
        if L > MAX_LOADS:
            raise ProblemError(f"more than {MAX_LOADS} loads (the limit)", key=key)
        link = np.asarray(loads.link)
        if link.shape != (L,) or not np.issubdtype(link.dtype, np.integer):
            raise ProblemError(f"{key}.link: expected {L} whole numbers", key=key)
        bad = (link < 1) | (link > links)
        if bad.any():
            raise ProblemError(f"must be in 1 .. {links}, got {link[bad][0]}", key=f"{key}.link[{int(np.argmax(bad))}]")
        if not L:
            return None
        return cls(link, *(array(getattr(loads, k), f"{key}.{k}", (B, L, 3), broadcast=True)
                           for k in ("point", "force", "moment")))

    def with_force(self, force: np.ndarray) -> "BodyLoads":
        """The same loads with other forces (..., L, 3), e.g. one row per sampled problem."""
        return BodyLoads(self.link, self.point, np.asarray(force, dtype=float), self.moment)


def reach(links: int, link: Any) -> np.ndarray:
    """1.0 at the joints a load on link ``link`` reaches (joints 1..link), else 0: (..., n)."""
    return (np.arange(1, links + 1) <= np.asarray(link)[..., None]).astype(float)


def load_points(rot: np.ndarray, org: np.ndarray, link: Any, point: Any) -> np.ndarray:
    """World points P = O_k + R_k^w p of points ``point`` (..., 3) on links ``link`` (int, or
    (L,) with ``point`` (..., L, 3)); ``rot``, ``org`` the link poses (..., n+1, 3, 3), (..., n+1, 3)."""
    k = np.asarray(link)
    p = np.asarray(point)
    R = np.take(rot, k, axis=-3)                 # (..., [L,] 3, 3)
    O = np.take(org, k, axis=-2)
    return O + (R @ p[..., None])[..., 0]


def force_map(rot: np.ndarray, org: np.ndarray, link: Any, point: Any) -> np.ndarray:
    """The linear map from a world force at ``point`` of link ``link`` to every joint's wrench
    contribution [F_i; M_i] (moments about c_i = O_{i-1}): (..., [L,] n, 6, 3), rows 0-2 the
    identity and rows 3-5 the cross-product matrix of P - c_i at joints 1..link, zero beyond.
    ``link`` an int (``point`` (..., 3)) or (L,) (``point`` (..., L, 3)). Analytic (complex steps
    pass through)."""
    n = rot.shape[-3] - 1
    k = np.asarray(link)
    P = load_points(rot, org, k, point)                          # (..., [L,] 3)
    centre = org[..., :-1, :]                                    # (..., n, 3)
    if k.ndim:
        centre = centre[..., None, :, :]
    r = (P[..., None, :] - centre) * reach(n, k)[..., None]      # (..., [L,] n, 3), 0 beyond link
    z = np.zeros_like(r[..., 0])
    skew = np.stack([z, -r[..., 2], r[..., 1], r[..., 2], z, -r[..., 0], -r[..., 1], r[..., 0], z],
                    axis=-1).reshape(r.shape + (3,))
    eye = reach(n, k)[..., None, None] * np.eye(3)
    eye = np.broadcast_to(eye, skew.shape).astype(skew.dtype)
    return np.concatenate([eye, skew], axis=-2)


def moment_map(links: int, link: Any) -> np.ndarray:
    """The linear map from a pure world moment on link ``link`` to every joint's [F_i; M_i]:
    (..., n, 6, 3), the identity in rows 3-5 at joints 1..link."""
    m = reach(links, link)[..., None, None] * np.eye(3)
    return np.concatenate([np.zeros_like(m), m], axis=-2)


def chain_terms(R: list, O: list, link: int, point: Any, force: Any, moment: Any, cross, rotate) -> list:
    """:func:`force_map` and :func:`moment_map` applied to ``force`` and ``moment``, one joint at a
    time, for frames of any arithmetic type (CasADi symbols of a shape being planned): R, O the
    link poses 0..n as lists, ``cross`` and ``rotate(R, p)`` that type's cross product and
    matrix-vector product. Returns [(dF_i, dM_i)] for the joints i = 1..``link``; the joints
    beyond get nothing (the symbolic wrenches of :mod:`harp_nlp.planning.blocks`; equal to the
    numpy maps, tests/test_loads.py)."""
    P = O[link] + rotate(R[link], point)
    return [(force, cross(P - O[i - 1], force) + moment) for i in range(1, link + 1)]


def apply(A: np.ndarray, f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(F, M) (..., n, 3) of the map ``A`` (..., n, 6, 3) applied to ``f`` (..., 3)."""
    w = (A @ f[..., None, :, None])[..., 0]
    return w[..., :3], w[..., 3:]


def known_wrench(rot: np.ndarray, org: np.ndarray, loads: BodyLoads) -> tuple[np.ndarray, np.ndarray]:
    """The known loads' part of every joint's unloaded wrench, (F, M) (..., n, 3): the sum over
    the loads of :func:`force_map` applied to each force plus :func:`moment_map` to each moment."""
    n = rot.shape[-3] - 1
    A = force_map(rot, org, loads.link, loads.point)             # (..., L, n, 6, 3)
    w = np.einsum("...lnij,...lj->...ni", A, np.asarray(loads.force))
    M = w[..., 3:] + np.einsum("ln,...lj->...nj", reach(n, loads.link), np.asarray(loads.moment))
    return w[..., :3], M
