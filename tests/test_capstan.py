"""Tendon friction along the channels (docs/model.md §8, issue 15).

The references here share no code with harp_nlp's model: wraps from planar headings by hand,
wrenches from tests/reference.py's loop-by-loop statics with the segment tensions put in.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

import harp_nlp
from harp_nlp import Robot, load_problem, solve
from harp_nlp.model import tendons as capstan
from harp_nlp.model.wrench import JointWrench, joint_wrenches
from harp_nlp.solvers.closed_form import first_slip, resolve_worst

import reference
from conftest import ROOT

BENT = ["vertical_s", "horizontal_s", "nonplanar"]


def with_friction(p: harp_nlp.Problem, mu: float, state: str = "pulled") -> harp_nlp.Problem:
    return replace(p, robot=replace(p.robot, tendon_friction=mu), tendon_state=state)


# -- geometry by hand ------------------------------------------------------------------------
def test_two_link_planar_wraps_by_hand():
    """A 2-link bend in the x-z plane: every tendon's path stays in a plane y = const, so each
    direction has a heading h(v) = atan2(-v_z, v_x) and each turn is a difference of headings."""
    r = Robot(links=2)
    L, d, rad = r.link_length, r.channel_length, r.tendon_radius
    phi1, phi2 = math.radians(4.0), math.radians(-7.0)
    psi = [0.0, phi1, phi1 + phi2]                       # heading of links 0, 1, 2
    x = [np.array([math.cos(p), 0.0, -math.sin(p)]) for p in psi]
    z = [np.array([math.sin(p), 0.0, math.cos(p)]) for p in psi]
    O = [np.zeros(3), L * x[1], L * x[1] + L * x[2]]
    head = lambda v: math.atan2(-v[2], v[0])  # noqa: E731
    W = np.empty((2, 3))
    for k, a_deg in enumerate(r.tendon_angles_deg):
        a = math.radians(a_deg)
        entry = lambda j: O[j] + rad * math.cos(a) * np.array([0, 1.0, 0]) + rad * math.sin(a) * z[j]  # noqa: E731
        exit_ = lambda j: entry(j) + d * x[j]  # noqa: E731
        s1, s2 = entry(1) - exit_(0), entry(2) - exit_(1)
        assert abs(s1[1]) < 1e-15 and abs(s2[1]) < 1e-15          # planar indeed
        W[0, k] = abs(head(s1) - psi[0])
        W[1, k] = abs(head(s1) - psi[0]) + abs(psi[1] - head(s1)) + abs(head(s2) - psi[1])
    mu, T = 0.2, np.array([30.0, 20.0, 25.0])
    w = joint_wrenches(replace(r, tendon_friction=mu), [phi1, phi2], [0.0, 0.0], T, (0, 0, -1.0))
    assert np.allclose(w.tendons.wraps, W, rtol=1e-12, atol=1e-15)
    assert np.allclose(w.tendons.tensions, T * np.exp(-mu * W), rtol=1e-12)


def test_wrench_uses_the_segment_tensions():
    """harp_nlp's wrench with friction = the loop-by-loop reference statics with T_{k,i}."""
    p = with_friction(load_problem(ROOT / "problems" / "nonplanar.yaml"), 0.15, "released")
    w = p.wrenches()
    T_seg = w.tendons.tensions
    for i in range(p.robot.links):
        ref = reference.wrench_at(p.robot, p.shape.phi, p.shape.theta, T_seg[i], p.load_direction,
                                  p.gravity, p.load_point, 0.0)[i]
        assert np.allclose(w.F0[i], ref[0], rtol=1e-12, atol=1e-12)
        assert np.allclose(w.M0[i], ref[1], rtol=1e-12, atol=1e-14)
    assert np.allclose(T_seg, np.asarray(p.tensions) * np.exp(0.15 * w.tendons.wraps), rtol=1e-14)


def test_turn_angle_is_accurate_near_zero():
    e = 1e-9
    u, v = np.array([1.0, 0, 0]), np.array([math.cos(e), math.sin(e), 0])
    assert capstan.turn_angle(u, v) == pytest.approx(e, rel=1e-12)
    assert capstan.turn_angle(u, -u) == pytest.approx(math.pi)


# -- the box search --------------------------------------------------------------------------
def test_box_search_on_a_function_with_an_interior_minimum():
    """Golden-section refinement finds an interior minimum that no vertex has: a separable
    bowl, exact minimum known."""
    lo, hi = np.array([[1.0, 2.0, 0.5]]), np.array([[3.0, 5.0, 0.9]])
    centre = np.array([2.2, 2.6, 0.7])
    f = lambda T: 1.0 + ((T - centre) ** 2).sum(axis=-1)  # noqa: E731
    calls = []
    T, P = capstan.search_box_minimum(lambda T: calls.append(T.shape[1]) or f(T), lo, hi)
    assert sum(calls) == capstan.search_evaluations(3) == 32
    assert P[0] == pytest.approx(f(T)[0]) and P[0] < f(np.stack([lo, hi]))[..., 0].min()
    assert np.allclose(T[0], centre, atol=0.03 * (hi - lo)[0])     # 0.618^6 of each interval


def test_box_vertices_order():
    v = capstan.box_vertices(3)
    assert v.shape == (8, 3) and (v[0] == 0).all() and (v[-1] == 1).all() and list(v[1]) == [1, 0, 0]
    assert capstan.box_vertices(8).shape == (18, 8)


