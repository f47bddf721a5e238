"""The NLP against the closed form, an independent bisection, and physical invariants."""
import dataclasses

import numpy as np
import pytest

import harp_nlp
from harp_nlp import SOLVED, Problem, Robot, solve_contact, shapes, solve
from harp_nlp.model.scenarios import random_feasible_problem
from conftest import ROOT


def payloads(result):
    return np.array(result.per_link)


def test_equilibrium_residual_vanishes_on_shipped_problems(shipped):
    res = solve(shipped)
    assert res.status == SOLVED
    assert max(l.residual for l in res.links if l.residual is not None) < 1e-8
    assert all(l.solver_status == "Solve_Succeeded" for l in res.links if l.status == SOLVED)


def test_nlp_contact_state_equals_closed_form(shipped):
    res, w = solve(shipped), shipped.wrenches()
    for l in res.links:
        j = w.joint(l.link - 1)
        F, M = j.at(l.payload)
        cf = solve_contact(F, M, shipped.robot.contact_radius, j.axis)
        assert l.F_N == pytest.approx(float(cf.normal_force), rel=1e-8)
        assert l.F_f == pytest.approx(float(cf.friction_force), rel=1e-8)
        assert l.M_t == pytest.approx(float(cf.torsion), abs=1e-8 * shipped.robot.torsion_friction * l.F_N)
        assert l.residual < 1e-8


def test_nlp_equals_bisection_link_by_link(shipped):
    a, b = solve(shipped, "nlp"), solve(shipped, "bisection")
    np.testing.assert_allclose(payloads(a), payloads(b), rtol=0, atol=1e-6)
    assert [l.binding for l in a.links] == [l.binding for l in b.links]
    assert a.weakest_link == b.weakest_link


def test_random_feasible_scenarios_solve_without_restarts():
    rng = np.random.default_rng(2024)
    for _ in range(40):
        p = random_feasible_problem(rng)
        a, b = solve(p, "nlp"), solve(p, "bisection")
        assert a.status == SOLVED, [l.solver_status for l in a.links]
        assert all(l.solver_status == "Solve_Succeeded" for l in a.links if l.status == SOLVED)
        np.testing.assert_allclose(payloads(a), payloads(b), rtol=1e-8, atol=1e-6)
        assert [l.binding for l in a.links] == [l.binding for l in b.links]


def test_payload_proportional_to_tension_without_gravity(shipped):
    p = dataclasses.replace(shipped, gravity=(0.0, 0.0, 0.0))
    one = solve(p)
    two = solve(p.with_tensions([2 * t for t in p.tensions]))
    np.testing.assert_allclose(payloads(two), 2 * payloads(one), rtol=1e-8)


def test_rotating_tendons_and_load_by_120_deg_leaves_payload_unchanged():
    rot = harp_nlp.model.kinematics.rot_x(np.deg2rad(120.0))
    base = Problem(tensions=(25.0, 30.0, 35.0), load_direction=(0.3, 0.2, -0.9),
                   load_point=(0.0, 1e-3, 2e-3), gravity=(0.0, 0.0, 0.0))
    turned = dataclasses.replace(
        base, robot=Robot(tendon_angles_deg=(30.0, 150.0, 270.0)),
        load_direction=tuple(rot @ base.load_direction), load_point=tuple(rot @ base.load_point))
    a, b = solve(base), solve(turned)
    np.testing.assert_allclose(payloads(b), payloads(a), rtol=1e-9)
    # and it is not a symmetry of the unrotated load: the check can fail
    c = solve(dataclasses.replace(base, robot=turned.robot))
    assert abs(c.payload - a.payload) > 1e-3


def test_straight_weakest_link_is_link_1_and_near_paper_at_35N():
    problem = harp_nlp.load_problem(ROOT / "problems/straight.yaml")
    assert problem.tensions == (35.0, 35.0, 35.0)
    res = solve(problem)
    assert res.weakest_link == 1 and res.binding == harp_nlp.FORCE_SLIP
    # the paper measured about 1.9 N at T = 35 N (Fig. 6a)
    assert res.payload == pytest.approx(1.9, abs=0.15)
    # payload falls from base to tip along a straight snake: the lever arm shrinks
    assert np.all(np.diff(payloads(res)) > 0)


def test_payload_rises_with_friction():
    values = [solve(Problem(robot=Robot(friction=mu), tensions=(20.0,) * 3)).payload
              for mu in (0.2, 0.4, 0.58, 0.8, 1.2)]
    assert np.all(np.diff(values) > 0)


@pytest.mark.parametrize("shape", [shapes.straight(20), shapes.s_curve(20, 3, 0, 10)], ids=["straight", "vertical_s"])
@pytest.mark.parametrize("t1", [5.0, 15.0, 30.0])
def test_table2_unequal_tensions_hold_more_than_all_at_t1_plus_5(shape, t1):
    p = Problem(shape=shape, tensions=(t1, t1 + 5, t1 + 5))
    assert solve(p).payload > solve(p.with_tensions(t1 + 5)).payload


def test_repeated_solves_reuse_one_solver_and_are_deterministic(shipped):
    assert harp_nlp.get_solver("nlp") is harp_nlp.get_solver("nlp")
    a, b = solve(shipped).to_dict(), solve(shipped).to_dict()
    a.pop("time_s"), b.pop("time_s")
    assert a == b


def test_joint_that_slips_unloaded_reports_zero_and_is_the_weakest():
    # no tension: the links cannot hold a horizontal snake under its own weight
    res = solve(Problem(tensions=(0.0, 0.0, 0.0)))
    assert res.payload == 0.0 and res.weakest_link == 1
    assert all(l.status == harp_nlp.SLIPS_UNLOADED for l in res.links)
