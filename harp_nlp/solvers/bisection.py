"""Reference payload: bisection on the closed-form slip margins (docs/model.md §4-5).

Independent of the NLP: it scans the load on a geometric grid from 0 to the load cap for the
first load at which the closed-form contact state (:func:`contact_state`) slips, then bisects
that bracket to ``Options.bisection_tol``. Vectorised over joints. Slow next to the NLP and
the closed form, exact to the bracket width: the cross-check of both.

The grid's ratio is 1 + 6.9e-3 (4000 points over twelve decades below the cap): an infeasible
window narrower than 0.7 % of its load would be stepped over.
"""
from __future__ import annotations

import numpy as np

from ..model.contact import contact_state, holds
from ..options import Options
from .result import SLIPS_UNLOADED, SOLVED, UNBOUNDED, LinkResult, link_results
from ..model.robot import Robot
from ..model.wrench import JointWrench
from .closed_form import resolve_worst

GRID_POINTS = 4000
GRID_DECADES = 12
GRID_CHUNK_POINTS = 200_000     #: (grid point, joint) pairs tested at once: ~100 MB


class Bisection:
    """The reference solver (``method="bisection"``)."""

    method = "bisection"

    def __init__(self, options: Options = Options()):
        self.options = options

    def solve(self, wrench: JointWrench, robot: Robot) -> list[LinkResult]:
        """Every joint of one snake (wrench arrays (n, 3))."""
        wrench = resolve_worst(wrench, robot, self.options)
        ro, n = robot.contact_radius, wrench.joints
        scale = wrench.scale(ro)                                     # (n,)
        top = self.options.load_cap * scale
        ramp = np.r_[0.0, np.geomspace(10.0**-GRID_DECADES, 1.0, GRID_POINTS)]
        grid = ramp[:, None] * top                                   # (G+1, n)
        first_bad = np.full(n, -1)
        rows = max(1, GRID_CHUNK_POINTS // n)                        # bounded memory
        for start in range(0, grid.shape[0], rows):                  # scan until every joint fails
            todo = np.flatnonzero(first_bad < 0)
            if not todo.size:
                break
            ok = holds(wrench.take(todo).expand(0), robot, grid[start:start + rows, todo])
            failed = ~ok.all(axis=0)
            first_bad[todo[failed]] = start + np.argmin(ok[:, failed], axis=0)

        lo = np.where(first_bad > 0, grid[np.maximum(first_bad - 1, 0), np.arange(n)], 0.0)
        hi = np.where(first_bad > 0, grid[np.maximum(first_bad, 0), np.arange(n)], 0.0)
        steps = 0
        while np.any(hi - lo > self.options.bisection_tol * np.maximum(hi, 1e-300)) and steps < 200:
            mid = 0.5 * (lo + hi)
            good = holds(wrench, robot, mid)
            lo, hi = np.where(good, mid, lo), np.where(good, hi, mid)
            steps += 1

        out = {i + 1: LinkResult(link=i + 1, status=UNBOUNDED, solver_status="bisection")
               for i in np.flatnonzero(first_bad < 0)}
        found = np.flatnonzero(first_bad >= 0)
        if found.size:
            w = wrench.take(found)
            F, M = w.at(lo[found])
            state = contact_state(F, M, ro, w.axis)
            statuses = np.where(first_bad[found] == 0, SLIPS_UNLOADED, SOLVED)
            for r in link_results(found + 1, lo[found], state, robot, w, list(statuses),
                                  solver_status=["bisection"] * found.size,
                                  iterations=[steps] * found.size):
                out[r.link] = r
        return [out[i + 1] for i in range(n)]
