"""Both snakes locked: two contacts per joint and the share of the load between them
(docs/model.md §9.2-9.3).

Joint i's outer contact carries the outer tendons' wrench W^o plus the share s_i of the rest
R_i(F) (both snakes' weights and the load), the inner contact the central cable's wrench W' plus
1 - s_i of it. The joint's payload is the largest F for which some s_i in [0, 1] lets both
contacts hold (the possible-equilibrium criterion; optimistic), and ``payload_single`` is the
larger of the s = 1 and s = 0 snake payloads (one snake carries everything; conservative).

The program per joint (:func:`both_program`) is the NLP of docs/model.md §6.1 with two contacts,
the share as a variable, and the one statement of the contact constraints
(:func:`~harp_nlp.model.constraints.contact_constraints`). :class:`BothNLP` builds it once per
joint count, mapped over the joints (one CasADi Function), and re-solves it through its parameters.
It is deterministic: three IPOPT calls, from s = 1, from s = 0 and from the best share of a coarse
closed-form scan (:data:`SCAN` shares). Every candidate (s, F) is certified by each contact's
closed-form holding test (:func:`holds_both`); the largest certified candidate is reported, and a
joint that holds unloaded but has no certified IPOPT answer is ``failed``, with no number.

``method="closed-form"`` is the cross-check: the closed-form first slip of both contacts on a
dense grid of shares (:data:`DENSE` shares), zoomed in about the best one (:func:`_refine`).
"""
from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ProblemError
from ..model.contact import binding_constraint, contact_state, holds, utilisation
from ..model.inner import BOTH
from ..model.problem import Problem
from ..model.robot import Robot
from ..model.states import SharedParts
from ..model.wrench import JointWrench
from ..options import Options
from .closed_form import first_slip
from .nlp import _KEPT
from .result import FAILED, SLIPS_UNLOADED, SOLVED, UNBOUNDED, LinkResult, Result, link_results
from .calls import SharedProgram, call

if TYPE_CHECKING:
    import casadi as ca

NX, NP = 10, 32                  #: variables and parameters per joint
SCAN = 21                        #: shares of the coarse scan that chooses the third start
DENSE = 201                      #: shares of the closed-form search (method="closed-form")
ZOOM, ZOOM_ROUNDS = 41, 9        #: the search's zoom about its best share: 41 shares, 9 grids, each 1/20 of the last
BACK_OFF = (0.0, 1e-12, 1e-10, 1e-9, 1e-8, 1e-7, 1e-6)   #: relative steps below an answer to certify
METHODS = ("nlp", "closed-form")


def both_program() -> tuple[Any, Any, Any, Any]:
    """The scaled per-joint program: (x, p, objective, g).

    x = [n^o (3), M_t^o, n^i (3), M_t^i, s, sigma], sigma = lambda F / (f_s + lambda F), each
    contact's M_t in its own units (r_o = 1); p = [W^o_F, W^o_M, W'_F, W'_M, G_F, G_M] / f_s
    (moments / (f_s r_o)), [F1, M1] / lambda (M1 / (lambda r_o)), rho = r_o'/r_o, mu_f, mu_m/r_o,
    mu_f', mu_m'/r_o', axis; g = each contact's kept rows of the contact constraints and F_N >= 0.
    """
    import casadi as ca

    x, p = ca.SX.sym("x", NX), ca.SX.sym("p", NP)
    s, sig = x[8], x[9]
    part = lambda k: p[3 * k:3 * k + 3]  # noqa: E731
    WoF, WoM, WiF, WiM, GF, GM, UF, UM = (part(k) for k in range(8))
    rho, axis = p[24], p[29:32]

    Fo = (1 - sig) * (WoF + s * GF) + sig * s * UF
    Mo = (1 - sig) * (WoM + s * GM) + sig * s * UM
    Fi = (1 - sig) * (WiF + (1 - s) * GF) + sig * (1 - s) * UF
    Mi = ((1 - sig) * (WiM + (1 - s) * GM) + sig * (1 - s) * UM) / rho
    return x, p, -sig, ca.vertcat(*both_rows(x[0:8], (Fo, Mo), (Fi, Mi), p[25:29], axis))


