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

With ``require_payload`` F, the program aims at F (1 + ``AIM``), a small relative margin over
the solver's tolerances, and a success is a closed-form payload >= F in every direction. Where
the rounds still leave it short, the tensions are raised along themselves (T -> c T, c > 1, up to
``tension_max`` and ``budget``) until the closed form certifies F; otherwise the answer is a
failure that says how short it is. A requirement above :func:`payload_bound` (what any tensions
within the bounds can hold) is refused before the program is built.

A whole HARP (``robot.inner``, docs/model.md §9) is optimised in its single-snake states, where
the carrier is one snake (:meth:`~.problem.Problem.single_snake`): ``locked: outer`` optimises
the outer tensions with the inner links' weights on the outer snake, ``locked: inner`` the
central cable's tension ``inner_tension`` (one variable) with the outer links' weights on the
inner snake. ``locked: both`` co-optimises the outer tensions, the central cable's and every
joint's share of the load in one program (:func:`~.optimize_both.optimize_both`, §9.5).
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import casadi as ca
import numpy as np

from ..solvers.closed_form import ClosedForm
from ..model.contact import contact_state
from ..model.inner import BOTH, INNER, outer_only
from ..model.constraints import CONTACT_LB, CONTACT_LBG, CONTACT_UB, CONTACT_UBG, contact_constraints
from ..errors import ProblemError
from ..limits import MAX_WORST_TENDONS
from ..model import _checks as check
from ..options import Options
from ..model.problem import Problem
from ..solvers.result import Result
from ..model.tendons import WORST, box_vertices
from ..model.wrench import joint_wrenches

#: ``worst``: the most vertex cases (box_vertices, 2K + 2 beyond 6 tendons) a program adds where
#: a joint slips unloaded at every point of its box (the minimiser then says nothing): K <= 16
MAX_VERTEX_CASES = 2 * MAX_WORST_TENDONS + 2
MAXIMISE, TOTAL, LARGEST = "max payload", "min total tension", "min largest tension"
MAX_ROUNDS = 8
#: load directions of one tension program (each multiplies its size)
MAX_DIRECTIONS_OPTIMIZE = 20
CONSERVATIVE = 1e-7
#: relative margin of the load a ``require_payload`` program aims at (above the requirement)
AIM = 1e-6
#: raises of the tensions along themselves when a certified payload falls just short
MAX_RAISES = 20


