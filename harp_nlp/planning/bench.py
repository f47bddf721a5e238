"""``harp-nlp bench``'s timings of the planning layer: the planner's validity check (one
:class:`ValidityChecker` call against the C library's ``harp_payload``, on the snakes of
:func:`harp_nlp.studies.bench.bench_c`, in the same run) and the whole HARP's rows (both locked
against the outer snake, and the gait). They live here, in the planning layer, because the
checker and the gait do (:mod:`harp_nlp.studies` never imports a planner)."""
from __future__ import annotations

import statistics
import time
from typing import Any

from ..model.problem import Problem
from ..model.robot import Robot
from ..model.shapes import Shape
from ..studies.bench import alternate, best_round, random_snakes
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


#: The whole HARP's targets (issue 24): both locked at most 10 x the outer-only NLP per snake,
#: and a 20-link gait within 3 s on one core
HARP_TARGETS = {"both_vs_outer": 10.0, "gait_s": 3.0}


def bench_harp(problem, repeat: int = 20) -> dict:
    """Both locked against the outer snake alone, by the NLP, per snake (minimum and median of
    ``repeat // 4`` (at least 3) warm calls each, alternating, in this run), and the gait by the
    closed form and by the NLP (minimum and median of 3 alternating runs each)."""
    from .gait import walk_gait

    t_outer, t_both = alternate((problem.with_locked("outer"), problem.with_locked("both")), repeat)
    t_gait, t_gait_nlp = [], []
    for _ in range(3):                                              # min and median of 3 each
        for method, out in (("closed-form", t_gait), ("nlp", t_gait_nlp)):
            start = time.perf_counter()
            gait = walk_gait(problem, method=method)
            out.append(time.perf_counter() - start)
    gait_s = min(t_gait)
    ratio = min(t_both) / min(t_outer)
    return {"problem": problem.name, "links": problem.robot.links, "outer_nlp_ms": min(t_outer) * 1e3,
            "both_nlp_ms": min(t_both) * 1e3, "both_vs_outer": ratio, "gait_steps": len(gait.steps),
            "outer_nlp_median_ms": statistics.median(t_outer) * 1e3,
            "both_nlp_median_ms": statistics.median(t_both) * 1e3,
            "gait_closed_form_s": gait_s, "gait_nlp_s": min(t_gait_nlp),
            "gait_closed_form_median_s": statistics.median(t_gait),
            "gait_nlp_median_s": statistics.median(t_gait_nlp),
            "targets_met": {"both_vs_outer": ratio <= HARP_TARGETS["both_vs_outer"],
                            "gait_s": gait_s <= HARP_TARGETS["gait_s"]}}


def harp_table(r: dict) -> str:
    """The whole HARP's rows of the bench's text table."""
    ok = lambda key: "met" if r["targets_met"][key] else "NOT met"  # noqa: E731
    return (f"\n\nthe whole HARP, {r['problem']} ({r['links']} links), NLP per snake (min of alternating calls):"
            f"\n  both locked {r['both_nlp_ms']:.1f} ms against the outer snake alone {r['outer_nlp_ms']:.1f} ms"
            f" = {r['both_vs_outer']:.2f} x (target <= {HARP_TARGETS['both_vs_outer']:g}: {ok('both_vs_outer')});"
            f" medians {r['both_nlp_median_ms']:.1f} and {r['outer_nlp_median_ms']:.1f} ms"
            f"\n  gait, {r['gait_steps']} steps: closed form {r['gait_closed_form_s']:.2f} s (median"
            f" {r['gait_closed_form_median_s']:.2f} s; target <= {HARP_TARGETS['gait_s']:g} s: {ok('gait_s')}),"
            f" NLP {r['gait_nlp_s']:.2f} s (median {r['gait_nlp_median_s']:.2f} s)")
