"""Follow-the-leader deployment: the payload at every insertion depth, :func:`plan_deployment`.

A HARP advances link by link, each new link taking the place the leader showed it, so at
insertion depth k the deployed snake is links 1..k of the final shape, with the tendons
ending at link k and the load at link k's load point. Each depth is its own problem: a
``k``-link robot with the first ``k`` joints of the shape, the same tensions, load and gravity
(:func:`depth_problem`). Its payload, weakest link and binding constraint come from the closed
form (docs/model.md §4-5); the weakest depth is the one with the least payload (the earliest
on a tie).

With ``require_payload``, each depth also gets the least total tension that holds that load,
certified by the closed form: one tension program (the one ``optimize_tensions`` solves, on
:func:`.blocks.add_hold_constraints`), built once for the full snake and solved depth after depth,
each from the previous depth's solution (its duals, and its tensions scaled by the growth of
the lever arm, k / (k - 1)): about 5 IPOPT iterations per depth. Each depth's program is scaled
to the tensions it needs (the statics are homogeneous in the forces, docs/model.md §3: the file's
tensions times requirement / payload), and aims at the requirement times (1 + ``AIM``); a depth is
certified only when its closed-form payload is >= the requirement. A depth it does not certify is
handed to :func:`harp_nlp.optimize_tensions` itself. A requirement above what any tensions up to
``tension_max`` can hold at some depth (:func:`harp_nlp.studies.optimize.payload_bound`) is
refused before any program is built, and snakes beyond ``MAX_DEPLOY_TENSION_LINKS`` links are
refused (limits.py), as is the ``worst`` tendon state with tendon friction (one program per depth
against the box search runs past every limit: decided for issue 22).
"""
from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np

from ..errors import ProblemError
from ..limits import MAX_DEPLOY_TENSION_LINKS
from ..model import shapes
from ..model.inner import OUTER
from ..model.loads import deployed, payload_link_at
from ..model.problem import Problem
from ..model.tendons import WORST
from ..options import Options
from ..solvers.solve import solve
from ._cache import keep_room


@dataclass
class Depth:
    """One insertion depth: links 1..depth deployed."""

    depth: int
    payload: float | None            #: N at the problem's tensions (None: unbounded)
    bounded: bool
    weakest_link: int | None
    binding: str | None
    status: str                      #: the depth's snake status: solved, slips unloaded (payload 0), unbounded or failed
    tensions: list[float] | None = None        #: N, least total tension holding the requirement
    total_tension: float | None = None
    certified_payload: float | None = None     #: N, closed form at ``tensions``
    solver_status: str | None = None           #: of the tension program


@dataclass
class Deployment:
    """The payload along a follow-the-leader deployment: at depth k the snake is links 1..k of the
    final shape, the tendons ending at link k and the load at its load point.

    Attributes
    ----------
    name : str
        The problem's name.
    depths : list of Depth
        Per depth: ``depth``, ``payload`` (N at the problem's tensions), ``weakest_link``,
        ``binding``, ``status``; with a requirement also ``tensions``, ``total_tension`` and
        ``certified_payload``.
    weakest_depth : int or None
        The depth with the least payload.
    require_payload : float or None
        The load to hold, N.
    tension_min, tension_max : float
        The tension bounds, N.
    time_s : float
        Seconds.

    Examples
    --------
    >>> import harp_nlp
    >>> d = harp_nlp.plan_deployment(harp_nlp.Problem(robot=harp_nlp.Robot(links=3), tensions=(10, 10, 10)))
    >>> [round(x.payload, 3) for x in d.depths], d.weakest_depth
    ([12.124, 5.714, 3.763], 3)
    """

    name: str
    depths: list[Depth]
    weakest_depth: int | None        #: least payload at the problem's tensions
    require_payload: float | None
    tension_min: float
    tension_max: float | None
    time_s: float
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def success(self) -> bool:
        """Every depth solved, and (with a requirement) every depth's tensions hold it (the word
        of ``optimize``'s :attr:`TensionOptimum.success`)."""
        ok = all(d.status != "failed" for d in self.depths)
        if self.require_payload is not None:
            ok = ok and all(d.tensions is not None for d in self.depths)
        return ok

    @property
    def feasible(self) -> bool:
        """Deprecated: :attr:`success`."""
        from ..errors import deprecated
        deprecated("Deployment.feasible", "Deployment.success")
        return self.success

    @property
    def reason(self) -> str:
        """What the outcome means, in words: ``solved``, or why not (as ``optimize``'s)."""
        if self.success:
            return "solved"
        if "refused" in self.extra:
            return self.extra["refused"]
        bad = [d.depth for d in self.depths if d.tensions is None or d.status == "failed"]
        what = "hold the shape" if self.require_payload is None else f"hold {self.require_payload:g} N"
        hi = "inf" if self.tension_max is None else f"{self.tension_max:g}"
        return f"no tensions in [{self.tension_min:g}, {hi}] N {what} at depth(s) {bad}"

    @property
    def most_demanding_depth(self) -> int | None:
        """With a requirement: the depth needing the largest total tension."""
        need = [(d.total_tension, d.depth) for d in self.depths if d.total_tension is not None]
        return max(need, key=lambda x: (x[0], -x[1]))[1] if need else None

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "weakest_depth": self.weakest_depth,
                "require_payload": self.require_payload, "tension_min": self.tension_min,
                "tension_max": self.tension_max, "most_demanding_depth": self.most_demanding_depth,
                "success": self.success, "reason": self.reason, "time_s": self.time_s,
                "depths": [asdict(d) for d in self.depths]}