@dataclass
class TensionOptimum:
    """The optimal tensions and what they hold, certified by the closed form.

    Attributes
    ----------
    objective : str
        ``max payload``, ``min total`` or ``min max``.
    tensions : list of float or None
        The optimal tensions, N (None if no tensions in the range hold the shape).
    payload : float or None
        The closed form's payload at ``tensions``, N: the certified number (the least over the
        directions).
    nlp_payload : float or None
        The program's own load, N.
    directions : list of list of float
        The load directions.
    payloads, weakest_links : list
        Per direction, the closed form's payload and weakest link.
    active : list of str
        The bounds that bind at the optimum.
    solver_status : str
        IPOPT's return status.
    iterations : int
        IPOPT iterations, over every certification round.
    total_tension : float or None
        The sum of ``tensions``, N.

    Examples
    --------
    >>> import harp_nlp
    >>> p = harp_nlp.Problem(robot=harp_nlp.Robot(links=3), tensions=(10, 10, 10))
    >>> best = harp_nlp.optimize_tensions(p, tension_max=10)
    >>> best.objective, [round(t, 3) for t in best.tensions]
    ('max payload', [0.0, 10.0, 10.0])
    """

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
    def locked(self) -> str | None:
        """The whole HARP's locked state that was optimised (``outer``, ``inner`` or ``both``; None:
        no ``robot.inner``). In ``inner``, :attr:`tensions` is the central cable's one tension; in
        ``both``, :attr:`tensions` are the outer ones and :attr:`inner_tension` the central cable's."""
        return self.extra.get("locked")

    @property
    def inner_tension(self) -> float | None:
        """N, the optimal central cable tension in ``locked: inner`` or ``both`` (None otherwise or
        if none)."""
        if self.locked == BOTH:
            return self.extra.get("inner_tension") if self.tensions is not None else None
        return self.tensions[0] if self.locked == INNER and self.tensions is not None else None

    def problem_at(self, problem: Problem) -> Problem:
        """``problem`` with the optimal tensions in their place: ``tensions``, or in
        ``locked: inner`` ``inner_tension``, in ``both`` both (for solve and plot at the optimum)."""
        if self.locked == INNER:
            return replace(problem, inner_tension=self.inner_tension)
        if self.locked == BOTH:
            return replace(problem.with_tensions(self.tensions), inner_tension=self.inner_tension)
        return problem.with_tensions(self.tensions)

    @property
    def required(self) -> float | None:
        """N, the payload to hold (None: the payload was maximised)."""
        return self.extra.get("require_payload")

    @property
    def success(self) -> bool:
        """Tensions found and, with a requirement, certified to hold it (closed-form payload
        >= the requirement in every direction)."""
        if self.tensions is None:
            return False
        return self.required is None or self.payload is None or self.payload >= self.required

    @property
    def reason(self) -> str:
        """What the outcome means, in words (for a failure: why there are no tensions)."""
        if self.success:
            return "solved"
        if "refused" in self.extra:
            return self.extra["refused"]
        if self.tensions is not None:
            return (f"the best tensions found hold {self.payload:.9g} N (closed form), short of the "
                    f"required {self.required:g} N ({self.solver_status}); not certified")
        what = ("hold the shape" if self.objective == MAXIMISE else
                "hold the required payload" + ("" if self.required is None else f" ({self.required:g} N)"))
        if self.solver_status == "Infeasible_Problem_Detected":
            return (f"no tensions within the bounds {what}: IPOPT detected the tension program "
                    f"infeasible ({self.solver_status})")
        return f"the tension program failed ({self.solver_status}); no tensions are reported"

    def to_dict(self) -> dict[str, Any]:
        d = dict(vars(self))
        d.pop("extra")
        d["success"] = self.success
        d["reason"] = self.reason
        if "contacts_left_out" in self.extra:        # a file's contacts, not in this program
            d["contacts_left_out"] = self.extra["contacts_left_out"]
            d["payload_unsupported"] = self.payload
        if self.locked is not None:                  # a whole HARP: the state, its tensions' names
            d["locked"] = self.locked
        if self.locked == INNER:                     # the central cable's; the outer's are slack
            d["inner_tension"], d["tensions"] = self.inner_tension, None
        if self.locked == BOTH:                      # every cable: the outer ones and the central one
            d["inner_tension"] = self.inner_tension
        return d


def tension_basis(problem: Problem, directions: np.ndarray) -> dict[str, np.ndarray]:
    """The affine pieces: unit-tension wrenches A_F, A_M (K, n, 3), gravity and the known loads
    G_F, G_M (n, 3) (docs/model.md §3.1), per-direction load wrenches F1, M1 (D, n, 3) on the
    payload's link and the socket axes (n, 3)."""
    outer_only(problem.robot, "the tension optimisation")
    r, s = problem.robot, problem.shape
    K = r.tendons
    unit = joint_wrenches(r, np.tile(s.phi, (K, 1)), np.tile(s.theta, (K, 1)), np.eye(K),
                          np.tile(problem.load_direction, (K, 1)), np.zeros(3), problem.load_point,
                          problem.tendon_state)     # pulled/released: still linear in T (§8.3)
    grav = joint_wrenches(r, s.phi, s.theta, np.zeros(K), problem.load_direction, problem.gravity,
                          problem.load_point, load_link=problem.load_link, loads=problem.body_loads)
    D = len(directions)
    load = joint_wrenches(r, np.tile(s.phi, (D, 1)), np.tile(s.theta, (D, 1)), np.zeros((D, K)),
                          directions, np.zeros(3), problem.load_point, load_link=problem.load_link)
    cases = [(unit.F0, unit.M0)]
    out = {"A_F": unit.F0, "A_M": unit.M0, "G_F": grav.F0, "G_M": grav.M0,
           "F1": load.F1, "M1": load.M1, "axis": grav.axis, "cases": cases, "factors": []}
    if problem.tendon_state == WORST and r.tendon_friction > 0:
        # the box search's minimising tensions (docs/model.md §8.5) at the problem's tensions,
        # as fixed factors T*_{k,i} / T_k (still linear in T), one case per direction; rounds
        # add the factors at the program's tensions, and the certificate searches the whole box
        out["wraps"] = unit.tendons.wraps[0]                               # (n, K), any row
        out["cases"] = []
        T = np.asarray(problem.tensions, float)
        for sigma in (-1.0, 1.0):                 # pulled and released: the box's two far corners
            add_box_point(out, problem, np.exp(sigma * r.tendon_friction * out["wraps"]))
        for u in directions:
            add_worst_case(out, problem, T, u)
    return out


