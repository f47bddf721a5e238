"""The solvers are scale-free, as the model is (docs/model.md §3-5): every force times lambda
scales every payload by lambda, every length times lambda leaves it unchanged, and a load on a
long lever (a payload tiny against the tendon forces) is still exact."""
from dataclasses import replace

import numpy as np
import pytest

from harp_nlp import LIFT_OFF, Problem, Robot, load_problem, solve_batch, shapes, solve
from harp_nlp.model.scenarios import random_feasible_problem
from conftest import ROOT

METHODS = ("nlp", "closed-form", "bisection")
K = range(-9, 10)


def scaled(p: Problem, force: float = 1.0, length: float = 1.0) -> Problem:
    """Every force (tensions, link weights) times ``force``, every length times ``length``."""
    r = p.robot
    robot = replace(r, link_mass=r.link_mass * force, com=None if r.com is None else tuple(np.multiply(r.com, length)),
                    **{k: getattr(r, k) * length for k in ("link_length", "tendon_radius", "channel_length",
                                                           "contact_radius", "ring_radius")})
    return replace(p, robot=robot, tensions=tuple(np.multiply(p.tensions, force)),
                   load_point=tuple(np.multiply(p.load_point, length)))


def _bases():
    s = load_problem(ROOT / "problems" / "horizontal_s.yaml")
    # 250 x the prototype's lengths (400 x a random robot's), so that 1e-9 .. 1e9 times them
    # stay within Robot's 1 nm .. 1e12 m; the random scenario has an offset load point, any
    # gravity and torsion binding at some joints
    h = scaled(random_feasible_problem(np.random.default_rng(2)), length=400.0)
    return [scaled(s, length=250.0), h]


@pytest.mark.parametrize("base", range(2))
def test_payloads_scale_exactly_with_forces_and_not_with_lengths(base):
    p = _bases()[base]
    ref = {m: solve(p, m) for m in METHODS}
    exact = np.array(ref["closed-form"].per_link)
    assert np.isfinite(exact).all() and (exact > 0).all()
    for m in METHODS:                   # the methods agree on the unscaled problem
        np.testing.assert_allclose(ref[m].per_link, exact, rtol=1e-9)
    bindings = {l.binding for l in ref["closed-form"].links}
    for k in K:
        for force, length in ((10.0**k, 1.0), (1.0, 10.0**k)):
            q = scaled(p, force, length)
            for m in METHODS:
                r = solve(q, m)
                np.testing.assert_allclose(np.array(r.per_link) / force, ref[m].per_link, rtol=1e-9,
                                           err_msg=f"{m}, forces x {force:g}, lengths x {length:g}")
                assert [l.status for l in r.links] == [l.status for l in ref[m].links]
                assert [l.binding for l in r.links] == [l.binding for l in ref[m].links]
    assert len(bindings) >= (1 if base == 0 else 2)


def test_tiny_payloads_on_a_long_lever_are_exact():
    # a load 1e6 m (to 1e12 m) from the tip: payloads of 3e-7 N (to 3e-13 N) against 35 N tendons
    p = load_problem(ROOT / "problems" / "horizontal_s.yaml")
    previous = None
    for lever in (1e3, 1e6, 1e9, 1e12):
        q = replace(p, load_point=(lever, 0.0, 0.0))
        c, b, n = solve(q, "closed-form"), solve(q, "bisection"), solve(q, "nlp")
        np.testing.assert_allclose(c.per_link, b.per_link, rtol=1e-9)
        # the NLP's load variable is scaled by the unit load's wrench too: relative accuracy
        np.testing.assert_allclose(n.per_link, c.per_link, rtol=1e-10)   # measured 4.4e-12
        assert [l.binding for l in c.links] == [l.binding for l in b.links]
        assert c.payload > 0 and all(l.status == "solved" for l in c.links)
        if previous is not None:        # the moment binds: payload x lever is nearly constant
            assert c.payload * lever == pytest.approx(previous, rel=1e-3)
        previous = c.payload * lever
        if lever == 1e6:
            batch = solve_batch(q.robot, q.shape.phi, q.shape.theta, q.tensions, q.load_direction,
                                  q.gravity, q.load_point)
            np.testing.assert_allclose(batch["per_link"][0], c.per_link, rtol=1e-12)


@pytest.mark.parametrize("method", METHODS)
def test_tiny_tensions_without_weight_are_not_a_vanishing_wrench(method):
    # 1e-9 N per tendon and weightless links: the payload is 1e-9 times that at 1 N
    robot = Robot(link_mass=0.0)
    p = Problem(robot=robot, shape=shapes.s_curve(20, 3.0, 90.0), tensions=(1.0, 1.2, 0.9),
                gravity=(0.0, 0.0, -9.81))
    ref = solve(p, method)
    tiny = solve(p.with_tensions([1e-9 * t for t in p.tensions]), method)
    assert ref.payload > 0 and tiny.binding == ref.binding != LIFT_OFF
    np.testing.assert_allclose(np.array(tiny.per_link) * 1e9, ref.per_link, rtol=1e-9)
