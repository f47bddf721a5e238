"""Payload against tension (the paper's Figs. 6-7): one solve per tension level."""
from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from ..limits import MAX_LEVELS
from ..model import _checks as check
from ..model.problem import Problem, expect_problem
from ..solvers.solve import solve


def sweep_tensions(problem: Problem, levels: Sequence[float], offsets: Sequence[float] | None = None,
                   method: str = "nlp", progress: Callable[[float], None] = lambda f: None
                   ) -> list[dict[str, Any]]:
    """Payload at tensions T_k = level + offset_k for every level (equal tensions: offsets 0).

    Parameters
    ----------
    problem : Problem
        The robot, shape and load.
    levels : sequence of float
        Tension levels, N.
    offsets : sequence of float, optional
        Per tendon, N; ``(0, 5, 5)`` is the paper's T2 = T3 = T1 + 5 N.
    method : str
        As for :func:`solve`.
    progress : callable, optional
        Called with the fraction done.

    Returns
    -------
    list of dict
        One row per level: ``level``, ``tensions``, ``payload`` (None if unbounded),
        ``weakest_link``, ``binding``, ``status``.

    Raises
    ------
    ProblemError
        If ``problem`` is not a :class:`Problem`, ``levels`` is not 1 to ``MAX_LEVELS`` finite
        numbers, ``offsets`` not one finite number per tendon, or a tension would be negative
        (it is refused, not clipped).

    Examples
    --------
    >>> import harp_nlp
    >>> p = harp_nlp.load_problem("problems/straight.yaml")
    >>> [round(row["payload"], 3) for row in harp_nlp.sweep_tensions(p, [5, 35], method="closed-form")]
    [0.183, 1.87]
    """
    problem = expect_problem(problem)
    K = problem.robot.tendons
    levels = check.numbers(levels, "levels", min_length=1, max_length=MAX_LEVELS)
    offsets = np.zeros(K) if offsets is None else np.asarray(check.numbers(offsets, "offsets", length=K))
    rows = []
    for i, level in enumerate(levels):
        T = level + offsets
        r = solve(problem.with_tensions(T.tolist()), method)
        rows.append({"level": float(level), "tensions": T.tolist(), "payload": r.payload,
                     "weakest_link": r.weakest_link, "binding": r.binding, "status": r.status})
        if problem.contacts:                  # the supported payload, and its conservative companion
            rows[-1]["payload_unsupported"] = r.payload_unsupported
        progress((i + 1) / len(levels))
    return rows


#: The old name of :func:`sweep_tensions` (harp_nlp.deprecations): ``harp_nlp.tension_sweep`` warns; this
#: module-level one stays silent for code written against it, until the next release.
tension_sweep = sweep_tensions
