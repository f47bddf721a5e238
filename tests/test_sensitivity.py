"""Payload sensitivities: NLP multipliers vs closed-form implicit derivatives vs finite differences."""
import dataclasses

import numpy as np
import pytest

import harp_nlp
from harp_nlp import Problem, Robot, Shape, differentiate_payload, solve
from harp_nlp.model.scenarios import random_feasible_problem

EPS = 1e-6


def _payload_of(problem, link):
    return solve(problem, "closed-form").links[link - 1].payload


def _finite_differences(p, link):
    """Central differences of the closed-form payload of ``link`` (independent of both routes)."""
    def d(make):
        return (_payload_of(make(EPS), link) - _payload_of(make(-EPS), link)) / (2 * EPS)

    K, n = p.robot.tendons, p.robot.links
    dT = [d(lambda e, k=k: p.with_tensions([t + e * (j == k) for j, t in enumerate(p.tensions)]))
          for k in range(K)]
    dmu = d(lambda e: dataclasses.replace(p, robot=dataclasses.replace(p.robot, friction=p.robot.friction + e)))
    pick = sorted({0, link - 1, n // 2, n - 1})
    dphi = {i: d(lambda e, i=i: dataclasses.replace(p, shape=Shape(p.shape.phi + e * (np.arange(n) == i), p.shape.theta, {})))
            for i in pick}
    dth = {i: d(lambda e, i=i: dataclasses.replace(p, shape=Shape(p.shape.phi, p.shape.theta + e * (np.arange(n) == i), {})))
           for i in pick}
    return np.array(dT), dmu, dphi, dth


def _check(p):
    a, c = differentiate_payload(p, "nlp"), differentiate_payload(p, "closed-form")
    assert a.link == c.link and a.binding == c.binding
    assert a.payload == pytest.approx(c.payload, rel=1e-8)
    scale = max(1.0, np.abs(c.d_phi).max(), np.abs(c.d_theta).max())
    for x, y in ((a.d_tensions, c.d_tensions), (a.d_phi, c.d_phi), (a.d_theta, c.d_theta)):
        np.testing.assert_allclose(x, y, rtol=1e-6, atol=1e-7 * scale)
    assert a.d_friction == pytest.approx(c.d_friction, rel=1e-6, abs=1e-9)   # 0 where the rim binds
    dT, dmu, dphi, dth = _finite_differences(p, c.link)
    np.testing.assert_allclose(c.d_tensions, dT, rtol=1e-5, atol=1e-7)
    assert c.d_friction == pytest.approx(dmu, rel=1e-5, abs=1e-7)
    for i, v in dphi.items():
        assert c.d_phi[i] == pytest.approx(v, rel=1e-4, abs=1e-5 * scale)
    for i, v in dth.items():
        assert c.d_theta[i] == pytest.approx(v, rel=1e-4, abs=1e-5 * scale)
    return c


@pytest.mark.parametrize("name", ["straight", "vertical_s", "nonplanar", "straight_table2"])
def test_sensitivities_on_shipped_problems(name):
    from conftest import ROOT
    c = _check(harp_nlp.load_problem(ROOT / "problems" / f"{name}.yaml"))
    assert c.d_friction > 0                                  # more friction, more payload
    if name == "straight":
        assert c.d_tensions[0] < 0 < c.d_tensions[1]           # Table II: slacken the bottom tendon


def test_sensitivities_on_random_scenarios():
    rng = np.random.default_rng(31)
    seen = set()
    for _ in range(12):
        p = random_feasible_problem(rng, links=int(rng.integers(3, 12)))
        if solve(p, "closed-form").bounded and solve(p, "closed-form").payload > 0:
            seen.add(_check(p).binding)
    assert "force slip" in seen


def test_torsion_binding_sensitivity():
    # a tip load with a long lever arm about the axis: torsion binds
    p = Problem(robot=Robot(links=3), tensions=(20.0, 22.0, 24.0), load_direction=(0.0, 0.0, -1.0),
                load_point=(0.0, 0.05, 0.0), gravity=(0.0, 0.0, 0.0))
    assert solve(p, "closed-form").binding == harp_nlp.TORSION_SLIP
    _check(p)


def test_unbounded_payload_has_no_sensitivity():
    p = Problem(robot=Robot(links=2), tensions=(10.0, 10.0, 10.0), load_direction=(-1, 0, 0), gravity=(0, 0, 0))
    with pytest.raises(harp_nlp.SolverError, match="unbounded"):
        differentiate_payload(p)


def test_sensitivities_where_the_rim_binds():
    """Rim lift-off binding (n . x_{i-1} reaching 0 with F_N > 0): the implicit derivative of
    the rim margin in SI units needs r_o on its first term (a regression: it once gave
    dP/dT = [42.7, 20.6, 20.6] here, against [1.74, 0.60, 0.60] from the NLP and differences)."""
    p = Problem(robot=Robot(links=1, friction=2.0), tensions=(1.0, 1.0, 1.0), gravity=(0, 0, 0),
                load_point=(-0.015, 0.0, 0.0))
    link = solve(p, "closed-form").links[0]
    assert link.binding == harp_nlp.LIFT_OFF and link.F_N > 0.1    # through the rim, not F_N -> 0
    c = _check(p)
    assert np.all(np.abs(c.d_tensions) < 5)
