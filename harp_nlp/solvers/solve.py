"""``solve(problem, method)`` and ``solve_many(problems, method)``: the entry points of every
payload solver.

Data flows one way: problem -> kinematics -> joint wrenches -> solver -> :class:`Result`.
The solvers are imported when a method is first asked for, so that a closed-form solve never
imports casadi (the NLP) or scipy (the sweep).
"""
from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterable, Sequence
from typing import Any, Protocol

import numpy as np

from ..errors import ProblemError, SolverError
from ..options import Options
from ..model.problem import Problem, expect_problem
from .result import LinkResult, Result
from ..model.robot import Robot
from ..model.inner import BOTH
from ..model.loads import BodyLoads
from ..model.states import locked_wrenches
from ..model.wrench import JointWrench, joint_wrenches, wraps_of
from .closed_form import resolve_worst
from .nlp import STACK, WarmStart, check_warm_start


class Solver(Protocol):
    method: str

    def solve(self, wrench: JointWrench, robot: Robot) -> list[LinkResult]: ...


def _nlp(options: Options) -> Solver:
    from .nlp import PayloadNLP
    return PayloadNLP.shared(options)


def _closed_form(options: Options) -> Solver:
    from .closed_form import ClosedForm
    return ClosedForm(options)


def _bisection(options: Options) -> Solver:
    from .bisection import Bisection
    return Bisection(options)


def _sweep(options: Options) -> Solver:
    from .sweep import Sweep
    return Sweep(options)


#: Method name -> solver factory (options -> solver), importing the solver's module on first use.
#: The NLP is built once per options and reused.
METHODS: dict[str, Callable[[Options], Solver]] = {
    "nlp": _nlp,
    "closed-form": _closed_form,
    "bisection": _bisection,
    "sweep": _sweep,
}


def get_solver(method: str = "nlp", options: Options = Options()) -> Solver:
    """The solver object for ``method`` (the NLP is built once per options and reused).

    Parameters
    ----------
    method : str
        A key of :data:`METHODS`.
    options : Options
        Solver options.

    Returns
    -------
    Solver
        An object with ``method`` and ``solve(wrench, robot) -> list[LinkResult]``.

    Raises
    ------
    ProblemError
        If ``method`` is unknown (key ``method``).

    Examples
    --------
    >>> import harp_nlp
    >>> p = harp_nlp.load_problem("problems/straight.yaml")
    >>> links = harp_nlp.get_solver("closed-form").solve(p.wrenches(), p.robot)
    >>> len(links), round(min(l.payload for l in links), 4)
    (20, 1.87)
    """
    try:
        factory = METHODS[method]
    except (KeyError, TypeError):
        raise ProblemError(f"unknown method {method!r} (choose from {', '.join(METHODS)})",
                           key="method") from None
    return factory(options)


def solve(problem: Problem, method: str = "nlp", options: Options = Options(),
          warm_start: WarmStart | None = None, require_payload: float | None = None) -> Result:
    """The payload of every joint and of the snake (docs/model.md §5).

    Parameters
    ----------
    problem : Problem
        The scenario.
    method : {"nlp", "closed-form", "bisection", "sweep"}
        The solver (:data:`METHODS`); all four agree (docs/guide/solving.md).
    options : Options
        Solver options.
    warm_start : WarmStart, optional
        NLP only: a handle that the caller keeps for one sequence of nearby problems; each solve
        starts from the previous solution held by that handle. ``warm_start=True`` is refused.
    require_payload : float, optional
        With ``contacts:`` only: also the least total normal force over the contacts that holds
        this load (N), ``Result.required`` (docs/model.md §3.2).

    Returns
    -------
    Result
        One :class:`LinkResult` per joint; ``time_s`` covers the wrenches and the solve.

    Raises
    ------
    ProblemError
        If ``problem`` is not a :class:`Problem` (a path is refused: read it with
        :func:`load_problem`), ``method`` is unknown or ``warm_start`` is not a handle.

    Examples
    --------
    >>> import harp_nlp
    >>> p = harp_nlp.load_problem("problems/straight.yaml")
    >>> nlp, exact = harp_nlp.solve(p), harp_nlp.solve(p, "closed-form")
    >>> round(nlp.payload, 4), abs(nlp.payload - exact.payload) < 1e-9
    (1.87, True)
    """
    problem = expect_problem(problem)
    handle = check_warm_start(warm_start)
    if handle is not None and method != "nlp":
        raise ProblemError(f"applies to method='nlp' only, not {method!r}", key="warm_start")
    if problem.contacts:                                # contacts along the body (§3.2)
        if handle is not None:
            raise ProblemError("does not apply to a problem with contacts", key="warm_start")
        from .supported import solve_supported
        return solve_supported(problem, method, options, require_payload)
    if require_payload is not None:
        raise ProblemError("applies to a problem with contacts: only (see harp_nlp.deploy and "
                           "optimize_tensions for tensions)", key="require_payload")
    if problem.robot.inner is not None and problem.locked == BOTH:
        from .both import solve_both
        return solve_both(problem, method, options)
    s = get_solver(method, options)
    start = time.perf_counter()
    wrench = problem_wrenches(problem, options)
    robot = problem.carrier
    if handle is None:
        links = s.solve(wrench, robot)
    else:
        links = s.solve(wrench, robot, warm_start=handle)
    elapsed = time.perf_counter() - start
    label_tendons(links, wrench, problem)
    return Result(links=links, method=method, time_s=elapsed, name=problem.name,
                  tendon_state=problem.tendon_state, tendon_friction=robot.tendon_friction,
                  locked=None if problem.robot.inner is None else problem.locked)


