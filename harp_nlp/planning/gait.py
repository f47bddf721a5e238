"""The follow-the-leader gait of the whole HARP, step by step: :func:`walk_gait` (docs/model.md §9.4).

CMU's ``medsnake`` steps the robot in this order (``medsnake_control.cpp``, ``advance()``):
tighten outer, loosen inner, advance inner, tighten inner, loosen outer, advance outer. At
depth k both snakes start with k links of the file's shape; the cycle takes them to k + 1:

    step  action          locked   outer links  inner links
    1     tighten outer   both     k            k
    2     loosen inner    outer    k            k
    3     advance inner   outer    k            k + 1
    4     tighten inner   both     k            k + 1
    5     loosen outer    inner    k            k + 1
    6     advance outer   inner    k + 1        k + 1

At the last depth (k = n) only steps 1 and 2 remain (nothing is left to advance), so a gait has
6 n - 4 entries. Each entry is a problem of the file's robot, tensions, load and gravity, with
the partly advanced snakes of :func:`harp_nlp.model.states.locked_wrenches` and
:func:`~harp_nlp.model.states.shared_parts`: the locked snake's joints carry, the load acts on
the distal link of the locked snake (in ``both``, the inner's, which is then ahead or level),
and the loose snake's links hang on it at their own centres of mass.

**Where the advanced snake's new distal link points (decision).** While it advances, the loose
snake is steered into the path the leader showed: its new link k + 1 takes joint k + 1 of the
file's shape, the pose it keeps once locked. So the gait's shapes are always the first links of
the file's shape, as :func:`harp_nlp.planning.deploy.depth_problem` builds them.

The entries with both snakes at full depth (steps 1 and 2 at k = n, step 6 at k = n - 1) are
:func:`harp_nlp.solve` of the file in that state, with the same method.
"""
from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np

from ..errors import ProblemError
from ..model.inner import BOTH, INNER, OUTER
from ..model.problem import Problem
from ..model.states import locked_wrenches, shared_parts
from ..options import Options
from ..solvers.result import FAILED, SLIPS_UNLOADED, LinkResult, Result

#: (step, action, locked, advanced): advanced 0 -> (k, k), 1 -> (k, k + 1), 2 -> (k + 1, k + 1)
STEPS = ((1, "tighten outer", BOTH, 0), (2, "loosen inner", OUTER, 0), (3, "advance inner", OUTER, 1),
         (4, "tighten inner", BOTH, 1), (5, "loosen outer", INNER, 1), (6, "advance outer", INNER, 2))
METHODS = ("closed-form", "nlp")


@dataclass
class GaitStep:
    """One step of the gait at one depth (see the module docstring)."""

    outer_links: int
    inner_links: int
    step: int                         #: 1-6, the cycle's order
    action: str                       #: e.g. "advance inner"
    locked: str                       #: outer, inner or both
    payload: float | None             #: N (None: unbounded or failed)
    bounded: bool
    weakest_link: int | None
    binding: str | None
    status: str                       #: solved, slips unloaded (payload 0) or failed
    payload_single: float | None = None   #: in both: the better of one snake carrying everything
    margin: float | None = None       #: payload - require_payload, N (None: unbounded or failed)


@dataclass
class Gait:
    """The payload of every step of the follow-the-leader gait at every depth.

    Attributes
    ----------
    name : str
        The problem's name.
    steps : list of GaitStep
        In the order they happen.
    weakest : int or None
        The index in ``steps`` of the least payload (the earliest on a tie; None if every step is
        unbounded or one failed).
    require_payload : float
        The load each step must hold, N (0: the robot holding itself).
    method : str
        closed-form or nlp.
    time_s : float
        Seconds.
    """

    name: str
    steps: list[GaitStep]
    weakest: int | None
    require_payload: float
    method: str
    time_s: float
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def holds(self) -> bool:
        """Every step solved and held ``require_payload``."""
        return all(s.status != FAILED and (not s.bounded or s.payload >= self.require_payload)
                   for s in self.steps)

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "method": self.method, "require_payload": self.require_payload,
                "holds": self.holds, "weakest": self.weakest, "time_s": self.time_s,
                "steps": [asdict(s) for s in self.steps]}


