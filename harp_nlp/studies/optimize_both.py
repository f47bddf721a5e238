"""Optimal tensions with both snakes locked (docs/model.md §9.5): one CasADi/IPOPT program over
the whole snake, the outer tensions T_k, the central cable's tension T' and every joint's share
s_i in [0, 1] as variables.

Each snake's contact wrench is affine in its own cables' tensions (docs/model.md §3, §9.2):
joint i's outer contact carries W^o_i(T) = sum_k T_k A_ik plus s_i R_i(F), the inner contact
W'_i(T') = T' A'_i plus (1 - s_i) R_i(F), with R_i(F) = G_i + F U_i both snakes' weights and the
load. The tensions couple the joints, so the program holds every joint at once, with both
contacts' rows of the both-locked program (:func:`~harp_nlp.solvers.both.both_rows`) at loads
lambda F, lambda in :data:`FRACTIONS` (the snake also holds its shape unloaded), each load with
its own shares (the possible-equilibrium criterion of §9.2 holds load by load; a file's
``robot.inner.load_share`` fixes them at 1 - load_share, as in solve).

Decisions. The central cable is one more cable under the same bounds: tension_min <= T' <=
tension_max, and the budget, the total tension and the largest tension count it. The program
starts from the file's tensions (clipped to the bounds) and the shares of the both-locked solve
there; no random restarts. Every answer is *certified*: :func:`~harp_nlp.solvers.both.solve_both`
re-solves the problem at the returned tensions (itself certifying its shares by both contacts'
closed-form tests), and its payload is the one reported. The candidates are the program's
tensions, the start, and (maximising) the ``locked: outer`` optimum at the start's central
cable; the best certified one wins (``extra["start"]`` names it), so a failed program falls back
to a certified start and no uncertified number is reported.
"""
from __future__ import annotations

from dataclasses import replace
from typing import Any

import casadi as ca
import numpy as np

from ..errors import ProblemError
from ..limits import MAX_BOTH_TENSION_JOINTS, MAX_BOTH_TENSION_LINKS
from ..model.constraints import JOINT_LBG, JOINT_UBG
from ..model.contact import contact_state
from ..model.inner import BOTH, OUTER
from ..model.problem import Problem
from ..options import Options
from ..solvers.both import both_rows, solve_both
from ..solvers.calls import call
from ..solvers.result import FAILED, Result
from .optimize import (AIM, CONSERVATIVE, LARGEST, MAXIMISE, TOTAL, TensionOptimum, active_bounds,
                       bounds_and_directions, tension_head)

#: the sample loads lambda F at which every joint holds (0: the shape unloaded)
FRACTIONS = (0.0, 0.5, 1.0)
NC = 9                          #: per joint and sample: s, then [n^o, M_t^o, n^i, M_t^i]


def tension_parts(problem: Problem, u: np.ndarray) -> dict[str, np.ndarray]:
    """The affine pieces of the both-locked wrenches at load direction ``u`` (docs/model.md §9.2):
    A_F, A_M (K + 1, n, 3), the contact wrench per unit tension of each outer cable then of the
    central cable (on the outer contact for k < K, the inner one for k = K); G_F, G_M, U_F, U_M
    (n, 3) the shared rest R(F) = G + F U; and the socket axes (n, 3)."""
    K = problem.robot.tendons
    p = replace(problem, load_direction=tuple(u))

    def parts(T, Ti):
        return replace(p, tensions=tuple(T), inner_tension=Ti).shared_parts()

    units = [parts(np.eye(K)[k], 0.0).outer for k in range(K)] + [parts(np.zeros(K), 1.0).inner]
    rest = parts(np.zeros(K), 0.0).rest
    return {"A_F": np.array([w.F0 for w in units]), "A_M": np.array([w.M0 for w in units]),
            "G_F": rest.F0, "G_M": rest.M0, "U_F": rest.F1, "U_M": rest.M1, "axis": rest.axis}


def certify_both(problem: Problem, T: np.ndarray, U: np.ndarray, options: Options) -> list[Result] | None:
    """``solve_both`` at tensions ``T`` (outer ..., central) in every direction; None where a
    joint failed (no certified number)."""
    at = replace(problem.with_tensions(list(T[:-1])), inner_tension=float(T[-1]), locked=BOTH)
    out = [solve_both(replace(at, load_direction=tuple(u)), options=options) for u in U]
    return None if any(r.status == FAILED for res in out for r in res.links) else out


def _worth(results: list[Result] | None) -> float:
    """The certified payload (inf: unbounded), -inf where not certified."""
    if results is None:
        return -np.inf
    pays = [r.payload for r in results]
    return min(np.inf if q is None else q for q in pays)


