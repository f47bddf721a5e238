"""A fast validity check of one snake, for sampling-based planners (OMPL's state validity
checker): the snake holds the required load, and no link touches an obstacle.

The load test is the exact closed-form payload (docs/model.md §4-5) through
:func:`harp_nlp.payload_batch` on one snake: the compiled kernel behind it, where present, is
what makes this a hot loop. The obstacle test is exact: a link is the capsule of radius r_o
about the segment O_{i-1} O_i, an obstacle a sphere; it runs first, since it is the cheaper.

``margin`` (relative, on the payload) and ``clearance`` (m, on the distance) make the check
stricter than the requirement. A sampling planner checks motions at a finite resolution, and
these margins are what keep the states between two checked ones valid too.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from ..model.problem import Problem
from ..options import Options
from ..solvers.closed_form import payload_batch
from ._rotation import rotation_entries


def chain_origins(phi: np.ndarray, theta: np.ndarray, link_length: float) -> np.ndarray:
    """Link origins O_0..O_n (n+1, 3) of one snake, eqs. (4)-(5): the same as
    :func:`harp_nlp.model.kinematics.link_frames`, faster for a single snake (one vectorised
    rotation per joint, then a loop of n small products instead of batched scans)."""
    e = rotation_entries(np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta))
    rel = np.stack(e, axis=-1).reshape(phi.shape + (3, 3))
    R = np.eye(3)
    steps = np.zeros((phi.size + 1, 3))
    for i in range(phi.size):
        R = R @ rel[i]
        steps[i + 1] = R[:, 0]
    return np.cumsum(link_length * steps, axis=0)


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
    """``checker(phi, theta)``: whether the snake of ``problem``'s robot, tensions and load, in
    the shape (phi, theta) (rad, n each), holds ``require_payload`` newtons and keeps every
    link at least ``clearance`` m from every obstacle (x, y, z, R). ``margin`` asks for
    ``(1 + margin) * require_payload``. :meth:`vector` takes the ``"vector"`` chart
    (a, b) = phi (cos theta, sin theta) instead. ``calls`` counts the checks.

    ``ValidityChecker(problem, require_payload=1.5, obstacles=[...])``; the older positional
    form ``ValidityChecker(problem, 1.5, [...])`` still works and warns (DeprecationWarning).

    Raises
    ------
    TypeError
        Without ``require_payload``.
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
        self.problem = problem
        for k, v in given.items():
            setattr(self, k, v)
        if self.options is None:
            self.options = Options()
        self.calls = 0
        self.__post_init__()

    def __post_init__(self) -> None:
        p = self.problem
        self._obstacles = np.asarray(self.obstacles, dtype=float).reshape(-1, 4)
        self._need = float(self.require_payload) * (1.0 + self.margin)
        limit = self.max_bend_deg if self.max_bend_deg is not None else p.robot.max_bend_deg
        self._limit = np.inf if limit is None else np.deg2rad(limit)
        self._args = dict(tensions=np.asarray(p.tensions, float)[None], directions=np.asarray(p.load_direction)[None],
                          gravity=np.asarray(p.gravity), load_point=np.asarray(p.load_point),
                          options=self.options)

    def payload(self, phi: np.ndarray, theta: np.ndarray) -> float:
        """The closed-form payload (N; inf if unbounded) of one shape."""
        out = payload_batch(self.problem.robot, np.asarray(phi, float)[None], np.asarray(theta, float)[None],
                            **self._args)
        return float(out["payload"][0])

    def collision_free(self, phi: np.ndarray, theta: np.ndarray) -> bool:
        if not self._obstacles.size:
            return True
        O = chain_origins(np.asarray(phi, float), np.asarray(theta, float), self.problem.robot.link_length)
        return bool(segment_clearance(O, self._obstacles, self.problem.robot.contact_radius).min()
                    >= self.clearance)

    def __call__(self, phi: np.ndarray, theta: np.ndarray) -> bool:
        self.calls += 1
        if np.abs(phi).max(initial=0.0) > self._limit:
            return False
        return self.collision_free(phi, theta) and self.payload(phi, theta) >= self._need

    def vector(self, a: np.ndarray, b: np.ndarray) -> bool:
        """The same check with the shape in the ``"vector"`` chart."""
        a, b = np.asarray(a, float), np.asarray(b, float)
        return self(np.hypot(a, b), np.arctan2(b, a))

