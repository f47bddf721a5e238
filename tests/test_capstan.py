"""Tendon friction along the channels (docs/model.md §8, issue 15).

The references here share no code with harp_nlp's model: wraps from planar headings by hand,
wrenches from tests/reference.py's loop-by-loop statics with the segment tensions put in.
"""
from __future__ import annotations

import functools
import math
from dataclasses import replace

import numpy as np
import pytest

import harp_nlp
from harp_nlp import Robot, load_problem, solve
from harp_nlp.model import tendons as capstan
from harp_nlp.model.wrench import JointWrench, joint_wrenches
from harp_nlp.solvers import kernel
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
    """Golden-section refinement and its polish find an interior minimum that no vertex has: a
    separable bowl, exact minimum known. Every tendon ends inside its box, so each is polished."""
    lo, hi = np.array([[1.0, 2.0, 0.5]]), np.array([[3.0, 5.0, 0.9]])
    centre = np.array([2.2, 2.6, 0.7])
    f = lambda T: 1.0 + ((T - centre) ** 2).sum(axis=-1)  # noqa: E731
    calls = []
    T, P = capstan.search_box_minimum(lambda T, rows: calls.append(T.shape[1]) or f(T), lo, hi)
    assert sum(calls) == capstan.search_evaluations(3, polish=capstan.POLISH_GOLDEN) == 32 + 3 * 16
    assert P[0] == f(T)[0] and P[0] < f(np.stack([lo, hi]))[..., 0].min()
    # step 2 alone brackets each tension to 0.618^6 of its interval; the polish to 0.618^20
    width = (hi - lo)[0]
    assert np.all(np.abs(T[0] - centre) <= 2 * capstan.GOLDEN ** 20 * width)
    assert P[0] - 1.0 <= 1e-7 * (width ** 2).sum()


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
@pytest.mark.parametrize("name", ["straight", "straight_table2"])
def test_straight_is_unchanged(name):
    straight = load_problem(ROOT / "problems" / f"{name}.yaml")
    assert not np.any(straight.shape.phi)
    base = solve(straight, "closed-form")
    for s in capstan.TENDON_STATES:
        r = solve(with_friction(straight, 0.3, s), "closed-form")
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


@functools.lru_cache(maxsize=None)
def _interior_cases(count: int, seed: int) -> tuple:
    """Random 3-link snakes at mu_t ~ 0.49, bends of about 5 deg (issue 22 F): the joints whose
    searched tensions lie inside their box along some tendon (a minimum no vertex has), as
    (problem, wrenches, joint, reported payload, reported tensions)."""
    return tuple(_interior(count, seed))


def _interior(count: int, seed: int):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        r = Robot(links=3, tendon_friction=float(rng.uniform(0.48, 0.50)))
        phi = np.deg2rad(rng.uniform(4.0, 6.0, 3)) * rng.choice([-1.0, 1.0], 3)
        theta = rng.uniform(-np.pi, np.pi, 3)
        T, u = rng.uniform(0.5, 40.0, 3), rng.normal(size=3)
        p = harp_nlp.Problem(robot=r, shape=harp_nlp.Shape.from_radians(phi, theta), tensions=tuple(T),
                             load_direction=tuple(u / np.linalg.norm(u)), tendon_state="worst")
        res = solve(p, "closed-form")
        w = p.wrenches()
        lo, hi = w.tendons.tensions, w.tendons.upper
        star = np.array([link.tendon_tensions for link in res.links])
        for i in np.flatnonzero(((star > lo) & (star < hi)).any(axis=1)):
            yield p, w, i, res.links[i].limit, star[i]