def both_rows(c: Any, outer: tuple, inner: tuple, mu: Any, axis: Any) -> list:
    """Both contacts of one joint as the rows IPOPT sees (docs/model.md §9.3), for the contact
    unknowns c = [n^o (3), M_t^o, n^i (3), M_t^i] balancing the outer wrench ``outer`` = (F, M)
    (units r_o = 1) and the inner ``inner`` (units r_o' = 1), with mu = [mu_f, mu_m / r_o,
    mu_f', mu_m' / r_o']: each contact's :func:`~harp_nlp.model.constraints.joint_rows`, the outer's
    first. Bounds: :data:`~harp_nlp.model.constraints.JOINT_LBG` and ``JOINT_UBG``, twice."""
    from ..model.constraints import joint_rows

    return (joint_rows(c[0:3], c[3], *outer, mu[0], mu[1], axis)
            + joint_rows(c[4:7], c[7], *inner, mu[2], mu[3], axis))


def contact_payload(w: JointWrench, robot: Robot, options: Options) -> np.ndarray:
    """The closed-form first slip (N) of one contact's affine wrench ``w`` (any leading axes):
    a contact whose wrench does not depend on the load (a share of 0) holds every load or none."""
    fixed = ~(w.F1 != 0).any(axis=-1) & ~(w.M1 != 0).any(axis=-1)
    out = np.empty(fixed.shape)
    if fixed.any():
        out[fixed] = np.where(holds(w[fixed], robot, np.zeros(int(fixed.sum()))), np.inf, 0.0)
    if (~fixed).any():
        out[~fixed] = first_slip(w[~fixed], robot, options)[0]
    return out


def share_payloads(parts: SharedParts, outer: Robot, inner: Robot, shares: np.ndarray,
                   options: Options = Options()) -> np.ndarray:
    """The closed-form payload (N) of every joint at each share: (len(shares), n), the smaller
    of the two contacts' first slips (a joint that slips unloaded at that share: 0)."""
    s = np.asarray(shares, dtype=float)[:, None]                   # (S, 1) against the joints
    return share_payloads_grid(parts, outer, inner, np.broadcast_to(s, (s.shape[0], parts.rest.joints)), options)


def share_payloads_grid(parts: SharedParts, outer: Robot, inner: Robot, shares: np.ndarray,
                        options: Options = Options()) -> np.ndarray:
    """:func:`share_payloads` with a share per row and joint, ``shares`` (S, n), or per joint (n,)."""
    wo, wi = parts.contacts(shares)
    return np.minimum(contact_payload(wo, outer, options), contact_payload(wi, inner, options))


def holds_both(parts: SharedParts, outer: Robot, inner: Robot, share: Any, load: Any) -> np.ndarray:
    """Whether both contacts of every joint hold at outer share ``share`` and load ``load`` (N),
    each by its closed-form test (docs/model.md §4.2-4.3); arrays broadcast against the joints."""
    wo, wi = parts.contacts(share)
    return holds(wo, outer, load) & holds(wi, inner, load)


def certify(parts: SharedParts, outer: Robot, inner: Robot, share: np.ndarray, load: np.ndarray
            ) -> np.ndarray:
    """The largest of ``load (1 - b)``, b in :data:`BACK_OFF`, at which both contacts hold with
    ``share`` (per joint), or NaN where none does (the answer is not certified)."""
    load = np.asarray(load, dtype=float)
    share = np.broadcast_to(np.asarray(share, dtype=float), load.shape)
    out = np.full(load.shape, np.nan)
    todo = np.arange(load.size)
    for b in BACK_OFF:                      # the smallest step first: most answers hold at once
        F = load[todo] * (1.0 - b)
        ok = holds_both(_subset(parts, todo), outer, inner, share[todo], F)
        out[todo[ok]] = F[ok]
        todo = todo[~ok]
        if not todo.size:
            break
    return out


def certify_share(parts: SharedParts, outer: Robot, inner: Robot, share: np.ndarray, load: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray]:
    """:func:`certify` at ``share``, and where that fails at the nearer end of [0, 1] if the share
    is within 1e-6 of it (IPOPT stops within its tolerance of a bound): (share, load or NaN)."""
    good = certify(parts, outer, inner, share, load)
    end = np.round(share)
    near = np.isnan(good) & (np.abs(share - end) <= 1e-6)
    if near.any():
        snapped = certify(parts, outer, inner, end, load)
        use = near & ~np.isnan(snapped)
        share, good = np.where(use, end, share), np.where(use, snapped, good)
    return share, good


