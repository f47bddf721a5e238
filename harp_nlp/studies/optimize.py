"""Optimal tendon tensions, one CasADi/IPOPT program each (the paper's future work, §IV).

The joint wrench is affine in the tensions (docs/model.md §3): F0_i(T) = sum_k T_k A_ik + G_i, and
likewise M0_i. So one NLP holds every joint of the snake, for every load direction, with the
tensions as variables:

- ``maximise``: the largest load F that every joint holds in every given direction, over
  T_min <= T_k <= T_max and optionally sum_k T_k <= budget;
- ``require_payload``: the least total tension (``minimize="total"``) or the least largest
  tension (``minimize="max"``) such that every joint holds the required load in every
  direction.

Each joint's contact is the constraint set of :func:`nlp.contact_constraints`, imposed at loads
lambda F for sample fractions lambda (initially 0, 1/2, 1: the snake must also hold its shape
unloaded, docs/model.md §5). The payload is the *first* slip, and holding at samples does not
imply holding in between, so every answer is *certified*: the closed form computes the payload
at the optimal tensions in every direction. Where it falls short of the program's load, the
load just past that first slip is added as a sample and the program solved again (constraint
generation, at most ``MAX_ROUNDS`` times). The certified payload is what is reported;
``nlp_payload`` is the program's own value.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import casadi as ca
import numpy as np

from ..solvers.closed_form import ClosedForm
from ..model.contact import contact_state
from ..model.constraints import CONTACT_LB, CONTACT_LBG, CONTACT_UB, CONTACT_UBG, contact_constraints
from ..errors import ProblemError
from ..model import _checks as check
from ..options import Options
from ..model.problem import Problem
from ..solvers.result import Result
from ..model.tendons import WORST, box_vertices
from ..model.wrench import joint_wrenches

MAXIMISE, TOTAL, LARGEST = "max payload", "min total tension", "min largest tension"
MAX_ROUNDS = 8
#: load directions of one tension program (each multiplies its size)
MAX_DIRECTIONS_OPTIMIZE = 20
CONSERVATIVE = 1e-7


@dataclass
class TensionOptimum:
    """The optimal tensions and what they hold."""

    objective: str
    tensions: list[float] | None         #: N, one per tendon (None if IPOPT failed)
    payload: float | None                #: N, certified by the closed form: min over directions
    nlp_payload: float | None            #: N, the program's load (``maximise``) or the requirement
    directions: list[list[float]]
    payloads: list[float | None]         #: certified payload per direction (None: unbounded)
    weakest_links: list[int | None]      #: per direction
    active: list[str]                    #: bounds at their limit
    solver_status: str
    iterations: int
    total_tension: float | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return self.tensions is not None

    @property
    def reason(self) -> str:
        """What the outcome means, in words (for a failure: why there are no tensions)."""
        if self.success:
            return "solved"
        what = "hold the shape" if self.objective == MAXIMISE else "hold the required payload"
        if self.solver_status == "Infeasible_Problem_Detected":
            return (f"no tensions within the bounds {what}: IPOPT detected the tension program "
                    f"infeasible ({self.solver_status})")
        return f"the tension program failed ({self.solver_status}); no tensions are reported"

    def to_dict(self) -> dict[str, Any]:
        d = dict(vars(self))
        d.pop("extra")
        d["success"] = self.success
        d["reason"] = self.reason
        return d


def tension_basis(problem: Problem, directions: np.ndarray) -> dict[str, np.ndarray]:
    """The affine pieces: unit-tension wrenches A_F, A_M (K, n, 3), gravity G_F, G_M (n, 3),
    per-direction load wrenches F1, M1 (D, n, 3) and the socket axes (n, 3)."""
    r, s = problem.robot, problem.shape
    K = r.tendons
    unit = joint_wrenches(r, np.tile(s.phi, (K, 1)), np.tile(s.theta, (K, 1)), np.eye(K),
                          np.tile(problem.load_direction, (K, 1)), np.zeros(3), problem.load_point,
                          problem.tendon_state)     # pulled/released: still linear in T (§8.3)
    grav = joint_wrenches(r, s.phi, s.theta, np.zeros(K), problem.load_direction, problem.gravity,
                          problem.load_point)
    D = len(directions)
    load = joint_wrenches(r, np.tile(s.phi, (D, 1)), np.tile(s.theta, (D, 1)), np.zeros((D, K)),
                          directions, np.zeros(3), problem.load_point)
    cases = [(unit.F0, unit.M0)]
    if problem.tendon_state == WORST and r.tendon_friction > 0:
        # every vertex of each joint's box (docs/model.md §8.5): tendon k at T_k e^{-/+ mu_t W}
        # (still linear in T); the certificate searches the whole box
        W = unit.tendons.wraps[0]                                          # (n, K), any row
        cases = []
        for v in box_vertices(K):
            factor = np.exp(np.where(v == 1, 1.0, -1.0) * r.tendon_friction * W)       # (n, K)
            seg = np.eye(K)[:, None, :] * factor[None]                                  # (K, n, K)
            w = joint_wrenches(r, np.tile(s.phi, (K, 1)), np.tile(s.theta, (K, 1)), np.eye(K),
                               np.tile(problem.load_direction, (K, 1)), np.zeros(3), problem.load_point,
                               segment_tensions=seg)
            cases.append((w.F0, w.M0))
    return {"A_F": unit.F0, "A_M": unit.M0, "G_F": grav.F0, "G_M": grav.M0,
            "F1": load.F1, "M1": load.M1, "axis": grav.axis, "cases": cases}


def optimize_tensions(problem: Problem, tension_min: float = 0.0, tension_max: float | None = None,
                      budget: float | None = None, require_payload: float | None = None,
                      directions: Any = None, minimize: str = "total",
                      options: Options = Options()) -> TensionOptimum:
    """Optimal tensions for ``problem``'s robot and shape (see the module docstring).

    ``directions``: load directions (D, 3), default the problem's own. Without
    ``require_payload`` the payload is maximised (then ``tension_max`` or ``budget`` is
    needed); with it, the total (``minimize="total"``) or the largest (``"max"``) tension is
    minimised.
    """
    robot, K = problem.robot, problem.robot.tendons
    tension_min = check.number(tension_min, "tension_min", nonnegative=True)
    tension_max, budget, require_payload = (
        None if v is None else check.number(v, k, nonnegative=True)
        for k, v in (("tension_max", tension_max), ("budget", budget), ("require_payload", require_payload)))
    if tension_max is not None and tension_max < tension_min:
        raise ProblemError(f"must be >= tension_min ({tension_min:g} N), got {tension_max:g}", key="tension_max")
    if directions is None:
        U = np.atleast_2d(problem.load_direction)
    else:
        rows = list(directions) if np.ndim(directions) == 2 else [directions]
        if not 1 <= len(rows) <= MAX_DIRECTIONS_OPTIMIZE:
            raise ProblemError(f"give 1 to {MAX_DIRECTIONS_OPTIMIZE} directions", key="direction")
        U = np.array([check.numbers(u, f"direction[{i}]", length=3) for i, u in enumerate(rows)])
        if not (np.linalg.norm(U, axis=1) > 0).all():
            raise ProblemError("a direction is the zero vector", key="direction")
    U = U / np.linalg.norm(U, axis=1, keepdims=True)
    D = len(U)
    maximise = require_payload is None
    if maximise and tension_max is None and budget is None:
        raise ProblemError("maximising the payload needs tension_max or budget (or give require_payload)",
                           key="tension_max")
    if minimize not in ("total", "max"):
        raise ProblemError(f"minimize is 'total' or 'max', got {minimize!r}", key="minimize")
    hi = np.inf if tension_max is None else float(tension_max)
    S = max(K * hi if np.isfinite(hi) else 0.0, budget or 0.0, float(np.sum(problem.tensions)), 1.0)
    basis = tension_basis(problem, U)

    objective_name = MAXIMISE if maximise else (TOTAL if minimize == "total" else LARGEST)
    T0 = np.clip(np.asarray(problem.tensions, float), tension_min, hi)
    if budget is not None and T0.sum() > budget:
        T0 *= budget / T0.sum()
    F_req = None if maximise else float(require_payload)
    fractions = [0.0, 0.5, 1.0]
    for round_ in range(MAX_ROUNDS):
        sol, stats = _program(basis, robot, S, fractions, T0, tension_min, hi, budget, F_req,
                              minimize, options)
        common = dict(objective=objective_name, directions=U.tolist(), iterations=int(stats["iter_count"]),
                      solver_status=stats["return_status"], extra={"rounds": round_ + 1,
                                                                    "fractions": list(fractions)})
        if not stats["success"]:
            return TensionOptimum(tensions=None, payload=None, nlp_payload=None, payloads=[None] * D,
                                  weakest_links=[None] * D, active=[], **common)
        xs = np.asarray(sol["x"]).ravel()
        Topt = np.clip(xs[:K] * S, tension_min, hi)      # IPOPT relaxes bounds by ~1e-8
        load = xs[K] * S
        unbounded = maximise and xs[K] >= options.load_cap * (1 - 1e-9)
        results = [certify(problem, Topt, u, options) for u in U]
        per = [r.payload for r in results]
        short = [p for p in per if p is not None and p < load * (1 - 1e-6) - 1e-9]
        if unbounded or not short:
            break
        # hold just past the first slip too, and solve again
        fractions = sorted(set(fractions) | {min(1.0, (p + 1e-3 * (load - p)) / load) for p in short})
        T0 = Topt
    else:
        common["solver_status"] += f"; not certified after {MAX_ROUNDS} rounds"
    bounded = [p for p in per if p is not None]
    tol = 1e-6 * S
    active = [f"T{k + 1} = T_min" for k in range(K) if Topt[k] <= tension_min + tol]
    active += [f"T{k + 1} = T_max" for k in range(K) if Topt[k] >= hi - tol]
    if budget is not None and Topt.sum() >= budget - tol:
        active.append("budget")
    return TensionOptimum(tensions=Topt.tolist(), payload=min(bounded) if bounded else None,
                          nlp_payload=None if unbounded else float(load), payloads=per,
                          weakest_links=[r.weakest_link for r in results], active=active,
                          total_tension=float(Topt.sum()), **common)


def _program(basis: dict, robot, S: float, fractions: list[float], T0: np.ndarray, lo: float,
             hi: float, budget: float | None, F_req: float | None, minimize: str,
             options: Options) -> tuple[dict, dict]:
    """Build and solve the tension program holding every joint at loads lambda F, lambda in
    ``fractions``, in every direction. x = [T (K), F, (t), contacts]."""
    K, n = basis["A_F"].shape[0], basis["A_F"].shape[1]
    D, L, V = basis["F1"].shape[0], len(fractions), len(basis["cases"])
    ro = robot.contact_radius
    maximise = F_req is None
    T, F = ca.SX.sym("T", K), ca.SX.sym("F")
    C = ca.SX.sym("C", 8, V * L * D * n)
    # a slightly conservative program (friction * (1 - 1e-7)), so that an optimum on a
    # constraint keeps strict slack in the true model and passes the certification
    mu_f, mu_m = (1 - CONSERVATIVE) * robot.friction, (1 - CONSERVATIVE) * robot.torsion_friction / ro
    g = []
    for v, (A_F, A_M) in enumerate(basis["cases"]):     # one case, or the worst box's vertices
        for i in range(n):
            F0 = ca.mtimes(ca.DM(A_F[:, i, :].T), T) + basis["G_F"][i] / S
            M0 = (ca.mtimes(ca.DM(A_M[:, i, :].T), T) + basis["G_M"][i] / S) / ro
            axis = ca.DM(basis["axis"][i])
            for d in range(D):
                for j, lam in enumerate(fractions):
                    c = C[:, ((v * L + j) * D + d) * n + i]
                    g.append(contact_constraints(c, F0 + lam * F * ca.DM(basis["F1"][d, i]),
                                                 M0 + lam * F * ca.DM(basis["M1"][d, i]) / ro,
                                                 mu_f, mu_m, axis))
    lbg, ubg = [np.tile(CONTACT_LBG, V * L * D * n)], [np.tile(CONTACT_UBG, V * L * D * n)]
    if budget is not None:
        g.append(ca.sum1(T))
        lbg.append([-np.inf]), ubg.append([budget / S])
    x = [T, F, ca.vec(C)]
    F_fix = 0.0 if maximise else F_req / S
    lbx = [np.full(K, lo / S), [0.0 if maximise else F_fix]]
    ubx = [np.full(K, hi / S), [options.load_cap if maximise else F_fix]]
    x0 = [T0 / S, [F_fix]]
    if maximise:
        objective = -F
    elif minimize == "total":
        objective = ca.sum1(T)
    else:
        t = ca.SX.sym("t")
        x.insert(2, t)
        objective = t
        g.append(t - T)
        lbg.append(np.zeros(K)), ubg.append(np.full(K, np.inf))
        lbx.append([0.0]), ubx.append([np.inf]), x0.append([T0.max() / S])
    lbx.append(np.tile(CONTACT_LB, V * L * D * n)), ubx.append(np.tile(CONTACT_UB, V * L * D * n))
    x0.append(_contact_guess(basis, T0, [lam * F_fix * S for lam in fractions], robot, S))
    solver = ca.nlpsol("harp_tensions", "ipopt", {"x": ca.vertcat(*x), "f": objective,
                                                  "g": ca.vertcat(*g)}, options.ipopt())
    sol = solver(x0=np.concatenate(x0), lbx=np.concatenate(lbx), ubx=np.concatenate(ubx),
                 lbg=np.concatenate(lbg), ubg=np.concatenate(ubg))
    return sol, solver.stats()


def certify(problem: Problem, tensions: Any, direction: Any, options: Options = Options()) -> Result:
    """The closed-form payload of ``problem`` with ``tensions`` and load ``direction``."""
    p = replace(problem.with_tensions(list(tensions)), load_direction=tuple(direction))
    return Result(links=ClosedForm(options).solve(p.wrenches(), p.robot), method="closed-form",
                  time_s=0.0, name=p.name)


def _contact_guess(basis: dict, T: np.ndarray, loads: list[float], robot, S: float) -> np.ndarray:
    """Closed-form contact states at the initial tensions and the sample loads, scaled, in the
    program's order (case, sample, direction, joint)."""
    ro = robot.contact_radius
    out = []
    for A_F, A_M in basis.get("cases", [(basis["A_F"], basis["A_M"])]):
        F0 = np.einsum("k,kni->ni", T, A_F) + basis["G_F"]
        M0 = np.einsum("k,kni->ni", T, A_M) + basis["G_M"]
        f = np.asarray(loads)[:, None, None, None]
        Fw, Mw = F0 + f * basis["F1"][None], M0 + f * basis["M1"][None]          # (L, D, n, 3)
        st = contact_state(Fw, Mw, ro, basis["axis"])
        c = np.concatenate([st.normal, st.friction / S, (st.normal_force / S)[..., None],
                            (st.torsion / (S * ro))[..., None]], axis=-1)         # (L, D, n, 8)
        out.append(c.reshape(-1))
    return np.concatenate(out)