def test_the_polish_closes_the_gap_to_an_interior_minimum():
    """Issue 22 F: at mu_t ~ 0.49 and bends of about 5 deg, some joints' smallest payload lies
    inside the box, where step 2's golden section brackets it only to 0.618^6 of the box. Against
    an independent minimisation (Nelder-Mead over the box of tension factors, from an 11^3
    grid's best and from the reported point, on the reference statics' wrench), the polish
    closes at least 90 % of the gap that vertices and golden sections leave, and the answer
    stays attained: the reported tensions give the reported payload, never below the minimum."""
    from scipy.optimize import minimize

    g = np.linspace(0.0, 1.0, 11)
    grid = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    gaps = []
    for p, w, i, reported, star in _interior_cases(210, 13):
        r = p.robot
        ref = lambda T: reference.wrench_at(r, p.shape.phi, p.shape.theta, T, p.load_direction,  # noqa: E731
                                            p.gravity, p.load_point, 0.0)[i]
        base, unit = ref(np.zeros(3)), [ref(np.eye(3)[k]) for k in range(3)]
        lo, hi = w.tendons.tensions[i], w.tendons.upper[i]

        def P(Ts: np.ndarray) -> np.ndarray:              # the joint's payload at tensions (c, 3)
            Ts = np.atleast_2d(Ts)
            F0 = base[0] + sum(Ts[:, [k]] * (unit[k][0] - base[0]) for k in range(3))
            M0 = base[1] + sum(Ts[:, [k]] * (unit[k][1] - base[1]) for k in range(3))
            rep = lambda a: np.broadcast_to(a[i], (len(Ts),) + a.shape[1:])  # noqa: E731
            return first_slip(JointWrench(F0, rep(w.F1), M0, rep(w.M1), rep(w.frame),
                                          reference=rep(w.reference)), r)[0]

        at = lambda x: float(P(lo + np.clip(x, 0.0, 1.0) * (hi - lo))[0])  # noqa: E731
        starts = [grid[np.argmin(P(lo + grid * (hi - lo)))], (star - lo) / (hi - lo)]
        dense = min(minimize(at, x0, method="Nelder-Mead",
                             options=dict(xatol=1e-12, fatol=1e-18, maxiter=4000)).fun for x0 in starts)
        # vertices and golden sections alone (steps 1-2): the answer before the polish
        _, unpolished = capstan.search_box_minimum(lambda T, rows: P(T[0])[None], lo[None], hi[None], polish=0)
        assert P(star)[0] == pytest.approx(reported, rel=1e-12)     # attained: its tensions give it
        assert reported >= dense * (1 - 1e-12)                        # an upper bound on the minimum
        gap = unpolished[0] - dense
        if gap > 1e-9 * dense:
            gaps.append(gap)
            assert reported - dense <= 0.1 * gap, (reported, unpolished[0], dense)
    assert len(gaps) >= 2 and max(gaps) > 1e-6, gaps                  # real gaps, as in the report


@pytest.mark.skipif(not kernel.available(), reason=f"no compiled kernel: {kernel.WHY_NOT}")
def test_the_c_library_polishes_as_the_numpy_search_does():
    """harp_payload.c's worst_joint ports step 3: on the interior cases above, the C library's
    payload is the numpy search's and its wrench is the one at numpy's polished tensions (the
    wrench is affine in them, so other tensions would show)."""
    from harp_nlp.solvers.closed_form import batch_inputs

    cases = _interior_cases(210, 13)
    assert len(cases) >= 3
    for p, w, i, reported, star in cases:
        arrays = batch_inputs(p.robot, p.shape.phi[None], p.shape.theta[None], np.array(p.tensions)[None],
                              np.array(p.load_direction)[None], p.gravity, p.load_point)
        per, _, _, wrench = kernel.snakes(kernel.robot_rows(p.robot), *arrays, 1e3, wrenches=True, state="worst")
        assert per[0, i] == pytest.approx(reported, rel=1e-11)
        t = w.tendons
        F0, M0 = t.rest_force[i] + star @ t.unit_force[i], t.rest_moment[i] + star @ t.unit_moment[i]
        assert np.abs(wrench[0, i, 0:3] - F0).max() <= 1e-12 * np.abs(F0).max()
        assert np.abs(wrench[0, i, 6:9] - M0).max() <= 1e-12 * np.abs(M0).max()


# -- every solver and layer ------------------------------------------------------------------
def _random_problems(count: int, seed: int, n: int = 6) -> list[harp_nlp.Problem]:
    rng = np.random.default_rng(seed)
    out = []
    for b in range(count):
        r = Robot(links=n, tendon_friction=float(rng.uniform(0.02, 0.2)))
        shape = harp_nlp.Shape.from_radians(rng.uniform(-0.15, 0.15, n), rng.uniform(-np.pi, np.pi, n))
        out.append(harp_nlp.Problem(robot=r, shape=shape, tensions=tuple(rng.uniform(10, 35, 3)),
                                    tendon_state=capstan.TENDON_STATES[b % 3]))
    return out


