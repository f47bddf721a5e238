"""Exact payload from the closed-form contact solution (docs/model.md §4.4, §5, §6.2).

Scale-free units: forces in units of the joint's wrench scale f_s (its unloaded wrench,
:meth:`JointWrench.scale`), moments in units of f_s r_o, and the load as t = F / f_L with
f_L = f_s / max(|F1|, |M1|/r_o), the load whose own wrench is as large as the unloaded one.
Then both halves of the wrench, W0 and t W1, have coefficients of order one whatever the
forces, the lengths or the lever of the load (a load 1e6 m from the tip slips at 1e-8 f_s:
t stays of order one), and the few numerical thresholds below (Ferrari's, the companion
matrix's, the narrow interval's) are relative to the joint's own scales. The squared
norms and the dot product of the joint wrench are polynomials in t:
FF = |F|^2, MM = |M|^2 (quadratic), FM = F.M (quadratic; linear for a point load). The
no-slip conditions are exactly polynomial sign conditions:

    force slip     F_f <= mu_f F_N   <=>  P_f = mu^2 FF^2 - (1 + mu^2) MM FF + (1 + mu^2)^2 FM^2 >= 0
    torsion slip   |M_t| <= mu_m F_N <=>  P_t = FF - MM + (mu_m - 1/mu_m) |FM| >= 0
                                            (a quadratic on each side of FM = 0)

(from q(v) = v^2 + (MM - FF) v - FM^2, whose positive root is F_N^2, evaluated at the
boundary values of v; r_o = 1 in these units). Between consecutive real roots of P_f, of P_t
on both sides, of FM, and the point where the transmitted force is smallest (where a pulled
joint opens), every sign is constant; so the payload is the first candidate after which the
joint fails, found by testing one point inside each interval. The quartic is solved by
Ferrari's method (the companion matrix's eigenvalues where it is degenerate or the polish does
not converge); every root is polished by Newton steps.

Lift-off through the rim of the socket (n . x_{i-1} crossing 0 with F_N > 0, x_{i-1} = e):
squaring n . e = 0 and reducing it modulo q(v) gives a polynomial of degree 8 in t,

    R = FM^2 S^2 + (MM - FF) S B - B^2,   S = Fe^2 + Me^2,   B = X^2 + Fe^2 (MM - FF) - 2 Fe FM Me

(Fe = F.e, Me = M.e, X = (M x F).e), whose real roots are more candidates (squaring adds
spurious ones; the interval test makes them harmless). A rim crossing before force slip needs
|F.e| <= F_f <= mu |F| / sqrt(1 + mu^2), i.e. mu^2 FF - (1 + mu^2) Fe^2 >= 0 somewhere before
the first slip: only joints where that quadratic is non-negative pay for the octic.

Everything is vectorised over any number of joints and problems.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from ..errors import ProblemError
from ..limits import MAX_BATCH_JOINTS
from ..model import _checks as check
from ..model.batch import RobotBatch, array, at_least, robot_batch, within
from ..model.loads import BodyLoads
from ..model.contact import BINDINGS, dot, contact_state, holds, normal_force_squared
from ..model.inner import OUTER, outer_only
from ..model.states import state_robot
from . import kernel
from ..options import Options
from .result import SLIPS_UNLOADED, SOLVED, UNBOUNDED, LinkResult, link_results
from ..model.robot import Robot
from ..model.shapes import MAX_ANGLE
from ..model.tendons import PULLED, WORST, check_state, search_box_minimum, search_evaluations
from ..model.wrench import JointWrench, joint_wrenches

def _pmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Product of polynomials with ascending coefficients along the last axis."""
    out = np.zeros(np.broadcast_shapes(a.shape[:-1], b.shape[:-1]) + (a.shape[-1] + b.shape[-1] - 1,))
    for k in range(a.shape[-1]):
        out[..., k:k + b.shape[-1]] += a[..., k:k + 1] * b
    return out