def add_worst_case(basis: dict, problem: Problem, T: np.ndarray, direction: Any) -> bool:
    """Add to ``basis["cases"]`` the unit-tension wrenches at the worst state's minimising
    tensions T* (the closed-form box search, docs/model.md §8.5, at base tensions ``T`` and load
    ``direction``), as the fixed factors T*_{k,i} / T_k (e^{-mu_t W} where T_k = 0); False if
    those factors are a case already."""
    from ..solvers.solve import problem_wrenches

    r = problem.robot
    at = replace(problem.with_tensions(list(T)), load_direction=tuple(direction))
    Tstar = problem_wrenches(at).tendons.tensions                                        # (n, K)
    low = np.exp(-r.tendon_friction * basis["wraps"])
    factor = np.where(T > 0, Tstar / np.where(T > 0, T, 1.0), low)
    return add_box_point(basis, problem, factor)


def add_box_point(basis: dict, problem: Problem, factor: np.ndarray) -> bool:
    """Add to ``basis["cases"]`` the unit-tension wrenches with segment tensions
    T_{k,i} = T_k ``factor``_{i,k} (n x K, within [e^{-mu_t W}, e^{+mu_t W}]); False if
    ``factor`` is a case already."""
    r, s = problem.robot, problem.shape
    K = r.tendons
    if any(np.allclose(factor, f, rtol=1e-9, atol=0.0) for f in basis["factors"]):
        return False
    seg = np.eye(K)[:, None, :] * factor[None]                                          # (K, n, K)
    w = joint_wrenches(r, np.tile(s.phi, (K, 1)), np.tile(s.theta, (K, 1)), np.eye(K),
                       np.tile(problem.load_direction, (K, 1)), np.zeros(3), problem.load_point,
                       segment_tensions=seg)
    basis["factors"].append(factor)
    basis["cases"].append((w.F0, w.M0))
    return True


