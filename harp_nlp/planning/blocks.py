"""CasADi building blocks for a planner's own optimisation: kinematics, joint wrenches and the
constraints that make the snake hold a load, on SX or MX symbols (or plain numbers).

- :func:`link_frames`, :func:`tip_pose`: forward kinematics, eqs. (4)-(5) (docs/model.md §2);
- :func:`symbolic_wrenches`: the affine joint wrench F0 + F F1, M0 + F M1 of every joint, §3,
  with the tendon friction of §8 (:func:`smooth_angle`); ``joint_wrenches`` is its deprecated name;
- :func:`add_hold_constraints`: every joint's contact variables and the equilibrium, friction and
  socket constraints of :func:`harp_nlp.model.constraints.contact_constraints` (the one
  statement of the contact in the package, shared with the payload NLP and the tension
  optimiser), added to a :class:`casadi.Opti` or to a :class:`Program` for ``nlpsol``;
- :func:`link_points`: points along the links and the margin that keeps whole links outside
  spherical obstacles (the planner's obstacle constraints);
- :func:`certify_hold`: the closed-form check of a solution;
- :func:`ipopt_options`: solver options under which a solution keeps its variables' bounds
  exactly (IPOPT relaxes them by 1e-8 relative otherwise: tensions of 35.0000003 against 35).

The shape comes in one of two charts (``chart=``). ``"angles"``: the paper's (phi_i, theta_i)
of eq. (4), R = Rx(theta) Ry(phi) Rx(-theta). ``"vector"``: (a_i, b_i) = phi_i (cos theta_i,
sin theta_i), the joint's rotation vector [0, a_i, b_i]: the same rotations, but smooth and
regular through the straight joint, where theta is undefined and d/dtheta vanishes. Planners
should optimise in ``"vector"``.

**Holding at F is not holding everything up to F.** The payload is the first slip (§5), and a
joint can hold at 0 and at F and slip in between. A program can only impose holding at chosen
loads: :func:`add_hold_constraints` imposes it at ``fractions`` of the load (default 0, 1/2, 1; 0
is the shape holding itself). :func:`certify_hold` then computes the exact payload at the
solution by the closed form. If it falls short of the load, its ``next_fraction`` is the load
just past the first slip, as a fraction: call :func:`add_hold_constraints` again with it, on the
same program, and solve again (the constraint generation that :mod:`harp_nlp.studies.optimize`
runs). Friction may be made slightly ``conservative`` so that an optimum lying on a friction
constraint keeps strict slack in the true model.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

import casadi as ca
import numpy as np

from ..errors import deprecated
from ..model.constraints import CONTACT_LB, CONTACT_LBG, CONTACT_UB, CONTACT_UBG, contact_constraints
from ..model.contact import ContactState, contact_state
from ..model.kinematics import tendon_points
from ..model.loads import chain_terms
from ..model.robot import Robot
from ..model.kinematics import chain, rotation_entries

CHARTS = ("angles", "vector")
DEFAULT_FRACTIONS = (0.0, 0.5, 1.0)
_SMALL = 1e-6        #: rad^2: below it the rotation-vector chart uses its Taylor series


def ipopt_options(**overrides: Any) -> dict[str, Any]:
    """Options for ``opti.solver("ipopt", ...)`` or ``nlpsol(..., "ipopt", ...)`` with these blocks.

    Quiet (no banner, no iteration log, no timings), and the returned solution inside its
    variables' bounds: ``detect_simple_bounds`` makes an ``opti.bounded(lo, x, hi)`` on a
    variable a bound of IPOPT's rather than a constraint, and ``honor_original_bounds`` puts the
    final point back inside the bounds IPOPT relaxed (``bound_relax_factor``, 1e-8 relative).
    ``overrides`` (CasADi option names, e.g. ``**{"ipopt.max_iter": 500}``) replace or add.

    Examples
    --------
    >>> opts = ipopt_options()
    >>> opts["ipopt.honor_original_bounds"], opts["detect_simple_bounds"]
    ('yes', True)
    """
    return {"ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": False,
            "detect_simple_bounds": True, "ipopt.honor_original_bounds": "yes", **overrides}


# -- kinematics ------------------------------------------------------------------------------
def joint_rotation(u, v, chart: str = "angles"):
    """R_i^{i-1} of one joint, a 3x3 CasADi matrix: Rx(theta) Ry(phi) Rx(-theta) (eq. 4) for
    ``chart="angles"`` (u, v) = (phi, theta), or exp([0, a, b]^) for ``chart="vector"``
    (u, v) = (a, b) = phi (cos theta, sin theta)."""
    if chart == "angles":
        e = rotation_entries(ca.cos(u), ca.sin(u), ca.cos(v), ca.sin(v))
        return ca.vertcat(ca.horzcat(*e[0:3]), ca.horzcat(*e[3:6]), ca.horzcat(*e[6:9]))
    if chart != "vector":
        raise ValueError(f"unknown chart {chart!r} (choose from {', '.join(CHARTS)})")
    # Rodrigues: R = I + s K + c K^2, s = sin(phi)/phi, c = 2 sin^2(phi/2)/phi^2 (no
    # cancellation), both entire in x = phi^2: their Taylor series below _SMALL
    x = u * u + v * v
    small = x < _SMALL
    phi = ca.sqrt(ca.if_else(small, 1.0, x))
    s = ca.if_else(small, 1 - x / 6 + x * x / 120, ca.sin(phi) / phi)
    c = ca.if_else(small, 0.5 - x / 24 + x * x / 720, 2 * ca.sin(phi / 2) ** 2 / (phi * phi))
    K = ca.vertcat(ca.horzcat(0, -v, u), ca.horzcat(v, 0, 0), ca.horzcat(-u, 0, 0))
    return ca.DM.eye(3) + s * K + c * ca.mtimes(K, K)


def link_frames(u, v, link_length: float, chart: str = "angles") -> tuple[list, list]:
    """World rotations R_0..R_n (3x3) and origins O_0..O_n (3x1) of the links, eq. (5):
    R_i = R_{i-1} R_i^{i-1}, O_i = O_{i-1} + L R_i e_x. ``u``, ``v``: n joint coordinates each
    (a CasADi vector or a sequence) in ``chart``."""
    n = _length(u)
    return chain([joint_rotation(u[i], v[i], chart) for i in range(n)], link_length,
                 ca.DM.eye(3), ca.DM.zeros(3, 1), ca.mtimes)


def tip_pose(robot: Robot, u, v, point: Sequence[float] = (0.0, 0.0, 0.0), chart: str = "angles"):
    """The distal link's rotation R_n and the world position of ``point`` (in its frame, m):
    the tip (the load point by default its origin O_n); the tip axis is R_n[:, 0]."""
    R, O = link_frames(u, v, robot.link_length, chart)
    return R[-1], O[-1] + ca.mtimes(R[-1], _column(point))


# -- joint wrenches --------------------------------------------------------------------------
@dataclass(frozen=True)
class SymbolicWrench:
    """F0, F1, M0, M1 of every joint as 3 x n CasADi matrices (world frame, N and N m), and
    the socket axes x_{i-1} (3 x n): :class:`harp_nlp.JointWrench` on symbols."""

    F0: Any
    F1: Any
    M0: Any
    M1: Any
    axis: Any

    @property
    def joints(self) -> int:
        return self.F0.shape[1]

    def at(self, load) -> tuple[Any, Any]:
        """(F_i, M_i) at load magnitude ``load`` (a symbol or a number), 3 x n each."""
        return self.F0 + load * self.F1, self.M0 + load * self.M1


#: The smoothing of the turn angle in the CasADi blocks (docs/model.md §8.7), in units of
#: |u x v| for unit vectors: :func:`smooth_angle` is low by at most 0.3003 SMOOTH_ANGLE < 1e-9 rad
#: per turn, and by about SMOOTH_ANGLE^2 / (2 sin(angle)) away from a straight turn.
SMOOTH_ANGLE = 3e-9


def smooth_angle(u, v, smoothing=None):
    """angle(u, v) = atan2(|u x v|, u . v) (docs/model.md §8.1) with finite derivatives
    everywhere (the exact angle has a kink where u and v are parallel).

    With unit vectors and y = |u x v|, y is replaced by y^2 / sqrt(y^2 + e^2), e =
    :data:`SMOOTH_ANGLE`: a smooth function of u x v, equal to y at 0, and below y by at most
    max_t (t - t^2 / sqrt(t^2 + 1)) e = 0.30028 e (at y = 0.786 e). The derivative of atan2(y, x)
    in y is x / (x^2 + y^2), at most 1 / (1 - 1e-9) in magnitude here, so the angle is low by at
    most 0.3003 e = 9.01e-10 rad per turn.

    ``smoothing`` replaces e (a number or a symbol): a coarser e rounds the kink over a wider
    neighbourhood of the straight joint, for a first solve that the exact e then refines
    (:mod:`.plan`, docs/model.md §8.7); its error is 0.30028 e."""
    e = SMOOTH_ANGLE if smoothing is None else smoothing
    u, v = u / ca.norm_2(u), v / ca.norm_2(v)
    c = ca.cross(u, v)
    yy = ca.sumsqr(c)
    return ca.atan2(yy / ca.sqrt(yy + e**2), ca.dot(u, v))


def symbolic_wrenches(robot: Robot, u, v, tensions, direction=(0.0, 0.0, -1.0),
                      gravity=(0.0, 0.0, -9.81), load_point=(0.0, 0.0, 0.0),
                      chart: str = "angles", frames: tuple[list, list] | None = None,
                      tendon_state: str = "pulled", vertex: Sequence[int] | None = None,
                      smoothing=None, exponents=None, load_link: int | None = None,
                      loads: Sequence = ()) -> SymbolicWrench:
    """The joint wrenches of docs/model.md §3 (the corrected eqs. 6-11) on CasADi symbols:
    the same quantities as :func:`harp_nlp.joint_wrenches`. Any of the shape, the tensions
    (K), the load direction (a unit vector, not normalised here), gravity and the load point
    may be symbols or numbers. ``frames``: :func:`link_frames` of the shape, if already built.

    With ``robot.tendon_friction`` > 0 the segment crossing joint i carries
    T_k exp(sigma_k mu_t W_{k,i}) (§8), with the wraps W from :func:`smooth_angle`: sigma = -1
    for ``pulled``, +1 for ``released``; ``vertex`` (0/1 per tendon, 1: released) picks one
    vertex of the ``worst`` state's box (:func:`add_hold_constraints` holds at every vertex);
    ``exponents`` (n x K, symbols or numbers in [-1, 1]) instead gives each joint's and tendon's
    s_{k,i} of T_k exp(s_{k,i} mu_t W_{k,i}): a point of the box that follows the shape (the
    planners' ``worst`` state, fixed per outer iteration at the box search's minimiser).
    ``smoothing``: the e of :func:`smooth_angle` (default :data:`SMOOTH_ANGLE`). ``load_link``: the
    payload's link (default n; docs/model.md §3.1); ``loads``: known point loads as (link, point,
    force, moment) tuples (symbols or numbers), by :func:`harp_nlp.model.loads.chain_terms`."""
    from ..model.tendons import SIGN, WORST
    R, O = link_frames(u, v, robot.link_length, chart) if frames is None else frames
    n = len(R) - 1
    T = _column(tensions)
    K = robot.tendons
    if T.shape[0] != K:
        raise ValueError(f"expected {K} tensions, got {T.shape[0]}")
    if exponents is not None:
        sigma = lambda i, k: exponents[i, k]               # noqa: E731 - joint i (0-based), tendon k
    else:
        if vertex is None:
            if tendon_state == WORST:
                raise ValueError("the worst state has one wrench per vertex of its box: give vertex= or exponents=")
            vertex = [1 if SIGN[tendon_state] > 0 else 0] * K
        signs = [1.0 if x else -1.0 for x in vertex]
        sigma = lambda i, k: signs[k]                      # noqa: E731
    d, g, p = _column(direction), _column(gravity), _column(load_point)
    entry, exit_ = tendon_points(robot)
    entry, exit_, com = ca.DM(entry.T), ca.DM(exit_.T), ca.DM(robot.center_of_mass)
    weight = robot.link_mass * g
    k_load = n if load_link is None else int(load_link)
    tip = O[k_load] + ca.mtimes(R[k_load], p)
    known = [ca.DM.zeros(3, 1)] * n, [ca.DM.zeros(3, 1)] * n     # the known loads' dF_i, dM_i
    for link, point, force, moment in loads:
        terms = chain_terms(R, O, int(link), _column(point), _column(force), _column(moment), ca.cross, ca.mtimes)
        for i, (dF, dM) in enumerate(terms):
            known[0][i], known[1][i] = known[0][i] + dF, known[1][i] + dM
    coms = [O[j] + ca.mtimes(R[j], com) for j in range(1, n + 1)]
    ends = [(O[i] + ca.mtimes(R[i], entry), O[i - 1] + ca.mtimes(R[i - 1], exit_)) for i in range(1, n + 1)]
    mu = robot.tendon_friction
    scale = [[1.0] * K for _ in range(n)]           # exp(sigma mu W_{k,i}), joint i-1
    if mu > 0:
        W = [0.0] * K
        for i in range(1, n + 1):
            a, b = ends[i - 1]
            for k in range(K):
                s = a[:, k] - b[:, k]
                W[k] = W[k] + smooth_angle(R[i - 1][:, 0], s, smoothing)      # the exit turn of link i-1
                scale[i - 1][k] = ca.exp(sigma(i - 1, k) * mu * W[k])
                W[k] = W[k] + smooth_angle(s, R[i][:, 0], smoothing)          # the entry turn of link i
    F0, F1, M0, M1, axis = [], [], [], [], []
    com_sum = ca.DM.zeros(3, 1)
    for i in range(n, 0, -1):                       # joint i, distal first (the com sums)
        c = O[i - 1]
        com_sum = com_sum + coms[i - 1]
        a, b = ends[i - 1]                          # p_{i,k} and p'_{i-1,k}, 3 x K
        force, moment = ca.DM.zeros(3, 1), ca.DM.zeros(3, 1)
        for k in range(K):
            seg = b[:, k] - a[:, k]
            tension = T[k] if mu == 0 else T[k] * scale[i - 1][k]
            tau = tension * seg / ca.norm_2(seg)
            force = force + tau
            moment = moment + ca.cross(a[:, k] - c, tau)
        count = n - i + 1
        F0.append(force + count * weight + known[0][i - 1])
        M0.append(moment + ca.cross(com_sum - count * c, weight) + known[1][i - 1])
        M1.append(ca.cross(tip - c, d) if i <= k_load else ca.DM.zeros(3, 1))
        F1.append(d if i <= k_load else ca.DM.zeros(3, 1))
        axis.append(R[i - 1][:, 0])
    cols = lambda xs: ca.horzcat(*xs[::-1])          # noqa: E731 - joints 1..n
    return SymbolicWrench(cols(F0), cols(F1), cols(M0), cols(M1), cols(axis))


def joint_wrenches(*args, **kwargs) -> SymbolicWrench:
    """Deprecated name of :func:`symbolic_wrenches` (it shared its name, not its signature,
    with the numpy :func:`harp_nlp.joint_wrenches`); warns once (harp_nlp.deprecations)."""
    deprecated("harp_nlp.planning.joint_wrenches", "harp_nlp.planning.symbolic_wrenches")
    return symbolic_wrenches(*args, **kwargs)


def state_wrenches(robot: Robot, u, v, tensions, direction=(0.0, 0.0, -1.0), gravity=(0.0, 0.0, -9.81),
                   load_point=(0.0, 0.0, 0.0), chart: str = "angles", frames=None,
                   tendon_state: str = "pulled", smoothing=None, exponents=None, load_link: int | None = None,
                   loads: Sequence = ()) -> list[SymbolicWrench]:
    """The wrenches a program must hold for ``tendon_state``: one, or in ``worst`` with tendon
    friction one per vertex of the box (:func:`harp_nlp.model.tendons.box_vertices`), or with
    ``exponents`` (n x K, :func:`symbolic_wrenches`) the one at those points of the box; the
    closed-form certificate then searches the whole box (docs/model.md §8.5)."""
    from ..model.tendons import WORST, box_vertices
    on = {"load_link": load_link, "loads": loads}
    if tendon_state == WORST and exponents is not None and robot.tendon_friction > 0:
        return [symbolic_wrenches(robot, u, v, tensions, direction, gravity, load_point, chart, frames,
                                  smoothing=smoothing, exponents=exponents, **on)]
    if tendon_state != WORST:
        return [symbolic_wrenches(robot, u, v, tensions, direction, gravity, load_point, chart, frames, tendon_state,
                                  smoothing=smoothing, **on)]
    if robot.tendon_friction == 0:
        return [symbolic_wrenches(robot, u, v, tensions, direction, gravity, load_point, chart, frames, **on)]
    return [symbolic_wrenches(robot, u, v, tensions, direction, gravity, load_point, chart, frames,
                              vertex=[int(x) for x in row], smoothing=smoothing, **on)
            for row in box_vertices(robot.tendons)]


# -- programs: casadi.Opti or nlpsol ---------------------------------------------------------
class Program:
    """Variables, parameters, constraints and bounds collected for ``casadi.nlpsol``.

    ``variable`` and ``parameter`` return symbols of the program's type (SX by default);
    ``subject_to`` adds constraints with bounds; :meth:`nlp` and :meth:`bounds` give what
    ``nlpsol`` and its call need; :meth:`value` evaluates an expression at the initial guess.
    """

    def __init__(self, sym: type = ca.SX):
        self.sym = sym
        self._x, self._x0, self._lbx, self._ubx = [], [], [], []
        self._p, self._p0 = [], []
        self._g, self._lbg, self._ubg = [], [], []

    def variable(self, rows: int, cols: int = 1, lb=-np.inf, ub=np.inf, x0=0.0, name: str = "x"):
        x = self.sym.sym(f"{name}{len(self._x)}", rows, cols)
        self._x.append(ca.vec(x))
        for store, value in ((self._x0, x0), (self._lbx, lb), (self._ubx, ub)):
            store.append(_flat(value, rows, cols))
        return x

    def parameter(self, rows: int, cols: int = 1, value=0.0, name: str = "p"):
        p = self.sym.sym(f"{name}{len(self._p)}", rows, cols)
        self._p.append(ca.vec(p))
        self._p0.append(_flat(value, rows, cols))
        return p

    def subject_to(self, g, lb=0.0, ub=0.0) -> None:
        g = ca.vec(g)
        self._g.append(g)
        self._lbg.append(_flat(lb, g.shape[0], 1))
        self._ubg.append(_flat(ub, g.shape[0], 1))

    def set_initial(self, x, value) -> None:
        """Set the initial guess of a variable made by :meth:`variable`."""
        self._x0[self._index(self._x, x)] = _flat(value, *x.shape)

    def set_bounds(self, x, lb=-np.inf, ub=np.inf) -> None:
        """Set the bounds of a variable made by :meth:`variable`."""
        k = self._index(self._x, x)
        self._lbx[k], self._ubx[k] = _flat(lb, *x.shape), _flat(ub, *x.shape)

    def set_value(self, p, value) -> None:
        """Set the value of a parameter made by :meth:`parameter`."""
        self._p0[self._index(self._p, p)] = _flat(value, *p.shape)

    @staticmethod
    def _index(symbols: list, x) -> int:
        x = ca.vec(x)
        for k, s in enumerate(symbols):
            if s.shape == x.shape and ca.is_equal(s, x):
                return k
        raise ValueError("not a symbol made by this program")

    @property
    def x(self):
        return ca.vertcat(*self._x)

    @property
    def p(self):
        return ca.vertcat(*self._p)

    @property
    def g(self):
        return ca.vertcat(*self._g)

    def nlp(self, f) -> dict[str, Any]:
        """The ``nlpsol`` problem dictionary with objective ``f``."""
        return {"x": self.x, "p": self.p, "f": f, "g": self.g}

    def bounds(self) -> dict[str, np.ndarray]:
        """x0, lbx, ubx, lbg, ubg and p for the solver call."""
        cat = lambda xs: np.concatenate(xs) if xs else np.zeros(0)   # noqa: E731
        return {"x0": cat(self._x0), "lbx": cat(self._lbx), "ubx": cat(self._ubx),
                "lbg": cat(self._lbg), "ubg": cat(self._ubg), "p": cat(self._p0)}

    def value(self, expr, x=None, p=None) -> np.ndarray:
        """``expr`` evaluated at ``x`` and ``p`` (default: the initial guess and parameter values)."""
        b = self.bounds()
        f = ca.Function("value", [self.x, self.p], [expr])
        return np.asarray(f(b["x0"] if x is None else x, b["p"] if p is None else p))


@dataclass
class Hold:
    """What :func:`add_hold_constraints` added: the contact variables of each sample load."""

    fractions: list[float]
    contacts: list[Any]               #: per fraction, an 8 x n symbol [n, f_t/S, F_N/S, M_t/(S r_o)]
    force_scale: float                #: S, N
    contact_radius: float
    constraints: list[Any] = field(default_factory=list)

    def state(self, values: Sequence[np.ndarray]) -> list[ContactState]:
        """The contact states (SI) from solved values of :attr:`contacts` (8 x n arrays)."""
        S, ro = self.force_scale, self.contact_radius
        out = []
        for c in values:
            c = np.asarray(c, dtype=float).reshape(8, -1)
            ft = c[3:6].T * S
            out.append(ContactState(normal_force=c[6] * S, friction_force=np.linalg.norm(ft, axis=1),
                                    torsion=c[7] * S * ro, normal=c[0:3].T, friction=ft))
        return out


def add_hold_constraints(program, robot: Robot, u, v, tensions, load, direction=(0.0, 0.0, -1.0),
                         gravity=(0.0, 0.0, -9.81), load_point=(0.0, 0.0, 0.0), *,
                         fractions: Sequence[float] = DEFAULT_FRACTIONS, chart: str = "angles",
                         force_scale: float | None = None, conservative: float = 0.0,
                         wrench: "SymbolicWrench | Sequence[SymbolicWrench] | None" = None,
                         tendon_state: str = "pulled") -> Hold:
    """Add to ``program`` the contact variables of every joint at each sample load
    ``lam * load``, lam in ``fractions``, and the contact constraints that make the snake hold
    there: force and moment equilibrium, unit normal, Coulomb cone, torsion and socket side
    (:func:`harp_nlp.model.constraints.contact_constraints`, the one statement of the contact).

    The contact variables start at the closed-form contact state of the initial guess (exact
    where it holds). Holding at the samples is not holding up to ``load``: certify a solution
    with :func:`certify_hold`, and add its ``next_fraction`` when it does not hold.

    Parameters
    ----------
    program : casadi.Opti or harp_nlp.planning.blocks.Program
        The program to add to.
    robot : Robot
        The robot.
    u, v : casadi symbols or numbers
        The shape in ``chart``.
    tensions, load : casadi symbols or numbers
        N.
    direction, gravity, load_point : sequence of 3 float
        As in a problem file.
    fractions : sequence of float
        The sample loads, as fractions of ``load``.
    chart : {"angles", "vector"}
        ``(phi, theta)`` or the rotation vectors.
    force_scale : float, optional
        Forces are scaled by it (default: the largest unloaded joint wrench at the initial
        guess), and moments also by r_o.
    conservative : float
        Friction is ``(1 - conservative)`` times the robot's, so that an optimum on a constraint
        keeps strict slack in the true model.
    wrench : SymbolicWrench or list of SymbolicWrench, optional
        The joint wrenches, if already built (a list: each is held).
    tendon_state : {"pulled", "released", "worst"}
        With ``robot.tendon_friction`` > 0 (docs/model.md §8): the segment tensions of ``pulled``
        or ``released``; ``worst`` holds at every vertex of each joint's tension box, and
        :func:`certify_hold` searches the box.

    Returns
    -------
    Hold
        The contact variables added, per sample.

    Examples
    --------
    >>> import casadi as ca
    >>> import numpy as np
    >>> import harp_nlp
    >>> robot = harp_nlp.Robot(links=3)
    >>> opti = ca.Opti()
    >>> T, F = opti.variable(3), opti.variable()
    >>> opti.set_initial(T, [10, 10, 10]); opti.set_initial(F, 1.0)
    >>> _ = harp_nlp.add_hold_constraints(opti, robot, np.zeros(3), np.zeros(3), T, F, conservative=1e-7)
    >>> opti.subject_to(opti.bounded(0, T, 10)); opti.minimize(-F)
    >>> opti.solver("ipopt", {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes"})
    >>> sol = opti.solve()
    >>> p = harp_nlp.Problem(robot=robot, tensions=(10, 10, 10))
    >>> harp_nlp.certify_hold(p, sol.value(F), tensions=sol.value(T)).holds
    True
    """
    if wrench is None:
        wrenches = state_wrenches(robot, u, v, tensions, direction, gravity, load_point, chart,
                                  tendon_state=tendon_state)
    else:
        wrenches = [wrench] if isinstance(wrench, SymbolicWrench) else list(wrench)
    ro, n = robot.contact_radius, wrenches[0].joints
    target = _target(program)
    values = [tuple(target.value(x) for x in (w.F0, w.M0, w.F1, w.M1, w.axis)) for w in wrenches]
    load0 = float(np.asarray(target.value(load)).ravel()[0]) if not np.isscalar(load) else float(load)
    if force_scale is None:
        ok = all(x[0] is not None and np.all(np.isfinite(x[0])) for x in values)
        force_scale = float(max(max(np.linalg.norm(x[0], axis=0).max(), np.linalg.norm(x[1], axis=0).max() / ro)
                                for x in values) if ok else 1.0)
        force_scale = max(force_scale, 1e-6) if ok else 1.0
    S = float(force_scale)
    mu_f = (1 - conservative) * robot.friction
    mu_m = (1 - conservative) * robot.torsion_friction / ro
    hold = Hold(list(map(float, fractions)), [], S, ro)
    for lam in hold.fractions:
        for w, (F0, M0, F1, M1, axis) in zip(wrenches, values):
            C = target.variable(8, n, CONTACT_LB, CONTACT_UB)
            g = []
            for i in range(n):
                Fi = w.F0[:, i] + lam * load * w.F1[:, i]
                Mi = w.M0[:, i] + lam * load * w.M1[:, i]
                g.append(contact_constraints(C[:, i], Fi / S, Mi / (S * ro), mu_f, mu_m, w.axis[:, i]))
            g = ca.vertcat(*g)
            target.constrain(g, np.tile(CONTACT_LBG, n), np.tile(CONTACT_UBG, n))
            if F0 is not None:
                guess = contact_guess(F0.T, F1.T, M0.T, M1.T, axis.T, lam * load0, S, ro)
                if np.all(np.isfinite(guess)):
                    target.initial(C, guess)
            hold.contacts.append(C)
            hold.constraints.append(g)
    return hold


def contact_guess(F0, F1, M0, M1, axis, load: float, force_scale: float, contact_radius: float
                  ) -> np.ndarray:
    """The closed-form contact state (docs/model.md §4) of joint wrenches given as (n, 3)
    arrays, at ``load``, as the 8 x n scaled contact variables of :func:`add_hold_constraints`."""
    S, ro = force_scale, contact_radius
    with np.errstate(invalid="ignore", divide="ignore"):     # a vanishing wrench has no normal: NaN
        st = contact_state(F0 + load * F1, M0 + load * M1, ro, axis)
    return np.c_[st.normal, st.friction / S, st.normal_force / S, st.torsion / (S * ro)].T


def link_points(robot: Robot, origins: Sequence[Any], per_link: int = 2) -> tuple[list, float]:
    """Points along every link (O_{i-1} .. O_i, ``per_link`` intervals each) and the margin
    beyond an obstacle's radius that they must keep so that the whole link, a capsule of radius
    r_o about its axis, stays out: sample points s apart outside a sphere of radius
    sqrt(D^2 + (s/2)^2) keep the segment between them at least D from its centre, so
    |p - c| >= R + margin at these points is exact (and conservative by at most s^2/8D)."""
    s = robot.link_length / per_link
    pts = [origins[0]]
    for a, b in zip(origins[:-1], origins[1:]):
        pts += [a + (b - a) * (k / per_link) for k in range(1, per_link + 1)]
    return pts, s


def sphere_margin(radius: float, contact_radius: float, spacing: float) -> float:
    """The margin m with (R + m)^2 = (R + r_o)^2 + (s/2)^2 (see :func:`link_points`)."""
    return float(np.sqrt((radius + contact_radius) ** 2 + (spacing / 2) ** 2) - radius)


# -- certificate -----------------------------------------------------------------------------
@dataclass(frozen=True)
class HoldCertificate:
    """The closed form's verdict on a solution that holds ``load`` at sample loads."""

    load: float                     #: N, the load the program imposed
    payload: float | None           #: N, the exact payload (first slip); None if unbounded
    weakest_link: int | None
    binding: str | None

    @property
    def holds(self) -> bool:
        """True when every load in [0, load] is held (payload >= load)."""
        return self.payload is None or self.payload >= self.load * (1 - 1e-9)

    @property
    def next_fraction(self) -> float | None:
        """Where to add a sample (a fraction of ``load``): just past the first slip, or None."""
        if self.holds or self.load <= 0:
            return None
        return float(min(1.0, (self.payload + 1e-3 * (self.load - self.payload)) / self.load))


def certify_hold(problem, load: float, u=None, v=None, tensions=None, chart: str = "angles",
                 options=None) -> HoldCertificate:
    """Whether ``problem``, with a solution's shape and tensions, holds every load up to ``load``:
    its closed-form payload (docs/model.md §4-5).

    Parameters
    ----------
    problem : Problem
        The robot and load (and the shape and tensions where the solution gives none).
    load : float
        The load the program imposed, N.
    u, v : array_like, optional
        The solution's shape in ``chart`` (numbers).
    tensions : array_like, optional
        The solution's tensions, N.
    chart : {"angles", "vector"}
        ``(phi, theta)`` or the rotation vectors ``(a, b) = phi (cos theta, sin theta)``.
    options : Options, optional
        Solver options.

    Returns
    -------
    HoldCertificate
        ``payload`` (the first slip), ``holds`` (payload >= load), ``weakest_link``, ``binding``
        and ``next_fraction``, the sample load to add when it does not hold.

    Examples
    --------
    >>> import harp_nlp
    >>> p = harp_nlp.load_problem("problems/straight.yaml")
    >>> cert = harp_nlp.certify_hold(p, 1.8)
    >>> round(cert.payload, 4), cert.holds
    (1.87, True)
    """
    from ..options import Options
    from ..solvers.solve import solve

    p = with_solution(problem, u, v, tensions, chart)
    r = solve(p, method="closed-form", options=options or Options())
    return HoldCertificate(float(load), r.payload if r.bounded else None, r.weakest_link, r.binding)


def with_solution(problem, u=None, v=None, tensions=None, chart: str = "angles"):
    """``problem`` with numeric shape (``u``, ``v`` in ``chart``) and ``tensions``, where given;
    the shape is stored as ``joints_deg`` (phi >= 0, theta in (-180, 180]). Tensions within
    1e-6 (relative) below zero, IPOPT's bound relaxation, are taken as zero."""
    from dataclasses import replace

    from ..model import shapes

    if u is not None:
        phi, theta = to_angles(u, v, chart)
        problem = replace(problem, shape=shapes.joints_deg(np.c_[np.degrees(phi), np.degrees(theta)].tolist()))
    if tensions is not None:
        t = np.asarray(tensions, dtype=float).ravel()
        # IPOPT relaxes bounds by ~1e-8: a tension a hair below 0 is 0 (a real negative is refused)
        t = np.where((t < 0) & (t >= -1e-6 * max(1.0, float(np.abs(t).max()))), 0.0, t)
        problem = problem.with_tensions(t.tolist())
    return problem


def to_angles(u, v, chart: str = "vector") -> tuple[np.ndarray, np.ndarray]:
    """(phi, theta) arrays of numeric joint coordinates in ``chart``; from ``"vector"``,
    phi = |(a, b)| >= 0 and theta = atan2(b, a) (0 where straight)."""
    u, v = (np.asarray(x, dtype=float).ravel() for x in (u, v))
    if chart == "angles":
        return u, v
    if chart != "vector":
        raise ValueError(f"unknown chart {chart!r} (choose from {', '.join(CHARTS)})")
    return np.hypot(u, v), np.arctan2(v, u)


def to_vector(phi, theta) -> tuple[np.ndarray, np.ndarray]:
    """(a, b) = phi (cos theta, sin theta): the ``"vector"`` chart of joint angles."""
    phi, theta = np.asarray(phi, dtype=float), np.asarray(theta, dtype=float)
    return phi * np.cos(theta), phi * np.sin(theta)


# -- helpers ---------------------------------------------------------------------------------
class _OptiTarget:
    def __init__(self, opti: ca.Opti):
        self.opti = opti

    def variable(self, rows, cols, lb, ub):
        x = self.opti.variable(rows, cols)
        for r in range(rows):
            if np.isfinite(lb[r]):
                self.opti.subject_to(x[r, :] >= lb[r])
            if np.isfinite(ub[r]):
                self.opti.subject_to(x[r, :] <= ub[r])
        return x

    def constrain(self, g, lbg, ubg):
        eq = np.flatnonzero(lbg == ubg)
        lo = np.flatnonzero((lbg != ubg) & np.isfinite(lbg))
        hi = np.flatnonzero((lbg != ubg) & np.isfinite(ubg))
        if eq.size:
            self.opti.subject_to(g[eq.tolist()] == lbg[eq])
        if lo.size:
            self.opti.subject_to(g[lo.tolist()] >= lbg[lo])
        if hi.size:
            self.opti.subject_to(g[hi.tolist()] <= ubg[hi])

    def initial(self, x, value):
        self.opti.set_initial(x, value)

    def value(self, expr):
        try:
            return np.asarray(ca.DM(self.opti.value(expr, self.opti.initial())), dtype=float)
        except RuntimeError:          # a parameter without a value
            return None


class _ProgramTarget:
    def __init__(self, program: Program):
        self.program = program

    def variable(self, rows, cols, lb, ub):
        return self.program.variable(rows, cols, np.repeat(lb[:, None], cols, 1),
                                     np.repeat(ub[:, None], cols, 1), name="contact")

    def constrain(self, g, lbg, ubg):
        self.program.subject_to(g, lbg, ubg)

    def initial(self, x, value):
        self.program.set_initial(x, value)

    def value(self, expr):
        if not isinstance(expr, (ca.SX, ca.MX)):
            return np.asarray(ca.DM(expr), dtype=float)
        return self.program.value(expr)


def _target(program):
    if isinstance(program, ca.Opti):
        return _OptiTarget(program)
    if isinstance(program, Program):
        return _ProgramTarget(program)
    raise TypeError("expected a casadi.Opti or a harp_nlp.planning.Program")


def _length(x) -> int:
    return x.shape[0] * x.shape[1] if hasattr(x, "shape") and len(x.shape) == 2 else len(x)


def _column(x):
    """A CasADi column from a symbol or a sequence of numbers."""
    if isinstance(x, (ca.SX, ca.MX, ca.DM)):
        return ca.vec(x)
    return ca.DM(np.asarray(x, dtype=float).reshape(-1, 1))


def _flat(value, rows: int, cols: int) -> np.ndarray:
    """``value`` as a column-major flat array of rows*cols: a scalar, a (rows, cols) array, a
    (rows,) column repeated over the columns, or an already flat rows*cols array."""
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        return np.full(rows * cols, float(a))
    if a.shape == (rows, cols):
        return a.ravel(order="F").copy()
    if a.ndim == 1 and a.size == rows:
        return np.tile(a, cols)
    if a.size == rows * cols:
        return a.ravel().copy()
    raise ValueError(f"expected a value of shape ({rows}, {cols}), got {a.shape}")


#: The old name of :func:`certify_hold` (harp_nlp.deprecations): ``harp_nlp.hold_certificate`` warns; this
#: module-level one stays silent for code written against it, until the next release.
hold_certificate = certify_hold


#: The old name of :func:`add_hold_constraints` (harp_nlp.deprecations): ``harp_nlp.hold_constraints`` warns; this
#: module-level one stays silent for code written against it, until the next release.
hold_constraints = add_hold_constraints
