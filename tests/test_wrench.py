import numpy as np
import pytest

from harp_nlp import Robot, solve_contact, compute_joint_wrenches
from harp_nlp.model.scenarios import random_problem
from reference import wrench_at


def test_matches_literal_equations_on_random_problems():
    rng = np.random.default_rng(11)
    for _ in range(15):
        p = random_problem(rng, links=int(rng.integers(1, 12)))
        w = p.wrenches()
        for F in (0.0, 1.7, 40.0):
            Fv, Mv = w.at(F)
            ref = wrench_at(p.robot, p.shape.phi, p.shape.theta, p.tensions, p.load_direction,
                            p.gravity, p.load_point, F)
            np.testing.assert_allclose(Fv, [f for f, _ in ref], rtol=0, atol=1e-11)
            np.testing.assert_allclose(Mv, [m for _, m in ref], rtol=0, atol=1e-13)


def test_batch_equals_one_problem_at_a_time():
    rng = np.random.default_rng(12)
    probs = [random_problem(rng, tendons=3) for _ in range(4)]
    r = probs[0].robot
    w = compute_joint_wrenches(r, np.stack([p.shape.phi for p in probs]), np.stack([p.shape.theta for p in probs]),
                       np.stack([p.tensions for p in probs]), np.stack([p.load_direction for p in probs]),
                       np.stack([p.gravity for p in probs]), np.stack([p.load_point for p in probs]))
    for b, p in enumerate(probs):
        one = compute_joint_wrenches(r, p.shape.phi, p.shape.theta, p.tensions, p.load_direction, p.gravity,
                             p.load_point)
        for name in ("F0", "F1", "M0", "M1", "frame"):
            np.testing.assert_allclose(getattr(w, name)[b], getattr(one, name), atol=1e-15)


def test_straight_equal_tensions_no_gravity_pure_compression():
    r, T = Robot(), 20.0
    w = compute_joint_wrenches(r, np.zeros(20), np.zeros(20), [T] * 3, [0, 0, -1], gravity=[0, 0, 0])
    s = solve_contact(w.F0, w.M0, r.contact_radius, w.axis)
    np.testing.assert_allclose(s.normal_force, 3 * T, rtol=1e-14)
    np.testing.assert_allclose(s.friction_force, 0.0, atol=1e-12)
    np.testing.assert_allclose(s.torsion, 0.0, atol=1e-14)
    np.testing.assert_allclose(s.normal, np.tile([1.0, 0, 0], (20, 1)), atol=1e-14)


def test_gravity_counts_links_i_to_n_only():
    r = Robot(links=5, link_mass=2e-3)
    g = np.array([0.0, 0.0, -9.81])
    w = compute_joint_wrenches(r, np.zeros(5), np.zeros(5), [0, 0, 0], [0, 0, -1], gravity=g)
    np.testing.assert_allclose(w.F0, np.outer(np.arange(5, 0, -1), r.link_mass * g), atol=1e-15)
    # joint 1 of a straight snake: links j = 1..5 with centres at (j - 1/2) L
    arm = (np.arange(1, 6) - 0.5) * r.link_length
    assert w.M0[0, 1] == pytest.approx(np.sum(arm) * r.link_mass * 9.81, rel=1e-13)


def test_tendons_pull_the_links_together():
    # erratum to eqs. (6), (8): the tendon force on the distal sub-chain points to the base
    w = compute_joint_wrenches(Robot(), np.full(20, 0.05), np.zeros(20), [10, 20, 30], [0, 0, -1], [0, 0, 0])
    assert np.all(np.einsum("ni,ni->n", w.F0, w.axis) < -59.0)
