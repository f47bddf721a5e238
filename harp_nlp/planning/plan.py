"""The payload-maximising shape that puts the tip at a target: :func:`plan_shape`.

One IPOPT program over the joint coordinates (the smooth ``"vector"`` chart of
:mod:`.blocks`), the tensions when they are free, the load, and every joint's contact
variables at sample loads:

    maximise F    (or: minimise sum T_k, with F the required payload)
    s.t.  tip(q) = target                         (the load point, eqs. 4-5)
          x_n(q) parallel to the tip axis          (when one is given)
          |phi_i| <= max bend                      (a_i^2 + b_i^2 <= phi_max^2)
          every link outside every obstacle        (sampled points, exact margin: blocks.link_points)
          every joint holds at lam F, lam in {0, 1/2, 1}   (blocks.add_hold_constraints)
          T_min <= T_k <= T_max

**Certified.** Holding at sample loads is not holding up to F (blocks' docstring), so the
payload reported is always the closed form's at the planned shape and tensions
(``solve(..., method="closed-form")``), never the program's F. Where it falls short, the load
just past the first slip becomes a new sample and the program is solved again (at most
``MAX_ROUNDS`` rounds). Friction in the program is reduced by 1e-7 and obstacles grown by
0.1 um, so that a constraint that binds at the optimum keeps strict slack in the exact checks.

**Deterministic initial guesses, no random restarts.** The program is non-convex in the
angles, and its local optima differ in which way the snake bends. Each guess is a reference
shape pulled onto the target by a small least-squares program (the closest shape to it that
reaches the target, within the joint limits and outside the obstacles):

1. ``straight``: the least total bending that reaches the target;
2. ``sag``: an S that first bends along the load, then back (the shape the paper's vertical S
   is, and the reason it holds 2.64 N against the straight snake's 1.87 N: at a joint bent
   toward the load, the tendons' moment opposes the load's), tilted ``TILT`` = 15 deg out of
   the load's plane: the better optima leave that plane, and from inside it, by symmetry,
   IPOPT would not;
3. ``arc``: a constant bend toward the target, in the plane of the base axis and the target
   (the other side of a lateral obstacle from ``sag``, when there is one).

Each guess is solved to its local optimum, and the best certified result wins (the largest
payload, or the least total tension). The guesses depend only on the problem and the target.

**Deployable** (``deployable=True``): the final shape alone may hold only with its distal links'
weight on its proximal joints, so that a follow-the-leader deployment slips at a shallower depth
(:mod:`.deploy`). The option adds every shallower depth's joints, unloaded, to the program
(exact: holding at F = 0 is one load, not a sample), and checks the plan's depths with the
closed form.

**What cannot be planned** raises :class:`PlanError` (one line): a target beyond the snake's
reach or inside an obstacle, no guess that reaches the target within ``tolerance``, or a
required payload that no guess certifies. A plan never reports a shape that misses the target:
the tip error is measured with the numpy kinematics and must be within ``tolerance``.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Any, Sequence

import casadi as ca
import numpy as np

from ..errors import HarpError, ProblemError
from ..limits import MAX_DEPLOYABLE_LINKS, MAX_PLAN_LINKS, MAX_PLAN_OBSTACLE_LINKS_SQUARED, MAX_PLAN_OBSTACLES
from ..model.kinematics import link_frames as np_link_frames
from ..model.body_contacts import refuse_contacts
from ..model.inner import OUTER
from ..model.problem import Problem, expect_problem
from ..model.tendons import PULLED, WORST, box_vertices
from ..model.loads import BodyLoads, deployed, payload_link_at
from ..model.wrench import joint_wrenches as np_joint_wrenches
from ..options import Options
from ..solvers.closed_form import resolve_worst
from ..solvers.result import FAILED, SOLVED
from ..solvers.solve import problem_wrenches, solve
from . import blocks as B
from ._cache import keep_room
from .deploy import depth_problem
from .validity import check_obstacles

TIP_TOLERANCE = 1e-6        #: m, default distance allowed between the tip and the target
DEFAULT_MAX_BEND_DEG = 15.0  #: joint limit when the robot has none (see plan_shape)
#: IPOPT starts with a small barrier parameter: the guesses are feasible (the closed-form contact
#: states hold exactly), and the default 0.1 lets the first steps trade feasibility for load
IPOPT = {"ipopt.tol": 1e-10, "ipopt.mu_init": 1e-2}
MAX_ITER = 80               #: IPOPT iterations per solve of the payload program
#: ... with tendon friction (docs/model.md §8): the segment tensions couple every joint's wrench
#: to the bends before it, and from a straight start IPOPT needs more (measured: 10 links,
#: mu_t = 0.1, the straight guess converges in 400, not in 80)
MAX_ITER_FRICTION = 400        #: per stage of the two-stage solve below
#: With tendon friction every wrap has a kink where a joint is straight (W ~ 5.8 |phi|: an L1 term
#: in each joint), which SMOOTH_ANGLE rounds only over |u x v| < 3e-9. Iterates that cross a
#: straight joint (a planar guess must, to flip a bend) zig-zag across it, and IPOPT from the
#: straight guess of a 20-link plan stopped at the iteration limit. Each solve is therefore two
#: (docs/model.md §8.7): first with smooth_angle's e = SMOOTH_START (the turns nearly quadratic,
#: a smooth start of the homotopy), then with e = blocks.SMOOTH_ANGLE, warm-started from the
#: first's primal and dual solution
SMOOTH_START = 0.3
#: IPOPT options of the warm-started second solve (keep the first's multipliers and point)
WARM = {"ipopt.warm_start_init_point": "yes", "ipopt.warm_start_bound_push": 1e-9,
        "ipopt.warm_start_mult_bound_push": 1e-9, "ipopt.warm_start_slack_bound_push": 1e-9,
        "ipopt.mu_init": 1e-6}
MAX_ROUNDS = 6              #: certification rounds per guess
#: ``worst``: a round whose box-search exponents s_{k,i} (``_worst_exponents``) moved by more than
#: this at its solution is solved again at the new ones before a sample load is added
EXPONENT_MOVED = 1e-3
CONSERVATIVE = 1e-7         #: relative friction reduction in the program
CLEARANCE_SLACK = 1e-7      #: m, extra clearance the program keeps beyond the exact one
AXIS_TOLERANCE_DEG = 1e-4     #: deg, allowed angle between the tip axis and the requested one
SAMPLES_PER_LINK = 2        #: points per link for the obstacle constraints (blocks.link_points)
TILT = np.deg2rad(15.0)      #: the sag guess leaves the load plane by this much (see guesses)
MAXIMISE, MIN_TENSION = "max payload", "min total tension"


class PlanError(HarpError):
    """No plan: the target is out of reach or inside an obstacle, no guess reaches it within the
    tolerance, or the requirement cannot be met. A :class:`SolverError`; the CLI exits with 1.

    Examples
    --------
    >>> import harp_nlp
    >>> try:
    ...     harp_nlp.plan_shape(harp_nlp.load_problem("problems/straight.yaml"), (1.0, 0, 0))
    ... except harp_nlp.PlanError as e:
    ...     print("refused")
    refused
    """


@dataclass(frozen=True)
class Obstacle:
    """A sphere the snake must keep clear of.

    Parameters
    ----------
    centre : tuple of 3 float
        m, world frame.
    radius : float
        m, > 0.

    Examples
    --------
    >>> import harp_nlp
    >>> harp_nlp.Obstacle((0.1, 0.0, -0.03), 0.006).radius
    0.006
    """

    centre: tuple[float, float, float]
    radius: float

    def as_row(self) -> list[float]:
        return [*self.centre, self.radius]


@dataclass
class Plan:
    """A planned shape and tensions, certified by the closed form.

    Attributes
    ----------
    problem : Problem
        The planned problem (``shape: joints_deg``, the tensions): ``harp-nlp solve`` reads it back.
    target, tip : list of float
        The target and the planned tip, m.
    tip_error : float
        |tip - target|, m (numpy kinematics).
    payload : float or None
        The closed form's payload at the planned shape and tensions, N.
    weakest_link, binding
        Where and how it slips.
    objective : str
        ``max payload`` or ``min total tension``.
    guess, guesses
        The winning initial guess (``straight``, ``sag``, ``arc``) and every guess's result.
    clearance : float or None
        The least distance from a link to an obstacle, m.
    rounds : int
        Certification rounds.
    joints_deg, tensions
        The planned (phi, theta) per joint in degrees, and the tensions in N.

    Examples
    --------
    >>> import harp_nlp
    >>> plan = harp_nlp.plan_shape(harp_nlp.load_problem("problems/straight.yaml"), (0.15, 0, -0.05))
    >>> round(plan.payload, 4), plan.tip_error < 1e-6, plan.guess
    (3.8042, True, 'sag')
    """

    problem: Problem                  #: the input problem with the planned shape and tensions
    target: list[float]               #: m
    tip: list[float]                  #: m, the reached tip (the load point)
    tip_error: float                  #: m, |tip - target|
    tip_axis: list[float] | None      #: the requested tip axis (unit), if any
    axis_error_deg: float | None      #: angle between the reached and requested tip axis
    payload: float | None             #: N, closed form at the planned shape (None: unbounded)
    weakest_link: int | None
    binding: str | None
    objective: str
    nlp_payload: float                #: N, the program's F (maximise, not certified) or the requirement
    require_payload: float | None
    guess: str                        #: the initial guess that won
    #: every guess: name, payload, total tension, status (ours: solved or failed), solver_status
    #: (IPOPT's return status, with what failed after it), tip error, rounds
    guesses: list[dict[str, Any]]
    clearance: float | None           #: m, smallest link-surface-to-obstacle distance
    rounds: int
    time_s: float
    deployable: bool = False          #: planned (and checked) to hold itself at every depth
    #: a whole HARP planned deployable: the gait's weakest step on the plan (walk_gait, closed form):
    #: step, action, locked, outer_links, inner_links, payload, margin, holds; None otherwise
    gait: dict[str, Any] | None = None
    #: not in the JSON: ``iterations``, IPOPT's iterations per guess (all solves and rounds)
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def program_load(self) -> float:
        """Deprecated: :attr:`nlp_payload` (optimize's word for the program's uncertified load)."""
        from ..errors import deprecated
        deprecated("Plan.program_load", "Plan.nlp_payload")
        return self.nlp_payload

    @property
    def joints_deg(self) -> list[list[float]]:
        return [list(p) for p in self.problem.shape.spec["joints_deg"]]

    @property
    def tensions(self) -> list[float]:
        return list(self.problem.tensions)

    def to_dict(self) -> dict[str, Any]:
        d = {k: v for k, v in vars(self).items() if k not in ("problem", "extra")}
        return {"joints_deg": self.joints_deg, "tensions": self.tensions, **d,
                "bounded": self.payload is not None}


def plan_shape(problem: Problem, target: Sequence[float], tip_axis: Sequence[float] | None = None,
               tolerance: float = TIP_TOLERANCE, require_payload: float | None = None,
               tension_min: float | None = None, tension_max: float | None = None,
               obstacles: Sequence[Any] = (), max_bend_deg: float | None = None,
               deployable: bool = False, options: Options = Options()) -> Plan:
    """The shape (and tensions, with bounds or a requirement) of ``problem``'s robot that puts the
    tip at ``target`` and maximises the certified payload in the problem's load direction, or
    holds ``require_payload`` with the least total tension.

    One IPOPT program over the joints' rotation vectors, the tensions, the load and every
    joint's contact at the sample loads, from three deterministic guesses (straight, sag, arc);
    the best certified one wins (docs/guide/planning.md).

    Parameters
    ----------
    problem : Problem
        The robot, tensions and load direction.
    target : sequence of 3 float
        Where the tip (the load point) must be, m.
    tip_axis : sequence of 3 float, optional
        The distal link's axis at the target.
    tolerance : float
        The largest accepted tip error, m.
    require_payload : float, optional
        The load to hold, N (then the least total tension is found).
    tension_min, tension_max : float, optional
        Free the tensions within bounds, N (maximising needs ``tension_max``).
    obstacles : sequence
        Spheres (x, y, z, radius) or :class:`Obstacle`.
    max_bend_deg : float, optional
        The joint limit; default the robot's, else 15 deg.
    deployable : bool
        Every shallower depth of the follow-the-leader deployment must hold itself too.
    options : Options
        Solver options.

    Returns
    -------
    Plan
        The planned problem, its certified payload, the tip and its error.

    Raises
    ------
    ProblemError
        If an argument is malformed (or the robot beyond ``MAX_PLAN_LINKS``).
    PlanError
        If the target cannot be reached or the requirement met.

    Examples
    --------
    >>> import harp_nlp
    >>> plan = harp_nlp.plan_shape(harp_nlp.load_problem("problems/straight.yaml"), (0.15, 0, -0.05))
    >>> round(plan.payload, 4), len(plan.joints_deg)
    (3.8042, 20)
    """
    start = time.perf_counter()
    refuse_contacts(problem, "planning", "choosing where to lean is not modelled")
    spec = _Spec.check(problem, target, tip_axis, tolerance, require_payload, tension_min,
                       tension_max, obstacles, max_bend_deg, deployable)
    spec.reachable()
    planner = _Planner.shared(spec.key(), options)
    results = [planner.run(spec, name, q) for name, q in planner.guesses(spec)]
    good = [r for r in results if r["ok"]]
    if not good:
        raise PlanError(spec.failure_message(results))
    if spec.require is None:
        best = max(good, key=lambda r: (np.inf if r["payload"] is None else r["payload"]))
    else:
        best = min(good, key=lambda r: r["total"])
    return spec.result(best, results, time.perf_counter() - start)


# -- the specification -----------------------------------------------------------------------
@dataclass
class _Spec:
    problem: Problem
    target: np.ndarray
    axis: np.ndarray | None
    tolerance: float
    require: float | None
    t_lo: float
    t_hi: float
    free_tensions: bool
    obstacles: list[Obstacle]
    max_bend: float                   # rad
    deployable: bool = False
    whole: Problem | None = None      # a whole HARP (robot.inner): the file's problem; ``problem`` its carrier

    @property
    def tip_point(self) -> np.ndarray:
        """The point of the distal link that goes to the target: the load point where the payload
        is on the distal link, else the link's origin (docs/model.md §3.1)."""
        p = self.problem
        return np.asarray(p.load_point if payload_link_at(p.load_link, p.robot.links) is None else (0.0, 0.0, 0.0))

    @classmethod
    def check(cls, problem, target, tip_axis, tolerance, require, t_lo, t_hi, obstacles, max_bend_deg,
              deployable=False):
        from ..model import _checks as check

        problem = expect_problem(problem)
        whole = None
        if problem.robot.inner is not None:         # a whole HARP: the program plans the outer state
            if problem.locked != OUTER and not deployable:
                raise ProblemError(f"the planner's program has one contact per joint: it plans a whole HARP "
                                   f"in the outer-locked state, or with deployable every step of the gait; "
                                   f"locked: {problem.locked} is not planned (use --locked outer, or --deployable)",
                                   key="locked")
            whole, problem = problem, problem.with_locked(OUTER).single_snake()
        robot = problem.robot
        limit = MAX_DEPLOYABLE_LINKS if deployable else MAX_PLAN_LINKS
        if robot.links > limit:                     # the program grows as n^2.5 (n^3 deployable)
            raise ProblemError(f"plans snakes of at most {limit} links{' (deployable)' if deployable else ''}"
                               f", the limit of one program; this robot has {robot.links}", key="robot.links")
        if deployable and problem.tendon_state == WORST and robot.tendon_friction > 0:
            # every depth against its own box minimiser, re-solved as they move: 148 s, 1.7 GB and
            # no plan on the 20-link vertical S at mu_t = 0.1 (pulled: 40 s), so refused up front
            raise ProblemError("a deployable plan holds the pulled or released tendon state only: in worst every"
                               " depth's program runs past the limits (docs/reference/limits.md); plan"
                               " --deployable in pulled, then check the plan with deploy --tendon-state worst",
                               key="tendon_state")
        target = np.array(check.numbers(target, "target", length=3))
        axis = None
        if tip_axis is not None:
            axis = np.array(check.numbers(tip_axis, "tip_axis", length=3))
            if not np.linalg.norm(axis) > 1e-12:
                raise ProblemError("must not be the zero vector", key="tip_axis")
            axis = axis / np.linalg.norm(axis)
        tolerance = check.number(tolerance, "tolerance", positive=True)
        if require is not None:
            require = check.number(require, "require_payload", nonnegative=True)
        lo = 0.0 if t_lo is None else check.number(t_lo, "tension_min", nonnegative=True)
        hi = np.inf if t_hi is None else check.number(t_hi, "tension_max", nonnegative=True)
        if hi < lo:
            raise ProblemError(f"must be >= tension_min ({lo:g} N), got {hi:g}", key="tension_max")
        free = require is not None or t_hi is not None
        if require is None and t_lo is not None and t_hi is None:   # as optimize_tensions says it
            raise ProblemError("maximising the payload over tensions needs tension_max (or give "
                               "require_payload)", key="tension_max")
        obstacles = list(obstacles)
        if len(obstacles) > min(MAX_PLAN_OBSTACLES, MAX_PLAN_OBSTACLE_LINKS_SQUARED // robot.links**2):
            raise ProblemError(f"plans around at most {MAX_PLAN_OBSTACLES} obstacles, and obstacles x "
                               f"links^2 <= {MAX_PLAN_OBSTACLE_LINKS_SQUARED} (the limit of one program); got "
                               f"{len(obstacles)} obstacles for {robot.links} links", key="obstacles")
        obs = [Obstacle(c, r) for c, r in check_obstacles(obstacles, robot.contact_radius)]
        limit = robot.max_bend_deg if max_bend_deg is None else check.number(
            max_bend_deg, "max_bend_deg", positive=True)
        limit = DEFAULT_MAX_BEND_DEG if limit is None else float(limit)
        if robot.max_bend_deg is not None:                 # never beyond the robot's own limit
            limit = min(limit, robot.max_bend_deg)
        return cls(problem, target, axis, tolerance, require, lo, hi, free, obs, np.deg2rad(limit),
                   bool(deployable), whole)

    def key(self) -> tuple:
        p = self.problem
        return (p.robot, self.axis is not None, len(self.obstacles), self.free_tensions,
                self.require is None, self.deployable, p.tendon_state,
                payload_link_at(p.load_link, p.robot.links), tuple(q.link for q in p.loads))

    def reachable(self) -> None:
        robot = self.problem.robot
        reach = robot.length + float(np.linalg.norm(self.tip_point))
        dist = float(np.linalg.norm(self.target))
        if dist > reach:
            raise PlanError(f"the target is {dist:.4g} m from the base, beyond the snake's reach "
                            f"({reach:.4g} m)")
        for k, o in enumerate(self.obstacles):
            gap = np.linalg.norm(self.target - np.asarray(o.centre)) - o.radius - robot.contact_radius
            if gap < 0 and np.allclose(self.tip_point, 0):
                raise PlanError(f"the target lies within obstacle {k + 1} (a link there would "
                                f"overlap it by {-gap:.3g} m)")

    def failure_message(self, results) -> str:
        """One line: why no guess gave a plan."""
        where = "at the target" + ("" if self.axis is None else " with the tip axis")
        limits = f"within the joint limits (|phi| <= {np.degrees(self.max_bend):g} deg)" + (
            " and outside the obstacles" if self.obstacles else "")
        if not any(r["pulled"] for r in results):
            best = min(results, key=lambda r: r["tip_error"])
            return (f"no shape puts the tip {where} {limits} (closest: {best['tip_error']:.3g} m, "
                    f"from the {best['name']} guess)")
        statuses = "; ".join(f"{r['name']}: {r['status']}" for r in results if r["pulled"])
        if self.require is not None:
            bounds = f"tensions in [{self.t_lo:g}, {self.t_hi:g}] N"
            return f"cannot hold {self.require:g} N {where} with {bounds} ({statuses})"
        return f"no shape found that holds itself {where} {limits} ({statuses})"

    def result(self, best, results, elapsed) -> Plan:
        p = best["problem"]
        guesses = [{"name": r["name"], "payload": r["payload"], "total": r["total"],
                    "status": SOLVED if r["ok"] else FAILED, "solver_status": r["status"] or None,
                    "tip_error": r["tip_error"], "rounds": r["rounds"]} for r in results]
        return Plan(problem=p, target=self.target.tolist(), tip=best["tip"].tolist(),
                    tip_error=best["tip_error"], tip_axis=None if self.axis is None else self.axis.tolist(),
                    axis_error_deg=best["axis_error_deg"], payload=best["payload"],
                    weakest_link=best["weakest_link"], binding=best["binding"],
                    objective=MAXIMISE if self.require is None else MIN_TENSION,
                    nlp_payload=best["load"], require_payload=self.require, guess=best["name"],
                    guesses=guesses, clearance=best["clearance"], rounds=best["rounds"],
                    time_s=elapsed, deployable=self.deployable, gait=best.get("gait"),
                    extra={"iterations": {r["name"]: r.get("iterations", 0) for r in results}})


# -- the programs ----------------------------------------------------------------------------
class _Planner:
    """The built programs for one robot and problem structure (cached, reused per target)."""

    _instances: dict[tuple, "_Planner"] = {}

    def __init__(self, key: tuple, options: Options):
        (self.robot, self.has_axis, self.n_obstacles, self.free, self.maximise, self.deployable,
         self.tendon_state, self.load_link, self.load_links) = key
        self.options = options
        # 3 tip equations (and 2 for the axis) need as many joint angles (2 per link), or IPOPT
        # refuses the program as overconstrained
        self.tip_inequality = 2 * self.robot.links < 3 + (2 if self.has_axis else 0)
        self._ik: ca.Function | None = None
        self._nlp: dict[int, tuple[ca.Function, dict]] = {}

    @classmethod
    def shared(cls, key: tuple, options: Options) -> "_Planner":
        k = key + (options,)
        if k not in cls._instances:
            keep_room(cls._instances)
            cls._instances[k] = cls(key, options)
        return cls._instances[k]

    # geometry shared by both programs: tip, tip axis, joint limits, obstacles
    def _geometry(self, prog: B.Program, a, b):
        r = self.robot
        target = prog.parameter(3, name="target")
        point = prog.parameter(3, name="load_point")
        frames = B.link_frames(a, b, r.link_length, "vector")
        R, O = frames
        tip = O[-1] + ca.mtimes(R[-1], point)
        extra = {}
        if self.tip_inequality:        # fewer joint angles than tip equations (1 or 2 links):
            tol = prog.parameter(1, name="tip_tolerance")     # the tip within the tolerance
            prog.subject_to(ca.sumsqr(tip - target) / r.link_length**2 - tol**2, -np.inf, 0.0)
            extra["tip_tolerance"] = tol
        else:
            prog.subject_to((tip - target) / r.link_length)
        if self.has_axis:
            basis = prog.parameter(3, 3, name="axis_basis")     # columns e1, e2, d
            x = R[-1][:, 0]
            prog.subject_to(ca.vertcat(ca.dot(x, basis[:, 0]), ca.dot(x, basis[:, 1])))
            prog.subject_to(ca.dot(x, basis[:, 2]), 0.0, np.inf)
        limit = prog.parameter(1, name="max_bend")
        prog.subject_to(a * a + b * b - limit**2, -np.inf, 0.0)
        if self.n_obstacles:
            obs = prog.parameter(4, self.n_obstacles, name="obstacles")   # centre, R + margin
            pts, _ = B.link_points(r, O, SAMPLES_PER_LINK)
            rows = [ca.sumsqr(p - obs[0:3, k]) - obs[3, k] ** 2 for k in range(self.n_obstacles)
                    for p in pts[1:]]
            prog.subject_to(ca.vertcat(*rows) / r.link_length**2, 0.0, np.inf)
        return frames, {"target": target, "point": point, "limit": limit, **extra,
                        **({"basis": basis} if self.has_axis else {}),
                        **({"obstacles": obs} if self.n_obstacles else {})}

    def ik(self) -> tuple[ca.Function, B.Program, dict]:
        """min |q - q_ref|^2 s.t. the geometry: a guess pulled onto the target."""
        if self._ik is None:
            n = self.robot.links
            prog = B.Program()
            q = prog.variable(2 * n, name="q")
            ref = prog.parameter(2 * n, name="q_ref")
            _, par = self._geometry(prog, q[:n], q[n:])
            par["ref"] = ref
            solver = ca.nlpsol("harp_plan_ik", "ipopt", prog.nlp(ca.sumsqr(q - ref)),
                               {**self.options.ipopt(), "ipopt.tol": 1e-10})
            self._ik = (solver, prog, par)
        return self._ik

    def nlp(self, fractions: tuple[float, ...]):
        """The payload program holding at ``fractions`` of the load (built once per set of
        fractions, the last :data:`._cache.CACHED` kept)."""
        if fractions not in self._nlp:
            keep_room(self._nlp)
            r, n, K = self.robot, self.robot.links, self.robot.tendons
            prog = B.Program()
            q = prog.variable(2 * n, name="q")
            frames, par = self._geometry(prog, q[:n], q[n:])
            S = prog.parameter(1, name="S")
            if self.free:
                t = prog.variable(K, name="T")        # T / S
                T = S * t
            else:
                T = prog.parameter(K, name="T")
            Fs = prog.parameter(1, name="F_scale")
            if self.maximise:
                f = prog.variable(1, name="F")        # F / F_scale
                F = Fs * f
            else:
                F = prog.parameter(1, name="F")
            u, g = prog.parameter(3, name="direction"), prog.parameter(3, name="gravity")
            friction = r.tendon_friction > 0
            e = prog.parameter(1, name="smoothing") if friction else None      # smooth_angle's e
            worst = friction and self.tendon_state == WORST       # the box's minimiser, fixed per round
            s = [prog.parameter(k, K, name=f"exponents_{k}") if worst else None for k in range(n + 1)]
            at = prog.parameter(3, name="payload_point")          # load.point, link load.link's frame
            L = len(self.load_links)
            known_par = prog.parameter(9, L, name="loads") if L else None    # point, force, moment
            known = [(k, known_par[0:3, l], known_par[3:6, l], known_par[6:9, l])
                     for l, k in enumerate(self.load_links)]
            w = B.state_wrenches(r, q[:n], q[n:], T, u, g, at, "vector", frames=frames,
                                 tendon_state=self.tendon_state, smoothing=e, exponents=s[n],
                                 load_link=self.load_link, loads=known)
            hold = B.add_hold_constraints(prog, r, q[:n], q[n:], T, F, fractions=fractions,
                                          force_scale=1.0, conservative=CONSERVATIVE,
                                          wrench=[_scaled(x, S) for x in w])
            if self.deployable:                       # every shallower depth holds itself
                R, O = frames
                for k in range(1, n):
                    wk = B.state_wrenches(replace(r, links=k), q[:k], q[n:n + k], T, u, g, at,
                                          "vector", frames=(R[:k + 1], O[:k + 1]), tendon_state=self.tendon_state,
                                          smoothing=e, exponents=s[k], load_link=payload_link_at(self.load_link, k),
                                          loads=[x for x in known if x[0] <= k])
                    B.add_hold_constraints(prog, r, q[:k], q[n:n + k], T, 0.0, fractions=(0.0,),
                                           force_scale=1.0, conservative=CONSERVATIVE,
                                           wrench=[_scaled(x, S) for x in wk])
            objective = -f if self.maximise else ca.sum1(t)
            opts = {**self.options.ipopt(), **IPOPT, "ipopt.max_iter": MAX_ITER if not friction else MAX_ITER_FRICTION}
            solver = ca.nlpsol(f"harp_plan_{len(fractions)}", "ipopt", prog.nlp(objective), opts)
            par.update(S=S, T=T if not self.free else t, Fs=Fs, F=F if not self.maximise else f,
                       u=u, g=g, q=q, contacts=hold.contacts, payload_point=at,
                       **({"loads": known_par} if L else {}))
            if worst:
                par["exponents"] = s[1:] if self.deployable else s[n:]
            if friction:                              # the second, warm-started solve (SMOOTH_START)
                par["smoothing"] = e
                par["warm"] = ca.nlpsol(f"harp_plan_{len(fractions)}_warm", "ipopt", prog.nlp(objective),
                                        {**opts, **WARM})
            self._nlp[fractions] = (solver, prog, par)
        return self._nlp[fractions]

    # -- guesses --------------------------------------------------------------------------
    def guesses(self, spec: _Spec) -> list[tuple[str, np.ndarray]]:
        """The deterministic guesses of the module docstring, pulled onto the target."""
        n, out = self.robot.links, []
        lim = spec.max_bend
        u = np.asarray(spec.problem.load_direction)
        lateral = u[1:] if np.linalg.norm(u[1:]) > 1e-9 else np.array([0.0, -1.0])
        t_lat = spec.target[1:] if np.linalg.norm(spec.target[1:]) > 1e-9 else lateral
        # bending direction theta moves the tip toward (sin theta, -cos theta) in (y, z)
        theta_load = np.arctan2(lateral[0], -lateral[1])
        theta_target = np.arctan2(t_lat[0], -t_lat[1])
        bend = min(lim / 2, np.deg2rad(5.0))
        sag = np.where(np.arange(n) < n // 2, bend, -bend)
        refs = {"straight": np.zeros(2 * n),
                "sag": np.r_[sag * np.cos(theta_load + TILT), sag * np.sin(theta_load + TILT)],
                "arc": np.r_[np.full(n, bend * np.cos(theta_target)), np.full(n, bend * np.sin(theta_target))]}
        for name, ref in refs.items():
            # the straight snake is a critical point of the tip's axial coordinate: start its
            # pull from a tenth of the arc instead
            start = 0.1 * refs["arc"] if name == "straight" else ref
            out.append((name, self._pull(spec, ref, start)))
        return out

    def _pull(self, spec: _Spec, ref: np.ndarray, start: np.ndarray) -> np.ndarray:
        solver, prog, par = self.ik()
        values = self._geometry_values(spec)
        values["ref"] = ref
        sol = solver(**self._call(prog, par, values, x0=start))
        return np.asarray(sol["x"]).ravel()

    def _geometry_values(self, spec: _Spec) -> dict[str, Any]:
        v = {"target": spec.target, "point": spec.tip_point, "limit": spec.max_bend}
        if self.tip_inequality:
            v["tip_tolerance"] = 0.5 * spec.tolerance / self.robot.link_length
        if self.has_axis:
            d = spec.axis
            e1 = np.cross(d, [1.0, 0, 0] if abs(d[0]) < 0.9 else [0, 1.0, 0])
            e1 /= np.linalg.norm(e1)
            v["basis"] = np.c_[e1, np.cross(d, e1), d]
        if self.n_obstacles:
            ro = self.robot.contact_radius
            s = self.robot.link_length / SAMPLES_PER_LINK
            v["obstacles"] = np.array([[*o.centre, o.radius + B.sphere_margin(o.radius, ro, s)
                                        + CLEARANCE_SLACK] for o in spec.obstacles]).T
        return v

    def _call(self, prog: B.Program, par: dict, values: dict, x0=None) -> dict:
        for k, v in values.items():
            prog.set_value(par[k], v)
        b = prog.bounds()
        if x0 is not None:
            b["x0"][:np.size(x0)] = np.ravel(x0)
        return {k: b[k] for k in ("x0", "lbx", "ubx", "lbg", "ubg", "p")}

    # -- one guess to its certified local optimum -----------------------------------------------
    def run(self, spec: _Spec, name: str, q0: np.ndarray) -> dict[str, Any]:
        r, n = self.robot, self.robot.links
        problem = spec.problem
        out = {"name": name, "ok": False, "pulled": False, "solved": False, "reached": False,
               "payload": None, "total": None, "rounds": 0, "status": "", "load": None}
        out["tip_error"], out["axis_error_deg"] = self._errors(spec, q0)
        if not self._within(spec, out):
            out["status"] = (f"the guess does not reach the target (tip {out['tip_error']:.3g} m away"
                             + ("" if spec.axis is None else f", axis {out['axis_error_deg']:.3g} deg off")
                             + ")")
            return out
        out["pulled"] = True
        T0 = np.asarray(problem.tensions, float)
        if spec.free_tensions:
            T0 = np.clip(T0, spec.t_lo, spec.t_hi)
        S = 2.0 ** np.round(np.log2(max(T0.sum(), spec.t_lo * r.tendons,
                                        0.0 if not np.isfinite(spec.t_hi) else spec.t_hi, 1.0)))
        p0 = _problem_at(problem, q0, T0)
        first = solve(p0, "closed-form", self.options)
        guess_load = spec.require if spec.require is not None else (first.payload or 0.0)
        Fs = 2.0 ** np.round(np.log2(max(guess_load, 1e-3 * S, 1e-6)))
        fractions = (0.0, 0.5, 1.0)
        q, T, load = q0, T0, guess_load
        fresh = None                          # worst: the exponents at the last solution
        for rounds in range(1, MAX_ROUNDS + 1):
            solver, prog, par = self.nlp(fractions)
            values = self._geometry_values(spec)
            values.update(S=S, Fs=Fs, u=np.asarray(problem.load_direction), g=np.asarray(problem.gravity),
                          payload_point=np.asarray(problem.load_point))
            if problem.loads:                 # each column: point, force, moment (known_par)
                values["loads"] = np.array([[*q.point, *q.force, *q.moment] for q in problem.loads]).T
            if not spec.free_tensions:
                values["T"] = T0
            if spec.require is not None:
                values["F"] = spec.require
            if "exponents" in par:            # worst: the box search's minimiser at (q, T), fixed
                used = fresh if fresh is not None else _worst_exponents(_problem_at(problem, q, T), spec.deployable)
                for s_k, value in zip(par["exponents"], used):
                    prog.set_value(s_k, value)
            if spec.free_tensions:
                prog.set_bounds(par["T"], spec.t_lo / S, spec.t_hi / S)
            if spec.require is None:
                prog.set_bounds(par["F"], 0.0, self.options.load_cap * S / Fs)
            x0 = self._x0(prog, par, spec, q, T, load, fractions, S, Fs)
            if "warm" in par:                 # tendon friction: the kink rounded first (SMOOTH_START)
                values["smoothing"] = SMOOTH_START
                sol = solver(**{**self._call(prog, par, values), "x0": x0})
                stats = solver.stats()
                out["iterations"] = out.get("iterations", 0) + stats["iter_count"]
                if stats["success"]:
                    values["smoothing"] = B.SMOOTH_ANGLE
                    solver = par["warm"]
                    sol = solver(**{**self._call(prog, par, values), "x0": sol["x"], "lam_x0": sol["lam_x"],
                                    "lam_g0": sol["lam_g"]})
                    stats = solver.stats()
                    out["iterations"] += stats["iter_count"]
            else:
                sol = solver(**{**self._call(prog, par, values), "x0": x0})
                stats = solver.stats()
                out["iterations"] = out.get("iterations", 0) + stats["iter_count"]
            xs = np.asarray(sol["x"]).ravel()
            out["rounds"] = rounds
            out["status"] = stats["return_status"]
            if not stats["success"]:
                return out
            out["solved"] = True
            q = xs[:2 * n]
            T = np.clip(xs[2 * n:2 * n + r.tendons] * S, spec.t_lo, spec.t_hi) if spec.free_tensions else T0
            load = float(xs[2 * n + (r.tendons if spec.free_tensions else 0)] * Fs) if spec.require is None \
                else spec.require
            q = _clip_bend(q, spec.max_bend)
            planned = _problem_at(problem, q, T)
            cert = B.certify_hold(planned, load, options=self.options)     # the closed form
            if cert.holds or cert.next_fraction is None:
                break
            if "exponents" in par:            # worst: the minimiser moved with the shape? again, with it
                fresh = _worst_exponents(planned, spec.deployable)
                if max(float(np.abs(a - b).max()) for a, b in zip(fresh, used)) > EXPONENT_MOVED:
                    continue
            fractions = tuple(sorted(set(fractions) | {round(cert.next_fraction, 12)}))
        out.update(self._report(spec, planned, cert, q, T, load))
        out["gait"] = None
        if spec.whole is not None:
            out.update(_whole(spec, out, cert.holds))
        else:
            out["deploys"] = _deploys(planned) if spec.deployable else None
        out["ok"] = (out["reached"] and out["clear"] and (spec.require is None or cert.holds)
                     and out["deploys"] is not False)
        if out["deploys"] is False:
            out["status"] += ("; a shallower depth slips unloaded" if out["gait"] is None else
                              f"; gait step {out['gait']['step']} ({out['gait']['action']}) at "
                              f"{out['gait']['outer_links']}/{out['gait']['inner_links']} links "
                              + ("slips unloaded" if out["gait"]["payload"] == 0 else f"holds {out['gait']['payload']:.4g} N"))
        if not out["reached"]:
            out["status"] += f"; tip {out['tip_error']:.3g} m from the target"
        elif not out["clear"]:
            out["status"] += f"; a link {-out['clearance']:.3g} m into an obstacle"
        elif spec.require is not None and not cert.holds:
            out["status"] += f"; not certified after {rounds} rounds"
        return out

    def _x0(self, prog, par, spec, q, T, load, fractions, S, Fs) -> np.ndarray:
        n, r = self.robot.links, self.robot
        x0 = prog.bounds()["x0"]
        x0[:2 * n] = q
        k = 2 * n
        if spec.free_tensions:
            x0[k:k + r.tendons] = T / S
            k += r.tendons
        if spec.require is None:
            x0[k] = load / Fs
            k += 1
        phi, theta = B.to_angles(q[:n], q[n:])
        ws = _numeric_state_wrenches(r, phi, theta, T, spec.problem)
        for lam in fractions:
            for w in ws:
                c = B.contact_guess(w.F0, w.F1, w.M0, w.M1, w.axis, lam * load, S, r.contact_radius)
                x0[k:k + 8 * n] = np.nan_to_num(c).ravel(order="F")
                k += 8 * n
        if spec.deployable:
            planned = _problem_at(spec.problem, q, T)
            for depth in range(1, n):
                d = depth_problem(planned, depth)
                for wk in _numeric_state_wrenches(d.robot, d.shape.phi, d.shape.theta, T, d):
                    c = B.contact_guess(wk.F0, wk.F1, wk.M0, wk.M1, wk.axis, 0.0, S, r.contact_radius)
                    x0[k:k + 8 * depth] = np.nan_to_num(c).ravel(order="F")
                    k += 8 * depth
        return x0

    def _errors(self, spec: _Spec, q: np.ndarray) -> tuple[float, float | None]:
        """|tip - target| (m) and the tip axis's angle from the requested one (deg, or None)."""
        R, tip = _tip(self.robot, q, spec.tip_point)
        axis = None
        if spec.axis is not None:
            axis = float(np.degrees(np.arccos(np.clip(R[:, 0] @ spec.axis, -1, 1))))
        return float(np.linalg.norm(tip - spec.target)), axis

    @staticmethod
    def _within(spec: _Spec, out: dict) -> bool:
        return out["tip_error"] <= spec.tolerance and (out["axis_error_deg"] is None
                                                        or out["axis_error_deg"] <= AXIS_TOLERANCE_DEG)

    def _report(self, spec, planned, cert: B.HoldCertificate, q, T, load) -> dict[str, Any]:
        R, tip = _tip(self.robot, q, spec.tip_point)
        out = {"tip": tip}
        out["tip_error"], out["axis_error_deg"] = self._errors(spec, q)
        clearance = _clearance(self.robot, q, spec.obstacles)
        return {**out, "problem": planned, "reached": self._within(spec, out),
                "clear": clearance is None or clearance >= 0, "clearance": clearance,
                "payload": cert.payload, "weakest_link": cert.weakest_link,
                "binding": cert.binding, "total": float(np.sum(T)), "load": load}


def _whole(spec: _Spec, out: dict[str, Any], certified: bool) -> dict[str, Any]:
    """A whole HARP's plan (docs/guide/harp.md): the planned shape and tensions in the file's
    problem (its ``robot.inner``, ``inner_tension`` and ``locked``), its payload in the file's
    ``locked`` state by the closed form, and, deployable, the gait on it: every step of the medsnake
    cycle at every depth must hold the requirement (0: itself), by :func:`walk_gait`'s closed form.
    The gait (about 1.3 s on 20 links) runs only on a candidate that is otherwise a plan."""
    from .gait import walk_gait

    carrier = out["problem"]
    planned = replace(spec.whole, shape=carrier.shape, tensions=carrier.tensions, name=carrier.name)
    res = {"problem": planned, "deploys": None}
    if spec.whole.locked != OUTER:               # the file's state (outer: the carrier's, the same numbers)
        r = solve(planned, "closed-form")
        res.update(payload=r.payload, weakest_link=r.weakest_link, binding=r.binding)
    if spec.deployable and out["reached"] and out["clear"] and (spec.require is None or certified):
        g = walk_gait(planned, require_payload=spec.require or 0.0, method="closed-form")
        w = g.steps[g.weakest] if g.weakest is not None else None
        res["deploys"] = g.holds
        res["gait"] = {"holds": g.holds, "steps": len(g.steps), **({} if w is None else {
            k: getattr(w, k) for k in ("step", "action", "locked", "outer_links", "inner_links", "payload", "margin")})}
    return res


def _deploys(planned: Problem) -> bool:
    """Whether every shallower depth of the follow-the-leader deployment holds itself."""
    from ..model.contact import holds

    return all(bool(holds(depth_problem(planned, k).wrenches(), planned.robot, 0.0).all())
               for k in range(1, planned.robot.links))


def _numeric_state_wrenches(r, phi, theta, T, problem: Problem) -> list:
    """The numpy wrenches of the plan's :func:`blocks.state_wrenches`, in its order (the contact
    guesses): in ``worst``, the one at the box search's minimiser (:func:`_worst_exponents`)."""
    args = (problem.load_direction, problem.gravity, problem.load_point)
    on = {"load_link": payload_link_at(problem.load_link, r.links),
          "loads": BodyLoads.of(deployed(problem.loads, r.links))}
    state = problem.tendon_state
    if state != WORST or r.tendon_friction == 0:
        return [np_joint_wrenches(r, phi, theta, T, *args, tendon_state=PULLED if state == WORST else state, **on)]
    return [resolve_worst(np_joint_wrenches(r, phi, theta, T, *args, tendon_state=WORST, **on), r)]


def _worst_exponents(planned: Problem, deployable: bool) -> list[np.ndarray]:
    """The exponents s_{k,i} in [-1, 1] of T_{k,i} = T_k exp(s mu_t W_{k,i}) at the ``worst``
    state's minimising tensions T* (the closed-form box search, docs/model.md §8.5) of
    ``planned`` (k x K), and with ``deployable`` of every depth 1..n in order: the points of the
    box that a plan's program holds in one round (the certificate then searches the whole box).
    Where T_k = 0 or W_{k,i} = 0 any s gives the same tension: -1."""
    n = planned.robot.links
    out = []
    for k in range(1, n + 1) if deployable else (n,):
        p = depth_problem(planned, k) if k < n else planned
        t = problem_wrenches(p).tendons
        T = np.asarray(p.tensions, float)
        x = t.friction[..., None] * t.wraps
        with np.errstate(divide="ignore", invalid="ignore"):
            s = np.log(t.tensions / T) / x
        out.append(np.clip(np.where((x > 0) & (T > 0) & np.isfinite(s), s, -1.0), -1.0, 1.0))
    return out


def _scaled(w: B.SymbolicWrench, S) -> B.SymbolicWrench:
    """The wrench in units of S (forces) with the load term kept per newton of F."""
    return B.SymbolicWrench(w.F0 / S, w.F1 / S, w.M0 / S, w.M1 / S, w.axis)


def _problem_at(problem: Problem, q: np.ndarray, tensions: np.ndarray) -> Problem:
    n = q.size // 2
    p = B.with_solution(problem, q[:n], q[n:], tensions, chart="vector")
    return replace(p, name=(problem.name + ", planned") if problem.name else "planned")


def _clip_bend(q: np.ndarray, limit: float) -> np.ndarray:
    """Joint coordinates with |phi| <= limit exactly (IPOPT may overshoot a bound by ~1e-9)."""
    n = q.size // 2
    a, b = q[:n], q[n:]
    phi = np.hypot(a, b)
    f = np.where(phi > limit, limit / np.where(phi > 0, phi, 1.0), 1.0)
    return np.r_[a * f, b * f]


def _tip(robot, q: np.ndarray, point) -> tuple[np.ndarray, np.ndarray]:
    n = q.size // 2
    phi, theta = B.to_angles(q[:n], q[n:])
    R, O = np_link_frames(phi, theta, robot.link_length)
    return R[-1], O[-1] + R[-1] @ np.asarray(point, dtype=float)


def _clearance(robot, q: np.ndarray, obstacles: Sequence[Obstacle]) -> float | None:
    """Smallest distance between a link's surface (a capsule of radius r_o about O_{i-1} O_i)
    and an obstacle's, exact (segment-to-point distances); None without obstacles."""
    if not obstacles:
        return None
    from .validity import segment_clearance

    n = q.size // 2
    phi, theta = B.to_angles(q[:n], q[n:])
    _, O = np_link_frames(phi, theta, robot.link_length)
    return float(segment_clearance(O, np.array([o.as_row() for o in obstacles]), robot.contact_radius).min())