def test_nlp_and_bisection_agree_with_the_closed_form_with_friction():
    problems = _random_problems(9, 3)
    exact = harp_nlp.solve_many(problems, "closed-form")
    for p, e, nlp in zip(problems, exact, harp_nlp.solve_many(problems, "nlp")):
        assert nlp.payload == pytest.approx(e.payload, rel=1e-7, abs=1e-9)
        assert [l.tendon_tensions for l in nlp.links] == [l.tendon_tensions for l in e.links]
    for p, e in list(zip(problems, exact))[:3]:
        assert solve(p, "bisection").payload == pytest.approx(e.payload, rel=1e-9)
        assert solve(p, "closed-form").payload == e.payload          # solve_many = solve


def test_payload_batch_with_per_problem_tendon_friction():
    p = load_problem(ROOT / "problems" / "horizontal_s.yaml")
    mus = np.array([0.0, 0.05, 0.1, 0.3])
    B = len(mus)
    for state in capstan.TENDON_STATES:
        out = harp_nlp.solve_batch(p.robot, np.tile(p.shape.phi, (B, 1)), np.tile(p.shape.theta, (B, 1)),
                                     p.tensions, p.load_direction, params={"tendon_friction": mus},
                                     tendon_state=state)
        for b, mu in enumerate(mus):
            r = solve(with_friction(p, mu, state), "closed-form")
            assert out["payload"][b] == pytest.approx(r.payload, rel=1e-12)
            assert out["weakest_link"][b] == r.weakest_link and out["binding"][b] == r.binding
    with pytest.raises(harp_nlp.ProblemError, match=r"params.tendon_friction\[1\]"):
        harp_nlp.solve_batch(p.robot, np.tile(p.shape.phi, (2, 1)), np.tile(p.shape.theta, (2, 1)),
                               p.tensions, p.load_direction, params={"tendon_friction": [0.1, -1]})


def test_sensitivity_to_tendon_friction_matches_a_difference_quotient():
    p = load_problem(ROOT / "problems" / "vertical_s.yaml")
    for state in ("pulled", "released", "worst"):
        q = with_friction(p, 0.1, state)
        s = harp_nlp.differentiate_payload(q, "closed-form")
        h = 1e-6
        up, dn = (solve(with_friction(p, 0.1 + d, state), "closed-form").payload for d in (h, -h))
        assert s.d_tendon_friction == pytest.approx((up - dn) / (2 * h), rel=1e-5)


# -- planning --------------------------------------------------------------------------------
def test_smooth_angle_error_and_finite_derivatives():
    import casadi as ca
    from harp_nlp.planning import smooth_angle
    rng = np.random.default_rng(0)
    x, y = ca.SX.sym("x", 3), ca.SX.sym("y", 3)
    f = ca.Function("f", [x, y], [smooth_angle(x, y), ca.jacobian(smooth_angle(x, y), x)])
    for scale in (0.0, 1e-12, 1e-8, 1e-4, 1e-1, 1.0, 3.0):
        u = rng.normal(size=3)
        v = u + scale * rng.normal(size=3) if scale < 3 else -u + 1e-3 * rng.normal(size=3)
        a, J = f(u, v)
        exact = capstan.turn_angle(u, v)
        assert abs(float(a) - exact) <= 1e-9                # the bound of docs/model.md §8.7
        assert np.all(np.isfinite(np.array(J)))


def test_symbolic_wrenches_match_numpy_with_friction():
    from harp_nlp.planning import symbolic_wrenches
    p = with_friction(load_problem(ROOT / "problems" / "nonplanar.yaml"), 0.12, "released")
    w = p.wrenches()
    s = symbolic_wrenches(p.robot, p.shape.phi, p.shape.theta, p.tensions, p.load_direction, p.gravity,
                          p.load_point, tendon_state="released")
    assert np.allclose(np.array(s.F0).T, w.F0, rtol=0, atol=1e-9)    # smoothing: < 1e-9 rad per turn
    assert np.allclose(np.array(s.M0).T, w.M0, rtol=0, atol=1e-11)
    import harp_nlp.planning.blocks as blocks
    blocks._WARNED_JOINT_WRENCHES = False
    with pytest.deprecated_call():
        harp_nlp.planning.joint_wrenches(p.robot, p.shape.phi, p.shape.theta, p.tensions)


