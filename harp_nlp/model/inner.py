"""The inner snake and the locked states of the whole HARP (docs/model.md §9).

A HARP is two concentric snakes. :class:`InnerSnake` is the ``robot.inner`` block: the inner
snake's own contact geometry, mass and channel, with one central tendon (a tendon at radius 0,
docs/model.md §9.1). It shares the outer snake's links, pitch and frames. Every value is
**assumed** (the paper gives no inner dimensions; the table of docs/model.md §9.1 says where each
came from).

The states' joint wrenches are in :mod:`.states`.
"""
from __future__ import annotations

from dataclasses import dataclass, fields
from typing import TYPE_CHECKING, Any

from . import _checks as check
from ..errors import ProblemError
from .keys import children

if TYPE_CHECKING:
    from .robot import Robot

OUTER, INNER, BOTH = "outer", "inner", "both"
#: The states of ``locked`` (docs/model.md §9.2), the default first.
LOCKED_STATES = (OUTER, INNER, BOTH)
#: The central cable's tension when a file gives none (N): CMU's medsnake tensions the inner
#: cable to 30 N, later to 60 N (docs/model.md §9.1).
DEFAULT_INNER_TENSION = 30.0


@dataclass(frozen=True)
class InnerSnake:
    """The inner snake of a HARP (``robot.inner``; docs/model.md §9.1). Every value is assumed.

    Parameters
    ----------
    contact_radius, ring_radius : float
        r_o', r_c' (m): its contact sphere and ring (eqs. 15-16).
    friction : float
        mu_f', its link-to-link Coulomb friction.
    link_mass : float
        m' (kg per link).
    com : sequence of 3 float, optional
        Each inner link's centre of mass in its frame; None: [-L/2, 0, 0].
    channel_length : float
        d' (m), the central cable's channel in a link; < the outer's link_length.
    tendon_friction : float
        mu_t' of the central cable in its channels (docs/model.md §8).
    load_share : float, optional
        The inner contact's fixed share 1 - s_i of the rest of the wrench in ``both``, in [0, 1];
        None: the share is free (the possible-equilibrium criterion).

    Examples
    --------
    >>> import harp_nlp
    >>> robot = harp_nlp.Robot(inner={"friction": 0.5})
    >>> robot.inner.friction, robot.inner.contact_radius
    (0.5, 0.003)
    """

    contact_radius: float = 3.0e-3       #: r_o' (assumed: fits inside the outer's 4.95 mm tendons)
    ring_radius: float = 2.4e-3          #: r_c' (assumed: the outer's ratio r_c/r_o)
    friction: float = 0.58               #: mu_f' (assumed: the outer's material)
    link_mass: float = 0.25e-3           #: m' (assumed: 1 g scaled by the cross-section)
    com: tuple[float, float, float] | None = None
    channel_length: float = 6.0e-3       #: d' (assumed: the outer's)
    tendon_friction: float = 0.0         #: mu_t'
    load_share: float | None = None      #: the inner contact's fixed share 1 - s_i, or None

    def __post_init__(self) -> None:
        set_ = lambda name, value: object.__setattr__(self, name, value)  # noqa: E731
        for name in ("contact_radius", "ring_radius", "friction", "channel_length"):
            set_(name, check.number(getattr(self, name), f"robot.inner.{name}", positive=True))
        for name in ("link_mass", "tendon_friction"):
            set_(name, check.number(getattr(self, name), f"robot.inner.{name}", nonnegative=True))
        if self.com is not None:
            set_("com", check.numbers(self.com, "robot.inner.com", length=3))
        if self.load_share is not None:
            x = check.number(self.load_share, "robot.inner.load_share", nonnegative=True)
            if x > 1:
                raise ProblemError(f"must be in [0, 1], got {self.load_share}", key="robot.inner.load_share")
            set_("load_share", x)

    def robot(self, outer: "Robot") -> "Robot":
        """The inner snake as a :class:`Robot`: the outer's links and pitch, one central tendon
        (``tendon_angles_deg = [0]``, ``tendon_radius = 0``) and its own contact and mass."""
        from .robot import Robot

        if self.channel_length >= outer.link_length:
            raise ProblemError(f"must be < robot.link_length ({outer.link_length:g} m), got "
                               f"{self.channel_length:g} m", key="robot.inner.channel_length")
        return Robot(links=outer.links, link_length=outer.link_length, tendon_radius=0.0,
                     channel_length=self.channel_length, contact_radius=self.contact_radius,
                     ring_radius=self.ring_radius, friction=self.friction, link_mass=self.link_mass,
                     com=self.com, tendon_angles_deg=(0.0,), max_bend_deg=outer.max_bend_deg,
                     tendon_friction=self.tendon_friction)

    def to_dict(self) -> dict[str, Any]:
        """The ``robot.inner`` mapping (``com`` and ``load_share`` only when set)."""
        out = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if value is None:
                continue
            out[f.name] = list(value) if isinstance(value, tuple) else value
        return out

    @classmethod
    def of(cls, value: Any) -> "InnerSnake":
        """An :class:`InnerSnake` from itself or a mapping (``inner:`` alone: the defaults)."""
        if isinstance(value, InnerSnake):
            return value
        return cls(**check.mapping({} if value is None else value, "robot.inner", children("robot.inner")))


def check_locked(locked: Any, inner: InnerSnake | None) -> str:
    """``locked`` as one of :data:`LOCKED_STATES`; ``inner`` and ``both`` need ``robot.inner``."""
    if locked not in LOCKED_STATES:
        raise ProblemError(f"must be one of {', '.join(LOCKED_STATES)}, got {locked!r}", key="locked")
    if locked != OUTER and inner is None:
        raise ProblemError(f"{locked!r} needs a robot.inner block (the inner snake; every key of it "
                           "is optional)", key="locked")
    return locked


def outer_only(robot: "Robot", what: str) -> None:
    """Refuse a whole HARP (``robot.inner``) where ``what`` models the outer snake alone."""
    if robot.inner is not None:
        raise ProblemError(f"{what} models the outer snake alone and does not take the inner snake yet: "
                           "remove robot.inner, or use solve, plot, optimize, tension-sweep, envelope, deploy, gait or view",
                           key="robot.inner")
