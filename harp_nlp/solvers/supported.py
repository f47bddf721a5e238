"""The payload with contacts along the body: one CasADi/IPOPT program for the whole snake
(docs/model.md §3.2).

A contact force f_c (world frame) reaches every joint i <= k_c through the linear map A_{c,i} of
:func:`harp_nlp.model.body_contacts.contact_maps`, so joint i's wrench is

    W_i(F, f) = W0_i + F W1_i + sum_c A_{c,i} f_c,

and the joints no longer decouple. The payload is the largest F for which forces f_c exist in
their exact cones and under their caps (0 <= f_c . n_c <= max_force_c,
|f_c - (f_c . n_c) n_c| <= mu_e f_c . n_c) such that every joint's contact holds (the
possible-equilibrium criterion; optimistic: the real forces depend on the tissue's stiffness and
on how the snake was placed). :func:`solve_supported` reports beside it ``payload_unsupported``,
the same problem without its contacts (conservative); f = 0 is admissible, so the payload is never
below it.

The program (:func:`supported_program`): the payload F/F_ref, 3 unknowns per contact (its normal
force and two tangential components in its own frame, each over max_force), and per joint reached
by a contact the 4 unknowns of the joint NLP (n, M_t; docs/model.md §6.1) with its 9 constraints,
each joint's wrench divided by its own size (the contact equations are homogeneous in the wrench).
It is built once per (joints in the program, contacts) and re-solved through its parameters. It
is deterministic: it starts from zero contact forces at the unsupported payload (feasible), with
the closed-form contact states there; there are no restarts. Joints beyond every contact do not
see the contact forces: their closed-form or NLP payloads (from the unsupported solve) bound F.

Every answer is certified: the returned forces are projected into their cones and under their
caps, and each joint's closed-form holding test (:func:`harp_nlp.model.contact.holds`) must pass
with them, at the answer or at most 1e-6 below it (:data:`BACK_OFF`). With the certified forces
held fixed, each joint's closed-form first slip above the certified load is its link's payload,
so the snake's payload (the least of them) is exact for those forces. A program that fails or an
answer that fails the test is reported as a failure, never as a number.

``require_payload`` F answers the inverse question with the same program: the least total normal
force over the contacts that lets the snake hold F, and the forces that attain it.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..model import _checks as check
from ..model.body_contacts import BodyContact
from ..model.contact import contact_state, holds
from ..model.problem import Problem
from ..model.wrench import JointWrench
from ..options import Options
from .result import FAILED, SLIPS_UNLOADED, SOLVED, LinkResult, Result
from .calls import SharedProgram, call

#: relative steps below an answer at which the closed-form test may certify it
BACK_OFF = (0.0, 1e-12, 1e-10, 1e-9, 1e-8, 1e-7, 1e-6)
NJ = 4                     #: unknowns per joint: n (3), M_t
NG = 9                     #: constraints per joint: the kept contact rows and F_N >= 0
FOUND, NONE_EXIST, NOT_FOUND = "found", "none exist", "failed"


@dataclass(frozen=True)
class ContactForce:
    """One contact's force (docs/model.md §3.2): ``force`` (world, N), ``normal_force`` f . n (N)
    and ``cone_utilisation`` |f_t| / (mu_e f . n) (0 where f . n = 0; inf where mu_e = 0 and
    f_t != 0, which a certified force never has)."""

    force: tuple[float, float, float]
    normal_force: float
    cone_utilisation: float

    def to_dict(self) -> dict[str, Any]:
        return {"force": list(self.force), "normal_force": self.normal_force,
                "cone_utilisation": self.cone_utilisation}


def contact_forces(forces: np.ndarray, contacts: tuple[BodyContact, ...]) -> list[ContactForce]:
    """:class:`ContactForce` records of the forces (C, 3), in the contacts' order."""
    out = []
    for f, c in zip(np.asarray(forces, dtype=float).reshape(-1, 3), contacts):
        n = np.asarray(c.normal)
        fn = float(f @ n)
        ft = float(np.linalg.norm(f - fn * n))
        use = 0.0 if fn <= 0 or ft == 0 else (ft / (c.friction * fn) if c.friction > 0 else math.inf)
        out.append(ContactForce(tuple(float(x) for x in f), fn, use))
    return out


