"""The closed-form payload against the NLP, the bisection, and its batch API."""
import numpy as np
import pytest

import harp_nlp
from harp_nlp import SOLVED, Problem, Robot, solve_batch, solve
from harp_nlp.solvers.closed_form import _polish, _quartic_roots, _roots
from harp_nlp.model.scenarios import random_feasible_problem, random_problem


def _same(a, b, rtol=1e-8, atol=1e-6):
    pa, pb = np.array(a.per_link), np.array(b.per_link)
    np.testing.assert_allclose(pa, pb, rtol=rtol, atol=atol)
    assert [l.status for l in a.links] == [l.status for l in b.links]
    assert [l.binding for l in a.links] == [l.binding for l in b.links]
    assert a.weakest_link == b.weakest_link and a.binding == b.binding


def test_closed_form_equals_nlp_on_200_random_scenarios():
    rng = np.random.default_rng(77)
    bindings = set()
    for k in range(200):
        p = random_feasible_problem(rng, tendons=3 + k % 2, links=int(rng.integers(2, 21)))
        a, c = solve(p, "nlp"), solve(p, "closed-form")
        assert a.status == SOLVED
        _same(a, c)
        bindings |= {l.binding for l in c.links}
    assert {"force slip", "torsion slip"} <= bindings


def test_closed_form_equals_bisection_including_slipping_and_unbounded_joints():
    rng = np.random.default_rng(78)
    statuses = set()
    for _ in range(150):
        p = random_problem(rng, links=int(rng.integers(1, 25)))
        c, b = solve(p, "closed-form"), solve(p, "bisection")
        _same(c, b, rtol=1e-9)
        statuses |= {l.status for l in c.links}
    assert {"solved", "slips unloaded", "unbounded"} <= statuses


def test_shipped_problems_agree_with_nlp_and_bisection(shipped):
    c = solve(shipped, "closed-form")
    _same(c, solve(shipped, "nlp"), rtol=0)
    _same(c, solve(shipped, "bisection"), rtol=0)


def test_rim_lift_off_is_found_exactly():
    # found by the random search: the contact reaches the socket's rim at 43.6 N, with F_N > 0
    rng = np.random.default_rng(1)
    found = 0
    for _ in range(400):
        p = random_problem(rng, links=int(rng.integers(1, 25)))
        c = solve(p, "closed-form")
        for l in c.links:
            if l.binding == harp_nlp.LIFT_OFF and l.F_N > 1e-3:
                b = solve(p, "bisection").links[l.link - 1]
                assert b.binding == harp_nlp.LIFT_OFF
                assert l.payload == pytest.approx(b.payload, rel=1e-9)
                assert abs(l.alpha_deg) < 1e-5          # n perpendicular to the socket axis
                found += 1
    assert found >= 3


def test_payload_batch_equals_solve_problem_by_problem():
    rng = np.random.default_rng(79)
    robot = Robot(tendon_angles_deg=(-90, 0, 90, 180), friction=0.45)
    B, n = 40, robot.links
    phi, theta = np.deg2rad(rng.uniform(-8, 8, (B, n))), rng.uniform(-np.pi, np.pi, (B, n))
    T = rng.uniform(10, 30, (B, 1)) + rng.uniform(-2, 2, (B, 4))
    u, g = rng.normal(size=(B, 3)), rng.normal(size=(B, 3))
    point = rng.uniform(-3e-3, 3e-3, (B, 3))
    out = solve_batch(robot, phi, theta, T, u, gravity=g, load_point=point, chunk=7)
    assert out["per_link"].shape == (B, n)
    for b in range(B):
        p = Problem(robot=robot, shape=harp_nlp.Shape(phi[b], theta[b], {}), tensions=tuple(T[b]),
                    load_direction=tuple(u[b]), gravity=tuple(g[b]), load_point=tuple(point[b]))
        r = solve(p, "closed-form")
        np.testing.assert_allclose(out["per_link"][b], r.per_link, rtol=1e-12, atol=0)  # rounding only
        if r.bounded:
            assert out["payload"][b] == pytest.approx(r.payload, rel=1e-12)
            assert out["weakest_link"][b] == r.weakest_link
            assert out["binding"][b] == r.binding
        else:
            assert np.isinf(out["payload"][b]) and out["weakest_link"][b] == 0


def test_ferrari_finds_every_real_root_the_companion_matrix_finds():
    rng = np.random.default_rng(80)
    c = rng.normal(size=(20000, 5)) * rng.uniform(0, 1, (20000, 5)) ** [1, 1, 1, 1, 6]
    fast, ref = _polish(c, _quartic_roots(c)), _polish(c, _roots(c))
    for i in range(len(c)):
        for x in ref[i][np.isfinite(ref[i]) & (np.abs(ref[i]) < 1e4)]:
            assert np.nanmin(np.abs(fast[i] - x)) <= 1e-9 * (1 + abs(x)), (c[i], ref[i], fast[i])
    # repeated roots: (t - 1)^4, (t^2 - 1)^2
    np.testing.assert_allclose(_quartic_roots(np.array([[1, -4, 6, -4, 1.0]])), 1.0, atol=1e-3)
    np.testing.assert_allclose(np.sort(_quartic_roots(np.array([[1, 0, -2, 0, 1.0]]))[0]),
                               [-1, -1, 1, 1], atol=1e-6)
