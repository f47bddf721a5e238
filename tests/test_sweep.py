"""The paper's sweep: a step below the exact payload, reproducible, and counting its work."""
import numpy as np

import harp_nlp
from harp_nlp import Problem, Robot, solve
from harp_nlp.solvers.sweep import Sweep, contact_wrench


def test_sweep_is_within_one_step_below_the_exact_payload(shipped):
    s, c = solve(shipped, "sweep"), solve(shipped, "closed-form")
    assert s.status == harp_nlp.SOLVED
    exact, swept = np.array(c.per_link), np.array(s.per_link)
    assert np.all(swept <= exact + 1e-9)
    assert np.all(swept > exact - 0.05 - 1e-9)
    assert s.payload <= c.payload < s.payload + 0.05 + 1e-9
    assert all(l.extra["lm_solves"] >= round(l.payload / 0.05) for l in s.links)


def test_seeded_sweep_is_reproducible_and_restarts_at_the_straight_singularity():
    p = Problem(robot=Robot(links=4), tensions=(20.0, 20.0, 20.0))
    a, b = solve(p, "sweep"), solve(p, "sweep")
    assert a.per_link == b.per_link
    assert [l.extra for l in a.links] == [l.extra for l in b.links]
    # straight and unloaded, the normal sits at alpha = 90 deg, where the paper's chart is
    # singular: LM needs random restarts there, as the paper reports
    assert sum(l.extra["restarts"] for l in a.links) > 0


def test_paper_contact_wrench_balances_the_closed_form_state():
    rng = np.random.default_rng(9)
    F, M = rng.normal(size=3) * 30, rng.normal(size=3) * 0.05
    st = harp_nlp.solve_contact(F, M, 6.35e-3)
    n = st.normal
    a, b = np.arcsin(n[0]), np.arctan2(n[1], n[2])
    from harp_nlp.model.contact import contact_angles
    _, _, g = contact_angles(st, np.eye(3))
    fc, mc = contact_wrench(np.array([st.normal_force, st.friction_force, a, b, g, st.torsion]), 6.35e-3)
    np.testing.assert_allclose(fc, -F, atol=1e-10)
    np.testing.assert_allclose(mc, -M, atol=1e-12)


def test_step_is_configurable():
    p = Problem(robot=Robot(links=2), tensions=(10.0, 10.0, 10.0))
    exact = solve(p, "closed-form").per_link
    coarse = Sweep(step=0.2).solve(p.wrenches(), p.robot)
    for l, e in zip(coarse, exact):
        assert e - 0.2 - 1e-9 < l.payload <= e + 1e-9