@dataclass
class RequiredSupport:
    """The answer to ``require_payload``: the least total normal force (N) over the contacts that
    lets the snake hold ``load`` (N), and its forces; ``status`` ``found``, ``none exist`` (the load
    exceeds the supported payload) or ``failed`` (IPOPT found no certified forces)."""

    load: float
    status: str
    total: float | None = None
    forces: list[ContactForce] | None = None
    message: str = ""

    def to_dict(self) -> dict[str, Any]:
        return {"require_payload": self.load, "required_support": self.total,
                "required_support_status": self.status, "required_support_message": self.message,
                "required_support_forces": None if self.forces is None else [f.to_dict() for f in self.forces]}


def project(forces: np.ndarray, contacts: tuple[BodyContact, ...]) -> np.ndarray:
    """The forces (C, 3) moved into their cones and under their caps: f . n clipped to
    [0, max_force], the tangential part shortened to mu_e f . n."""
    out = np.array(forces, dtype=float).reshape(-1, 3)
    for k, c in enumerate(contacts):
        n = np.asarray(c.normal)
        fn = float(np.clip(out[k] @ n, 0.0, c.max_force))
        t = out[k] - (out[k] @ n) * n
        tn = float(np.linalg.norm(t))
        limit = c.friction * fn
        out[k] = fn * n + (t * (limit / tn) if tn > limit else t)
    return out


def supported_wrench(w: JointWrench, maps: np.ndarray, forces: np.ndarray) -> JointWrench:
    """The joint wrenches with the contact forces (C, 3) held fixed, added to F0, M0 (§3.2)."""
    if not len(forces):
        return w
    add = np.einsum("cnij,cj->ni", maps, np.asarray(forces, dtype=float))
    return JointWrench(w.F0 + add[:, :3], w.F1, w.M0 + add[:, 3:], w.M1, w.frame,
                       reference=w.reference, tendons=w.tendons)


def supported_program(m: int, C: int) -> tuple[Any, Any, Any, Any]:
    """The scaled whole-snake program of ``m`` joints and ``C`` contacts: (x, p, objective, g).

    x = [F/F_ref, per contact (f_n, f_1, f_2)/max_force, per joint (n, M_t/(d_i r_o))];
    p = per joint [W0_i/d_i, F_ref W1_i/d_i, the C maps A_{c,i} [n_c e1_c e2_c] max_force_c/d_i
    (moment rows / r_o), mu_f, mu_m/r_o, axis], then mu_e per contact, then the objective's
    weights (w_F, w_N): minimise -w_F F/F_ref + w_N sum f_n/max_force. g = each joint's kept
    contact rows and F_N >= 0 (:func:`~harp_nlp.model.constraints.joint_rows`), then each cone
    mu_e^2 f_n^2 - f_1^2 - f_2^2 >= 0.
    """
    import casadi as ca

    from ..model.constraints import joint_rows

    npj = 17 + 18 * C
    x = ca.SX.sym("x", 1 + 3 * C + NJ * m)
    p = ca.SX.sym("p", npj * m + C + 2)
    load, f = x[0], x[1:1 + 3 * C]
    g = []
    for i in range(m):
        xi = x[1 + 3 * C + NJ * i: 1 + 3 * C + NJ * (i + 1)]
        pi = p[npj * i: npj * (i + 1)]
        W = pi[0:6] + load * pi[6:12]
        for c in range(C):
            A = ca.reshape(pi[12 + 18 * c: 30 + 18 * c], 6, 3)
            W = W + ca.mtimes(A, f[3 * c: 3 * c + 3])
        tail = pi[12 + 18 * C:]
        g += joint_rows(xi[0:3], xi[3], W[0:3], W[3:6], tail[0], tail[1], tail[2:5])
    mu = p[npj * m: npj * m + C]
    for c in range(C):
        g.append(mu[c] ** 2 * f[3 * c] ** 2 - f[3 * c + 1] ** 2 - f[3 * c + 2] ** 2)
    wF, wN = p[npj * m + C], p[npj * m + C + 1]
    objective = -wF * load + wN * sum(f[3 * c] for c in range(C)) if C else -wF * load
    return x, p, objective, ca.vertcat(*g)


