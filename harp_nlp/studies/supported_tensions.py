"""The tendon tensions co-optimised with the contact forces along the body (docs/model.md §3.2,
``optimize --contacts``): one CasADi/IPOPT program.

The unknowns are the tensions T (within their bounds and the budget), the payload F and, per load
direction d, every contact's force f_{d,c} (in its exact cone, under its cap). Joint i's wrench is
affine in all of them (docs/model.md §3, §3.2):

    W_i = sum_k T_k A_ik + G_i + F W1_{d,i} + sum_c A_{c,i} f_{d,c}.

The criterion is the one ``solve`` uses with contacts: a possible equilibrium at the payload (some
admissible forces exist with which every joint reached by a contact holds at F; optimistic), and
the first slip of the joints beyond every contact, which the forces do not reach (held at sample
fractions lambda F, lambda in 0, 1/2, 1, and more by constraint generation as in
:mod:`.optimize`). It maximises F, or with ``require_payload`` minimises the total (or the
largest) tension.

The program is deterministic: it starts from the better certified of two admissible points, the
unsupported optimum (:func:`.optimize.optimize_tensions` without the contacts, zero forces) and,
when the file's tensions are within the bounds, ``solve``'s supported answer at them. Every answer,
the starts included, is certified with the returned forces: projected into their cones and under
their caps, each joint's closed-form holding test must pass at the payload (at most 1e-6 below
it while maximising), and the joints beyond the contacts must first slip above it; the reported
per-link payloads are the closed-form first slips with the forces fixed (as ``solve``). IPOPT's
answer replaces the start only when its certified value is better, so the co-optimised payload is
never below the unsupported optimum nor below ``solve``'s supported payload at the file's tensions.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import casadi as ca
import numpy as np

from ..errors import ProblemError
from ..limits import MAX_SUPPORTED_OPTIMIZE
from ..model.constraints import JOINT_LBG, JOINT_UBG, joint_rows
from ..model.contact import contact_state
from ..model.problem import Problem
from ..options import Options
from ..solvers.closed_form import ClosedForm
from ..solvers.result import FAILED, Result
from ..solvers.supported import ContactForce, certify_load, contact_forces, lean, link_results, project
from .optimize import (AIM, CONSERVATIVE, MAX_ROUNDS, TensionOptimum, active_bounds, certify, optimize_tensions,
                       tension_basis, tension_head)

NJ = 4           #: unknowns per joint and sample: n (3), M_t (docs/model.md §6.1)


@dataclass
class SupportedTensionOptimum(TensionOptimum):
    """:class:`~.optimize.TensionOptimum` with contacts along the body: ``payload`` is the
    supported payload at ``tensions`` (certified with ``contact_forces``, one list per direction in
    the contacts' order); ``payload_unsupported`` is the closed form's at the same tensions without
    the contacts (conservative); ``unsupported_optimum`` the unsupported program's payload (or least
    total tension) and ``supported_at_file`` ``solve``'s supported payload at the file's tensions
    (None where it is not a start: outside the bounds, or a requirement)."""

    contact_forces: list[list[ContactForce]] | None = None
    payload_unsupported: float | None = None
    unsupported_optimum: float | None = None
    supported_at_file: float | None = None
    start: str = ""

    def to_dict(self) -> dict[str, Any]:
        d = super().to_dict()
        d["contact_forces"] = (None if self.contact_forces is None else
                               [[f.to_dict() for f in fs] for fs in self.contact_forces])
        return d


@dataclass
class _Candidate:
    """Tensions, forces (D, C, 3) and their certificate: per direction a Result (or None)."""

    T: np.ndarray
    forces: np.ndarray
    results: list[Result | None] = field(default_factory=list)
    slip: list[float] = field(default_factory=list)     # beyond joints' first slip over the load

    @property
    def certified(self) -> bool:
        return bool(self.results) and all(r is not None for r in self.results)

    @property
    def payload(self) -> float | None:
        pays = [r.payload for r in self.results if r is not None and r.payload is not None]
        return min(pays) if pays else None


def _certify(problem: Problem, U: np.ndarray, T: np.ndarray, forces: np.ndarray, load: float,
             require: bool, options: Options) -> _Candidate:
    """Certify tensions ``T`` and ``forces`` (D, C, 3) at ``load`` in every direction (module doc)."""
    from ..solvers.solve import problem_wrenches

    out = _Candidate(np.asarray(T, float), np.array(forces, float))
    contacts, maps, robot = problem.contacts, problem.contact_maps(), problem.carrier
    reach = max(c.link for c in contacts)
    for d, u in enumerate(U):
        bare = replace(problem.without_contacts().with_tensions(list(T)), load_direction=tuple(u))
        w = problem_wrenches(bare, options)
        f = project(forces[d], contacts)
        if require:                               # hold the requirement itself, leaning a hair harder
            leaned = lean(w, robot, maps, f, contacts, load)
            f, found = (f, None) if leaned is None else (leaned, load)
        else:
            found = certify_load(w, robot, maps, f, load)
        out.forces[d] = f
        if found is None:
            out.results.append(None)
            out.slip.append(np.nan)
            continue
        # the joints beyond every contact: their first slip from no load (the forces do not reach them)
        free = ClosedForm(options).solve(w, robot)[reach:]
        beyond = min((np.nan_to_num(l.limit, nan=0.0) for l in free), default=np.inf)
        out.slip.append(beyond / load if load > 0 else np.inf)
        if beyond < found:                                        # a joint beyond slips first
            out.results.append(None)
            continue
        res = Result(links=link_results(w, robot, maps, f, found, options), method="closed-form",
                     time_s=0.0, name=problem.name)
        out.results.append(res if res.status != FAILED else None)
    return out


def _program(basis: dict, problem: Problem, U: np.ndarray, S: float, fractions: list[float],
             start: _Candidate, load0: float, lo: float, hi: float, budget: float | None,
             aim: float | None, minimize: str, options: Options) -> tuple[np.ndarray, dict, int]:
    """Build and solve the co-optimisation: x = [T/S (K), F/S, (t), per direction and contact
    (f_n, f_1, f_2)/max_force, joint unknowns]. Returns x, IPOPT's stats and the contact count."""
    robot, contacts = problem.carrier, problem.contacts
    K, n = basis["A_F"].shape[:2]
    D, C = len(U), len(contacts)
    ro = robot.contact_radius
    reach = max(c.link for c in contacts)
    frames = np.array([c.tangents() for c in contacts])                       # (C, 3, 3) rows n, e1, e2
    caps = np.array([c.max_force for c in contacts])
    mu_e = (1 - CONSERVATIVE) * np.array([c.friction for c in contacts])
    unit = np.array([1.0, 1.0, 1.0, 1 / ro, 1 / ro, 1 / ro])[:, None]
    local = np.einsum("cnij,ckj->cnik", problem.contact_maps(), frames) * caps[:, None, None, None] * unit / S
    mu_f, mu_m = (1 - CONSERVATIVE) * robot.friction, (1 - CONSERVATIVE) * robot.torsion_friction / ro
    maximise = aim is None
    head = tension_head(K, S, lo, hi, budget, start.T, load0 / S, None if maximise else aim / S, minimize,
                        options.load_cap)
    T, F = head.T, head.F
    f = ca.SX.sym("f", 3 * C, D)
    samples = [(d, i, 1.0) for d in range(D) for i in range(reach)]
    samples += [(d, i, lam) for d in range(D) for i in range(reach, n) for lam in fractions]
    J = ca.SX.sym("J", NJ, len(samples))
    g = []
    for s, (d, i, lam) in enumerate(samples):
        Fi = ca.mtimes(ca.DM(basis["A_F"][:, i, :].T), T) + basis["G_F"][i] / S + lam * F * basis["F1"][d, i]
        Mi = (ca.mtimes(ca.DM(basis["A_M"][:, i, :].T), T) + basis["G_M"][i] / S
              + lam * F * basis["M1"][d, i]) / ro
        W = ca.vertcat(Fi, Mi)
        if i < reach:
            for c in range(C):
                W = W + ca.mtimes(ca.DM(local[c, i]), f[3 * c: 3 * c + 3, d])
        g += joint_rows(J[0:3, s], J[3, s], W[0:3], W[3:6], mu_f, mu_m, ca.DM(basis["axis"][i]))
    for d in range(D):
        for c in range(C):
            g.append(mu_e[c] ** 2 * f[3 * c, d] ** 2 - f[3 * c + 1, d] ** 2 - f[3 * c + 2, d] ** 2)
    g += head.g
    lbg = [np.tile(JOINT_LBG, len(samples)), np.zeros(C * D)] + head.lbg
    ubg = [np.tile(JOINT_UBG, len(samples)), np.full(C * D, np.inf)] + head.ubg
    x, x0, lbx, ubx = head.x, head.x0, head.lbx, head.ubx
    lf = np.column_stack([np.zeros(C), -mu_e, -mu_e]).ravel()
    x.append(ca.vec(f)), lbx.append(np.tile(lf, D)), ubx.append(np.tile(np.column_stack(
        [np.ones(C), mu_e, mu_e]).ravel(), D))
    x0.append((np.einsum("dcj,ckj->dck", start.forces, frames)
               / np.where(caps > 0, caps, 1.0)[None, :, None]).ravel())          # a cap of 0: no force
    x.append(ca.vec(J)), lbx.append(np.full(NJ * len(samples), -np.inf)), ubx.append(np.full(NJ * len(samples), np.inf))
    x0.append(_joint_guess(problem, U, start, load0 if maximise else aim, samples, S))
    solver = ca.nlpsol("harp_supported_tensions", "ipopt", {"x": ca.vertcat(*x), "f": head.objective,
                                                            "g": ca.vertcat(*g)}, options.ipopt())
    x0 = np.clip(np.concatenate(x0), np.concatenate(lbx), np.concatenate(ubx))
    sol = solver(x0=x0, lbx=np.concatenate(lbx), ubx=np.concatenate(ubx),
                 lbg=np.concatenate(lbg), ubg=np.concatenate(ubg))
    return np.asarray(sol["x"]).ravel(), solver.stats(), C