def optimize_tensions(problem: Problem, tension_min: float = 0.0, tension_max: float | None = None,
                      budget: float | None = None, require_payload: float | None = None,
                      directions: Any = None, minimize: str = "total",
                      options: Options = Options(), contacts: bool = False) -> TensionOptimum:
    """Optimal tensions for ``problem``'s robot and shape: one IPOPT program over every joint and
    direction, with the tensions as variables (the paper's future work).

    Without ``require_payload`` the payload is maximised within the bounds (and the budget);
    with it, the total (``minimize="total"``) or the largest (``"max"``) tension that holds it
    is minimised. The answer is certified: the closed form recomputes the payload at the
    optimal tensions, and where it falls short of the program's load, the load just past the
    first slip becomes another sample and the program is solved again.

    Parameters
    ----------
    problem : Problem
        The robot, shape and load.
    tension_min, tension_max : float
        Bounds on every tension, N (maximising needs ``tension_max`` or ``budget``).
    budget : float, optional
        A bound on the total tension, N.
    require_payload : float, optional
        The load to hold, N.
    directions : array_like, optional
        Load directions (D, 3); default the problem's own.
    minimize : {"total", "max"}
        What to minimise with ``require_payload``.
    options : Options
        Solver options.
    contacts : bool
        With ``problem.contacts``: co-optimise the tensions with the contact forces
        (:func:`~.supported_tensions.optimize_supported`, docs/model.md §3.2). False (default):
        optimise the snake without its contacts, the conservative ``payload_unsupported``; the
        answer says how many contacts it left out (``contacts_left_out``).

    Returns
    -------
    TensionOptimum
        The tensions and what they hold.

    Raises
    ------
    ProblemError
        If the bounds are inconsistent or a direction is zero.

    Examples
    --------
    >>> import harp_nlp
    >>> p = harp_nlp.Problem(robot=harp_nlp.Robot(links=3), tensions=(10, 10, 10))
    >>> round(harp_nlp.optimize_tensions(p, tension_max=10).payload, 3)
    4.488
    """
    if problem.robot.inner is not None:
        return _single_snake_optimum(problem, tension_min, tension_max, budget, require_payload, directions,
                                     minimize, options, contacts)
    if problem.contacts and contacts:
        from .supported_tensions import optimize_supported

        return optimize_supported(problem, tension_min, tension_max, budget, require_payload, directions,
                                  minimize, options)
    if problem.contacts:                  # left out, and said so: the conservative companion
        out = optimize_tensions(problem.without_contacts(), tension_min, tension_max, budget, require_payload,
                                directions, minimize, options)
        out.extra["contacts_left_out"] = len(problem.contacts)
        return out
    robot, K = problem.robot, problem.robot.tendons
    tension_min, tension_max, budget, require_payload, U = bounds_and_directions(
        tension_min, tension_max, budget, require_payload, directions, minimize,
        problem.load_direction)
    D = len(U)
    if problem.tendon_state == WORST and robot.tendon_friction > 0 and K > MAX_WORST_TENDONS:
        raise ProblemError(f"the worst tendon state's tension program takes at most {MAX_WORST_TENDONS} tendons"
                           f" (its cases grow with the box's vertices, 2K + 2), got {K}: use pulled or"
                           " released, or fewer tendons", key="tendon_state")
    maximise = require_payload is None
    hi = np.inf if tension_max is None else float(tension_max)
    S = max(K * hi if np.isfinite(hi) else 0.0, budget or 0.0, float(np.sum(problem.tensions)), 1.0)
    basis = tension_basis(problem, U)

    objective_name = MAXIMISE if maximise else (TOTAL if minimize == "total" else LARGEST)
    T0 = np.clip(np.asarray(problem.tensions, float), tension_min, hi)
    if budget is not None and T0.sum() > budget:
        T0 *= budget / T0.sum()
    F_req = None if maximise else float(require_payload)
    if F_req is not None:
        bound = payload_bound(problem, U, hi, budget)
        if bound < F_req:
            why = (f"no tensions in [{tension_min:g}, {hi:g}] N"
                   + ("" if budget is None else f" with total <= {budget:g} N")
                   + f" hold {F_req:g} N: {bound:.6g} N is the most that any can hold (payload_bound)")
            return TensionOptimum(objective=objective_name, tensions=None, payload=None, nlp_payload=None,
                                  directions=U.tolist(), payloads=[None] * D, weakest_links=[None] * D,
                                  active=[], solver_status="not attempted", iterations=0,
                                  extra={"rounds": 0, "require_payload": F_req, "refused": why,
                                         "payload_bound": bound})
        # the least tension grows with the load: scale the program to the tensions it needs
        S = _tension_scale(problem, U, F_req, options)
        if S > check.MAX_MAGNITUDE:            # the tensions themselves would be refused, later
            raise ProblemError(f"holding {F_req:g} N needs a total tension of about {S:.3g} N, beyond the "
                               f"magnitude limit {check.MAX_MAGNITUDE:g} (SI units)", key="require_payload")
        if T0.sum() > 0:
            T0 = np.clip(T0 * S / T0.sum(), tension_min, hi)
    fractions = [0.0, 0.5, 1.0]
    aim = None if maximise else F_req * (1 + AIM)
    for round_ in range(MAX_ROUNDS):
        sol, stats = _program(basis, robot, S, fractions, T0, tension_min, hi, budget, aim,
                              minimize, options)
        common = dict(objective=objective_name, directions=U.tolist(), iterations=int(stats["iter_count"]),
                      solver_status=stats["return_status"], extra={"rounds": round_ + 1,
                                                                    "fractions": list(fractions),
                                                                    "require_payload": F_req})
        if not stats["success"]:
            return TensionOptimum(tensions=None, payload=None, nlp_payload=None, payloads=[None] * D,
                                  weakest_links=[None] * D, active=[], **common)
        xs = np.asarray(sol["x"]).ravel()
        Topt = np.clip(xs[:K] * S, tension_min, hi)      # IPOPT relaxes bounds by ~1e-8
        load = xs[K] * S
        unbounded = maximise and xs[K] >= options.load_cap * (1 - 1e-9)
        results = [certify(problem, Topt, u, options) for u in U]
        per = [r.payload for r in results]
        floor = load * (1 - 1e-6) - 1e-9 if maximise else F_req
        short = [p for p in per if p is not None and p < floor]
        if unbounded or not short:
            break
        if not maximise and min(short) >= F_req * (1 - 1e-4):     # a rounding short: raise T
            Traised, raised = _raise(problem, Topt, U, F_req, hi, budget, options)
            if all(r.payload is None or r.payload >= F_req for r in raised):
                Topt, results, per = Traised, raised, [r.payload for r in raised]
                common["extra"]["raised"] = True
                break
        # hold just past the first slip too (and, in worst, at the minimising tensions there)
        fractions = sorted(set(fractions) | {min(1.0, (p + 1e-3 * (load - p)) / load) for p in short})
        if "wraps" in basis:
            for u in U:
                add_worst_case(basis, problem, Topt, u)
            if min(short) <= 0.0 and len(box_vertices(K)) <= MAX_VERTEX_CASES:
                # slips unloaded: every point of the box ties at 0 and the minimiser says nothing,
                # so hold the search's vertices as well (docs/model.md §8.5)
                for v in box_vertices(K):
                    add_box_point(basis, problem, np.exp(np.where(v == 1, 1.0, -1.0) * robot.tendon_friction
                                                         * basis["wraps"]))
        T0 = Topt
    else:
        if not maximise:                      # just short: raise the tensions along themselves
            Topt, results = _raise(problem, Topt, U, F_req, hi, budget, options)
            per = [r.payload for r in results]
        if maximise or any(p is not None and p < F_req for p in per):
            common["solver_status"] += f"; not certified after {MAX_ROUNDS} rounds"
        else:
            common["extra"]["raised"] = True
    bounded = [p for p in per if p is not None]
    active = active_bounds(Topt, tension_min, hi, budget, 1e-6 * S)
    return TensionOptimum(tensions=Topt.tolist(), payload=min(bounded) if bounded else None,
                          nlp_payload=None if unbounded else float(load), payloads=per,
                          weakest_links=[r.weakest_link for r in results], active=active,
                          total_tension=float(Topt.sum()), **common)