class BothNLP(SharedProgram):
    """The both-locked program, built once per joint count and re-solved through its parameters."""

    def __init__(self, options: Options = Options()):
        self.options = options
        self._built: dict[int, Any] = {}
        self.iterations = 0                  #: IPOPT iterations of the last solve (all starts)


    def program(self, m: int):
        if m not in self._built:
            import casadi as ca

            from ..model.constraints import CONTACT_LBG, CONTACT_UBG

            x, p, f, g = both_program()
            joint = ca.Function("both_joint", [x, p], [f, g])
            X, P = ca.SX.sym("X", NX, m), ca.SX.sym("P", NP, m)
            F, G = joint.map(m)(X, P)
            self._built[m] = ca.nlpsol(f"harp_both_{m}", "ipopt",
                                       {"x": ca.vec(X), "p": ca.vec(P), "f": ca.sum2(F), "g": ca.vec(G)},
                                       self.options.ipopt())
            one = np.r_[CONTACT_LBG[_KEPT], 0.0], np.r_[CONTACT_UBG[_KEPT], np.inf]
            self._built[m] = (self._built[m], np.tile(np.r_[one[0], one[0]], m), np.tile(np.r_[one[1], one[1]], m))
        return self._built[m]

    def solve_rows(self, p: np.ndarray, x0: np.ndarray, s_lo: np.ndarray, s_hi: np.ndarray, cap: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray, list[str], np.ndarray]:
        """The rows in one IPOPT call, and each row alone if that call fails (so that a failure is
        reported where it is): x (m, NX), success, status and iterations per row."""
        m = p.shape[0]
        x, ok, status, it = self.run(p, x0, s_lo, s_hi, cap)
        if ok or m == 1:
            return x, np.full(m, ok), [status] * m, np.full(m, it)
        rows = [self.run(p[k:k + 1], x0[k:k + 1], s_lo[k:k + 1], s_hi[k:k + 1], cap[k:k + 1]) for k in range(m)]
        return (np.concatenate([r[0] for r in rows]), np.array([r[1] for r in rows]),
                [r[2] for r in rows], np.array([r[3] for r in rows]))

    def run(self, p: np.ndarray, x0: np.ndarray, s_lo: np.ndarray, s_hi: np.ndarray, cap: np.ndarray
            ) -> tuple[np.ndarray, bool, str, int]:
        """One IPOPT call on m joints: (x (m, NX), success, status, iterations)."""
        m = p.shape[0]
        solver, lbg, ubg = self.program(m)
        lbx = np.tile(np.r_[np.full(8, -np.inf), 0.0, 0.0], (m, 1))
        ubx = np.tile(np.r_[np.full(8, np.inf), 1.0, 1.0], (m, 1))
        lbx[:, 8], ubx[:, 8], ubx[:, 9] = s_lo, s_hi, cap
        sol, st = call(solver, x0=x0.ravel(), p=p.ravel(), lbx=lbx.ravel(), ubx=ubx.ravel(), lbg=lbg, ubg=ubg)
        return (np.asarray(sol["x"]).reshape(m, NX), bool(st["success"]), str(st["return_status"]),
                int(st["iter_count"]))


def _subset(parts: SharedParts, joints: np.ndarray) -> SharedParts:
    """The parts of the joints at 0-based indices ``joints``."""
    return SharedParts(parts.outer.take(joints), parts.inner.take(joints), parts.rest.take(joints))


def concat_parts(parts: list[SharedParts]) -> SharedParts:
    """Several problems' parts as one set of joints, one after the other (the joints decouple,
    docs/model.md §9.2: the gait's both-locked steps in one closed-form search)."""
    def join(ws: list[JointWrench]) -> JointWrench:
        cat = lambda name, axis: np.concatenate([getattr(w, name) for w in ws], axis=axis)  # noqa: E731
        return JointWrench(cat("F0", -2), cat("F1", -2), cat("M0", -2), cat("M1", -2), cat("frame", -3))

    return SharedParts(join([q.outer for q in parts]), join([q.inner for q in parts]),
                       join([q.rest for q in parts]))


