"""Payload of every joint as a nonlinear program, solved by IPOPT through CasADi (docs/model.md §6.1).

For joint i, with the affine wrench F_i = F0 + F F1, M_i = M0 + F M1 (docs/model.md §3):

    maximise  F
    over      n, f_t in R^3,  F_N, M_t, F
    s.t.      F0 + F F1 + F_N n + f_t = 0                 force equilibrium, eqs. (10), (14)
              M0 + F M1 + r_o n x f_t + M_t n = 0         moment equilibrium, eqs. (11), (15)
              |n|^2 = 1,  n . f_t = 0                    unit normal, tangential friction
              |f_t|^2 <= mu_f^2 F_N^2                     Coulomb cone, F_f <= mu_f F_N
              -mu_m F_N <= M_t <= mu_m F_N                torsional friction, eq. (16)
              n . x_{i-1} >= 0                           contact on the socket side (lift-off)
              F_N >= 0,  0 <= F <= load_cap * f_s

The variables are singularity free (no angle chart; docs/model.md §4) and scaled: forces by the
joint's wrench scale f_s, lengths by r_o. The contact equations are positively homogeneous in
(wrench, contact forces), so dividing everything by f_s + lambda F turns the wrench into the
convex combination (1 - s) W0/f_s + s W1/lambda of the unloaded and the unit-load wrench, with
lambda = max(|F1|, |M1|/r_o) the size of the unit load's wrench and s = lambda F/(f_s + lambda F)
in [0, 1): every variable stays of order one however large or small the load (a 1e12 m lever
makes payloads 1e-13 of the tendon forces; s is then still of order one), and "unbounded" is
s reaching the cap, F = load_cap f_s.

Force equilibrium and n . f_t = 0 are solved in closed form, f_t = -(F_i + F_N n) and
F_N = -n . F_i, so the program IPOPT sees has 5 variables per joint, n, M_t and s, and 9
constraints: moment equilibrium and |n|^2 = 1 (equalities), the cone, torsion both ways, the
socket side and F_N >= 0 (inequalities). It is the same program with fewer unknowns: IPOPT's
own time per iteration, which is nearly all of the time, falls by ~40 %, while some problems
take more iterations (docs/performance.md).

The joints are decoupled, so one IPOPT call solves all of a snake's joints at once: the
per-joint program is mapped over the joints and the objective is the sum of their s_i, whose
maximum is every joint's maximum. It is built once per number of stacked joints, with the
wrenches, mu_f, mu_m and the socket axes as its parameter vector, and re-solved for every shape
and tension. For the same reason :meth:`PayloadNLP.solve_many` stacks the joints of many snakes,
:data:`STACK` per call. The initial guess is the closed-form contact state at F = 0
(docs/model.md §4), fixed and deterministic; there are no restarts. A caller's :class:`WarmStart`
starts instead from that caller's previous solution (primal and dual), for a sequence of nearby
problems. If a stacked solve fails, each joint is solved alone so that the failure is reported
where it is. casadi is imported when the first program is built, not with this module.

A joint that slips already at F = 0 has payload 0 and is not handed to IPOPT. Nor is a joint
whose unloaded wrench vanishes (no tension, no weight): its contact problem is homogeneous in
F, so it holds every load or none, as the closed-form contact state of the unit-load wrench
says (payload 0, or unbounded). The program
maximises F over the feasible loads; the payload is defined by the first slip (docs/model.md §5).
The two agree when the feasible loads form one interval [0, F*], which the tests check
against an independent bisection on every shipped and on random problems.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from ..model.contact import ContactState, binding_constraint, contact_state, slip_margins
from ..errors import ProblemError, SolverError
from ..options import Options
from .result import FAILED, SLIPS_UNLOADED, SOLVED, UNBOUNDED, LinkResult, link_results
from ..model.robot import Robot
from ..model.wrench import JointWrench
from .closed_form import resolve_worst
from .calls import SharedProgram, call

if TYPE_CHECKING:                  # casadi is imported where a program is built, not here
    import casadi as ca

NX, NP = 5, 17                     # variables and parameters per joint
#: The rows of :func:`~harp_nlp.model.constraints.contact_constraints` that remain once force
#: equilibrium (rows 0-2) and n . f_t = 0 (row 7, implied by |n| = 1) are solved in closed form
_KEPT = [3, 4, 5, 6, 8, 9, 10, 11]
#: Joints per IPOPT call in :meth:`PayloadNLP.solve_many`: ten 20-link snakes (docs/performance.md)
STACK = 200
_WARM = {"ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-6,
         "ipopt.warm_start_bound_push": 1e-9, "ipopt.warm_start_slack_bound_push": 1e-9,
         "ipopt.warm_start_mult_bound_push": 1e-9}


def payload_program() -> tuple[ca.SX, ca.SX, ca.SX, ca.SX]:
    """The scaled per-joint NLP: (x, p, objective, constraints g).

    x = [n (3), M_t, s], M_t divided by r_o (f_s + lambda F), s = lambda F/(f_s + lambda F);
    p = [F0/f_s, F1/lambda, M0/(f_s r_o), M1/(lambda r_o), mu_f, mu_m/r_o, axis]; g = the kept rows of
    :func:`contact_constraints` at f_t = -(F + F_N n), F_N = -n . F (4 equalities = 0, then
    4 inequalities >= 0), and F_N >= 0; the objective is -s.
    """
    import casadi as ca

    from ..model.constraints import contact_constraints

    x = ca.SX.sym("x", NX)
    p = ca.SX.sym("p", NP)
    n, Mt, s = x[0:3], x[3], x[4]
    F, M = (1 - s) * p[0:3] + s * p[3:6], (1 - s) * p[6:9] + s * p[9:12]
    FN = -ca.dot(n, F)
    g = contact_constraints(ca.vertcat(n, -(F + FN * n), FN, Mt), F, M, p[12], p[13], p[14:17])
    return x, p, -s, ca.vertcat(*(g[k] for k in _KEPT), FN)


def _contact(x: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """F_N, f_t (m, 3) and M_t of the scaled solution x (m, NX) with parameters p (m, NP)."""
    n, s = x[:, 0:3], x[:, 4:5]
    F = (1 - s) * p[:, 0:3] + s * p[:, 3:6]
    FN = -np.einsum("ij,ij->i", n, F)
    return FN, -(F + FN[:, None] * n), x[:, 3]


@dataclass
class WarmStart:
    """The warm start of one sequence of nearby problems, owned by the caller (``method="nlp"``).

    Keep one handle per sequence (a planner's branch, a continuation in tension) and pass it to
    every solve of that sequence. It holds the last converged primal-dual solution and the
    joints it was for. A solve starts from it when the same joints of a snake with as many
    joints go to IPOPT (the normal case for nearby problems), and starts cold otherwise, or
    again cold if the warm-started call fails; the payloads are the same either way (to IPOPT's
    tolerance). Handles share nothing, so unrelated sequences never start from each other's
    solutions.

    Attributes
    ----------
    warm : bool
        Whether the last solve started warm.
    iterations : int
        IPOPT iterations of the last solve.
    solves : int
        Solves made with this handle.

    Examples
    --------
    >>> import harp_nlp
    >>> p = harp_nlp.load_problem("problems/straight.yaml")
    >>> ws = harp_nlp.WarmStart()
    >>> for t in (30.0, 30.1, 30.2):
    ...     r = harp_nlp.solve(p.with_tensions(t), warm_start=ws)
    >>> ws.warm, ws.solves
    (True, 3)
    """

    solution: dict[str, np.ndarray] | None = field(default=None, repr=False)
    key: tuple[int, tuple[int, ...]] | None = None   #: (snake's joints, joints solved) of ``solution``
    warm: bool = False           #: the last solve started from the previous solution
    iterations: int = 0          #: IPOPT iterations of the last solve
    solves: int = 0              #: solves made with this handle

    def clear(self) -> None:
        """Forget the stored solution: the next solve starts cold."""
        self.solution, self.key = None, None


def check_warm_start(warm_start: Any) -> WarmStart | None:
    """``warm_start`` as a :class:`WarmStart` or None (False and None mean cold)."""
    if warm_start is None or warm_start is False:
        return None
    if isinstance(warm_start, WarmStart):
        return warm_start
    raise ProblemError("expects a harp_nlp.WarmStart() that the caller keeps for one sequence of "
                       "nearby problems (warm_start=True, one warm start shared by every caller, "
                       f"is no longer accepted), got {type(warm_start).__name__}", key="warm_start")


@dataclass
class _Scaled:
    """The joints handed to IPOPT, in the program's scaled form."""

    joints: np.ndarray        # 0-based indices
    scale: np.ndarray         # f_s per joint, N
    lever: np.ndarray         # lambda = max(|F1|, |M1|/r_o) per joint: the unit load's wrench
    p: np.ndarray             # (m, NP)
    x0: np.ndarray            # (m, NX)

    def rows(self, sl: slice) -> "_Scaled":
        return _Scaled(self.joints[sl], self.scale[sl], self.lever[sl], self.p[sl], self.x0[sl])

    @staticmethod
    def concat(parts: Sequence["_Scaled"]) -> "_Scaled":
        return _Scaled(*(np.concatenate([getattr(s, f) for s in parts])
                         for f in ("joints", "scale", "lever", "p", "x0")))

    def load(self, s: np.ndarray) -> np.ndarray:
        """The load F (N) of the program's load variable s = lambda F / (f_s + lambda F)."""
        return self.scale * s / (self.lever * (1.0 - s))

    def cap(self, load_cap: float) -> np.ndarray:
        """s at the load cap F = load_cap f_s, per joint."""
        return self.lever * load_cap / (1.0 + self.lever * load_cap)


@dataclass
class _Solved:
    """IPOPT's answer for the rows of a :class:`_Scaled`: x (m, NX) and, per row, whether its
    call succeeded, that call's return status and iteration count."""

    x: np.ndarray
    ok: np.ndarray
    status: list[str]
    iterations: np.ndarray

    @classmethod
    def of(cls, sol: dict[str, np.ndarray], stats: dict[str, Any], m: int) -> "_Solved":
        return cls(sol["x"].reshape(m, NX), np.full(m, bool(stats["success"])),
                   [str(stats["return_status"])] * m, np.full(m, int(stats["iter_count"])))

    @classmethod
    def concat(cls, parts: Sequence["_Solved"]) -> "_Solved":
        return cls(np.concatenate([p.x for p in parts]), np.concatenate([p.ok for p in parts]),
                   [s for p in parts for s in p.status], np.concatenate([p.iterations for p in parts]))

    def rows(self, sl: slice) -> "_Solved":
        return _Solved(self.x[sl], self.ok[sl], self.status[sl], self.iterations[sl])

    def replace(self, sl: slice, other: "_Solved") -> "_Solved":
        """These rows with ``sl`` taken from ``other`` (as many rows)."""
        return _Solved.concat([self.rows(slice(None, sl.start)), other, self.rows(slice(sl.stop, None))])


class PayloadNLP(SharedProgram):
    """The payload NLP, built once per number of stacked joints and re-solved.

    :meth:`shared` gives the process-wide instance for given options, so that repeated solves
    reuse the built CasADi Functions. It keeps no warm start: that is the caller's
    :class:`WarmStart`.
    """

    method = "nlp"

    def __init__(self, options: Options = Options()):
        self.options = options
        self._built: dict[tuple[int, bool], tuple[Any, dict[str, np.ndarray]]] = {}
        self.last_stats: dict[str, Any] = {}     #: IPOPT's stats of the last call (diagnostics)
        self.stats_log: list[dict[str, Any]] | None = None   #: a list: every call's stats appended

    # -- building ---------------------------------------------------------------------------
    def program(self, m: int, warm: bool = False) -> tuple[ca.Function, dict[str, np.ndarray]]:
        """The IPOPT solver of ``m`` stacked joints and its bounds (built on first use, then
        cached). IPOPT's timing statistics are recorded (``t_wall_total`` ...)."""
        key = (m, warm)
        if key not in self._built:
            import casadi as ca

            from ..model.constraints import CONTACT_LB, CONTACT_LBG, CONTACT_UB, CONTACT_UBG

            x, p, f, g = payload_program()
            joint = ca.Function("joint", [x, p], [f, g])
            X, P = ca.SX.sym("X", NX, m), ca.SX.sym("P", NP, m)
            F, G = joint.map(m)(X, P)
            opts = {**self.options.ipopt(), "record_time": True, **(_WARM if warm else {})}
            solver = ca.nlpsol(f"harp_payload_{m}", "ipopt",
                               {"x": ca.vec(X), "p": ca.vec(P), "f": ca.sum2(F), "g": ca.vec(G)}, opts)
            x_rows = [0, 1, 2, 7]                   # n, M_t; F_N's bound becomes a constraint
            bounds = dict(lbx=np.tile(np.r_[CONTACT_LB[x_rows], 0.0], m),   # s < 1: see _capped
                          ubx=np.tile(np.r_[CONTACT_UB[x_rows], 1.0], m),
                          lbg=np.tile(np.r_[CONTACT_LBG[_KEPT], CONTACT_LB[6]], m),
                          ubg=np.tile(np.r_[CONTACT_UBG[_KEPT], CONTACT_UB[6]], m))
            self._built[key] = solver, bounds
        return self._built[key]

    # -- solving ----------------------------------------------------------------------------
    def solve(self, wrench: JointWrench, robot: Robot,
              warm_start: WarmStart | None = None) -> list[LinkResult]:
        """Every joint of one snake (wrench arrays (n, 3)) in one IPOPT call; with
        ``warm_start``, started from that handle's previous solution (see :class:`WarmStart`)."""
        warm_start = check_warm_start(warm_start)
        wrench = resolve_worst(wrench, robot, self.options)
        results, sc = self._prepare(wrench, robot)
        if sc.joints.size:
            key = (wrench.joints, tuple(int(j) for j in sc.joints))
            results.update((r.link, r) for r in self._results(self._stacked(sc, warm_start, key),
                                                              sc, wrench, robot))
        return [results[i + 1] for i in range(wrench.joints)]

    def solve_many(self, groups: Sequence[tuple[JointWrench, Robot]],
                   stack: int = STACK) -> list[list[LinkResult]]:
        """Every joint of many snakes. Each group is (wrench, robot) with wrench arrays (B n, 3):
        B snakes of ``robot.links`` = n joints, one after the other, prepared and reported in
        one vectorised pass; the result is, per group, its B n link results in that order
        (``link`` counts along the group: 1 .. B n).

        The joints of all groups go to IPOPT ``stack`` per call, whatever snake they belong to
        (the joints are decoupled, so a call may hold parts of several snakes). The last call is
        filled up with joints of the one before it, so that every call but a single short one
        has ``stack`` joints and one built program serves them all; overlapping joints keep
        their first answer. If a call fails, every snake with a joint in it is solved again as
        :meth:`solve` solves it (its joints in one call, then one by one if that fails), so that
        each failure is reported at the joint(s) where it is, as separate solves report it.
        Per joint, ``iterations`` and ``solver_status`` are those of the call that answered it.
        """
        if not isinstance(stack, (int, np.integer)) or isinstance(stack, bool) or stack < 1:
            raise ProblemError(f"must be a positive integer, got {stack!r}", key="stack")
        prepared = [self._prepare(w, robot) for w, robot in groups]
        # a global number for every snake: the rows of a group are sorted by joint
        first = np.cumsum([0] + [w.joints // robot.links for w, robot in groups])
        owner = np.concatenate([first[g] + sc.joints // robot.links
                                for g, ((_, sc), (_, robot)) in enumerate(zip(prepared, groups))]
                               + [np.zeros(0, dtype=int)])
        every = _Scaled.concat([sc for _, sc in prepared]) if groups else None
        J, parts, done, again = owner.size, [], 0, set()
        for start in [*range(0, J - stack, stack), max(J - stack, 0)] if J else []:
            solved = self._stacked(every.rows(slice(start, start + stack)), None, None, alone=False)
            if not solved.ok.all():
                again.update(owner[start:start + stack].tolist())
            parts.append(solved.rows(slice(done - start, None)))
            done = start + stack
        answers = _Solved.concat(parts) if parts else None
        out, offset = [], 0
        for g, ((results, sc), (w, robot)) in enumerate(zip(prepared, groups)):
            m = sc.joints.size
            if m:
                mine = answers.rows(slice(offset, offset + m))
                snake = sc.joints // robot.links
                for b in sorted(k - first[g] for k in again if first[g] <= k < first[g + 1]):
                    rows = slice(*np.searchsorted(snake, [b, b + 1]))
                    mine = mine.replace(rows, self._stacked(sc.rows(rows), None, None))
                results.update((r.link, r) for r in self._results(mine, sc, w, robot))
            offset += m
            out.append([results[i + 1] for i in range(w.joints)])
        return out

    def gradient(self, w: JointWrench, robot: Robot) -> tuple[float, np.ndarray, float]:
        """Payload of one joint (wrench arrays (3,)) and its derivatives from the NLP's
        parametric sensitivity ``lam_p`` (envelope theorem; CasADi's ``lam_p`` is minus the
        gradient of the optimal objective, here -s*, so ds*/dp = lam_p):
        (payload, dF*/d[F0, F1, M0, M1, x_{i-1}] (15,), dF*/dmu_f)."""
        one = w.expand(0)
        start = contact_state(one.F0, one.M0, robot.contact_radius, one.axis)
        sc = _scale(one, start, robot, np.array([0]))
        sol, stats = self._run(sc)
        if not stats["success"]:
            raise SolverError(f"IPOPT: {stats['return_status']}")
        s, f, lam, ro = sol["x"][NX - 1], sc.scale[0], sc.lever[0], robot.contact_radius
        dF_dp = sol["lam_p"] * f / (lam * (1.0 - s) ** 2)       # F* = f s / (lambda (1 - s))
        dW = np.r_[dF_dp[0:3] / f, dF_dp[3:6] / lam, dF_dp[6:9] / (f * ro), dF_dp[9:12] / (lam * ro),
                   dF_dp[14:17]]
        dmu = dF_dp[12] + dF_dp[13] * robot.ring_radius / ro  # p13 = mu_f r_c / r_o
        return float(sc.load(np.array([s]))[0]), dW, float(dmu)

    # -- the steps --------------------------------------------------------------------------
    def _prepare(self, wrench: JointWrench, robot: Robot) -> tuple[dict[int, LinkResult], _Scaled]:
        """The joints decided without IPOPT (by link: slips unloaded, beyond the payload's link,
        no unloaded wrench) and the others, scaled for it."""
        ro = robot.contact_radius
        start = contact_state(wrench.F0, wrench.M0, ro, wrench.axis)
        holds = slip_margins(start, robot, wrench.axis).holds()
        results: dict[int, LinkResult] = {}
        slipping = np.flatnonzero(~holds)
        if slipping.size:
            for r in link_results(slipping + 1, np.zeros(slipping.size), _take(start, slipping),
                                  robot, wrench.take(slipping), [SLIPS_UNLOADED] * slipping.size):
                results[r.link] = r
        unreached = holds & wrench.unreached()               # beyond the payload's link (§3.1)
        for i in np.flatnonzero(unreached):
            results[i + 1] = LinkResult(link=i + 1, status=UNBOUNDED,
                                        solver_status="beyond the payload's link: holds every load")
        empty = holds & ~unreached & wrench.homogeneous()
        for i in np.flatnonzero(empty):
            results[i + 1] = _homogeneous(wrench.joint(i), robot, i + 1)
        joints = np.flatnonzero(holds & ~empty & ~unreached)
        return results, _scale(wrench.take(joints), _take(start, joints), robot, joints)

    def _stacked(self, sc: _Scaled, warm_start: WarmStart | None,
                 key: tuple[int, tuple[int, ...]] | None, alone: bool = True) -> _Solved:
        """The rows of ``sc`` in one IPOPT call; if it fails and ``alone``, each row alone (the
        failure is then reported where it is). ``warm_start`` is read and updated under ``key``."""
        m = sc.joints.size
        warm = warm_start.solution if warm_start is not None and warm_start.key == key else None
        sol, stats = self._run(sc, warm)
        if warm_start is not None:
            warm_start.solves += 1
            warm_start.warm = bool(stats.get("warm"))
            warm_start.iterations = int(stats["iter_count"])
            if stats["success"]:
                warm_start.solution, warm_start.key = sol, key
        if stats["success"] or m == 1 or not alone:
            return _Solved.of(sol, stats, m)
        return _Solved.concat([_Solved.of(*self._run(sc.rows(slice(k, k + 1))), 1) for k in range(m)])

    def _run(self, sc: _Scaled, warm: dict[str, np.ndarray] | None = None
             ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """One IPOPT call on the rows of ``sc``: from ``warm`` (a previous solution of the same
        program) if given, and cold if that fails. ``stats["warm"]`` says which answered."""
        m = sc.joints.size
        if warm is not None:
            solver, bounds = self.program(m, warm=True)
            sol, stats = call(solver, x0=warm["x"], lam_x0=warm["lam_x"], lam_g0=warm["lam_g"], p=sc.p.ravel(),
                              **self._capped(bounds, sc))
            stats["warm"] = True
            if not stats["success"]:                 # a poor warm start: start cold instead
                warm = None
        if warm is None:
            solver, bounds = self.program(m)
            sol, stats = call(solver, x0=sc.x0.ravel(), p=sc.p.ravel(), **self._capped(bounds, sc))
            stats["warm"] = False
        self.last_stats = stats
        if self.stats_log is not None:
            self.stats_log.append(stats)
        return {k: np.asarray(v).ravel() for k, v in sol.items()}, stats

    def _capped(self, bounds: dict[str, np.ndarray], sc: _Scaled) -> dict[str, np.ndarray]:
        """The program's bounds with each joint's load variable capped at load_cap f_s."""
        ubx = bounds["ubx"].copy()
        ubx[NX - 1::NX] = sc.cap(self.options.load_cap)
        return {**bounds, "ubx": ubx}

    def _results(self, solved: _Solved, sc: _Scaled, wrench: JointWrench, robot: Robot
                 ) -> list[LinkResult]:
        x, joints = solved.x, sc.joints
        s = np.clip(x[:, NX - 1], 0.0, None)                   # IPOPT relaxes bounds by ~1e-8
        unbounded = solved.ok & (s >= sc.cap(self.options.load_cap) * (1 - 1e-9))
        out = [LinkResult(link=int(joints[k]) + 1, status=FAILED if not solved.ok[k] else UNBOUNDED,
                          solver_status=solved.status[k], iterations=int(solved.iterations[k]))
               for k in np.flatnonzero(~solved.ok | unbounded)]
        keep = solved.ok & ~unbounded
        if keep.any():
            FN, ft, Mt = _contact(x[keep], sc.p[keep])
            unscale = (sc.scale / (1.0 - s))[keep]                     # f_s + lambda F
            state = ContactState(
                normal_force=FN * unscale, friction_force=np.linalg.norm(ft, axis=1) * unscale,
                torsion=Mt * unscale * robot.contact_radius, normal=x[keep, 0:3],
                friction=ft * unscale[:, None])
            kept = np.flatnonzero(keep)
            out += link_results(joints[kept] + 1, sc.load(s)[kept], state, robot,
                                wrench.take(joints[kept]), [SOLVED] * kept.size,
                                solver_status=[solved.status[k] for k in kept],
                                iterations=[int(solved.iterations[k]) for k in kept])
        return out


def _homogeneous(w: JointWrench, robot: Robot, link: int) -> LinkResult:
    """A joint with no unloaded wrench: it holds all loads or none (see the module docstring)."""
    unit = contact_state(w.F1, w.M1, robot.contact_radius, w.axis)
    if bool(slip_margins(unit, robot, w.axis).holds()):
        return LinkResult(link=link, status=UNBOUNDED, solver_status="homogeneous: holds every load")
    return LinkResult(link=link, status=SOLVED, payload=0.0, F_N=0.0, F_f=0.0, M_t=0.0, residual=0.0,
                      binding=str(binding_constraint(unit, robot, w.axis, 1.0)),
                      solver_status="homogeneous: slips at any load")


def _scale(w: JointWrench, start: ContactState, robot: Robot, joints: np.ndarray) -> _Scaled:
    ro = robot.contact_radius
    f = w.scale(ro)
    lam = np.maximum(np.linalg.norm(w.F1, axis=-1), np.linalg.norm(w.M1, axis=-1) / ro)
    m = f.size
    p = np.c_[w.F0 / f[:, None], w.F1 / lam[:, None], w.M0 / (f[:, None] * ro), w.M1 / (lam[:, None] * ro),
              np.full(m, robot.friction), np.full(m, robot.torsion_friction / ro), w.axis]
    x0 = np.c_[start.normal, start.torsion / (f * ro), np.zeros(m)]
    return _Scaled(joints, f, lam, p, x0)


def _take(state: ContactState, idx: np.ndarray) -> ContactState:
    return ContactState(state.normal_force[idx], state.friction_force[idx], state.torsion[idx],
                        state.normal[idx], state.friction[idx])
