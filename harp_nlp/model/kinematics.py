"""Forward kinematics, eqs. (1)-(5) (docs/model.md §2), vectorised over any leading batch axes.

Every operation is analytic, so complex angles give complex-step derivatives.

Link 0 is the base and its frame the world frame; joint i rotates link i about the origin
O_{i-1} of link i-1.
"""
from __future__ import annotations

import numpy as np

from .robot import Robot


def _real_or_complex(a: np.ndarray) -> np.ndarray:
    """Float (or complex, for complex-step derivatives) array of ``a``."""
    a = np.asarray(a)
    return a.astype(np.result_type(a, float), copy=False)


def rot_x(a: np.ndarray) -> np.ndarray:
    """Rx(a), shape (..., 3, 3)."""
    a = _real_or_complex(a)
    c, s, o, z = np.cos(a), np.sin(a), np.ones_like(a), np.zeros_like(a)
    return np.stack([o, z, z, z, c, -s, z, s, c], axis=-1).reshape(a.shape + (3, 3))


def rot_y(a: np.ndarray) -> np.ndarray:
    """Ry(a), shape (..., 3, 3)."""
    a = _real_or_complex(a)
    c, s, o, z = np.cos(a), np.sin(a), np.ones_like(a), np.zeros_like(a)
    return np.stack([c, z, s, z, o, z, -s, z, c], axis=-1).reshape(a.shape + (3, 3))


def joint_rotations(phi: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """R_i^{i-1} = Rx(theta_i) Ry(phi_i) Rx(-theta_i), eq. (4); shape (..., n, 3, 3)."""
    return rot_x(theta) @ rot_y(phi) @ rot_x(-np.asarray(theta))


def rotation_entries(cp, sp, ct, st) -> tuple:
    """The nine entries (row by row) of R_i^{i-1} = Rx(theta) Ry(phi) Rx(-theta), eq. (4),
    multiplied out, from cos/sin of phi and theta: any arithmetic type (numpy arrays, CasADi
    symbols)."""
    return (cp, -sp * st, sp * ct,
            sp * st, ct * ct + cp * st * st, ct * st * (1 - cp),
            -sp * ct, ct * st * (1 - cp), st * st + cp * ct * ct)


def chain(rotations, link_length, eye, zero, product=np.matmul, axis=lambda R: R[:, 0]
          ) -> tuple[list, list]:
    """The chain product of eq. (5), one joint at a time, for any arithmetic type:
    R_0 = ``eye``, O_0 = ``zero``, R_i = ``product``(R_{i-1}, R_i^{i-1}),
    O_i = O_{i-1} + L ``axis``(R_i) (the x-axis). ``rotations``: the n relative rotations.
    Returns the lists R_0..R_n and O_0..O_n. This is the one loop of the package's forward
    kinematics: :func:`link_origins` (numpy, one snake) and
    :func:`harp_nlp.planning.blocks.link_frames` (CasADi) run it; :func:`link_frames` is its
    batched numpy form (a prefix scan), equal to rounding (tests/test_planning_blocks.py)."""
    R, O = [eye], [zero]
    for rel in rotations:
        R.append(product(R[-1], rel))
        O.append(O[-1] + link_length * axis(R[-1]))
    return R, O


def link_origins(phi: np.ndarray, theta: np.ndarray, link_length: float) -> np.ndarray:
    """Link origins O_0..O_n (n+1, 3) of one snake by :func:`chain` (faster than the batched
    :func:`link_frames` for a single snake: one vectorised rotation per joint, then n small
    products)."""
    e = rotation_entries(np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta))
    rel = np.stack(e, axis=-1).reshape(np.shape(phi) + (3, 3))
    return np.array(chain(rel, link_length, np.eye(3), np.zeros(3))[1])


def link_frames(phi: np.ndarray, theta: np.ndarray, link_length: float | np.ndarray
                ) -> tuple[np.ndarray, np.ndarray]:
    """World poses of links 0..n, eq. (5): rotations (..., n+1, 3, 3), origins (..., n+1, 3).

    ``link_length``: a number, or one per problem (the batch axes ``...``).

    The chain product R_1^0 R_2^1 ... R_i^{i-1} is an inclusive prefix scan done by
    doubling (log2 n batched matmuls), and O_i = O_{i-1} + R_i^w [L, 0, 0] (eq. 4) a cumsum.
    """
    rel = joint_rotations(phi, theta)
    n = rel.shape[-3]
    world = rel.copy()
    step = 1
    while step < n:
        world[..., step:, :, :] = world[..., :-step, :, :] @ world[..., step:, :, :]
        step *= 2
    eye = np.broadcast_to(np.eye(3), rel.shape[:-3] + (1, 3, 3))
    rotations = np.concatenate([eye, world], axis=-3)
    steps = np.asarray(link_length)[..., None, None] * rotations[..., 1:, :, 0]
    origins = np.concatenate([np.zeros(rel.shape[:-3] + (1, 3)), np.cumsum(steps, axis=-2)], axis=-2)
    return rotations, origins


def to_world(rotations: np.ndarray, origins: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Body-frame ``points`` (P, 3), or (..., P, 3) per problem, of every frame in world
    coordinates: (..., m, P, 3)."""
    return origins[..., :, None, :] + np.swapaxes(rotations @ np.swapaxes(points, -1, -2)[..., None, :, :], -1, -2)


def tendon_points(robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    """Channel entry p_k and exit p'_k in a link's body frame, eqs. (1)-(2): (K, 3) each, or
    (B, K, 3) for a :class:`~harp_nlp.model.batch.RobotBatch`."""
    a = robot.tendon_angles
    r = np.asarray(robot.tendon_radius)[..., None]
    entry = np.stack([np.zeros_like(a), r * np.cos(a), r * np.sin(a)], axis=-1)
    d = np.asarray(robot.channel_length)[..., None, None]
    return entry, entry + d * np.array([1.0, 0.0, 0.0])