def _scaled(parts: SharedParts, outer: Robot, inner: Robot) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per joint: the parameter rows (n, NP), f_s and lambda (N and 1)."""
    ro = outer.contact_radius
    o, i, r = parts.outer, parts.inner, parts.rest
    size = lambda F, M: np.maximum(np.linalg.norm(F, axis=-1), np.linalg.norm(M, axis=-1) / ro)  # noqa: E731
    f = np.maximum.reduce([size(o.F0, o.M0), size(i.F0, i.M0), size(r.F0, r.M0)])
    f = np.maximum(f, 1e-12 * f.max())
    f = np.where(f > 0, f, 1.0)
    lam = size(r.F1, r.M1)
    n = f.size
    fc, lc = f[:, None], np.where(lam > 0, lam, 1.0)[:, None]      # lam = 0: beyond the payload's link
    p = np.c_[o.F0 / fc, o.M0 / (fc * ro), i.F0 / fc, i.M0 / (fc * ro), r.F0 / fc, r.M0 / (fc * ro),
              r.F1 / lc, r.M1 / (lc * ro), np.full(n, inner.contact_radius / ro),
              np.full(n, outer.friction), np.full(n, outer.torsion_friction / ro),
              np.full(n, inner.friction), np.full(n, inner.torsion_friction / inner.contact_radius), r.axis]
    return p, f, lam


def _start(parts: SharedParts, outer: Robot, inner: Robot, share: np.ndarray, load: np.ndarray,
           f: np.ndarray, lam: np.ndarray, cap: np.ndarray) -> np.ndarray:
    """The start (n, NX) at ``share`` and ``load`` (N): each contact's closed-form state there."""
    with np.errstate(divide="ignore", invalid="ignore"):          # lam = 0: not sent to IPOPT
        load = np.where(np.isfinite(load), load, 0.5 * cap * f / lam)
        sig = np.minimum(lam * load / (f + lam * load), cap)
    wo, wi = parts.contacts(share)
    F, M = wo.at(load)
    so = contact_state(F, M, outer.contact_radius, wo.axis)
    F, M = wi.at(load)
    si = contact_state(F, M, inner.contact_radius, wi.axis)
    unscale = f + lam * load
    return np.c_[so.normal, so.torsion / (unscale * outer.contact_radius),
                 si.normal, si.torsion / (unscale * inner.contact_radius), share, sig]


def solve_both(problem: Problem, method: str = "nlp", options: Options = Options()) -> Result:
    """The payload of ``problem`` with both snakes locked (docs/model.md §9.2-9.3).

    Parameters
    ----------
    problem : Problem
        A problem with ``robot.inner`` (its ``locked`` is taken as ``both``).
    method : {"nlp", "closed-form"}
        The program with the share as a variable (default), or the closed-form search over the
        share (the cross-check).
    options : Options
        Solver options (``load_cap``, IPOPT's).

    Returns
    -------
    Result
        ``locked = "both"``, ``payload_single``, and per link ``outer_share``,
        ``outer_utilisation`` and ``inner_utilisation`` (in ``extra``).

    Raises
    ------
    ProblemError
        If the robot has no inner snake or ``method`` is not one of :data:`METHODS`.

    Examples
    --------
    >>> import dataclasses, harp_nlp
    >>> p = harp_nlp.load_problem("problems/harp_gait.yaml").with_locked("both")
    >>> r = harp_nlp.solve(p)
    >>> r.locked, r.payload_single <= r.payload
    ('both', True)
    """
    if problem.robot.inner is None:
        raise ProblemError("needs a robot.inner block (the inner snake)", key="locked")
    if method not in METHODS:
        raise ProblemError(f"with both snakes locked choose one of {', '.join(METHODS)}, not {method!r}",
                           key="method")
    start = time.perf_counter()
    outer, inner = problem.robot, problem.robot.inner.robot(problem.robot)
    links, ends = solve_parts(problem.shared_parts(), outer, inner, method, options, problem.robot.inner.load_share)
    single = single_payload(ends)
    return Result(links=links, method=method, time_s=time.perf_counter() - start, name=problem.name,
                  tendon_state=problem.tendon_state, tendon_friction=outer.tendon_friction,
                  locked=BOTH, payload_single=single)


def single_payload(ends: np.ndarray) -> float | None:
    """``payload_single`` (N) from the joints' s = 1 and s = 0 payloads ``ends`` (2, n): the larger
    of the two snake payloads (None where it is unbounded)."""
    single = max(float(ends[0].min()), float(ends[1].min())) if ends.shape[1] else np.inf
    return single if np.isfinite(single) else None


