"""Tendon friction along the channels: wraps, segment tensions and the worst-case box search
(docs/model.md §8, the statement of record; the C library ports these functions).

A tendon turns where it leaves a link's channel and where it enters the next one. With a
tendon-channel friction coefficient mu_t, the segment crossing joint i carries (Euler-Eytelwein)

    T_{k,i} = T_k exp(sigma mu_t W_{k,i})

where W_{k,i} is the total turn of tendon k between the base and that segment
(:func:`tendon_wraps`) and sigma = -1 for ``pulled`` (last tightened: the default), +1 for
``released``. In ``worst`` any tension of the box [T_k e^{-mu_t W}, T_k e^{+mu_t W}] is possible
while the tendon sticks, and the joint's payload is the smallest over the box
(:func:`search_box_minimum`, a deterministic procedure with a bounded number of evaluations).
"""
from __future__ import annotations

from typing import Any, Callable

import numpy as np

#: The tendon states of a problem (YAML ``tendon_state``, CLI ``--tendon-state``).
PULLED, RELEASED, WORST = "pulled", "released", "worst"
TENDON_STATES = (PULLED, RELEASED, WORST)
#: sigma of T_{k,i} = T_k exp(sigma mu_t W_{k,i}) for the two states that fix the tensions.
SIGN = {PULLED: -1.0, RELEASED: 1.0}

#: The worst-case search (docs/model.md §8.5): all 2^K vertices while K <= VERTEX_TENDONS
#: (else the 2K + 2 "one tendon different" vertices), then WORST_SWEEPS sweeps of a
#: coordinate-wise golden-section search of WORST_GOLDEN evaluations per tendon, then a polish
#: of POLISH_GOLDEN evaluations along each tendon whose best tension is inside its box.
VERTEX_TENDONS = 6
WORST_SWEEPS = 1
WORST_GOLDEN = 8
POLISH_GOLDEN = 16
GOLDEN = (np.sqrt(5.0) - 1.0) / 2.0          #: 0.6180339887498949


def header(state: str | None, mu_t: float | None) -> str:
    """"; tendons pulled, mu_t = 0.1": the clause every report on a problem puts in its header
    (docs/guide/tendon-friction.md), ``None`` for "several" (measurements of several problems).
    Empty for the default, pulled and frictionless, so that frictionless reports read as they
    always did (the JSON names both always).

    Examples
    --------
    >>> header("released", 0.1), header(None, None), header("pulled", 0.0)
    ('; tendons released, mu_t = 0.1', '; tendons several, mu_t = several', '')
    """
    if state == PULLED and mu_t == 0:
        return ""
    return f"; tendons {state or 'several'}, mu_t = {'several' if mu_t is None else format(mu_t, 'g')}"


def check_state(state: Any, key: str = "tendon_state") -> str:
    """``state`` if it is one of :data:`TENDON_STATES`, else a ProblemError naming ``key``."""
    from ..errors import ProblemError
    if not isinstance(state, str) or state not in TENDON_STATES:
        raise ProblemError(f"must be one of {', '.join(TENDON_STATES)}, got {state!r}", key=key)
    return state


