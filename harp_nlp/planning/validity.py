"""A fast validity check of one snake, for sampling-based planners (OMPL's state validity
checker): the snake holds the required load, and no link touches an obstacle.

The load test is the exact closed-form payload (docs/model.md §4-5). The problem is checked
once, when the checker is built, and packed for the C library (harp_nlp/c/harp_payload.c,
through the compiled kernel); each call then goes straight to C, which checks the shape
(finite, within the joint limit), so a check costs little more than the C library's own time
(``harp-nlp bench``). Without the compiled kernel it is :func:`harp_nlp.payload_batch` on one
snake (the numpy closed form). The obstacle test is exact: a link is the capsule of radius
r_o about the segment O_{i-1} O_i, an obstacle a sphere; it runs first, since it is the cheaper.

``margin`` (relative, on the payload) and ``clearance`` (m, on the distance) make the check
stricter than the requirement. A sampling planner checks motions at a finite resolution, and
these margins are what keep the states between two checked ones valid too.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from collections.abc import Iterable
from typing import Any, Sequence

import numpy as np

from ..errors import ProblemError
from ..model import _checks as check
from ..model.problem import Problem, expect_problem
from ..options import Options
from ..solvers import kernel
from ..solvers.closed_form import payload_batch
from ..model.kinematics import link_origins


_BEYOND_LIMIT = -24     #: HARP_EBEND (harp_payload.h)


def _angles(value: Any, key: str) -> np.ndarray:
    """Joint angles as a float array; anything that is not numbers is a :class:`ProblemError`
    naming ``key`` (the shape's size and finiteness are checked where it is solved)."""
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ProblemError(f"expected joint angles (rad, numbers), got {check._show(value)}", key=key) from None


def check_obstacles(obstacles: Any, contact_radius: float, key: str = "obstacles"
                    ) -> list[tuple[tuple[float, float, float], float]]:
    """Spheres as (centre, radius) pairs, m, checked as ``plan_shape`` and ``ValidityChecker``
    both check them: each four finite numbers (x, y, z, R) or an :class:`Obstacle`, R > 0, and
    no sphere containing the base (link 1 starts at the origin, ``contact_radius`` thick).

    Raises
    ------
    ProblemError
        Naming ``obstacles[k]`` (or ``obstacles[k].radius``).
    """
    if isinstance(obstacles, (str, bytes)) or not isinstance(obstacles, Iterable):
        raise ProblemError(f"expected a list of spheres (x, y, z, R), got {check._show(obstacles)}", key=key)
    out = []
    for k, ob in enumerate(obstacles):
        row = ob.as_row() if hasattr(ob, "as_row") else ob
        c = check.numbers(row, f"{key}[{k}]", length=4)
        centre, radius = tuple(c[:3]), check.number(c[3], f"{key}[{k}].radius", positive=True)
        if np.linalg.norm(centre) - radius - contact_radius <= 0:
            raise ProblemError(f"the sphere at {list(centre)} of radius {radius:g} m contains "
                               f"the base (link 1 starts at the origin, {contact_radius:g} m thick)",
                               key=f"{key}[{k}]")
        out.append((centre, radius))
    return out


def chain_origins(phi: np.ndarray, theta: np.ndarray, link_length: float) -> np.ndarray:
    """Link origins O_0..O_n (n+1, 3) of one snake: :func:`harp_nlp.model.kinematics.link_origins`."""
    return link_origins(phi, theta, link_length)


def segment_clearance(origins: np.ndarray, obstacles: np.ndarray, contact_radius: float) -> np.ndarray:
    """Distance (m) from each link's surface to each obstacle's, (..., n, m); negative where
    they overlap. ``origins``: (..., n+1, 3) link origins; ``obstacles``: (m, 4) rows
    (x, y, z, R)."""
    a, b = origins[..., :-1, None, :], origins[..., 1:, None, :]
    c, R = obstacles[:, :3], obstacles[:, 3]
    ab = b - a
    t = np.clip(((c - a) * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-300), 0.0, 1.0)
    closest = a + t[..., None] * ab
    return np.linalg.norm(c - closest, axis=-1) - R - contact_radius


@dataclass(init=False)
class ValidityChecker:
    """A sampling planner's validity check: ``checker(phi, theta)`` says whether the snake of
    ``problem``'s robot, tensions and load (its link, and the known loads), in the shape (phi, theta) (rad, n each), holds the
    load and keeps clear of every obstacle.

    The payload is the closed form's (``solve_batch`` on one snake; a whole HARP in its locked
    single-snake state, :meth:`Problem.single_snake`, ``both`` refused); the obstacle test uses
    exact capsule-sphere distances, with the outer snake's radius.

    Parameters
    ----------
    problem : Problem
        The robot, tensions and load direction.
    require_payload : float
        The load to hold, N.
    obstacles : sequence of (x, y, z, R)
        Spheres, m.
    margin : float
        Ask for ``(1 + margin) * require_payload``.
    clearance : float
        The least distance from every link to every obstacle, m.
    max_bend_deg : float, optional
        The joint limit; default the robot's.

    Raises
    ------
    ProblemError
        If an argument is malformed.

    Examples
    --------
    >>> import numpy as np
    >>> import harp_nlp
    >>> p = harp_nlp.load_problem("problems/straight.yaml")
    >>> straight = np.zeros(20), np.zeros(20)
    >>> holds, fails = (harp_nlp.ValidityChecker(p, require_payload=F) for F in (1.5, 2.0))
    >>> bool(holds(*straight)), bool(fails(*straight))
    (True, False)
    """

    problem: Problem
    require_payload: float
    obstacles: Sequence[Sequence[float]] = ()
    margin: float = 0.0
    clearance: float = 0.0
    max_bend_deg: float | None = None
    options: Options = field(default_factory=Options)
    calls: int = 0

    def __init__(self, problem: Problem, *positional: Any, require_payload: float | None = None,
                 obstacles: Sequence[Sequence[float]] = (), margin: float = 0.0, clearance: float = 0.0,
                 max_bend_deg: float | None = None, options: Options | None = None) -> None:
        given = dict(require_payload=require_payload, obstacles=obstacles, margin=margin, clearance=clearance,
                     max_bend_deg=max_bend_deg, options=options)
        if positional:
            from ..errors import deprecated
            deprecated("ValidityChecker(problem, require_payload, ...) with positional arguments",
                       "ValidityChecker(problem, require_payload=F, obstacles=..., ...)")
            if len(positional) > len(given):
                raise TypeError(f"ValidityChecker takes at most {len(given) + 1} arguments")
            given.update(zip(given, positional))
        if given["require_payload"] is None:
            raise TypeError("ValidityChecker needs require_payload= (N, the load to hold)")
        from ..model.body_contacts import refuse_contacts

        refuse_contacts(problem, "ValidityChecker", "planning with contacts (choosing where to lean) is "
                        "not modelled")
        self.problem = problem
        for k, v in given.items():
            setattr(self, k, v)
        if self.options is None:
            self.options = Options()
        self.calls = 0
        self.__post_init__()

    def __post_init__(self) -> None:
        p = self.problem = expect_problem(self.problem)
        # the checks of plan_shape (same keys, same messages)
        self.require_payload = check.number(self.require_payload, "require_payload", nonnegative=True)
        self.margin = check.number(self.margin, "margin", nonnegative=True)
        self.clearance = check.number(self.clearance, "clearance", nonnegative=True)
        if self.max_bend_deg is not None:
            self.max_bend_deg = check.number(self.max_bend_deg, "max_bend_deg", positive=True)
        rows = check_obstacles(self.obstacles, p.robot.contact_radius)   # the outer snake's radius
        self._obstacles = np.array([[*c, r] for c, r in rows], dtype=float).reshape(-1, 4)
        self._need = self.require_payload * (1.0 + self.margin)
        # a whole HARP in a single-snake state: the carrier with the passenger's weights (the
        # payload's robot)
        p = self._snake = p.single_snake()
        limit = self.max_bend_deg if self.max_bend_deg is not None else p.robot.max_bend_deg
        self._limit = np.inf if limit is None else np.deg2rad(limit)
        self._args = dict(tensions=np.asarray(p.tensions, float)[None], directions=np.asarray(p.load_direction)[None],
                          gravity=np.asarray(p.gravity), load_point=np.asarray(p.load_point),
                          options=self.options, load_link=p.load_link, loads=p.body_loads)
        state = getattr(p, "tendon_state", "pulled")
        u = np.asarray(p.load_direction, float)
        # the C path: the problem packed once (Problem has checked it), with the joint limit
        # (beyond it, C answers HARP_EBEND: not valid)
        self._ctx = (kernel.context(p.robot, p.tensions, u / np.linalg.norm(u), p.gravity, p.load_point,
                                    self.options.load_cap, state, self._limit, p.load_link, p.body_loads)
                     if kernel.available() else None)
        self._n = p.robot.links

    def payload(self, phi: np.ndarray, theta: np.ndarray) -> float:
        """The closed-form payload (N; inf if unbounded) of one shape."""
        if self._ctx is not None:
            out = self._one(phi, theta)
            if out.__class__ is not int:
                return out
        return self._general(phi, theta)

    def _one(self, phi: Any, theta: Any) -> float | int:
        """The payload through the C library, or C's negative code where it refuses the shape
        (``HARP_EBEND``: beyond the joint limit; others: the general path names the fault)."""
        if phi.__class__ is not np.ndarray or phi.dtype != float:
            phi = _angles(phi, "phi")
        if theta.__class__ is not np.ndarray or theta.dtype != float:
            theta = _angles(theta, "theta")
        try:
            out = kernel._lib.one(self._ctx, phi, theta)
        except (BufferError, ValueError):            # not n contiguous numbers
            phi, theta = np.ascontiguousarray(phi, float), np.ascontiguousarray(theta, float)
            if phi.size != self._n or theta.size != self._n:
                return -1
            out = kernel._lib.one(self._ctx, phi, theta)
        return out if out.__class__ is int else out[0]

    def _general(self, phi: Any, theta: Any) -> float:
        out = payload_batch(self._snake.robot, _angles(phi, "phi")[None], _angles(theta, "theta")[None],
                            tendon_state=self.problem.tendon_state, **self._args)
        return float(out["payload"][0])

    def batch(self, phis: Any, thetas: Any) -> tuple[np.ndarray, np.ndarray]:
        """Check B shapes in one call (a planner's motion, say): ``phis``, ``thetas`` (B, n) rad.

        Returns
        -------
        valid : ndarray of bool, (B,)
            What :meth:`__call__` returns for each shape.
        payload : ndarray, (B,)
            Each shape's closed-form payload, N (inf: unbounded); NaN where the shape is beyond
            the joint limit or touches an obstacle (not computed).

        Raises
        ------
        ProblemError
            A shape that is not finite, or of the wrong size (naming ``phi[b]``).
        """
        p = self.problem
        n = p.robot.links
        phis, thetas = _angles(phis, "phis"), _angles(thetas, "thetas")
        phis = phis.reshape(-1, n) if phis.size else np.zeros((0, n))
        thetas = np.broadcast_to(thetas, phis.shape)
        self.calls += len(phis)
        ok = ~(np.abs(phis).max(axis=1, initial=0.0) > self._limit)
        if self._obstacles.size and ok.any():
            for b in np.flatnonzero(ok):
                ok[b] = self.collision_free(phis[b], thetas[b])
        payload = np.full(len(phis), np.nan)
        rows = np.flatnonzero(ok)
        if rows.size:
            payload[rows] = payload_batch(self._snake.robot, phis[rows], thetas[rows], tendon_state=p.tendon_state,
                                          **self._args)["payload"]
        return ok & (payload >= self._need), payload

    def collision_free(self, phi: np.ndarray, theta: np.ndarray) -> bool:
        if not self._obstacles.size:
            return True
        O = chain_origins(np.asarray(phi, float), np.asarray(theta, float), self.problem.robot.link_length)
        return bool(segment_clearance(O, self._obstacles, self.problem.robot.contact_radius).min()
                    >= self.clearance)

    def __call__(self, phi: np.ndarray, theta: np.ndarray) -> bool:
        self.calls += 1
        if phi.__class__ is not np.ndarray or theta.__class__ is not np.ndarray:
            phi, theta = _angles(phi, "phi"), _angles(theta, "theta")
        if self._ctx is not None:                                # the hot loop: straight to C
            if self._obstacles.size and not self.collision_free(phi, theta):
                return False
            payload = self._one(phi, theta)
            if payload.__class__ is not int:
                return payload >= self._need
            if payload == _BEYOND_LIMIT:
                return False
        if np.abs(phi).max(initial=0.0) > self._limit:
            return False
        return self.collision_free(phi, theta) and self.payload(phi, theta) >= self._need

    def vector(self, a: np.ndarray, b: np.ndarray) -> bool:
        """The same check with the shape in the ``"vector"`` chart."""
        a, b = np.asarray(a, float), np.asarray(b, float)
        return self(np.hypot(a, b), np.arctan2(b, a))

