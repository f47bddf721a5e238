"""Payload of every joint as a nonlinear program, solved by IPOPT through CasADi (MODEL.md §6.1).

For joint i, with the affine wrench F_i = F0 + F F1, M_i = M0 + F M1 (MODEL.md §3):

    maximise  F
    over      n, f_t in R^3,  F_N, M_t, F
    s.t.      F0 + F F1 + F_N n + f_t = 0                 force equilibrium, eqs. (10), (14)
              M0 + F M1 + r_o n x f_t + M_t n = 0         moment equilibrium, eqs. (11), (15)
              |n|^2 = 1,  n . f_t = 0                    unit normal, tangential friction
              |f_t|^2 <= mu_f^2 F_N^2                     Coulomb cone, F_f <= mu_f F_N
              -mu_m F_N <= M_t <= mu_m F_N                torsional friction, eq. (16)
              n . x_{i-1} >= 0                           contact on the socket side (lift-off)
              F_N >= 0,  0 <= F <= load_cap * f_s

The variables are singularity free (no angle chart; MODEL.md §4) and scaled: forces by the
joint's wrench scale f_s, lengths by r_o. The contact equations are positively homogeneous in
(wrench, contact forces), so dividing everything by 1 + F/f_s turns the wrench into the convex
combination (1 - s) W0 + s W1 of the unloaded and the unit-load wrench, s = F/(F + f_s) in
[0, 1): every variable stays of order one however large the load, and "unbounded" is s
reaching the cap.

The joints are decoupled, so one IPOPT call solves all of a snake's joints at once: the
per-joint program is mapped over the joints and the objective is the sum of their s_i, whose
maximum is every joint's maximum. It is built once per joint count, with the wrenches, mu_f,
mu_m and the socket axes as its parameter vector, and re-solved for every shape and tension.
The initial guess is the closed-form contact state at F = 0 (MODEL.md §4), fixed and
deterministic; there are no restarts. ``warm_start=True`` starts instead from the previous
solution (primal and dual) of the same size, for a sequence of nearby problems. If the stacked
solve fails, each joint is solved alone so that the failure is reported where it is.

A joint that slips already at F = 0 has payload 0 and is not handed to IPOPT. Nor is a joint
whose unloaded wrench vanishes (no tension, no weight): its contact problem is homogeneous in
F, so it holds every load or none, as the closed-form contact state of the unit-load wrench
says (payload 0, or unbounded). The program
maximises F over the feasible loads; the payload is defined by the first slip (MODEL.md §5).
The two agree when the feasible loads form one interval [0, F*], which the tests check
against an independent bisection on every shipped and on random problems.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from ..model.constraints import CONTACT_LB, CONTACT_LBG, CONTACT_UB, CONTACT_UBG, contact_constraints
from ..model.contact import ContactState, binding_constraint, contact_state, slip_margins
from ..errors import SolverError
from ..options import Options
from .result import FAILED, SLIPS_UNLOADED, SOLVED, UNBOUNDED, LinkResult, link_results
from ..model.robot import Robot
from ..model.wrench import JointWrench

NX, NP = 9, 17                     # variables and parameters per joint
_WARM = {"ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-6,
         "ipopt.warm_start_bound_push": 1e-9, "ipopt.warm_start_slack_bound_push": 1e-9,
         "ipopt.warm_start_mult_bound_push": 1e-9}


def payload_program() -> tuple[ca.SX, ca.SX, ca.SX, ca.SX]:
    """The scaled per-joint NLP: (x, p, objective, constraints g).

    x = [n (3), f_t (3), F_N, M_t, s], contact forces divided by f_s (1 + F/f_s) and moments
    also by r_o, s = F/(F + f_s); p = [F0/f_s, F1, M0/(f_s r_o), M1/r_o, mu_f, mu_m/r_o, axis];
    g = [8 equalities (= 0), 4 inequalities (>= 0)]; the objective is -s.
    """
    x = ca.SX.sym("x", NX)
    s = x[8]
    p = ca.SX.sym("p", NP)
    F0, F1, M0, M1 = p[0:3], p[3:6], p[6:9], p[9:12]
    g = contact_constraints(x[0:8], (1 - s) * F0 + s * F1, (1 - s) * M0 + s * M1,
                            p[12], p[13], p[14:17])
    return x, p, -s, g




@dataclass
class _Scaled:
    """The joints handed to IPOPT, in the program's scaled form."""

    joints: np.ndarray        # 0-based indices
    scale: np.ndarray         # f_s per joint, N
    p: np.ndarray             # (m, NP)
    x0: np.ndarray            # (m, NX)


