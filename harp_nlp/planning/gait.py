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
from ..limits import MAX_GAIT_LINKS, MAX_GAIT_NLP_LINKS
from ..model.inner import BOTH, INNER, OUTER
from ..model.problem import Problem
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

    Examples
    --------
    >>> import harp_nlp
    >>> p = harp_nlp.Problem(robot=harp_nlp.Robot(links=3, inner={}), tensions=(20, 20, 20))
    >>> g = harp_nlp.walk_gait(p)
    >>> [(s.step, s.locked, s.outer_links, s.inner_links) for s in g.steps[:3]]
    [(1, 'both', 1, 1), (2, 'outer', 1, 1), (3, 'outer', 1, 2)]
    >>> g.holds
    True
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
        """Every step solved and held ``require_payload`` (a step that slips unloaded does not hold,
        even at a requirement of 0: its payload 0 is no load held)."""
        return all(s.status not in (FAILED, SLIPS_UNLOADED) and (not s.bounded or s.payload >= self.require_payload)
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
        Without ``robot.inner``, with a negative requirement or an unknown method, or beyond
        ``MAX_GAIT_LINKS`` links (``MAX_GAIT_NLP_LINKS`` by the NLP).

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
    n = problem.robot.links
    limit = MAX_GAIT_NLP_LINKS if method == "nlp" else MAX_GAIT_LINKS
    if n > limit:                                   # about 3 n^2 joint solves
        raise ProblemError(f"walks snakes of at most {limit} links{' by the NLP' if method == 'nlp' else ''}"
                           f" (about 3 n^2 joint solves); this robot has {n}", key="robot.links")
    start = time.perf_counter()
    plan = [(number, action, locked, no, ni) for k in range(1, n + 1) for number, action, locked, advanced in STEPS
            for no, ni in [((k, k), (k, k + 1), (k + 1, k + 1))[advanced]] if ni <= n]
    # by the closed form, every both-locked step's joints in one search (the NLP: step by step,
    # so that each full-depth entry is solve's own IPOPT call)
    shared = _both_at_once(problem, [(no, ni) for _, _, locked, no, ni in plan if locked == BOTH], options) \
        if method == "closed-form" else {}
    steps = []
    for number, action, locked, no, ni in plan:
        r = step_result(problem, locked, no, ni, method, options, shared.get((no, ni)) if locked == BOTH else None)
        weakest = r.weakest
        status = (weakest.status if weakest is not None and weakest.status == SLIPS_UNLOADED else r.status)
        steps.append(GaitStep(no, ni, number, action, locked, r.payload, r.bounded, r.weakest_link,
                              r.binding, status, r.payload_single if locked == BOTH else None,
                              None if r.payload is None else r.payload - require_payload))
    ranked = [(s.payload, j) for j, s in enumerate(steps) if s.bounded]
    failed = any(s.status == FAILED for s in steps)
    weakest = None if failed or not ranked else min(ranked)[1]
    return Gait(problem.name, steps, weakest, require_payload, method, time.perf_counter() - start)


def _both_at_once(problem: Problem, counts: list[tuple[int, int]], options: Options
                  ) -> dict[tuple[int, int], tuple[list[LinkResult], np.ndarray]]:
    """The both-locked joints of every step in ``counts`` (outer, inner links) by one closed-form
    search over the share (the joints decouple, docs/model.md §9.2; each joint's numbers are its
    own): per step, its link records (numbered from 1) and its s = 1 and s = 0 payloads."""
    from ..solvers.both import concat_parts, solve_parts

    if not counts:
        return {}
    robot = problem.robot
    parts = [problem.shared_parts(no, ni) for no, ni in counts]
    links, ends = solve_parts(concat_parts(parts), robot, robot.inner.robot(robot), "closed-form", options,
                              robot.inner.load_share)
    out, at = {}, 0
    for (no, ni), q in zip(counts, parts):
        m = q.rest.joints
        out[(no, ni)] = ([replace(l, link=l.link - at) for l in links[at:at + m]], ends[:, at:at + m])
        at += m
    return out


def step_result(problem: Problem, locked: str, outer_links: int, inner_links: int,
                method: str = "closed-form", options: Options = Options(),
                both: tuple[list[LinkResult], np.ndarray] | None = None) -> Result:
    """The payload of ``problem`` in state ``locked`` with the outer snake at ``outer_links`` and
    the inner at ``inner_links`` links of its shape (at full depth: :func:`harp_nlp.solve`);
    ``both``: the both-locked joints' records and end payloads, already solved (:func:`_both_at_once`)."""
    from ..solvers.both import single_payload, solve_parts

    p, robot = problem, problem.robot
    inner = robot.inner.robot(robot)
    start = time.perf_counter()
    if locked == BOTH:
        if both is None:
            both = solve_parts(p.shared_parts(outer_links, inner_links), robot, inner, method, options,
                               robot.inner.load_share)
        links, ends = both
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

    robot = problem.robot
    w = problem.wrenches(locked, outer_links, inner_links)
    carrier = robot if locked == OUTER else robot.inner.robot(robot)
    carrier = replace(carrier, links=outer_links if locked == OUTER else inner_links)
    w = resolve_worst(w, carrier, options)
    return get_solver(method, options).solve(w, carrier)