def solve_parts(parts: SharedParts, outer: Robot, inner: Robot, method: str = "nlp",
                options: Options = Options(), fixed: float | None = None
                ) -> tuple[list[LinkResult], np.ndarray]:
    """The both-locked joints of ``parts`` (docs/model.md §9.3): their link records, and their
    closed-form payloads at s = 1 and s = 0, (2, n) N. ``fixed``: the inner's fixed share."""
    n = parts.rest.joints
    ends = share_payloads(parts, outer, inner, np.array([1.0, 0.0]), options)     # s = 1, s = 0
    if fixed is not None:
        shares = np.array([1.0 - fixed])
    else:
        shares = np.linspace(1.0, 0.0, DENSE if method == "closed-form" else SCAN)
    P = share_payloads(parts, outer, inner, shares, options)             # (S, n)
    best = np.argmax(P, axis=0)
    s_best, F_best = shares[best], P[best, np.arange(n)]
    if method == "closed-form" and fixed is None:
        s_best, F_best = _refine(parts, outer, inner, shares, best, options)
    cand_s, cand_F = [s_best], [certify(parts, outer, inner, s_best, np.where(np.isfinite(F_best), F_best, 0.0))]
    cand_F[0] = np.where(np.isinf(F_best), np.inf, cand_F[0])
    statuses = np.full(n, "closed form", dtype=object)
    iterations = np.zeros(n, dtype=int)
    failed = np.zeros(n, dtype=bool)
    if method == "nlp":
        nlp = BothNLP.shared(options)
        p, f, lam = _scaled(parts, outer, inner)
        cap = lam * options.load_cap / (1.0 + lam * options.load_cap)
        lo = np.full(n, 0.0 if fixed is None else 1.0 - fixed)
        hi = np.full(n, 1.0 if fixed is None else 1.0 - fixed)
        starts = [s_best] if fixed is not None else [np.ones(n), np.zeros(n), s_best]
        loads = [F_best] if fixed is not None else [ends[0], ends[1], F_best]
        # a joint that no share of a dense grid holds unloaded slips unloaded: not sent to IPOPT
        grid = np.array([1.0 - fixed]) if fixed is not None else np.linspace(1.0, 0.0, DENSE)
        held = holds_both(parts, outer, inner, grid[:, None], 0.0).any(axis=0)
        statuses[:] = ""
        # a contact with no wrench of its own (no cable, no weight of its own: W = 0 exactly) is
        # homogeneous in its share, and its program degenerate (n is free where it carries
        # nothing); such joints take the closed-form search, as the one-contact NLP's
        # homogeneous joints take the closed form (docs/model.md §9.3)
        lone = parts.outer.homogeneous() | parts.inner.homogeneous()
        # a joint beyond the payload's link (docs/model.md §3.1) holds every load or none at each
        # share: the closed-form search decides it, as the lone ones
        beyond = parts.rest.unreached()
        lone = lone | beyond
        certified = np.zeros(n, dtype=bool)
        todo = np.flatnonzero(held & ~lone)
        if (held & lone).any():
            hs, hF = _refine(parts, outer, inner, grid, np.argmax(share_payloads(parts, outer, inner, grid,
                                                                                   options), axis=0), options)
            hF = np.where(np.isinf(hF), np.inf, certify(parts, outer, inner, hs, np.where(np.isfinite(hF), hF, 0.0)))
            keep = held & lone
            cand_s.append(np.where(keep, hs, 1.0))
            cand_F.append(np.where(keep, hF, np.nan))
            statuses[keep] = np.where(beyond[keep], "closed form (beyond the payload's link)",
                                      "closed form (a contact with no wrench of its own)")
            certified |= keep & ~np.isnan(hF)
        for s0, F0 in zip(starts, loads):
            s, good = np.full(n, np.nan), np.full(n, np.nan)
            if todo.size:
                x0 = _start(parts, outer, inner, s0, F0, f, lam, cap)
                x, ok, status, it = nlp.solve_rows(p[todo], x0[todo], lo[todo], hi[todo], cap[todo])
                iterations[todo] += it
                st = np.array(status, dtype=object)
                statuses[todo] = np.where(statuses[todo] == "", st, statuses[todo])
                s[todo] = np.clip(x[:, 8], lo[todo], hi[todo])
                sig = np.clip(x[:, 9], 0.0, None)
                unbounded = sig >= cap[todo] * (1 - 1e-9)
                F = f[todo] * sig / (lam[todo] * (1.0 - np.minimum(sig, 1 - 1e-16)))
                sub = _subset(parts, todo)
                s[todo], c = certify_share(sub, outer, inner, s[todo], np.where(unbounded, 0.0, F))
                c = np.where(unbounded, np.where(holds_both(sub, outer, inner, s[todo], options.load_cap * f[todo]),
                                                 np.inf, np.nan), c)
                good[todo] = np.where(ok, c, np.nan)
                won = ~np.isnan(good[todo])
                certified[todo] |= won
                statuses[todo] = np.where(won, st, statuses[todo])
            cand_s.append(np.where(np.isnan(s), 1.0, s))
            cand_F.append(good)
        failed = held & ~certified
        statuses = np.where(statuses == "", "slips unloaded at every share: not sent to IPOPT", statuses)
        nlp.iterations = int(iterations.max()) if n else 0
    S, Fs = np.array(cand_s), np.array(cand_F)
    pick = np.argmax(np.where(np.isnan(Fs), -np.inf, Fs), axis=0)
    share = S[pick, np.arange(n)]
    payload = Fs[pick, np.arange(n)]
    payload = np.where(np.isnan(payload), 0.0, payload)
    unloaded = ~holds_both(parts, outer, inner, share, 0.0)
    return _links(parts, outer, inner, share, payload, failed, unloaded, list(statuses), iterations), ends


