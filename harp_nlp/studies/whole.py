"""The closed-form payload of many whole-HARP problems (docs/model.md §9): the rows of a design
study and the samples of an uncertainty run whose base problem has a ``robot.inner`` block.

Each problem is solved in its own ``locked`` state, with the numbers of
``harp_nlp.solve(problem, "closed-form")``:

- ``outer`` and ``inner``: the single-snake state is one snake (:meth:`Problem.single_snake`,
  docs/model.md §9.2), so the problems that share a carrier robot go through one call of the
  batch closed form (:func:`~harp_nlp.payload_batch`).
- ``both``: the joints decouple (§9.2), so the joints of every problem that shares the robot (and
  tendon state) go through one closed-form search over the share
  (:func:`harp_nlp.solvers.both.solve_parts`, ``method="closed-form"``), in chunks of
  :data:`CHUNK_JOINTS` joints. A problem whose robot differs (a varied ``robot.inner.friction``,
  say) is a group of its own; :data:`~harp_nlp.limits.MAX_BOTH_ROBOTS` bounds the groups and
  :data:`~harp_nlp.limits.MAX_BOTH_JOINTS` the joints.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from ..errors import ProblemError
from ..limits import MAX_BOTH_JOINTS, MAX_BOTH_ROBOTS
from ..model.inner import BOTH
from ..model.problem import Problem
from ..options import Options
from ..solvers.closed_form import payload_batch
from ..solvers.result import Result

CHUNK_JOINTS = 4000       #: joints per closed-form search over the share (bounds its (201, J) grids)


def whole_payloads(problems: Sequence[Problem], options: Options = Options()) -> dict[str, np.ndarray]:
    """``payload`` (N, inf unbounded), ``weakest_link`` (1-based, 0 unbounded) and ``binding`` of
    each problem, by the closed form in its ``locked`` state (see the module docstring).

    Raises
    ------
    ProblemError
        Beyond ``MAX_BOTH_ROBOTS`` distinct robots or ``MAX_BOTH_JOINTS`` joints with both locked.
    """
    B = len(problems)
    payload, weakest = np.full(B, np.inf), np.zeros(B, dtype=np.int64)
    binding = np.full(B, "none", dtype=object)
    groups: dict[tuple, list[int]] = {}
    for b, p in enumerate(problems):
        groups.setdefault((p.locked == BOTH, p.robot, p.tendon_state), []).append(b)
    both = [k for k in groups if k[0]]
    joints = sum(problems[groups[k][0]].robot.links * len(groups[k]) for k in both)
    if len(both) > MAX_BOTH_ROBOTS or joints > MAX_BOTH_JOINTS:
        raise ProblemError(f"with both snakes locked a study or an uncertainty run solves at most "
                           f"{MAX_BOTH_ROBOTS} distinct robots and {MAX_BOTH_JOINTS} joints (the closed-form "
                           f"search over the share); this one has {len(both)} and {joints}: use fewer "
                           "scenarios or samples, or a single-snake state (locked: outer or inner)",
                           key="locked")
    for (is_both, _, _), rows in groups.items():
        if is_both:
            for b, r in zip(rows, _both(problems, rows, options)):
                payload[b] = np.inf if r.payload is None else r.payload
                weakest[b] = r.weakest_link or 0
                binding[b] = r.binding or "none"
        else:
            res = _single(problems, rows, options)
            payload[rows], weakest[rows], binding[rows] = res["payload"], res["weakest_link"], res["binding"]
    return {"payload": payload, "weakest_link": weakest, "binding": binding.astype(str)}


def _single(problems: Sequence[Problem], rows: list[int], options: Options) -> dict[str, np.ndarray]:
    """One batch closed-form call for single-snake problems of one carrier robot."""
    ps = [problems[b].single_snake() for b in rows]
    stack = lambda f: np.array([f(p) for p in ps], dtype=float)  # noqa: E731
    return payload_batch(ps[0].robot, stack(lambda p: p.shape.phi), stack(lambda p: p.shape.theta),
                         stack(lambda p: p.tensions), stack(lambda p: p.load_direction),
                         gravity=stack(lambda p: p.gravity), load_point=stack(lambda p: p.load_point),
                         options=options, tendon_state=ps[0].tendon_state)


def _both(problems: Sequence[Problem], rows: list[int], options: Options) -> list[Result]:
    """The both-locked problems ``rows`` of one robot, their joints in closed-form searches of at
    most :data:`CHUNK_JOINTS` joints; one :class:`Result` each, as :func:`harp_nlp.solve` gives."""
    from ..solvers.both import concat_parts, single_payload, solve_parts

    robot = problems[rows[0]].robot
    outer, inner, n = robot, robot.inner.robot(robot), robot.links
    per = max(1, CHUNK_JOINTS // n)
    out = []
    for s in range(0, len(rows), per):
        chunk = [problems[b] for b in rows[s:s + per]]
        links, ends = solve_parts(concat_parts([p.shared_parts() for p in chunk]), outer, inner,
                                  "closed-form", options, robot.inner.load_share)
        for j, p in enumerate(chunk):
            mine = [_renumber(l, j * n) for l in links[j * n:(j + 1) * n]]
            out.append(Result(links=mine, method="closed-form", time_s=0.0, name=p.name,
                              tendon_state=p.tendon_state, locked=BOTH,
                              payload_single=single_payload(ends[:, j * n:(j + 1) * n])))
    return out


def _renumber(link, offset: int):
    from dataclasses import replace
    return replace(link, link=link.link - offset)