def test_plan_with_tendon_friction_converges_from_the_straight_guess():
    p = load_problem(ROOT / "problems" / "straight.yaml")
    q = replace(p, robot=replace(p.robot, links=8, tendon_friction=0.1), shape=None)
    plan = harp_nlp.plan_shape(q, (0.06, 0.0, -0.025))
    straight = next(g for g in plan.guesses if g["name"] == "straight")
    assert straight["solver_status"] == "Solve_Succeeded"
    assert plan.payload == solve(plan.problem, "closed-form").payload        # certified
    frictionless = harp_nlp.plan_shape(replace(q, robot=replace(q.robot, tendon_friction=0.0)), (0.06, 0.0, -0.025))
    assert plan.payload < frictionless.payload                               # pulled loses tension


def test_twenty_link_plan_with_tendon_friction_converges_from_the_straight_guess():
    """Measures convergence, not speed: the default 20-link robot at mu_t = 0.1, a bent target.
    Before the two-stage solve (docs/model.md §8.7) its straight guess stopped at the iteration
    limit (MAX_ITER_FRICTION). Now IPOPT succeeds from it within the budget, and the plan's
    payload is the closed form's at the planned shape (certified), below the frictionless plan's."""
    from harp_nlp.planning.plan import MAX_ITER_FRICTION
    p = load_problem(ROOT / "problems" / "vertical_s.yaml")
    q = replace(p, robot=replace(p.robot, tendon_friction=0.1), shape=None)
    assert q.robot.links == 20
    plan = harp_nlp.plan_shape(q, (0.15, 0.0, -0.05))
    straight = next(g for g in plan.guesses if g["name"] == "straight")
    assert straight["solver_status"] == "Solve_Succeeded"
    assert 0 < plan.extra["iterations"]["straight"] < MAX_ITER_FRICTION
    assert straight["tip_error"] <= 1e-6
    assert plan.payload == solve(plan.problem, "closed-form").payload        # certified
    assert plan.payload >= plan.nlp_payload * (1 - 1e-9)                    # holds what it planned
    assert straight["payload"] <= plan.payload
    frictionless = solve(replace(plan.problem, robot=replace(plan.problem.robot, tendon_friction=0.0)),
                         "closed-form").payload
    assert plan.payload < frictionless                                       # pulled loses tension


def test_validity_checker_and_deploy_use_the_state():
    p = with_friction(load_problem(ROOT / "problems" / "vertical_s.yaml"), 0.1, "worst")
    worst = solve(p, "closed-form").payload
    check = harp_nlp.ValidityChecker(p, require_payload=0.0)
    assert check.payload(p.shape.phi, p.shape.theta) == pytest.approx(worst, rel=1e-12)
    dep = harp_nlp.plan_deployment(p)
    assert dep.depths[-1].payload == pytest.approx(worst, rel=1e-12)


def test_guaranteed_payload_over_a_tendon_friction_interval_is_at_its_upper_end():
    from harp_nlp.model.uncertainty import Uncertainty
    p = with_friction(load_problem(ROOT / "problems" / "horizontal_s.yaml"), 0.05, "worst")
    unc = Uncertainty.from_dict({"tendon_friction": {"uniform": [0.02, 0.15]}})
    g = harp_nlp.guarantee_payload(replace(p, uncertainty=unc))
    assert g.parameters["tendon_friction"] == 0.15
    grid = [solve(with_friction(p, mu, "worst"), "closed-form").payload for mu in np.linspace(0.02, 0.15, 6)]
    assert g.payload <= min(grid) * (1 + 1e-12)


# -- calibration -----------------------------------------------------------------------------
def test_calibration_recovers_both_frictions_within_its_errors():
    from harp_nlp.studies.validation import Measurement, calibrate
    rng = np.random.default_rng(7)
    rows = []
    for name in ("straight", "vertical_s", "horizontal_s", "nonplanar"):
        p = load_problem(ROOT / "problems" / f"{name}.yaml")
        true = replace(p, robot=replace(p.robot, friction=0.5, tendon_friction=0.1))
        for T in (10.0, 20.0, 30.0):
            exact = solve(true.with_tensions(T), "closed-form").payload
            rows.append(Measurement(name, p.with_tensions(T), exact + rng.normal(0, 0.02), len(rows) + 2))
    c = calibrate(rows, tendon_friction=True)
    assert abs(c.friction - 0.5) <= 3 * c.friction_std
    assert abs(c.tendon_friction - 0.1) <= 3 * c.tendon_friction_std
    assert c.tendon_friction_std < 0.02 and -1 < c.correlation < 1
    with pytest.raises(harp_nlp.SolverError, match="cannot separate"):
        calibrate([m for m in rows if m.configuration == "straight"], tendon_friction=True)