def _refine(parts: SharedParts, outer: Robot, inner: Robot, shares: np.ndarray, best: np.ndarray,
            options: Options, rounds: int = ZOOM_ROUNDS) -> tuple[np.ndarray, np.ndarray]:
    """Each joint's best share, zoomed in about its best grid share: ``rounds`` grids of
    :data:`ZOOM` shares over the cell about the best so far, each 1/20 of the last (every grid in
    one vectorised closed-form call): (share, payload) per joint."""
    n = best.size
    s0 = shares[best]
    p0 = share_payloads_grid(parts, outer, inner, s0, options)     # each joint at its own share
    h = abs(shares[0] - shares[1]) if shares.size > 1 else 0.0
    t = np.linspace(-1.0, 1.0, ZOOM)[:, None]
    for _ in range(rounds):
        grid = np.clip(s0 + h * t, 0.0, 1.0)                           # (ZOOM, n)
        P = share_payloads_grid(parts, outer, inner, grid, options)
        k = np.argmax(P, axis=0)
        better = P[k, np.arange(n)] > p0
        s0 = np.where(better, grid[k, np.arange(n)], s0)
        p0 = np.where(better, P[k, np.arange(n)], p0)
        h /= 20.0
    return s0, p0


def _links(parts: SharedParts, outer: Robot, inner: Robot, share: np.ndarray, payload: np.ndarray,
           failed: np.ndarray, unloaded: np.ndarray, statuses: list[str], iterations: np.ndarray) -> list[LinkResult]:
    """The link records: the outer contact's state in F_N, F_f, M_t and the angles; the share and
    both contacts' utilisation in ``extra``; the binding that of the more utilised contact."""
    n = share.size
    out: dict[int, LinkResult] = {}
    for i in np.flatnonzero(failed):
        out[i] = LinkResult(link=i + 1, status=FAILED, iterations=int(iterations[i]),
                            solver_status=f"{statuses[i]}; no IPOPT answer certified by the closed form")
    for i in np.flatnonzero(~failed & np.isinf(payload)):
        out[i] = LinkResult(link=i + 1, status=UNBOUNDED, solver_status=statuses[i],
                            iterations=int(iterations[i]), extra={"outer_share": float(share[i])})
    done = np.flatnonzero(~failed & np.isfinite(payload))
    if done.size:
        wo, wi = parts.contacts(share)
        wo, wi = wo.take(done), wi.take(done)
        F = payload[done]
        so = contact_state(*wo.at(F), outer.contact_radius, wo.axis)
        si = contact_state(*wi.at(F), inner.contact_radius, wi.axis)
        uo, ui = utilisation(so, outer), utilisation(si, inner)
        recs = link_results(done + 1, F, so, outer, wo, [SLIPS_UNLOADED if unloaded[i] else SOLVED for i in done],
                            solver_status=[statuses[i] for i in done],
                            iterations=[int(iterations[i]) for i in done])
        bi = binding_constraint(si, inner, wi.axis, wi.scale(inner.contact_radius))
        for k, r in enumerate(recs):
            if ui[k] > uo[k]:
                r.binding = str(bi[k])
            r.extra = {"outer_share": float(share[done[k]]), "outer_utilisation": float(uo[k]),
                       "inner_utilisation": float(ui[k])}
            out[done[k]] = r
    return [out[i] for i in range(n)]