def bounds_and_directions(tension_min: float, tension_max: float | None, budget: float | None,
                          require_payload: float | None, directions: Any, minimize: str, own: Any
                          ) -> tuple[float, float | None, float | None, float | None, np.ndarray]:
    """The checked arguments of a tension program: the bounds, the requirement and the unit load
    directions (D, 3; default ``own``, the problem's)."""
    tension_min = check.number(tension_min, "tension_min", nonnegative=True)
    tension_max, budget, require_payload = (
        None if v is None else check.number(v, k, nonnegative=True)
        for k, v in (("tension_max", tension_max), ("budget", budget), ("require_payload", require_payload)))
    if tension_max is not None and tension_max < tension_min:
        raise ProblemError(f"must be >= tension_min ({tension_min:g} N), got {tension_max:g}", key="tension_max")
    if directions is None:
        U = np.atleast_2d(own)
    else:
        rows = list(directions) if np.ndim(directions) == 2 else [directions]
        if not 1 <= len(rows) <= MAX_DIRECTIONS_OPTIMIZE:
            raise ProblemError(f"give 1 to {MAX_DIRECTIONS_OPTIMIZE} directions", key="direction")
        U = np.array([check.numbers(u, f"direction[{i}]", length=3) for i, u in enumerate(rows)])
        if not (np.linalg.norm(U, axis=1) > 0).all():
            raise ProblemError("a direction is the zero vector", key="direction")
    U = U / np.linalg.norm(U, axis=1, keepdims=True)
    if require_payload is None and tension_max is None and budget is None:
        raise ProblemError("maximising the payload needs tension_max or budget (or give require_payload)",
                           key="tension_max")
    if minimize not in ("total", "max"):
        raise ProblemError(f"minimize is 'total' or 'max', got {minimize!r}", key="minimize")
    return tension_min, tension_max, budget, require_payload, U


def active_bounds(T: np.ndarray, tension_min: float, tension_max: float, budget: float | None, tol: float,
                  names: list[str] | None = None) -> list[str]:
    """The bounds the tensions ``T`` sit on (within ``tol``, N): ``"T2 = T_min"``, ``"T1 = T_max"``,
    ``"budget"``; ``names`` of the tensions (default T1, T2, ...)."""
    names = names or [f"T{k + 1}" for k in range(len(T))]
    active = [f"{m} = T_min" for m, t in zip(names, T) if t <= tension_min + tol]
    active += [f"{m} = T_max" for m, t in zip(names, T) if t >= tension_max - tol]
    if budget is not None and float(np.sum(T)) >= budget - tol:
        active.append("budget")
    return active


