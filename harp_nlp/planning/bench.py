"""``harp-nlp bench``'s timing of the planner's validity check: one :class:`ValidityChecker`
call against the C library's ``harp_payload``, on the snakes of
:func:`harp_nlp.studies.bench.bench_c`, in the same run. It lives here, in the planning layer,
because the checker does (:mod:`harp_nlp.studies` never imports a planner)."""
from __future__ import annotations

from typing import Any

from ..model.problem import Problem
from ..model.robot import Robot
from ..model.shapes import Shape
from ..studies.bench import best_round, random_snakes
from .validity import ValidityChecker


def time_checker(c: dict[str, Any] | None, seed: int = 0, robot: Robot = Robot()) -> dict[str, Any] | None:
    """Add ``checker_per_call_s`` and ``checker_vs_c`` to ``c``, the record of
    :func:`~harp_nlp.studies.bench.bench_c` (its ``snakes`` and ``repeat``; ``seed`` and
    ``robot`` as given to it): one checker call per snake in turn, best of ``repeat`` rounds.

    Returns
    -------
    dict or None
        ``c`` itself, with the two keys; None stays None (no compiled kernel).
    """
    if c is None:
        return None
    phi, theta, T, u = random_snakes(c["snakes"], seed, robot)
    checker = ValidityChecker(Problem(robot=robot, shape=Shape(phi[0], theta[0], {}), tensions=tuple(T[0]),
                                      load_direction=tuple(u[0])), require_payload=0.0)
    c["checker_per_call_s"] = best_round(lambda k: checker(phi[k], theta[k]), c["snakes"], c["repeat"])
    c["checker_vs_c"] = c["checker_per_call_s"] / c["c_per_snake_s"]
    return c
