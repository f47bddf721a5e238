"""Robot geometry and its defaults: the paper's prototype (docs/model.md §7).

Values the paper does not give are marked *assumed* (docs/model.md §7): ``channel_length``,
``ring_radius``, ``link_mass`` and, by consequence, ``com``.
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from . import _checks as check
from ..errors import ProblemError
from .inner import InnerSnake
from .keys import children
from ..limits import MAX_LINKS, MAX_TENDON_FRICTION, MAX_TENDONS


MIN_LENGTH = 1e-9        #: m: shorter lengths are not a robot (and underflow the moments)


def coincident_tendons(angles_deg: Any) -> np.ndarray:
    """Whether two tendon angles (deg, along the last axis) coincide modulo 360 deg, to 1e-9:
    the gaps between neighbours on the circle, the one across 0/360 deg included (0 and
    -1e-13 deg coincide)."""
    wrapped = np.sort(np.mod(np.asarray(angles_deg, dtype=float), 360.0), axis=-1)
    gaps = np.diff(wrapped, axis=-1, append=wrapped[..., :1] + 360.0)
    return (gaps < 1e-9).any(axis=-1)


@dataclass(frozen=True)
class Robot:
    """A HARP outer snake: ``links`` equal links joined by spherical friction joints.

    A frozen dataclass; the defaults are the paper's prototype (docs/model.md §7). Every field
    is a key of a problem file's ``robot:`` section (docs/reference/problem-file.md).

    Parameters
    ----------
    links : int
        n, 1 .. ``MAX_LINKS``.
    link_length : float
        L, m, the pitch between rotation centres.
    tendon_radius : float
        r, m (eq. 1).
    channel_length : float
        d, m, a link's tendon channel (eq. 2); must be < ``link_length``. Assumed.
    contact_radius : float
        r_o, m, the contact sphere (eq. 15).
    ring_radius : float
        r_c, m, the contact ring: mu_m = friction * ring_radius (eq. 16). Assumed.
    friction : float
        mu_f, link-to-link Coulomb friction.
    link_mass : float
        kg per link. Assumed.
    com : sequence of 3 float, optional
        Each link's centre of mass in its own frame; None means [-L/2, 0, 0].
    tendon_angles_deg : sequence of float
        a_k, degrees (eq. 1), at least 3 tendons, no two at one angle; or one central tendon
        (one angle) with ``tendon_radius = 0`` (docs/model.md §9.1).
    max_bend_deg : float, optional
        The joint limit |phi_i|, degrees: shapes beyond it are refused (default: no limit).
    inner : InnerSnake or mapping, optional
        The inner snake (``robot.inner``, docs/model.md §9); None: the outer snake alone.

    Raises
    ------
    ProblemError
        If a value is out of range (it names the key, e.g. ``robot.channel_length``).

    Examples
    --------
    >>> import harp_nlp
    >>> robot = harp_nlp.Robot(friction=0.5)
    >>> robot.links, robot.tendons, round(robot.torsion_friction * 1e3, 3)    # mu_m in mm
    (20, 3, 2.5)
    """

    links: int = 20                      #: n (paper)
    link_length: float = 8.5e-3          #: L, pitch between rotation centres (paper: 170 mm / 20)
    tendon_radius: float = 4.95e-3       #: r, eq. (1) (paper)
    channel_length: float = 6.0e-3       #: d, eq. (2) (assumed)
    contact_radius: float = 6.35e-3      #: r_o, contact sphere, eq. (15) (paper)
    ring_radius: float = 5.0e-3          #: r_c, contact ring, eq. (16) (assumed)
    friction: float = 0.58               #: mu_f, calibrated (paper)
    link_mass: float = 1.0e-3            #: m per link (assumed)
    com: tuple[float, float, float] | None = None
    tendon_angles_deg: tuple[float, ...] = (-90.0, 30.0, 150.0)   #: a_k, eq. (1)
    max_bend_deg: float | None = None    #: joint limit |phi_i|, deg; None: no limit
    tendon_friction: float = 0.0         #: mu_t, tendon-channel friction (docs/model.md §8)
    inner: InnerSnake | None = None      #: the inner snake (docs/model.md §9); None: none
    _com: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        set_ = lambda name, value: object.__setattr__(self, name, value)  # noqa: E731
        set_("links", check.integer(self.links, "robot.links", minimum=1, maximum=MAX_LINKS))
        central = self.tendon_radius == 0 and not isinstance(self.tendon_radius, bool)
        for name in ("link_length", "tendon_radius", "channel_length", "contact_radius",
                     "ring_radius", "friction"):
            if name == "tendon_radius" and central:          # one central tendon (§9.1)
                set_(name, check.number(self.tendon_radius, "robot.tendon_radius", nonnegative=True))
                continue
            set_(name, check.number(getattr(self, name), f"robot.{name}", positive=True))
            if name != "friction" and getattr(self, name) < MIN_LENGTH:
                raise ProblemError(f"must be at least {MIN_LENGTH:g} m, got {getattr(self, name):g}",
                                   key=f"robot.{name}")
        set_("link_mass", check.number(self.link_mass, "robot.link_mass", nonnegative=True))
        set_("tendon_friction", check.number(self.tendon_friction, "robot.tendon_friction", nonnegative=True))
        if self.tendon_friction > MAX_TENDON_FRICTION:
            raise ProblemError(f"must be <= {MAX_TENDON_FRICTION:g} (the limit: channel friction"
                               f" coefficients are below about 1), got {self.tendon_friction:g}",
                               key="robot.tendon_friction")
        if self.channel_length >= self.link_length:
            raise ProblemError(
                f"must be < link_length ({self.link_length:g} m), got {self.channel_length:g} m:"
                " the free tendon segment between links would have no length",
                key="robot.channel_length")
        angles = check.numbers(self.tendon_angles_deg, "robot.tendon_angles_deg", max_length=MAX_TENDONS)
        if central and len(angles) != 1:         # the likelier slip is the radius: name it
            raise ProblemError(f"must be > 0 with {len(angles)} tendons, got 0 (0 is one central tendon, "
                               "with one angle in robot.tendon_angles_deg)", key="robot.tendon_radius")
        if not central and len(angles) < 3:
            raise ProblemError(f"expected at least 3 tendons, got {len(angles)} (one central tendon "
                               "needs tendon_radius: 0)", key="robot.tendon_angles_deg")
        set_("tendon_angles_deg", angles)
        if coincident_tendons(angles):
            raise ProblemError("two tendons at the same angle", key="robot.tendon_angles_deg")
        if self.max_bend_deg is not None:
            set_("max_bend_deg", check.number(self.max_bend_deg, "robot.max_bend_deg", positive=True))
        if self.com is not None:
            set_("com", check.numbers(self.com, "robot.com", length=3))
            set_("_com", np.array(self.com))
        else:
            set_("_com", np.array([-self.link_length / 2, 0.0, 0.0]))
        self._com.setflags(write=False)
        if self.inner is not None:
            set_("inner", InnerSnake.of(self.inner))

    # -- derived quantities ------------------------------------------------------------
    @property
    def tendons(self) -> int:
        """K, the number of tendons."""
        return len(self.tendon_angles_deg)

    @property
    def torsion_friction(self) -> float:
        """mu_m = mu_f * r_c, eq. (16), in m."""
        return self.friction * self.ring_radius

    @property
    def tendon_angles(self) -> np.ndarray:
        """a_k in rad, eq. (1)."""
        return np.deg2rad(np.asarray(self.tendon_angles_deg))

    @property
    def center_of_mass(self) -> np.ndarray:
        """Each link's centre of mass in its body frame, m."""
        return self._com

    @property
    def length(self) -> float:
        """n * L, the snake's length when straight."""
        return self.links * self.link_length

    # -- round trip -----------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """The problem-file form (``robot:`` section); ``com`` only when set explicitly."""
        out: dict[str, Any] = {}
        for f in fields(self):
            if not f.init:
                continue
            value = getattr(self, f.name)
            if f.name in ("com", "max_bend_deg", "inner") and value is None:
                continue
            if f.name == "inner":
                out["inner"] = value.to_dict()
                continue
            if f.name == "tendon_friction" and value == 0:      # the default: files stay as they were
                continue
            out[f.name] = list(value) if isinstance(value, tuple) else value
        return out

    @classmethod
    def from_dict(cls, data: Any, key: str = "robot") -> "Robot":
        return cls(**check.mapping(data, key, children("robot")))      # the one key table
