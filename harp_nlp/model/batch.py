"""The inputs of a batch of B problems (:func:`payload_batch`), checked as the dataclasses check
them: per-problem robot parameters (:class:`RobotBatch`) and the problem arrays.

A :class:`RobotBatch` has the attributes of a :class:`Robot` that the kinematics, the wrenches
and the contact model read, each an array over the B problems (``(B,)``; ``(B, K)`` for the
tendon angles, ``(B, 3)`` for the centre of mass), so the same code broadcasts over problems.
The link count and the tendon count are shared.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _checks as check
from ..errors import ProblemError
from ..limits import MAX_TENDON_FRICTION
from .robot import MIN_LENGTH, Robot, coincident_tendons

#: Robot fields that ``params`` may give per problem, and the trailing shape of each.
PER_PROBLEM = {"friction": (), "contact_radius": (), "ring_radius": (), "tendon_radius": (),
               "channel_length": (), "link_length": (), "link_mass": (), "tendon_angles_deg": ("K",),
               "com": (3,), "tendon_friction": ()}
LENGTHS = ("link_length", "tendon_radius", "channel_length", "contact_radius", "ring_radius")


@dataclass(frozen=True, eq=False)
class RobotBatch:
    """Per-problem robot parameters; arrays over the leading problem axis (SI units)."""

    links: int
    link_length: np.ndarray
    tendon_radius: np.ndarray
    channel_length: np.ndarray
    contact_radius: np.ndarray
    ring_radius: np.ndarray
    friction: np.ndarray
    link_mass: np.ndarray
    tendon_angles_deg: np.ndarray     #: (B, K)
    center_of_mass: np.ndarray        #: (B, 3), each link's body frame
    tendon_friction: np.ndarray       #: (B,), mu_t (docs/model.md §8)

    @property
    def tendons(self) -> int:
        return self.tendon_angles_deg.shape[-1]

    @property
    def tendon_angles(self) -> np.ndarray:
        return np.deg2rad(self.tendon_angles_deg)

    @property
    def torsion_friction(self) -> np.ndarray:
        """mu_m = mu_f r_c, eq. (16), m."""
        return self.friction * self.ring_radius

    def __getitem__(self, rows: Any) -> "RobotBatch":
        """The problems ``rows`` (a slice or index array)."""
        return RobotBatch(self.links, *(getattr(self, k)[rows] for k in _ARRAYS))


_ARRAYS = ("link_length", "tendon_radius", "channel_length", "contact_radius", "ring_radius",
           "friction", "link_mass", "tendon_angles_deg", "center_of_mass", "tendon_friction")


def robot_batch(robot: Robot, params: Any, B: int) -> RobotBatch:
    """``robot``'s parameters for B problems, overridden per problem by ``params`` (a mapping
    from the names of :data:`PER_PROBLEM` to arrays), checked as :class:`Robot` checks them
    (keys ``params.NAME[b]``)."""
    params = check.mapping({} if params is None else params, "params", PER_PROBLEM)
    K = robot.tendons
    values: dict[str, np.ndarray] = {}
    for name, trail in PER_PROBLEM.items():
        shape = (B,) + tuple(K if d == "K" else d for d in trail)
        if name not in params:
            continue
        key = f"params.{name}"
        a = array(params[name], key, shape)
        if name == "friction" or name in LENGTHS:
            positive(a, key)
        if name in LENGTHS:
            at_least(a, key, MIN_LENGTH, f"must be at least {MIN_LENGTH:g} m, got {{}}")
        if name in ("link_mass", "tendon_friction"):
            at_least(a, key, 0.0, "must be >= 0, got {}")
        if name == "tendon_friction":
            at_most(a, key, MAX_TENDON_FRICTION, f"must be <= {MAX_TENDON_FRICTION:g} (the limit), got {{}}")
        values[name] = a
    get = lambda k: values.get(k, np.full(B, getattr(robot, k)))  # noqa: E731
    L, d = get("link_length"), get("channel_length")
    bad = np.flatnonzero(d >= L)
    if bad.size:
        b = bad[0]
        raise ProblemError(f"must be < link_length ({L[b]:g} m), got {d[b]:g} m: the free tendon"
                           " segment between links would have no length",
                           key=f"params.{'channel_length' if 'channel_length' in values else 'link_length'}[{b}]")
    angles = values.get("tendon_angles_deg", np.broadcast_to(np.asarray(robot.tendon_angles_deg), (B, K)))
    if "tendon_angles_deg" in values:
        bad = np.flatnonzero(coincident_tendons(angles))
        if bad.size:
            raise ProblemError("two tendons at the same angle", key=f"params.tendon_angles_deg[{bad[0]}]")
    if "com" in values:
        com = values["com"]
    elif robot.com is not None:
        com = np.broadcast_to(robot.center_of_mass, (B, 3))
    else:                                          # halfway between the rotation centres
        com = np.stack([-L / 2, np.zeros(B), np.zeros(B)], axis=-1)
    return RobotBatch(robot.links, L, get("tendon_radius"), d, get("contact_radius"),
                      get("ring_radius"), get("friction"), get("link_mass"), angles, com,
                      get("tendon_friction"))


# -- array checks (the messages of _checks.number, keyed by the first bad entry) -------------
def array(value: Any, key: str, shape: tuple[int | None, ...], broadcast: bool = False,
          hint: str = "") -> np.ndarray:
    """A finite float array of ``shape`` (None: any length; missing leading axes are added),
    or broadcast to ``shape`` with ``broadcast``."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ProblemError(f"expected an array of numbers, got {check._show(value)}", key=key) from None
    shown = lambda: "(" + ", ".join("B" if d is None else str(d) for d in shape) + ("," if len(shape) == 1 else "") + ")"  # noqa: E731
    if broadcast:
        if a.shape != shape:
            try:
                a = np.broadcast_to(a, shape)
            except ValueError:
                raise ProblemError(f"expected shape {shown()} or one that broadcasts to it, got {a.shape}{hint}",
                                   key=key) from None
    else:
        a = a.reshape((1,) * (len(shape) - a.ndim) + a.shape) if a.ndim < len(shape) else a
        if a.ndim != len(shape) or any(d is not None and d != m for d, m in zip(shape, a.shape)):
            raise ProblemError(f"expected shape {shown()}, got {a.shape}{hint}", key=key)
    if not within(a, check.MAX_MAGNITUDE):
        ok = np.isfinite(a)
        if not ok.all():
            raise ProblemError(f"must be finite, got {a[~ok][0]}", key=_at(key, ~ok))
        big = np.abs(a) > check.MAX_MAGNITUDE
        raise ProblemError(f"magnitude beyond {check.MAX_MAGNITUDE:g} (SI units), got {a[big][0]:g}",
                           key=_at(key, big))
    return a


def within(a: np.ndarray, bound: float) -> bool:
    """Every entry of ``a`` finite and within ``bound`` in magnitude: two reductions, no
    temporary array (NaN fails both)."""
    return a.size == 0 or bool(a.max() <= bound and a.min() >= -bound)


def positive(a: np.ndarray, key: str) -> None:
    bad = a <= 0
    if bad.any():
        raise ProblemError(f"must be > 0, got {a[bad][0]:g}", key=_at(key, bad))


def at_least(a: np.ndarray, key: str, low: float, message: str) -> None:
    bad = a < low
    if bad.any():
        raise ProblemError(message.format(f"{a[bad][0]:g}"), key=_at(key, bad))


def at_most(a: np.ndarray, key: str, high: float, message: str) -> None:
    bad = a > high
    if bad.any():
        raise ProblemError(message.format(f"{a[bad][0]:g}"), key=_at(key, bad))


def _at(key: str, bad: np.ndarray) -> str:
    """``key`` with the index of the first True entry of ``bad``: ``key[b]`` or ``key[b][j]``."""
    idx = np.unravel_index(int(np.argmax(bad)), bad.shape) if bad.ndim else ()
    return key + "".join(f"[{i}]" for i in idx)