def _joint_guess(problem: Problem, U: np.ndarray, start: _Candidate, load: float,
                 samples: list[tuple[int, int, float]], S: float) -> np.ndarray:
    """Each sample's closed-form contact state (n, M_t) at the start, scaled."""
    from ..solvers.solve import problem_wrenches
    from ..solvers.supported import supported_wrench

    ro = problem.carrier.contact_radius
    out = []
    for d, i, lam in samples:
        bare = replace(problem.without_contacts().with_tensions(list(start.T)), load_direction=tuple(U[d]))
        w = supported_wrench(problem_wrenches(bare), problem.contact_maps(), start.forces[d]).take(np.array([i]))
        st = contact_state(*w.at(lam * load), ro, w.axis)
        nrm = np.where(np.isfinite(st.normal), st.normal, w.axis).ravel()
        out.append(np.r_[nrm, np.nan_to_num(st.torsion).ravel() / (S * ro)])
    return np.concatenate(out)


def optimize_supported(problem: Problem, tension_min: float = 0.0, tension_max: float | None = None,
                       budget: float | None = None, require_payload: float | None = None,
                       directions: Any = None, minimize: str = "total",
                       options: Options = Options()) -> SupportedTensionOptimum:
    """The tensions co-optimised with the contact forces of ``problem.contacts`` (module doc);
    the arguments are :func:`.optimize.optimize_tensions`'s."""
    if not problem.contacts:
        raise ProblemError("co-optimising with contacts needs a problem with contacts:", key="contacts")
    rows = 1 if directions is None else (len(list(directions)) if np.ndim(directions) == 2 else 1)
    size = problem.robot.links * len(problem.contacts) * rows
    if size > MAX_SUPPORTED_OPTIMIZE:
        raise ProblemError(f"{problem.robot.links} links x {len(problem.contacts)} contacts x {rows} directions "
                           f"is {size}, more than {MAX_SUPPORTED_OPTIMIZE}, the limit of one co-optimisation",
                           key="contacts")
    bare = problem.without_contacts()
    # the unsupported optimum: checks the arguments, and is the first admissible start (f = 0)
    plain = optimize_tensions(bare, tension_min, tension_max, budget, require_payload, directions,
                              minimize, options)
    U = np.asarray(plain.directions, float)
    D, C = len(U), len(problem.contacts)
    maximise = require_payload is None
    hi = np.inf if tension_max is None else float(tension_max)
    zero = np.zeros((D, C, 3))
    starts: list[tuple[str, _Candidate]] = []
    if plain.success:
        load = plain.payload if maximise else float(require_payload)
        if load is None:                          # unbounded without support: so with it
            return SupportedTensionOptimum(**_fields(plain), contact_forces=[contact_forces(z, problem.contacts)
                                                                              for z in zero],
                                           unsupported_optimum=None, start="unsupported optimum")
        starts.append(("unsupported optimum", _certify(problem, U, np.asarray(plain.tensions), zero, load,
                                                       not maximise, options)))
    T_file = np.asarray(problem.tensions, float)
    at_file = None
    if maximise and T_file.min() >= tension_min and T_file.max() <= hi and (budget is None or T_file.sum() <= budget):
        from ..solvers.supported import solve_supported

        per = [solve_supported(replace(problem, load_direction=tuple(u)), options=options) for u in U]
        if all(r.contact_forces is not None and r.payload is not None for r in per):
            at_file = min(r.payload for r in per)
            forces = np.array([[cf.force for cf in r.contact_forces] for r in per])
            starts.append(("file's tensions", _certify(problem, U, T_file, forces, at_file, False, options)))
    starts = [(k, s) for k, s in starts if s.certified]
    score = lambda c: _score(c, maximise, minimize)  # noqa: E731
    best_name, best = max(starts, key=lambda ks: score(ks[1])) if starts else ("", None)
    start = best or _Candidate(np.clip(T_file, tension_min, hi), zero)
    S = max(len(T_file) * hi if np.isfinite(hi) else 0.0, budget or 0.0, float(start.T.sum()), 1.0)
    basis = tension_basis(bare, U)
    load0 = (best.payload if best is not None and best.payload else 0.0) if maximise else float(require_payload)
    aim = None if maximise else float(require_payload) * (1 + AIM)
    fractions, iters, status, rounds, nlp_load = [0.0, 0.5, 1.0], 0, "not attempted", 0, None
    for rounds in range(1, MAX_ROUNDS + 1):
        x, st, _ = _program(basis, problem, U, S, fractions, start, load0, tension_min, hi, budget, aim,
                            minimize, options)
        iters += int(st["iter_count"])
        status = st["return_status"]
        if not st["success"]:
            break
        K = len(T_file)
        T = np.clip(x[:K] * S, tension_min, hi)
        off = K + 1 + (minimize == "max" and not maximise)
        frames = np.array([c.tangents() for c in problem.contacts])
        caps = np.array([c.max_force for c in problem.contacts])
        loc = x[off: off + 3 * C * D].reshape(D, C, 3) * caps[None, :, None]
        forces = np.einsum("dck,ckj->dcj", loc, frames)
        load = x[K] * S if maximise else float(require_payload)
        nlp_load = float(x[K] * S)
        cand = _certify(problem, U, T, forces, load, not maximise, options)
        short = [s for r, s in zip(cand.results, cand.slip) if r is None and np.isfinite(s) and s < 1]
        if cand.certified or not short:
            if cand.certified and (best is None or score(cand) > score(best)):
                best, best_name = cand, "IPOPT"
            break
        fractions = sorted(set(fractions) | {min(1.0, s + 1e-3 * (1 - s)) for s in short})
        start, load0 = replace(cand, forces=forces), load
    common = dict(objective=plain.objective, directions=U.tolist(), solver_status=status, iterations=iters,
                  extra={"rounds": rounds, "fractions": fractions, "require_payload": plain.required})
    info = dict(unsupported_optimum=plain.payload if maximise else plain.total_tension,
                supported_at_file=at_file, start=best_name)
    if best is None:
        return SupportedTensionOptimum(tensions=None, payload=None, nlp_payload=None, payloads=[None] * D,
                                       weakest_links=[None] * D, active=[], **common, **info)
    active = active_bounds(best.T, tension_min, hi, budget, 1e-6 * S)
    unsupported = [certify(bare, best.T, u, options).payload for u in U]
    return SupportedTensionOptimum(
        tensions=best.T.tolist(), payload=best.payload, nlp_payload=nlp_load, payloads=[r.payload for r in best.results], weakest_links=[r.weakest_link for r in best.results],
        active=active, total_tension=float(best.T.sum()), **common, **info,
        contact_forces=[contact_forces(fd, problem.contacts) for fd in best.forces],
        payload_unsupported=min((p for p in unsupported if p is not None), default=None))


def _score(c: _Candidate, maximise: bool, minimize: str) -> float:
    """Larger is better: the certified payload, or minus the total (or the largest) tension."""
    if maximise:
        return np.inf if c.payload is None else c.payload
    return -float(c.T.sum() if minimize == "total" else c.T.max())


def _fields(opt: TensionOptimum) -> dict[str, Any]:
    return {k: getattr(opt, k) for k in TensionOptimum.__dataclass_fields__}