def depth_problem(problem: Problem, depth: int) -> Problem:
    """The deployed snake at insertion ``depth``: links 1..depth of ``problem``'s shape, with the
    known loads on those links and the payload on link min(load.link, depth) (docs/model.md §3.1)."""
    n = problem.robot.links
    if not 1 <= depth <= n:
        raise ProblemError(f"must be between 1 and {n}, got {depth}", key="depth")
    s = problem.shape
    shape = s if depth == n else shapes.joints_deg(np.degrees(np.c_[s.phi[:depth], s.theta[:depth]]).tolist())
    name = f"{problem.name}, depth {depth}" if problem.name else f"depth {depth}"
    return replace(problem, robot=replace(problem.robot, links=depth), shape=shape, name=name,
                   loads=deployed(problem.loads, depth), load_link=payload_link_at(problem.load_link, depth))


def plan_deployment(problem: Problem, require_payload: float | None = None, tension_min: float = 0.0,
                    tension_max: float | None = None, options: Options = Options()) -> Deployment:
    """Payload, weakest link and binding constraint at every insertion depth 1..n of ``problem``
    (the closed form); with ``require_payload``, also the least total tension within the bounds
    that holds it at each depth, certified by the closed form (one tension program re-solved
    depth after depth).

    Parameters
    ----------
    problem : Problem
        The final shape, tensions and load.
    require_payload : float, optional
        The load to hold at every depth, N.
    tension_min, tension_max : float
        Bounds on the tensions, N.
    options : Options
        Solver options.

    Returns
    -------
    Deployment
        Every depth, and the weakest one.

    Raises
    ------
    ProblemError
        If an argument is malformed, or tension bounds come without ``require_payload``.

    Examples
    --------
    >>> import harp_nlp
    >>> p = harp_nlp.Problem(robot=harp_nlp.Robot(links=3), tensions=(10, 10, 10))
    >>> round(harp_nlp.plan_deployment(p).depths[-1].payload, 4)
    3.7632
    """
    from ..model import _checks as check
    from ..model.body_contacts import refuse_contacts

    refuse_contacts(problem, "deploy", "the supports touch the anatomy, not the links, while the snake advances")
    start = time.perf_counter()
    if require_payload is not None:
        require_payload = check.number(require_payload, "require_payload", nonnegative=True)
    tension_min = check.number(tension_min, "tension_min", nonnegative=True)
    if tension_max is not None:
        tension_max = check.number(tension_max, "tension_max", nonnegative=True)
        if tension_max < tension_min:
            raise ProblemError(f"must be >= tension_min ({tension_min:g} N), got {tension_max:g}",
                               key="tension_max")
    if problem.robot.inner is not None:
        # deploy keeps its meaning, the outer snake locked at every depth (the inner loose in it,
        # docs/model.md §9.2); the whole cycle, state by state, is walk_gait's
        if require_payload is not None:
            raise ProblemError("finding tensions per depth models the outer snake alone; with "
                               "robot.inner, gait --require-payload checks every step of the cycle",
                               key="require_payload")
        problem = problem.with_locked(OUTER)
    n = problem.robot.links
    if require_payload is not None and n > MAX_DEPLOY_TENSION_LINKS:
        raise ProblemError(f"finds tensions for snakes of at most {MAX_DEPLOY_TENSION_LINKS} links (one "
                           f"tension program per depth); this robot has {n}", key="require_payload")
    if require_payload is not None and problem.tendon_state == WORST and problem.robot.tendon_friction > 0:
        # one tension program per depth, each re-solved against the box search's minimisers:
        # past 100 s for 3 tendons on 20 links (main: 70 s for 16 tendons), so refused up front
        raise ProblemError("finds tensions in the pulled or released tendon state only: the worst state's"
                           " tension program per depth runs past every limit (docs/reference/limits.md);"
                           " find the tensions of the full snake with optimize, then run deploy without"
                           " --require-payload", key="tendon_state")
    depths, extra = [], {}
    hopeless = [] if require_payload is None else _hopeless(problem, require_payload, tension_max)
    if hopeless:
        low = min(hopeless, key=lambda kb: kb[1])
        extra["refused"] = (f"no tensions in [{tension_min:g}, {tension_max:g}] N hold {require_payload:g} N "
                            f"at depth(s) {[k for k, _ in hopeless]}: at depth {low[0]}, {low[1]:.6g} N is the most any can hold "
                            "(payload_bound)")
    sequence = None if require_payload is None or hopeless else _TensionSequence.shared(problem.robot, options)
    if sequence is not None:
        sequence.start(problem, require_payload, tension_min, tension_max)
    for k in range(1, n + 1):
        pk = depth_problem(problem, k)
        r = solve(pk, "closed-form", options)
        d = Depth(depth=k, payload=r.payload, bounded=r.bounded, weakest_link=r.weakest_link,
                  binding=r.binding, status=r.status)
        if sequence is not None:
            sequence.next(d, pk)
        elif hopeless:
            d.solver_status = "not attempted"
        depths.append(d)
    bounded = [d for d in depths if d.bounded]
    weakest = min(bounded, key=lambda d: (d.payload, d.depth)).depth if bounded else None
    return Deployment(name=problem.name, depths=depths, weakest_depth=weakest,
                      require_payload=require_payload, tension_min=tension_min,
                      tension_max=tension_max, time_s=time.perf_counter() - start, extra=extra)


