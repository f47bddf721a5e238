"""The contact model of a joint and its closed-form solution (docs/model.md §4, eqs. 12-16).

Link i-1 acts on the sub-chain i..n at one point c + r_o n of the contact sphere:

    f_c = F_N n + f_t   (f_t . n = 0, |f_t| = F_f)      m_c = r_o n x f_t + M_t n

with equilibrium F + f_c = 0, M + m_c = 0 and no slip while
F_N >= 0, F_f <= mu_f F_N, |M_t| <= mu_m F_N (mu_m = mu_f r_c, eq. 16).

The paper's normal chart n = [sin a, cos a sin b, cos a cos b] is singular at a = +-90 deg (the
unloaded straight joint), so nothing here solves in angles; :func:`contact_angles` only
reports them.

*Lift-off* (the joint opens): the contact point must stay on the socket side of the sphere,
n . x_{i-1} > 0, with x_{i-1} the axis of link i-1. The compressive branch of the closed
form flips n through the centre when the transmitted force changes sign (a pulled joint); the
condition catches that. It is our decision, the paper has no socket geometry: the socket is
taken as the hemisphere facing link i.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .robot import Robot

FORCE_SLIP = "force slip"
TORSION_SLIP = "torsion slip"
LIFT_OFF = "lift-off"
#: The constraints that can bind at a joint's payload, in the report's words.
BINDINGS = (FORCE_SLIP, TORSION_SLIP, LIFT_OFF)


@dataclass(frozen=True, eq=False)
class ContactState:
    """Contact forces of one or many joints (arrays broadcast over leading axes), SI units (§4).

    Attributes
    ----------
    normal_force : numpy.ndarray
        F_N, N (>= 0: the joint can only push).
    friction_force : numpy.ndarray
        F_f = |f_t|, N, the magnitude of the friction force in the contact plane.
    torsion : numpy.ndarray
        M_t, N m, the torsional friction moment about the normal.
    normal : numpy.ndarray
        n, (..., 3), the unit contact normal (world frame).
    friction : numpy.ndarray
        f_t, (..., 3), the friction force, perpendicular to ``normal``.

    Examples
    --------
    >>> import harp_nlp
    >>> p = harp_nlp.load_problem("problems/straight.yaml")
    >>> w = p.wrenches()
    >>> state = harp_nlp.solve_contact(w.F0[0], w.M0[0], p.robot.contact_radius)
    >>> round(float(state.normal_force), 3)          # unloaded base joint, N
    104.967
    """

    normal_force: np.ndarray     #: F_N >= 0, N
    friction_force: np.ndarray   #: F_f = |f_t|, N
    torsion: np.ndarray          #: M_t, N m, signed along n
    normal: np.ndarray           #: n, unit, world frame, (..., 3)
    friction: np.ndarray         #: f_t, world frame, (..., 3)


def contact_state(F: np.ndarray, M: np.ndarray, contact_radius: float,
                  axis: np.ndarray | None = None) -> ContactState:
    """The unique compressive contact state that balances the wrench (F, M) (docs/model.md §4.2).

    v = F_N^2 is the non-negative root of r_o^2 v^2 + (|M|^2 - r_o^2 |F|^2) v - (F.M)^2 = 0.
    F_f^2 = |F|^2 - v is computed as the small root of its own quadratic,
    r_o^2 w^2 - (r_o^2 |F|^2 + |M|^2) w + |F x M|^2 = 0, so that neither F_N nor F_f loses
    digits to cancellation. M_t = (F.M)/F_N, and

        n = (r_o s F - M x F + (c/r_o) M) / (r_o |F|^2 + c^2/r_o),  s = -F_N, c = -M_t.

    Parameters
    ----------
    F : numpy.ndarray
        Force transmitted through the joint, (..., 3), N.
    M : numpy.ndarray
        Moment about the joint's rotation centre, (..., 3), N m.
    contact_radius : float
        r_o, m (eq. 15).
    axis : numpy.ndarray, optional
        Stands in for n where the wrench vanishes and n is undefined (default NaN).

    Returns
    -------
    ContactState
        F_N, F_f, M_t, n and f_t, broadcast over the leading axes.

    Examples
    --------
    >>> import numpy as np
    >>> s = contact_state(np.array([-10.0, 0, 0]), np.zeros(3), 6.35e-3)   # pure compression
    >>> float(s.normal_force), float(s.friction_force), float(s.normal[0])
    (10.0, 0.0, 1.0)
    """
    F, M = np.asarray(F, dtype=float), np.asarray(M, dtype=float)
    ro = contact_radius
    FF, MM, FM = dot(F, F), dot(M, M), dot(F, M)
    FxM = np.cross(F, M)
    v, D = normal_force_squared(FF, MM, FM, ro)
    with np.errstate(divide="ignore", invalid="ignore"):
        w = np.where(D + MM + ro**2 * FF > 0, 2 * dot(FxM, FxM) / (MM + ro**2 * FF + D), 0.0)
        FN = np.sqrt(np.clip(v, 0.0, FF))
        Ff = np.sqrt(np.clip(w, 0.0, FF))
        # M_t^2 + r_o^2 F_f^2 = |M|^2; the sign is that of F.M (F_N M_t = F.M)
        Mt = np.where(FN > 0, FM / np.where(FN > 0, FN, 1.0),
                      np.sqrt(np.maximum(MM - ro**2 * Ff**2, 0.0)))
        s, c = -FN, -Mt
        num = (ro * s)[..., None] * F - np.cross(M, F) + (c / ro)[..., None] * M
        den = ro * FF + c**2 / ro
        n = num / den[..., None]
    fallback = np.full(F.shape, np.nan) if axis is None else np.broadcast_to(axis, F.shape)
    n = np.where((den > 0)[..., None], n, fallback)
    n = n / np.linalg.norm(n, axis=-1, keepdims=True)
    return ContactState(FN, Ff, Mt, n, -F - FN[..., None] * n)


def normal_force_squared(FF: np.ndarray, MM: np.ndarray, FM: np.ndarray, contact_radius: float
                         ) -> tuple[np.ndarray, np.ndarray]:
    """v = F_N^2, the non-negative root of r_o^2 v^2 + (MM - r_o^2 FF) v - FM^2 = 0, without
    cancellation, and the discriminant's root D (docs/model.md §4). FF = |F|^2, MM = |M|^2,
    FM = F.M. Analytic (the branch is chosen on real parts), so complex steps differentiate it.
    """
    ro2 = contact_radius**2
    b = MM - ro2 * FF
    D = np.sqrt(b**2 + 4 * ro2 * FM**2)
    with np.errstate(divide="ignore", invalid="ignore"):
        v = np.where(np.real(b) >= 0, np.where(np.real(D) > 0, 2 * FM**2 / (b + D), 0.0),
                     (D - b) / (2 * ro2))
    return v, D


def holds(w: Any, robot: Robot, load: np.ndarray) -> np.ndarray:
    """Whether the joints of the :class:`JointWrench` ``w`` hold at ``load`` (broadcast
    against the joints): the closed-form state passes :meth:`SlipMargins.holds`."""
    F, M = w.at(load)
    axis = np.broadcast_to(w.axis, F.shape)
    return slip_margins(contact_state(F, M, robot.contact_radius, axis), robot, axis).holds()


def equilibrium_residual(F: np.ndarray, M: np.ndarray, state: ContactState,
                         contact_radius: float) -> np.ndarray:
    """max |F + f_c|, |M + m_c| over the six equations (N and N m), per joint."""
    fc = state.normal_force[..., None] * state.normal + state.friction
    mc = (np.asarray(contact_radius)[..., None] * np.cross(state.normal, state.friction)
          + state.torsion[..., None] * state.normal)
    return np.maximum(np.abs(F + fc).max(axis=-1), np.abs(M + mc).max(axis=-1))


@dataclass(frozen=True, eq=False)
class SlipMargins:
    """How far each no-slip condition is from failing; negative means it fails.

    ``force`` = mu_f F_N - F_f (N); ``torsion`` = (mu_m F_N - |M_t|) / r_c (N, the same scale);
    ``lift_off`` = n . x_{i-1} (dimensionless, the socket side).
    """

    force: np.ndarray
    torsion: np.ndarray
    lift_off: np.ndarray

    def holds(self) -> np.ndarray:
        """True where the joint does not slip (all three margins non-negative)."""
        return (self.force >= 0) & (self.torsion >= 0) & (self.lift_off > 0)

    def worst(self) -> np.ndarray:
        """min(force, torsion) where the socket side holds, else -1: one scalar to bisect on."""
        return np.where(self.lift_off > 0, np.minimum(self.force, self.torsion), -1.0)


def slip_margins(state: ContactState, robot: Robot, axis: np.ndarray) -> SlipMargins:
    """The no-slip conditions of eqs. (14)-(16) and the lift-off condition (docs/model.md §4)."""
    mu_f, r_c = robot.friction, robot.ring_radius
    return SlipMargins(
        force=mu_f * state.normal_force - state.friction_force,
        torsion=mu_f * state.normal_force - np.abs(state.torsion) / r_c,
        lift_off=dot(state.normal, axis),
    )


def utilisation(state: ContactState, robot: Robot) -> np.ndarray:
    """max(F_f / (mu_f F_N), |M_t| / (mu_m F_N)) of a contact state, the larger of eqs. (14)-(15)'s
    demands over their capacities (1: at the slip); inf where F_N = 0 under a wrench, 0 where the
    contact carries nothing at all."""
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.maximum(state.friction_force / (robot.friction * state.normal_force),
                       np.abs(state.torsion) / (robot.torsion_friction * state.normal_force))
    return np.where(np.isnan(u), 0.0, u)


def binding_constraint(state: ContactState, robot: Robot, axis: np.ndarray,
                       scale: np.ndarray | float, tol: float = 1e-6) -> np.ndarray:
    """Which condition is critical in ``state`` at the slip load (array of names).

    Lift-off where the normal force has vanished (F_N <= tol * scale, ``scale`` a force of the
    problem such as :meth:`JointWrench.scale`) or n has reached the socket's rim; elsewhere the
    smaller of the force and torsion margins.
    """
    m = slip_margins(state, robot, axis)
    lifted = (state.normal_force <= tol * np.asarray(scale)) | (m.lift_off <= tol)
    return np.where(lifted, LIFT_OFF, np.where(m.force <= m.torsion, FORCE_SLIP, TORSION_SLIP))


def contact_angles(state: ContactState, frame: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The paper's alpha, beta, gamma (rad) of eqs. (12)-(13), read in link i-1's ``frame``.

    n = [sin a, cos a sin b, cos a cos b];  f_t / F_f = Rx(-b) Ry(a - pi/2) [0, -cos g, sin g].
    beta is NaN where n is along the link axis (cos a = 0) and gamma where F_f = 0: the chart
    does not define them there.
    """
    nl = np.einsum("...ji,...j->...i", frame, state.normal)      # R^T n
    fl = np.einsum("...ji,...j->...i", frame, state.friction)
    alpha = np.arcsin(np.clip(nl[..., 0], -1.0, 1.0))
    ca = np.sqrt(nl[..., 1] ** 2 + nl[..., 2] ** 2)
    beta = np.arctan2(nl[..., 1], nl[..., 2])
    beta = np.where(ca > 1e-9, np.where(beta <= -np.pi + 1e-12, np.pi, beta), np.nan)  # (-pi, pi]
    # contact-frame components of f_t: Rc^T f, Rc = Rx(-b) Ry(a - pi/2)
    b0 = np.nan_to_num(beta)
    cb, sb = np.cos(b0), np.sin(b0)
    y = cb * fl[..., 1] - sb * fl[..., 2]          # (Rx(-b)^T f)_y = (Rx(b) f)_y
    z = sb * fl[..., 1] + cb * fl[..., 2]
    x = fl[..., 0]
    ang = alpha - np.pi / 2                        # Ry(ang)^T [x, y, z]: y unchanged
    zc = np.sin(ang) * x + np.cos(ang) * z
    has_friction = state.friction_force > 1e-12 * (1.0 + state.normal_force)
    gamma = np.where(has_friction & (ca > 1e-9), np.arctan2(zc, -y), np.nan)
    return alpha, beta, gamma


def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return (a * b).sum(axis=-1)
