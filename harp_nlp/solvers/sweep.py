"""The paper's incremental sweep, faithfully, as the benchmark baseline (docs/model.md §6.3).

Per joint: F = 0, h, 2h, ... (h = 0.05 N); at each step solve the six equilibrium equations
(10)-(11) with the contact of eqs. (12)-(15) for z = (F_N, F_f, alpha, beta, gamma, M_t) by
Levenberg-Marquardt (scipy's ``least_squares(method="lm")``, MINPACK, the counterpart of
MATLAB's ``fsolve`` LM), in link i-1's frame, where the paper writes the normal. The first
guess is the previous step's solution; if LM does not converge with F_N > 0, it restarts from
random guesses (seeded) as the paper did. The payload is the last step before F_f <= mu_f F_N,
|M_t| <= mu_m F_N or the socket-side condition (alpha > 0, docs/model.md §4) fails.

It is slow by design: it is what the NLP and the closed form are measured against. It is exact
only to its step: the true payload lies in [payload, payload + h) up to LM's tolerance.

Bounded (our addition; the paper never met a joint that does not slip): beyond 100 N the step
grows to 1 % of the load, and the sweep stops at the load cap that every method uses
(``Options.load_cap`` times the joint's unloaded wrench), where the joint is *unbounded*. So a
joint costs at most 2,000 + 100 ln(cap / 100 N) LM solves (about 2,700, 2 s, at the shipped
tensions), and every joint of the shipped problems (all below 55 N) is the paper's sweep exactly.
"""
from __future__ import annotations

import math

import numpy as np

from ..model.contact import ContactState, contact_state
from ..options import Options
from .result import FAILED, SLIPS_UNLOADED, SOLVED, UNBOUNDED, LinkResult, link_results
from ..model.robot import Robot
from ..model.wrench import JointWrench
from .closed_form import resolve_worst


def contact_vectors(a: float, b: float, g: float) -> tuple[tuple, tuple]:
    """The paper's normal n(alpha, beta) and friction direction n_f = Rx(-b) Ry(a - pi/2)
    [0, -cos g, sin g] (eqs. 12-13), multiplied out, in link i-1's frame."""
    sa, ca, sb, cb, sg, cg = math.sin(a), math.cos(a), math.sin(b), math.cos(b), math.sin(g), math.cos(g)
    n = (sa, ca * sb, ca * cb)
    nf = (-ca * sg, -cb * cg + sb * sa * sg, sb * cg + cb * sa * sg)
    return n, nf


def contact_wrench(z: np.ndarray, contact_radius: float) -> tuple[np.ndarray, np.ndarray]:
    """(f_c, m_c) in link i-1's frame from z = (F_N, F_f, alpha, beta, gamma, M_t), eqs. (12)-(15)."""
    FN, Ff, a, b, g, Mt = z
    n, nf = contact_vectors(a, b, g)
    k = contact_radius * Ff
    cross = (n[1] * nf[2] - n[2] * nf[1], n[2] * nf[0] - n[0] * nf[2], n[0] * nf[1] - n[1] * nf[0])
    fc = np.array([FN * n[j] + Ff * nf[j] for j in range(3)])                 # eq. (14)
    mc = np.array([k * cross[j] + Mt * n[j] for j in range(3)])               # eq. (15)
    return fc, mc


