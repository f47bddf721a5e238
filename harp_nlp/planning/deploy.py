"""Follow-the-leader deployment: the payload at every insertion depth, :func:`deployment`.

A HARP advances link by link, each new link taking the place the leader showed it, so at
insertion depth k the deployed snake is links 1..k of the final shape, with the tendons
ending at link k and the load at link k's load point. Each depth is its own problem: a
``k``-link robot with the first ``k`` joints of the shape, the same tensions, load and gravity
(:func:`depth_problem`). Its payload, weakest link and binding constraint come from the closed
form (docs/model.md §4-5); the weakest depth is the one with the least payload (the earliest
on a tie).

With ``require_payload``, each depth also gets the least total tension that holds that load
(:func:`harp_nlp.optimize_tensions`, certified by the closed form), each depth's program
starting from the tensions found at the depth before: consecutive depths differ by one link,
so their optimal tensions are close.
"""
from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np

from ..errors import ProblemError
from ..model import shapes
from ..model.problem import Problem
from ..options import Options
from ..solvers.solve import solve


@dataclass
class Depth:
    """One insertion depth: links 1..depth deployed."""

    depth: int
    payload: float | None            #: N at the problem's tensions (None: unbounded)
    bounded: bool
    weakest_link: int | None
    binding: str | None
    status: str
    tensions: list[float] | None = None        #: N, least total tension holding the requirement
    total_tension: float | None = None
    certified_payload: float | None = None     #: N, closed form at ``tensions``
    solver_status: str | None = None           #: of the tension program


@dataclass
class Deployment:
    """The payload along a follow-the-leader deployment."""

    name: str
    depths: list[Depth]
    weakest_depth: int | None        #: least payload at the problem's tensions
    require_payload: float | None
    tension_min: float
    tension_max: float | None
    time_s: float
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def feasible(self) -> bool:
        """Every depth solved, and (with a requirement) every depth's tensions hold it."""
        ok = all(d.status != "failed" for d in self.depths)
        if self.require_payload is not None:
            ok = ok and all(d.tensions is not None for d in self.depths)
        return ok

    @property
    def most_demanding_depth(self) -> int | None:
        """With a requirement: the depth needing the largest total tension."""
        need = [(d.total_tension, d.depth) for d in self.depths if d.total_tension is not None]
        return max(need, key=lambda x: (x[0], -x[1]))[1] if need else None

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "weakest_depth": self.weakest_depth,
                "require_payload": self.require_payload, "tension_min": self.tension_min,
                "tension_max": self.tension_max, "most_demanding_depth": self.most_demanding_depth,
                "feasible": self.feasible, "time_s": self.time_s,
                "depths": [asdict(d) for d in self.depths]}


def depth_problem(problem: Problem, depth: int) -> Problem:
    """The deployed snake at insertion ``depth``: links 1..depth of ``problem``'s shape."""
    n = problem.robot.links
    if not 1 <= depth <= n:
        raise ProblemError(f"must be between 1 and {n}, got {depth}", key="depth")
    s = problem.shape
    shape = s if depth == n else shapes.joints_deg(np.degrees(np.c_[s.phi[:depth], s.theta[:depth]]).tolist())
    name = f"{problem.name}, depth {depth}" if problem.name else f"depth {depth}"
    return replace(problem, robot=replace(problem.robot, links=depth), shape=shape, name=name)


def deployment(problem: Problem, require_payload: float | None = None, tension_min: float = 0.0,
               tension_max: float | None = None, options: Options = Options()) -> Deployment:
    """Payload, weakest link and binding constraint at every insertion depth 1..n of
    ``problem`` (and, with ``require_payload``, the least tensions within ``tension_min`` ..
    ``tension_max`` that hold it at each depth); see the module docstring."""
    from ..model import _checks as check

    start = time.perf_counter()
    if require_payload is not None:
        require_payload = check.number(require_payload, "require_payload", nonnegative=True)
    tension_min = check.number(tension_min, "tension_min", nonnegative=True)
    if tension_max is not None:
        tension_max = check.number(tension_max, "tension_max", nonnegative=True)
        if tension_max < tension_min:
            raise ProblemError(f"must be >= tension_min ({tension_min:g} N), got {tension_max:g}",
                               key="tension_max")
    depths, warm = [], problem.tensions
    for k in range(1, problem.robot.links + 1):
        pk = depth_problem(problem, k)
        r = solve(pk, "closed-form", options)
        d = Depth(depth=k, payload=r.payload, bounded=r.bounded, weakest_link=r.weakest_link,
                  binding=r.binding, status=r.status)
        if require_payload is not None:
            warm = _least_tensions(d, pk.with_tensions(list(warm)), require_payload, tension_min,
                                   tension_max, options) or warm
        depths.append(d)
    bounded = [d for d in depths if d.bounded]
    weakest = min(bounded, key=lambda d: (d.payload, d.depth)).depth if bounded else None
    return Deployment(name=problem.name, depths=depths, weakest_depth=weakest,
                      require_payload=require_payload, tension_min=tension_min,
                      tension_max=tension_max, time_s=time.perf_counter() - start)


def _least_tensions(d: Depth, warm: Problem, require: float, lo: float, hi: float | None,
                    options: Options) -> list[float] | None:
    """Fill ``d`` with the least total tension holding ``require`` (from ``warm``'s tensions);
    returns the tensions, or None where the program finds none that the closed form certifies."""
    from ..studies.optimize import optimize_tensions

    start = warm.with_tensions([min(max(t, lo), hi if hi is not None else t) for t in warm.tensions])
    opt = optimize_tensions(start, tension_min=lo, tension_max=hi, require_payload=require,
                            options=options)
    d.solver_status = opt.solver_status
    certified = opt.success and (opt.payload is None or opt.payload >= require * (1 - 1e-9))
    if not certified:
        return None
    d.tensions, d.total_tension, d.certified_payload = opt.tensions, opt.total_tension, opt.payload
    return opt.tensions