def _single_snake_optimum(problem: Problem, *args: Any) -> TensionOptimum:
    """:func:`optimize_tensions` of a whole HARP (docs/model.md §9.2): the carrier problem's
    (:meth:`~.problem.Problem.single_snake`), its tensions the outer ones or, in ``inner``, the
    one central cable's (the bounds' names say ``inner_tension``); ``both``:
    :func:`~.optimize_both.optimize_both`, every cable and every joint's share at once."""
    if problem.locked == BOTH:
        from .optimize_both import optimize_both

        return optimize_both(problem, *args[:7])
    out = optimize_tensions(problem.single_snake(), *args)
    out.extra["locked"] = problem.locked
    if problem.locked == INNER:
        out.active = [a.replace("T1 ", "inner_tension ") for a in out.active]
    return out


def payload_bound(problem: Problem, directions: Any = None, tension_max: float = np.inf,
                  budget: float | None = None) -> float:
    """N, an upper bound on the payload that any tensions T_k <= ``tension_max`` (with
    sum T_k <= ``budget``) hold in every one of ``directions`` (default: the problem's).

    A joint that holds has |M_i| = |r_o n x f_t + M_t n| <= c |F_i|, c = sqrt(r_o^2 mu_f^2 +
    mu_m^2) (eqs. 14-16: F_f <= mu_f F_N, |M_t| <= mu_m F_N, F_N <= |F_i|). With the affine
    wrench (docs/model.md §3) F_i = F0_i + F u, M_i = M0_i + F M1_i this needs
    F (|M1_i| - c) <= c |F0_i| + |M0_i|, and |F0_i|, |M0_i| are at most the unit-tension
    wrenches' norms times the tensions, plus gravity's. Cheap: one wrench evaluation per tendon.

    Parameters
    ----------
    problem : Problem
        The robot, shape, load point and gravity (its own tensions are not used).
    directions : array_like, optional
        Load directions (D, 3); default the problem's.
    tension_max : float
        N, the largest tension of any tendon (inf: unbounded).
    budget : float, optional
        N, the largest total tension.

    Returns
    -------
    float
        N; inf where the tensions are unbounded or no joint's lever arm exceeds c.

    Examples
    --------
    A requirement above ``payload_bound(problem, tension_max=35)`` cannot be held by any
    tensions up to 35 N (vertical_s.yaml: 6.5 N fully deployed, against 2.6 N at 35 N each).
    """
    U = np.atleast_2d(problem.load_direction if directions is None else directions).astype(float)
    U = U / np.linalg.norm(U, axis=1, keepdims=True)
    r = problem.robot
    b = tension_basis(problem, U)
    c = float(np.hypot(r.contact_radius * r.friction, r.torsion_friction))
    per_t = c * np.linalg.norm(b["A_F"], axis=2) + np.linalg.norm(b["A_M"], axis=2)   # (K, n)
    if budget is not None:
        tendons = np.minimum(per_t.max(axis=0) * budget,
                             per_t.sum(axis=0) * tension_max if np.isfinite(tension_max) else np.inf)
    elif np.isfinite(tension_max):
        tendons = per_t.sum(axis=0) * tension_max
    else:
        return float("inf")
    held = tendons + c * np.linalg.norm(b["G_F"], axis=1) + np.linalg.norm(b["G_M"], axis=1)  # (n,)
    arm = np.linalg.norm(b["M1"], axis=2) - c * np.linalg.norm(b["F1"], axis=2)              # (D, n)
    with np.errstate(divide="ignore"):
        F = np.where(arm > 0, held[None] / np.where(arm > 0, arm, 1.0), np.inf)
    return float(F.min())


def _tension_scale(problem: Problem, U: np.ndarray, F_req: float, options: Options) -> float:
    """N, about the total tension that holds ``F_req``: the problem's tensions scaled by the
    requirement over their payload (homogeneity, docs/model.md §3), for the program's scale."""
    T = np.asarray(problem.tensions, float)
    if T.sum() <= 0:
        return 1.0
    pays = [certify(problem, T, u, options).payload for u in U]
    bounded = [p for p in pays if p is not None and p > 0]
    if not bounded or F_req <= 0:
        return float(T.sum())
    return float(T.sum() * F_req / min(bounded))