def problem_wrenches(problem: Problem, options: Options = Options()) -> JointWrench:
    """The joint wrenches that every solver solves for ``problem``: §3 with the segment tensions
    of its tendon state (docs/model.md §8), the ``worst`` state's found by the closed-form box
    search (§8.5)."""
    return resolve_worst(_finite(problem.wrenches()), problem.carrier, options)


def label_tendons(links: list[LinkResult], wrench: JointWrench, problem: Problem) -> None:
    """Each link's ``tendon_tensions`` (N) and ``wrap_deg`` (docs/model.md §8) from its wrench."""
    t = wrench.tendons
    if t is not None:
        T, W = t.tensions, t.wraps
    else:                                     # no friction: T_k all along, wraps for the record
        W = wraps_of(problem.carrier, problem.shape.phi, problem.shape.theta)
        T = np.broadcast_to(np.asarray(problem.carrier_tensions, dtype=float), W.shape)
    Wd = np.degrees(W)
    for l in links:
        l.tendon_tensions = [float(x) for x in T[l.link - 1]]
        l.wrap_deg = [float(x) for x in Wd[l.link - 1]]


def solve_many(problems: Sequence[Problem], method: str = "nlp", options: Options = Options(),
               stack: int = STACK) -> list[Result]:
    """One :class:`Result` per problem, as :func:`solve` gives it, for many problems at once.

    The wrenches of the problems that share a robot are computed in one vectorised call. With
    ``method="nlp"`` the joints of all problems go to IPOPT ``stack`` per call (default: ten
    20-link snakes; docs/performance.md), and a call that fails is solved again joint by joint,
    so that a failure is reported at the joint where it is. With ``"closed-form"`` the joints of
    all problems that share a robot are one vectorised closed-form call. The other methods solve
    the problems one by one. Payloads and statuses are those of separate solves (the NLP's to its
    tolerance; the iteration counts are those of the stacked call). Each result's ``time_s`` is
    its share of the whole call's time.

    Parameters
    ----------
    problems : sequence of Problem
        Any robots and link counts (grouped by robot).
    method : str
        As for :func:`solve`.
    options : Options
        Solver options.
    stack : int
        Joints per IPOPT call (NLP).

    Returns
    -------
    list of Result
        In the order of ``problems``.

    Raises
    ------
    ProblemError
        If ``method`` is unknown, or ``problems`` is not a sequence of :class:`Problem` (one
        problem alone is refused: :func:`solve` it, or pass ``[problem]``).

    Examples
    --------
    >>> import harp_nlp
    >>> p = harp_nlp.load_problem("problems/straight.yaml")
    >>> rs = harp_nlp.solve_many([p.with_tensions(t) for t in (10, 20, 30)], method="closed-form")
    >>> [round(r.payload, 3) for r in rs]
    [0.464, 1.027, 1.589]
    """
    if isinstance(problems, (Problem, str, os.PathLike)) or not isinstance(problems, Iterable):
        raise ProblemError(f"expected a sequence of Problems, got one {type(problems).__name__}"
                           + (" (solve(problem) solves one; or pass [problem])" if isinstance(problems, Problem)
                              else ""), key="problems")
    problems = [expect_problem(p, f"problems[{k}]") for k, p in enumerate(problems)]
    both = {k: solve(p, method, options) for k, p in enumerate(problems)
            if p.contacts or (p.robot.inner is not None and p.locked == BOTH)}   # one by one
    rest = [k for k in range(len(problems)) if k not in both]
    if both:
        done = solve_many([problems[k] for k in rest], method, options, stack) if rest else []
        out = {**both, **dict(zip(rest, done))}
        return [out[k] for k in range(len(problems))]
    s = get_solver(method, options)
    start = time.perf_counter()
    links: list[list[LinkResult] | None] = [None] * len(problems)
    groups = _by_robot(problems, options)
    if method == "nlp":
        every = s.solve_many([(w, robot) for robot, _, w in groups], stack=stack)
        for (robot, members, _), joints in zip(groups, every):
            _split(joints, members, robot.links, links)
    elif method == "closed-form":
        for robot, members, w in groups:
            _split(s.solve(w, robot), members, robot.links, links)
    else:
        for robot, members, w in groups:
            n = robot.links
            for j, k in enumerate(members):
                links[k] = s.solve(w[j * n:(j + 1) * n], robot)
    share = (time.perf_counter() - start) / max(len(problems), 1)
    for robot, members, w in groups:
        n = robot.links
        for j, k in enumerate(members):
            label_tendons(links[k], w[j * n:(j + 1) * n], problems[k])
    return [Result(links=l, method=method, time_s=share, name=p.name, tendon_state=p.tendon_state,
                   tendon_friction=p.carrier.tendon_friction,
                   locked=None if p.robot.inner is None else p.locked) for l, p in zip(links, problems)]