# -- the command line ------------------------------------------------------------------------
def test_cli_tendon_state_and_zero_friction(tmp_path, capsys):
    import json
    from harp_nlp.cli.main import main
    src = (ROOT / "problems" / "vertical_s.yaml").read_text()
    zero = tmp_path / "zero.yaml"
    zero.write_text(src.replace("robot: {}", "robot: {tendon_friction: 0}"))
    fric = tmp_path / "fric.yaml"
    fric.write_text(src.replace("robot: {}", "robot: {tendon_friction: 0.1}"))

    def run(*argv):
        assert main(list(argv)) == 0
        return capsys.readouterr().out

    drop = lambda d: {k: v for k, v in d.items() if k not in ("time_s", "file", "problem")}  # noqa: E731
    base = drop(json.loads(run("solve", str(ROOT / "problems" / "vertical_s.yaml"), "--method", "closed-form", "--json")))
    for state in capstan.TENDON_STATES:
        out = drop(json.loads(run("solve", str(zero), "--method", "closed-form", "--json", "--tendon-state", state)))
        assert {**out, "tendon_state": "pulled"} == base                  # mu_t = 0: no state matters
    d = json.loads(run("solve", str(fric), "--method", "closed-form", "--json", "--tendon-state", "worst"))
    assert d["tendon_state"] == "worst" and d["tendon_friction"] == 0.1
    assert len(d["links"][0]["tendon_tensions"]) == 3 and d["links"][-1]["wrap_deg"][0] > 300
    text = run("solve", str(fric), "--method", "closed-form", "--tendon-state", "released")
    assert "tendons released, mu_t = 0.1" in text.splitlines()[1]
    assert "mu_t" not in run("solve", str(zero), "--method", "closed-form")
    bad = tmp_path / "bad.yaml"
    bad.write_text(src + "tendon_state: sticky\n")
    assert main(["solve", str(bad)]) == 2
    assert "tendon_state: must be one of" in capsys.readouterr().err


# docs/guide/tendon-friction.md's opening example (a pycon block since issue 23) runs as a doctest
# in tests/test_docs.py, with every other block of the manual.


def test_kernel_first_slips_agree_with_numpy_with_friction():
    """The compiled first slip (where built) on friction wrenches = the numpy statement of
    record, in every state."""
    from harp_nlp.solvers import kernel
    from harp_nlp.solvers.closed_form import JointContact, numpy_first_slip
    if not kernel.available():
        pytest.skip("no compiled kernel")
    for p in _random_problems(6, 11, n=10):
        w = resolve_worst(p.wrenches(), p.robot)
        c = JointContact.of(p.robot, w.F0.shape[:-1])
        a, b = first_slip(w, p.robot)[0], numpy_first_slip(w.referenced(p.robot.contact_radius), c)[0]
        assert np.allclose(a, b, rtol=1e-9, atol=1e-12)


def test_optimize_tensions_in_the_worst_state_is_certified():
    p = with_friction(load_problem(ROOT / "problems" / "vertical_s.yaml"), 0.05, "worst")
    best = harp_nlp.optimize_tensions(p, 2.0, 35.0)
    assert best.success and best.extra["rounds"] <= 2     # the minimisers, then those at the answer (issue 22 B)
    worst = solve(p.with_tensions(best.tensions), "closed-form").payload
    assert best.payload == worst and worst == pytest.approx(best.nlp_payload, rel=1e-6)
    pulled = harp_nlp.optimize_tensions(with_friction(p, 0.05, "pulled"), 2.0, 35.0)
    assert best.payload <= pulled.payload * (1 + 1e-9)          # the worst case holds less
    need = harp_nlp.optimize_tensions(p, 0.0, require_payload=0.5)
    assert solve(p.with_tensions(need.tensions), "closed-form").payload >= 0.5 * (1 - 1e-6)