class PayloadNLP:
    """The payload NLP, built once per joint count and re-solved.

    :meth:`shared` gives the process-wide instance for given options, so that repeated solves
    reuse the built CasADi Functions.
    """

    method = "nlp"
    _instances: dict[Options, "PayloadNLP"] = {}

    def __init__(self, options: Options = Options()):
        self.options = options
        self._built: dict[tuple[int, bool], ca.Function] = {}
        self._last: dict[int, dict[str, Any]] = {}
        self.last_stats: dict[str, Any] = {}

    @classmethod
    def shared(cls, options: Options = Options()) -> "PayloadNLP":
        """The process-wide solver for ``options``."""
        if options not in cls._instances:
            cls._instances[options] = cls(options)
        return cls._instances[options]

    # -- building ---------------------------------------------------------------------------
    def program(self, m: int, warm: bool = False) -> ca.Function:
        """The IPOPT solver of ``m`` stacked joints (built on first use, then cached)."""
        key = (m, warm)
        if key not in self._built:
            x, p, f, g = payload_program()
            joint = ca.Function("joint", [x, p], [f, g])
            X, P = ca.SX.sym("X", NX, m), ca.SX.sym("P", NP, m)
            F, G = joint.map(m)(X, P)
            opts = {**self.options.ipopt(), **(_WARM if warm else {})}
            self._built[key] = ca.nlpsol(f"harp_payload_{m}", "ipopt",
                                         {"x": ca.vec(X), "p": ca.vec(P), "f": ca.sum2(F),
                                          "g": ca.vec(G)}, opts)
        return self._built[key]

    # -- solving ----------------------------------------------------------------------------
    def solve(self, wrench: JointWrench, robot: Robot, warm_start: bool = False) -> list[LinkResult]:
        """Every joint of one snake (wrench arrays (n, 3)) in one IPOPT call."""
        ro = robot.contact_radius
        start = contact_state(wrench.F0, wrench.M0, ro, wrench.axis)
        holds = slip_margins(start, robot, wrench.axis).holds()
        results: dict[int, LinkResult] = {}
        slipping = np.flatnonzero(~holds)
        if slipping.size:
            for r in link_results(slipping + 1, np.zeros(slipping.size), _take(start, slipping),
                                  robot, wrench.take(slipping), [SLIPS_UNLOADED] * slipping.size):
                results[r.link] = r
        empty = holds & wrench.homogeneous()
        for i in np.flatnonzero(empty):
            results[i + 1] = _homogeneous(wrench.joint(i), robot, i + 1)
        joints = np.flatnonzero(holds & ~empty)
        if joints.size:
            scaled = _scale(wrench.take(joints), _take(start, joints), robot, joints)
            sol, stats = self._run(scaled, warm_start)
            if stats["success"] or joints.size == 1:
                done = self._results(sol, stats, scaled, wrench, robot)
            else:                                   # find the joint(s) that fail, one by one
                done = []
                for k in range(joints.size):
                    one = _Scaled(joints[k:k + 1], scaled.scale[k:k + 1], scaled.p[k:k + 1],
                                  scaled.x0[k:k + 1])
                    done += self._results(*self._run(one, False), one, wrench, robot)
            results.update((r.link, r) for r in done)
        return [results[i + 1] for i in range(wrench.joints)]

    def solve_joint(self, w: JointWrench, robot: Robot, link: int = 1) -> LinkResult:
        """The payload of one joint (wrench arrays (3,))."""
        r = self.solve(w.expand(0), robot)[0]
        r.link = link
        return r

    def gradient(self, w: JointWrench, robot: Robot) -> tuple[float, np.ndarray, float]:
        """Payload of one joint (wrench arrays (3,)) and its derivatives from the NLP's
        parametric sensitivity ``lam_p`` (envelope theorem; CasADi's ``lam_p`` is minus the
        gradient of the optimal objective, here -s*, so ds*/dp = lam_p):
        (payload, dF*/d[F0, F1, M0, M1, x_{i-1}] (15,), dF*/dmu_f)."""
        one = w.expand(0)
        start = contact_state(one.F0, one.M0, robot.contact_radius, one.axis)
        sc = _scale(one, start, robot, np.array([0]))
        sol, stats = self._run(sc, False)
        if not stats["success"]:
            raise SolverError(f"IPOPT: {stats['return_status']}")
        s, f, ro = sol["x"][8], sc.scale[0], robot.contact_radius
        dF_dp = sol["lam_p"] * f / (1.0 - s) ** 2              # F* = f s/(1 - s)
        dW = np.r_[dF_dp[0:3] / f, dF_dp[3:6], dF_dp[6:9] / (f * ro), dF_dp[9:12] / ro, dF_dp[14:17]]
        dmu = dF_dp[12] + dF_dp[13] * robot.ring_radius / ro  # p13 = mu_f r_c / r_o
        return float(f * s / (1.0 - s)), dW, float(dmu)

    def _run(self, sc: _Scaled, warm_start: bool) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        m = sc.joints.size
        cap = self.options.load_cap / (1.0 + self.options.load_cap)
        args = dict(p=sc.p.ravel(), lbx=np.tile(np.r_[CONTACT_LB, 0.0], m),
                    ubx=np.tile(np.r_[CONTACT_UB, cap], m), lbg=np.tile(CONTACT_LBG, m),
                    ubg=np.tile(CONTACT_UBG, m))
        last = self._last.get(m) if warm_start else None
        if last is not None:
            solver = self.program(m, warm=True)
            sol = solver(x0=last["x"], lam_x0=last["lam_x"], lam_g0=last["lam_g"], **args)
            stats = dict(solver.stats())
            if not stats["success"]:                 # a poor warm start: start cold instead
                last = None
        if last is None:
            solver = self.program(m)
            sol = solver(x0=sc.x0.ravel(), **args)
            stats = dict(solver.stats())
        sol = {k: np.asarray(v).ravel() for k, v in sol.items()}
        if stats["success"]:
            self._last[m] = sol
        self.last_stats = stats
        return sol, stats

    def _results(self, sol: dict[str, np.ndarray], stats: dict[str, Any], sc: _Scaled,
                 wrench: JointWrench, robot: Robot) -> list[LinkResult]:
        m = sc.joints.size
        info = {"solver_status": [stats["return_status"]] * m,
                "iterations": [int(stats["iter_count"])] * m}
        if not stats["success"]:
            return [LinkResult(link=int(j) + 1, status=FAILED, solver_status=stats["return_status"],
                               iterations=int(stats["iter_count"])) for j in sc.joints]
        x = sol["x"].reshape(m, NX)
        s = np.clip(x[:, 8], 0.0, None)                        # IPOPT relaxes bounds by ~1e-8
        cap = self.options.load_cap / (1.0 + self.options.load_cap)
        unbounded = s >= cap * (1 - 1e-9)
        out = [LinkResult(link=int(j) + 1, status=UNBOUNDED, solver_status=stats["return_status"],
                          iterations=int(stats["iter_count"])) for j in sc.joints[unbounded]]
        keep = ~unbounded
        if keep.any():
            xs, unscale = x[keep], (sc.scale / (1.0 - s))[keep]      # f_s (1 + F/f_s)
            state = ContactState(
                normal_force=xs[:, 6] * unscale,
                friction_force=np.linalg.norm(xs[:, 3:6], axis=1) * unscale,
                torsion=xs[:, 7] * unscale * robot.contact_radius,
                normal=xs[:, 0:3], friction=xs[:, 3:6] * unscale[:, None])
            joints = sc.joints[keep]
            out += link_results(joints + 1, (sc.scale * s / (1.0 - s))[keep], state, robot,
                                wrench.take(joints), [SOLVED] * joints.size,
                                **{k: [v[0]] * joints.size for k, v in info.items()})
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
    m = f.size
    p = np.c_[w.F0 / f[:, None], w.F1, w.M0 / (f[:, None] * ro), w.M1 / ro,
              np.full(m, robot.friction), np.full(m, robot.torsion_friction / ro), w.axis]
    x0 = np.c_[start.normal, start.friction / f[:, None], start.normal_force / f,
               start.torsion / (f * ro), np.zeros(m)]
    return _Scaled(joints, f, p, x0)


def _take(state: ContactState, idx: np.ndarray) -> ContactState:
    return ContactState(state.normal_force[idx], state.friction_force[idx], state.torsion[idx],
                        state.normal[idx], state.friction[idx])
