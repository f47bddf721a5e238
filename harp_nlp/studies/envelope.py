"""The force envelope: payload against load direction, on the vectorised closed form
(:func:`payload_batch`)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..solvers.closed_form import payload_batch
from ..model.problem import Problem


def sphere_directions(count: int) -> np.ndarray:
    """``count`` nearly uniform unit vectors (a Fibonacci lattice), (count, 3)."""
    k = np.arange(count) + 0.5
    z = 1 - 2 * k / count
    phi = np.pi * (1 + 5**0.5) * k
    r = np.sqrt(1 - z**2)
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


def plane_directions(plane: str, count: int) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors in a world plane ("x-z", "y-z" or "x-y") at ``count`` equal angles:
    (angles in rad from the first axis toward the second, directions (count, 3))."""
    a, b = ("xyz".index(c) for c in plane.split("-"))
    ang = np.linspace(0, 2 * np.pi, count, endpoint=False)
    U = np.zeros((count, 3))
    U[:, a], U[:, b] = np.cos(ang), np.sin(ang)
    return ang, U


@dataclass
class Envelope:
    """Payload against load direction (closed form; unbounded directions: inf).

    Attributes
    ----------
    directions : numpy.ndarray
        (D, 3) unit vectors.
    payload : numpy.ndarray
        (D,) N.
    weakest_link : numpy.ndarray
        (D,) 1-based, per direction.
    binding : numpy.ndarray
        (D,) the binding constraint, per direction.
    weakest_direction : numpy.ndarray
        The refined minimiser over the sphere (or the plane).
    weakest_payload : float
        N, at most the sample's minimum.
    tensions : list of float
        N, the carrier's cables: the outer tensions, or in the ``inner`` state the central
        cable's ``[inner_tension]`` (the outer cables are slack there).
    angles : numpy.ndarray or None
        For a plane, the directions' angles, rad.

    Examples
    --------
    >>> import harp_nlp
    >>> from harp_nlp.studies.envelope import plane_directions
    >>> p = harp_nlp.load_problem("problems/straight.yaml")
    >>> angles, directions = plane_directions("y-z", 8)
    >>> e = harp_nlp.sweep_directions(p, directions, angles)
    >>> e.payload.shape, e.weakest_direction.shape
    ((8,), (3,))
    """

    directions: np.ndarray       #: (D, 3)
    payload: np.ndarray          #: (D,) N
    weakest_link: np.ndarray     #: (D,)
    binding: np.ndarray          #: (D,)
    weakest_direction: np.ndarray    #: refined minimiser over the sphere (or plane)
    weakest_payload: float
    tensions: list[float]
    angles: np.ndarray | None = None  #: for a plane, rad

    def to_dict(self) -> dict[str, Any]:
        fin = lambda a: [None if not np.isfinite(x) else float(x) for x in a]  # noqa: E731
        return {"tensions": self.tensions, "weakest_direction": self.weakest_direction.tolist(),
                "payload": self.weakest_payload,     # the least over the directions, as optimize's
                "directions": self.directions.tolist(), "payloads": fin(self.payload),
                # per direction, as optimize's: None where the payload is unbounded
                "weakest_links": [int(k) or None for k in self.weakest_link.tolist()],
                "bindings": [str(b) or None for b in self.binding.tolist()],
                "angles_deg": None if self.angles is None else np.degrees(self.angles).tolist()}


def sweep_directions(problem: Problem, directions: np.ndarray, angles: np.ndarray | None = None,
                     refine: bool = True) -> Envelope:
    """Closed-form payload for every load direction, and the weakest direction.

    The weakest sampled direction is refined by a local search (Nelder-Mead on the sphere's
    angles, or on the plane's angle when ``angles`` is given), so the reported weakest payload
    is at most the sample's minimum.

    Parameters
    ----------
    problem : Problem
        The robot, shape and tensions (its own load direction is not used); a whole HARP in its
        locked single-snake state (:meth:`Problem.single_snake`; ``both`` is refused).
    directions : numpy.ndarray
        Unit load directions, (D, 3): ``sphere_directions(count)`` or the second half of
        ``plane_directions(plane, count)`` from :mod:`harp_nlp.studies.envelope`.
    angles : numpy.ndarray, optional
        For a plane, the directions' angles (rad), so the refinement stays in the plane.
    refine : bool
        Refine the weakest direction.

    Returns
    -------
    Envelope
        ``directions``, ``payload`` (D,) N (inf where unbounded), ``weakest_link``, ``binding``,
        ``weakest_direction`` and ``weakest_payload``.

    Raises
    ------
    ProblemError
        If a direction is malformed.

    Examples
    --------
    >>> import harp_nlp
    >>> from harp_nlp.studies.envelope import sphere_directions
    >>> p = harp_nlp.Problem(robot=harp_nlp.Robot(links=3), tensions=(10, 10, 10))
    >>> e = harp_nlp.sweep_directions(p, sphere_directions(50))
    >>> e.payload.shape, bool(e.weakest_payload <= e.payload.min())
    ((50,), True)
    """
    from ..model.body_contacts import refuse_contacts

    refuse_contacts(problem, "envelope", "the directions are solved by the closed-form batch, which has no "
                    "contact forces; solve one direction with them")
    out = _payloads(problem, directions)
    i = int(np.argmin(out["payload"]))
    best_u, best = directions[i], float(out["payload"][i])
    if refine and np.isfinite(best):
        from scipy.optimize import minimize

        if angles is None:
            to_u = lambda x: np.array([np.cos(x[1]) * np.cos(x[0]), np.cos(x[1]) * np.sin(x[0]), np.sin(x[1])])  # noqa: E731
            x0 = [np.arctan2(best_u[1], best_u[0]), np.arcsin(np.clip(best_u[2], -1, 1))]
        else:
            plane = directions[1] - directions[0] * (directions[0] @ directions[1])
            e1, e2 = directions[0], plane / np.linalg.norm(plane)
            to_u = lambda x: np.cos(x[0]) * e1 + np.sin(x[0]) * e2  # noqa: E731
            x0 = [angles[i]]
        f = lambda x: float(_payloads(problem, to_u(x)[None])["payload"][0])  # noqa: E731
        res = minimize(f, x0, method="Nelder-Mead", options={"xatol": 1e-7, "fatol": 1e-10})
        if res.fun < best:
            best_u, best = to_u(res.x), float(res.fun)
    return Envelope(directions, out["payload"], out["weakest_link"], out["binding"],
                    np.asarray(best_u), best, list(problem.carrier_tensions), angles)


def _payloads(problem: Problem, U: np.ndarray) -> dict[str, np.ndarray]:
    B = len(U)
    problem = problem.single_snake()          # a whole HARP: its locked single-snake state (§9.2)
    return payload_batch(problem.robot, np.tile(problem.shape.phi, (B, 1)),
                         np.tile(problem.shape.theta, (B, 1)), np.tile(problem.tensions, (B, 1)),
                         U, gravity=problem.gravity, load_point=problem.load_point,
                         tendon_state=problem.tendon_state)


#: The old name of :func:`sweep_directions` (harp_nlp.deprecations): ``harp_nlp.envelope`` warns; this
#: module-level one stays silent for code written against it, until the next release.
envelope = sweep_directions
