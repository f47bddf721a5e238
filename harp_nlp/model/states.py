"""The joint wrenches of the locked states of the whole HARP (docs/model.md §9.2).

:func:`locked_wrenches` is the joint wrench of a single-snake state (``outer``: the outer snake
carries the inner links' weights; ``inner``: the inner snake carries the outer links' weights)
and :func:`shared_parts` the three parts of the ``both`` state (each snake's own tendons and the
shared rest), all from the one statement of eqs. 6-11, :func:`~.wrench.joint_wrenches`.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from .inner import INNER, OUTER
from .loads import BodyLoads, payload_link_at
from .robot import Robot
from .wrench import JointWrench, TendonLoads, joint_wrenches


def _passenger(robot: Robot, links: int, rows: int, phi: np.ndarray, theta: np.ndarray, direction: Any,
               gravity: Any, load_point: Any, loads: BodyLoads | None = None) -> JointWrench:
    """The loose snake's weights (and the known ``loads`` on its links) as an unloaded wrench on
    ``rows`` joints (§3 at tension 0, no tendon friction): its ``links`` links' weights, cut to
    the carrier's joints, or zero at the carrier's joints beyond its own (the gait's partly
    advanced snakes, docs/model.md §9.4)."""
    loose = _cut(replace(robot, tendon_friction=0.0), links)
    zero = np.zeros(np.shape(phi)[:-1] + (robot.tendons,))
    w = joint_wrenches(loose, phi[..., :links], theta[..., :links], zero, direction, gravity, load_point,
                       loads=loads)
    if links >= rows:
        return w.take(np.arange(rows))
    pad = lambda a: np.concatenate([a, np.zeros(a.shape[:-2] + (rows - links, 3))], axis=-2)  # noqa: E731
    return JointWrench(pad(w.F0), pad(w.F1), pad(w.M0), pad(w.M1), w.frame)


def _cut(robot: Robot, links: int) -> Robot:
    """``robot`` with ``links`` links (the same robot where it has them)."""
    return robot if robot.links == links else replace(robot, links=links)


def on_outer(loads: BodyLoads | None, links: int) -> BodyLoads | None:
    """The known loads on the outer snake's first ``links`` links (docs/model.md §9.2: a tool or
    a cable is fixed to the outer snake; on a link the gait has not yet advanced, it is absent)."""
    if loads is None or (loads.link <= links).all():
        return loads
    keep = loads.link <= links
    return BodyLoads.of(BodyLoads(loads.link[keep], loads.point[..., keep, :], loads.force[..., keep, :],
                                  loads.moment[..., keep, :]))


def _counts(phi: np.ndarray, outer_links: int | None, inner_links: int | None) -> tuple[int, int]:
    n = phi.shape[-1]
    return (n if outer_links is None else outer_links), (n if inner_links is None else inner_links)


def carried(w: JointWrench, extra: JointWrench, contact_radius: float) -> JointWrench:
    """The wrench ``w`` of a carrier with the unloaded wrench ``extra`` (another snake's weights)
    added, its scale floor recomputed (docs/model.md §3) and, in an unresolved ``worst`` state,
    the weights added to the rest of the box's wrench (§8.5)."""
    F0, M0 = w.F0 + extra.F0, w.M0 + extra.M0
    t = w.tendons
    if t is not None and t.rest_force is not None:
        t = TendonLoads(t.tensions, t.wraps, t.friction, t.state, t.resolved, t.upper, t.unit_force,
                        t.unit_moment, t.rest_force + extra.F0, t.rest_moment + extra.M0)
    own = np.maximum(np.linalg.norm(F0, axis=-1), np.linalg.norm(M0, axis=-1) / contact_radius)
    ref = np.broadcast_to(own.max(axis=-1, keepdims=True), own.shape)
    return JointWrench(F0, w.F1, M0, w.M1, w.frame, reference=ref, tendons=t)


def locked_wrenches(robot: Robot, locked: str, phi: Any, theta: Any, tensions: Any,
                    inner_tension: Any, direction: Any, gravity: Any = (0.0, 0.0, -9.81),
                    load_point: Any = (0.0, 0.0, 0.0), tendon_state: str = "pulled",
                    outer_links: int | None = None, inner_links: int | None = None,
                    load_link: int | None = None, loads: BodyLoads | None = None) -> JointWrench:
    """The joint wrench of a single-snake state (docs/model.md §9.2), vectorised as
    :func:`~.wrench.joint_wrenches` (``inner_tension`` (...,) N).

    Without ``robot.inner`` this is :func:`~.wrench.joint_wrenches` itself (today's model). In
    ``outer`` the outer snake carries the inner links' weights; in ``inner`` the inner snake
    (its central cable at ``inner_tension``) carries the outer links' weights, at each link's own
    centre of mass. The carrier's contact is :func:`carrier`'s. ``outer_links`` and
    ``inner_links`` (default: every joint of the shape) are the gait's partly advanced snakes
    (§9.4): the carrier's joints are its own, the load acts on its distal link, and the loose
    snake's links hang on it wherever they are. The payload acts on the carrier's link
    ``load_link`` (§3.1; at most its last); the known ``loads`` act on the outer snake's links
    (:func:`on_outer`), carried by whichever snake is locked.
    """
    phi, theta = np.asarray(phi, dtype=float), np.asarray(theta, dtype=float)
    if robot.inner is None:
        return joint_wrenches(robot, phi, theta, tensions, direction, gravity, load_point, tendon_state,
                              load_link=load_link, loads=loads)
    no, ni = _counts(phi, outer_links, inner_links)
    inner = robot.inner.robot(robot)
    if locked == OUTER:
        own = joint_wrenches(_cut(robot, no), phi[..., :no], theta[..., :no], tensions, direction, gravity,
                             load_point, tendon_state, load_link=payload_link_at(load_link, no),
                             loads=on_outer(loads, no))
        extra = _passenger(inner, ni, no, phi, theta, direction, gravity, load_point)
        return carried(own, extra, robot.contact_radius)
    if locked == INNER:
        T = np.asarray(inner_tension, dtype=float)[..., None]
        own = joint_wrenches(_cut(inner, ni), phi[..., :ni], theta[..., :ni], T, direction, gravity,
                             load_point, tendon_state, load_link=payload_link_at(load_link, ni))
        extra = _passenger(robot, no, ni, phi, theta, direction, gravity, load_point, on_outer(loads, no))
        return carried(own, extra, inner.contact_radius)
    raise ValueError(f"locked={locked!r} has two contacts: see shared_parts")


def carrier(robot: Robot, locked: str) -> Robot:
    """The robot whose contact carries a single-snake state: the outer, or the inner as a Robot."""
    return robot.inner.robot(robot) if locked == INNER else robot


@dataclass(frozen=True, eq=False)
class SharedParts:
    """The three parts of the ``both`` state's joint wrenches (docs/model.md §9.2), arrays
    (..., n, 3): ``outer`` the outer tendons' wrench (its F1, M1 the unit load's), ``inner`` the
    central cable's, ``rest`` both snakes' weights (F0, M0) and the load (F1, M1)."""

    outer: JointWrench
    inner: JointWrench
    rest: JointWrench

    def contacts(self, share: Any) -> tuple[JointWrench, JointWrench]:
        """The two contacts' affine wrenches at outer share ``share`` (broadcast against the
        joints): outer W^o + s R(F), inner W' + (1 - s) R(F)."""
        s = np.asarray(share, dtype=float)[..., None]
        r = self.rest

        def part(own: JointWrench, k: np.ndarray) -> JointWrench:
            F0, M0 = own.F0 + k * r.F0, own.M0 + k * r.M0
            F1, M1 = k * r.F1, k * r.M1
            F0, F1, M0, M1 = np.broadcast_arrays(F0, F1, M0, M1)
            frame = np.broadcast_to(r.frame, F0.shape[:-1] + (3, 3))
            return JointWrench(F0, F1, M0, M1, frame)

        return part(self.outer, s), part(self.inner, 1.0 - s)


def shared_parts(robot: Robot, phi: Any, theta: Any, tensions: Any, inner_tension: Any,
                 direction: Any, gravity: Any = (0.0, 0.0, -9.81), load_point: Any = (0.0, 0.0, 0.0),
                 tendon_state: str = "pulled", outer_links: int | None = None,
                 inner_links: int | None = None, load_link: int | None = None,
                 loads: BodyLoads | None = None) -> SharedParts:
    """The ``both`` state's parts (:class:`SharedParts`), each from §3's one statement, on the
    outer snake's joints; ``inner_links`` >= ``outer_links`` (the gait's advanced inner snake,
    §9.4): the load then acts on the inner's distal link, and the inner's joints beyond the outer's
    are the inner snake's alone (:func:`locked_wrenches` in ``inner``). The known ``loads``
    (on the outer snake's links, :func:`on_outer`) are part of the shared rest, as the weights."""
    phi, theta = np.asarray(phi, dtype=float), np.asarray(theta, dtype=float)
    no, ni = _counts(phi, outer_links, inner_links)
    if ni < no:
        raise ValueError("both locked with the outer snake ahead of the inner is not a state of the gait")
    inner = robot.inner.robot(robot)
    massless = lambda r, k: replace(r, link_mass=0.0, links=k)  # noqa: E731
    T = np.asarray(inner_tension, dtype=float)[..., None]
    outer_own = joint_wrenches(massless(robot, no), phi[..., :no], theta[..., :no], tensions, direction,
                               gravity, load_point, tendon_state, load_link=payload_link_at(load_link, no))
    inner_own = joint_wrenches(massless(inner, ni), phi[..., :ni], theta[..., :ni], T, direction, gravity,
                               load_point, tendon_state, load_link=payload_link_at(load_link, ni)
                               ).take(np.arange(no))
    go = _passenger(robot, no, no, phi, theta, direction, gravity, load_point, on_outer(loads, no))
    gi = _passenger(inner, ni, no, phi, theta, direction, gravity, load_point)
    rest = JointWrench(go.F0 + gi.F0, inner_own.F1, go.M0 + gi.M0, inner_own.M1, inner_own.frame)
    return SharedParts(outer_own, inner_own, rest)


def state_robot(robot: Robot, locked: str = OUTER) -> Robot:
    """The single-snake state ``locked`` of a whole HARP (both snakes at every link) as one snake:
    the carrier (the outer robot, or the inner as a :class:`Robot`) with the passenger's link
    mass added at the pair's mass-weighted centre of mass, and no ``robot.inner``.

    The nested links share their frames (docs/model.md §9.1) and the passenger's cables are
    slack, so the weights of §3 are linear in ``m com`` per link: this robot's wrench is
    :func:`locked_wrenches`'s (tested to 1e-12). It is what every one-snake solver takes (the
    closed form's batch, the C library, the planner's validity check, the studies) in ``outer``
    and ``inner``; with the carrier's tensions (``Problem.carrier_tensions``).
    """
    if robot.inner is None:
        return robot
    if locked not in (OUTER, INNER):
        raise ValueError(f"locked={locked!r} has two contacts: see shared_parts")
    inner = robot.inner.robot(robot)
    carrier, passenger = (robot, inner) if locked == OUTER else (inner, robot)
    m = carrier.link_mass + passenger.link_mass
    com = None if m == 0 else tuple(float(x) for x in (carrier.link_mass * carrier.center_of_mass
                                                        + passenger.link_mass * passenger.center_of_mass) / m)
    return replace(carrier, link_mass=m, com=com, inner=None)