def _finite(wrench: JointWrench, where: str = "") -> JointWrench:
    if not all(np.isfinite(a).all() for a in (wrench.F0, wrench.M0, wrench.M1)):
        raise SolverError(f"{where}the joint wrenches are not finite: the problem's magnitudes overflow")
    return wrench


def _by_robot(problems: Sequence[Problem], options: Options = Options()) -> list[tuple[Robot, list[int], JointWrench]]:
    """The problems grouped by robot: (robot, indices, the joint wrenches of all its problems,
    one after the other, arrays (B n, 3)), computed in one vectorised call per robot."""
    members: dict[tuple[Any, ...], list[int]] = {}
    for k, p in enumerate(problems):                # the known loads' links and the payload's are shared
        key = (p.robot, p.tendon_state, p.locked, p.load_link, tuple(q.link for q in p.loads))
        members.setdefault(key, []).append(k)
    groups = []
    for (outer, state, locked, load_link, _), ks in members.items():
        ps = [problems[k] for k in ks]
        stacked = lambda attr: np.array([getattr(p, attr) for p in ps], dtype=float)  # noqa: E731
        phi, theta = np.array([p.shape.phi for p in ps]), np.array([p.shape.theta for p in ps])
        loads = _stacked_loads(ps)
        if outer.inner is None:
            w = joint_wrenches(outer, phi, theta, stacked("tensions"), stacked("load_direction"),
                               stacked("gravity"), stacked("load_point"), state, load_link=load_link,
                               loads=loads)
        else:
            w = locked_wrenches(outer, locked, phi, theta, stacked("tensions"), stacked("inner_tension"),
                                stacked("load_direction"), stacked("gravity"), stacked("load_point"), state,
                                load_link=load_link, loads=loads)
        robot = ps[0].carrier
        for j, k in enumerate(ks):
            _finite(w[j], f"problem {k}: ")
        w = w.referenced(robot.contact_radius)          # each snake's own scale floor, kept
        w = resolve_worst(w, robot, options)
        groups.append((robot, ks, w.flat()))
    return groups


def _stacked_loads(problems: Sequence[Problem]) -> BodyLoads | None:
    """The known loads of problems whose loads are on the same links, arrays (B, L, 3)."""
    first = problems[0].body_loads
    if first is None:
        return None
    every = [p.body_loads for p in problems]
    return BodyLoads(first.link, *(np.stack([getattr(b, k) for b in every]) for k in ("point", "force", "moment")))


def _split(joints: list[LinkResult], members: list[int], n: int, out: list[Any]) -> None:
    """Cut the link results of problems solved one after the other into one list per problem,
    numbering each problem's links from 1."""
    for j, k in enumerate(members):
        out[k] = joints[j * n:(j + 1) * n]
        for r in out[k]:
            r.link -= j * n


#: The old name of :func:`get_solver` (harp_nlp.deprecations): ``harp_nlp.solver`` warns; this
#: module-level one stays silent for code written against it, until the next release.
solver = get_solver