def _program(parts: list[dict], problem: Problem, S: float, T0: np.ndarray, F0: float, share0: list,
             lo: float, hi: float, budget: float | None, F_fix: float | None, minimize: str,
             options: Options) -> tuple[np.ndarray, float, dict]:
    """The program over every joint, direction and sample load: (tensions (K + 1), load, stats)."""
    outer, inner = problem.robot, problem.robot.inner.robot(problem.robot)
    ro, ri = outer.contact_radius, inner.contact_radius
    K1, n = parts[0]["A_F"].shape[:2]
    D, L = len(parts), len(FRACTIONS)
    head = tension_head(K1, S, lo, hi, budget, T0, F0 / S, None if F_fix is None else F_fix / S, minimize,
                        options.load_cap)
    T, F = head.T, head.F
    X = ca.SX.sym("X", NC, D * L * n)
    mu = [(1 - CONSERVATIVE) * outer.friction, (1 - CONSERVATIVE) * outer.torsion_friction / ro,
          (1 - CONSERVATIVE) * inner.friction, (1 - CONSERVATIVE) * inner.torsion_friction / ri]
    g, x0 = [], []
    for d, b in enumerate(parts):
        Wo_F = [ca.mtimes(ca.DM(b["A_F"][:K1 - 1, i, :].T), T[:K1 - 1]) for i in range(n)]
        Wo_M = [ca.mtimes(ca.DM(b["A_M"][:K1 - 1, i, :].T), T[:K1 - 1]) for i in range(n)]
        for j, lam in enumerate(FRACTIONS):
            for i in range(n):
                c = X[:, (d * L + j) * n + i]
                s = c[0]
                RF = ca.DM(b["G_F"][i]) / S + lam * F * ca.DM(b["U_F"][i])
                RM = ca.DM(b["G_M"][i]) / S + lam * F * ca.DM(b["U_M"][i])
                Fo, Mo = Wo_F[i] + s * RF, (Wo_M[i] + s * RM) / ro
                Fi = T[K1 - 1] * ca.DM(b["A_F"][K1 - 1, i]) + (1 - s) * RF
                Mi = (T[K1 - 1] * ca.DM(b["A_M"][K1 - 1, i]) + (1 - s) * RM) / ri
                g += both_rows(c[1:], (Fo, Mo), (Fi, Mi), mu, ca.DM(b["axis"][i]))
            x0.append(_guess(b, T0, lam * F0, share0[d], problem, S))
    lbg = [np.tile(np.r_[JOINT_LBG, JOINT_LBG], D * L * n)] + head.lbg
    ubg = [np.tile(np.r_[JOINT_UBG, JOINT_UBG], D * L * n)] + head.ubg
    fixed = problem.robot.inner.load_share                 # the inner's share fixed: s = 1 - it
    s_lo, s_hi = (0.0, 1.0) if fixed is None else (1.0 - fixed, 1.0 - fixed)
    lbx = head.lbx + [np.tile(np.r_[s_lo, np.full(8, -np.inf)], D * L * n)]
    ubx = head.ubx + [np.tile(np.r_[s_hi, np.full(8, np.inf)], D * L * n)]
    solver = ca.nlpsol("harp_both_tensions", "ipopt", {"x": ca.vertcat(*head.x, ca.vec(X)), "f": head.objective,
                                                       "g": ca.vertcat(*g, *head.g)}, options.ipopt())
    sol, stats = call(solver, x0=np.concatenate(head.x0 + [np.concatenate(x0)]), lbx=np.concatenate(lbx),
                      ubx=np.concatenate(ubx), lbg=np.concatenate(lbg), ubg=np.concatenate(ubg))
    xs = np.asarray(sol["x"]).ravel()
    return np.clip(xs[:K1] * S, lo, hi), float(xs[K1] * S), stats


def _guess(b: dict, T: np.ndarray, load: float, share: np.ndarray, problem: Problem, S: float) -> np.ndarray:
    """Both contacts' closed-form states at tensions ``T``, ``load`` (N) and ``share``, scaled, in
    the program's order (joint, then [s, n^o, M_t^o, n^i, M_t^i])."""
    outer, inner = problem.robot, problem.robot.inner.robot(problem.robot)
    R_F, R_M = b["G_F"] + load * b["U_F"], b["G_M"] + load * b["U_M"]
    s = share[:, None]
    Fo = np.einsum("k,kni->ni", T[:-1], b["A_F"][:-1]) + s * R_F
    Mo = np.einsum("k,kni->ni", T[:-1], b["A_M"][:-1]) + s * R_M
    so = contact_state(Fo, Mo, outer.contact_radius, b["axis"])
    si = contact_state(T[-1] * b["A_F"][-1] + (1 - s) * R_F, T[-1] * b["A_M"][-1] + (1 - s) * R_M,
                       inner.contact_radius, b["axis"])
    return np.c_[share, so.normal, so.torsion / (S * outer.contact_radius), si.normal,
                 si.torsion / (S * inner.contact_radius)].ravel()