def _hopeless(problem: Problem, require: float, tension_max: float | None) -> list[tuple[int, float]]:
    """The depths (and their bounds, N) where no tensions up to ``tension_max`` can hold
    ``require``: :func:`harp_nlp.studies.optimize.payload_bound`, checked before any program."""
    from ..studies.optimize import payload_bound

    if tension_max is None:
        return []
    bounds = ((k, payload_bound(depth_problem(problem, k), tension_max=tension_max))
              for k in range(1, problem.robot.links + 1))
    return [(k, b) for k, b in bounds if b < require]


WARM_ITERATIONS = 30      #: a warm start that needs more is dropped for a cold one


class _TensionSequence:
    """The least-total-tension program of one depth, built once for the full snake and
    re-solved depth after depth, each from the previous depth's primal-dual solution.

    The joint wrench is affine in the tensions (:func:`harp_nlp.studies.optimize.tension_basis`),
    so the program's parameters are, per joint, the unit-tension wrenches, gravity's, the
    load's and the socket axis. Joints beyond the depth get a wrench that holds at every load
    (pure compression along the socket axis). The constraints are
    :func:`.blocks.add_hold_constraints` at 0, 1/2 and 1 times the load, friction reduced by 1e-7,
    as in ``optimize_tensions``; each depth's answer is certified by the closed form, and a
    depth it does not certify is solved again by ``optimize_tensions`` (with its constraint
    generation).
    """

    _instances: dict = {}

    def __init__(self, robot, options: Options):
        import casadi as ca

        from . import blocks
        from ..studies.optimize import CONSERVATIVE

        self.robot, self.options = robot, options
        n, K = robot.links, robot.tendons
        self.width = 6 * K + 15
        prog = blocks.Program()
        t = prog.variable(K, lb=0.0, name="t")                     # T / S
        P = prog.parameter(self.width, n, name="pieces")
        F = prog.parameter(1, name="F")                              # load / S
        F0 = sum(t[k] * P[3 * k:3 * k + 3, :] for k in range(K)) + P[6 * K:6 * K + 3, :]
        M0 = sum(t[k] * P[3 * K + 3 * k:3 * K + 3 * k + 3, :] for k in range(K)) + P[6 * K + 3:6 * K + 6, :]
        w = blocks.SymbolicWrench(F0, P[6 * K + 6:6 * K + 9, :], M0, P[6 * K + 9:6 * K + 12, :],
                                  P[6 * K + 12:6 * K + 15, :])
        self.hold = blocks.add_hold_constraints(prog, robot, None, None, None, F, force_scale=1.0,
                                                conservative=CONSERVATIVE, wrench=w)
        self.prog, self.t, self.P, self.F = prog, t, P, F
        opts = {**options.ipopt(), "ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-6,
                "ipopt.warm_start_bound_push": 1e-9, "ipopt.warm_start_slack_bound_push": 1e-9,
                "ipopt.warm_start_mult_bound_push": 1e-9, "ipopt.max_iter": WARM_ITERATIONS}
        self.solver = ca.nlpsol("harp_deploy_tensions", "ipopt", prog.nlp(ca.sum1(t)), opts)
        self._cold = None

    @property
    def cold(self):
        """The same program started cold (the first depth, or after a failed warm start)."""
        if self._cold is None:
            import casadi as ca

            self._cold = ca.nlpsol("harp_deploy_tensions_cold", "ipopt", self.prog.nlp(ca.sum1(self.t)),
                                   self.options.ipopt())
        return self._cold

    @classmethod
    def shared(cls, robot, options: Options) -> "_TensionSequence":
        key = (robot, options)
        if key not in cls._instances:
            keep_room(cls._instances)
            cls._instances[key] = cls(robot, options)
        return cls._instances[key]

    def start(self, problem: Problem, require: float, lo: float, hi: float | None) -> None:
        self.require, self.lo, self.hi = require, lo, hi
        T0 = np.clip(np.asarray(problem.tensions, float), lo, np.inf if hi is None else hi)
        self.S = float(max(T0.sum(), (hi or 0.0) * self.robot.tendons, 1.0))
        self.T, self.last = T0, None

    def _scale(self, d: Depth, pk: Problem) -> float:
        """N, the program's scale at this depth: about the total tension that holds the
        requirement (the problem's tensions times requirement / payload, by homogeneity)."""
        total = float(np.sum(pk.tensions))
        if self.last is not None:
            return max(float(self.T.sum()) * pk.robot.links / (pk.robot.links - 1), 1e-12)
        if d.payload and total > 0 and self.require > 0:
            return max(total * self.require / d.payload, 1e-12)
        return self.S

    def next(self, d: Depth, pk: Problem) -> None:
        """Fill ``d`` with the least tensions of depth ``pk``."""
        from . import blocks
        from ..studies.optimize import tension_basis

        from ..studies.optimize import AIM

        self.S = S = self._scale(d, pk)
        n, K, k = self.robot.links, self.robot.tendons, pk.robot.links
        basis = tension_basis(pk, np.atleast_2d(pk.load_direction))
        pieces = np.zeros((self.width, n))
        axis = np.tile([[1.0], [0.0], [0.0]], (1, n))
        pieces[6 * K:6 * K + 3] = -axis                              # beyond the depth: compression
        pieces[6 * K + 12:] = axis
        ro = self.robot.contact_radius
        pieces[:3 * K, :k] = basis["A_F"].transpose(0, 2, 1).reshape(3 * K, k)
        pieces[3 * K:6 * K, :k] = basis["A_M"].transpose(0, 2, 1).reshape(3 * K, k)
        pieces[6 * K:6 * K + 3, :k] = basis["G_F"].T / S
        pieces[6 * K + 3:6 * K + 6, :k] = basis["G_M"].T / S
        pieces[6 * K + 6:6 * K + 9, :k] = basis["F1"][0].T
        pieces[6 * K + 9:6 * K + 12, :k] = basis["M1"][0].T
        pieces[6 * K + 12:, :k] = basis["axis"].T
        self.prog.set_value(self.P, pieces)
        self.prog.set_value(self.F, self.require * (1 + AIM) / S)
        self.prog.set_bounds(self.t, self.lo / S, np.inf if self.hi is None else self.hi / S)
        args = self.prog.bounds()
        x0 = args["x0"]
        # the least tension grows about like the load's lever arm, the depth: start from there
        T0 = self.T if self.last is None else np.clip(self.T * k / (k - 1), self.lo,
                                                      np.inf if self.hi is None else self.hi)
        x0[:K] = T0 / S
        F0 = np.einsum("k,kni->ni", T0 / S, basis["A_F"]) + basis["G_F"] / S
        M0 = np.einsum("k,kni->ni", T0 / S, basis["A_M"]) + basis["G_M"] / S
        for j, lam in enumerate(self.hold.fractions):
            c = np.tile([[1.0], [0], [0], [0], [0], [0], [1.0], [0]], (1, n))   # the trivial contact
            c[:, :k] = np.nan_to_num(blocks.contact_guess(F0, basis["F1"][0], M0, basis["M1"][0], basis["axis"],
                                                          lam * self.require * (1 + AIM) / S, 1.0, ro))
            x0[K + 8 * n * j:K + 8 * n * (j + 1)] = c.ravel(order="F")
        call = {key: args[key] for key in ("lbx", "ubx", "lbg", "ubg", "p")}
        if self.last is not None:                                    # the previous depth's duals
            sol = self.solver(x0=x0, lam_x0=self.last["lam_x"], lam_g0=self.last["lam_g"], **call)
            stats = self.solver.stats()
        if self.last is None or not stats["success"]:
            sol = self.cold(x0=x0, **call)
            stats = self.cold.stats()
        d.solver_status = stats["return_status"]
        T = np.clip(np.asarray(sol["x"]).ravel()[:K] * S, self.lo, np.inf if self.hi is None else self.hi)
        check = solve(pk.with_tensions(T.tolist()), "closed-form", self.options) if stats["success"] else None
        if check is not None and (not check.bounded or check.payload >= self.require):
            self.last = {key: np.asarray(v).ravel() for key, v in sol.items()}
            self.T = T
            d.tensions, d.total_tension = T.tolist(), float(T.sum())
            d.certified_payload = check.payload if check.bounded else None
            return
        self.last = None                                             # not certified: the optimiser
        T = _least_tensions(d, pk.with_tensions(self.T.tolist()), self.require, self.lo, self.hi, self.options)
        if T is not None:
            self.T = np.asarray(T)


def _least_tensions(d: Depth, warm: Problem, require: float, lo: float, hi: float | None,
                    options: Options) -> list[float] | None:
    """Fill ``d`` with the least total tension holding ``require`` (from ``warm``'s tensions)
    by ``optimize_tensions`` (certified, with constraint generation); returns the tensions, or
    None where it finds none that the closed form certifies."""
    from ..studies.optimize import optimize_tensions

    start = warm.with_tensions([min(max(t, lo), hi if hi is not None else t) for t in warm.tensions])
    opt = optimize_tensions(start, tension_min=lo, tension_max=hi, require_payload=require,
                            options=options)
    d.solver_status = opt.solver_status
    if not opt.success:                    # success: certified >= require (optimize_tensions)
        return None
    d.tensions, d.total_tension, d.certified_payload = opt.tensions, opt.total_tension, opt.payload
    return opt.tensions


#: The old name of :func:`plan_deployment` (harp_nlp.deprecations): ``harp_nlp.deployment`` warns; this
#: module-level one stays silent for code written against it, until the next release.
deployment = plan_deployment
