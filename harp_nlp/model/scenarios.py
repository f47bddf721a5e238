"""Random problems for tests, examples and benchmarks: seeded, so every run sees the same.

A *feasible* scenario is one whose snake holds its shape unloaded: every joint passes the
closed-form no-slip test at F = 0 (docs/model.md §4). Infeasible draws are redrawn.
"""
from __future__ import annotations

import numpy as np

from .contact import holds
from .problem import Problem
from .robot import Robot
from .shapes import Shape


def random_problem(rng: np.random.Generator, links: int = 20, max_bend_deg: float = 8.0,
                   tendons: int | None = None) -> Problem:
    """One random scenario: robot near the prototype, 3 or 4 tendons, any gravity and load.

    Lengths vary about docs/model.md §7 by up to a factor ~2, mu_f in [0.2, 1], tensions in
    [5, 40] N, per-joint bends up to ``max_bend_deg`` in any direction, the load point within
    5 mm of the distal origin.
    """
    K = int(rng.choice([3, 4])) if tendons is None else tendons
    pattern = np.arange(K) * 360.0 / K - 90.0 + rng.uniform(-15, 15, K) * (rng.random() < 0.5)
    L = rng.uniform(6e-3, 12e-3)
    robot = Robot(links=links, link_length=L, tendon_radius=rng.uniform(3e-3, 6e-3),
                  channel_length=L * rng.uniform(0.3, 0.8), contact_radius=rng.uniform(4e-3, 8e-3),
                  ring_radius=rng.uniform(3e-3, 6e-3), friction=rng.uniform(0.2, 1.0),
                  link_mass=rng.uniform(0.0, 3e-3), tendon_angles_deg=tuple(pattern))
    phi = np.deg2rad(rng.uniform(-max_bend_deg, max_bend_deg, links))
    theta = rng.uniform(-np.pi, np.pi, links)
    shape = Shape(phi, theta, {"joints_deg": np.rad2deg(np.c_[phi, theta]).tolist()})
    direction = rng.normal(size=3)
    gravity = rng.normal(size=3)
    return Problem(robot=robot, shape=shape, tensions=tuple(rng.uniform(5.0, 40.0, K)),
                   load_direction=tuple(direction), load_point=tuple(rng.uniform(-5e-3, 5e-3, 3)),
                   gravity=tuple(9.81 * gravity / np.linalg.norm(gravity)), name="random")


def random_feasible_problem(rng: np.random.Generator, links: int = 20, **kwargs) -> Problem:
    """A :func:`random_problem` whose every joint holds unloaded (drawn again until it does)."""
    while True:
        p = random_problem(rng, links, **kwargs)
        if holds(p.wrenches(), p.robot, 0.0).all():
            return p