def walk_gait(problem: Problem, require_payload: float = 0.0, method: str = "closed-form",
              options: Options = Options()) -> Gait:
    """Every step of the medsnake cycle at every depth 1..n of ``problem``'s shape (its
    ``locked`` is ignored: the gait takes every state in turn).

    Parameters
    ----------
    problem : Problem
        The final shape, with a ``robot.inner`` block.
    require_payload : float
        The load each step must hold, N; each step's ``margin`` is its payload minus this.
    method : {"closed-form", "nlp"}
        The single-snake steps by the closed form or the NLP; the both-locked steps by the
        closed-form search over the share or by the both-locked program (docs/model.md §9.3).
    options : Options
        Solver options.

    Returns
    -------
    Gait
        6 n - 4 steps, and the weakest.

    Raises
    ------
    ProblemError
        Without ``robot.inner``, with a negative requirement or an unknown method.

    Examples
    --------
    >>> import harp_nlp
    >>> g = harp_nlp.walk_gait(harp_nlp.load_problem("problems/harp_gait.yaml"))
    >>> len(g.steps), g.steps[g.weakest].action
    (116, 'advance outer')
    """
    from ..model import _checks as check

    if problem.robot.inner is None:
        raise ProblemError("the gait needs a robot.inner block (the inner snake; every key of it is "
                           "optional)", key="robot.inner")
    require_payload = check.number(require_payload, "require_payload", nonnegative=True)
    if method not in METHODS:
        raise ProblemError(f"must be one of {', '.join(METHODS)}, got {method!r}", key="method")
    start = time.perf_counter()
    n = problem.robot.links
    steps = []
    for k in range(1, n + 1):
        for number, action, locked, advanced in STEPS:
            no, ni = (k, k) if advanced == 0 else (k, k + 1) if advanced == 1 else (k + 1, k + 1)
            if ni > n:
                continue
            r = step_result(problem, locked, no, ni, method, options)
            weakest = r.weakest
            status = (weakest.status if weakest is not None and weakest.status == SLIPS_UNLOADED else r.status)
            steps.append(GaitStep(no, ni, number, action, locked, r.payload, r.bounded, r.weakest_link,
                                  r.binding, status, r.payload_single if locked == BOTH else None,
                                  None if r.payload is None else r.payload - require_payload))
    ranked = [(s.payload, j) for j, s in enumerate(steps) if s.bounded]
    failed = any(s.status == FAILED for s in steps)
    weakest = None if failed or not ranked else min(ranked)[1]
    return Gait(problem.name, steps, weakest, require_payload, method, time.perf_counter() - start)


def step_result(problem: Problem, locked: str, outer_links: int, inner_links: int,
                method: str = "closed-form", options: Options = Options()) -> Result:
    """The payload of ``problem`` in state ``locked`` with the outer snake at ``outer_links`` and
    the inner at ``inner_links`` links of its shape (at full depth: :func:`harp_nlp.solve`)."""
    from ..solvers.both import single_payload, solve_parts

    p, robot = problem, problem.robot
    args = (robot, p.shape.phi, p.shape.theta, p.tensions, p.inner_tension)
    tail = dict(direction=p.load_direction, gravity=p.gravity, load_point=p.load_point,
                tendon_state=p.tendon_state, outer_links=outer_links, inner_links=inner_links,
                load_link=p.load_link, loads=p.body_loads)
    inner = robot.inner.robot(robot)
    start = time.perf_counter()
    if locked == BOTH:
        parts = shared_parts(*args, **tail)
        links, ends = solve_parts(parts, robot, inner, method, options, robot.inner.load_share)
        if inner_links > outer_links:                 # the inner's joints ahead: the inner's alone
            ahead = _single(problem, INNER, outer_links, inner_links, method, options)[outer_links:]
            links = links + ahead
            ends = np.c_[ends, np.tile([l.limit if l.status != FAILED else np.nan for l in ahead], (2, 1))]
        single = single_payload(ends)
        return Result(links=links, method=method, time_s=time.perf_counter() - start, name=p.name,
                      tendon_state=p.tendon_state, locked=BOTH, payload_single=single)
    links = _single(problem, locked, outer_links, inner_links, method, options)
    return Result(links=links, method=method, time_s=time.perf_counter() - start, name=p.name,
                  tendon_state=p.tendon_state, locked=locked)


def _single(problem: Problem, locked: str, outer_links: int, inner_links: int, method: str,
            options: Options) -> list[LinkResult]:
    """The link records of a single-snake state, by the carrier's solver (as :func:`harp_nlp.solve`)."""
    from ..solvers.closed_form import resolve_worst
    from ..solvers.solve import get_solver

    p, robot = problem, problem.robot
    w = locked_wrenches(robot, locked, p.shape.phi, p.shape.theta, p.tensions, p.inner_tension,
                        p.load_direction, p.gravity, p.load_point, p.tendon_state, outer_links, inner_links,
                        load_link=p.load_link, loads=p.body_loads)
    carrier = robot if locked == OUTER else robot.inner.robot(robot)
    carrier = replace(carrier, links=outer_links if locked == OUTER else inner_links)
    w = resolve_worst(w, carrier, options)
    return get_solver(method, options).solve(w, carrier)