def _pval(c: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Horner evaluation; c (..., d+1) ascending, t broadcast against c[..., 0]."""
    out = np.zeros(np.broadcast_shapes(c.shape[:-1], np.shape(t)))
    for k in range(c.shape[-1] - 1, -1, -1):
        out = out * t + c[..., k]
    return out


def _pder(c: np.ndarray) -> np.ndarray:
    return c[..., 1:] * np.arange(1, c.shape[-1])


def _quadratic_roots(c: np.ndarray) -> np.ndarray:
    """Real roots of c0 + c1 t + c2 t^2 (NaN where none), stable; (..., 2)."""
    c0, c1, c2 = c[..., 0], c[..., 1], c[..., 2]
    disc = c1**2 - 4 * c0 * c2
    with np.errstate(divide="ignore", invalid="ignore"):
        q = -0.5 * (c1 + np.copysign(np.sqrt(disc), c1))
        r = np.stack([q / c2, c0 / q], axis=-1)
        linear = np.abs(c2) <= 1e-14 * (np.abs(c0) + np.abs(c1))
        r = np.where(linear[..., None], np.stack([-c0 / c1, np.full_like(c0, np.nan)], -1), r)
    return np.where((disc >= 0)[..., None] | linear[..., None], r, np.nan)


def _roots(c: np.ndarray) -> np.ndarray:
    """Real roots of polynomials of degree d (ascending coefficients), NaN for complex; (..., d).

    Eigenvalues of the batched companion matrices (LAPACK balances them, so roots spread over
    twenty decades come out). A leading coefficient below 1e-30 of the largest is replaced by
    1e-30: the root it adds lies beyond any load cap in t (at most ~1e24, from the input limits).
    """
    d = c.shape[-1] - 1
    scale = np.abs(c).max(axis=-1, keepdims=True)
    c = c / np.where(scale > 0, scale, 1.0)
    lead = c[..., d]
    lead = np.where(np.abs(lead) < 1e-30, np.copysign(1e-30, lead), lead)
    comp = np.zeros(c.shape[:-1] + (d, d))
    comp[..., 1:, :-1] = np.eye(d - 1)
    comp[..., :, -1] = -c[..., :d] / lead[..., None]
    z = np.linalg.eigvals(comp)
    real = np.abs(z.imag) <= 1e-7 * (1.0 + np.abs(z.real))
    return np.where(real, z.real, np.nan)


def _quartic_roots(c: np.ndarray) -> np.ndarray:
    """Roots of quartics (ascending coefficients) by Ferrari's method, vectorised; (..., 4).

    Complex roots whose imaginary part is small (|Im| <= 1e-4 (1 + |Re|)) are returned as real:
    a spurious candidate only adds an interval to test, a missed one could hide a slip window.
    Quartics with widely spread roots, whose leading coefficient is small (< 1e-2 of the
    largest) or whose constant one is (< 1e-8: roots 1e4 times smaller than others), go to
    the companion solver: there Ferrari loses the small roots.
    """
    scale = np.abs(c).max(axis=-1, keepdims=True)
    c = c / np.where(scale > 0, scale, 1.0)
    degenerate = (np.abs(c[..., 4]) < 1e-2) | (np.abs(c[..., 0]) < 1e-8)   # widely spread roots
    with np.errstate(all="ignore"):
        c = c.astype(complex)
        a, b, cc, d = (c[..., k] / c[..., 4] for k in (3, 2, 1, 0))
        p = b - 3 * a**2 / 8
        q = cc - a * b / 2 + a**3 / 8
        r = d - a * cc / 4 + a**2 * b / 16 - 3 * a**4 / 256
        # resolvent cubic m^3 + p m^2 + (p^2/4 - r) m - q^2/8 = 0: take its largest root
        A, B, C = p, p**2 / 4 - r, -(q**2) / 8
        P, Q = B - A**2 / 3, 2 * A**3 / 27 - A * B / 3 + C
        root = np.sqrt(Q**2 / 4 + P**3 / 27)
        u3 = np.where(np.abs(-Q / 2 + root) >= np.abs(-Q / 2 - root), -Q / 2 + root, -Q / 2 - root)
        u = u3 ** (1 / 3)
        omega = np.exp(2j * np.pi / 3 * np.arange(3))
        uk = u[..., None] * omega
        m = np.where(np.abs(uk) > 0, uk - P[..., None] / (3 * uk), 0) - A[..., None] / 3
        m = np.take_along_axis(m, np.argmax(np.abs(m), axis=-1)[..., None], -1)[..., 0]
        s = np.sqrt(2 * m)
        t1 = np.sqrt(-2 * p - 2 * m - 2 * q / s)
        t2 = np.sqrt(-2 * p - 2 * m + 2 * q / s)
        y = np.stack([(s + t1) / 2, (s - t1) / 2, (-s + t2) / 2, (-s - t2) / 2], axis=-1)
        # q = 0 and m = 0: a biquadratic, y^2 = (-p +- sqrt(p^2 - 4 r)) / 2
        y2 = (-p[..., None] + np.array([1, -1]) * np.sqrt(p**2 - 4 * r)[..., None]) / 2
        bi = np.concatenate([np.sqrt(y2), -np.sqrt(y2)], axis=-1)
        y = np.where((np.abs(s) < 1e-12)[..., None], bi, y)
        z = y - a[..., None] / 4
    real = np.isfinite(z) & (np.abs(z.imag) <= 1e-4 * (1.0 + np.abs(z.real)))
    out = np.where(real, z.real, np.nan)
    if degenerate.any():
        out[degenerate] = _roots(c[degenerate].real)
    return out


def _polish(c: np.ndarray, roots: np.ndarray, value=None, steps: int = 3) -> np.ndarray:
    """Newton steps on the roots of c; ``value(t)`` evaluates the polynomial more accurately
    than its expanded coefficients do (from the low-degree pieces it is built of)."""
    return _newton(c, roots, value, steps)[0]


def _newton(c: np.ndarray, roots: np.ndarray, value=None, steps: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_polish`, and the Newton step that would come next (how far from converged)."""
    d = _pder(c)
    for k in range(steps + 1):
        f = _pval(c[..., None, :], roots) if value is None else value(roots)
        df = _pval(d[..., None, :], roots)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(df != 0, f / df, 0.0)
        if k == steps:
            return roots, step
        roots = np.where(np.abs(step) < 0.1 * (1 + np.abs(roots)), roots - step, roots)
    raise AssertionError  # pragma: no cover


def _sign_change(value, roots: np.ndarray) -> np.ndarray:
    """Each root moved to the nearest sign change of ``value`` (the polynomial evaluated from
    its pieces) within 1e-2 of it, bisected to the last bit; kept where there is none.

    The rim's octic can lose most digits in expanded form (a nearly axial pull): its
    eigenvalues and their Newton steps then miss the crossing by up to ~1e-4, while the
    pieces still give its sign (docs/model.md §4).
    """
    ok = np.isfinite(roots) & (roots > 0)
    r = np.where(ok, roots, 1.0)
    f0 = np.sign(value(r))
    todo = ok & (f0 != 0)
    a, b = r.copy(), r.copy()                           # the bracket, once found
    inner, step = np.zeros_like(r), 1e-13               # |relative offset| already searched
    while todo.any() and step <= 1e-2:
        for side in (-1.0, 1.0):
            x = r * (1 + side * step)
            hit = todo & (np.sign(value(x)) != f0)
            y = r * (1 + side * inner)
            a, b = np.where(hit, np.minimum(x, y), a), np.where(hit, np.maximum(x, y), b)
            todo &= ~hit
        inner, step = np.full_like(r, step), 2 * step
    found = ok & (a < b)
    fa = np.sign(value(a))
    for _ in range(60):
        m = 0.5 * (a + b)
        same = np.sign(value(m)) == fa
        a, b = np.where(found & same, m, a), np.where(found & ~same, m, b)
    return np.where(found, a, roots)


#: A polished root whose next Newton step exceeds this fraction of it has not converged.
CONVERGED = 1e-9


class Polynomials:
    """The margin polynomials of many joints, in the scaled load t = F / f_L (module docstring);
    ``scale`` is f_s, ``load`` f_L (N) and ``cap`` the load cap in t, per joint."""

    def __init__(self, w: JointWrench, robot: "Robot | JointContact", load_cap: float):
        ro = np.asarray(robot.contact_radius)
        self.scale = w.scale(ro)
        lever = np.maximum(np.linalg.norm(w.F1, axis=-1), np.linalg.norm(w.M1, axis=-1) / ro)
        self.load = self.scale / lever                 #: N per unit of t
        self.cap = load_cap * lever                    #: the load cap, load_cap * f_s, in t
        f, g, ro = self.scale[..., None], 1.0 / lever[..., None], ro[..., None]
        F0, F1, M0, M1 = w.F0 / f, w.F1 * g, w.M0 / (f * ro), w.M1 * g / ro
        quad = lambda a, b: np.stack([dot(a[0], b[0]), dot(a[0], b[1]) + dot(a[1], b[0]),  # noqa: E731
                                      dot(a[1], b[1])], axis=-1)
        self.FF = quad((F0, F1), (F0, F1))
        self.MM = quad((M0, M1), (M0, M1))
        self.FM = quad((F0, F1), (M0, M1))
        mu, mum = np.asarray(robot.friction)[..., None], np.asarray(robot.torsion_friction)[..., None] / ro
        self.mu = mu
        self.force = self._force(self.FF, self.MM, self.FM, _pmul)
        self.kappa = kappa = mum - 1.0 / mum
        self.torsion_pos = self.FF - self.MM + kappa * self.FM      # where FM >= 0
        self.torsion_neg = self.FF - self.MM - kappa * self.FM      # where FM < 0
        self.F0F1, self.F1F1 = dot(F0, F1), dot(F1, F1)
        e = w.axis
        self.Fe = np.stack([dot(F0, e), dot(F1, e)], axis=-1)
        self.Me = np.stack([dot(M0, e), dot(M1, e)], axis=-1)
        self.X = np.stack([dot(np.cross(M0, F0), e),
                           dot(np.cross(M0, F1) + np.cross(M1, F0), e),
                           dot(np.cross(M1, F1), e)], axis=-1)
        self.near_rim = mu**2 * self.FF - (1 + mu**2) * _pmul(self.Fe, self.Fe)

    def _force(self, FF, MM, FM, mul):
        mu = self.mu
        return mu**2 * mul(FF, FF) - (1 + mu**2) * mul(MM, FF) + (1 + mu**2) ** 2 * mul(FM, FM)

    def _rim(self, FF, MM, FM, Fe, Me, X, mul):
        S = mul(Fe, Fe) + mul(Me, Me)
        B = mul(X, X) + mul(mul(Fe, Fe), MM - FF) - 2 * mul(mul(Fe, FM), Me)
        return mul(mul(FM, FM), mul(S, S)) + mul(mul(MM - FF, S), B) - mul(B, B)

    def take(self, where: np.ndarray) -> "Polynomials":
        """The joints selected by the boolean mask ``where`` (flattened)."""
        out = object.__new__(Polynomials)
        for k, v in vars(self).items():
            out.__dict__[k] = v[where] if isinstance(v, np.ndarray) else v
        return out

    def rim(self, t: np.ndarray | None = None) -> np.ndarray:
        """The degree-8 polynomial R whose real roots include every rim crossing: its
        coefficients, or (``t`` given, (..., k)) its values computed from the pieces."""
        pieces = [getattr(self, k) for k in ("FF", "MM", "FM", "Fe", "Me", "X")]
        if t is None:
            return self._rim(*pieces, _pmul)
        return self._rim(*(_pval(c[..., None, :], t) for c in pieces), np.multiply)

    def force_value(self, t: np.ndarray) -> np.ndarray:
        """P_f at t (..., k), from the quadratics."""
        FF, MM, FM = (_pval(a[..., None, :], t) for a in (self.FF, self.MM, self.FM))
        return self._force(FF, MM, FM, np.multiply)

    def holds(self, t: np.ndarray) -> np.ndarray:
        """Whether each joint holds at scaled loads t (..., k): the polynomial form of
        :meth:`SlipMargins.holds` (force, torsion, and n . e > 0 through the sign of
        h = -v Fe - F_N X - FM Me = F_N (n . e) |den|)."""
        FF, MM, FM, Fe, Me, X = (_pval(getattr(self, k)[..., None, :], t)
                                 for k in ("FF", "MM", "FM", "Fe", "Me", "X"))
        v = np.clip(normal_force_squared(FF, MM, FM, 1.0)[0], 0, FF)         # r_o = 1 here
        force = self._force(FF, MM, FM, np.multiply) >= 0
        torsion = FF - MM + self.kappa * np.abs(FM) >= 0
        lift = -v * Fe - np.sqrt(v) * X - FM * Me > 0
        return force & torsion & lift & (v > 0)

    def may_reach_rim(self, t: np.ndarray) -> np.ndarray:
        """Whether mu^2 FF - (1 + mu^2) Fe^2 >= 0 somewhere on [0, t] (a quadratic's maximum)."""
        c0, c1, c2 = (self.near_rim[..., k] for k in range(3))
        t = np.where(np.isfinite(t), t, 0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            vertex = np.where(c2 < 0, np.clip(-c1 / (2 * c2), 0.0, t), 0.0)
        return np.maximum.reduce([_pval(self.near_rim, x) for x in (np.zeros_like(t), t, vertex)]) >= 0

    def candidates(self) -> np.ndarray:
        """Sorted candidate loads t in (0, cap] (all but the rim's), padded with cap; (..., 12)."""
        cap = self.cap[..., None]
        with np.errstate(divide="ignore", invalid="ignore"):
            smallest_force = -self.F0F1 / self.F1F1
        parts = [self.force_roots(),
                 _quadratic_roots(self.torsion_pos), _quadratic_roots(self.torsion_neg),
                 _quadratic_roots(self.FM), smallest_force[..., None],
                 cap]
        c = np.concatenate(parts, axis=-1)
        c = np.where((c > 0) & (c <= cap), c, cap)
        return np.sort(c, axis=-1)


    def force_roots(self) -> np.ndarray:
        """The real roots of P_f in t, polished; (..., 4), NaN for complex.

        Ferrari's method runs in t / lever = F / f_s, where for usual joints the leading
        coefficient dominates (few degenerate quartics); every root is polished in t by
        Newton steps on the directly evaluated P_f. Where a root has not converged after three
        steps (a next step beyond :data:`CONVERGED` of it), the joint's roots are the companion
        matrix's eigenvalues in t instead, polished.
        """
        lever = (self.scale / self.load)[..., None]
        roots, step = _newton(self.force, lever * _quartic_roots(self.force * lever ** np.arange(5)),
                              self.force_value)
        slow = (np.abs(step) > CONVERGED * np.abs(roots)).any(axis=-1)         # NaN: no root
        if slow.any():
            sub = self.take(slow)
            roots[slow] = _polish(sub.force, _roots(sub.force), sub.force_value)
        return roots


def _first_failure(poly: Polynomials, cand: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The first failing interval [lo, hi] between sorted candidates (scaled loads).

    The joint holds up to ``lo`` and fails inside (lo, hi); both are inf where it never fails.
    """
    lo = np.concatenate([np.zeros(cand.shape[:-1] + (1,)), cand[..., :-1]], axis=-1)
    ok = poly.holds(0.5 * (lo + cand)) | (lo >= cand)                     # empty intervals hold
    first = np.argmin(ok, axis=-1)[..., None]
    never = ok.all(axis=-1)
    return (np.where(never, np.inf, np.take_along_axis(lo, first, -1)[..., 0]),
            np.where(never, np.inf, np.take_along_axis(cand, first, -1)[..., 0]))


def first_slip(w: JointWrench, robot: Robot, options: Options = Options()
               ) -> tuple[np.ndarray, np.ndarray]:
    """Payload (N) of every joint in ``w`` (arrays (..., 3)) and whether it holds unloaded.

    Unbounded joints (no slip up to ``options.load_cap * f_s``) get inf. ``robot`` is a
    :class:`Robot` or the per-joint :class:`JointContact` of a batch of robots. The compiled
    kernel does the joints it can (:mod:`.kernel`), this module's numpy code the others. A joint
    the payload does not reach (:meth:`JointWrench.unreached`, docs/model.md §3.1) holds every
    load (inf) or slips unloaded (0).
    """
    contact = JointContact.of(robot, w.F0.shape[:-1])
    w = w.referenced(contact.contact_radius)
    if not kernel.available() or np.iscomplexobj(w.F0):
        return numpy_first_slip(w, contact, options)
    payload, flags = kernel.joints(w, contact, options.load_cap)
    ok0 = (flags & kernel.FLAG_HOLDS) != 0
    hard = (flags & kernel.FLAG_NUMPY) != 0
    if hard.any():
        payload[hard], ok0[hard] = numpy_first_slip(w[hard], contact[hard], options)
    return payload, ok0


def numpy_first_slip(w: JointWrench, robot: "Robot | JointContact", options: Options = Options()
                     ) -> tuple[np.ndarray, np.ndarray]:
    """:func:`first_slip` in numpy alone: the statement of record, and the kernel's fallback."""
    robot = JointContact.of(robot, w.F0.shape[:-1])
    unreached = w.unreached()
    if unreached.any():                                      # beyond the payload's link (§3.1)
        w = w.referenced(robot.contact_radius)
        ok0 = holds(w, robot, np.zeros(unreached.shape))
        payload = np.where(ok0, np.inf, 0.0)
        if (~unreached).any():
            payload[~unreached] = numpy_first_slip(w[~unreached], robot[~unreached], options)[0]
        return payload, ok0
    poly = Polynomials(w, robot, options.load_cap)
    t, hi = _first_failure(poly, poly.candidates())
    near = poly.may_reach_rim(np.minimum(hi, poly.cap))
    if near.any():                                           # add the rim crossings there
        sub = poly.take(near)
        R = sub.rim()
        roots = _sign_change(sub.rim, _polish(R, _roots(R), sub.rim))
        cap = sub.cap[..., None]
        cand = np.sort(np.concatenate([sub.candidates(), np.where((roots > 0) & (roots <= cap), roots, cap)],
                                      -1), -1)
        t[near] = _first_failure(sub, cand)[0]
    # a narrow first failing interval means clustered candidates (a near-double root, whose
    # eigenvalues or Ferrari roots are good to ~sqrt(eps) only): bisect it on the exact test
    with np.errstate(invalid="ignore"):                      # inf - inf where never failing
        narrow = np.isfinite(t) & (hi - t <= 1e-6 * np.maximum(t, 1e-3))
    if narrow.any():
        sub, a, b = w[narrow], t[narrow], 0.5 * (t[narrow] + hi[narrow])
        f = poly.load[narrow]
        for _ in range(60):
            c = 0.5 * (a + b)
            good = holds(sub, robot[narrow], c * f)
            a, b = np.where(good, c, a), np.where(good, b, c)
        t[narrow] = a
    ok0 = holds(w, robot, np.zeros(poly.scale.shape))
    with np.errstate(invalid="ignore"):
        return np.where(ok0, t * poly.load, 0.0), ok0


def resolve_worst(w: JointWrench, robot: "Robot | RobotBatch | JointContact",
                  options: Options = Options()) -> JointWrench:
    """``w`` with the ``worst`` state's segment tensions found (docs/model.md §8.5): at every
    joint, the tensions of its box [pulled, released] with the smallest closed-form payload that
    :func:`~harp_nlp.model.tendons.search_box_minimum` finds. Every other wrench is returned as
    it is. The wrench scale's floor (:attr:`JointWrench.reference`) is the pulled wrench's,
    for every candidate.
    """
    t = w.tendons
    if t is None or t.resolved:
        return w
    contact = JointContact.of(robot, w.F0.shape[:-1])
    w = w.referenced(contact.contact_radius)
    shape = w.F0.shape[:-1]
    flat = w._map(lambda a, core: a.reshape((-1,) + a.shape[a.ndim - core:]))
    cf = JointContact(*(np.reshape(getattr(contact, k), -1) for k in ("friction", "contact_radius", "ring_radius")))
    ft = flat.tendons

    def payload(T: np.ndarray, rows: Any) -> np.ndarray:      # T (m', c, K) -> (m', c), joints rows
        m, c = T.shape[:2]
        F0 = ft.rest_force[rows, None] + (T[..., None] * ft.unit_force[rows, None]).sum(axis=-2)
        M0 = ft.rest_moment[rows, None] + (T[..., None] * ft.unit_moment[rows, None]).sum(axis=-2)
        wide = lambda a: np.broadcast_to(a[rows, None], (m, c) + a.shape[1:])   # noqa: E731
        wc = JointWrench(F0, wide(flat.F1), M0, wide(flat.M1), wide(flat.frame), reference=wide(flat.reference))
        cc = JointContact(*(wide(getattr(cf, k)) for k in ("friction", "contact_radius", "ring_radius")))
        return first_slip(wc, cc, options)[0]

    T, _ = search_box_minimum(payload, ft.tensions, ft.upper)
    out = flat.with_segment_tensions(T)
    return out._map(lambda a, core: a.reshape(shape + a.shape[a.ndim - core:]))


@dataclass(frozen=True, eq=False)
class JointContact:
    """The contact parameters mu_f, r_o, r_c of every joint (arrays of the joints' shape): what
    the closed form reads of a :class:`Robot`, per joint so that a batch of robots and the
    subsets of joints it selects index alike."""

    friction: np.ndarray
    contact_radius: np.ndarray
    ring_radius: np.ndarray

    @classmethod
    def of(cls, robot: "Robot | RobotBatch | JointContact", shape: tuple[int, ...]) -> "JointContact":
        """Per-joint parameters of joints of ``shape`` (a batch's values run over its leading axes)."""
        if isinstance(robot, JointContact):
            return robot

        def per(a: Any) -> np.ndarray:             # a: a number, or values over the leading axes
            a = np.asarray(a, dtype=float)
            return np.broadcast_to(a.reshape(a.shape + (1,) * (len(shape) - a.ndim)), shape)

        return cls(per(robot.friction), per(robot.contact_radius), per(robot.ring_radius))

    @property
    def torsion_friction(self) -> np.ndarray:
        return self.friction * self.ring_radius

    def __getitem__(self, index: Any) -> "JointContact":
        return JointContact(self.friction[index], self.contact_radius[index], self.ring_radius[index])


class ClosedForm:
    """The closed-form solver (``method="closed-form"``)."""

    method = "closed-form"

    def __init__(self, options: Options = Options()):
        self.options = options

    def solve(self, wrench: JointWrench, robot: Robot) -> list[LinkResult]:
        wrench = resolve_worst(wrench, robot, self.options)
        payload, ok0 = first_slip(wrench, robot, self.options)
        out = {i + 1: LinkResult(link=i + 1, status=UNBOUNDED, solver_status="closed form")
               for i in np.flatnonzero(np.isinf(payload))}
        found = np.flatnonzero(np.isfinite(payload))
        if found.size:
            w = wrench.take(found)
            F, M = w.at(payload[found])
            state = contact_state(F, M, robot.contact_radius, w.axis)
            statuses = [SOLVED if ok0[i] else SLIPS_UNLOADED for i in found]
            for r in link_results(found + 1, payload[found], state, robot, w, statuses,
                                  solver_status=["closed form"] * found.size):
                out[r.link] = r
        return [out[i + 1] for i in range(wrench.joints)]


def payload_batch(robot: Robot, phi: np.ndarray, theta: np.ndarray, tensions: np.ndarray,
                  directions: np.ndarray, gravity: np.ndarray = (0.0, 0.0, -9.81),
                  load_point: np.ndarray = (0.0, 0.0, 0.0), options: Options = Options(),
                  chunk: int = 256, params: dict[str, Any] | None = None,
                  tendon_state: str = PULLED, load_link: int | None = None,
                  loads: Any = None) -> dict[str, np.ndarray]:
    """Closed-form payloads of B problems at once, with no loop over problems or joints (only over
    chunks of ``chunk`` problems, which bound the memory). The compiled kernel runs it where it
    is built (``harp_nlp.solvers.kernel.PATH``), the numpy code otherwise, with the same answers.

    Parameters
    ----------
    robot : Robot
        The robot; its links and tendon count are every problem's. A whole HARP (``robot.inner``)
        is solved in the ``outer`` state (:func:`~harp_nlp.model.states.state_robot`; pass
        ``state_robot(robot, "inner")`` and the central cable's tension for the ``inner`` state).
    phi, theta : numpy.ndarray
        Joint angles, (B, n), rad, n = robot.links.
    tensions : numpy.ndarray
        (B, K) or (K,), N.
    directions : numpy.ndarray
        Load directions, (B, 3) or (3,) (normalised here).
    gravity, load_point : numpy.ndarray, optional
        (3,) or (B, 3); m/s^2 and m (in link ``load_link``'s frame).
    options : Options
        Solver options (the load cap).
    chunk : int
        Problems per vectorised chunk of the numpy code (the compiled kernel, which needs no
        memory per problem, takes at least ``COMPILED_CHUNK_JOINTS`` joints per call).
    params : dict, optional
        Robot fields per problem: ``friction``, ``contact_radius``, ``ring_radius``,
        ``tendon_radius``, ``channel_length``, ``link_length``, ``link_mass`` (arrays (B,)),
        ``tendon_angles_deg`` ((B, K)) and ``com`` ((B, 3)).
        ``tendon_friction`` ((B,), mu_t) too.
    tendon_state : {"pulled", "released", "worst"}
        The tendons' friction state (docs/model.md §8); where every mu_t is 0 it changes nothing
        (the frictionless path, the compiled kernel's).
    load_link : int, optional
        The link the payload acts on, 1..n (docs/model.md §3.1); default n, the distal link.
    loads : sequence of PointLoad, or BodyLoads, optional
        Known point loads (§3.1): shared by every problem (a sequence of
        :class:`~harp_nlp.model.loads.PointLoad` or of mappings as in a file), or a
        :class:`~harp_nlp.model.loads.BodyLoads` whose point, force, moment are (B, L, 3), one row
        per problem (a study's load axis, an uncertain force's samples).

    Returns
    -------
    dict of numpy.ndarray
        ``payload`` (B,) N, ``weakest_link`` (B,) 1-based, ``per_link`` (B, n) N and ``binding``
        (B,) names. Unbounded payloads are ``inf`` (weakest link 0, binding ``""``); a joint that
        slips unloaded has payload 0.

    Raises
    ------
    ProblemError
        If an input is malformed, checked as a problem file is (naming the key, e.g.
        ``params.friction[3]``), or the batch is beyond ``MAX_BATCH_JOINTS``.

    Examples
    --------
    >>> import numpy as np
    >>> import harp_nlp
    >>> robot = harp_nlp.Robot()
    >>> zero = np.zeros((2, robot.links))
    >>> out = harp_nlp.solve_batch(robot, zero, zero, [35.0, 35.0, 35.0], [0, 0, -1.0],
    ...                              params={"friction": [0.58, 0.7]})
    >>> out["payload"].round(4).tolist(), out["weakest_link"].tolist()
    ([1.87, 2.1516], [1, 1])
    """
    if getattr(robot, "inner", None) is not None:  # a whole HARP: the outer state as one snake (§9.2)
        if params:
            outer_only(robot, "solve_batch with params")
        robot = state_robot(robot, OUTER)
    if (params is None and chunk == 256 and robot.__class__ is Robot and kernel.available()
            and tendon_state in kernel.STATE_CODES and loads is None and load_link is None):
        one = _one_snake(robot, phi, theta, tensions, directions, gravity, load_point, options, tendon_state)
        if one is not None:                          # one snake, checked in C: no overhead
            return one
    arrays = batch_inputs(robot, phi, theta, tensions, directions, gravity, load_point)
    B, n = arrays[0].shape
    if load_link is not None:
        load_link = check.integer(load_link, "load_link", minimum=1, maximum=n)
    body = BodyLoads.batch(loads, n, B)
    if body is not None and body.force.ndim == 2:    # shared: one row for every problem
        body = BodyLoads(body.link, *(np.broadcast_to(a, (B,) + a.shape) for a in (body.point, body.force, body.moment)))
    along = {"load_link": load_link, "loads": body}
    robots = robot_batch(robot, params, B) if params else None
    tendon_state = check_state(tendon_state, "tendon_state")
    # the C library does the segment tensions and the worst state's box search itself
    run = functools.partial(_batch_compiled if kernel.available() else _batch_numpy, tendon_state=tendon_state,
                            **along)
    chunk = check.integer(chunk, "chunk", minimum=1)
    per_link, binding = run(robot if robots is None else robots, arrays, options, chunk)
    weakest = np.argmin(per_link, axis=1)           # the first smallest; NaN where one is, as min
    payload = per_link[np.arange(B), weakest]
    weakest_link = np.where(np.isfinite(payload), weakest + 1, 0)
    return {"payload": payload, "weakest_link": weakest_link, "per_link": per_link, "binding": binding}


_DEFAULT = {(0.0, 0.0, -9.81): np.array([0.0, 0.0, -9.81]), (0.0, 0.0, 0.0): np.zeros(3)}


def _one_snake(robot: Robot, phi: Any, theta: Any, tensions: Any, directions: Any, gravity: Any,
               load_point: Any, options: Options, tendon_state: str = PULLED) -> dict[str, np.ndarray] | None:
    """:func:`payload_batch` of one snake through the C library, which checks every array
    (None where the inputs are not one snake's, or fail a check: the general path says why)."""
    f = lambda a: a if a.__class__ is np.ndarray and a.dtype == float else (  # noqa: E731
        _DEFAULT[a] if a.__class__ is tuple and a in _DEFAULT else np.asarray(a, dtype=float))
    try:
        out = kernel.one_snake(robot, f(phi), f(theta), f(tensions), f(directions), f(gravity), f(load_point),
                               options.load_cap, tendon_state, max_bend=np.inf if robot.max_bend_deg is None
                               else np.deg2rad(robot.max_bend_deg))
    except (TypeError, ValueError):
        return None
    if out is None:
        return None
    payload, weakest, binding, per = out
    return {"payload": np.array([payload]), "weakest_link": np.array([weakest]), "per_link": per[None],
            "binding": np.array([binding])}


def _batch_numpy(robot: "Robot | RobotBatch", arrays: tuple[np.ndarray, ...], options: Options,
                 chunk: int, tendon_state: str | None = None, load_link: int | None = None,
                 loads: BodyLoads | None = None) -> tuple[np.ndarray, np.ndarray]:
    """:func:`payload_batch` in numpy, ``chunk`` problems at a time: per-link payloads, bindings.
    With a ``tendon_state`` (tendon friction), the wrenches are numpy's, with the segment
    tensions of docs/model.md §8, and their first slips the compiled kernel's where it is built."""
    B, n = arrays[0].shape
    per_link, binding = np.empty((B, n)), np.full(B, "", dtype=object)
    for s in range(0, B, chunk):
        sl = slice(s, s + chunk)
        r = robot if isinstance(robot, Robot) else robot[sl]
        on = {"load_link": load_link, "loads": None if loads is None else loads.rows(sl)}
        if tendon_state is None:
            w = joint_wrenches(r, *(a[sl] for a in arrays), **on)
            contact = JointContact.of(r, w.F0.shape[:-1])
            per_link[sl], _ = numpy_first_slip(w, contact, options)
        else:
            w = joint_wrenches(r, *(a[sl] for a in arrays), tendon_state=tendon_state, **on)
            contact = JointContact.of(r, w.F0.shape[:-1])
            w = resolve_worst(w.referenced(contact.contact_radius), contact, options)
            per_link[sl], _ = first_slip(w, contact, options)
        binding[sl] = _weakest_binding(w, contact, per_link[sl])
    return per_link, binding.astype(str)


#: joints per call of the compiled kernel at least (about 40 ms of work: Ctrl-C is seen between
#: calls); in the worst tendon state divided by its search's closed forms per joint (32 for K = 3)
COMPILED_CHUNK_JOINTS = 2 ** 17


def _batch_compiled(robot: "Robot | RobotBatch", arrays: tuple[np.ndarray, ...], options: Options,
                    chunk: int, tendon_state: str = PULLED, load_link: int | None = None,
                    loads: BodyLoads | None = None) -> tuple[np.ndarray, np.ndarray]:
    """:func:`payload_batch` through the compiled kernel (the C library), ``chunk`` problems or
    ``COMPILED_CHUNK_JOINTS`` joints per call, whichever is more, segment tensions and the worst
    state's box search included. A joint the library does not finish (an intermediate not
    finite: checked input does not get there) is flagged; those snakes are done again by the
    numpy code at the end (payloads and bindings)."""
    B, n = arrays[0].shape
    per_link, code = np.empty((B, n)), np.empty(B, dtype=np.int8)
    flags = np.empty((B, n), dtype=np.uint8)
    shared = _shared_rows(robot) if isinstance(robot, Robot) else None
    K = arrays[2].shape[1]
    budget = COMPILED_CHUNK_JOINTS // (search_evaluations(K) if tendon_state == WORST else 1)
    step = max(chunk, budget // n)                    # the kernel needs no memory per snake
    packed = None if loads is None else kernel.packed_loads(loads)
    on = lambda rows: {"load_link": load_link, "loads": None if packed is None else packed[rows]}  # noqa: E731
    for s in range(0, B, step):
        sl = slice(s, s + step)
        rows = shared if shared is not None else kernel.robot_rows(robot[sl])
        per_link[sl], flags[sl], code[sl], _ = kernel.snakes(rows, *(a[sl] for a in arrays), options.load_cap,
                                                             state=tendon_state, **on(sl))
    binding = np.asarray(("",) + BINDINGS)[code.astype(np.intp) + 1]
    hard = (flags & kernel.FLAG_NUMPY) != 0
    rows = np.unique(np.flatnonzero(hard) // n)
    mu = np.asarray(getattr(robot, "tendon_friction", 0.0))
    if rows.size and (mu != 0).any():              # the numpy code, with its segment tensions
        sub = robot if isinstance(robot, Robot) else robot[rows]
        per_link[rows], binding[rows] = _batch_numpy(sub, tuple(a[rows] for a in arrays), options, chunk,
                                                     tendon_state, load_link,
                                                     None if loads is None else loads.rows(rows))
    elif rows.size:                                # their wrenches, from the kernel again
        robot_rows = shared if shared is not None else kernel.robot_rows(robot[rows])
        W = kernel.snakes(robot_rows, *(a[rows] for a in arrays), options.load_cap, wrenches=True, **on(rows))[3]
        hard = hard[rows]
        w = JointWrench(W[..., 0:3], W[..., 3:6], W[..., 6:9], W[..., 9:12],
                        W[..., 12:21].reshape(W.shape[:-1] + (3, 3)), reference=W[..., 21])
        contact = JointContact.of(robot if isinstance(robot, Robot) else robot[rows], hard.shape)
        sub = per_link[rows]
        sub[hard] = numpy_first_slip(w[hard], contact[hard], options)[0]
        per_link[rows] = sub
        binding[rows] = _weakest_binding(w, contact, sub)
    return per_link, binding


def _weakest_binding(w: JointWrench, contact: JointContact, per_link: np.ndarray) -> np.ndarray:
    """The binding constraint at the weakest joint of each snake (rows of ``per_link``), ""
    where the snake is unbounded."""
    from ..model.contact import binding_constraint

    out = np.full(per_link.shape[0], "", dtype=object)
    weakest = np.argmin(per_link, axis=1)
    load = per_link[np.arange(weakest.size), weakest]
    rows = np.flatnonzero(np.isfinite(load))
    if rows.size:
        wj, cj = w[rows, weakest[rows]], contact[rows, weakest[rows]]
        F, M = wj.at(load[rows])
        state = contact_state(F, M, cj.contact_radius, wj.axis)
        out[rows] = binding_constraint(state, cj, wj.axis, wj.scale(cj.contact_radius))
    return out


@lru_cache(maxsize=32)
def _shared_rows(robot: Robot) -> np.ndarray:
    """The kernel's robot row of one robot (cached: robots are frozen)."""
    return kernel.robot_rows(robot)


def batch_inputs(robot: Robot, phi: Any, theta: Any, tensions: Any, directions: Any,
                 gravity: Any, load_point: Any) -> tuple[np.ndarray, ...]:
    """The problem arrays of :func:`payload_batch`, checked as :class:`Problem` checks a
    problem's (ProblemError naming the argument and the first bad entry) and broadcast to B
    problems: phi, theta (B, n), tensions (B, K), unit directions, gravity, load_point (B, 3)."""
    if not isinstance(robot, Robot):
        raise ProblemError("expected a Robot", key="robot")
    n, K = robot.links, robot.tendons
    rows = np.shape(phi)[0] if np.ndim(phi) == 2 else 1
    if rows * n > MAX_BATCH_JOINTS:                  # before anything of that size is built
        raise ProblemError(f"{rows} problems x {n} links is more than {MAX_BATCH_JOINTS} joints, "
                           "the limit of one call: split the batch", key="phi")
    phi = array(phi, "phi", (None, n), hint=f" (robot.links = {n} joints)")
    B = phi.shape[0]
    theta = array(theta, "theta", (B, n), broadcast=True)
    for name, a in (("phi", phi), ("theta", theta)):             # as Shape checks them
        if not within(a, MAX_ANGLE):
            bad = ~(np.abs(a) <= MAX_ANGLE)
            b, j = np.unravel_index(int(np.argmax(bad)), bad.shape)
            raise ProblemError(f"joint {j + 1}: must be within {MAX_ANGLE:g} rad, got {a[b, j]}",
                               key=f"{name}[{b}]")
    if robot.max_bend_deg is not None:
        bend = np.degrees(np.abs(phi))
        worst = np.unravel_index(int(np.argmax(bend)), bend.shape)
        if bend[worst] > robot.max_bend_deg * (1 + 1e-12):
            raise ProblemError(f"joint {worst[1] + 1} bends {bend[worst]:.6g} deg, beyond "
                               f"robot.max_bend_deg = {robot.max_bend_deg:g}", key=f"phi[{worst[0]}]")
    tensions = array(tensions, "tensions", (B, K), broadcast=True)
    at_least(tensions, "tensions", 0.0, "must be >= 0, got {}")
    u = array(directions, "directions", (B, 3), broadcast=True)
    norm = np.sqrt((u * u).sum(axis=-1, keepdims=True))
    zero = ~(norm[:, 0] > 1e-12)
    if zero.any():
        raise ProblemError("must not be the zero vector", key=f"directions[{int(np.argmax(zero))}]")
    return (phi, theta, tensions, u / norm, array(gravity, "gravity", (B, 3), broadcast=True),
            array(load_point, "load_point", (B, 3), broadcast=True))