def turn_angle(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The angle between vectors u and v (last axis), atan2(|u x v|, u . v), in [0, pi]: accurate
    near 0, unlike acos. Complex inputs (complex-step derivatives): atan(|u x v| / u . v), plus
    pi where Re(u . v) < 0 (analytic away from 0 and pi)."""
    c = np.cross(u, v)
    cross = np.sqrt((c * c).sum(axis=-1))
    dot = (u * v).sum(axis=-1)
    if np.iscomplexobj(cross) or np.iscomplexobj(dot):
        return np.arctan(cross / dot) + np.pi * (dot.real < 0)
    return np.arctan2(cross, dot)


def tendon_wraps(entry: np.ndarray, exit_: np.ndarray, rotations: np.ndarray) -> np.ndarray:
    """W_{k,i} (rad), (..., n, K): tendon k's total turn from the base to the segment crossing
    joint i (docs/model.md §8.2).

    entry: p_{i,k}, world, (..., n, K, 3) for i = 1..n; exit_: p'_{i-1,k}, world, (..., n, K, 3);
    rotations: the world rotations of links 0..n, (..., n+1, 3, 3).

    The segment crossing joint i runs from link i-1's exit to link i's entry, s_i = entry - exit.
    It turns by angle(x_{i-1}, s_i) at link i-1's exit and by angle(s_i, x_i) at link i's entry,
    and W_{k,i} = sum_{j<=i} exit turn_j + sum_{j<=i-1} entry turn_j (no turn before link 0's
    exit: the base channel is aligned with the actuator).
    """
    s = entry - exit_
    x = rotations[..., :, :, 0][..., :, None, :]            # link axes, (..., n+1, 1, 3)
    out_turn = turn_angle(x[..., :-1, :, :], s)              # at link i-1's exit
    in_turn = turn_angle(s, x[..., 1:, :, :])                # at link i's entry
    return np.cumsum(out_turn + in_turn, axis=-2) - in_turn


def check_capstan(wraps: np.ndarray, tendon_friction: Any, key: str = "robot.tendon_friction") -> None:
    """A ProblemError naming ``key`` if a capstan exponent mu_t W_{k,i} (wraps (..., n, K) rad,
    tendon_friction a number or one per problem) is beyond :data:`~harp_nlp.limits.MAX_CAPSTAN_EXPONENT`
    (docs/model.md §8.6): checked before any exp is taken, so that no tension overflows."""
    from ..errors import ProblemError
    from ..limits import MAX_CAPSTAN_EXPONENT

    mu = np.asarray(tendon_friction).real
    exponent = mu[..., None, None] * np.asarray(wraps).real
    if exponent.size and not exponent.max() <= MAX_CAPSTAN_EXPONENT:
        at = np.unravel_index(int(np.argmax(exponent)), exponent.shape)
        where = (f"problem {at[0]}, " if exponent.ndim > 2 else "") + f"joint {at[-2] + 1}, tendon {at[-1] + 1}"
        raise ProblemError(f"the capstan exponent mu_t W = {exponent[at]:.4g} ({where}: "
                           f"{float(np.asarray(wraps).real[at]):.4g} rad of wrap) is beyond "
                           f"{MAX_CAPSTAN_EXPONENT:g}, the limit (a tension ratio e^{MAX_CAPSTAN_EXPONENT:g}"
                           " along one tendon): lower the tendon friction or bend the snake less", key=key)


def segment_tensions(tensions: np.ndarray, wraps: np.ndarray, tendon_friction: Any,
                     state: str) -> np.ndarray:
    """T_{k,i} = T_k exp(sigma mu_t W_{k,i}), (..., n, K), for ``pulled`` (sigma = -1) or
    ``released`` (+1). tensions (..., K) N; wraps (..., n, K) rad; tendon_friction a number or
    one per problem (the leading axes). A ProblemError where mu_t W is beyond the limit
    (:func:`check_capstan`)."""
    check_capstan(wraps, tendon_friction)
    mu = np.asarray(tendon_friction)[..., None, None]
    return tensions[..., None, :] * np.exp(SIGN[state] * mu * wraps)


def tension_box(tensions: np.ndarray, wraps: np.ndarray, tendon_friction: Any
                ) -> tuple[np.ndarray, np.ndarray]:
    """The sticking tendon's box [T_k e^{-mu_t W}, T_k e^{+mu_t W}] at every joint: (lo, hi),
    (..., n, K) each: the pulled and the released segment tensions."""
    return (segment_tensions(tensions, wraps, tendon_friction, PULLED),
            segment_tensions(tensions, wraps, tendon_friction, RELEASED))


def box_vertices(K: int) -> np.ndarray:
    """The vertices the worst-case search evaluates, as 0/1 rows (1: the box's upper end), in
    their fixed order: every v = 0..2^K-1 with bit k of v for tendon k while K <=
    :data:`VERTEX_TENDONS`; else all-lower, all-upper, then for k = 0..K-1 tendon k alone
    upper, then for k = 0..K-1 tendon k alone lower. Row 0 is ``pulled``."""
    if K <= VERTEX_TENDONS:
        v = np.arange(2 ** K)
        return ((v[:, None] >> np.arange(K)) & 1).astype(float)
    eye = np.eye(K)
    return np.vstack([np.zeros(K), np.ones(K), eye, 1.0 - eye])


def search_evaluations(K: int, sweeps: int = WORST_SWEEPS, golden: int = WORST_GOLDEN,
                       polish: int = 0) -> int:
    """Closed-form evaluations of the worst-case search per joint: vertices + sweeps K golden,
    and at most K ``polish`` more (the polish of step 3, only along tendons whose best tension
    is inside its box: pass ``POLISH_GOLDEN`` for the most a joint can take)."""
    return len(box_vertices(K)) + sweeps * K * golden + K * polish


def polish_half_width(golden: int = WORST_GOLDEN) -> float:
    """The polish interval's half width as a fraction of the box, GOLDEN^(golden - 2): the width
    of step 2's last bracket, the product taken one factor at a time (so C gets the same bits)."""
    h = 1.0
    for _ in range(golden - 2):
        h *= float(GOLDEN)
    return h


def search_box_minimum(payload: Callable[[np.ndarray, Any], np.ndarray], lo: np.ndarray, hi: np.ndarray,
                       sweeps: int = WORST_SWEEPS, golden: int = WORST_GOLDEN, polish: int = POLISH_GOLDEN
                       ) -> tuple[np.ndarray, np.ndarray]:
    """The smallest payload found over each joint's tension box, and the tensions attaining it
    (docs/model.md §8.5): deterministic, with :func:`search_evaluations` evaluations per joint
    plus the polish's, and no tolerance.

    ``payload(T, rows)``: T (m', c, K) N -> payloads (m', c) N (inf: unbounded), one candidate
    tension vector per joint of ``rows`` (``slice(None)``: all m joints; else an index array)
    and column; lo, hi: (m, K). Returns (T*, P*), (m, K) and (m,).

    1. Vertices: P at every row of :func:`box_vertices` (one call, c = vertex count); the best is
       the first with the smallest payload (row 0, pulled, on a tie).
    2. For each of ``sweeps`` sweeps, for k = 0..K-1: a golden-section search of ``golden``
       evaluations on T_k in [lo_k, hi_k], the other tensions at the current best. Interior
       points x1 = b - g (b - a), x2 = a + g (b - a) (g = (sqrt 5 - 1)/2); keep [a, x2] if
       P(x1) < P(x2) (strict), else [x1, b]; one new point per step. The best point moves to
       an evaluated point only if its payload is strictly smaller.
    3. Polish, for k = 0..K-1, at the joints whose best T*_k is strictly inside (lo_k, hi_k) (a
       minimum inside the box along tendon k, which step 2 brackets only to g^(golden-2) of the
       box): a golden section of ``polish`` evaluations on T*_k +- h (hi_k - lo_k), clipped to
       the box, h = :func:`polish_half_width`, accepted as in step 2. It closes the bracketing
       gap (the payload is flat at the minimum: the gap falls as the square of the bracket).
    """
    m, K = lo.shape
    corners = box_vertices(K)
    T_all = np.where(corners[None, :, :] == 1.0, hi[:, None, :], lo[:, None, :])
    P_all = payload(T_all, slice(None))
    first = np.argmin(P_all, axis=1)
    best_T, best_P = T_all[np.arange(m), first].copy(), P_all[np.arange(m), first].copy()

    def section(k: int, rows: Any, a: np.ndarray, b: np.ndarray, evaluations: int) -> None:
        """A golden section of ``evaluations`` on T_k in [a, b] at the joints ``rows``, then
        T*, P* moved to its strictly better points in evaluation order."""
        def at(x: np.ndarray) -> np.ndarray:
            T = best_T[rows].copy()
            T[:, k] = x
            return payload(T[:, None, :], rows)[:, 0]

        x1, x2 = b - GOLDEN * (b - a), a + GOLDEN * (b - a)
        p1, p2 = at(x1), at(x2)
        seen = [(x1, p1), (x2, p2)]
        for _ in range(evaluations - 2):
            left = p1 < p2                                    # the minimum is in [a, x2]
            a, b = np.where(left, a, x1), np.where(left, x2, b)
            x1n = np.where(left, b - GOLDEN * (b - a), x2)
            x2n = np.where(left, x1, a + GOLDEN * (b - a))
            new = np.where(left, x1n, x2n)
            p = at(new)
            x1, x2 = x1n, x2n
            p1, p2 = np.where(left, p, p2), np.where(left, p1, p)
            seen.append((new, p))
        Tk, Pk = best_T[rows, k], best_P[rows]                # copies (rows may be an index array)
        for x, p in seen:                                     # evaluation order: deterministic
            better = p < Pk
            Tk, Pk = np.where(better, x, Tk), np.where(better, p, Pk)
        best_T[rows, k], best_P[rows] = Tk, Pk

    for _ in range(sweeps):
        for k in range(K):
            if (hi[:, k] > lo[:, k]).any() and golden >= 2:
                section(k, slice(None), lo[:, k].copy(), hi[:, k].copy(), golden)
    if polish >= 2:
        h = polish_half_width(golden)
        for k in range(K):
            inner = np.flatnonzero((best_T[:, k] > lo[:, k]) & (best_T[:, k] < hi[:, k]))
            if inner.size:
                half = h * (hi[inner, k] - lo[inner, k])
                section(k, inner, np.maximum(lo[inner, k], best_T[inner, k] - half),
                        np.minimum(hi[inner, k], best_T[inner, k] + half), polish)
    return best_T, best_P