class Sweep:
    """The sweep solver (``method="sweep"``); counts LM solves and restarts per joint."""

    method = "sweep"

    def __init__(self, options: Options = Options(), step: float = 0.05, seed: int = 0,
                 max_restarts: int = 200, fine_up_to: float = 100.0, growth: float = 0.01):
        from scipy.optimize import least_squares       # the one place scipy is needed

        self._lsq = least_squares
        self.options, self.step, self.seed = options, step, seed
        self.max_restarts, self.fine_up_to, self.growth = max_restarts, fine_up_to, growth

    def solve(self, wrench: JointWrench, robot: Robot) -> list[LinkResult]:
        rng = np.random.default_rng(self.seed)
        wrench = resolve_worst(wrench, robot, self.options)
        return [self._joint(wrench.joint(i), robot, i + 1, rng) for i in range(wrench.joints)]

    def _joint(self, w: JointWrench, robot: Robot, link: int, rng: np.random.Generator) -> LinkResult:
        ro, R = robot.contact_radius, w.frame
        scale = float(w.scale(ro))
        F0, F1, M0, M1 = (R.T @ v for v in (w.F0, w.F1, w.M0, w.M1))  # in link i-1's frame
        counts = {"lm_solves": 0, "restarts": 0}

        f0, f1, m0, m1 = F0 / scale, F1 / scale, M0 / (scale * ro), M1 / (scale * ro)

        def equations(z, load):
            fc, mc = contact_wrench(z, ro)
            return np.concatenate([f0 + load * f1 + fc / scale, m0 + load * m1 + mc / (scale * ro)])

        def solve_at(load, guess):
            for attempt in range(self.max_restarts + 1):
                if attempt:
                    counts["restarts"] += 1
                    guess = self._random_guess(rng, scale, load, robot)
                counts["lm_solves"] += 1
                sol = self._lsq(equations, guess, method="lm", args=(load,), xtol=1e-12, ftol=1e-12)
                if sol.success and np.max(np.abs(sol.fun)) < 1e-9 and sol.x[0] > 0:
                    return sol.x
            return None

        z = np.array([scale, 0.0, math.radians(80.0), 0.0, 0.0, 0.0])   # fixed first guess
        last_ok, last_z = None, None
        cap = self.options.load_cap * scale                 # the other methods' load cap
        load, last = 0.0, False
        beyond = bool(w.unreached())                        # the load does not reach it (§3.1):
        while not last:                                     # ... the cap itself is the last step
            last = load >= cap or beyond                    # one step at F = 0 decides it
            z = solve_at(load, z)
            if z is None:
                return LinkResult(link=link, status=FAILED, iterations=counts["lm_solves"],
                                  solver_status=f"LM did not converge at F = {load:g} N "
                                  f"after {self.max_restarts} restarts", extra=counts)
            FN, Ff, a, _, _, Mt = z
            if not (abs(Ff) <= robot.friction * FN and abs(Mt) <= robot.torsion_friction * FN
                    and math.sin(a) > 0):
                break
            last_ok, last_z = load, z
            load = min(cap, load + (self.step if load < self.fine_up_to else self.growth * load))  # 1 % past 100 N
        else:
            why = "beyond the payload's link: holds every load" if beyond else \
                f"no slip up to the load cap, {cap:.4g} N"
            return LinkResult(link=link, status=UNBOUNDED, iterations=counts["lm_solves"],
                              solver_status=f"sweep: {why}", extra=counts)
        info = dict(solver_status="sweep", iterations=[counts["lm_solves"]], extra=[dict(counts)])
        if last_ok is None:                              # slips at F = 0
            F, M = w.at(0.0)
            state = contact_state(F[None], M[None], ro, w.axis[None])
            return link_results([link], [0.0], state, robot, w.expand(0), [SLIPS_UNLOADED],
                                **{**info, "solver_status": ["sweep"]})[0]
        state = self._state(last_z, R, ro)
        return link_results([link], [last_ok], state, robot, w.expand(0), [SOLVED],
                            **{**info, "solver_status": ["sweep"]})[0]

    @staticmethod
    def _random_guess(rng, scale, load, robot):
        mag = scale + load
        return np.array([rng.uniform(0, 2 * mag), rng.uniform(0, mag), rng.uniform(-np.pi / 2, np.pi / 2),
                         rng.uniform(-np.pi, np.pi), rng.uniform(-np.pi, np.pi),
                         rng.uniform(-1, 1) * robot.torsion_friction * mag])

    @staticmethod
    def _state(z, R, ro) -> ContactState:
        FN, Ff, a, b, g, Mt = z
        n, nf = (np.array(v) for v in contact_vectors(a, b, g))
        return ContactState(np.array([FN]), np.array([abs(Ff)]), np.array([Mt]),
                            (R @ n)[None], (R @ (Ff * nf))[None])
