"""``solve(problem, method)``: the one entry point of every payload solver.

Data flows one way: problem -> kinematics -> joint wrenches -> solver -> :class:`Result`.
"""
from __future__ import annotations

import time
from typing import Protocol

from .bisection import Bisection
from .closed_form import ClosedForm
from .nlp import PayloadNLP
from .sweep import Sweep
from .options import Options
from .problem import Problem
from .result import LinkResult, Result
from .robot import Robot
from .wrench import JointWrench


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


def solve(problem: Problem, method: str = "nlp", options: Options = Options()) -> Result:
    """Payload of every joint and of the snake; ``time_s`` covers wrenches and solves."""
    s = solver(method, options)
    start = time.perf_counter()
    links = s.solve(problem.wrenches(), problem.robot)
    return Result(links=links, method=method, time_s=time.perf_counter() - start, name=problem.name)
