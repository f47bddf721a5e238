"""A literal, loop-by-loop implementation of eqs. (1)-(11) (docs/model.md §2-3) for cross-checks.

Deliberately naive: 4x4 homogeneous transforms multiplied one joint at a time, every force
and moment summed in a Python loop. It shares no code with harp_nlp's vectorised model.
"""
from __future__ import annotations

import math

import numpy as np


def _rx(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _ry(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def frames(phi, theta, L) -> list[np.ndarray]:
    """World transforms T_0^w = I, T_1^w, ..., T_n^w (eqs. 3-5)."""
    out = [np.eye(4)]
    for p, t in zip(phi, theta):
        R = _rx(t) @ _ry(p) @ _rx(-t)
        T = np.eye(4)
        T[:3, :3] = R
        T[:3, 3] = R @ np.array([L, 0.0, 0.0])
        out.append(out[-1] @ T)
    return out


def point(T: np.ndarray, p) -> np.ndarray:
    return (T @ np.r_[np.asarray(p, dtype=float), 1.0])[:3]


def wrench_at(robot, phi, theta, tensions, u, gravity, load_point, F: float, load_link=None, loads=()):
    """[(F_i, M_i) for i = 1..n] at load F, summed term by term; the payload on link
    ``load_link`` (default n) and the known ``loads`` (PointLoads) of docs/model.md §3.1: each on
    link k reaches the joints i <= k, with its moment about c_i = O_{i-1}."""
    Ts = frames(phi, theta, robot.link_length)
    n = len(phi)
    out = []
    for i in range(1, n + 1):
        c = Ts[i - 1][:3, 3]
        force, moment = np.zeros(3), np.zeros(3)
        for k, a_deg in enumerate(robot.tendon_angles_deg):
            a_k = math.radians(a_deg)
            p = [0.0, robot.tendon_radius * math.cos(a_k), robot.tendon_radius * math.sin(a_k)]
            p_exit = [robot.channel_length, p[1], p[2]]
            a = point(Ts[i], p)                 # entry of link i
            b = point(Ts[i - 1], p_exit)        # exit of link i-1
            tau = tensions[k] * (b - a) / np.linalg.norm(b - a)
            force += tau
            moment += np.cross(a - c, tau)
        for j in range(i, n + 1):
            w = robot.link_mass * np.asarray(gravity, dtype=float)
            force += w
            moment += np.cross(point(Ts[j], robot.center_of_mass) - c, w)
        k = n if load_link is None else load_link
        if i <= k:
            f_ext = F * np.asarray(u, dtype=float)
            force += f_ext
            moment += np.cross(point(Ts[k], load_point) - c, f_ext)
        for q in loads:
            if i <= q.link:
                f = np.asarray(q.force, dtype=float)
                force += f
                moment += np.cross(point(Ts[q.link], q.point) - c, f) + np.asarray(q.moment, dtype=float)
        out.append((force, moment))
    return out