def optimize_both(problem: Problem, tension_min: float = 0.0, tension_max: float | None = None,
                  budget: float | None = None, require_payload: float | None = None, directions: Any = None,
                  minimize: str = "total", options: Options = Options()) -> TensionOptimum:
    """The outer tensions and the central cable's tension that maximise the both-locked payload
    (or, with ``require_payload``, hold it with the least total or largest tension), certified by
    :func:`~harp_nlp.solvers.both.solve_both` at the returned tensions (docs/model.md §9.5).

    Arguments as :func:`~.optimize.optimize_tensions` (the bounds apply to the central cable too).

    Raises
    ------
    ProblemError
        Bad bounds or directions, or a snake beyond :data:`~harp_nlp.limits.MAX_BOTH_TENSION_LINKS`
        links or :data:`~harp_nlp.limits.MAX_BOTH_TENSION_JOINTS` links x directions. (The worst
        tendon state and contacts are refused by the problem itself with a ``robot.inner``.)

    Examples
    --------
    >>> import harp_nlp
    >>> p = harp_nlp.load_problem("problems/harp_gait.yaml")          # locked: both
    >>> best = harp_nlp.optimize_tensions(p, tension_max=35)
    >>> best.locked, best.payload >= harp_nlp.solve(p).payload
    ('both', True)
    """
    tension_min, tension_max, budget, require_payload, U = bounds_and_directions(
        tension_min, tension_max, budget, require_payload, directions, minimize, problem.load_direction)
    n = len(problem.shape.phi)
    if n > MAX_BOTH_TENSION_LINKS:
        raise ProblemError(f"both snakes locked are optimised up to {MAX_BOTH_TENSION_LINKS} links (one program over "
                           f"every joint), got {n}", key="robot.links")
    if n * len(U) > MAX_BOTH_TENSION_JOINTS:
        raise ProblemError(f"both snakes locked are optimised over at most {MAX_BOTH_TENSION_JOINTS} links x directions"
                           f" (one program), got {n} x {len(U)}", key="direction")
    K = problem.robot.tendons
    maximise = require_payload is None
    hi = np.inf if tension_max is None else float(tension_max)
    T0 = np.clip(np.r_[np.asarray(problem.tensions, float), problem.inner_tension or 0.0], tension_min, hi)
    if budget is not None and T0.sum() > budget:
        T0 *= budget / T0.sum()
    start = certify_both(problem, T0, U, options)
    S = max((K + 1) * hi if np.isfinite(hi) else 0.0, budget or 0.0, float(T0.sum()), 1.0)
    F_req = None if maximise else float(require_payload)
    if F_req is not None:
        S = max(float(T0.sum()) * (F_req / max(_worth(start), 1e-12) if np.isfinite(_worth(start)) else 1.0), 1.0)
    F0 = _worth(start)
    F0 = 0.0 if not np.isfinite(F0) or F0 < 0 else F0
    share0 = [np.array([lk.extra.get("outer_share", 1.0) if lk.extra else 1.0 for lk in r.links])
              for r in start] if start is not None else [np.ones(n) for _ in U]
    parts = [tension_parts(problem, u) for u in U]
    Topt, load, stats = _program(parts, problem, S, T0, F0, share0, tension_min, hi, budget,
                                 None if maximise else F_req * (1 + AIM), minimize, options)
    cands = [("program", Topt, certify_both(problem, Topt, U, options) if stats["success"] else None),
             ("start", T0, start)]
    if maximise:                                 # the outer snake's own optimum, central cable as started
        from .optimize import optimize_tensions
        out = optimize_tensions(replace(problem, locked=OUTER, tensions=tuple(T0[:-1])), tension_min,
                                tension_max, None if budget is None else max(budget - T0[-1], 0.0),
                                None, U, minimize, options)
        if out.success:
            To = np.r_[out.tensions, T0[-1]]
            cands.append(("locked outer's optimum", To, certify_both(problem, To, U, options)))
        name, Tbest, best = max(cands, key=lambda c: _worth(c[2]))
    else:
        cost = (lambda T: T.sum()) if minimize == "total" else (lambda T: T.max())   # noqa: E731
        held = [c for c in cands if _worth(c[2]) >= F_req]
        name, Tbest, best = min(held, key=lambda c: cost(c[1])) if held else cands[0]
    objective = MAXIMISE if maximise else (TOTAL if minimize == "total" else LARGEST)
    extra = {"locked": BOTH, "rounds": 1, "fractions": list(FRACTIONS), "require_payload": F_req, "start": name,
             "program_payload": load if stats["success"] else None}
    common = dict(objective=objective, directions=U.tolist(), iterations=int(stats["iter_count"]),
                  solver_status=str(stats["return_status"]), extra=extra)
    if best is None:
        return TensionOptimum(tensions=None, payload=None, nlp_payload=None, payloads=[None] * len(U),
                              weakest_links=[None] * len(U), active=[], **common)
    extra["inner_tension"] = float(Tbest[-1])
    active = active_bounds(Tbest, tension_min, hi, budget, 1e-6 * S,
                           [f"T{k + 1}" for k in range(K)] + ["inner_tension"])
    pay = _worth(best)
    return TensionOptimum(tensions=Tbest[:-1].tolist(), payload=None if np.isinf(pay) else pay,
                          nlp_payload=load if stats["success"] and np.isfinite(load) else None,
                          payloads=[r.payload for r in best], weakest_links=[r.weakest_link for r in best],
                          active=active, total_tension=float(Tbest.sum()), **common)