class SupportedNLP(SharedProgram):
    """The whole-snake program, built once per (joints, contacts) and re-solved."""

    def __init__(self, options: Options = Options()):
        self.options = options
        self._built: dict[tuple[int, int], Any] = {}
        self.last_stats: dict[str, Any] = {}


    def program(self, m: int, C: int):
        if (m, C) not in self._built:
            import casadi as ca

            from ..model.constraints import JOINT_LBG, JOINT_UBG

            x, p, f, g = supported_program(m, C)
            solver = ca.nlpsol(f"harp_supported_{m}_{C}", "ipopt", {"x": x, "p": p, "f": f, "g": g},
                               self.options.ipopt())
            lbg = np.r_[np.tile(JOINT_LBG, m), np.zeros(C)]
            ubg = np.r_[np.tile(JOINT_UBG, m), np.full(C, np.inf)]
            self._built[(m, C)] = solver, lbg, ubg
        return self._built[(m, C)]

    def run(self, p: np.ndarray, x0: np.ndarray, lbx: np.ndarray, ubx: np.ndarray, m: int, C: int
            ) -> tuple[np.ndarray, bool, str, int]:
        solver, lbg, ubg = self.program(m, C)
        sol, st = call(solver, x0=x0, p=p, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
        self.last_stats = st
        return np.asarray(sol["x"]).ravel(), bool(st["success"]), str(st["return_status"]), int(st["iter_count"])


@dataclass
class _Setup:
    """One problem in the program's scaled form."""

    joints: np.ndarray          # 0-based joints in the program (those a contact reaches)
    d: np.ndarray               # each joint's wrench size (N)
    F_ref: float                # the load's scale (N)
    load_cap: float             # the largest F/F_ref (unbounded beyond)
    rows: np.ndarray            # (m, 17 + 18 C)
    mu: np.ndarray              # (C,)
    caps: np.ndarray            # (C,)
    basis: np.ndarray           # (C, 3, 3): rows n, e1, e2

    def p(self, wF: float, wN: float) -> np.ndarray:
        return np.r_[self.rows.ravel(), self.mu, wF, wN]

    def bounds(self, lo: float, hi: float) -> tuple[np.ndarray, np.ndarray]:
        C, m = self.mu.size, self.joints.size
        lbx = np.r_[lo, np.column_stack([np.zeros(C), -self.mu, -self.mu]).ravel(), np.full(NJ * m, -np.inf)]
        ubx = np.r_[hi, np.column_stack([np.ones(C), self.mu, self.mu]).ravel(), np.full(NJ * m, np.inf)]
        return lbx, ubx

    def start(self, w: JointWrench, robot, load: float) -> np.ndarray:
        """Zero contact forces at ``load`` (N), each joint's closed-form contact state there."""
        sub = w.take(self.joints)
        F, M = sub.at(load)
        state = contact_state(F, M, robot.contact_radius, sub.axis)
        n = np.where(np.isfinite(state.normal), state.normal, sub.axis)
        Mt = np.nan_to_num(state.torsion) / (self.d * robot.contact_radius)
        return np.r_[load / self.F_ref, np.zeros(3 * self.mu.size), np.column_stack([n, Mt]).ravel()]

    def forces(self, x: np.ndarray) -> np.ndarray:
        """The world contact forces (C, 3) of a solution x."""
        C = self.mu.size
        local = x[1:1 + 3 * C].reshape(C, 3) * self.caps[:, None]
        return np.einsum("ck,ckj->cj", local, self.basis)


def _setup(w: JointWrench, robot, maps: np.ndarray, contacts: tuple[BodyContact, ...],
           joints: np.ndarray, F_u: float | None, options: Options) -> _Setup:
    ro = robot.contact_radius
    sub = w.take(joints)
    A = maps[:, joints]                                                    # (C, m, 6, 3)
    basis = np.array([c.tangents() for c in contacts])                     # (C, 3, 3)
    caps = np.array([c.max_force for c in contacts])
    unit = np.array([1.0, 1.0, 1.0, 1 / ro, 1 / ro, 1 / ro])[:, None]      # moment rows / r_o
    local = np.einsum("cmij,ckj->cmik", A, basis) * caps[:, None, None, None] * unit   # (C, m, 6, 3)
    fs = sub.scale(ro)
    lam = np.maximum(np.linalg.norm(sub.F1, axis=-1), np.linalg.norm(sub.M1, axis=-1) / ro)
    reach = np.abs(local).reshape(local.shape[0], local.shape[1], -1).max(axis=-1).sum(axis=0) \
        if len(contacts) else np.zeros(joints.size)
    ratio = fs / np.where(lam > 0, lam, np.inf)
    F_ref = F_u if F_u is not None and F_u > 0 else float(np.min(ratio)) if np.isfinite(ratio).any() else 1.0
    F_ref = F_ref if F_ref > 0 and np.isfinite(F_ref) else 1.0
    d = np.maximum.reduce([fs, lam * F_ref, reach])
    d = np.where(d > 0, d, 1.0)
    m = joints.size
    rows = np.c_[sub.F0 / d[:, None], sub.M0 / (d[:, None] * ro), F_ref * sub.F1 / d[:, None],
                 F_ref * sub.M1 / (d[:, None] * ro),
                 (local / d[None, :, None, None]).transpose(1, 0, 3, 2).reshape(m, -1),   # column-major 6x3
                 np.full(m, robot.friction), np.full(m, robot.torsion_friction / ro), sub.axis]
    finite = ratio[np.isfinite(ratio)]
    load_cap = options.load_cap * max(F_ref, float(finite.max()) if finite.size else F_ref) / F_ref
    return _Setup(joints, d, F_ref, load_cap, rows, np.array([c.friction for c in contacts]), caps, basis)


def holds_all(w: JointWrench, robot, maps: np.ndarray, forces: np.ndarray, load: float) -> bool:
    """Every joint's closed-form holding test at ``load`` with the contact forces held fixed."""
    return bool(holds(supported_wrench(w, maps, forces), robot, np.full(w.joints, load)).all())


def lean(w: JointWrench, robot, maps: np.ndarray, forces: np.ndarray, contacts: tuple[BodyContact, ...],
         load: float) -> np.ndarray | None:
    """The forces, at most 1e-6 harder (:data:`BACK_OFF`, projected), with which every joint holds
    ``load``: IPOPT stops on the slip margin. None if none of them does."""
    for b in BACK_OFF:
        trial = project(forces * (1.0 + b), contacts)
        if holds_all(w, robot, maps, trial, load):
            return trial
    return None


def certify_load(w, robot, maps, forces, load: float) -> float | None:
    """The largest load (1 - b), b in BACK_OFF, at which every joint holds with ``forces``."""
    for b in BACK_OFF:
        if holds_all(w, robot, maps, forces, load * (1.0 - b)):
            return load * (1.0 - b)
    return None


def link_results(w: JointWrench, robot, maps, forces, load: float, options: Options) -> list[LinkResult]:
    """Each joint's closed-form first slip above ``load`` with the forces held fixed: its link's
    payload (the joint holds from ``load`` up to it)."""
    from .closed_form import ClosedForm

    sw = supported_wrench(w, maps, forces)
    shifted = JointWrench(sw.F0 + load * sw.F1, sw.F1, sw.M0 + load * sw.M1, sw.M1, sw.frame,
                          reference=sw.reference, tendons=sw.tendons)
    out = ClosedForm(options).solve(shifted, robot)
    for r in out:
        if r.status == SLIPS_UNLOADED:            # only within the certification's back-off
            r.status = SOLVED
        if r.payload is not None:
            r.payload += load
        r.solver_status = "closed form, contact forces fixed"
    return out


def solve_supported(problem: Problem, method: str = "nlp", options: Options = Options(),
                    require_payload: float | None = None) -> Result:
    """The payload of a problem with ``contacts:`` (docs/model.md §3.2): the whole-snake program,
    certified, with ``payload_unsupported`` and ``contact_forces``; with ``require_payload``, also
    the least total normal force that holds it (:class:`RequiredSupport`).

    ``method`` solves the unsupported companion (and so the joints beyond every contact); the
    supported payload is always the CasADi/IPOPT program's, certified by the closed form.
    """
    from .solve import problem_wrenches, solve

    if require_payload is not None:
        require_payload = check.number(require_payload, "require_payload", nonnegative=True)
    start = time.perf_counter()
    bare = problem.without_contacts()
    unsupported = solve(bare, method, options)
    contacts = problem.contacts
    robot = problem.carrier
    w = problem_wrenches(bare, options)
    maps = problem.contact_maps()
    zero = np.zeros((len(contacts), 3))
    F_u = unsupported.payload

    def result(links: list[LinkResult], forces: np.ndarray | None, status_note: str = "") -> Result:
        out = replace(unsupported, links=links, time_s=time.perf_counter() - start)
        out.payload_unsupported = F_u
        out.contact_forces = None if forces is None else contact_forces(forces, contacts)
        out.contacts = contacts
        out.support_note = status_note
        return out

    reach = max(c.link for c in contacts)
    joints = np.arange(reach)                             # joints 1..k_max see a contact force
    beyond = unsupported.links[reach:]
    if unsupported.status == FAILED and any(l.status == FAILED for l in beyond):
        res = result(unsupported.links, None, "the unsupported solve failed beyond the contacts")
        res.required = _required(None, require_payload, None, None, None, None, options)
        return res
    if F_u is None and unsupported.status != FAILED:      # unbounded without support: so with it
        res = result(unsupported.links, zero)
        res.required = _required(None, require_payload, w, robot, maps, contacts, options, free=True)
        return res
    F_hi = min((l.limit for l in beyond), default=math.inf)
    nlp = SupportedNLP.shared(options)
    su = _setup(w, robot, maps, contacts, joints, F_u, options)
    load0 = F_u if F_u is not None else 0.0
    hi = min(su.load_cap, F_hi / su.F_ref)
    lbx, ubx = su.bounds(0.0, hi)
    x, ok, status, iters = nlp.run(su.p(1.0, 0.0), np.clip(su.start(w, robot, load0), lbx, ubx), lbx, ubx,
                                   joints.size, len(contacts))
    found, forces = None, zero
    if ok:
        forces = project(su.forces(x), contacts)
        found = certify_load(w, robot, maps, forces, float(x[0]) * su.F_ref)
    if F_u is not None and (found is None or found < F_u):
        # the start (no contact force at the unsupported payload) is admissible and certified by
        # the unsupported solve: IPOPT's answer, if lower or uncertified, does not replace it
        found, forces = (F_u, zero) if ok else (None, forces)
    if found is None:
        links = [LinkResult(link=i + 1, status=FAILED, solver_status=f"whole-snake program: {status}",
                            iterations=iters) for i in range(w.joints)]
        res = result(links, None, "the whole-snake program found no certified contact forces")
    elif found == 0.0 and F_u == 0.0:
        res = result(unsupported.links, zero)            # a joint slips unloaded whatever the support
    else:
        res = result(link_results(w, robot, maps, forces, found, options), forces)
    for l in res.links:
        l.iterations = iters
    res.required = (None if require_payload is None else
                    _required(res, require_payload, w, robot, maps, contacts, options, su=su, nlp=nlp))
    res.time_s = time.perf_counter() - start
    return res


def _required(res: Result | None, load: float | None, w, robot, maps, contacts, options: Options,
              free: bool = False, su: _Setup | None = None, nlp: SupportedNLP | None = None
              ) -> RequiredSupport | None:
    """The least total normal force that holds ``load`` (docs/model.md §3.2)."""
    if load is None:
        return None
    if w is None:
        return RequiredSupport(load, NOT_FOUND, message="the unsupported solve failed")
    zero = np.zeros((len(contacts), 3))
    if free or holds_all(w, robot, maps, zero, load):
        return RequiredSupport(load, FOUND, 0.0, contact_forces(zero, contacts),
                               "the snake holds the load without support")
    if res.status == FAILED:
        return RequiredSupport(load, NOT_FOUND, message="the supported payload is unknown (the program failed)")
    if res.bounded and load > res.payload * (1 + 1e-9):
        return RequiredSupport(load, NONE_EXIST, message=f"no admissible forces: the load exceeds the "
                               f"supported payload, {res.payload:.6g} N")
    level = load / su.F_ref
    lbx, ubx = su.bounds(level, level)
    x, ok, status, _ = nlp.run(su.p(0.0, 1.0), np.clip(su.start(w, robot, load), lbx, ubx), lbx, ubx,
                               su.joints.size, len(contacts))
    trial = lean(w, robot, maps, project(su.forces(x), contacts), contacts, load) if ok else None
    if trial is not None:
        records = contact_forces(trial, contacts)
        return RequiredSupport(load, FOUND, float(sum(r.normal_force for r in records)), records)
    return RequiredSupport(load, NOT_FOUND, message=f"IPOPT found no certified forces ({status})")
