"""Payload of a joint as one nonlinear program, solved by IPOPT through CasADi (MODEL.md §6.1).

For joint i, with the affine wrench F_i = F0 + F F1, M_i = M0 + F M1 (MODEL.md §3):

    maximise  F
    over      n, f_t in R^3,  F_N, M_t, F
    s.t.      F0 + F F1 + F_N n + f_t = 0                 force equilibrium, eqs. (10), (14)
              M0 + F M1 + r_o n x f_t + M_t n = 0         moment equilibrium, eqs. (11), (15)
              |n|^2 = 1,  n . f_t = 0                    unit normal, tangential friction
              |f_t|^2 <= mu_f^2 F_N^2                     Coulomb cone, F_f <= mu_f F_N
              -mu_m F_N <= M_t <= mu_m F_N                torsional friction, eq. (16)
              n . x_{i-1} >= 0                           contact on the socket side (lift-off)
              F_N >= 0,  0 <= F <= load_cap * scale

The variables are singularity free (no angle chart; MODEL.md §4) and scaled: forces by the
joint's wrench scale f_s, lengths by r_o. The contact equations are positively homogeneous in
(wrench, contact forces), so dividing everything by 1 + F/f_s turns the wrench into the convex
combination (1 - s) W0 + s W1 of the unloaded and the unit-load wrench, s = F/(F + f_s) in
[0, 1): every variable stays of order one however large the load, and "unbounded" is s
reaching the cap. The program is built once, with the wrench, mu_f, mu_m and the socket axis
as its parameter vector, and re-solved for every joint, shape and tension. The initial guess
is the closed-form contact state at F = 0 (MODEL.md §4), fixed and deterministic; there are no
restarts. A joint that slips already at F = 0 has payload 0 and
is not handed to IPOPT.

The program maximises F over the feasible loads; the payload is defined by the first slip
(MODEL.md §5). The two agree when the feasible loads form one interval [0, F*], which the
tests check against an independent bisection on every shipped and on random problems.
"""
from __future__ import annotations

import functools
import math

import casadi as ca
import numpy as np

from .contact import ContactState, contact_state, slip_margins
from .options import Options
from .result import FAILED, SLIPS_UNLOADED, SOLVED, UNBOUNDED, LinkResult, link_result
from .robot import Robot
from .wrench import JointWrench

N_EQUALITIES = 8
N_INEQUALITIES = 4


def payload_program() -> tuple[ca.SX, ca.SX, ca.SX, ca.SX]:
    """The scaled per-joint NLP: (x, p, objective, constraints g).

    x = [n (3), f_t (3), F_N, M_t, s], contact forces divided by f_s (1 + F/f_s) and moments
    also by r_o, s = F/(F + f_s); p = [F0/f_s, F1, M0/(f_s r_o), M1/r_o, mu_f, mu_m/r_o, axis];
    g = [8 equalities (= 0), 4 inequalities (>= 0)]; the objective is -s.
    """
    x = ca.SX.sym("x", 9)
    n, ft, FN, Mt, s = x[0:3], x[3:6], x[6], x[7], x[8]
    p = ca.SX.sym("p", 17)
    F0, F1, M0, M1 = p[0:3], p[3:6], p[6:9], p[9:12]
    mu_f, mu_m, axis = p[12], p[13], p[14:17]
    g = ca.vertcat(
        (1 - s) * F0 + s * F1 + FN * n + ft,
        (1 - s) * M0 + s * M1 + ca.cross(n, ft) + Mt * n,
        ca.dot(n, n) - 1,
        ca.dot(n, ft),
        mu_f**2 * FN**2 - ca.dot(ft, ft),
        mu_m * FN - Mt,
        mu_m * FN + Mt,
        ca.dot(n, axis),
    )
    return x, p, -s, g


class PayloadNLP:
    """The payload NLP, built once and re-solved (:meth:`shared` gives one per options)."""

    method = "nlp"

    def __init__(self, options: Options = Options()):
        self.options = options
        x, p, f, g = payload_program()
        self.solver = ca.nlpsol("harp_payload", "ipopt", {"x": x, "p": p, "f": f, "g": g},
                                options.ipopt())
        self._lbg = np.zeros(N_EQUALITIES + N_INEQUALITIES)
        self._ubg = np.r_[np.zeros(N_EQUALITIES), np.full(N_INEQUALITIES, np.inf)]

    @classmethod
    @functools.cache
    def shared(cls, options: Options = Options()) -> "PayloadNLP":
        """The process-wide solver for ``options``: repeated solves reuse one built Function."""
        return cls(options)

    def solve(self, wrench: JointWrench, robot: Robot) -> list[LinkResult]:
        """Every joint of one snake (wrench arrays (n, 3)), one IPOPT call per joint."""
        return [self.solve_joint(wrench.joint(i), robot, link=i + 1) for i in range(wrench.joints)]

    def solve_joint(self, w: JointWrench, robot: Robot, link: int = 1) -> LinkResult:
        """The payload of one joint (wrench arrays (3,))."""
        ro = robot.contact_radius
        scale = float(w.scale(ro))
        start = contact_state(w.F0, w.M0, ro, w.axis)
        if not bool(slip_margins(start, robot, w.axis).holds()):
            return link_result(link, 0.0, start, robot, w, status=SLIPS_UNLOADED)

        p = np.r_[w.F0 / scale, w.F1, w.M0 / (scale * ro), w.M1 / ro,
                  robot.friction, robot.torsion_friction / ro, w.axis]
        x0 = np.r_[start.normal, start.friction / scale, start.normal_force / scale,
                   start.torsion / (scale * ro), 0.0]
        cap = self.options.load_cap
        s_cap = cap / (1.0 + cap)
        lbx = np.r_[np.full(6, -np.inf), 0.0, -np.inf, 0.0]
        ubx = np.r_[np.full(8, np.inf), s_cap]
        sol = self.solver(x0=x0, p=p, lbx=lbx, ubx=ubx, lbg=self._lbg, ubg=self._ubg)
        stats = self.solver.stats()
        info = {"solver_status": stats["return_status"], "iterations": int(stats["iter_count"])}
        if not stats["success"]:
            return LinkResult(link=link, status=FAILED, **info)
        xs = np.asarray(sol["x"]).ravel()
        s = xs[8]
        if s >= s_cap * (1 - 1e-9):
            return LinkResult(link=link, status=UNBOUNDED, **info)
        unscale = scale / (1.0 - s)                       # f_s (1 + F/f_s)
        state = ContactState(normal_force=np.float64(xs[6] * unscale),
                             friction_force=np.float64(np.linalg.norm(xs[3:6]) * unscale),
                             torsion=np.float64(xs[7] * unscale * ro),
                             normal=xs[0:3], friction=xs[3:6] * unscale)
        return link_result(link, scale * s / (1.0 - s), state, robot, w, status=SOLVED, **info)
