"""``solve(problem, method)``: the one entry point of every payload solver.

Data flows one way: problem -> kinematics -> joint wrenches -> solver -> :class:`Result`.
"""
from __future__ import annotations

import time
from typing import Protocol

import numpy as np

from .bisection import Bisection
from .closed_form import ClosedForm
from ..errors import SolverError
from .nlp import PayloadNLP
from .sweep import Sweep
from ..options import Options
from ..model.problem import Problem
from .result import LinkResult, Result
from ..model.robot import Robot
from ..model.wrench import JointWrench


class Solver(Protocol):
    method: str

    def solve(self, wrench: JointWrench, robot: Robot) -> list[LinkResult]: ...


#: Method name -> solver factory (options -> solver). Built solvers are cached by the factory.
METHODS = {
    "nlp": PayloadNLP.shared,
    "closed-form": ClosedForm,
    "bisection": Bisection,
    "sweep": Sweep,
}


def solver(method: str = "nlp", options: Options = Options()) -> Solver:
    """The solver for ``method`` (the NLP is built once per options and reused)."""
    try:
        return METHODS[method](options)
    except KeyError:
        raise ValueError(f"unknown method '{method}' (choose from {', '.join(METHODS)})") from None


def solve(problem: Problem, method: str = "nlp", options: Options = Options(),
          warm_start: bool = False) -> Result:
    """Payload of every joint and of the snake; ``time_s`` covers wrenches and solves.

    ``warm_start`` (NLP only): start IPOPT from the previous solution of a snake with as many
    joints, for a sequence of nearby problems (a planner's inner loop).
    """
    s = solver(method, options)
    start = time.perf_counter()
    extra = {"warm_start": True} if warm_start else {}
    if warm_start and method != "nlp":
        raise ValueError("warm_start applies to method='nlp' only")
    wrench = problem.wrenches()
    if not all(np.isfinite(a).all() for a in (wrench.F0, wrench.M0, wrench.M1)):
        raise SolverError("the joint wrenches are not finite: the problem's magnitudes overflow")
    links = s.solve(wrench, problem.robot, **extra)
    return Result(links=links, method=method, time_s=time.perf_counter() - start, name=problem.name)
