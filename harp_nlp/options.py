"""Solver options, one frozen (hashable) object shared by every solver."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from .errors import ProblemError
from .limits import MAX_LOAD_CAP


@dataclass(frozen=True)
class Options:
    """Options of the payload solvers.

    Parameters
    ----------
    tol : float
        IPOPT's tolerance (scaled variables).
    max_iter : int
        IPOPT's iteration limit.
    load_cap : float
        Loads above ``load_cap * scale`` (``scale`` = the joint's unloaded wrench as a force,
        :attr:`JointWrench.scale`) are not explored; a joint that holds up to there is reported
        *unbounded*. 1e3 means a thousand times the tendon force it carries; at most
        ``MAX_LOAD_CAP`` (1e6).
    print_level : int
        IPOPT's output (0: none).
    bisection_tol : float
        Relative tolerance of the bisection reference.

    Raises
    ------
    ProblemError
        If an option is out of range.

    Examples
    --------
    >>> import harp_nlp
    >>> p = harp_nlp.load_problem("problems/straight.yaml")
    >>> r = harp_nlp.solve(p, options=harp_nlp.Options(max_iter=100))
    >>> round(r.payload, 4)
    1.87
    """

    tol: float = 1e-12               #: IPOPT ``tol`` on the scaled NLP
    max_iter: int = 300              #: IPOPT ``max_iter``
    load_cap: float = 1e3            #: see above
    print_level: int = 0             #: IPOPT ``print_level`` (0 silent .. 12)
    bisection_tol: float = 1e-12     #: relative width at which the bisection stops

    def __post_init__(self) -> None:
        # checked like a problem file (ground layer: the check is written out, not imported)
        def bad(name: str, why: str) -> None:
            raise ProblemError(f"{why}, got {getattr(self, name)!r}", key=f"options.{name}")

        for name in ("tol", "load_cap", "bisection_tol"):
            x = getattr(self, name)
            if isinstance(x, bool) or not isinstance(x, (int, float)) or not 0 < x < math.inf:
                bad(name, "must be a finite number > 0")
        if self.load_cap > MAX_LOAD_CAP:
            bad("load_cap", f"must be at most {MAX_LOAD_CAP:g} (harp_nlp.limits.MAX_LOAD_CAP)")
        for name, lo, hi in (("max_iter", 1, 10**6), ("print_level", 0, 12)):
            x = getattr(self, name)
            if isinstance(x, bool) or not isinstance(x, int) or not lo <= x <= hi:
                bad(name, f"must be a whole number in [{lo}, {hi}]")

    def ipopt(self) -> dict[str, Any]:
        """The ``nlpsol`` options for IPOPT."""
        return {
            "ipopt.tol": self.tol,
            "ipopt.constr_viol_tol": self.tol,
            "ipopt.max_iter": self.max_iter,
            "ipopt.print_level": self.print_level,
            "ipopt.sb": "yes",
            "print_time": False,
        }