@pytest.mark.parametrize("name", BENT)
@pytest.mark.parametrize("mu", [0.05, 0.2])
def test_worst_below_pulled_released_and_a_dense_grid(name, mu):
    """worst <= pulled, <= released at every joint, and <= the minimum over a 13^3 grid of each
    joint's box (computed from the reference statics, not the package's wrench); its tensions
    reproduce its payload."""
    p = load_problem(ROOT / "problems" / f"{name}.yaml")
    per = {s: np.array([l.payload for l in solve(with_friction(p, mu, s), "closed-form").links])
           for s in capstan.TENDON_STATES}
    assert (per["worst"] <= per["pulled"] * (1 + 1e-12)).all()
    assert (per["worst"] <= per["released"] * (1 + 1e-12)).all()
    q = with_friction(p, mu, "worst")
    w = q.wrenches()
    lo, hi = w.tendons.tensions, w.tendons.upper
    g = np.linspace(0.0, 1.0, 13)
    grid = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    r = q.robot
    # the reference wrench is affine in the tensions: at T = 0 and at each unit tension
    ref = lambda T: reference.wrench_at(r, q.shape.phi, q.shape.theta, T, q.load_direction,  # noqa: E731
                                        q.gravity, q.load_point, 0.0)
    base, unit = ref(np.zeros(3)), [ref(np.eye(3)[k]) for k in range(3)]
    for i in (0, 9, 19):
        Ts = lo[i] + grid * (hi[i] - lo[i])
        F0 = base[i][0] + sum(Ts[:, [k]] * (unit[k][i][0] - base[i][0]) for k in range(3))
        M0 = base[i][1] + sum(Ts[:, [k]] * (unit[k][i][1] - base[i][1]) for k in range(3))
        c = len(Ts)
        rep = lambda a: np.broadcast_to(a[i], (c,) + a.shape[1:])  # noqa: E731
        wg = JointWrench(F0, rep(w.F1), M0, rep(w.M1), rep(w.frame), reference=rep(w.reference))
        grid_min = first_slip(wg, r)[0].min()
        assert per["worst"][i] <= grid_min * (1 + 1e-9) + 1e-12
    # the reported tensions give the reported payload
    res = solve(q, "closed-form")
    T_star = np.array([l.tendon_tensions for l in res.links])
    again = first_slip(joint_wrenches(r, q.shape.phi, q.shape.theta, q.tensions, q.load_direction,
                                      q.gravity, q.load_point, segment_tensions=T_star), r)[0]
    assert np.allclose(again, per["worst"], rtol=1e-9)


# -- limits ------------------------------------------------------------------------------------
def test_straight_is_unchanged(shipped):
    if np.any(shipped.shape.phi != 0):
        pytest.skip("bent")
    base = solve(shipped, "closed-form")
    for s in capstan.TENDON_STATES:
        r = solve(with_friction(shipped, 0.3, s), "closed-form")
        assert r.payload == base.payload
        assert all(max(l.wrap_deg) == 0 for l in r.links)


def test_zero_friction_is_the_frictionless_path(shipped):
    """mu_t = 0 in any state takes exactly the frictionless code (identical numbers), and a tiny
    mu_t through the friction code converges to it (the two code paths agree)."""
    base = solve(shipped, "closed-form")
    for s in capstan.TENDON_STATES:
        assert solve(with_friction(shipped, 0.0, s), "closed-form").payload == base.payload
        tiny = solve(with_friction(shipped, 1e-13, s), "closed-form")
        assert tiny.payload == pytest.approx(base.payload, rel=1e-9)


def test_worst_against_a_grid_on_random_scenarios():
    """The search against a 9^3 grid of every joint's box on random 3-link snakes (bends to
    +-30 deg, random tendon pattern, load direction, masses and mu_t), reference statics."""
    rng = np.random.default_rng(15)
    g = np.linspace(0.0, 1.0, 9)
    grid = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    for _ in range(12):
        r = Robot(links=3, tendon_friction=rng.uniform(0.05, 0.3), link_mass=rng.uniform(1e-3, 0.2),
                  tendon_angles_deg=(-90.0, rng.uniform(0, 80), rng.uniform(100, 200)))
        phi, theta = rng.uniform(-0.5, 0.5, 3), rng.uniform(-np.pi, np.pi, 3)
        T, u = rng.uniform(0.5, 40, 3), rng.normal(size=3)
        u /= np.linalg.norm(u)
        p = harp_nlp.Problem(robot=r, shape=harp_nlp.Shape.from_radians(phi, theta), tensions=tuple(T),
                             load_direction=tuple(u), tendon_state="worst")
        res = solve(p, "closed-form")
        w = p.wrenches()
        ref = lambda T: reference.wrench_at(r, phi, theta, T, p.load_direction, p.gravity,  # noqa: E731
                                            p.load_point, 0.0)
        base, unit = ref(np.zeros(3)), [ref(np.eye(3)[k]) for k in range(3)]
        for i in range(3):
            Ts = w.tendons.tensions[i] + grid * (w.tendons.upper[i] - w.tendons.tensions[i])
            F0 = base[i][0] + sum(Ts[:, [k]] * (unit[k][i][0] - base[i][0]) for k in range(3))
            M0 = base[i][1] + sum(Ts[:, [k]] * (unit[k][i][1] - base[i][1]) for k in range(3))
            rep = lambda a: np.broadcast_to(a[i], (len(Ts),) + a.shape[1:])  # noqa: E731
            grid_min = first_slip(JointWrench(F0, rep(w.F1), M0, rep(w.M1), rep(w.frame),
                                              reference=rep(w.reference)), r)[0].min()
            assert res.links[i].limit <= grid_min * (1 + 1e-9) + 1e-12