def _raise(problem: Problem, T: np.ndarray, U: np.ndarray, F_req: float, hi: float,
           budget: float | None, options: Options) -> tuple[np.ndarray, list[Result]]:
    """Tensions c T (c >= 1, within ``hi`` and ``budget``) whose closed-form payload holds
    ``F_req`` in every direction, raising c by the shortfall at most ``MAX_RAISES`` times."""
    results = [certify(problem, T, u, options) for u in U]
    for _ in range(MAX_RAISES):
        pays = [r.payload for r in results]
        low = min((p for p in pays if p is not None), default=None)
        if low is None or low >= F_req or low <= 0 or T.sum() <= 0:
            return T, results
        T2 = np.minimum(T * (F_req / low) * (1 + 1e-9), hi)
        if (budget is not None and T2.sum() > budget) or np.array_equal(T2, T):
            return T, results
        T = T2
        results = [certify(problem, T, u, options) for u in U]
    return T, results


@dataclass
class TensionHead:
    """The tension program's own part, x = [T/S (K), F/S, (t)]: the variables with their start
    and bounds, the objective, and the rows of the budget (sum T <= B) and of t >= T_k."""

    T: Any
    F: Any
    x: list
    x0: list
    lbx: list
    ubx: list
    objective: Any
    g: list
    lbg: list
    ubg: list


def tension_head(K: int, S: float, lo: float, hi: float, budget: float | None, T0: np.ndarray,
                 F0: float, F_fix: float | None, minimize: str, load_cap: float) -> TensionHead:
    """:class:`TensionHead` of a program that maximises F (``F_fix`` None; F from ``F0``, scaled)
    or holds F = ``F_fix`` (scaled) and minimises the total (``minimize="total"``) or the largest
    tension (``"max"``, through the epigraph variable t)."""
    T, F = ca.SX.sym("T", K), ca.SX.sym("F")
    maximise = F_fix is None
    h = TensionHead(T, F, [T, F], [T0 / S, [F0 if maximise else F_fix]],
                    [np.full(K, lo / S), [0.0 if maximise else F_fix]],
                    [np.full(K, hi / S), [load_cap if maximise else F_fix]], None, [], [], [])
    if budget is not None:
        h.g.append(ca.sum1(T))
        h.lbg.append([-np.inf]), h.ubg.append([budget / S])
    if maximise:
        h.objective = -F
    elif minimize == "total":
        h.objective = ca.sum1(T)
    else:
        t = ca.SX.sym("t")
        h.x.append(t), h.x0.append([T0.max() / S]), h.lbx.append([0.0]), h.ubx.append([np.inf])
        h.objective = t
        h.g.append(t - T)
        h.lbg.append(np.zeros(K)), h.ubg.append(np.full(K, np.inf))
    return h


def _program(basis: dict, robot, S: float, fractions: list[float], T0: np.ndarray, lo: float,
             hi: float, budget: float | None, F_req: float | None, minimize: str,
             options: Options) -> tuple[dict, dict]:
    """Build and solve the tension program holding every joint at loads lambda F, lambda in
    ``fractions``, in every direction. x = [T (K), F, (t), contacts]."""
    K, n = basis["A_F"].shape[0], basis["A_F"].shape[1]
    D, L, V = basis["F1"].shape[0], len(fractions), len(basis["cases"])
    ro = robot.contact_radius
    F_fix = None if F_req is None else F_req / S
    head = tension_head(K, S, lo, hi, budget, T0, 0.0, F_fix, minimize, options.load_cap)
    T, F = head.T, head.F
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
    g += head.g
    lbg = [np.tile(CONTACT_LBG, V * L * D * n)] + head.lbg
    ubg = [np.tile(CONTACT_UBG, V * L * D * n)] + head.ubg
    x, x0, lbx, ubx = head.x + [ca.vec(C)], head.x0, head.lbx, head.ubx
    lbx.append(np.tile(CONTACT_LB, V * L * D * n)), ubx.append(np.tile(CONTACT_UB, V * L * D * n))
    x0.append(_contact_guess(basis, T0, [lam * (F_fix or 0.0) * S for lam in fractions], robot, S))
    solver = ca.nlpsol("harp_tensions", "ipopt", {"x": ca.vertcat(*x), "f": head.objective,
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
