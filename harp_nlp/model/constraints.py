"""The contact of a joint as CasADi constraints: the one statement of them in the package.

Eqs. (10)-(16) (docs/model.md §4) on the singularity-free contact variables
c = [n (3), f_t (3), F_N, M_t], for any CasADi type (SX or MX): the payload NLP
(:mod:`harp_nlp.solvers.nlp`), the tension optimiser (:mod:`harp_nlp.studies.optimize`) and the
planners' hold constraints all build on :func:`contact_constraints` and the bounds below.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

N_EQUALITIES, N_INEQUALITIES = 8, 4


def contact_constraints(c, F, M, mu_f, mu_m, axis):
    """The contact of docs/model.md §4 as NLP constraints, for contact variables c = [n, f_t, F_N, M_t]
    (8) balancing the wrench (F, M), all in units where r_o = 1: 8 equalities (= 0) then
    4 inequalities (>= 0): Coulomb cone, torsion both ways, socket side."""
    n, ft, FN, Mt = c[0:3], c[3:6], c[6], c[7]
    return ca.vertcat(
        F + FN * n + ft,                                  # force equilibrium, eqs. (10), (14)
        M + ca.cross(n, ft) + Mt * n,                     # moment equilibrium, eqs. (11), (15)
        ca.dot(n, n) - 1,
        ca.dot(n, ft),
        mu_f**2 * FN**2 - ca.dot(ft, ft),                 # F_f <= mu_f F_N
        mu_m * FN - Mt,                                   # |M_t| <= mu_m F_N, eq. (16)
        mu_m * FN + Mt,
        ca.dot(n, axis),                                  # n . x_{i-1} >= 0 (lift-off)
    )


#: Bounds of the variables of one contact: [n, f_t, F_N, M_t]
CONTACT_LB = np.r_[np.full(6, -np.inf), 0.0, -np.inf]
CONTACT_UB = np.full(8, np.inf)
#: Bounds of the constraints of one contact
CONTACT_LBG = np.zeros(N_EQUALITIES + N_INEQUALITIES)
CONTACT_UBG = np.r_[np.zeros(N_EQUALITIES), np.full(N_INEQUALITIES, np.inf)]

#: The rows of :func:`contact_constraints` kept once force equilibrium (rows 0-2) and
#: n . f_t = 0 (row 7, implied by |n| = 1) are solved in closed form
KEPT_ROWS = [3, 4, 5, 6, 8, 9, 10, 11]
#: Bounds of :func:`joint_rows`: the kept rows, then F_N >= 0
JOINT_LBG = np.r_[CONTACT_LBG[KEPT_ROWS], 0.0]
JOINT_UBG = np.r_[CONTACT_UBG[KEPT_ROWS], np.inf]


def joint_rows(n, Mt, F, M, mu_f, mu_m, axis) -> list:
    """One joint's contact as the rows IPOPT sees, for the unknowns n (3) and M_t balancing the
    wrench (F, M) (units where r_o = 1): f_t = -(F + F_N n) and F_N = -n . F solved in closed
    form, then the kept rows of :func:`contact_constraints` and F_N (docs/model.md §6.1)."""
    FN = -ca.dot(n, F)
    g = contact_constraints(ca.vertcat(n, -(F + FN * n), FN, Mt), F, M, mu_f, mu_m, axis)
    return [g[k] for k in KEPT_ROWS] + [FN]
